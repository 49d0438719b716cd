//! The world generator: layouts drawn from a world file's `[generate]` section.

use parry2d::bounding_volume::BoundingVolume;
use subsume_dsl::robot::ProfileLibrary;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::geometry::{point_distance, rectangles_overlap};
use subsume_runtime::sim::world::World;

fn body() -> RobotBody {
    RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap())
}

fn world(generate: &str) -> Result<World, String> {
    let text = format!(
        "name = \"generated\"\nunits = \"in\"\ncoverage_cell = 3.0\nbox_size = 12.0\n[arena]\nwidth = 480.0\n\
         height = 360.0\n[start]\nposition = [36.0, 36.0]\nheading = \"random\"\n[generate]\n{generate}\n"
    );
    World::from_toml("generated.toml", &text, &body()).map_err(|error| error.to_string())
}

const CLUTTERED: &str = "layout = \"per_run\"\nobstacles = 20\nobstacle_width = [24.0, 60.0]\n\
                         obstacle_height = [24.0, 60.0]\nboxes = 8\nstart_corner = { side = 288.0, obstacles = 3 }";

fn layout(world: &World) -> (Vec<[f32; 4]>, Vec<[f32; 2]>) {
    (
        world.statics.iter().map(|shape| [shape.mins.x, shape.mins.y, shape.maxs.x, shape.maxs.y]).collect(),
        world.box_starts.iter().map(|center| [center.x, center.y]).collect(),
    )
}

#[test]
fn the_same_seed_draws_the_same_layout_and_another_seed_another() {
    let generated = world(CLUTTERED).unwrap();
    assert_eq!(generated.obstacles().len(), 0, "a per-run world holds only its own items until a run draws");
    let (one, again, two) = (generated.for_run(1), generated.for_run(1), generated.for_run(2));
    assert_eq!(layout(&one), layout(&again));
    assert_ne!(layout(&one), layout(&two));
    assert_eq!(one.obstacles().len(), 20);
    assert_eq!(one.box_starts.len(), 8);
    // A fixed layout seed draws once, at load.
    let fixed = world(&CLUTTERED.replace("\"per_run\"", "7")).unwrap();
    assert_eq!(fixed.obstacles().len(), 20);
    assert_eq!(layout(&fixed), layout(&fixed.for_run(99)), "a fixed layout ignores the run seed");
    assert_eq!(layout(&fixed), layout(&world(&CLUTTERED.replace("\"per_run\"", "7")).unwrap()));
}

#[test]
fn a_generated_layout_keeps_its_clearances_and_its_corner() {
    let body = body();
    for seed in 1..=20 {
        let generated = world(CLUTTERED).unwrap();
        let drawn = generated.for_run(seed);
        let obstacles = drawn.obstacles();
        for (index, shape) in obstacles.iter().enumerate() {
            assert!(
                point_distance(shape, drawn.start_position) >= 3.0 * body.radius - 1e-3,
                "seed {seed}: start blocked"
            );
            for other in &obstacles[index + 1..] {
                assert!(
                    !rectangles_overlap(&shape.loosened(5.99), other),
                    "seed {seed}: obstacles closer than the robot"
                );
            }
        }
        // The first three obstacles lie in the 288 in square around the start.
        for shape in &obstacles[..3] {
            let center = shape.center();
            assert!((center.x - 36.0).abs() <= 144.0 + 1e-3 && (center.y - 36.0).abs() <= 144.0 + 1e-3, "seed {seed}");
        }
        for center in &drawn.box_starts {
            let shape = drawn.box_shape(*center);
            assert!(
                obstacles.iter().all(|obstacle| !rectangles_overlap(&shape, obstacle)),
                "seed {seed}: box in an obstacle"
            );
        }
    }
}

#[test]
fn impossible_parameters_are_refused_naming_the_field() {
    let error = world("layout = 1\nboxes = 2000").unwrap_err();
    assert!(error.contains("generate") && error.contains("% of the arena"), "{error}");
    let error = world("layout = 1\nobstacles = 3").unwrap_err();
    assert!(error.contains("generate.obstacle_width"), "{error}");
    let error =
        world("layout = 1\nobstacles = 3\nobstacle_width = [30.0, 10.0]\nobstacle_height = [10.0, 20.0]").unwrap_err();
    assert!(error.contains("generate.obstacle_width") && error.contains("low <= high"), "{error}");
    let error = world(
        "layout = 1\nobstacles = 2\nobstacle_width = [10.0, 20.0]\nobstacle_height = [10.0, 20.0]\n\
                       start_corner = { side = 100.0, obstacles = 5 }",
    )
    .unwrap_err();
    assert!(error.contains("generate.start_corner.obstacles"), "{error}");
    let error = world("layout = \"sometimes\"\nboxes = 3").unwrap_err();
    assert!(error.contains("generate") || error.contains("layout"), "{error}");
}
