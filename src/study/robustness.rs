//! The robustness table: one row per published comparison, one column per reading, each cell
//! whether the published direction holds under that reading, beside the default reading's
//! numbers. It shows which conclusions belong to the architecture and which to a modelling
//! choice.

use crate::study::readings::Reading;
use crate::study::stats::{Estimate, Verdict};
use crate::study::summary::{ComparisonResult, StudySummary};
use crate::study::write::format_estimate;
use serde::Serialize;
use std::fmt::Write;

/// What became of a published direction under one reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Holds,
    /// The interval of the difference contains zero.
    NoDifference,
    /// The other direction is found.
    Reversed,
}

impl Outcome {
    fn of(result: &ComparisonResult) -> Outcome {
        // A claim that A is not ahead fails only on a firm "A ahead", which is its reverse.
        match (result.holds, result.verdict) {
            (true, _) => Outcome::Holds,
            (false, Verdict::NoDifference) => Outcome::NoDifference,
            (false, _) => Outcome::Reversed,
        }
    }

    fn word(self) -> &'static str {
        match self {
            Outcome::Holds => "holds",
            Outcome::NoDifference => "no difference",
            Outcome::Reversed => "**reversed**",
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub study: String,
    pub claim: String,
    pub source: String,
    /// A - B under the default reading.
    pub default_difference: Estimate,
    /// Per reading, in the readings file's order; `None` where the reading's study lacks the row.
    pub outcomes: Vec<(String, Option<Outcome>)>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Robustness {
    pub readings: Vec<Reading>,
    pub rows: Vec<Row>,
}

/// Builds the table from the default reading's summaries and every reading's.
pub fn robustness(readings: &[Reading], summaries: &[StudySummary]) -> Robustness {
    let mut rows = Vec::new();
    for base in summaries.iter().filter(|summary| !summary.name.contains('@')) {
        for comparison in &base.comparisons {
            let outcomes = readings
                .iter()
                .map(|reading| {
                    let name =
                        if reading.is_default() { base.name.clone() } else { format!("{}@{}", base.name, reading.id) };
                    let found = summaries
                        .iter()
                        .find(|summary| summary.name == name)
                        .and_then(|summary| {
                            summary
                                .comparisons
                                .iter()
                                .find(|other| other.comparison.claim == comparison.comparison.claim)
                        })
                        .map(Outcome::of);
                    (reading.id.clone(), found)
                })
                .collect();
            rows.push(Row {
                study: base.name.clone(),
                claim: comparison.comparison.claim.clone(),
                source: comparison.comparison.source.clone(),
                default_difference: comparison.diff,
                outcomes,
            });
        }
    }
    Robustness { readings: readings.to_vec(), rows }
}

impl Robustness {
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "\n## Which published conclusions survive every reading\n");
        let _ = writeln!(
            out,
            "Each column reruns both studies with one modelling choice changed (the readings of \
             `studies/readings.toml`); a cell says whether the published direction holds there. The \
             default column's difference is A - B with its 95% interval.\n"
        );
        for reading in &self.readings {
            let _ = writeln!(out, "- `{}` ({}): {}", reading.id, reading.label, reading.argument);
        }
        let _ = write!(out, "\n| study | claim | A - B, default (95% CI) |");
        for reading in &self.readings {
            let _ = write!(out, " {} |", reading.id);
        }
        let _ = write!(out, "\n|---|---|---|");
        for _ in &self.readings {
            let _ = write!(out, "---|");
        }
        let _ = writeln!(out);
        for row in &self.rows {
            let _ = write!(
                out,
                "| {} | {} ({}) | {} |",
                row.study,
                row.claim,
                row.source,
                format_estimate(&row.default_difference)
            );
            for (_, outcome) in &row.outcomes {
                let _ = write!(out, " {} |", outcome.map_or("-", Outcome::word));
            }
            let _ = writeln!(out);
        }
        let _ = writeln!(out, "\n| reading | holds | no difference | reversed |\n|---|---|---|---|");
        for (index, reading) in self.readings.iter().enumerate() {
            let count = |wanted: Outcome| {
                self.rows
                    .iter()
                    .filter(|row| row.outcomes.get(index).and_then(|(_, outcome)| *outcome) == Some(wanted))
                    .count()
            };
            let _ = writeln!(
                out,
                "| `{}` | {} | {} | {} |",
                reading.id,
                count(Outcome::Holds),
                count(Outcome::NoDifference),
                count(Outcome::Reversed)
            );
        }
        let always: Vec<&Row> = self
            .rows
            .iter()
            .filter(|row| row.outcomes.iter().all(|(_, outcome)| *outcome == Some(Outcome::Holds)))
            .collect();
        let _ =
            writeln!(out, "\n{} of {} published comparisons hold under every reading.", always.len(), self.rows.len());
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::file::{Comparison, Expectation};

    fn result(expect: Expectation, interval: [f64; 2]) -> ComparisonResult {
        let diff = Estimate { mean: (interval[0] + interval[1]) / 2.0, ci95: interval, n: 10 };
        let verdict = Verdict::of(&diff);
        let holds = match expect {
            Expectation::AAhead => verdict == Verdict::AAhead,
            Expectation::BAhead => verdict == Verdict::BAhead,
            Expectation::ANotAhead => verdict != Verdict::AAhead,
        };
        ComparisonResult {
            comparison: Comparison {
                claim: "c".into(),
                source: "s".into(),
                measure: "measures.moves".into(),
                relative_to: None,
                a: "a".into(),
                b: "b".into(),
                expect,
            },
            a_estimate: diff,
            b_estimate: diff,
            diff,
            p_a_beats_b: 0.5,
            verdict,
            holds,
        }
    }

    #[test]
    fn outcomes_follow_the_expected_direction() {
        assert_eq!(Outcome::of(&result(Expectation::AAhead, [1.0, 2.0])), Outcome::Holds);
        assert_eq!(Outcome::of(&result(Expectation::AAhead, [-1.0, 2.0])), Outcome::NoDifference);
        assert_eq!(Outcome::of(&result(Expectation::AAhead, [-2.0, -1.0])), Outcome::Reversed);
        assert_eq!(Outcome::of(&result(Expectation::BAhead, [-2.0, -1.0])), Outcome::Holds);
        assert_eq!(Outcome::of(&result(Expectation::BAhead, [1.0, 2.0])), Outcome::Reversed);
        assert_eq!(Outcome::of(&result(Expectation::ANotAhead, [1.0, 2.0])), Outcome::Reversed);
        assert_eq!(Outcome::of(&result(Expectation::ANotAhead, [-1.0, 2.0])), Outcome::Holds);
    }
}
