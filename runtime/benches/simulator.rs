//! Sense-and-act steps per second on each shipped world, on generated maps of 100, 1,000 and
//! 10,000 obstacles at one density (the arena grows with them), in one room with 3, 30 and 100
//! boxes, and with 1,000 and 10,000 boxes at the 100-box room's density (the room grows with
//! them), each as a ratio to the floor kernel run in this same process and to the original
//! room's rate.
//!
//!     cargo bench -p subsume-runtime --bench simulator

mod floor_kernel;
mod rooms;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::hint::black_box;
use std::time::Instant;
use subsume_dsl::robot::ProfileLibrary;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::simulator::{reset, step};
use subsume_runtime::sim::world::World;

const STEPS: usize = 2_000_000;
const ROUNDS: usize = 3;

/// A square arena of obstacles at one density (one per 5,760 square inches, the density of
/// 1,000 in a 200 ft square), its side growing with their number, so that the rows show the
/// cost per step as the arena grows at fixed density.
fn generated_map(obstacles: usize) -> String {
    let mut rng = Pcg64Mcg::seed_from_u64(1000);
    let side = (obstacles as f32 * 5760.0).sqrt().max(200.0);
    let middle = side / 2.0;
    // The coverage grid is limited to a million cells; the largest arena needs larger ones.
    let coverage_cell = (side / 990.0).max(3.0);
    let mut text = format!(
        "name = \"obstacles-{obstacles}\"\nunits = \"in\"\ncoverage_cell = {coverage_cell}\nbox_size = 12.0\n[arena]\n\
         width = {side}\nheight = {side}\n[start]\nposition = [{middle}, {middle}]\nheading = \"random\"\n"
    );
    let mut placed = 0;
    while placed < obstacles {
        let (x, y) = (rng.random_range(20.0..side - 20.0), rng.random_range(20.0..side - 20.0));
        let (w, h) = (rng.random_range(6.0..30.0f32), rng.random_range(6.0..30.0f32));
        if (x - middle).abs() < 40.0 && (y - middle).abs() < 40.0 {
            continue;
        }
        text.push_str(&format!("[[obstacles]]\ncenter = [{x}, {y}]\nsize = [{w}, {h}]\n"));
        placed += 1;
    }
    text
}

/// Sense-and-act steps per second: a cheap seeded policy (forward 60% of the time), the step.
fn simulator_rate(world: &World, body: &RobotBody, steps: usize) -> f64 {
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let mut state = reset(world, body, &mut rng, None);
    let started = Instant::now();
    for _ in 0..steps {
        let action = if rng.random::<f32>() < 0.6 { 0 } else { rng.random_range(1..5) };
        black_box(step(world, body, &mut state, action));
    }
    steps as f64 / started.elapsed().as_secs_f64()
}

fn main() {
    let profile = ProfileLibrary::default().find("obelix").unwrap().unwrap();
    let body = RobotBody::from_profile(&profile);
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../worlds/");
    let mut worlds: Vec<World> = ["original", "cluttered", "sparse"]
        .iter()
        .map(|name| World::load(format!("{root}{name}.toml").as_ref(), &body).unwrap())
        .collect();
    for obstacles in [100, 1_000, 10_000] {
        worlds.push(World::from_toml("generated", &generated_map(obstacles), &body).unwrap());
    }
    for boxes in [3, 30, 100] {
        worlds.push(World::from_toml("boxes", &rooms::room_of_boxes(boxes, 1.0), &body).unwrap());
    }
    for boxes in [1_000, 10_000] {
        let scale = (boxes as f32 / 100.0).sqrt();
        worlds.push(World::from_toml("boxes", &rooms::room_of_boxes(boxes, scale), &body).unwrap());
    }
    println!("{:<20} {:>10} {:>10} {:>8}", "world", "steps/s", "kernel/s", "ratio");
    let mut original_rate = 0.0;
    let mut rate_of = std::collections::HashMap::new();
    for world in &worlds {
        // Interleave kernel and simulator rounds and keep each one's best, so that drift in the
        // machine's speed affects both alike.
        let (mut best_kernel, mut best_simulator) = (0.0f64, 0.0f64);
        for _ in 0..ROUNDS {
            best_kernel = best_kernel.max(floor_kernel::floor_kernel_rate(STEPS));
            best_simulator = best_simulator.max(simulator_rate(world, &body, STEPS));
        }
        if world.name == "original" {
            original_rate = best_simulator;
        }
        rate_of.insert(world.name.clone(), best_simulator);
        println!(
            "{:<20} {:>10.0} {:>10.0} {:>7.2}x   ({} statics, {} boxes, {:.0} in square, {:.2}x original's rate)",
            world.name,
            best_simulator,
            best_kernel,
            best_simulator / best_kernel,
            world.statics.len(),
            world.box_starts.len(),
            world.width.max(world.height),
            best_simulator / original_rate.max(1.0)
        );
    }
    // The goals of the speed issue, as ratios of steps per second.
    let slower = |many: &str, few: &str| rate_of[few] / rate_of[many];
    println!(
        "a step with 100 boxes in the room costs {:.2}x one with 3; at the 100-box room's density, \
         1,000 and 10,000 boxes cost {:.2}x and {:.2}x one with 100",
        slower("boxes-100", "boxes-3"),
        slower("boxes-1000", "boxes-100"),
        slower("boxes-10000", "boxes-100")
    );
}
