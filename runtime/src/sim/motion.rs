//! Motion: turning in place, and the forward move that may push one box.
//!
//! A forward move sweeps the robot's disk along its heading. If the first thing it meets is a
//! box, the box is pushed by translation (boxes never rotate), as the world's contact model
//! says ([`BoxContact`]), until it meets a wall, an obstacle or another box; boxes do not push
//! boxes. The robot always drives along its heading; the move is blocked (STUCK) when it ends
//! short of the full step.

use crate::sim::boxes::Boxes;
use crate::sim::geometry::{contact_normal, disk_sweep, point_distance, rectangle_sweep, Point, Vector};
use crate::sim::world::{BoxContact, OffCentre, WallContact, World};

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
    /// How the pushed box moved (zero if it did not).
    pub(crate) box_shift: Vector,
    /// Where the robot met a wall it then slid along (`walls = "slide"`): its path bends
    /// there.
    pub(crate) corner: Option<Point>,
}

/// The way a box moves per unit of the robot's further advance, once the robot touches it at
/// `contact` (the robot's centre at first contact) while driving along `unit`.
fn box_motion(
    contact_model: BoxContact,
    off_centre: OffCentre,
    box_shape: &parry2d::bounding_volume::Aabb,
    contact: Point,
    unit: Vector,
    radius: f32,
) -> Vector {
    let BoxContact::Slip { friction } = contact_model else { return unit };
    // The contact normal, as parry's contact query between the robot's disk and the box gives it.
    let Some(normal) = contact_normal(box_shape, contact, radius, 2.0 * SKIN) else { return unit };
    let along = unit.dot(&normal);
    if along <= 0.0 {
        // Grazing the box without pressing into it: nothing to push.
        return Vector::zeros();
    }
    let tangent = unit - normal * along;
    let sideways = tangent.norm();
    let drift = match off_centre {
        OffCentre::Drift => off_centre_drift(box_shape, contact, normal, friction) * along,
        OffCentre::None => Vector::zeros(),
    };
    if sideways <= friction * along {
        // Inside the friction cone: the box sticks to the robot.
        return unit + drift;
    }
    // Outside it: the robot slides along the face; the box goes along the cone's edge, as far
    // along the normal as the robot advances into it.
    (normal + tangent / sideways * friction) * along + drift
}

/// The sideways motion of a box pushed off its centre, per inch it is pushed along its face's
/// normal (`off_centre = "drift"`): [MC91]'s "boxes tend to rotate if they are not pushed with
/// a force directed through their center of drag", for boxes that only translate ([M97]).
///
/// Quasi-static pushing of a square of side `a` on a uniform floor pressure (Mason; Lynch,
/// Maekawa and Tanie's ellipsoidal limit surface, whose constant is `c = m_max / f_max =
/// a (sqrt 2 + ln(1 + sqrt 2)) / 6 = 0.383 a`), pushed at a point `e` along the face from its
/// middle and `h = a / 2` from the centre: with the contact sticking, the centre moves sideways
/// by `e h / (c^2 + h^2)` per inch along the normal, away from the side pushed (the box turns
/// away from the pusher there); where that would take a push outside the friction cone the
/// contact slides and the ratio is the friction. The rotation itself is dropped, as [M97]'s
/// boxes do not rotate. A push on a corner, or through the middle, drifts nothing.
fn off_centre_drift(box_shape: &parry2d::bounding_volume::Aabb, robot: Point, normal: Vector, friction: f32) -> Vector {
    if normal.x != 0.0 && normal.y != 0.0 {
        return Vector::zeros();
    }
    let face = Vector::new(-normal.y, normal.x);
    let offset = (robot - box_shape.center()).dot(&face);
    let half = box_shape.half_extents();
    let (h, side) = if normal.x != 0.0 { (half.x, 2.0 * half.y) } else { (half.y, 2.0 * half.x) };
    let c = side * LIMIT_SURFACE_OF_A_SQUARE;
    let ratio = (offset.abs() * h / (c * c + h * h)).min(friction);
    -face * (offset.signum() * ratio)
}

/// `m_max / f_max` of a uniform square of side 1: `(sqrt 2 + ln(1 + sqrt 2)) / 6`.
const LIMIT_SURFACE_OF_A_SQUARE: f32 = 0.382_597_9;

/// Moves the robot (and maybe one box) forward by up to `length` along `unit`, its heading's
/// unit vector. `boxes` is updated in place.
pub(crate) fn forward(
    world: &World,
    radius: f32,
    position: &mut Point,
    unit: Vector,
    boxes: &mut Boxes,
    length: f32,
) -> ForwardMove {
    let start = *position;
    let mut free = length;
    // The static that stops the move first, if a static does.
    let mut blocker: Option<usize> = None;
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
            let stop = (t - SKIN).max(0.0);
            if stop < free {
                (free, blocker) = (stop, Some(*index as usize));
            }
        }
    }
    // The first box the disk meets is the one it may push (ties go to the lower index, the
    // world file's order); every other box it meets stops it short. Only the nearest other
    // contact matters, so the order in which the broad phase lists the boxes does not.
    let mut first_box: Option<(usize, f32)> = None;
    let mut other_contact = f32::INFINITY;
    let half_box = world.box_size / 2.0;
    boxes.near(start, radius + length + half_box + 1.0, |index, center| {
        let shape = world.box_shape(center);
        if shape.mins.x > swept.maxs.x + 1.0
            || shape.maxs.x < swept.mins.x - 1.0
            || shape.mins.y > swept.maxs.y + 1.0
            || shape.maxs.y < swept.mins.y - 1.0
        {
            return;
        }
        if let Some(t) = disk_sweep(&shape, start, unit, radius, length) {
            match first_box {
                Some((best_index, best)) if (t, index) >= (best, best_index) => other_contact = other_contact.min(t),
                Some((_, best)) => {
                    other_contact = other_contact.min(best);
                    first_box = Some((index, t));
                }
                None => first_box = Some((index, t)),
            }
        }
    });
    if other_contact.is_finite() && (other_contact - SKIN).max(0.0) < free {
        // A box the robot cannot push stops it first: nothing to slide along.
        (free, blocker) = ((other_contact - SKIN).max(0.0), None);
    }
    let mut result = ForwardMove::default();
    let advance = match first_box {
        Some((pushed, contact)) if (contact - SKIN).max(0.0) <= free => {
            let reach = (contact - SKIN).max(0.0);
            let wanted = length - reach;
            let box_shape = world.box_shape(boxes.centers()[pushed]);
            let per_advance =
                box_motion(world.contact, world.off_centre, &box_shape, start + unit * reach, unit, radius);
            let speed = per_advance.norm();
            // How far the robot can go on before the box it pushes meets something.
            let mut further = free.min(length) - reach;
            if speed > 0.0 {
                let heading = per_advance / speed;
                let mut box_free = wanted * speed;
                for index in world.index.near(boxes.centers()[pushed]) {
                    if let Some(t) = rectangle_sweep(&box_shape, &world.statics[*index as usize], heading, box_free) {
                        box_free = box_free.min((t - SKIN).max(0.0));
                    }
                }
                // Another box it can meet has its centre within a box's size and the travel. In
                // the boxes' order: the limit shrinks as they are met, and a box met just past
                // the shrunk limit does not count.
                let pushed_center = boxes.centers()[pushed];
                let limit = box_free;
                let met = boxes.hits_in_order(pushed_center, world.box_size + limit + 1.0, |other, center| {
                    (other != pushed).then(|| rectangle_sweep(&box_shape, &world.box_shape(center), heading, limit))?
                });
                for (_, t) in met {
                    if *t <= box_free {
                        box_free = box_free.min((t - SKIN).max(0.0));
                    }
                }
                // A box pinned against something does not creep: it moves a real distance or
                // not at all, and the robot behind it stops where the box stops.
                let box_free = if box_free < SHORTEST_MOVE { 0.0 } else { box_free };
                further = further.min(box_free / speed);
            }
            let mut shift = per_advance * further;
            if shift.norm() < SHORTEST_MOVE {
                shift = Vector::zeros();
                if speed > 0.0 {
                    further = 0.0;
                }
            }
            // The robot slides along the face, never into the box: should rounding at a corner
            // bring its disk into the moved box, it stops at the contact instead.
            let moved_box = world.box_shape(boxes.centers()[pushed] + shift);
            if point_distance(&moved_box, start + unit * (reach + further)) < radius {
                shift = Vector::zeros();
                further = 0.0;
            }
            if shift != Vector::zeros() {
                boxes.move_to(pushed, boxes.centers()[pushed] + shift);
            }
            result.touched_box = Some(pushed);
            result.box_shift = shift;
            reach + further
        }
        _ => free,
    };
    let advance = if advance < SHORTEST_MOVE { 0.0 } else { advance };
    *position = start + unit * advance;
    result.advance = advance;
    result.blocked = advance < length - 1e-3;
    if let (WallContact::Slide, Some(wall), true, None) = (world.walls, blocker, result.blocked, result.touched_box) {
        if let Some(slid) = slide_along(world, radius, *position, unit, boxes, &world.statics[wall], length - advance) {
            result.corner = Some(*position);
            *position += slid.shift;
            result.advance += slid.shift.norm();
            result.blocked = slid.cut_short;
        }
    }
    result
}

/// A slide along a wall: how the robot moved, and whether something cut the slide short.
struct Slide {
    shift: Vector,
    cut_short: bool,
}

/// `walls = "slide"`: the robot, stopped at `contact` against `wall` with `left` inches of its
/// step to go along `unit`, slides along the wall's face under Coulomb friction, as a pushed box
/// slides along the robot ([`box_motion`]): inside the friction cone around the face's normal
/// it does not slide (`None`); outside it, it goes along the face by `sin - friction x cos` of
/// the angle from the normal per inch left, stopping short of any other static or box (it
/// pushes nothing while sliding).
fn slide_along(
    world: &World,
    radius: f32,
    contact: Point,
    unit: Vector,
    boxes: &Boxes,
    wall: &parry2d::bounding_volume::Aabb,
    left: f32,
) -> Option<Slide> {
    let normal = contact_normal(wall, contact, radius, 2.0 * SKIN)?;
    let into = unit.dot(&normal);
    let tangent = unit - normal * into;
    let sideways = tangent.norm();
    let glide = sideways - world.wall_friction * into;
    if into <= 0.0 || glide <= 0.0 || sideways <= 0.0 {
        return None;
    }
    let along = tangent / sideways;
    let wanted = left * glide;
    let mut free = wanted;
    // The wall itself is among them: moving along its face, or away from its corner, the disk
    // never enters it.
    for index in world.index.near(contact) {
        if let Some(t) = disk_sweep(&world.statics[*index as usize], contact, along, radius, wanted) {
            free = free.min((t - SKIN).max(0.0));
        }
    }
    boxes.near(contact, radius + wanted + world.box_size / 2.0 + 1.0, |_, center| {
        if let Some(t) = disk_sweep(&world.box_shape(center), contact, along, radius, wanted) {
            free = free.min((t - SKIN).max(0.0));
        }
    });
    if free < SHORTEST_MOVE {
        return None;
    }
    Some(Slide { shift: along * free, cut_short: free < wanted - 1e-3 })
}
