//! Whole agent steps per second (sense, arbitrate, choose, act, reward, learn, measure) for the
//! 3- and 6-behavior robots on each world, dense and sparse tables, each as a ratio to the
//! floor kernel run in this same process; and a count of heap allocations per step.
//!
//!     cargo bench -p subsume-runtime --bench agent

mod floor_kernel;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;
use subsume_dsl::plan::{Control, Plan, TableStorage};
use subsume_dsl::robot::{ProfileLibrary, RobotProfile};
use subsume_dsl::source::SourceFile;
use subsume_runtime::body::RobotBody;
use subsume_runtime::protocol::{run, Protocol, RunSetup};
use subsume_runtime::world::World;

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

fn plan(name: &str, storage: TableStorage) -> Plan {
    let path = format!("{}/../architectures/{name}.arch", env!("CARGO_MANIFEST_DIR"));
    let source = SourceFile::new(&path, std::fs::read_to_string(&path).unwrap());
    let mut plan = subsume_dsl::compile(&source, &ProfileLibrary::default()).plan.unwrap();
    for behavior in &mut plan.behaviors {
        if let Control::Learned(settings) = &mut behavior.control {
            settings.table = storage;
        }
    }
    plan
}

/// Agent steps per second and allocations per step beyond a fixed start-up cost: a run of
/// `steps` against one of `steps / 2`, so that one-off allocations cancel.
fn agent_rate(plan: &Plan, profile: &RobotProfile, body: &RobotBody, world: &World, steps: u32) -> (f64, f64) {
    let setup = |steps| RunSetup {
        profile,
        body,
        world,
        protocol: Protocol { trials: 1, steps, seed: 9 },
        load_tables: None,
        record_trace: false,
    };
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    std::hint::black_box(run(plan, &setup(steps / 2)));
    let half = ALLOCATIONS.load(Ordering::Relaxed) - before;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let started = Instant::now();
    std::hint::black_box(run(plan, &setup(steps)));
    let seconds = started.elapsed().as_secs_f64();
    let full = ALLOCATIONS.load(Ordering::Relaxed) - before;
    (f64::from(steps) / seconds, (full as f64 - half as f64) / f64::from(steps / 2))
}

fn main() {
    let profile = ProfileLibrary::default().find("obelix").unwrap().unwrap();
    let body = RobotBody::from_profile(&profile);
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../worlds/");
    println!(
        "{:<10} {:<10} {:<7} {:>12} {:>12} {:>7} {:>12}",
        "robot", "world", "table", "steps/s", "kernel/s", "ratio", "allocs/step"
    );
    for name in ["obelix3", "obelix6"] {
        for world_name in ["original", "cluttered", "sparse"] {
            let world = World::load(format!("{root}{world_name}.toml").as_ref(), &body).unwrap();
            for (storage, label) in [(TableStorage::Dense, "dense"), (TableStorage::Sparse, "sparse")] {
                if storage == TableStorage::Sparse && world_name != "original" {
                    continue;
                }
                let plan = plan(name, storage);
                let mut best = (0.0f64, 0.0f64);
                let mut kernel = 0.0f64;
                for _ in 0..2 {
                    kernel = kernel.max(floor_kernel::floor_kernel_rate(STEPS as usize));
                    let (rate, allocations) = agent_rate(&plan, &profile, &body, &world, STEPS);
                    if rate > best.0 {
                        best = (rate, allocations);
                    }
                }
                println!(
                    "{:<10} {:<10} {:<7} {:>12.0} {:>12.0} {:>6.2}x {:>12.4}",
                    name,
                    world_name,
                    label,
                    best.0,
                    kernel,
                    best.0 / kernel,
                    best.1
                );
            }
        }
    }
}
