//! Text tables of a run's measures, laid out like [M97] Tables 3 to 5.

use std::fmt::Write;
use subsume_runtime::protocol::RunReport;

fn number(value: Option<f64>, decimals: usize) -> String {
    value.map_or("-".to_string(), |value| format!("{value:.decimals$}"))
}

/// Per-behavior measures (one column per behavior) and the whole-robot measures.
pub fn run_tables(report: &RunReport) -> String {
    let mut out = String::new();
    let protocol = &report.protocol;
    let _ = writeln!(
        out,
        "{} on {}: {} trials x {} moves, seed {}{}",
        report.architecture,
        report.world,
        protocol.trials,
        protocol.steps,
        protocol.seed,
        if report.tables_loaded { ", tables reloaded before every trial" } else { "" }
    );
    let names = &report.behavior_order;
    let width = names.iter().map(String::len).max().unwrap_or(8).max(9);
    let _ = write!(out, "\n{:<26}", "");
    for name in names {
        let _ = write!(out, " {:>width$}", name.to_uppercase());
    }
    let _ = writeln!(out);
    type Getter = fn(&subsume_runtime::measures::BehaviorMeasures) -> String;
    let rows: [(&str, Getter); 8] = [
        ("average reward", |m| number(m.average_reward, 3)),
        ("performance rating %", |m| number(m.performance_rating.map(|rating| rating * 100.0), 0)),
        ("% time active", |m| format!("{:.0}", m.active_pct)),
        ("% zero-value rewards", |m| number(m.zero_reward_pct, 0)),
        ("sensor states reached", |m| m.states_reached.to_string()),
        ("table entries reached", |m| m.entries_reached.to_string()),
        ("entries per move", |m| number(m.entries_per_move, 2)),
        ("moves in control", |m| m.steps.to_string()),
    ];
    for (label, get) in rows {
        let _ = write!(out, "{label:<26}");
        for name in names {
            let cell = report.behaviors.get(name).map_or("-".to_string(), get);
            let _ = write!(out, " {cell:>width$}");
        }
        let _ = writeln!(out);
    }
    let m = &report.measures;
    let _ = writeln!(out);
    let robot_rows = [
        ("total distance travelled", format!("{:.0} ft", m.distance_ft)),
        ("average distance per move", format!("{:.1} in", m.average_move_in)),
        ("area covered", format!("{:.0} sq ft", m.area_sqft)),
        ("table entries per move", format!("{:.3}", m.entries_per_move)),
        ("box touches", m.box_touches.to_string()),
        ("total distance boxes pushed", format!("{:.0} ft", m.box_distance_ft)),
        ("box-pushing steps", m.box_pushing_steps.to_string()),
        ("% zero-value rewards (all behaviors)", number(m.zero_reward_pct, 0)),
        ("random moves at stall limit", m.stall_moves.to_string()),
        ("moves with no behavior in control", m.idle_steps.to_string()),
    ];
    for (label, value) in robot_rows {
        let _ = writeln!(out, "{label:<34} {value}");
    }
    out
}

/// The run's measures in long CSV form: `scope,name,measure,value`.
pub fn run_csv(report: &RunReport) -> String {
    let mut out = String::from("scope,name,measure,value\n");
    let m = &report.measures;
    for (measure, value) in [
        ("moves", Some(m.moves as f64)),
        ("distance_ft", Some(m.distance_ft)),
        ("average_move_in", Some(m.average_move_in)),
        ("area_sqft", Some(m.area_sqft)),
        ("entries_per_move", Some(m.entries_per_move)),
        ("box_touches", Some(m.box_touches as f64)),
        ("box_distance_ft", Some(m.box_distance_ft)),
        ("box_pushing_steps", Some(m.box_pushing_steps as f64)),
        ("zero_reward_pct", m.zero_reward_pct),
        ("stall_moves", Some(m.stall_moves as f64)),
        ("idle_steps", Some(m.idle_steps as f64)),
    ] {
        let _ = writeln!(out, "robot,,{measure},{}", value.map_or(String::new(), |value| value.to_string()));
    }
    for name in &report.behavior_order {
        let Some(b) = report.behaviors.get(name) else { continue };
        for (measure, value) in [
            ("steps", Some(b.steps as f64)),
            ("average_reward", b.average_reward),
            ("performance_rating", b.performance_rating),
            ("active_pct", Some(b.active_pct)),
            ("zero_reward_pct", b.zero_reward_pct),
            ("states_reached", Some(b.states_reached as f64)),
            ("entries_reached", Some(b.entries_reached as f64)),
            ("entries_per_move", b.entries_per_move),
        ] {
            let _ =
                writeln!(out, "behavior,{name},{measure},{}", value.map_or(String::new(), |value| value.to_string()));
        }
    }
    out
}
