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
    // The nearest distance so far (the range until something is found), and its square.
    let (mut limit, mut limit_squared) = (range, range * range);
    for shape in shapes {
        let nearest = closest_point(shape, cone.apex) - cone.apex;
        let squared = nearest.norm_squared();
        if squared >= limit_squared {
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
                (limit, limit_squared) = (distance, distance * distance);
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

/// Sensing's scratch space, kept in the simulator's state from step to step: a buffer, so that
/// a step allocates nothing, and the sonar cones turned to the latest heading, so that they are
/// turned again only when it changes (a forward move keeps it; turning eight cones took about
/// fifty instructions a cone). Not part of the state: the percept is the same whatever it
/// holds, for the robot body it is used with (a state is reset, and this forgotten, per body).
#[derive(Debug, Clone, Default)]
pub(crate) struct SensingScratch {
    nearby: Vec<Aabb>,
    frames: HeadingFrames,
}

/// The sonars' apex offsets from the robot's centre and their axes at one heading.
#[derive(Debug, Clone, Default)]
struct HeadingFrames {
    /// The heading's bits; `None` before the first sensing or after [`SensingScratch::forget`].
    heading: Option<u32>,
    /// The heading's unit vector.
    turn: Vector,
    apex_offsets: Vec<Vector>,
    axes: Vec<Vector>,
}

impl SensingScratch {
    /// Forgets the cones' frames: for a state reset, perhaps for another body.
    pub(crate) fn forget(&mut self) {
        self.frames.heading = None;
    }

    /// The unit vector of `heading`, from the frames when they are turned to it: the same bits
    /// as [`direction`], since that is how they were made.
    pub(crate) fn heading_unit(&mut self, body: &RobotBody, heading: f32) -> Vector {
        self.frames.turned(body, heading).turn
    }
}

impl HeadingFrames {
    fn turned(&mut self, body: &RobotBody, heading: f32) -> &HeadingFrames {
        if self.heading != Some(heading.to_bits()) {
            let turn = direction(heading);
            // Sized once; then turned in place, which the heading's changes on about half the
            // steps make worth a loop without capacity checks.
            self.apex_offsets.resize(body.sonars.len(), Vector::zeros());
            self.axes.resize(body.sonars.len(), Vector::zeros());
            for ((offset, axis), sonar) in self.apex_offsets.iter_mut().zip(self.axes.iter_mut()).zip(&body.sonars) {
                *offset = rotate(sonar.mount_unit, turn) * body.radius;
                *axis = rotate(sonar.axis_unit, turn);
            }
            self.turn = turn;
            self.heading = Some(heading.to_bits());
        }
        self
    }
}

/// The full percept of a robot at `position` with `heading`, given whether its latest forward
/// move was blocked.
pub(crate) fn sense(
    world: &World,
    body: &RobotBody,
    position: Point,
    heading: f32,
    boxes: &Boxes,
    stuck: bool,
    scratch: &mut SensingScratch,
) -> Percept {
    let nearby = &mut scratch.nearby;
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
    // Nothing within reach: no sonar reads and BUMP is off, so the cones are not even turned.
    if shapes.is_empty() {
        return Percept(bits);
    }
    let bins = body.bins.len() as u32;
    let range = body.sonar_range();
    let frames = scratch.frames.turned(body, heading);
    let turn = frames.turn;
    for (unit, (sonar, (offset, axis))) in
        body.sonars.iter().zip(frames.apex_offsets.iter().zip(&frames.axes)).enumerate()
    {
        let cone = Cone {
            apex: position + offset,
            axis: *axis,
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

#[cfg(test)]
mod tests {
    use super::*;
    use subsume_dsl::robot::ProfileLibrary;

    #[test]
    fn the_scratch_never_changes_a_percept_whatever_it_saw_before() {
        let body = RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap());
        let text = "name = \"room\"\nunits = \"in\"\ncoverage_cell = 3.0\nbox_size = 12.0\n[arena]\nwidth = 120.0\n\
                    height = 90.0\n[start]\nposition = [60.0, 45.0]\nheading = 0.0\n\
                    [[obstacles]]\ncenter = [30.0, 60.0]\nsize = [10.0, 20.0]\n[[boxes]]\ncenter = [80.0, 40.0]\n";
        let world = World::from_toml("room.toml", text, &body).unwrap();
        let boxes = Boxes::at_start(&world);
        let mut kept = SensingScratch::default();
        let mut seen = 0u32;
        // Headings that repeat (so the kept frames are reused) and positions all over the room.
        for index in 0..4_000u32 {
            let heading = [0.0f32, 0.4, 0.4, 1.9, 3.3, 3.3, 5.0][index as usize % 7] + (index / 700) as f32 * 0.01;
            let position = Point::new(8.0 + (index * 37 % 104) as f32, 8.0 + (index * 53 % 74) as f32);
            let stuck = index % 5 == 0;
            let with_kept = sense(&world, &body, position, heading, &boxes, stuck, &mut kept);
            let fresh = sense(&world, &body, position, heading, &boxes, stuck, &mut SensingScratch::default());
            assert_eq!(with_kept, fresh, "step {index}");
            seen |= with_kept.bits();
        }
        // The walk saw every sonar bin, BUMP and STUCK at some point, so the comparison meant something.
        assert_eq!(seen.count_ones(), body.sonars.len() as u32 * body.bins.len() as u32 + 2);
    }
}
