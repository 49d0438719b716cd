//! Text tables of a run's measures, laid out like [M97] Tables 3 to 5.

use std::fmt::Write;
use subsume_runtime::run::report::RunReport;

fn number(value: Option<f64>, decimals: usize) -> String {
    value.map_or("-".to_string(), |value| format!("{value:.decimals$}"))
}

/// Per-behavior measures (one column per behavior) and the whole-robot measures.
pub fn run_tables(report: &RunReport) -> String {
    let mut out = String::new();
    let protocol = &report.protocol;
    let _ = writeln!(
        out,
        "{} on {}: {} trials x {} moves, seed {}{}{}",
        report.architecture,
        report.world,
        protocol.trials,
        protocol.steps,
        protocol.seed,
        if report.tables_loaded { ", tables reloaded before every trial" } else { "" },
        if report.overrides.is_empty() {
            String::new()
        } else {
            format!(", with --set {}", report.overrides.join(" --set "))
        }
    );
    let names = &report.behavior_order;
    let width = names.iter().map(String::len).max().unwrap_or(8).max(9);
    let _ = write!(out, "\n{:<26}", "");
    for name in names {
        let _ = write!(out, " {:>width$}", name.to_uppercase());
    }
    let _ = writeln!(out);
    type Getter = fn(&subsume_runtime::run::measures::BehaviorMeasures) -> String;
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
        ("area covered (sum over trials)", format!("{:.0} sq ft", m.area_sqft)),
        ("area covered (any trial, once)", format!("{:.0} sq ft", m.area_union_sqft)),
        ("table entries per move", format!("{:.3}", m.entries_per_move)),
        ("box touches", m.box_touches.to_string()),
        ("total distance boxes pushed", format!("{:.0} ft", m.box_distance_ft)),
        ("box-pushing steps", m.box_pushing_steps.to_string()),
        ("box-pushing steps, sensed", m.box_pushing_steps_sensed.to_string()),
        ("% zero-value rewards (all behaviors)", number(m.zero_reward_pct, 0)),
        ("random moves at stall limit", m.stall_moves.to_string()),
        ("moves with no behavior in control", m.idle_steps.to_string()),
    ];
    for (label, value) in robot_rows {
        let _ = writeln!(out, "{label:<34} {value}");
    }
    out
}

/// The run's measures in long CSV form: `scope,name,measure,value`; an undefined measure (a
/// behavior that never had control has no average reward) is an empty cell.
pub fn run_csv(report: &RunReport) -> String {
    let mut out = String::from("scope,name,measure,value\n");
    for (behavior, measure, value) in report.every_measure() {
        let scope = if behavior.is_some() { "behavior" } else { "robot" };
        let value = value.map_or(String::new(), |value| value.to_string());
        let _ = writeln!(out, "{scope},{},{measure},{value}", behavior.unwrap_or(""));
    }
    out
}
