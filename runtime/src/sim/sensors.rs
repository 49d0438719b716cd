//! Sensing: the eight sonar cones, the BUMP detector, and the percept they make.

use crate::sim::body::RobotBody;
use crate::sim::boxes::Boxes;
use crate::sim::cone_lanes::{cone_count, Bounds, ConeQuad, TurnedQuad};
use crate::sim::geometry::{direction, point_distance, Point, Vector};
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

/// Sensing's scratch space, kept in the simulator's state from step to step: a buffer, so that
/// a step allocates nothing, and the cones turned to the latest heading, so that they are
/// turned again only when it changes (a forward move keeps it). Not part of the state: the
/// percept is the same whatever it holds, for the robot body it is used with (a state is reset,
/// and this forgotten, per body).
#[derive(Debug, Clone, Default)]
pub(crate) struct SensingScratch {
    nearby: Vec<Aabb>,
    /// The nearby rectangles' bounds as the cone lanes read them.
    nearby_bounds: Vec<Bounds>,
    frames: HeadingFrames,
}

/// The body's cones, four to a quad, at heading zero and at one heading.
#[derive(Debug, Clone, Default)]
struct HeadingFrames {
    /// The heading's bits; `None` before the first sensing or after [`SensingScratch::forget`].
    heading: Option<u32>,
    /// The heading's unit vector.
    turn: Vector,
    /// The body's cones at heading zero; empty after [`SensingScratch::forget`], until the
    /// next sensing builds them for the body it is given.
    unturned: Vec<ConeQuad>,
    turned: Vec<TurnedQuad>,
}

impl SensingScratch {
    /// Forgets the cones: for a state reset, perhaps for another body.
    pub(crate) fn forget(&mut self) {
        self.frames.heading = None;
        self.frames.unturned.clear();
    }

    /// The unit vector of `heading`, from the frames when they are turned to it: the same bits
    /// as [`direction`], since that is how they were made.
    pub(crate) fn heading_unit(&mut self, body: &RobotBody, heading: f32) -> Vector {
        self.frames.turned(body, heading).turn
    }
}

impl HeadingFrames {
    fn turned(&mut self, body: &RobotBody, heading: f32) -> &HeadingFrames {
        if self.unturned.is_empty() {
            self.unturned = ConeQuad::for_body(body);
            self.heading = None;
        }
        if self.heading != Some(heading.to_bits()) {
            let turn = direction(heading);
            self.turned.clear();
            self.turned.extend(self.unturned.iter().map(|quad| quad.turned(turn)));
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
    let frames = scratch.frames.turned(body, heading);
    // The sonars' readings in order, then BUMP's, then unused lanes.
    let bounds = &mut scratch.nearby_bounds;
    bounds.clear();
    bounds.extend(shapes.iter().map(Bounds::of));
    let readings = frames.turned.iter().flat_map(|quad| quad.nearest(bounds, position));
    for (cone, distance) in readings.take(cone_count(body)).enumerate() {
        if cone == body.sonars.len() {
            if distance.is_some() {
                bits |= 1 << body.bump_bit;
            }
        } else if let Some(bin) = sonar_reading(body, distance) {
            bits |= 1 << (cone as u32 * bins + bin as u32);
        }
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
