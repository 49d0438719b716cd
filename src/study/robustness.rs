//! The robustness table: one row per published comparison, one column per reading, each cell
//! whether the published direction holds under that reading, beside the default reading's
//! numbers. It shows which conclusions belong to the architecture and which to a modelling
//! choice.

use crate::markdown;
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
            (false, Verdict::Inconclusive | Verdict::TooFewSeeds | Verdict::Constant | Verdict::TooManyMissing) => {
                Outcome::Inconclusive
            }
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
    /// The claim cannot be reproduced as published (a study note says why): shown, not
    /// counted.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub unreproducible: bool,
    /// Per reading, in the readings file's order; `None` where the reading's study lacks the row.
    pub outcomes: Vec<(String, Option<Outcome>)>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Robustness {
    pub readings: Vec<Reading>,
    pub rows: Vec<Row>,
    /// Per reading, in the readings file's order: how well its runs fit the papers' own
    /// per-behavior figures.
    pub fits: Vec<Fit>,
}

/// The per-behavior measures a reading's fit is scored on: what each behavior earns and how
/// much of the time it is in control, which is where a modelling choice shows first (under a
/// STUCK that no turn clears, [M97]'s UNWEDGE cannot earn what the paper reports).
const FIT_MEASURES: [&str; 3] = [".average_reward", ".active_pct", ".zero_reward_pct"];

/// A refutation needs the figures to favour the best-fitting reading at this level.
const REFUTING_LEVEL: f64 = 0.05;

/// How well one reading's runs fit the published per-behavior figures (average rewards, time
/// shares, zero-reward shares of [M97] Tables 1, 3 and 4 and [MC91]'s finder), each figure
/// being one published run: a figure fits when it lies inside the reading's 95% range of
/// single runs, the test the report gives every figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    pub reading: String,
    /// Figures inside the reading's range of single runs, of `checked`.
    pub inside: usize,
    pub checked: usize,
    /// The exact McNemar test of this reading against the best-fitting one over the same
    /// figures (two-sided; 1 for the best itself).
    pub p_against_best: f64,
    /// The figures fit this reading significantly worse than the best-fitting reading
    /// (`p_against_best` below 0.05 with more figures lost than won): the papers' own figures
    /// refute it, and its column does not count towards "holds under every plausible reading".
    pub refuted: bool,
}

/// Each reading's fit, from the figures of its summaries (the same study files, so the same
/// figures in the same order under every reading).
fn fits(readings: &[Reading], summaries: &[StudySummary]) -> Vec<Fit> {
    let bases: Vec<&str> =
        summaries.iter().filter(|summary| !summary.name.contains('@')).map(|summary| summary.name.as_str()).collect();
    let inside: Vec<Vec<Option<bool>>> = readings
        .iter()
        .map(|reading| {
            bases
                .iter()
                .filter_map(|base| summaries.iter().find(|summary| summary.name == reading.study_name(base)))
                .flat_map(|summary| &summary.figures)
                .filter(|figure| FIT_MEASURES.iter().any(|suffix| figure.figure.measure.ends_with(suffix)))
                .map(|figure| figure.published_within_prediction)
                .collect()
        })
        .collect();
    let count = |marks: &[Option<bool>]| marks.iter().filter(|mark| **mark == Some(true)).count();
    let best = (0..readings.len())
        .fold(0, |best, index| if count(&inside[index]) > count(&inside[best]) { index } else { best });
    readings
        .iter()
        .enumerate()
        .map(|(index, reading)| {
            let (mut lost, mut won) = (0, 0);
            for (mine, theirs) in inside[index].iter().zip(&inside[best]) {
                match (mine, theirs) {
                    (Some(false), Some(true)) => lost += 1,
                    (Some(true), Some(false)) => won += 1,
                    _ => {}
                }
            }
            let p_against_best = exact_mcnemar(lost, won);
            Fit {
                reading: reading.id.clone(),
                inside: count(&inside[index]),
                checked: inside[index].iter().filter(|mark| mark.is_some()).count(),
                p_against_best,
                refuted: lost > won && p_against_best < REFUTING_LEVEL,
            }
        })
        .collect()
}

/// The exact two-sided McNemar test: the chance, were each discordant figure equally likely to
/// go either way, of a split at least as uneven as `lost` against `won`.
pub(crate) fn exact_mcnemar(lost: usize, won: usize) -> f64 {
    let discordant = lost + won;
    if discordant == 0 {
        return 1.0;
    }
    // Binomial(discordant, 1/2) up to the smaller count, in logs so that no factor overflows.
    let log_half_power = discordant as f64 * 0.5f64.ln();
    let mut log_choose = 0.0;
    let mut tail = 0.0;
    for taken in 0..=lost.min(won) {
        if taken > 0 {
            log_choose += ((discordant - taken + 1) as f64).ln() - (taken as f64).ln();
        }
        tail += (log_choose + log_half_power).exp();
    }
    (2.0 * tail).min(1.0)
}

/// Builds the table from the default reading's summaries and every reading's.
pub fn robustness(readings: &[Reading], summaries: &[StudySummary]) -> Robustness {
    let mut rows = Vec::new();
    for base in summaries.iter().filter(|summary| !summary.name.contains('@')) {
        for comparison in &base.comparisons {
            let outcomes = readings
                .iter()
                .map(|reading| {
                    let name = reading.study_name(&base.name);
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
                unreproducible: comparison.comparison.unreproducible.is_some(),
                outcomes,
            });
        }
    }
    Robustness { readings: readings.to_vec(), rows, fits: fits(readings, summaries) }
}

impl Robustness {
    /// The rows that count for or against the reproduction: all but the claims unreproducible
    /// as published.
    fn counted_rows(&self) -> impl Iterator<Item = &Row> + Clone {
        self.rows.iter().filter(|row| !row.unreproducible)
    }

    /// How many counted claims hold under every reading, and under every plausible one, of
    /// how many are counted.
    pub fn survival(&self) -> (usize, usize, usize) {
        let plausible: Vec<usize> = (0..self.readings.len()).filter(|index| !self.fits[*index].refuted).collect();
        let every = |readings: &[usize]| {
            self.counted_rows()
                .filter(|row| readings.iter().all(|index| row.outcomes[*index].1 == Some(Outcome::Holds)))
                .count()
        };
        let all: Vec<usize> = (0..self.readings.len()).collect();
        (every(&all), every(&plausible), self.counted_rows().count())
    }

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
            let _ = writeln!(
                out,
                "- {} ({}): {}",
                markdown::code(&reading.id),
                markdown::text(&reading.label),
                markdown::text(&reading.argument)
            );
        }
        let _ = write!(out, "\n| study | claim | A - B, default (95% CI) |");
        for reading in &self.readings {
            let _ = write!(out, " {} |", markdown::text(&reading.id));
        }
        let _ = write!(out, "\n|---|---|---|");
        for _ in &self.readings {
            let _ = write!(out, "---|");
        }
        let _ = writeln!(out);
        for row in &self.rows {
            let _ = write!(
                out,
                "| {} | {}{} | {} |",
                markdown::text(&row.study),
                markdown::text(&crate::study::file::cited(&row.claim, &row.source)),
                if row.unreproducible { ", unreproducible as published: not counted" } else { "" },
                format_estimate(&row.default_difference)
            );
            for (_, outcome) in &row.outcomes {
                let _ = write!(out, " {} |", outcome.map_or("-", Outcome::word));
            }
            let _ = writeln!(out);
        }
        let _ = writeln!(
            out,
            "\n| reading | fit to the published per-behavior figures | plausible | holds | inconclusive | equivalent | contradicted |\n|---|---|---|---|---|---|---|"
        );
        for (index, reading) in self.readings.iter().enumerate() {
            let count = |wanted: Outcome| {
                self.counted_rows()
                    .filter(|row| row.outcomes.get(index).and_then(|(_, outcome)| *outcome) == Some(wanted))
                    .count()
            };
            let fit = &self.fits[index];
            let _ = writeln!(
                out,
                "| {} | {} of {} inside (p = {:.3} against the best) | {} | {} | {} | {} | {} |",
                markdown::code_cell(&reading.id),
                fit.inside,
                fit.checked,
                fit.p_against_best,
                if fit.refuted { "**refuted**" } else { "yes" },
                count(Outcome::Holds),
                count(Outcome::Inconclusive),
                count(Outcome::Equivalent),
                count(Outcome::Contradicted)
            );
        }
        let counted = self.counted_rows().count();
        let always: Vec<&Row> = self
            .counted_rows()
            .filter(|row| row.outcomes.iter().all(|(_, outcome)| *outcome == Some(Outcome::Holds)))
            .collect();
        let _ = writeln!(
            out,
            "\n{} of {counted} published comparisons hold under every reading{}.",
            always.len(),
            match self.rows.len() - counted {
                0 => String::new(),
                unreproducible => format!(" ({unreproducible} more are unreproducible as published and not counted)"),
            }
        );
        let plausible: Vec<usize> = (0..self.readings.len()).filter(|index| !self.fits[*index].refuted).collect();
        let always_plausible = self
            .counted_rows()
            .filter(|row| plausible.iter().all(|index| row.outcomes[*index].1 == Some(Outcome::Holds)))
            .count();
        let names = |indices: &mut dyn Iterator<Item = usize>| {
            indices.map(|index| markdown::code(&self.readings[index].id)).collect::<Vec<_>>().join(", ")
        };
        let refuted = names(&mut (0..self.readings.len()).filter(|index| self.fits[*index].refuted));
        let _ = writeln!(
            out,
            "{always_plausible} of {counted} hold under every plausible reading ({}){}.",
            names(&mut plausible.iter().copied()),
            if refuted.is_empty() { String::new() } else { format!("; refuted by the papers' own figures: {refuted}") }
        );
        let _ = writeln!(
            out,
            "\nFit: the published per-behavior figures (average rewards, shares of time in control, zero-reward \
             shares) that lie inside the reading's 95% range of single runs, each published figure being one run. \
             A reading is refuted when the figures fit it worse than the best-fitting reading at p < {REFUTING_LEVEL} \
             (exact McNemar test over the figures, which are not independent, so a guide rather than a proof)."
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::file::Expectation;
    use crate::study::summary::comparison_for_tests as result;

    /// A summary of study `s` under `reading` whose per-behavior figures fit as `inside` says,
    /// with one whole-robot figure that must not count.
    fn summary_with_fits(reading: Option<&str>, inside: &[bool]) -> StudySummary {
        use crate::study::file::Figure;
        use crate::study::summary::FigureResult;
        let figure = |measure: &str, within: Option<bool>| FigureResult {
            figure: Figure {
                table: "t".into(),
                row: "r".into(),
                experiment: "e".into(),
                measure: measure.into(),
                published: 1.0,
                source: "s".into(),
                reproducible: within.is_some(),
                unreproducible: None,
            },
            ours: None,
            prediction95: None,
            published_within_prediction: within,
        };
        let mut figures: Vec<FigureResult> =
            inside.iter().map(|within| figure("behaviors.finder.average_reward", Some(*within))).collect();
        figures.push(figure("measures.distance_ft", Some(false)));
        figures.push(figure("behaviors.push.zero_reward_pct", None));
        StudySummary {
            name: reading.map_or("s".to_string(), |reading| format!("s@{reading}")),
            title: String::new(),
            description: String::new(),
            fingerprint: String::new(),
            seeds: 0,
            min_seeds: 10,
            experiment_order: Vec::new(),
            experiments: Default::default(),
            figures,
            comparisons: Vec::new(),
            notes: Vec::new(),
            correction: None,
        }
    }

    #[test]
    fn a_reading_is_refuted_only_when_the_figures_fit_it_clearly_worse_than_the_best() {
        let reading = |id: &str, set: &[&str]| Reading {
            id: id.into(),
            label: id.into(),
            argument: String::new(),
            set: set.iter().map(|text| text.to_string()).collect(),
            worlds: Default::default(),
        };
        let readings = [reading("default", &[]), reading("close", &["a=1"]), reading("far", &["b=1"])];
        let mut best = vec![true; 8];
        best.extend([false; 4]);
        let mut close = best.clone();
        (close[0], close[1], close[9]) = (false, false, true);
        let mut far = vec![false; 12];
        far[10] = true;
        let summaries = [
            summary_with_fits(None, &best),
            summary_with_fits(Some("close"), &close),
            summary_with_fits(Some("far"), &far),
        ];
        let fits = fits(&readings, &summaries);
        assert_eq!(fits.iter().map(|fit| (fit.inside, fit.checked)).collect::<Vec<_>>(), [(8, 12), (7, 12), (1, 12)]);
        assert_eq!(fits[0].p_against_best, 1.0);
        assert!(!fits[0].refuted && !fits[1].refuted, "one figure lost on balance is no refutation");
        // 8 lost, 1 won: 2 * 10 / 512.
        assert!((fits[2].p_against_best - 20.0 / 512.0).abs() < 1e-12);
        assert!(fits[2].refuted);
    }

    #[test]
    fn the_exact_mcnemar_test_is_the_binomial_tail() {
        // 9 lost, 1 won: 2 * (1 + 10) / 1024.
        assert!((exact_mcnemar(9, 1) - 22.0 / 1024.0).abs() < 1e-12);
        assert!((exact_mcnemar(1, 9) - 22.0 / 1024.0).abs() < 1e-12);
        assert_eq!(exact_mcnemar(0, 0), 1.0);
        assert_eq!(exact_mcnemar(3, 3), 1.0);
        // 6 lost, 0 won: 2 / 64.
        assert!((exact_mcnemar(6, 0) - 2.0 / 64.0).abs() < 1e-12);
    }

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
