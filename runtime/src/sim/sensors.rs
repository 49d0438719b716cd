//! Sensing: the eight sonar cones, the BUMP detector, and the percept they make.

use crate::sim::body::RobotBody;
use crate::sim::boxes::Boxes;
use crate::sim::geometry::{
    closest_point, cone_distance_off_axis, direction, nearest_point_in_cone, off_axis_beyond, point_distance, rotate,
    Point, Vector,
};
use crate::sim::world::World;
use parry2d::bounding_volume::Aabb;

/// The raw percept: one bit per sonar unit and bin (unit-major), then BUMP, then STUCK, in the
/// robot profile's state encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
pub struct Percept(pub u32);

impl Percept {
    pub fn bits(self) -> u32 {
        self.0
    }

    pub fn is_on(self, bit: u32) -> bool {
        self.0 & (1 << bit) != 0
    }

    /// One bin over a named sonar group, unit by unit (`front`, `near` gives four readings);
    /// `None` when the profile has no such group or bin.
    pub fn group(self, profile: &subsume_dsl::robot::RobotProfile, group: &str, bin: &str) -> Option<Vec<bool>> {
        profile.group_bits(group, bin).map(|bits| bits.iter().map(|bit| self.is_on(*bit as u32)).collect())
    }

    pub fn bump(self, profile: &subsume_dsl::robot::RobotProfile) -> bool {
        self.is_on(profile.bump_bit() as u32)
    }

    pub fn stuck(self, profile: &subsume_dsl::robot::RobotProfile) -> bool {
        self.is_on(profile.stuck_bit() as u32)
    }
}

/// What one sonar unit reads: the index of its range bin, or `None` when nothing is in range.
pub(crate) fn sonar_reading(body: &RobotBody, distance: Option<f32>) -> Option<usize> {
    let distance = distance?;
    if let Some(first) = body.bins.first() {
        if distance < first.0 {
            return body.closer_reads_first_bin.then_some(0);
        }
    }
    body.bins.iter().position(|(min, max)| distance >= *min && distance < *max)
}

/// One cone as the sensing loop sees it this step: its apex and axis turned to the robot's
/// heading, and its two edges still at heading zero (turned only for the rectangles whose
/// nearest point misses the cone, in [`off_axis`]).
struct Cone {
    apex: Point,
    axis: Vector,
    edge_units: [Vector; 2],
    cos_half: f32,
    sin_half: f32,
}

/// The nearest surface inside a cone among `shapes`, if closer than `range`. The result is the
/// least distance found, so it does not depend on the order of the shapes.
///
/// Inlined into each of its two callers: called nine times a step, a call of its own cost a
/// fifth of the sensing (arguments through memory, the edges' reciprocals computed up front).
#[inline(always)]
fn nearest_in_cone(shapes: &[Aabb], cone: &Cone, turn: Vector, range: f32) -> Option<f32> {
    let mut best: Option<f32> = None;
    for shape in shapes {
        let limit = best.unwrap_or(range);
        let nearest = closest_point(shape, cone.apex) - cone.apex;
        let squared = nearest.norm_squared();
        if squared >= limit * limit {
            continue;
        }
        let distance = if squared <= 1e-12 {
            Some(0.0)
        } else if nearest_point_in_cone(nearest, squared, cone.axis, cone.cos_half) {
            Some(squared.sqrt())
        } else if off_axis_beyond(nearest, squared, cone.axis, cone.cos_half, cone.sin_half, limit) {
            None
        } else {
            off_axis(shape, cone, turn)
        };
        if let Some(distance) = distance {
            if distance < limit {
                best = Some(distance);
            }
        }
    }
    best
}

/// The cone test for a rectangle whose nearest point misses the cone and that
/// [`off_axis_beyond`] could not rule out: on the original map a third of those whose nearest
/// point misses (a wall beside the robot is within range of most of its sonars and on the axis
/// of few, and the bound rules out the two thirds whose edge hit is out of range). Out of line:
/// inlined, the loop hoisted the edges' reciprocals and ran short of registers, and a step took
/// more instructions (6,195 against 6,115, callgrind, obelix6 on the original map).
#[inline(never)]
fn off_axis(shape: &Aabb, cone: &Cone, turn: Vector) -> Option<f32> {
    let edges = [rotate(cone.edge_units[0], turn), rotate(cone.edge_units[1], turn)];
    cone_distance_off_axis(shape, cone.apex, cone.axis, edges)
}

/// The full percept of a robot at `position` with `heading`, given whether its latest forward
/// move was blocked. `nearby` is a buffer reused from step to step (its contents do not matter).
pub(crate) fn sense(
    world: &World,
    body: &RobotBody,
    position: Point,
    heading: f32,
    boxes: &Boxes,
    stuck: bool,
    nearby: &mut Vec<Aabb>,
) -> Percept {
    // Gather once the shapes any sensor can reach from here, so that each of the nine cones
    // looks at a handful of shapes rather than the whole neighbourhood.
    let reach = body.radius + body.sonar_range().max(body.bump_range);
    nearby.clear();
    let statics = world.index.near(position).iter().map(|index| world.statics[*index as usize]);
    nearby.extend(statics.filter(|shape| point_distance(shape, position) < reach));
    // A box within `reach` has its centre within reach and half its size of here on each axis;
    // the margin only absorbs rounding. The cones take the nearest hit, whatever the order.
    boxes.near(position, reach + world.box_size / 2.0 + 1.0, |_, center| {
        let shape = world.box_shape(center);
        if point_distance(&shape, position) < reach {
            nearby.push(shape);
        }
    });
    let shapes: &[Aabb] = nearby;
    let mut bits = if stuck { 1 << body.stuck_bit } else { 0u32 };
    // Nothing within reach: no sonar reads and BUMP is off, so the cones (about fifty
    // instructions each to turn to the heading) and the heading's sine and cosine are skipped.
    if shapes.is_empty() {
        return Percept(bits);
    }
    let bins = body.bins.len() as u32;
    let range = body.sonar_range();
    let turn = direction(heading);
    for (unit, sonar) in body.sonars.iter().enumerate() {
        let cone = Cone {
            apex: position + rotate(sonar.mount_unit, turn) * body.radius,
            axis: rotate(sonar.axis_unit, turn),
            edge_units: sonar.edge_units,
            cos_half: body.cone_half_cos,
            sin_half: body.cone_half_sin,
        };
        let distance = nearest_in_cone(shapes, &cone, turn, range);
        if let Some(bin) = sonar_reading(body, distance) {
            bits |= 1 << (unit as u32 * bins + bin as u32);
        }
    }
    let bump_cone = Cone {
        apex: position,
        axis: turn,
        edge_units: body.bump_edge_units,
        cos_half: body.bump_half_cos,
        sin_half: body.bump_half_sin,
    };
    let bump_reach = body.radius + body.bump_range;
    if nearest_in_cone(shapes, &bump_cone, turn, bump_reach).is_some() {
        bits |= 1 << body.bump_bit;
    }
    Percept(bits)
}
