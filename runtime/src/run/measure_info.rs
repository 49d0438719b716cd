//! What every measure means: its label, unit, which direction is better, and the range its
//! values can take. One table, read by verdicts, report labels, plot axes, CSV headers and
//! `subsume measures`; a test checks that it covers every field a report writes.

use serde::Serialize;

/// Which way a measure improves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    HigherIsBetter,
    LowerIsBetter,
    /// Neither: a description of behavior (time active, states reached), not a goal.
    Neither,
}

/// The values a measure can take.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Range {
    /// A whole number of events, 0 or more.
    Count,
    /// From 0 to 100.
    Percentage,
    /// From 0 to 1.
    Ratio,
    /// A quantity of 0 or more (a distance, an area, a rate).
    NonNegative,
    /// Any number (an average reward can be negative).
    Unbounded,
}

impl Range {
    /// The smallest and largest value, where there are bounds.
    pub fn bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Range::Count | Range::NonNegative => (Some(0.0), None),
            Range::Percentage => (Some(0.0), Some(100.0)),
            Range::Ratio => (Some(0.0), Some(1.0)),
            Range::Unbounded => (None, None),
        }
    }

    pub fn is_bounded(self) -> bool {
        self != Range::Unbounded
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeasureInfo {
    /// The field name in a run report (`distance_ft`).
    pub name: &'static str,
    pub label: &'static str,
    /// The unit, empty for a pure number.
    pub unit: &'static str,
    pub direction: Direction,
    pub range: Range,
    pub definition: &'static str,
}

use Direction::{HigherIsBetter, LowerIsBetter, Neither};

const fn info(
    name: &'static str,
    label: &'static str,
    unit: &'static str,
    direction: Direction,
    range: Range,
    definition: &'static str,
) -> MeasureInfo {
    MeasureInfo { name, label, unit, direction, range, definition }
}

/// The whole robot's measures (`measures.NAME`). [M97] reads travel, area, touches and pushed
/// distance as effectiveness (more is better) and zero-value rewards as wasted feedback.
pub const ROBOT_MEASURES: &[MeasureInfo] = &[
    info("moves", "moves", "moves", Neither, Range::Count, "Moves made, every trial together."),
    info(
        "distance_ft",
        "distance travelled",
        "ft",
        HigherIsBetter,
        Range::NonNegative,
        "Total distance the robot's centre travelled.",
    ),
    info(
        "average_move_in",
        "average distance per move",
        "in",
        HigherIsBetter,
        Range::NonNegative,
        "Distance travelled over moves; turns count zero.",
    ),
    info(
        "area_sqft",
        "area covered",
        "sq ft",
        HigherIsBetter,
        Range::NonNegative,
        "Each trial's covered floor, summed over trials ([M97]'s 'total area covered in 10 trials').",
    ),
    info(
        "area_union_sqft",
        "area covered in any trial",
        "sq ft",
        HigherIsBetter,
        Range::NonNegative,
        "Floor covered in any trial, counted once (at most the arena).",
    ),
    info(
        "entries_per_move",
        "table entries per move",
        "entries/move",
        Neither,
        Range::NonNegative,
        "Table entries changed by learning, every behavior together, over moves.",
    ),
    info(
        "box_touches",
        "box touches",
        "touches",
        HigherIsBetter,
        Range::Count,
        "Times a forward move came into contact with a box it was not already touching.",
    ),
    info(
        "box_distance_ft",
        "distance boxes were pushed",
        "ft",
        HigherIsBetter,
        Range::NonNegative,
        "Manhattan distance boxes moved, every box together ([M97]).",
    ),
    info(
        "box_pushing_steps",
        "box-pushing steps",
        "moves",
        HigherIsBetter,
        Range::Count,
        "Moves that displaced a box by 0.1 in or more ([MC91] Table 2: actually pushing it).",
    ),
    info(
        "box_pushing_steps_sensed",
        "box-pushing steps, sensed",
        "moves",
        HigherIsBetter,
        Range::Count,
        "Forward moves with BUMP before and after and not STUCK after ([MC91]'s definition).",
    ),
    info(
        "zero_reward_pct",
        "zero-value rewards",
        "%",
        LowerIsBetter,
        Range::Percentage,
        "Rewards of value 0 over all rewarded moves, every behavior together.",
    ),
    info(
        "stall_moves",
        "random moves at a stall limit",
        "moves",
        LowerIsBetter,
        Range::Count,
        "Random moves made because a behavior went too long without moving forward.",
    ),
    info(
        "idle_steps",
        "moves with no behavior in control",
        "moves",
        Neither,
        Range::Count,
        "Moves in which no behavior wanted control (the robot moved forward).",
    ),
];

/// Each behavior's measures (`behaviors.BEHAVIOR.NAME`).
pub const BEHAVIOR_MEASURES: &[MeasureInfo] = &[
    info("steps", "moves in control", "moves", Neither, Range::Count, "Moves in which the behavior was in control."),
    info(
        "average_reward",
        "average reward",
        "",
        HigherIsBetter,
        Range::Unbounded,
        "Sum of the behavior's rewards over its moves in control.",
    ),
    info(
        "performance_rating",
        "performance rating",
        "",
        HigherIsBetter,
        Range::Ratio,
        "(average reward - smallest reward) / (largest - smallest reward).",
    ),
    info("active_pct", "time active", "%", Neither, Range::Percentage, "Moves in control over all moves."),
    info(
        "zero_reward_pct",
        "zero-value rewards",
        "%",
        LowerIsBetter,
        Range::Percentage,
        "Rewards of value 0 over the behavior's rewarded moves.",
    ),
    info(
        "states_reached",
        "sensor states reached",
        "states",
        Neither,
        Range::Count,
        "Distinct sensor states met in control (in a transfer run, those its loaded tables lacked).",
    ),
    info(
        "entries_reached",
        "table entries reached",
        "entries",
        Neither,
        Range::Count,
        "Table entries (or clusters) changed by learning, spread included.",
    ),
    info(
        "entries_per_move",
        "entries per move",
        "entries/move",
        Neither,
        Range::NonNegative,
        "Table entries reached over moves in control.",
    ),
    info(
        "average_reward_first_half",
        "average reward, first half",
        "",
        HigherIsBetter,
        Range::Unbounded,
        "Average reward of the behavior's moves in the first half of the run's moves.",
    ),
    info(
        "average_reward_second_half",
        "average reward, second half",
        "",
        HigherIsBetter,
        Range::Unbounded,
        "Average reward of the behavior's moves in the second half of the run's moves.",
    ),
];

/// The description of a measure by its full name (`measures.NAME` or
/// `behaviors.BEHAVIOR.NAME`), and the behavior it belongs to.
pub fn measure_info(full_name: &str) -> Option<(MeasureInfo, Option<&str>)> {
    if let Some(name) = full_name.strip_prefix("measures.") {
        return ROBOT_MEASURES.iter().find(|info| info.name == name).map(|info| (*info, None));
    }
    let rest = full_name.strip_prefix("behaviors.")?;
    let (behavior, name) = rest.rsplit_once('.')?;
    BEHAVIOR_MEASURES.iter().find(|info| info.name == name).map(|info| (*info, Some(behavior)))
}

/// A label for a measure by its full name, with its unit: `distance travelled (ft)`,
/// `PUSHER average reward`.
pub fn measure_label(full_name: &str) -> String {
    match measure_info(full_name) {
        Some((info, behavior)) => {
            let owner = behavior.map_or(String::new(), |behavior| format!("{} ", behavior.to_uppercase()));
            let unit = if info.unit.is_empty() { String::new() } else { format!(" ({})", info.unit) };
            format!("{owner}{}{unit}", info.label)
        }
        None => full_name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::report::RunReport;

    #[test]
    fn every_measure_a_report_writes_is_described_once() {
        let robot: Vec<&str> = ROBOT_MEASURES.iter().map(|info| info.name).collect();
        let behavior: Vec<&str> = BEHAVIOR_MEASURES.iter().map(|info| info.name).collect();
        let mut written = RunReport::robot_measure_names();
        written.sort();
        let mut described: Vec<String> = robot.iter().map(|name| name.to_string()).collect();
        described.sort();
        assert_eq!(written, described, "robot measures and their descriptions differ");
        let mut written = RunReport::behavior_measure_names();
        written.sort();
        let mut described: Vec<String> = behavior.iter().map(|name| name.to_string()).collect();
        described.sort();
        assert_eq!(written, described, "behavior measures and their descriptions differ");
    }

    #[test]
    fn full_names_find_their_descriptions() {
        let (info, behavior) = measure_info("measures.stall_moves").unwrap();
        assert_eq!((info.direction, behavior), (Direction::LowerIsBetter, None));
        let (info, behavior) = measure_info("behaviors.push.performance_rating").unwrap();
        assert_eq!((info.range, behavior), (Range::Ratio, Some("push")));
        assert_eq!(measure_label("behaviors.pusher.average_reward"), "PUSHER average reward");
        assert_eq!(measure_label("measures.distance_ft"), "distance travelled (ft)");
        assert!(measure_info("measures.nothing").is_none());
    }
}
