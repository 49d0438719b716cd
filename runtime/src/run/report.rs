//! What a run gives: its measures per behavior and for the whole robot, and the learning
//! curve, in a versioned, deterministic document (`subsume run --json`).

use crate::run::experiment::Protocol;
use crate::run::measures::{BehaviorMeasures, LearningCurve, RobotMeasures};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub(crate) const REPORT_FORMAT: &str = "subsume-run";
pub(crate) const REPORT_VERSION: u32 = 1;

/// How many points the learning curve has (at most; fewer for very short runs).
const CURVE_POINTS: u64 = 100;

/// Moves between two points of the learning curve of a run this long: the one spacing used by
/// the trial loop and by every plot of a curve.
pub fn curve_spacing(trials: u32, steps: u32) -> u64 {
    (u64::from(trials) * u64::from(steps) / CURVE_POINTS).max(1)
}

/// A run's results: deterministic for the same plan, world, protocol and tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    pub format: String,
    pub version: u32,
    pub architecture: String,
    pub world: String,
    pub robot: String,
    pub protocol: Protocol,
    /// The `KEY=VALUE` overrides the run was made with, in order (none: the files as written).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
    pub tables_loaded: bool,
    pub measures: RobotMeasures,
    pub behaviors: BTreeMap<String, BehaviorMeasures>,
    /// Behavior names in plan order, for printing.
    pub behavior_order: Vec<String>,
    pub learning_curve: LearningCurve,
}

impl RunReport {
    /// Every measure as `measures.NAME` or `behaviors.BEHAVIOR.NAME`, leaving out those that
    /// are undefined (a behavior that never had control has no average reward).
    pub fn flat_measures(&self) -> BTreeMap<String, f64> {
        let mut flat = BTreeMap::new();
        for (name, value) in fields_of(&self.measures) {
            if let Some(number) = value.as_f64() {
                flat.insert(format!("measures.{name}"), number);
            }
        }
        for (behavior, measures) in &self.behaviors {
            for (name, value) in fields_of(measures) {
                if let Some(number) = value.as_f64() {
                    flat.insert(format!("behaviors.{behavior}.{name}"), number);
                }
            }
        }
        flat
    }

    /// Every measure, undefined ones as `None`: the robot's, then each behavior's in plan
    /// order, names sorted within each. `behavior` is `None` for the robot's measures.
    pub fn every_measure(&self) -> Vec<(Option<&str>, String, Option<f64>)> {
        let mut rows: Vec<(Option<&str>, String, Option<f64>)> =
            fields_of(&self.measures).into_iter().map(|(name, value)| (None, name, value.as_f64())).collect();
        for behavior in &self.behavior_order {
            let Some(measures) = self.behaviors.get(behavior) else { continue };
            rows.extend(
                fields_of(measures).into_iter().map(|(name, value)| (Some(behavior.as_str()), name, value.as_f64())),
            );
        }
        rows
    }

    /// The robot's measure names, sorted.
    pub(crate) fn robot_measure_names() -> Vec<String> {
        fields_of(&RobotMeasures::default()).into_iter().map(|(name, _)| name).collect()
    }

    /// A behavior's measure names, sorted.
    pub(crate) fn behavior_measure_names() -> Vec<String> {
        fields_of(&BehaviorMeasures::default()).into_iter().map(|(name, _)| name).collect()
    }

    /// The measure names a report of this architecture can have, for checking a study. Read
    /// off the serialised measure types, so the list can never drift from what `--json` writes.
    pub fn measure_names<'a>(behaviors: impl IntoIterator<Item = &'a str>) -> Vec<String> {
        let mut names: Vec<String> =
            Self::robot_measure_names().iter().map(|name| format!("measures.{name}")).collect();
        let behavior = Self::behavior_measure_names();
        for name in behaviors {
            names.extend(behavior.iter().map(|measure| format!("behaviors.{name}.{measure}")));
        }
        names
    }
}

/// The fields of a measure record in declaration order. The records are plain structs of
/// numbers, so serialising them cannot fail; an empty list would only mean no measures.
fn fields_of<T: Serialize>(record: &T) -> Vec<(String, serde_json::Value)> {
    match serde_json::to_value(record) {
        Ok(serde_json::Value::Object(fields)) => fields.into_iter().collect(),
        _ => Vec::new(),
    }
}
