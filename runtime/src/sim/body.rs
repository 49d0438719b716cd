//! The robot's body as the simulator needs it: geometry read off a robot profile, in inches
//! and radians. The simulator sees this, never the language.

use crate::sim::geometry::{direction, Vector};
use subsume_dsl::robot::{RobotProfile, StuckRule};

#[derive(Debug, Clone)]
pub struct RobotBody {
    pub radius: f32,
    pub(crate) actions: Vec<Motion>,
    pub sonars: Vec<SonarMount>,
    /// Half of the sonar cone, its cosine and its sine.
    pub cone_half: f32,
    pub(crate) cone_half_cos: f32,
    pub(crate) cone_half_sin: f32,
    /// Range bins, nearest first: `[min, max)` in inches.
    pub(crate) bins: Vec<(f32, f32)>,
    pub(crate) closer_reads_first_bin: bool,
    pub(crate) bump_range: f32,
    pub(crate) bump_half_cos: f32,
    pub(crate) bump_half_sin: f32,
    pub(crate) bump_edge_units: [Vector; 2],
    pub bump_bit: u32,
    pub stuck_bit: u32,
    /// STUCK stays on through turns until a forward move succeeds (the profile's `[stuck]`).
    pub(crate) stuck_held_through_turns: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Motion {
    Forward(f32),
    Turn(f32),
}

#[derive(Debug, Clone, Copy)]
pub struct SonarMount {
    /// Where on the rim, from the heading.
    pub mount: f32,
    /// Where it looks, from the heading.
    pub facing: f32,
    /// The same as unit vectors at heading zero (mount point on a unit circle, cone axis, and
    /// the cone's two edges), so that sensing rotates them instead of calling sin and cos.
    pub(crate) mount_unit: Vector,
    pub(crate) axis_unit: Vector,
    pub(crate) edge_units: [Vector; 2],
}

impl RobotBody {
    pub fn from_profile(profile: &RobotProfile) -> RobotBody {
        let cone_half = (profile.sonar.cone_deg as f32 / 2.0).to_radians();
        let bump_half = (profile.bump.half_angle_deg as f32).to_radians();
        RobotBody {
            stuck_held_through_turns: profile.stuck.rule == StuckRule::UntilForward,
            radius: profile.body.radius_in as f32,
            actions: profile
                .actions
                .iter()
                .map(|action| {
                    if action.forward_in > 0.0 {
                        Motion::Forward(action.forward_in as f32)
                    } else {
                        Motion::Turn((action.turn_deg as f32).to_radians())
                    }
                })
                .collect(),
            sonars: profile
                .sonar
                .units
                .iter()
                .map(|unit| {
                    let (mount, facing) = ((unit.mount_deg as f32).to_radians(), (unit.facing_deg as f32).to_radians());
                    SonarMount {
                        mount,
                        facing,
                        mount_unit: direction(mount),
                        axis_unit: direction(facing),
                        edge_units: [direction(facing + cone_half), direction(facing - cone_half)],
                    }
                })
                .collect(),
            cone_half,
            cone_half_cos: cone_half.cos(),
            cone_half_sin: cone_half.sin(),
            bins: profile.sonar.bins.iter().map(|bin| (bin.min_in as f32, bin.max_in as f32)).collect(),
            closer_reads_first_bin: profile.sonar.closer_reads_first_bin,
            bump_range: profile.bump.range_in as f32,
            bump_half_cos: bump_half.cos(),
            bump_half_sin: bump_half.sin(),
            bump_edge_units: [direction(bump_half), direction(-bump_half)],
            bump_bit: profile.bump_bit() as u32,
            stuck_bit: profile.stuck_bit() as u32,
        }
    }

    /// The farthest a sonar reads, from its mount on the rim.
    pub fn sonar_range(&self) -> f32 {
        self.bins.last().map_or(0.0, |bin| bin.1)
    }

    /// The longest forward move.
    pub(crate) fn longest_move(&self) -> f32 {
        self.actions
            .iter()
            .map(|motion| match motion {
                Motion::Forward(length) => *length,
                Motion::Turn(_) => 0.0,
            })
            .fold(0.0, f32::max)
    }

    /// How far from the centre a static can matter to one step, given the world's box size:
    /// the sonar's reach, or a forward move that pushes a box its own length ahead.
    pub(crate) fn influence(&self, box_size: f32) -> f32 {
        let sonar = self.radius + self.sonar_range();
        let motion = self.radius + 2.0 * self.longest_move() + box_size * std::f32::consts::SQRT_2;
        sonar.max(motion).max(self.radius + self.bump_range) + 1.0
    }
}
