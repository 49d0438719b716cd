//! Hand-written geometric queries for the step loop, on parry2d's `Aabb` and nalgebra's
//! points. Everything in the world is an axis-aligned rectangle or the robot's disk, so these
//! closed forms replace parry's general per-shape dispatch where speed matters (a slab test
//! costs about a sixth of parry's per-shape ray cast here); parry itself checks world files and
//! is the oracle of the property tests below, which compare every closed form with parry's
//! general queries on random rectangles.

use nalgebra::{Point2, Vector2};
use parry2d::bounding_volume::Aabb;

pub type Point = Point2<f32>;
pub(crate) type Vector = Vector2<f32>;

/// The index, from 0 to `count - 1`, of the grid cell of side `cell` that holds `coordinate`
/// along one axis; coordinates off the grid go to its edge cells.
///
/// `max(0.0)` before the cast, not `floor()`: for a non-negative number the cast's truncation
/// is the floor, every negative number goes to cell 0 either way, and the x86-64 baseline has
/// no floor instruction (`floor()` is a library call, about 3% of a step). Cast to `u32`, whose
/// saturating conversion takes half the instructions of `usize`'s: the same cell for every grid
/// of fewer than 2^32 cells a side (a world's grids have at most a few million cells).
pub(crate) fn grid_cell(coordinate: f32, cell: f32, count: usize) -> usize {
    ((coordinate / cell).max(0.0) as u32 as usize).min(count - 1)
}

/// A rectangle from its centre and full size.
pub(crate) fn rectangle(center: Point, size: Vector) -> Aabb {
    Aabb::new(center - size / 2.0, center + size / 2.0)
}

/// The unit vector at `angle` radians, counter-clockwise from +x.
pub fn direction(angle: f32) -> Vector {
    Vector::new(angle.cos(), angle.sin())
}

/// `vector` turned by the angle whose unit vector is `by` (a complex multiplication). The cone
/// lanes turn the sonars' cones with the same products.
pub(crate) fn rotate(vector: Vector, by: Vector) -> Vector {
    Vector::new(vector.x * by.x - vector.y * by.y, vector.x * by.y + vector.y * by.x)
}

/// The nearest point of a rectangle to `point` (the point itself when inside).
pub(crate) fn closest_point(rectangle: &Aabb, point: Point) -> Point {
    Point::new(
        clamp_unchecked(point.x, rectangle.mins.x, rectangle.maxs.x),
        clamp_unchecked(point.y, rectangle.mins.y, rectangle.maxs.y),
    )
}

/// `value.clamp(low, high)` without its check that `low <= high` (which every rectangle's
/// bounds are): the check was two compares and branches per call, and sensing makes one call
/// per shape near the robot (and the scalar cone loop, one per cone and shape). The same
/// result, NaN included.
#[inline]
fn clamp_unchecked(value: f32, low: f32, high: f32) -> f32 {
    if value < low {
        low
    } else if value > high {
        high
    } else {
        value
    }
}

/// Distance from a point to a rectangle, zero inside.
pub fn point_distance(rectangle: &Aabb, point: Point) -> f32 {
    (closest_point(rectangle, point) - point).norm()
}

/// Slab test: the smallest `t >= 0` with `origin + t * unit` inside the rectangle, if the ray
/// meets it at all. Zero when the origin is inside.
pub(crate) fn ray_entry(rectangle: &Aabb, origin: Point, unit: Vector) -> Option<f32> {
    let mut t_in = 0.0f32;
    let mut t_out = f32::INFINITY;
    for axis in 0..2 {
        let (o, d, lo, hi) = (origin[axis], unit[axis], rectangle.mins[axis], rectangle.maxs[axis]);
        if d.abs() < 1e-12 {
            if o < lo || o > hi {
                return None;
            }
        } else {
            let inverse = 1.0 / d;
            let (mut t1, mut t2) = ((lo - o) * inverse, (hi - o) * inverse);
            if t1 > t2 {
                std::mem::swap(&mut t1, &mut t2);
            }
            // Comparisons rather than `f32::max` and `min`, whose care for NaN costs a handful of
            // instructions each: no time here is NaN (the inverse is finite, at most 1e12).
            if t1 > t_in {
                t_in = t1;
            }
            if t2 < t_out {
                t_out = t2;
            }
        }
    }
    (t_in <= t_out).then_some(t_in)
}

/// The distance from `apex` to the nearest point of `rectangle` inside the cone of half-angle
/// `cos_half` (as its cosine, below 1) around `axis`, if any point lies inside; `nearest` is the
/// offset from the apex to the rectangle's closest point (sensing computes it to cull by range
/// first).
///
/// Exact for a convex rectangle and a cone narrower than a half-plane: if the rectangle's
/// nearest point to the apex lies in the cone, that is the answer; otherwise the nearest point
/// of the intersection lies on one of the cone's two edge rays, where a slab test finds it.
/// Sensing runs these stages ([`nearest_point_in_cone`], [`off_axis_beyond`], then
/// [`cone_distance_off_axis`]) in [`nearest_in_cone`] for BUMP, and four sonars at a time in
/// `cone_lanes`, which is tested bit for bit against [`nearest_in_cone`]; this composition is
/// what the tests check against parry.
#[cfg(test)]
pub(crate) fn cone_distance_given_nearest(
    rectangle: &Aabb,
    apex: Point,
    nearest: Vector,
    axis: Vector,
    edges: [Vector; 2],
    cos_half: f32,
) -> Option<f32> {
    let squared = nearest.norm_squared();
    if squared <= 1e-12 {
        return Some(0.0);
    }
    if nearest_point_in_cone(nearest, squared, axis, cos_half) {
        return Some(squared.sqrt());
    }
    cone_distance_off_axis(rectangle, apex, axis, edges)
}

/// Whether the rectangle's nearest point, at offset `nearest` (of squared length `squared`)
/// from the apex, lies in the cone: then its distance is the cone's answer for the rectangle.
#[inline]
pub(crate) fn nearest_point_in_cone(nearest: Vector, squared: f32, axis: Vector, cos_half: f32) -> bool {
    // A small tolerance keeps an object exactly on the cone's edge inside it. Compared squared,
    // so that the square root is taken only for a point that is in the cone.
    let along = nearest.dot(&axis);
    let cos = cos_half - 1e-6;
    along >= 0.0 && along * along >= cos * cos * squared
}

/// Whether a rectangle whose nearest point lies outside the cone has no point inside the cone
/// nearer than `limit`, judged from that nearest point alone (offset `nearest` from the apex,
/// of squared length `squared`): then sensing skips [`cone_distance_off_axis`], whose
/// answer could not be taken. Conservative: `true` only when that answer is `None` or at least
/// `limit`, so skipping it changes no reading.
///
/// Why it holds: the rectangle is convex and `n = nearest` its nearest point to the apex, so
/// every point `p` of it has `p . n >= |n|^2`. A point in the cone is within the half-angle `h`
/// of the axis, so its angle to `n` is at least `t - h`, where `t` is the angle of `n` to the
/// axis; then `|n|^2 <= p . n <= |p| |n| cos(t - h)`, and `|p| >= |n|^2 / k` with
/// `k = |n| cos(t - h) = along cos(h) + across sin(h)` (no point at all when `k <= 0`). For a
/// wall beside the robot the bound is the exact distance along the cone's edge, which is why it
/// removes most rectangles that reach the off-axis test: two of three on the original map, and
/// it never rejected one that was seen (obelix6, 100,000 moves on every built-in map). The
/// margin, `1e-4 (|along| + across)` added to `k`, is a thousand times the rounding of the
/// edges' directions (about 1e-7 radians) and of `k` itself, so that the float ray casts it
/// stands for can never come out nearer than the bound.
#[inline]
pub(crate) fn off_axis_beyond(
    nearest: Vector,
    squared: f32,
    axis: Vector,
    cos_half: f32,
    sin_half: f32,
    limit: f32,
) -> bool {
    let along = nearest.dot(&axis);
    let across = (nearest.x * axis.y - nearest.y * axis.x).abs();
    let reach = along * cos_half + across * sin_half + 1e-4 * (along.abs() + across);
    squared >= limit * reach
}

/// The cone's answer for a rectangle whose nearest point lies outside the cone: the nearest
/// point of their intersection, which lies on one of the cone's two edge rays.
pub(crate) fn cone_distance_off_axis(rectangle: &Aabb, apex: Point, axis: Vector, edges: [Vector; 2]) -> Option<f32> {
    // A rectangle wholly behind the apex, or wholly outside one edge, is not in the cone: a
    // separating-line test on its corners, much cheaper than the two ray casts below. The
    // corners side by side, and every test made of every corner without stopping at the first
    // that fails, so that the compiler makes each test four lanes of one instruction.
    let (low_x, high_x) = (rectangle.mins.x - apex.x, rectangle.maxs.x - apex.x);
    let (low_y, high_y) = (rectangle.mins.y - apex.y, rectangle.maxs.y - apex.y);
    let xs = [low_x, high_x, low_x, high_x];
    let ys = [low_y, high_y, high_y, low_y];
    let (mut behind, mut beyond_first, mut beyond_second) = (true, true, true);
    for corner in 0..4 {
        // The same products, in the same order, as `Vector::dot` and a cross product.
        behind &= xs[corner] * axis.x + ys[corner] * axis.y < 0.0;
        beyond_first &= edges[0].x * ys[corner] - edges[0].y * xs[corner] > 1e-6;
        beyond_second &= edges[1].x * ys[corner] - edges[1].y * xs[corner] < -1e-6;
    }
    if behind || beyond_first || beyond_second {
        return None;
    }
    let left = ray_entry(rectangle, apex, edges[0]);
    let right = ray_entry(rectangle, apex, edges[1]);
    match (left, right) {
        (Some(a), Some(b)) => Some(if b < a { b } else { a }),
        (Some(a), None) | (None, Some(a)) => Some(a),
        (None, None) => None,
    }
}

/// A cone by its apex, axis and edge rays (unit vectors), its half-angle's cosine and sine, and
/// its reach from the apex.
pub(crate) struct Cone {
    pub(crate) apex: Point,
    pub(crate) axis: Vector,
    pub(crate) edges: [Vector; 2],
    pub(crate) cos_half: f32,
    pub(crate) sin_half: f32,
    pub(crate) range: f32,
}

/// The nearest surface inside `cone` among `shapes`, if nearer than its range: the least
/// distance found, so it does not depend on the order of the shapes. BUMP's query (one cone and
/// rarely more than a shape), and the specification the sonars' lanes in `cone_lanes` are
/// tested against bit for bit: a rectangle is skipped when its nearest point is beyond the
/// nearest distance so far, ruled out by [`off_axis_beyond`] when that point misses the cone,
/// and taken only when nearer than the nearest so far.
pub(crate) fn nearest_in_cone(shapes: &[Aabb], cone: &Cone) -> Option<f32> {
    let mut best: Option<f32> = None;
    // The nearest distance so far (the range until something is found), and its square.
    let (mut limit, mut limit_squared) = (cone.range, cone.range * cone.range);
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
            cone_distance_off_axis(shape, cone.apex, cone.axis, cone.edges)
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

/// How far a disk of `radius` at `center` can travel along `unit` before touching
/// `rectangle`: the entry time of the centre's ray into the rectangle grown by the radius
/// (a rounded rectangle). `None` when it never touches within `limit`.
pub(crate) fn disk_sweep(rectangle: &Aabb, center: Point, unit: Vector, radius: f32, limit: f32) -> Option<f32> {
    let wide = Aabb::new(rectangle.mins - Vector::new(radius, 0.0), rectangle.maxs + Vector::new(radius, 0.0));
    let tall = Aabb::new(rectangle.mins - Vector::new(0.0, radius), rectangle.maxs + Vector::new(0.0, radius));
    let mut best: Option<f32> = None;
    let mut consider = |t: Option<f32>| {
        if let Some(t) = t {
            if t <= limit && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        }
    };
    consider(ray_entry(&wide, center, unit));
    consider(ray_entry(&tall, center, unit));
    for corner in [
        rectangle.mins,
        rectangle.maxs,
        Point::new(rectangle.mins.x, rectangle.maxs.y),
        Point::new(rectangle.maxs.x, rectangle.mins.y),
    ] {
        consider(ray_circle(center, unit, corner, radius));
    }
    best
}

/// The unit normal from a disk's centre towards `rectangle` where they touch, if the disk of
/// `radius` at `center` is within `margin` of it (its gap, distance minus radius, at most
/// `margin`). `None` too when the centre is inside the rectangle or on its boundary, which a
/// robot's disk never is: it never overlaps a box.
///
/// This is parry's disk-against-convex-shape contact (`parry2d::query::contact`, a `Ball`
/// against a `Cuboid`) written out for its one case here, a centre outside: the same IEEE
/// operations in the same order on the box's local frame, so the same normal, bit for bit but
/// perhaps for the sign of a zero (a test checks it against parry), without the general query's
/// dispatch, isometries and feature search.
pub(crate) fn contact_normal(rectangle: &Aabb, center: Point, radius: f32, margin: f32) -> Option<Vector> {
    let half = rectangle.half_extents();
    let local = center - rectangle.center();
    // The centre projected onto the box: moved in along each axis by how far it lies outside.
    let below = -half - local;
    let above = local - half;
    let shift = below.sup(&Vector::zeros()) - above.sup(&Vector::zeros());
    let towards = (local + shift) - local;
    let squared = towards.norm_squared();
    if squared <= f32::EPSILON * f32::EPSILON {
        return None;
    }
    let length = squared.sqrt();
    (length - radius <= margin).then(|| towards / length)
}

/// How far a rectangle can translate along `unit` before touching `obstacle`.
pub(crate) fn rectangle_sweep(moving: &Aabb, obstacle: &Aabb, unit: Vector, limit: f32) -> Option<f32> {
    let half = moving.half_extents();
    let grown = Aabb::new(obstacle.mins - half, obstacle.maxs + half);
    ray_entry(&grown, moving.center(), unit).filter(|t| *t <= limit)
}

/// Entry time of a ray into a circle, zero when the origin is inside.
fn ray_circle(origin: Point, unit: Vector, center: Point, radius: f32) -> Option<f32> {
    let offset = origin - center;
    let c = offset.norm_squared() - radius * radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    let b = offset.dot(&unit);
    if b > 0.0 {
        return None;
    }
    let discriminant = b * b - c;
    (discriminant >= 0.0).then(|| (-b - discriminant.sqrt()).max(0.0))
}

/// Whether a disk of `radius` swept from `from` to `to` (a capsule) overlaps `rectangle`'s interior.
pub(crate) fn capsule_overlaps(rectangle: &Aabb, from: Point, to: Point, radius: f32) -> bool {
    segment_distance(rectangle, from, to) < radius
}

/// Distance between a segment and a rectangle, zero when they meet.
pub(crate) fn segment_distance(rectangle: &Aabb, from: Point, to: Point) -> f32 {
    let span = to - from;
    let length = span.norm();
    if length > 0.0 {
        if let Some(t) = ray_entry(rectangle, from, span / length) {
            if t <= length {
                return 0.0;
            }
        }
    }
    let mut best = point_distance(rectangle, from).min(point_distance(rectangle, to));
    for corner in [
        rectangle.mins,
        rectangle.maxs,
        Point::new(rectangle.mins.x, rectangle.maxs.y),
        Point::new(rectangle.maxs.x, rectangle.mins.y),
    ] {
        let t = if length > 0.0 { ((corner - from).dot(&span) / (length * length)).clamp(0.0, 1.0) } else { 0.0 };
        best = best.min((from + span * t - corner).norm());
    }
    best
}

/// Whether two rectangles' interiors overlap (touching edges do not count).
pub fn rectangles_overlap(a: &Aabb, b: &Aabb) -> bool {
    a.mins.x < b.maxs.x && b.mins.x < a.maxs.x && a.mins.y < b.maxs.y && b.mins.y < a.maxs.y
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d::math::{Isometry, Vector as ParryVector};
    use parry2d::query::{cast_shapes, PointQuery, Ray, RayCast, ShapeCastOptions};
    use parry2d::shape::{Ball, Cuboid, Segment};
    use parry2d::transformation::convex_polygons_intersection_points;
    use proptest::prelude::*;

    /// The cone query with the nearest point computed here.
    fn cone_distance(rectangle: &Aabb, apex: Point, axis: Vector, edges: [Vector; 2], cos_half: f32) -> Option<f32> {
        let nearest = closest_point(rectangle, apex) - apex;
        cone_distance_given_nearest(rectangle, apex, nearest, axis, edges, cos_half)
    }

    /// A rectangle as parry's cuboid and its pose.
    fn parry_cuboid(rectangle: &Aabb) -> (Cuboid, Isometry<f32>) {
        (Cuboid::new(rectangle.half_extents()), Isometry::translation(rectangle.center().x, rectangle.center().y))
    }

    fn arbitrary_rectangle() -> impl Strategy<Value = Aabb> {
        (-60.0f32..60.0, -60.0f32..60.0, 0.5f32..30.0, 0.5f32..30.0)
            .prop_map(|(x, y, w, h)| Aabb::new(Point::new(x, y), Point::new(x + w, y + h)))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn point_distance_agrees_with_parry(rectangle in arbitrary_rectangle(), x in -100.0f32..100.0, y in -100.0f32..100.0) {
            let (cuboid, pose) = parry_cuboid(&rectangle);
            let oracle = cuboid.distance_to_point(&pose, &Point::new(x, y), true);
            prop_assert!((point_distance(&rectangle, Point::new(x, y)) - oracle).abs() < 1e-3);
        }

        #[test]
        fn ray_entry_agrees_with_parry(rectangle in arbitrary_rectangle(), x in -100.0f32..100.0, y in -100.0f32..100.0, angle in 0.0f32..std::f32::consts::TAU) {
            let (cuboid, pose) = parry_cuboid(&rectangle);
            let unit = direction(angle);
            let oracle = cuboid.cast_ray(&pose, &Ray::new(Point::new(x, y), unit), f32::MAX, true);
            match (ray_entry(&rectangle, Point::new(x, y), unit), oracle) {
                (Some(ours), Some(parry)) => prop_assert!((ours - parry).abs() < 1e-2, "{} vs {}", ours, parry),
                (None, None) => {}
                // A ray grazing a corner may be a hit for one and a miss for the other.
                (ours, parry) => {
                    let grazing = |t: f32| point_distance(&rectangle, Point::new(x, y) + unit * t) < 1e-2;
                    prop_assert!(ours.or(parry).is_some_and(grazing), "{:?} vs {:?}", ours, parry);
                }
            }
        }

        #[test]
        fn contact_normal_is_parrys_bit_for_bit(rectangle in arbitrary_rectangle(), x in -100.0f32..100.0, y in -100.0f32..100.0, radius in 1.0f32..12.0, margin in 0.0f32..40.0) {
            let center = Point::new(x, y);
            prop_assume!(point_distance(&rectangle, center) > 0.0);
            let (cuboid, pose) = parry_cuboid(&rectangle);
            let parry = parry2d::query::contact(&Isometry::translation(x, y), &Ball::new(radius), &pose, &cuboid, margin)
                .expect("ball against cuboid is supported")
                .map(|found| found.normal1.into_inner());
            // `==` takes the two zeros for one: only a zero's sign may differ.
            prop_assert_eq!(contact_normal(&rectangle, center, radius, margin), parry);
        }

        #[test]
        fn contact_normal_is_parrys_at_the_contacts_a_push_makes(rectangle in arbitrary_rectangle(), angle in 0.0f32..std::f32::consts::TAU, along in -1.0f32..1.0, radius in 1.0f32..12.0) {
            // A disk just off a face or a corner, where a push finds it (a skin's width away).
            let unit = direction(angle);
            let start = rectangle.center() + Vector::new(rectangle.half_extents().x * along, rectangle.half_extents().y * along) - unit * 200.0;
            let Some(t) = disk_sweep(&rectangle, start, unit, radius, 400.0) else { return Ok(()) };
            let center = start + unit * (t - 0.01);
            let (cuboid, pose) = parry_cuboid(&rectangle);
            let parry = parry2d::query::contact(&Isometry::translation(center.x, center.y), &Ball::new(radius), &pose, &cuboid, 0.02)
                .expect("ball against cuboid is supported")
                .map(|found| found.normal1.into_inner());
            prop_assert_eq!(contact_normal(&rectangle, center, radius, 0.02), parry);
        }

        #[test]
        fn disk_sweep_agrees_with_parry(rectangle in arbitrary_rectangle(), x in -100.0f32..100.0, y in -100.0f32..100.0, angle in 0.0f32..std::f32::consts::TAU, radius in 1.0f32..12.0) {
            let center = Point::new(x, y);
            prop_assume!(point_distance(&rectangle, center) > radius + 1e-2);
            let (cuboid, pose) = parry_cuboid(&rectangle);
            let unit = direction(angle);
            let limit = 80.0;
            let options = ShapeCastOptions { max_time_of_impact: limit, ..ShapeCastOptions::default() };
            let oracle = cast_shapes(&Isometry::translation(x, y), &ParryVector::new(unit.x, unit.y), &Ball::new(radius), &pose, &ParryVector::zeros(), &cuboid, options)
                .expect("ball against cuboid is supported")
                .map(|hit| hit.time_of_impact);
            match (disk_sweep(&rectangle, center, unit, radius, limit), oracle) {
                // parry's shape cast converges to within a few hundredths; the contact itself is
                // checked exactly with parry's point distance.
                (Some(ours), Some(parry)) => {
                    prop_assert!((ours - parry).abs() < 5e-2, "{} vs {}", ours, parry);
                    let gap = cuboid.distance_to_point(&pose, &(center + unit * ours), true);
                    prop_assert!((gap - radius).abs() < 1e-3, "the disk at {} is {} from the rectangle", ours, gap);
                }
                (None, None) => {}
                (ours, parry) => {
                    // Only a grazing contact may differ: the disk then passes within a hair.
                    let t = ours.or(parry).unwrap_or(0.0);
                    prop_assert!((point_distance(&rectangle, center + unit * t) - radius).abs() < 1e-2, "{:?} vs {:?}", ours, parry);
                }
            }
        }

        #[test]
        fn cone_distance_agrees_with_parry_on_the_clipped_rectangle(rectangle in arbitrary_rectangle(), angle in 0.0f32..std::f32::consts::TAU, half_deg in 5.0f32..40.0) {
            // The cone as a triangle (exact within the 230 in it reaches at 40 degrees; every
            // rectangle here lies within 130 in of the apex), clipped
            // against the rectangle by parry; the nearest point of that polygon is the oracle.
            let (half, axis) = (half_deg.to_radians(), direction(angle));
            let edges = [rotate(direction(half), axis), rotate(direction(-half), axis)];
            let apex = Point::origin();
            let reach = 300.0;
            let triangle = [apex, apex + edges[1] * reach, apex + edges[0] * reach];
            let corners = [rectangle.mins, Point::new(rectangle.maxs.x, rectangle.mins.y), rectangle.maxs, Point::new(rectangle.mins.x, rectangle.maxs.y)];
            let mut clipped = Vec::new();
            convex_polygons_intersection_points(&triangle, &corners, &mut clipped);
            // The apex is a corner of the triangle, outside the clipped polygon unless on it, so
            // the polygon's nearest point lies on one of its edges.
            let oracle = (clipped.len() >= 3).then(|| {
                (0..clipped.len())
                    .map(|index| {
                        let edge = Segment::new(clipped[index], clipped[(index + 1) % clipped.len()]);
                        edge.distance_to_point(&Isometry::identity(), &apex, true)
                    })
                    .fold(f32::INFINITY, f32::min)
            });
            match (cone_distance(&rectangle, apex, axis, edges, half.cos()), oracle) {
                (Some(ours), Some(parry)) => prop_assert!((ours - parry).abs() < 2e-2, "{} vs {}", ours, parry),
                (None, None) => {}
                // A sliver of a corner on an edge ray is in the cone for one and degenerate for
                // the other; the point found must then lie on the cone's boundary.
                (Some(ours), None) => {
                    let on_edge = edges.iter().any(|edge| point_distance(&rectangle, apex + edge * ours) < 1e-2);
                    prop_assert!(on_edge || point_distance(&rectangle, apex) < 1e-2, "{} vs none", ours);
                }
                (None, Some(parry)) => prop_assert!(false, "missed a rectangle parry sees at {}", parry),
            }
        }

        #[test]
        fn the_off_axis_bound_never_rules_out_a_rectangle_the_cone_sees_within_the_limit(rectangle in arbitrary_rectangle(), angle in 0.0f32..std::f32::consts::TAU, half_deg in 1.0f32..89.0, limit in 0.5f32..150.0) {
            let (half, axis) = (half_deg.to_radians(), direction(angle));
            let edges = [rotate(direction(half), axis), rotate(direction(-half), axis)];
            let apex = Point::origin();
            let nearest = closest_point(&rectangle, apex) - apex;
            let squared = nearest.norm_squared();
            prop_assume!(squared > 1e-12 && !nearest_point_in_cone(nearest, squared, axis, half.cos()));
            if off_axis_beyond(nearest, squared, axis, half.cos(), half.sin(), limit) {
                let seen = cone_distance_off_axis(&rectangle, apex, axis, edges);
                prop_assert!(seen.is_none_or(|distance| distance >= limit), "ruled out a rectangle seen at {:?} within {}", seen, limit);
            }
        }
    }

    #[test]
    fn the_off_axis_bound_is_the_edge_hit_of_a_wall_beside_the_cone() {
        // A long wall parallel to the axis, `gap` to its left: the cone's left edge meets it at
        // `gap / sin(half)`, 17.3 in for a gap of 3 in and 34.6 in for 6 in (a 10 degree half).
        let (half, axis) = (10f32.to_radians(), Vector::x());
        let edges = [direction(half), direction(-half)];
        for (gap, ruled_out) in [(3.0f32, false), (6.0, true)] {
            let wall = Aabb::new(Point::new(-50.0, gap), Point::new(200.0, gap + 1.0));
            let nearest = closest_point(&wall, Point::origin()) - Point::origin();
            let squared = nearest.norm_squared();
            assert!(!nearest_point_in_cone(nearest, squared, axis, half.cos()));
            assert_eq!(off_axis_beyond(nearest, squared, axis, half.cos(), half.sin(), 30.0), ruled_out, "gap {gap}");
            let seen = cone_distance_off_axis(&wall, Point::origin(), axis, edges).unwrap();
            assert!((seen - gap / half.sin()).abs() < 1e-3, "{seen}");
        }
        // Behind the apex the bound rules a rectangle out at any range.
        let behind = Aabb::new(Point::new(-20.0, -5.0), Point::new(-10.0, 5.0));
        let nearest = closest_point(&behind, Point::origin()) - Point::origin();
        assert!(off_axis_beyond(nearest, nearest.norm_squared(), axis, half.cos(), half.sin(), 1e6));
    }

    fn unit_square_at(x: f32, y: f32) -> Aabb {
        Aabb::new(Point::new(x, y), Point::new(x + 1.0, y + 1.0))
    }

    #[test]
    fn ray_entry_finds_the_near_face() {
        let square = unit_square_at(5.0, -0.5);
        assert_eq!(ray_entry(&square, Point::origin(), Vector::x()), Some(5.0));
        assert_eq!(ray_entry(&square, Point::origin(), -Vector::x()), None);
        assert_eq!(ray_entry(&square, Point::new(5.5, 0.0), Vector::x()), Some(0.0));
    }

    #[test]
    fn disk_sweep_stops_at_contact_including_corners() {
        let square = unit_square_at(10.0, 0.0);
        let t = disk_sweep(&square, Point::new(0.0, 0.5), Vector::x(), 2.0, 100.0).unwrap();
        assert!((t - 8.0).abs() < 1e-5);
        // Passing just above the corner (1, 1) at height 1 + 1.5: the disk of radius 2 clips it.
        let t = disk_sweep(&square, Point::new(0.0, 2.5), Vector::x(), 2.0, 100.0).unwrap();
        let expected = 10.0 - (4.0f32 - 1.5 * 1.5).sqrt();
        assert!((t - expected).abs() < 1e-4, "{t} vs {expected}");
        assert_eq!(disk_sweep(&square, Point::new(0.0, 3.5), Vector::x(), 2.0, 100.0), None);
        assert_eq!(disk_sweep(&square, Point::new(0.0, 0.5), Vector::x(), 2.0, 5.0), None);
    }

    #[test]
    fn cone_distance_sees_the_edge_and_not_beyond() {
        let half = 10f32.to_radians();
        let axis = Vector::x();
        let edges = [direction(half), direction(-half)];
        // A thin wall whose lower end sits exactly on the upper edge ray at x = 20.
        let edge_y = 20.0 * half.tan();
        let on_edge = Aabb::new(Point::new(20.0, edge_y), Point::new(21.0, edge_y + 5.0));
        let seen = cone_distance(&on_edge, Point::origin(), axis, edges, half.cos()).unwrap();
        assert!((seen - 20.0 / half.cos()).abs() < 1e-3);
        let outside = Aabb::new(Point::new(20.0, edge_y + 0.1), Point::new(20.3, edge_y + 5.0));
        assert_eq!(cone_distance(&outside, Point::origin(), axis, edges, half.cos()), None);
        let ahead = unit_square_at(12.0, -0.5);
        assert_eq!(cone_distance(&ahead, Point::origin(), axis, edges, half.cos()), Some(12.0));
    }

    #[test]
    fn segment_distance_measures_the_gap() {
        let square = unit_square_at(0.0, 0.0);
        assert_eq!(segment_distance(&square, Point::new(-1.0, 0.5), Point::new(2.0, 0.5)), 0.0);
        let gap = segment_distance(&square, Point::new(-1.0, 3.0), Point::new(2.0, 3.0));
        assert!((gap - 2.0).abs() < 1e-6);
    }
}
