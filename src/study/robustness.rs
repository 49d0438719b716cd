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

/// What became of a published claim under one reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Holds,
    /// No firm verdict either way: inconclusive, too few seeds, or constant.
    Inconclusive,
    /// A direction was claimed, and the two are equivalent within the margin.
    Equivalent,
    /// The other direction is found, or a difference where equivalence was claimed.
    Contradicted,
}

impl Outcome {
    fn of(result: &ComparisonResult) -> Outcome {
        match (result.holds, result.paired.verdict) {
            (true, _) => Outcome::Holds,
            (false, Verdict::Inconclusive | Verdict::TooFewSeeds | Verdict::Constant) => Outcome::Inconclusive,
            (false, Verdict::Equivalent) => Outcome::Equivalent,
            (false, _) => Outcome::Contradicted,
        }
    }

    fn word(self) -> &'static str {
        match self {
            Outcome::Holds => "holds",
            Outcome::Inconclusive => "inconclusive",
            Outcome::Equivalent => "equivalent",
            Outcome::Contradicted => "**contradicted**",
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
                default_difference: comparison.paired.difference,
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
        let _ =
            writeln!(out, "\n| reading | holds | inconclusive | equivalent | contradicted |\n|---|---|---|---|---|");
        for (index, reading) in self.readings.iter().enumerate() {
            let count = |wanted: Outcome| {
                self.rows
                    .iter()
                    .filter(|row| row.outcomes.get(index).and_then(|(_, outcome)| *outcome) == Some(wanted))
                    .count()
            };
            let _ = writeln!(
                out,
                "| `{}` | {} | {} | {} | {} |",
                reading.id,
                count(Outcome::Holds),
                count(Outcome::Inconclusive),
                count(Outcome::Equivalent),
                count(Outcome::Contradicted)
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
    use crate::study::file::Expectation;
    use crate::study::summary::comparison_for_tests as result;

    #[test]
    fn outcomes_follow_the_claim() {
        let (high, low) = ([13.0, 14.0, 15.0, 14.0], [10.0, 10.5, 11.0, 10.0]);
        let (same, wide) = ([10.1, 9.9, 10.1, 9.9], [10.0, 10.0, 10.0, 10.0]);
        assert_eq!(Outcome::of(&result(Expectation::ABetter, &high, &low)), Outcome::Holds);
        assert_eq!(Outcome::of(&result(Expectation::BBetter, &high, &low)), Outcome::Contradicted);
        assert_eq!(Outcome::of(&result(Expectation::ABetter, &same, &wide)), Outcome::Equivalent);
        assert_eq!(Outcome::of(&result(Expectation::Equivalent, &same, &wide)), Outcome::Holds);
        assert_eq!(Outcome::of(&result(Expectation::Equivalent, &high, &low)), Outcome::Contradicted);
        let mixed = [15.0, 5.0, 15.0, 5.0];
        assert_eq!(Outcome::of(&result(Expectation::ABetter, &mixed, &wide)), Outcome::Inconclusive);
    }
}
