//! The simulator against hand-placed scenes, and its invariants over random worlds.

use parry2d::bounding_volume::BoundingVolume;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use subsume_dsl::robot::ProfileLibrary;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::geometry::{direction, point_distance, rectangles_overlap, Point};
use subsume_runtime::sim::motion::SKIN;
use subsume_runtime::sim::simulator::{reset, step, SimState};
use subsume_runtime::sim::world::{WallContact, World};

const FORWARD: usize = 0;
const LEFT45: usize = 3;

fn body() -> RobotBody {
    RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap())
}

/// A 200 x 200 in room with the robot at (100, 100) facing +x, plus the given TOML items.
fn scene(items: &str) -> (World, RobotBody) {
    let body = body();
    let text = format!(
        "name = \"scene\"\nunits = \"in\"\ncoverage_cell = 2.0\nbox_size = 12.0\n\
         [arena]\nwidth = 200.0\nheight = 200.0\n[start]\nposition = [100.0, 100.0]\nheading = 0.0\n{items}"
    );
    (World::from_toml("scene.toml", &text, &body).unwrap(), body)
}

fn start(world: &World, body: &RobotBody) -> SimState {
    reset(world, body, &mut Pcg64Mcg::seed_from_u64(1), None)
}

/// A wall-like obstacle whose near face is `gap` inches ahead of sonar unit `unit`'s mount.
fn obstacle_ahead_of_unit(body: &RobotBody, unit: usize, gap: f32) -> String {
    let mount = direction(body.sonars[unit].mount) * body.radius;
    let face = 100.0 + mount.x + gap;
    format!("[[obstacles]]\ncenter = [{}, {}]\nsize = [2.0, 4.0]\n", face + 1.0, 100.0 + mount.y)
}

/// Unit `unit`'s reading: 0 none, 1 near, 2 far.
fn reading(state: &SimState, unit: u32) -> u32 {
    (state.percept.bits() >> (2 * unit)) & 0b11
}

#[test]
fn each_bin_boundary_reads_as_documented() {
    // The shipped profile reads the papers' bins literally: nothing closer than 9 in.
    let body = body();
    let bins = [(8.0, 0), (9.0, 1), (10.0, 1), (17.9, 1), (18.05, 2), (29.9, 2), (30.05, 0), (40.0, 0)];
    for (gap, expected) in [(3.0, 0), (8.9, 0)].into_iter().chain(bins) {
        let (world, body) = scene(&obstacle_ahead_of_unit(&body, 3, gap));
        let state = start(&world, &body);
        assert_eq!(reading(&state, 3), expected, "gap {gap}");
    }
    // The reading `closer-reads-near`: closer than the first bin reads as the first bin.
    let mut profile = ProfileLibrary::default().find("obelix").unwrap().unwrap();
    profile.sonar.closer_reads_first_bin = true;
    let near = RobotBody::from_profile(&profile);
    for (gap, expected) in [(3.0, 1), (8.0, 1), (8.9, 1)].into_iter().chain(bins.into_iter().skip(1)) {
        let (world, _) = scene(&obstacle_ahead_of_unit(&near, 3, gap));
        let state = start(&world, &near);
        assert_eq!(reading(&state, 3), expected, "closer reads near, gap {gap}");
    }
}

#[test]
fn the_percept_reads_by_named_group() {
    let profile = ProfileLibrary::default().find("obelix").unwrap().unwrap();
    let body = body();
    let (world, body) = scene(&obstacle_ahead_of_unit(&body, 3, 12.0));
    let state = start(&world, &body);
    assert_eq!(state.percept.group(&profile, "front_center", "near"), Some(vec![true, false]));
    assert_eq!(state.percept.group(&profile, "left", "far"), Some(vec![false, false]));
    assert_eq!(state.percept.group(&profile, "behind", "near"), None);
    assert!(!state.percept.bump(&profile) && !state.percept.stuck(&profile));
}

#[test]
fn every_sonar_sees_what_is_in_front_of_it_only() {
    let body = body();
    // A small post straight along each unit's facing, 12 in from its mount.
    for unit in 0..8 {
        let sonar = body.sonars[unit];
        let apex = Point::new(100.0, 100.0) + direction(sonar.mount) * body.radius;
        let post = apex + direction(sonar.facing) * 13.0;
        let (world, body) = scene(&format!("[[obstacles]]\ncenter = [{}, {}]\nsize = [2.0, 2.0]\n", post.x, post.y));
        let state = start(&world, &body);
        assert_eq!(reading(&state, unit as u32), 1, "unit {unit} should read near");
        // Units facing elsewhere do not see a post that sits in another cone only.
        let opposite = (0..8).filter(|other| body.sonars[*other].facing == -sonar.facing && sonar.facing != 0.0);
        for other in opposite {
            assert_eq!(reading(&state, other as u32), 0, "unit {other} should not see unit {unit}'s post");
        }
    }
}

#[test]
fn an_object_on_the_cone_edge_is_seen_and_one_just_outside_is_not() {
    let body = body();
    let sonar = body.sonars[7];
    let apex = Point::new(100.0, 100.0) + direction(sonar.mount) * body.radius;
    // Unit 7 faces +y; its cone's edge runs at 90 - 10 degrees. A thin vertical post whose
    // corner touches the edge ray at 20 in is seen; moved 0.2 in outward, it is not.
    let along = apex + direction(sonar.facing - body.cone_half) * 20.0;
    for (offset, seen) in [(-0.001f32, true), (0.2, false)] {
        let left = along.x + offset;
        let items = format!("[[obstacles]]\ncenter = [{}, {}]\nsize = [1.0, 1.0]\n", left + 0.5, along.y + 0.5);
        let (world, body) = scene(&items);
        let state = start(&world, &body);
        assert_eq!(reading(&state, 7) != 0, seen, "offset {offset}");
    }
}

#[test]
fn bump_feels_four_inches_ahead_of_the_rim() {
    for (gap, expected) in [(0.5, true), (3.9, true), (4.1, false)] {
        let front = 100.0 + 6.0 + gap;
        let (world, body) = scene(&format!("[[obstacles]]\ncenter = [{}, 100.0]\nsize = [2.0, 20.0]\n", front + 1.0));
        let state = start(&world, &body);
        assert_eq!(state.percept.is_on(body.bump_bit), expected, "gap {gap}");
    }
}

#[test]
fn a_forward_move_into_a_wall_is_stuck_and_stops_at_the_wall() {
    let (world, body) = scene("[[obstacles]]\ncenter = [112.0, 100.0]\nsize = [2.0, 40.0]\n");
    let mut state = start(&world, &body);
    let outcome = step(&world, &body, &mut state, FORWARD);
    assert!(outcome.stuck && state.percept.is_on(body.stuck_bit));
    assert!((outcome.distance - (5.0 - SKIN)).abs() < 1e-3, "{}", outcome.distance);
    let again = step(&world, &body, &mut state, FORWARD);
    assert!(again.stuck && !again.moved);
    let turned = step(&world, &body, &mut state, LEFT45);
    assert!(!turned.stuck && !state.percept.is_on(body.stuck_bit), "a turn clears STUCK");
}

#[test]
fn a_pushed_box_moves_by_the_step_and_never_into_a_wall() {
    let (world, body) = scene("[[boxes]]\ncenter = [112.5, 100.0]\n");
    let mut state = start(&world, &body);
    let outcome = step(&world, &body, &mut state, FORWARD);
    assert!(!outcome.stuck);
    assert_eq!(outcome.touched_box, Some(0));
    assert!(outcome.new_touch);
    let (_, shift) = outcome.pushed_box.unwrap();
    assert!((outcome.distance - 12.0).abs() < 1e-4);
    // The robot met the box after 0.5 - SKIN in, so the box moved the rest of the step.
    assert!((shift - (12.0 - 0.5 + SKIN)).abs() < 1e-3, "{shift}");
    let second = step(&world, &body, &mut state, FORWARD);
    assert!(!second.new_touch, "pushing on is the same touch");
    // A box against a wall: the robot is stuck and the box does not move.
    let (world, body) =
        scene("[[boxes]]\ncenter = [112.5, 100.0]\n[[obstacles]]\ncenter = [119.5, 100.0]\nsize = [2.0, 40.0]\n");
    let mut state = start(&world, &body);
    let outcome = step(&world, &body, &mut state, FORWARD);
    assert!(outcome.stuck);
    assert!(outcome.pushed_box.is_none_or(|(_, shift)| shift < 1e-3));
    assert!(state.boxes.centers()[0].x + 6.0 <= 118.5 + 1e-4);
}

#[test]
fn the_stuck_rule_decides_whether_a_turn_clears_stuck() {
    let wall = "[[obstacles]]\ncenter = [110.0, 100.0]\nsize = [4.0, 60.0]\n";
    let (world, body) = scene(wall);
    let mut state = start(&world, &body);
    assert!(step(&world, &body, &mut state, FORWARD).stuck);
    assert!(!step(&world, &body, &mut state, LEFT45).stuck, "last_move: a turn clears STUCK");
    let mut profile = ProfileLibrary::default().find("obelix").unwrap().unwrap();
    profile.stuck.rule = subsume_dsl::robot::StuckRule::UntilForward;
    let held = RobotBody::from_profile(&profile);
    let mut state = start(&world, &held);
    assert!(step(&world, &held, &mut state, FORWARD).stuck);
    assert!(step(&world, &held, &mut state, LEFT45).stuck, "until_forward: STUCK stays on through a turn");
    assert!(step(&world, &held, &mut state, LEFT45).stuck);
    assert!(!step(&world, &held, &mut state, FORWARD).stuck, "a free forward move clears it");
}

/// A box met face-on at `degrees` from the face's normal, in a world with `contact`. The box's
/// left face is 0.5 in ahead of the robot's rim along +x.
fn push_at(degrees: f32, contact: &str) -> (World, RobotBody, SimState) {
    let body = body();
    let text = format!(
        "name = \"face\"\nunits = \"in\"\ncoverage_cell = 2.0\nbox_size = 12.0\n{contact}\n[arena]\nwidth = 300.0\n\
         height = 300.0\n[start]\nposition = [100.0, 100.0]\nheading = {degrees}\n[[boxes]]\ncenter = [112.5, 100.0]\n"
    );
    let world = World::from_toml("face.toml", &text, &body).unwrap();
    let state = start(&world, &body);
    (world, body, state)
}

#[test]
fn inside_the_friction_cone_the_box_sticks_and_moves_with_the_robot() {
    // tan(10 deg) = 0.18 is inside a cone of friction 0.4: the box goes where the robot goes.
    // Without the drift of an off-centre push, which the contact's cone alone does not give.
    let (world, body, mut state) = push_at(10.0, "[contact]\nmodel = \"slip\"\nfriction = 0.4\noff_centre = \"none\"");
    let start_box = state.boxes.centers()[0];
    let outcome = step(&world, &body, &mut state, FORWARD);
    let heading = direction(10f32.to_radians());
    // First contact after 0.5 / cos(10 deg) - SKIN of travel; the rest of the 12 in step moves the box.
    let reach = 0.5 / 10f32.to_radians().cos() - SKIN;
    let moved = state.boxes.centers()[0] - start_box;
    assert!((moved - heading * (12.0 - reach)).norm() < 1e-3, "{moved:?}");
    assert!((outcome.distance - 12.0).abs() < 1e-4);
    let (_, manhattan) = outcome.pushed_box.unwrap();
    assert!((manhattan - (moved.x.abs() + moved.y.abs())).abs() < 1e-4);
}

#[test]
fn outside_the_friction_cone_the_robot_slides_along_the_face() {
    // tan(40 deg) = 0.84 is outside a cone of friction 0.4: per inch of the robot's advance the
    // box moves cos(40 deg) = 0.766 in along the normal (+x) and 0.4 x 0.766 = 0.306 in along
    // the face, the way the robot slides.
    let (world, body, mut state) = push_at(40.0, "[contact]\nmodel = \"slip\"\nfriction = 0.4\noff_centre = \"none\"");
    let start_box = state.boxes.centers()[0];
    let outcome = step(&world, &body, &mut state, FORWARD);
    let along = 40f32.to_radians().cos();
    let reach = 0.5 / along - SKIN;
    let further = 12.0 - reach;
    let moved = state.boxes.centers()[0] - start_box;
    assert!((moved.x - further * along).abs() < 1e-3, "{moved:?}");
    assert!((moved.y - further * 0.4 * along).abs() < 1e-3, "{moved:?}");
    assert!((outcome.distance - 12.0).abs() < 1e-4, "the robot drives its full step");
    // It slid: the box is behind the robot's path now, by 0.306 in per inch instead of 0.643.
    assert!(moved.y < further * 40f32.to_radians().sin() - 1.0);
    // The same push under `carried` moves the box along the heading instead.
    let (world, body, mut state) = push_at(40.0, "[contact]\nmodel = \"carried\"");
    step(&world, &body, &mut state, FORWARD);
    let carried = state.boxes.centers()[0] - start_box;
    assert!((carried - direction(40f32.to_radians()) * further).norm() < 1e-3, "{carried:?}");
}

#[test]
fn a_slipping_robot_loses_the_box() {
    // Pushing a box at 40 degrees off its face normal, the robot slides off its edge within a
    // few steps; under `carried` it keeps the box for as long as it drives.
    let count_contacts = |contact: &str| {
        let (world, body, mut state) = push_at(40.0, contact);
        (0..10).filter(|_| step(&world, &body, &mut state, FORWARD).touched_box.is_some()).count()
    };
    let slipping = count_contacts("[contact]\nmodel = \"slip\"\nfriction = 0.4");
    let carried = count_contacts("[contact]\nmodel = \"carried\"");
    assert!(slipping < 5, "{slipping} contacts");
    assert_eq!(carried, 10);
}

/// The phantom push: a robot pressing a box that rests against a wall must neither move the
/// box nor be reported as pushing it, however long it presses, at any angle of approach.
#[test]
fn pressing_a_box_against_a_wall_pushes_nothing() {
    let body = body();
    // With the drift of an off-centre push the box may leave the robot's path before the wall;
    // without it, it is pressed against the wall at every angle. Pinned, it never creeps.
    for (contact, presses) in [("[contact]\noff_centre = \"none\"\n", true), ("", false)] {
        for degrees in [0.0f32, 3.0, 11.0, 17.5, 23.0, 31.0, 38.0] {
            let heading = degrees.to_radians();
            let ahead = Point::new(60.0, 100.0) + direction(heading) * 20.0;
            let text = format!(
            "name = \"wall\"\nunits = \"in\"\ncoverage_cell = 2.0\nbox_size = 12.0\n{contact}[arena]\nwidth = 200.0\n\
             height = 200.0\n[start]\nposition = [60.0, 100.0]\nheading = {degrees}\n[[boxes]]\ncenter = [{}, {}]\n\
             [[obstacles]]\ncenter = [150.0, 100.0]\nsize = [4.0, 190.0]\n",
            ahead.x, ahead.y
        );
            let world = World::from_toml("wall.toml", &text, &body).unwrap();
            let mut state = start(&world, &body);
            let mut pressing = 0;
            for _ in 0..400 {
                let before = state.boxes.centers()[0];
                let outcome = step(&world, &body, &mut state, FORWARD);
                if outcome.stuck && outcome.touched_box == Some(0) {
                    pressing += 1;
                    // Once the box is pinned, nothing moves and nothing is pushed.
                    if pressing > 1 {
                        assert_eq!(state.boxes.centers()[0], before, "at {degrees} degrees the pinned box crept");
                        assert_eq!(outcome.pushed_box, None, "at {degrees} degrees a press counted as a push");
                    }
                }
            }
            assert!(
                !presses || pressing > 100,
                "at {degrees} degrees the robot never pressed the box against the wall"
            );
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_trajectory() {
    let body = body();
    let world =
        World::load(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../worlds/original.toml")), &body)
            .unwrap();
    let run = |seed: u64| {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut state = reset(&world, &body, &mut rng, None);
        let mut poses = Vec::new();
        for index in 0..300 {
            let action = if index % 7 < 4 { FORWARD } else { 1 + index % 4 };
            step(&world, &body, &mut state, action);
            poses.push((state.position, state.heading, state.boxes.centers().to_vec()));
        }
        poses
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn the_shipped_worlds_load_and_broken_ones_name_the_field() {
    let body = body();
    for name in ["original", "cluttered", "sparse"] {
        let path = format!("{}/../worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        World::load(std::path::Path::new(&path), &body).unwrap_or_else(|error| panic!("{error}"));
    }
    let good = std::fs::read_to_string(format!("{}/../worlds/original.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let cases = [
        (good.replace("coverage_cell", "coverage_cel"), "coverage_cel"),
        (good.replace("width = 144.0", "width = -144.0"), "arena.width"),
        (good.replace("position = [24.0, 24.0]", "position = [48.0, 108.0]"), "start.position"),
        (good.replace("center = [72.0, 48.0]", "center = [120.0, 36.0]"), "boxes[0].center"),
        (good.replace("heading = \"random\"", "heading = \"north\""), "start.heading"),
    ];
    for (text, field) in cases {
        let error = World::from_toml("broken.toml", &text, &body).unwrap_err();
        let message = error.to_string();
        assert!(message.contains("broken.toml") && message.contains(field), "{message} should name `{field}`");
    }
}

fn random_world(seed: u64, obstacles: usize, boxes: usize) -> Option<World> {
    use rand::Rng;
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let (width, height) = (rng.random_range(80.0..300.0f32), rng.random_range(80.0..300.0f32));
    let mut text = format!(
        "name = \"random\"\nunits = \"in\"\ncoverage_cell = 3.0\nbox_size = 12.0\n[arena]\nwidth = {width}\nheight = {height}\n\
         [start]\nposition = [{}, {}]\nheading = \"random\"\n",
        width / 2.0,
        height / 2.0
    );
    // Half the worlds let the robot slide along walls.
    if rng.random_bool(0.5) {
        text.push_str("[contact]\nwalls = \"slide\"\n");
    }
    for _ in 0..obstacles {
        let (x, y) = (rng.random_range(0.0..width), rng.random_range(0.0..height));
        let (w, h) = (rng.random_range(2.0..40.0f32), rng.random_range(2.0..40.0f32));
        if (x - width / 2.0).abs() < w / 2.0 + 7.0 && (y - height / 2.0).abs() < h / 2.0 + 7.0 {
            continue;
        }
        text.push_str(&format!("[[obstacles]]\ncenter = [{x}, {y}]\nsize = [{w}, {h}]\n"));
    }
    let partial = World::from_toml("random.toml", &text, &body()).ok()?;
    for _ in 0..boxes {
        let (x, y) = (rng.random_range(6.5..width - 6.5), rng.random_range(6.5..height - 6.5));
        let candidate = format!("{text}[[boxes]]\ncenter = [{x}, {y}]\n");
        if World::from_toml("random.toml", &candidate, &body()).is_ok() {
            text = candidate;
        }
    }
    let _ = partial;
    World::from_toml("random.toml", &text, &body()).ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn nothing_ever_overlaps_and_distance_and_coverage_add_up(
        seed in any::<u64>(),
        obstacles in 0usize..12,
        boxes in 0usize..10,
        actions in proptest::collection::vec(prop_oneof![4 => Just(0usize), 1 => 1usize..5], 50..300),
    ) {
        let Some(world) = random_world(seed, obstacles, boxes) else { return Ok(()) };
        let body = body();
        let mut state = reset(&world, &body, &mut Pcg64Mcg::seed_from_u64(seed), None);
        let mut travelled = 0.0f64;
        let mut forward_moves = 0u32;
        let start = state.position;
        let mut covered = state.coverage.covered_cells();
        for action in actions {
            forward_moves += u32::from(action == FORWARD);
            let before = state.position;
            let outcome = step(&world, &body, &mut state, action);
            let moved = (state.position - before).norm();
            match world.walls {
                // A slide bends the path at the wall: the chord is shorter than the path.
                WallContact::Slide => prop_assert!(moved <= outcome.distance + 1e-3),
                WallContact::Stop => prop_assert!((moved - outcome.distance).abs() < 1e-3),
            }
            prop_assert!(action == FORWARD || outcome.distance == 0.0, "a turn moved the robot");
            travelled += f64::from(outcome.distance);
            prop_assert_eq!(state.coverage.covered_cells(), covered + outcome.newly_covered_cells);
            covered = state.coverage.covered_cells();
            for shape in &world.statics {
                prop_assert!(point_distance(shape, state.position) >= body.radius - 1e-3, "robot inside a static");
            }
            for (index, center) in state.boxes.centers().iter().enumerate() {
                let shape = world.box_shape(*center);
                prop_assert!(point_distance(&shape, state.position) >= body.radius - 1e-3, "robot inside box {}", index);
                for other in &world.statics {
                    prop_assert!(!rectangles_overlap(&shape.tightened(1e-3), other), "box {} inside a static", index);
                }
                for (other_index, other) in state.boxes.centers().iter().enumerate() {
                    if other_index != index {
                        prop_assert!(!rectangles_overlap(&shape.tightened(1e-3), &world.box_shape(*other)), "boxes overlap");
                    }
                }
            }
        }
        // Distance adds up: only forward moves travel, none further than the profile's 12 in
        // step, and the
        // path is never shorter than the straight line from the start.
        prop_assert!(travelled <= f64::from(forward_moves) * 12.0 + 1e-3);
        prop_assert!(f64::from((state.position - start).norm()) <= travelled + 1e-3);
        let cell = world.coverage_cell;
        prop_assert!((state.coverage.covered_area() - covered as f32 * cell * cell).abs() < 1e-2);
    }
}

/// A robot at (100, 100) heading `degrees` from +x, a wall's face 2 in ahead of its rim at
/// x = 108 (the wall's normal is +x), and the world's `contact` section.
fn at_wall(degrees: f32, contact: &str, items: &str) -> (World, RobotBody, SimState) {
    let body = body();
    let text = format!(
        "name = \"wall\"\nunits = \"in\"\ncoverage_cell = 2.0\nbox_size = 12.0\n{contact}\n[arena]\nwidth = 300.0\n\
         height = 300.0\n[start]\nposition = [100.0, 100.0]\nheading = {degrees}\n\
         [[obstacles]]\ncenter = [110.0, 150.0]\nsize = [4.0, 200.0]\n{items}"
    );
    let world = World::from_toml("wall.toml", &text, &body).unwrap();
    let state = start(&world, &body);
    (world, body, state)
}

#[test]
fn a_robot_that_meets_a_wall_obliquely_slides_along_it_outside_the_friction_cone() {
    // 60 degrees from the wall's normal: tan 60 = 1.73 is outside a cone of friction 0.4. The
    // robot reaches the wall after 2 / cos 60 = 4 in (less the skin), then glides along the face
    // by sin 60 - 0.4 cos 60 = 0.666 in per inch of the 8 in left.
    let (world, body, mut state) = at_wall(60.0, "[contact]\nwalls = \"slide\"", "");
    let outcome = step(&world, &body, &mut state, FORWARD);
    let (cos, sin) = (60f32.to_radians().cos(), 60f32.to_radians().sin());
    let reach = 2.0 / cos - SKIN;
    let glide = (12.0 - reach) * (sin - 0.4 * cos);
    assert!((state.position.x - (108.0 - 6.0 - SKIN * cos)).abs() < 1e-3, "{:?}", state.position);
    assert!((state.position.y - (100.0 + reach * sin + glide)).abs() < 1e-3, "{:?}", state.position);
    assert!((outcome.distance - (reach + glide)).abs() < 1e-3);
    assert!(!outcome.stuck, "a full slide is no stalled move");
    // The path bends at the wall: every cell under the second leg is covered.
    assert!(state.coverage.covered_cells() > 0);
    // Under the default, `stop`, the same move ends at the wall, STUCK.
    let (world, body, mut state) = at_wall(60.0, "", "");
    let outcome = step(&world, &body, &mut state, FORWARD);
    assert!(outcome.stuck && (outcome.distance - reach).abs() < 1e-3);
    assert!((state.position.y - (100.0 + reach * sin)).abs() < 1e-3);
}

#[test]
fn inside_the_friction_cone_or_with_its_slide_cut_short_the_robot_is_stuck() {
    // 15 degrees from the normal: tan 15 = 0.27 is inside the cone; the robot stops at the wall.
    let (world, body, mut state) = at_wall(15.0, "[contact]\nwalls = \"slide\"", "");
    let outcome = step(&world, &body, &mut state, FORWARD);
    assert!(outcome.stuck);
    assert!((outcome.distance - (2.0 / 15f32.to_radians().cos() - SKIN)).abs() < 1e-3);
    // A post on the wall in the way of the slide cuts it short: STUCK, and clear of the post.
    let post = "[[obstacles]]\ncenter = [105.0, 113.0]\nsize = [2.0, 2.0]\n";
    let (world, body, mut state) = at_wall(60.0, "[contact]\nwalls = \"slide\"", post);
    let outcome = step(&world, &body, &mut state, FORWARD);
    assert!(outcome.stuck);
    let post = parry2d::bounding_volume::Aabb::new(Point::new(104.0, 112.0), Point::new(106.0, 114.0));
    let gap = point_distance(&post, state.position) - 6.0;
    assert!((0.0..0.1).contains(&gap), "{gap} from the post at {:?}", state.position);
    assert!(state.position.y > 100.0 + (2.0 / 60f32.to_radians().cos() - SKIN) * 60f32.to_radians().sin() + 1.0);
    // A box in the way stops the slide too, and is not pushed by it.
    let boxed = "[[boxes]]\ncenter = [100.0, 120.0]\n";
    let (world, body, mut state) = at_wall(60.0, "[contact]\nwalls = \"slide\"", boxed);
    let outcome = step(&world, &body, &mut state, FORWARD);
    assert!(outcome.stuck && outcome.pushed_box.is_none());
    assert_eq!(state.boxes.centers()[0], Point::new(100.0, 120.0));
    // `friction` under `carried` is still refused, and `walls` takes only its two words.
    let refused = |contact: &str| {
        let text = format!(
            "name = \"w\"\nunits = \"in\"\ncoverage_cell = 2.0\nbox_size = 12.0\n{contact}\n[arena]\nwidth = 100.0\n\
             height = 100.0\n[start]\nposition = [50.0, 50.0]\nheading = 0.0\n"
        );
        World::from_toml("w.toml", &text, &body).unwrap_err().to_string()
    };
    assert!(refused("[contact]\nwalls = \"glide\"").contains("contact.walls"));
    assert!(refused("[contact]\nmodel = \"carried\"\nfriction = 0.3").contains("contact.friction"));
}

#[test]
fn a_box_pushed_off_its_centre_drifts_away_from_the_side_pushed() {
    // The robot's centre 3 in below the box's: the push is 3 in off the middle of the box's
    // left face. A uniform 12 in square has c = 0.3826 x 12 in; its centre moves sideways by
    // 3 x 6 / (c^2 + 6^2) = 0.315 in per inch pushed, upwards, away from the robot's side.
    let body = body();
    let text = |contact: &str| {
        format!(
            "name = \"drift\"\nunits = \"in\"\ncoverage_cell = 2.0\nbox_size = 12.0\n{contact}\n[arena]\nwidth = 300.0\n\
             height = 300.0\n[start]\nposition = [100.0, 100.0]\nheading = 0.0\n[[boxes]]\ncenter = [112.5, 103.0]\n"
        )
    };
    let pushed = |contact: &str| {
        let world = World::from_toml("drift.toml", &text(contact), &body).unwrap();
        let mut state = start(&world, &body);
        let outcome = step(&world, &body, &mut state, FORWARD);
        assert!(outcome.pushed_box.is_some());
        state.boxes.centers()[0] - Point::new(112.5, 103.0)
    };
    let further = 12.0 - (0.5 - SKIN);
    let c = 12.0 * 0.382_597_9f32;
    let ratio = 3.0 * 6.0 / (c * c + 36.0);
    let moved = pushed("");
    assert!((moved.x - further).abs() < 1e-3 && (moved.y - ratio * further).abs() < 1e-3, "{moved:?}");
    // From above the middle it drifts the other way; through the middle, or with the reading
    // `no-drift`, not at all.
    let world = World::from_toml("drift.toml", &text("").replace("103.0]", "97.0]"), &body).unwrap();
    let mut state = start(&world, &body);
    step(&world, &body, &mut state, FORWARD);
    assert!((state.boxes.centers()[0].y - (97.0 - ratio * further)).abs() < 1e-3);
    let moved = pushed("[contact]\noff_centre = \"none\"");
    assert!((moved.x - further).abs() < 1e-3 && moved.y == 0.0, "{moved:?}");
    // Far off the middle the contact slides: the drift is the friction's, 0.4 in per inch.
    let world = World::from_toml("drift.toml", &text("").replace("103.0]", "105.5]"), &body).unwrap();
    let mut state = start(&world, &body);
    step(&world, &body, &mut state, FORWARD);
    let drifted = state.boxes.centers()[0].y - 105.5;
    assert!(drifted > 0.0 && drifted <= 0.4 * further + 1e-3, "{drifted}");
}
