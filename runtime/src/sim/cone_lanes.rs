//! The sonars' cones four to a SIMD vector (`wide::f32x4`: SSE2 on x86-64, NEON on aarch64,
//! plain arrays elsewhere): each cone's nearest hit among the rectangles near the robot, in one
//! pass over them for every four cones.
//!
//! Lane for lane, the arithmetic is the scalar cone query [`geometry::nearest_in_cone`] (the
//! rectangle's nearest point, the cone test, the off-axis bound, the two edge rays), the same
//! operations in the same order on the same constants, and a lane takes a rectangle's distance
//! exactly when the scalar loop would (the same range test against the same running limit): so
//! every reading is the same bits, on every target, since each operation is an IEEE one with
//! one rounding (no fused multiply-add). Where a minimum or maximum stands for a comparison, it
//! gives the same number but perhaps for the sign of a zero, which nothing after it can see.
//! What differs is the control flow: a lane computes every stage and keeps the one the scalar
//! branches would take, and a stage is skipped only when no lane of the four needs it. The
//! tests compare the lanes with the scalar loop bit for bit.
//!
//! Why: a step tested every nearby rectangle against each of nine cones with branches that
//! depend on the data, which cost a room of a hundred boxes (four rectangles within reach, 37
//! rectangle-cone pairs a step) more than twice what an almost empty room costs. BUMP, whose
//! short reach sees a rectangle on few steps, stays scalar.
//!
//! [`geometry::nearest_in_cone`]: crate::sim::geometry::nearest_in_cone

use crate::sim::body::{RobotBody, SonarMount};
use crate::sim::geometry::{Point, Vector};
use parry2d::bounding_volume::Aabb;
use wide::{f32x4, CmpGe, CmpGt, CmpLe, CmpLt};

/// What a lane holds instead of a distance when a rectangle is not in its cone.
const NOWHERE: f32x4 = f32x4::new([f32::INFINITY; 4]);

/// Four sonars' cones at heading zero, lane by lane, as a body's profile makes them. A lane
/// past the body's sonars has range zero and so never reads anything.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ConeQuad {
    /// The apex's direction from the robot's centre (the apex is `radius` along it).
    mount_x: f32x4,
    mount_y: f32x4,
    axis_x: f32x4,
    axis_y: f32x4,
    /// The two edge rays' directions.
    edge_x: [f32x4; 2],
    edge_y: [f32x4; 2],
    radius: f32x4,
    reach: ConeReach,
}

/// What a heading does not change of four cones, lane by lane: their half-angle and reach.
#[derive(Debug, Clone, Copy)]
struct ConeReach {
    cos_half: f32x4,
    sin_half: f32x4,
    /// `(cos_half - 1e-6)^2`: the cone test's tolerance, as the scalar test squares it.
    cos_squared: f32x4,
    /// Each cone's reach from its apex, and its square: a lane's limit before any hit.
    range: f32x4,
    range_squared: f32x4,
}

/// Four cones turned to one heading: what [`TurnedQuad::nearest`] tests rectangles against.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TurnedQuad {
    offset_x: f32x4,
    offset_y: f32x4,
    axis_x: f32x4,
    axis_y: f32x4,
    edge_x: [f32x4; 2],
    edge_y: [f32x4; 2],
    /// The edge components' reciprocals, zero where a component is below 1e-12 in size: the
    /// ray is then parallel to that axis, which `parallel_*` marks.
    inverse_x: [f32x4; 2],
    inverse_y: [f32x4; 2],
    parallel_x: [f32x4; 2],
    parallel_y: [f32x4; 2],
    /// Some lane's edge is parallel to an axis.
    any_parallel: bool,
    reach: ConeReach,
}

impl ConeQuad {
    /// A body's sonars four to a quad, in order, then unused lanes.
    pub(crate) fn for_body(body: &RobotBody) -> impl Iterator<Item = ConeQuad> + '_ {
        (0..body.sonars.len().div_ceil(4)).map(|quad| ConeQuad::lanes(body, quad * 4))
    }

    fn lanes(body: &RobotBody, first: usize) -> ConeQuad {
        let sonars: [Option<&SonarMount>; 4] = std::array::from_fn(|lane| body.sonars.get(first + lane));
        let lane = |value: &dyn Fn(&SonarMount) -> f32, unused: f32| {
            f32x4::new(std::array::from_fn(|index| sonars[index].map_or(unused, value)))
        };
        // An unused lane: a unit axis and edges (no division by zero), and no range.
        let tolerant = body.cone_half_cos - 1e-6;
        let range = body.sonar_range();
        let sonar_lane = |value: f32| lane(&|_| value, 0.0);
        ConeQuad {
            mount_x: lane(&|sonar| sonar.mount_unit.x, 0.0),
            mount_y: lane(&|sonar| sonar.mount_unit.y, 0.0),
            axis_x: lane(&|sonar| sonar.axis_unit.x, 1.0),
            axis_y: lane(&|sonar| sonar.axis_unit.y, 0.0),
            edge_x: [lane(&|sonar| sonar.edge_units[0].x, 1.0), lane(&|sonar| sonar.edge_units[1].x, 1.0)],
            edge_y: [lane(&|sonar| sonar.edge_units[0].y, 0.0), lane(&|sonar| sonar.edge_units[1].y, 0.0)],
            radius: f32x4::splat(body.radius),
            reach: ConeReach {
                cos_half: sonar_lane(body.cone_half_cos),
                sin_half: sonar_lane(body.cone_half_sin),
                cos_squared: sonar_lane(tolerant * tolerant),
                range: sonar_lane(range),
                range_squared: sonar_lane(range * range),
            },
        }
    }

    /// These cones turned to the heading whose unit vector is `turn`: the same products as
    /// `geometry::rotate`, and the apex offset as `rotate(mount, turn) * radius`.
    pub(crate) fn turned(&self, turn: Vector) -> TurnedQuad {
        let (by_x, by_y) = (f32x4::splat(turn.x), f32x4::splat(turn.y));
        let rotate = |x: f32x4, y: f32x4| (x * by_x - y * by_y, x * by_y + y * by_x);
        let (mount_x, mount_y) = rotate(self.mount_x, self.mount_y);
        let (axis_x, axis_y) = rotate(self.axis_x, self.axis_y);
        let edges = [rotate(self.edge_x[0], self.edge_y[0]), rotate(self.edge_x[1], self.edge_y[1])];
        let edge_x = [edges[0].0, edges[1].0];
        let edge_y = [edges[0].1, edges[1].1];
        let tiny = f32x4::splat(1e-12);
        let parallel = |component: f32x4| component.abs().cmp_lt(tiny);
        let inverse = |component: f32x4| parallel(component).blend(f32x4::ZERO, f32x4::ONE / component);
        let parallel_x = [parallel(edge_x[0]), parallel(edge_x[1])];
        let parallel_y = [parallel(edge_y[0]), parallel(edge_y[1])];
        TurnedQuad {
            offset_x: mount_x * self.radius,
            offset_y: mount_y * self.radius,
            axis_x,
            axis_y,
            edge_x,
            edge_y,
            inverse_x: [inverse(edge_x[0]), inverse(edge_x[1])],
            inverse_y: [inverse(edge_y[0]), inverse(edge_y[1])],
            any_parallel: (parallel_x[0] | parallel_x[1] | parallel_y[0] | parallel_y[1]).any(),
            parallel_x,
            parallel_y,
            reach: self.reach,
        }
    }
}

/// A quad's search in progress: its apexes, each lane's nearest distance so far (the range
/// until something is found) and its square, and the lanes that found something.
struct Search {
    apex_x: f32x4,
    apex_y: f32x4,
    limit: f32x4,
    limit_squared: f32x4,
    found: f32x4,
}

impl Search {
    /// A rectangle's nearest offset from each apex and its square: `closest_point`'s clamp as
    /// a maximum and a minimum, the same number for ordered bounds but for the sign of a zero,
    /// which no later test sees (squares, an absolute value, comparisons with zero, sums with
    /// nonzero terms).
    #[inline(always)]
    fn nearest(&self, bounds: &Bounds) -> (f32x4, f32x4, f32x4) {
        let nearest_x = self.apex_x.fast_max(bounds.min_x).fast_min(bounds.max_x) - self.apex_x;
        let nearest_y = self.apex_y.fast_max(bounds.min_y).fast_min(bounds.max_y) - self.apex_y;
        (nearest_x, nearest_y, nearest_x * nearest_x + nearest_y * nearest_y)
    }

    fn readings(&self) -> QuadReadings {
        QuadReadings { found: self.found, distance: self.limit }
    }
}

/// What four sonars found: all ones in the lanes that found a surface, and its distance there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct QuadReadings {
    found: f32x4,
    distance: f32x4,
}

impl QuadReadings {
    /// Each lane's distance, if it found a surface.
    #[cfg(test)]
    pub(crate) fn distances(&self) -> [Option<f32>; 4] {
        let (found, distance) = (self.found.move_mask(), self.distance.to_array());
        std::array::from_fn(|lane| (found & (1 << lane) != 0).then_some(distance[lane]))
    }

    /// The percept bits of these four sonars, the first of which is unit `first_unit`: lane for
    /// lane what `sensors::sonar_reading` makes of a distance (the first bin that holds it, or
    /// the first bin for a surface nearer than its start when the profile says so), without a
    /// branch on any lane's reading. Bit `unit * bins + bin`, as the percept orders them.
    pub(crate) fn percept_bits(&self, body: &RobotBody, first_unit: usize) -> u32 {
        let Some(first) = body.bins.first() else { return 0 };
        let closer = if body.closer_reads_first_bin { !f32x4::ZERO } else { f32x4::ZERO };
        let below = self.found & self.distance.cmp_lt(f32x4::splat(first.0));
        let mut unread = self.found & !below;
        let mut bits = 0u32;
        for (bin, (min, max)) in body.bins.iter().enumerate() {
            let inside = self.distance.cmp_ge(f32x4::splat(*min)) & self.distance.cmp_lt(f32x4::splat(*max));
            let mut reads = unread & inside;
            unread &= !inside;
            if bin == 0 {
                reads |= below & closer;
            }
            let lanes = reads.move_mask() as u32;
            for lane in 0..4 {
                bits |= ((lanes >> lane) & 1) << ((first_unit + lane) * body.bins.len() + bin);
            }
        }
        bits
    }
}

/// A rectangle's bounds, each in every lane: made once a step for each nearby rectangle, and
/// read by every quad.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    min_x: f32x4,
    min_y: f32x4,
    max_x: f32x4,
    max_y: f32x4,
}

impl Bounds {
    pub(crate) fn of(shape: &Aabb) -> Bounds {
        Bounds {
            min_x: f32x4::splat(shape.mins.x),
            min_y: f32x4::splat(shape.mins.y),
            max_x: f32x4::splat(shape.maxs.x),
            max_y: f32x4::splat(shape.maxs.y),
        }
    }
}

impl TurnedQuad {
    /// Each cone's nearest surface among `shapes`, for a robot centred at `position`, if
    /// nearer than the cone's range: lane for lane what the scalar loop finds (the least
    /// distance, whatever the order of the shapes).
    pub(crate) fn nearest(&self, shapes: &[Bounds], position: Point) -> QuadReadings {
        if self.any_parallel {
            self.nearest_with::<true>(shapes, position)
        } else {
            self.nearest_with::<false>(shapes, position)
        }
    }

    /// [`TurnedQuad::nearest`], with the slab test's care for edges parallel to an axis only
    /// when some edge is (`PARALLEL`): rare, since it takes a component of exactly zero.
    #[inline(always)]
    fn nearest_with<const PARALLEL: bool>(&self, shapes: &[Bounds], position: Point) -> QuadReadings {
        let mut search = self.search(position);
        for bounds in shapes {
            let (nearest_x, nearest_y, squared) = search.nearest(bounds);
            let in_range = squared.cmp_lt(search.limit_squared);
            if in_range.none() {
                continue;
            }
            self.take::<PARALLEL>(&mut search, bounds, (nearest_x, nearest_y, squared), in_range);
        }
        search.readings()
    }

    /// Two quads' nearest surfaces in one pass over `shapes` (the eight sonars of the common
    /// body), with one range branch a rectangle for both: what [`TurnedQuad::nearest`] finds
    /// for each. Half the loop's ends and range branches, each mispredicted on a few steps.
    pub(crate) fn nearest_pair(quads: [&TurnedQuad; 2], shapes: &[Bounds], position: Point) -> [QuadReadings; 2] {
        if quads[0].any_parallel || quads[1].any_parallel {
            return quads.map(|quad| quad.nearest(shapes, position));
        }
        let mut searches = quads.map(|quad| quad.search(position));
        for bounds in shapes {
            let [first, second] = [searches[0].nearest(bounds), searches[1].nearest(bounds)];
            let in_range = [first.2.cmp_lt(searches[0].limit_squared), second.2.cmp_lt(searches[1].limit_squared)];
            if (in_range[0] | in_range[1]).none() {
                continue;
            }
            let [search_first, search_second] = &mut searches;
            quads[0].take::<false>(search_first, bounds, first, in_range[0]);
            quads[1].take::<false>(search_second, bounds, second, in_range[1]);
        }
        searches.map(|search| search.readings())
    }

    /// A search of these cones from a robot centred at `position`: each apex as the scalar
    /// code makes it (`position + offset`), nothing found, the limits at the range.
    #[inline(always)]
    fn search(&self, position: Point) -> Search {
        Search {
            apex_x: f32x4::splat(position.x) + self.offset_x,
            apex_y: f32x4::splat(position.y) + self.offset_y,
            limit: self.reach.range,
            limit_squared: self.reach.range_squared,
            found: f32x4::ZERO,
        }
    }

    /// The rest of the cone query for a rectangle some lane has in range (`in_range`), given
    /// its nearest offset and that offset's square: the stages in the scalar order, and the
    /// lanes that take its distance.
    #[inline(always)]
    fn take<const PARALLEL: bool>(
        &self,
        search: &mut Search,
        bounds: &Bounds,
        (nearest_x, nearest_y, squared): (f32x4, f32x4, f32x4),
        in_range: f32x4,
    ) {
        let touching = squared.cmp_le(f32x4::splat(1e-12));
        // `nearest_point_in_cone`.
        let along = nearest_x * self.axis_x + nearest_y * self.axis_y;
        let in_cone = along.cmp_ge(f32x4::ZERO) & (along * along).cmp_ge(self.reach.cos_squared * squared);
        // `off_axis_beyond`.
        let across = (nearest_x * self.axis_y - nearest_y * self.axis_x).abs();
        let reach =
            along * self.reach.cos_half + across * self.reach.sin_half + f32x4::splat(1e-4) * (along.abs() + across);
        let beyond = squared.cmp_ge(search.limit * reach);
        let mut distance = touching.blend(f32x4::ZERO, in_cone.blend(squared.sqrt(), NOWHERE));
        let off_axis = in_range & !touching & !in_cone & !beyond;
        if off_axis.any() {
            distance = off_axis.blend(self.off_axis::<PARALLEL>(bounds, search.apex_x, search.apex_y), distance);
        }
        let taken = in_range & distance.cmp_lt(search.limit);
        search.limit = taken.blend(distance, search.limit);
        search.limit_squared = taken.blend(distance * distance, search.limit_squared);
        search.found |= taken;
    }

    /// `cone_distance_off_axis` in every lane: the nearest point of a rectangle on one of the
    /// cone's edge rays, or [`NOWHERE`] when a separating line shows it is out of the cone or
    /// neither ray meets it.
    ///
    /// The separating tests ask whether all four corners lie behind the apex or beyond an edge;
    /// each asks it of the extreme corner instead, which is exact: a corner's product is the
    /// rounded sum (or difference) of one term in x and one in y, rounding is monotonic, so the
    /// extreme of the rounded sums is the rounded sum of the extreme terms.
    #[inline(always)]
    fn off_axis<const PARALLEL: bool>(&self, bounds: &Bounds, apex_x: f32x4, apex_y: f32x4) -> f32x4 {
        let (low_x, high_x) = (bounds.min_x - apex_x, bounds.max_x - apex_x);
        let (low_y, high_y) = (bounds.min_y - apex_y, bounds.max_y - apex_y);
        let larger = |a: f32x4, b: f32x4| a.fast_max(b);
        let smaller = |a: f32x4, b: f32x4| a.fast_min(b);
        // Every corner's `x axis_x + y axis_y < 0`.
        let behind = (larger(low_x * self.axis_x, high_x * self.axis_x)
            + larger(low_y * self.axis_y, high_y * self.axis_y))
        .cmp_lt(f32x4::ZERO);
        // Every corner's `edge_x y - edge_y x > 1e-6` for the first edge, `< -1e-6` for the second.
        let (first_x, first_y) = (self.edge_x[0], self.edge_y[0]);
        let beyond_first = (smaller(first_x * low_y, first_x * high_y) - larger(first_y * low_x, first_y * high_x))
            .cmp_gt(f32x4::splat(1e-6));
        let (second_x, second_y) = (self.edge_x[1], self.edge_y[1]);
        let beyond_second = (larger(second_x * low_y, second_x * high_y)
            - smaller(second_y * low_x, second_y * high_x))
        .cmp_lt(f32x4::splat(-1e-6));
        let separated = behind | beyond_first | beyond_second;
        let sides = [low_x, high_x, low_y, high_y];
        let left = self.ray_entry::<PARALLEL>(0, bounds, apex_x, apex_y, sides);
        let right = self.ray_entry::<PARALLEL>(1, bounds, apex_x, apex_y, sides);
        // `if b < a { b } else { a }` of the two hits (a missing one is NOWHERE), as the
        // minimum takes it.
        separated.blend(NOWHERE, right.fast_min(left))
    }

    /// `ray_entry` of edge `edge` in every lane: the slab test from the apex, with the offsets
    /// of the rectangle's sides from it (`low_x, high_x, low_y, high_y`) computed once. The
    /// swap of the two times and the running entry and exit are minimums and maximums (the
    /// same numbers, but for the sign of a zero time that only the comparisons see).
    #[inline(always)]
    fn ray_entry<const PARALLEL: bool>(
        &self,
        edge: usize,
        bounds: &Bounds,
        apex_x: f32x4,
        apex_y: f32x4,
        sides: [f32x4; 4],
    ) -> f32x4 {
        let [low_x, high_x, low_y, high_y] = sides;
        let (first, second) = (low_x * self.inverse_x[edge], high_x * self.inverse_x[edge]);
        let (near_x, far_x) = (first.fast_min(second), first.fast_max(second));
        let (first, second) = (low_y * self.inverse_y[edge], high_y * self.inverse_y[edge]);
        let (near_y, far_y) = (first.fast_min(second), first.fast_max(second));
        if !PARALLEL {
            let entry = near_y.fast_max(near_x.fast_max(f32x4::ZERO));
            let exit = far_y.fast_min(far_x);
            return entry.cmp_le(exit).blend(entry, NOWHERE);
        }
        // A ray parallel to a slab gives no times (its inverse is zero there) and misses unless
        // its origin lies between the sides.
        let (parallel_x, parallel_y) = (self.parallel_x[edge], self.parallel_y[edge]);
        let miss_x = parallel_x & (apex_x.cmp_lt(bounds.min_x) | apex_x.cmp_gt(bounds.max_x));
        let miss_y = parallel_y & (apex_y.cmp_lt(bounds.min_y) | apex_y.cmp_gt(bounds.max_y));
        let mut entry = near_x.fast_max(f32x4::ZERO);
        let mut exit = parallel_x.blend(NOWHERE, far_x);
        entry = parallel_y.blend(entry, near_y.fast_max(entry));
        exit = parallel_y.blend(exit, far_y.fast_min(exit));
        let hit = !(miss_x | miss_y) & entry.cmp_le(exit);
        hit.blend(entry, NOWHERE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geometry::{cone_distance_off_axis, direction, nearest_in_cone};
    use crate::sim::sensors::sonar_cone;
    use proptest::prelude::*;
    use subsume_dsl::robot::ProfileLibrary;

    /// Every sonar of `body` at `position` and `heading`, by the scalar query.
    fn scalar_readings(body: &RobotBody, shapes: &[Aabb], position: Point, heading: f32) -> Vec<Option<f32>> {
        let turn = direction(heading);
        let cone = |sonar| sonar_cone(body, sonar, position, turn);
        body.sonars.iter().map(|sonar| nearest_in_cone(shapes, &cone(sonar))).collect()
    }

    fn lane_readings(body: &RobotBody, shapes: &[Aabb], position: Point, heading: f32) -> Vec<Option<f32>> {
        let turn = direction(heading);
        let quads: Vec<ConeQuad> = ConeQuad::for_body(body).collect();
        let bounds: Vec<Bounds> = shapes.iter().map(Bounds::of).collect();
        let turned: Vec<TurnedQuad> = quads.iter().map(|quad| quad.turned(turn)).collect();
        let mut readings: Vec<Option<f32>> =
            turned.iter().flat_map(|quad| quad.nearest(&bounds, position).distances()).collect();
        // Two quads in one pass find what each finds alone.
        if let [first, second] = &turned[..] {
            let pair = TurnedQuad::nearest_pair([first, second], &bounds, position).map(|quad| quad.distances());
            assert_eq!(bits(&pair.concat()), bits(&readings));
        }
        // The unused lanes never read.
        assert!(readings[body.sonars.len()..].iter().all(Option::is_none));
        readings.truncate(body.sonars.len());
        readings
    }

    /// obelix without its two rear side sonars: a quad with two unused lanes.
    fn obelix_with_six_sonars() -> RobotBody {
        let mut body = obelix();
        body.sonars.truncate(6);
        body
    }

    fn obelix() -> RobotBody {
        RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap())
    }

    /// obelix with two sonars turned so that at heading zero an edge of each cone lies exactly
    /// along an axis: the first faces 10 degrees left (its right edge is `(1, 0)`), the second
    /// 80 degrees (its left edge set to `(0, 1)`, which no sine or cosine gives exactly). Rays
    /// parallel to a slab are the slab test's special case.
    fn obelix_with_edges_along_the_axes() -> RobotBody {
        let mut body = obelix();
        let (facing, half) = (10f32.to_radians(), body.cone_half);
        body.sonars[0].axis_unit = direction(facing);
        body.sonars[0].edge_units = [direction(facing + half), direction(facing - half)];
        assert_eq!(body.sonars[0].edge_units[1], Vector::x());
        let facing = 80f32.to_radians();
        body.sonars[1].axis_unit = direction(facing);
        body.sonars[1].edge_units = [Vector::y(), direction(facing - half)];
        body
    }

    fn bits(readings: &[Option<f32>]) -> Vec<Option<u32>> {
        readings.iter().map(|reading| reading.map(f32::to_bits)).collect()
    }

    fn rectangle_near_the_robot() -> impl Strategy<Value = Aabb> {
        // Within the sonars' reach of a robot at the origin, walls as long as a room and boxes,
        // some touching the robot or overlapping it, some on the axes (edges parallel to rays).
        let coordinate = prop_oneof![-45.0f32..45.0, (-9i32..9).prop_map(|step| step as f32 * 5.0)];
        let size = prop_oneof![0.5f32..15.0, Just(12.0f32), 60.0f32..400.0];
        (coordinate.clone(), coordinate, size.clone(), size)
            .prop_map(|(x, y, w, h)| Aabb::new(Point::new(x - w / 2.0, y), Point::new(x + w / 2.0, y + h)))
    }

    fn heading() -> impl Strategy<Value = f32> {
        // Any heading, and the headings of the world files and turns (multiples of 22.5 degrees),
        // where edges run parallel to the axes.
        prop_oneof![0.0f32..std::f32::consts::TAU, (0u32..16).prop_map(|k| (k as f32 * 22.5).to_radians())]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

        /// The lanes read what the scalar loop reads, bit for bit, for any rectangles in any
        /// order around a robot at any pose.
        #[test]
        fn the_lanes_read_the_scalar_loops_bits(
            shapes in proptest::collection::vec(rectangle_near_the_robot(), 0..9),
            x in -3.0f32..3.0, y in -3.0f32..3.0, heading in heading(),
        ) {
            for body in [obelix(), obelix_with_edges_along_the_axes(), obelix_with_six_sonars()] {
                let position = Point::new(x, y);
                let scalar = scalar_readings(&body, &shapes, position, heading);
                prop_assert_eq!(bits(&lane_readings(&body, &shapes, position, heading)), bits(&scalar));
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

        /// The off-axis stage alone, for any rectangle the earlier stages would hand it or not:
        /// the edge rays' slab test lane for lane as the scalar one, parallel rays included
        /// (which an earlier stage always takes first: a ray along an axis that meets a
        /// rectangle meets it at its nearest point).
        #[test]
        fn the_off_axis_lanes_are_the_scalar_off_axis_test(
            shape in rectangle_near_the_robot(), x in -3.0f32..3.0, y in -3.0f32..3.0, heading in heading(),
        ) {
            let body = obelix_with_edges_along_the_axes();
            let (position, turn) = (Point::new(x, y), direction(heading));
            for (index, quad) in ConeQuad::for_body(&body).enumerate() {
                let turned = quad.turned(turn);
                let apex_x = f32x4::splat(position.x) + turned.offset_x;
                let apex_y = f32x4::splat(position.y) + turned.offset_y;
                let lanes = if turned.any_parallel {
                    turned.off_axis::<true>(&Bounds::of(&shape), apex_x, apex_y)
                } else {
                    turned.off_axis::<false>(&Bounds::of(&shape), apex_x, apex_y)
                };
                for lane in 0..4 {
                    let cone = sonar_cone(&body, &body.sonars[index * 4 + lane], position, turn);
                    let scalar = cone_distance_off_axis(&shape, cone.apex, cone.axis, cone.edges).unwrap_or(f32::INFINITY);
                    prop_assert_eq!(lanes.to_array()[lane].to_bits(), scalar.to_bits(), "cone {}", index * 4 + lane);
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

        /// The percept bits of four lanes are each lane's `sonar_reading`, for any distances and
        /// any bins (out of order, overlapping, with gaps) either way about nearer surfaces.
        #[test]
        fn the_lanes_bits_are_each_sonars_reading(
            distances in proptest::array::uniform4(proptest::option::of(prop_oneof![0.0f32..40.0, (0u32..9).prop_map(|k| k as f32 * 5.0)])),
            bins in proptest::collection::vec((0u32..8, 1u32..5).prop_map(|(start, length)| (start as f32 * 5.0, (start + length) as f32 * 5.0)), 0..4),
            closer in any::<bool>(), first_unit in 0usize..4,
        ) {
            let mut body = obelix();
            (body.bins, body.closer_reads_first_bin) = (bins, closer);
            let readings = QuadReadings {
                found: f32x4::new(distances.map(|distance| if distance.is_some() { f32::from_bits(u32::MAX) } else { 0.0 })),
                distance: f32x4::new(distances.map(|distance| distance.unwrap_or(f32::INFINITY))),
            };
            let mut expected = 0u32;
            for (lane, distance) in distances.iter().enumerate() {
                if let Some(bin) = crate::sim::sensors::sonar_reading(&body, *distance) {
                    expected |= 1 << ((first_unit + lane) * body.bins.len() + bin);
                }
            }
            prop_assert_eq!(readings.percept_bits(&body, first_unit), expected);
        }
    }

    #[test]
    fn the_comparison_sees_every_stage_of_the_scalar_query() {
        // A fixed walk through a room, so that the bit-for-bit test above is known to cover each
        // way a cone answers: touching, its nearest point in the cone, the off-axis bound, the
        // edge rays, nothing in range. A mutation of any stage makes the lanes differ here.
        let wall = Aabb::new(Point::new(-100.0, 10.0), Point::new(100.0, 12.0));
        let boxes = [
            Aabb::new(Point::new(14.0, -6.0), Point::new(26.0, 6.0)),
            Aabb::new(Point::new(-8.0, -30.0), Point::new(4.0, -18.0)),
        ];
        let touching = Aabb::new(Point::new(-2.0, -9.0), Point::new(2.0, -7.0));
        let shapes = [wall, boxes[0], boxes[1], touching];
        for body in [obelix(), obelix_with_edges_along_the_axes()] {
            let mut readings_seen = 0;
            for index in 0..720u32 {
                let heading = (index as f32 * 0.5).to_radians();
                let position = Point::new((index % 7) as f32 * 0.4 - 1.2, (index % 5) as f32 * 0.3);
                let scalar = scalar_readings(&body, &shapes, position, heading);
                assert_eq!(bits(&lane_readings(&body, &shapes, position, heading)), bits(&scalar), "heading {heading}");
                readings_seen += scalar.iter().filter(|reading| reading.is_some()).count();
            }
            assert!(readings_seen > 1000, "{readings_seen}");
        }
        // Heading zero (index 0) turned the second body's edges along the axes: the special
        // case ran.
        let turned = ConeQuad::for_body(&obelix_with_edges_along_the_axes()).next().unwrap().turned(Vector::x());
        assert!(turned.any_parallel && turned.parallel_x[0].any() && turned.parallel_y[1].any());
        assert!(!ConeQuad::for_body(&obelix()).next().unwrap().turned(direction(0.3)).any_parallel);
    }
}
