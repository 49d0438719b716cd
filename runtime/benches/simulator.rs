//! Sense-and-act steps per second on each shipped world and on a generated map of 1,000
//! obstacles, each as a ratio to the floor kernel run in this same process.
//!
//!     cargo bench -p subsume-runtime --bench simulator

mod floor_kernel;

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

fn generated_map(obstacles: usize) -> String {
    let mut rng = Pcg64Mcg::seed_from_u64(1000);
    let side = 2400.0f32;
    let mut text = format!(
        "name = \"generated\"\nunits = \"in\"\ncoverage_cell = 3.0\nbox_size = 12.0\n[arena]\nwidth = {side}\nheight = {side}\n\
         [start]\nposition = [1200.0, 1200.0]\nheading = \"random\"\n"
    );
    let mut placed = 0;
    while placed < obstacles {
        let (x, y) = (rng.random_range(20.0..side - 20.0), rng.random_range(20.0..side - 20.0));
        let (w, h) = (rng.random_range(6.0..30.0f32), rng.random_range(6.0..30.0f32));
        if (x - 1200.0).abs() < 40.0 && (y - 1200.0).abs() < 40.0 {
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
    worlds.push(World::from_toml("generated-1000", &generated_map(1000), &body).unwrap());
    println!("{:<16} {:>14} {:>14} {:>8}", "world", "steps/s", "kernel/s", "ratio");
    let mut original_rate = 0.0;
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
        println!(
            "{:<16} {:>14.0} {:>14.0} {:>7.2}x   ({} statics, {:.2}x original's rate)",
            world.name,
            best_simulator,
            best_kernel,
            best_simulator / best_kernel,
            world.statics.len(),
            best_simulator / original_rate.max(1.0)
        );
    }
}
