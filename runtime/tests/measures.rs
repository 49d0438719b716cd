//! Whole-run measures computed by hand on tiny worlds and fixed policies.

mod common;

use common::{fixed_policy, room, setup};
use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::SourceFile;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, RunOptions, TablesText, UnsignedTables};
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

#[test]
fn a_transfer_run_counts_only_states_its_loaded_tables_lack() {
    let architecture = "architecture learner {\n robot obelix\n behavior only {\n applicable always\n \
                        reward { 1 if forward\n 0 otherwise }\n }\n subsumption { only }\n}\n";
    let fresh = setup(architecture, &room(""), &[], 1, 40).unwrap();
    let seen = fresh.run(1, RunOptions::default()).report.behaviors["only"].states_reached;
    assert!(seen > 0);
    // Tables that hold a row for every reachable state (3^8 x 2 x 2): nothing the run meets is new.
    let plan = fresh.plan();
    let rows: Vec<String> = (0..26_244).map(|key| format!("[{key}, [1.0, 0.0, 0.0, 0.0, 0.0]]")).collect();
    let tables = format!(
        "{{\"format\": \"subsume-tables\", \"version\": 1, \"architecture\": \"learner\", \"robot\": \"obelix\", \
         \"state_bits\": {}, \"behaviors\": [{{\"name\": \"only\", \"encoding\": \"dense-states\", \"actions\": 5, \
         \"rows\": [{}]}}]}}",
        serde_json::to_string(&plan.state_bits).unwrap(),
        rows.join(", ")
    );
    let source = SourceFile::new("learner.arch", architecture);
    let compiled = subsume_dsl::compile(&source, &ProfileLibrary::default());
    let world = room("");
    let transfer = Experiment::new(ExperimentSetup {
        plan: compiled.plan.unwrap(),
        profile: compiled.profile.unwrap(),
        world: NamedText { origin: "world.toml", text: &world },
        overrides: &[],
        tables: Some(TablesText {
            file: NamedText { origin: "all.json", text: &tables },
            // Written by hand here, so without a checksum.
            unsigned: UnsignedTables::Load,
        }),
        trials: 1,
        steps: 40,
    })
    .unwrap();
    let report = transfer.run(1, RunOptions::default()).report;
    assert!(report.tables_loaded);
    assert_eq!(report.behaviors["only"].states_reached, 0, "every state was in the loaded tables");
}
