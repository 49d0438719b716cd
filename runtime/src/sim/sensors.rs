//! Sensing: the eight sonar cones, the BUMP detector, and the percept they make.

use crate::sim::body::RobotBody;
use crate::sim::boxes::Boxes;
use crate::sim::cone_lanes::{Bounds, ConeQuad, TurnedQuad};
use crate::sim::geometry::{closest_point, direction, nearest_in_cone, rotate, Cone, Point, Vector};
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
/// The definition that sensing's lanes (`cone_lanes::QuadReadings::percept_bits`) are tested
/// against.
#[cfg(test)]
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
    /// The rectangles within reach of some sensor, at the front (the rest is left from
    /// earlier steps: see [`write_if`]).
    nearby: Vec<Aabb>,
    /// Of those, the ones within BUMP's reach, likewise.
    touching: Vec<Aabb>,
    /// The nearby rectangles' bounds as the cone lanes read them.
    nearby_bounds: Vec<Bounds>,
    frames: HeadingFrames,
}

/// The body's sonar cones, four to a quad, at heading zero and at one heading, and BUMP's
/// edges at that heading.
#[derive(Debug, Clone, Default)]
struct HeadingFrames {
    /// The heading's bits; `None` before the first sensing or after [`SensingScratch::forget`].
    heading: Option<u32>,
    /// The heading's unit vector.
    turn: Vector,
    bump_edges: [Vector; 2],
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
            self.unturned.extend(ConeQuad::for_body(body));
            self.heading = None;
        }
        if self.heading != Some(heading.to_bits()) {
            let turn = direction(heading);
            self.turned.clear();
            self.turned.extend(self.unturned.iter().map(|quad| quad.turned(turn)));
            self.bump_edges = [rotate(body.bump_edge_units[0], turn), rotate(body.bump_edge_units[1], turn)];
            self.turn = turn;
            self.heading = Some(heading.to_bits());
        }
        self
    }
}

/// A sonar's cone for the scalar query, at `position` and the heading whose unit vector is
/// `turn`: the definition the tests hold the lanes' turned cones to.
#[cfg(test)]
pub(crate) fn sonar_cone(
    body: &RobotBody,
    sonar: &crate::sim::body::SonarMount,
    position: Point,
    turn: Vector,
) -> Cone {
    Cone {
        apex: position + rotate(sonar.mount_unit, turn) * body.radius,
        axis: rotate(sonar.axis_unit, turn),
        edges: [rotate(sonar.edge_units[0], turn), rotate(sonar.edge_units[1], turn)],
        cos_half: body.cone_half_cos,
        sin_half: body.cone_half_sin,
        range: body.sonar_range(),
    }
}

/// Writes `value` at place `*count` of `buffer`, and counts it when `keep`: a gather with no
/// branch on `keep`, which the shapes around a robot in a crowded room make unpredictable (a
/// mispredicted branch costs about what a hundred instructions do). The buffer only grows, to
/// the most places a step has written.
fn write_if<T>(buffer: &mut Vec<T>, count: &mut usize, value: T, keep: bool) {
    if *count == buffer.len() {
        buffer.push(value);
    } else {
        buffer[*count] = value;
    }
    *count += usize::from(keep);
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
    // Gather once the shapes any sensor can reach from here, so that the cones look at a
    // handful of shapes rather than the whole neighbourhood, and the few within BUMP's reach.
    let reach = body.radius + body.sonar_range().max(body.bump_range);
    let bump_reach = body.radius + body.bump_range;
    let (mut nearby, mut touching) = (0, 0);
    let mut gather = |shape: Aabb| {
        // `point_distance`, with its square kept: BUMP's first range test, from the centre.
        let squared = (closest_point(&shape, position) - position).norm_squared();
        let kept = squared.sqrt() < reach;
        write_if(&mut scratch.nearby, &mut nearby, shape, kept);
        write_if(&mut scratch.touching, &mut touching, shape, kept && squared < bump_reach * bump_reach);
    };
    for index in world.index.near(position) {
        gather(world.statics[*index as usize]);
    }
    // A box within `reach` has its centre within reach and half its size of here on each axis;
    // the margin only absorbs rounding. The cones take the nearest hit, whatever the order.
    boxes.near(position, reach + world.box_size / 2.0 + 1.0, |_, center| gather(world.box_shape(center)));
    let mut bits = if stuck { 1 << body.stuck_bit } else { 0u32 };
    // Nothing within reach: no sonar reads and BUMP is off, so the cones are not even turned.
    if nearby == 0 {
        return Percept(bits);
    }
    let frames = scratch.frames.turned(body, heading);
    let bounds = &mut scratch.nearby_bounds;
    bounds.clear();
    bounds.extend(scratch.nearby[..nearby].iter().map(Bounds::of));
    if let [first, second] = &frames.turned[..] {
        let readings = TurnedQuad::nearest_pair([first, second], bounds, position);
        bits |= readings[0].percept_bits(body, 0) | readings[1].percept_bits(body, 4);
    } else {
        for (quad_index, quad) in frames.turned.iter().enumerate() {
            bits |= quad.nearest(bounds, position).percept_bits(body, quad_index * 4);
        }
    }
    if touching > 0 {
        // BUMP looks from the robot's centre along its heading. Only the rectangles gathered as
        // within its reach can pass its first range test, which is the one made above.
        let bump = Cone {
            apex: position,
            axis: frames.turn,
            edges: frames.bump_edges,
            cos_half: body.bump_half_cos,
            sin_half: body.bump_half_sin,
            range: bump_reach,
        };
        if nearest_in_cone(&scratch.touching[..touching], &bump).is_some() {
            bits |= 1 << body.bump_bit;
        }
    }
    Percept(bits)
}

#[cfg(test)]
mod tests {
    use super::*;
    use subsume_dsl::robot::ProfileLibrary;

    /// The percept by its definition: every cone's scalar query over every static and box of
    /// the world, with no gathering, no lanes and no BUMP candidates.
    fn percept_by_definition(world: &World, body: &RobotBody, position: Point, heading: f32, boxes: &Boxes) -> u32 {
        let shapes: Vec<Aabb> = world
            .statics
            .iter()
            .copied()
            .chain(boxes.centers().iter().map(|center| world.box_shape(*center)))
            .collect();
        let turn = direction(heading);
        let mut bits = 0u32;
        for (unit, sonar) in body.sonars.iter().enumerate() {
            let cone = sonar_cone(body, sonar, position, turn);
            if let Some(bin) = sonar_reading(body, nearest_in_cone(&shapes, &cone)) {
                bits |= 1 << (unit * body.bins.len() + bin);
            }
        }
        let bump = Cone {
            apex: position,
            axis: turn,
            edges: [rotate(body.bump_edge_units[0], turn), rotate(body.bump_edge_units[1], turn)],
            cos_half: body.bump_half_cos,
            sin_half: body.bump_half_sin,
            range: body.radius + body.bump_range,
        };
        if nearest_in_cone(&shapes, &bump).is_some() {
            bits |= 1 << body.bump_bit;
        }
        bits
    }

    #[test]
    fn a_percept_is_every_cone_over_every_shape_of_the_world() {
        // A room with boxes in a cluster, so that steps see none, one or several shapes, and
        // BUMP feels walls, boxes and corners.
        let body = RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap());
        let mut text = String::from(
            "name = \"room\"\nunits = \"in\"\ncoverage_cell = 3.0\nbox_size = 12.0\n[arena]\nwidth = 200.0\n\
             height = 150.0\n[start]\nposition = [100.0, 75.0]\nheading = 0.0\n\
             [[obstacles]]\ncenter = [40.0, 110.0]\nsize = [10.0, 30.0]\n",
        );
        for (x, y) in [(120.0, 60.0), (134.0, 60.0), (127.0, 75.0), (150.0, 100.0), (60.0, 40.0)] {
            text.push_str(&format!("[[boxes]]\ncenter = [{x}, {y}]\n"));
        }
        let world = World::from_toml("room.toml", &text, &body).unwrap();
        let boxes = Boxes::at_start(&world);
        let mut scratch = SensingScratch::default();
        let (mut bumped, mut read) = (0, 0u32);
        for index in 0..6_000u32 {
            let heading = (index % 360) as f32 * 1.3f32.to_radians();
            let position = Point::new(8.0 + (index * 37 % 184) as f32 * 0.999, 8.0 + (index * 53 % 134) as f32 * 1.001);
            let percept = sense(&world, &body, position, heading, &boxes, false, &mut scratch);
            let expected = percept_by_definition(&world, &body, position, heading, &boxes);
            assert_eq!(percept.bits(), expected, "step {index} at {position:?}, heading {heading}");
            bumped += usize::from(percept.is_on(body.bump_bit));
            read |= percept.bits();
        }
        // The walk met every reading: each sonar bin and BUMP, many times for BUMP.
        assert!(bumped > 100, "{bumped}");
        assert_eq!(read.count_ones(), body.sonars.len() as u32 * body.bins.len() as u32 + 1);
    }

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
