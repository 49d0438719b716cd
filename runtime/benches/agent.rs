//! Whole agent steps per second (sense, arbitrate, choose, act, reward, learn, measure) for the
//! 3- and 6-behavior robots on each world, dense and sparse tables, and in one room with 3 and
//! with 100 boxes, each as a ratio to the floor kernel run in this same process; and a count of
//! heap allocations per step.
//!
//!     cargo bench -p subsume-runtime --bench agent

mod floor_kernel;
mod rooms;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;
use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::SourceFile;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, RunOptions};
use subsume_runtime::run::Experiment;

/// Counts allocations, so that the step loop's can be measured.
struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        unsafe { System.dealloc(pointer, layout) }
    }
    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(pointer, layout, size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const STEPS: u32 = 1_000_000;

/// The experiment of one shipped architecture on one shipped world, one trial of `steps` moves.
fn experiment(name: &str, world: &str, table: &str, steps: u32) -> Experiment {
    let world_path = format!("{}/../worlds/{world}.toml", env!("CARGO_MANIFEST_DIR"));
    let world_text = std::fs::read_to_string(&world_path).unwrap();
    experiment_in(name, &world_path, &world_text, table, steps)
}

/// The experiment of one shipped architecture on the world of `world_text`.
fn experiment_in(name: &str, world_path: &str, world_text: &str, table: &str, steps: u32) -> Experiment {
    let path = format!("{}/../architectures/{name}.arch", env!("CARGO_MANIFEST_DIR"));
    let source = SourceFile::new(&path, std::fs::read_to_string(&path).unwrap());
    let compiled = subsume_dsl::compile(&source, &ProfileLibrary::default());
    Experiment::new(ExperimentSetup {
        plan: compiled.plan.unwrap(),
        profile: compiled.profile.unwrap(),
        world: NamedText { origin: world_path, text: world_text },
        overrides: &[format!("learner.table={table}")],
        tables: None,
        trials: 1,
        steps,
    })
    .unwrap()
}

/// Agent steps per second and allocations per step beyond a fixed start-up cost: a run of
/// `steps` against one of `steps / 2`, so that one-off allocations cancel.
fn agent_rate(half: &Experiment, full: &Experiment) -> (f64, f64) {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    std::hint::black_box(half.run(9, RunOptions::default()));
    let allocations_half = ALLOCATIONS.load(Ordering::Relaxed) - before;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let started = Instant::now();
    std::hint::black_box(full.run(9, RunOptions::default()));
    let seconds = started.elapsed().as_secs_f64();
    let allocations_full = ALLOCATIONS.load(Ordering::Relaxed) - before;
    let steps = full.steps();
    (f64::from(steps) / seconds, (allocations_full as f64 - allocations_half as f64) / f64::from(half.steps()))
}

fn main() {
    println!(
        "{:<10} {:<10} {:<7} {:>12} {:>12} {:>7} {:>12}",
        "robot", "world", "table", "steps/s", "kernel/s", "ratio", "allocs/step"
    );
    // A warm-up, not reported: right after `cargo bench` has built the bench, the first timed
    // runs ran up to a third slower (the kernel's as much as the agent's), which made the first
    // row read low.
    floor_kernel::floor_kernel_rate(STEPS as usize);
    let warm_up = experiment("obelix3", "original", "dense", STEPS / 2);
    agent_rate(&warm_up, &warm_up);
    for name in ["obelix3", "obelix6"] {
        for world_name in ["original", "cluttered", "sparse"] {
            for label in ["dense", "sparse"] {
                if label == "sparse" && world_name != "original" {
                    continue;
                }
                let (half, full) =
                    (experiment(name, world_name, label, STEPS / 2), experiment(name, world_name, label, STEPS));
                let (kernel, rate, ratio, allocations) = median_round(&half, &full, ROUNDS);
                println!(
                    "{:<10} {:<10} {:<7} {:>12.0} {:>12.0} {:>6.2}x {:>12.4}",
                    name, world_name, label, rate, kernel, ratio, allocations
                );
            }
        }
    }
    // A room of boxes as the simulator bench makes it, with 3 and with 100 boxes: the whole
    // step's cost of the boxes, learner and all (the simulator bench has the sensing and moving
    // alone).
    let mut by_boxes = Vec::new();
    for name in ["obelix3", "obelix6"] {
        for boxes in [3, 100] {
            let text = rooms::room_of_boxes(boxes, 1.0);
            let world = format!("boxes-{boxes}");
            let (half, full) = (
                experiment_in(name, &world, &text, "dense", STEPS / 2),
                experiment_in(name, &world, &text, "dense", STEPS),
            );
            let (kernel, rate, ratio, allocations) = median_round(&half, &full, ROUNDS);
            println!(
                "{:<10} {:<10} {:<7} {:>12.0} {:>12.0} {:>6.2}x {:>12.4}",
                name, world, "dense", rate, kernel, ratio, allocations
            );
            by_boxes.push(ratio);
        }
    }
    if let [three_3, three_100, six_3, six_100] = by_boxes[..] {
        println!(
            "a whole step with 100 boxes in the room costs {:.2}x one with 3 (obelix3), {:.2}x (obelix6)",
            three_3 / three_100,
            six_3 / six_100
        );
    }
    // [MC91]'s clustering learner, on fewer moves: it is far slower per step than a table.
    let steps = STEPS / 10;
    for name in ["obelix3_clustering", "monolithic_clustering"] {
        let (half, full) =
            (experiment(name, "original", "dense", steps / 2), experiment(name, "original", "dense", steps));
        let (kernel, rate, ratio, allocations) = median_round(&half, &full, 3);
        println!(
            "{:<10} {:<10} {:<7} {:>12.0} {:>12.0} {:>6.2}x {:>12.4}",
            name.trim_end_matches("_clustering"),
            "original",
            "clusters",
            rate,
            kernel,
            ratio,
            allocations
        );
    }
}

/// Rounds of each row: the kernel, then the agent, back to back.
const ROUNDS: usize = 5;

/// `rounds` rounds of the kernel then the agent; the round of median ratio, as (kernel rate,
/// agent rate, ratio, allocations per step). Each round's ratio compares two runs a second
/// apart, and the median of several drops the rounds that the machine's other work slowed
/// (this shared machine's speed drifts by up to a third within a minute).
fn median_round(half: &Experiment, full: &Experiment, rounds: usize) -> (f64, f64, f64, f64) {
    let mut results: Vec<(f64, f64, f64, f64)> = (0..rounds)
        .map(|_| {
            let kernel = floor_kernel::floor_kernel_rate(STEPS as usize);
            let (rate, allocations) = agent_rate(half, full);
            (kernel, rate, rate / kernel, allocations)
        })
        .collect();
    results.sort_by(|a, b| a.2.total_cmp(&b.2));
    results[rounds / 2]
}
