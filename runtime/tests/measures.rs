//! Whole-run measures computed by hand on tiny worlds and fixed policies.

mod common;

use common::{fixed_policy, room, setup};
use subsume_runtime::run::experiment::RunOptions;
use subsume_runtime::run::Experiment;

fn experiment(policy: &str, world: &str, trials: u32, steps: u32) -> Experiment {
    setup(&fixed_policy(policy), world, &[], trials, steps).unwrap()
}

#[test]
fn area_is_summed_over_trials_and_counted_once_in_the_union() {
    // Turning in place covers only the start disk, the same cells in every trial.
    let spinning = experiment("left45 otherwise", &room(""), 3, 10).run(1, RunOptions::default());
    let measures = &spinning.report.measures;
    let disk = measures.area_union_sqft;
    // A 12 in disk is 0.785 sq ft; on a 1 in grid the cells it touches cover a little more.
    assert!(disk > 0.785 && disk < 1.2, "{disk}");
    assert!((measures.area_sqft - 3.0 * disk).abs() < 1e-9, "{} vs 3 x {disk}", measures.area_sqft);
    // Driving straight 4 moves of 12 in sweeps a 12 in wide, 48 in long strip plus the disk ends:
    // 12 x 48 + pi x 36 = 689 sq in = 4.79 sq ft per trial, on a 1 in grid a little more.
    let driving = experiment("forward otherwise", &room(""), 2, 4).run(1, RunOptions::default());
    let measures = &driving.report.measures;
    assert!(measures.area_union_sqft > 4.79 && measures.area_union_sqft < 5.6, "{}", measures.area_union_sqft);
    assert!((measures.area_sqft - 2.0 * measures.area_union_sqft).abs() < 1e-9);
}

#[test]
fn the_coverage_footprint_is_a_world_setting() {
    let body = experiment("left45 otherwise", &room(""), 1, 1).run(1, RunOptions::default());
    let doubled =
        experiment("left45 otherwise", &room("coverage_footprint = 24.0"), 1, 1).run(1, RunOptions::default());
    // Twice the diameter, four times the area (within the grid's rounding).
    let ratio = doubled.report.measures.area_sqft / body.report.measures.area_sqft;
    assert!(ratio > 3.5 && ratio < 4.5, "{ratio}");
}

#[test]
fn a_turn_covers_nothing_new_in_the_trace() {
    let run = experiment("left45 if forward\n forward otherwise", &room(""), 1, 6)
        .run(1, RunOptions { record_trace: true, reload_tables: None });
    let trial = &run.trace.unwrap().trials[0];
    let mut cells = trial.covered_cells.clone();
    let listed = cells.len();
    cells.sort_unstable();
    cells.dedup();
    assert_eq!(cells.len(), listed, "the trace lists a cell twice");
}
