//! Motion: turning in place, and the forward move that may push one box.
//!
//! A forward move sweeps the robot's disk along its heading. If the first thing it meets is a
//! box, the box is pushed along the heading by translation (boxes never rotate) until it meets
//! a wall, an obstacle or another box; boxes do not push boxes. The move is blocked (STUCK)
//! when the robot ends short of the full step.

use crate::sim::geometry::{direction, disk_sweep, rectangle_sweep, Point};
use crate::sim::world::World;

/// Gap kept between surfaces that stop against each other, so that float rounding can never
/// make them overlap. A hundredth of an inch is far below anything a sensor resolves.
pub const SKIN: f32 = 0.01;

/// The shortest displacement that counts as motion. Rounding leaves something resting against
/// a wall with a creep of a few millionths of an inch; that is no move, for the robot or a box.
const SHORTEST_MOVE: f32 = 1e-4;

/// What a forward move did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct ForwardMove {
    /// How far the robot's centre travelled.
    pub(crate) advance: f32,
    /// The robot ended short of the full step.
    pub(crate) blocked: bool,
    /// The box the robot came into contact with, if any.
    pub(crate) touched_box: Option<usize>,
    /// How far that box was pushed (zero if it did not move).
    pub(crate) box_shift: f32,
}

/// Moves the robot (and maybe one box) forward by up to `length`. `boxes` is updated in place.
pub(crate) fn forward(
    world: &World,
    radius: f32,
    position: &mut Point,
    heading: f32,
    boxes: &mut [Point],
    length: f32,
) -> ForwardMove {
    let unit = direction(heading);
    let start = *position;
    let mut free = length;
    // Only statics that meet the box around the swept disk can stop it.
    let end = start + unit * length;
    let swept = parry2d::bounding_volume::Aabb::new(
        Point::new(start.x.min(end.x) - radius, start.y.min(end.y) - radius),
        Point::new(start.x.max(end.x) + radius, start.y.max(end.y) + radius),
    );
    for index in world.index.near(start) {
        let shape = &world.statics[*index as usize];
        if shape.mins.x > swept.maxs.x
            || shape.maxs.x < swept.mins.x
            || shape.mins.y > swept.maxs.y
            || shape.maxs.y < swept.mins.y
        {
            continue;
        }
        if let Some(t) = disk_sweep(shape, start, unit, radius, length) {
            free = free.min((t - SKIN).max(0.0));
        }
    }
    let mut first_box: Option<(usize, f32)> = None;
    for (index, center) in boxes.iter().enumerate() {
        if let Some(t) = disk_sweep(&world.box_shape(*center), start, unit, radius, length) {
            if first_box.is_none_or(|(_, best)| t < best) {
                if let Some((_, previous)) = first_box {
                    free = free.min((previous - SKIN).max(0.0));
                }
                first_box = Some((index, t));
            } else {
                free = free.min((t - SKIN).max(0.0));
            }
        }
    }
    let mut result = ForwardMove::default();
    let advance = match first_box {
        Some((pushed, contact)) if (contact - SKIN).max(0.0) <= free => {
            let reach = (contact - SKIN).max(0.0);
            let wanted = length - reach;
            let box_shape = world.box_shape(boxes[pushed]);
            let mut box_free = wanted;
            for index in world.index.near(boxes[pushed]) {
                if let Some(t) = rectangle_sweep(&box_shape, &world.statics[*index as usize], unit, wanted) {
                    box_free = box_free.min((t - SKIN).max(0.0));
                }
            }
            for (other, center) in boxes.iter().enumerate() {
                if other != pushed {
                    if let Some(t) = rectangle_sweep(&box_shape, &world.box_shape(*center), unit, wanted) {
                        box_free = box_free.min((t - SKIN).max(0.0));
                    }
                }
            }
            // A box pinned against something does not creep: it moves a real distance or not at
            // all, and the robot behind it stops where the box stops.
            let box_free = if box_free < SHORTEST_MOVE { 0.0 } else { box_free };
            let advance = free.min(reach + box_free);
            let shift = (advance - reach).max(0.0);
            let shift = if shift < SHORTEST_MOVE { 0.0 } else { shift };
            boxes[pushed] += unit * shift;
            result.touched_box = Some(pushed);
            result.box_shift = shift;
            reach + shift
        }
        _ => free,
    };
    let advance = if advance < SHORTEST_MOVE { 0.0 } else { advance };
    *position = start + unit * advance;
    result.advance = advance;
    result.blocked = advance < length - 1e-3;
    result
}
