//! Traces record what replays show: every column whole, and every move's reason consistent
//! with the wiring that chose the behavior in control.

mod common;

use common::{setup, shipped};
use subsume_runtime::run::experiment::RunOptions;
use subsume_runtime::run::trace::{Trace, WiringSketch, NO_BEHAVIOR};

fn trace_of(architecture: &str, world: &str, trials: u32, steps: u32) -> Trace {
    let experiment = setup(&shipped(architecture), &shipped(world), &[], trials, steps).unwrap();
    experiment.run(3, RunOptions { record_trace: true, reload_tables: None }).trace.unwrap()
}

#[test]
fn a_trace_round_trips_and_its_columns_are_whole() {
    let trace = trace_of("architectures/obelix6.arch", "worlds/original.toml", 3, 200);
    let text = serde_json::to_string(&trace).unwrap();
    let read = Trace::from_json("t.json", &text).unwrap();
    assert_eq!(read, trace);
    assert_eq!(read.trials.len(), 3);
    for trial in &read.trials {
        assert_eq!(trial.moves(), 200);
        assert_eq!(trial.robot.len(), 201);
        // A box is where its last push left it, and pushes are in move order.
        assert!(trial.pushes.windows(2).all(|pair| pair[0].0 <= pair[1].0));
        let after = trial.boxes_after(trial.moves());
        for (index, path) in trial.box_paths().iter().enumerate() {
            assert_eq!(after[index], *path.last().unwrap());
        }
    }
    // A damaged trace (a column cut short) is refused, not drawn.
    let mut damaged = trace.clone();
    damaged.trials[0].actions.pop();
    let message = Trace::from_json("t.json", &serde_json::to_string(&damaged).unwrap()).unwrap_err();
    assert!(message.contains("different lengths"), "{message}");
}

/// Traces no recording makes are refused with what is wrong, before anything is drawn.
#[test]
fn impossible_traces_are_refused() {
    let trace = trace_of("architectures/obelix3.arch", "worlds/original.toml", 1, 50);
    type Damage = fn(&mut Trace);
    let cases: [(&str, Damage); 7] = [
        ("no trial", |trace| trace.trials.clear()),
        ("the arena", |trace| trace.arena_in = [-144.0, 120.0]),
        ("the coverage cell", |trace| trace.coverage_cell_in = 0.0),
        ("coverage columns", |trace| trace.coverage_columns = 0),
        ("outside the", |trace| trace.trials[0].robot[3] = [1e30, 5.0, 0.0]),
        ("outside the", |trace| trace.trials[0].percepts[2] = 1 << 30),
        ("a bit past", |trace| trace.sensors.bump_bit = 99),
    ];
    for (expected, damage) in cases {
        let mut damaged = trace.clone();
        damage(&mut damaged);
        let message = Trace::from_json("t.json", &serde_json::to_string(&damaged).unwrap()).unwrap_err();
        assert!(message.contains(expected), "{expected}: {message}");
    }
}

#[test]
fn fsm_reasons_name_the_rule_that_moved_the_machine() {
    let trace = trace_of("architectures/obelix6.arch", "worlds/original.toml", 5, 300);
    assert!(matches!(trace.wiring, WiringSketch::Fsm { .. }));
    let mut changes = 0;
    for trial in &trace.trials {
        assert_eq!(trace.reasons[usize::from(trial.reasons[0])], format!("the trial starts in `{}`", "find"));
        for index in 1..trial.moves() {
            let (before, now) = (trial.active[index - 1], trial.active[index]);
            let reason = &trace.reasons[usize::from(trial.reasons[index])];
            let (from, to) = (&trace.behaviors[usize::from(before)], &trace.behaviors[usize::from(now)]);
            if before != now {
                changes += 1;
                assert!(reason.starts_with(&format!("`{from}` -> `{to}`")), "move {index}: {from} -> {to} by {reason}");
            } else {
                assert!(
                    reason.starts_with(&format!("`{from}` -> `{from}`"))
                        || reason == &format!("no rule fired: stays in `{from}`"),
                    "move {index}: stayed in {from} by {reason}"
                );
            }
        }
    }
    assert!(changes > 20, "only {changes} transitions in 1,500 moves");
}

#[test]
fn subsumption_reasons_say_whether_a_behavior_applied_or_kept_control() {
    let trace = trace_of("architectures/obelix3.arch", "worlds/original.toml", 5, 300);
    let WiringSketch::Subsumption { priority } = &trace.wiring else { panic!("obelix3 is subsumption") };
    assert_eq!(priority.len(), 3);
    let mut by_history = 0;
    for trial in &trace.trials {
        for index in 0..trial.moves() {
            let active = trial.active[index];
            if active == NO_BEHAVIOR {
                assert_eq!(trial.reasons[index], NO_BEHAVIOR);
                continue;
            }
            let reason = trial.reasons[index];
            assert_eq!(reason / 2, active, "move {index}");
            by_history += usize::from(reason % 2);
            let name = &trace.behaviors[usize::from(active)];
            assert!(trace.reasons[usize::from(reason)].starts_with(&format!("`{name}`")));
        }
    }
    assert!(by_history > 0, "the pusher's history never kept it in control");
}

#[test]
fn an_old_trace_is_refused_with_what_to_do() {
    let old = r#"{"format":"subsume-trace","version":1,"world":"w","architecture":"a","coverage_cell_in":1.0,"coverage_columns":1,"trials":[]}"#;
    let message = Trace::from_json("old.json", old).unwrap_err();
    assert!(message.contains("version 1") && message.contains("record the run again"), "{message}");
}
