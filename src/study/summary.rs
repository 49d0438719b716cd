//! From runs to results: per experiment and measure, the mean and interval over seeds; each
//! published figure beside ours; each published comparison with its paired verdict.

use crate::study::execute::SeedRuns;
use crate::study::file::{Comparison, Expectation, Figure, Study};
use crate::study::stats::{estimate, paired_difference, probability_a_beats_b, Estimate, Verdict};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudySummary {
    pub name: String,
    pub title: String,
    pub description: String,
    pub fingerprint: String,
    pub seeds: usize,
    pub experiment_order: Vec<String>,
    pub experiments: BTreeMap<String, ExperimentSummary>,
    pub figures: Vec<FigureResult>,
    pub comparisons: Vec<ComparisonResult>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentSummary {
    pub label: String,
    pub architecture: String,
    pub world: String,
    pub trials: u32,
    pub steps: u32,
    pub tables_from: Option<String>,
    pub measures: BTreeMap<String, Estimate>,
    /// Per behavior, the learning curve's mean and interval at each sample point.
    pub curves: BTreeMap<String, Vec<Option<Estimate>>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FigureResult {
    /// The published figure, as the study file gives it.
    #[serde(flatten)]
    pub figure: Figure,
    pub ours: Option<Estimate>,
    /// Whether the published figure lies inside our interval.
    pub published_within_ci: Option<bool>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparisonResult {
    /// The published comparison, as the study file gives it.
    #[serde(flatten)]
    pub comparison: Comparison,
    pub a_estimate: Estimate,
    pub b_estimate: Estimate,
    pub diff: Estimate,
    pub p_a_beats_b: f64,
    pub verdict: Verdict,
    pub holds: bool,
}

/// Values of one measure of one experiment, by seed (seeds where it is undefined are absent).
fn values_by_seed(runs: &[&SeedRuns], experiment: &str, measure: &str) -> BTreeMap<u64, f64> {
    runs.iter()
        .filter_map(|seed_runs| {
            let run = seed_runs.runs.iter().find(|run| run.experiment == experiment)?;
            run.measures.get(measure).map(|value| (seed_runs.seed, *value))
        })
        .collect()
}

/// Summarises one study from its seeds' runs. Every seed `1..=seeds` must be present once.
pub fn summarise(study: &Study, seeds: usize, all_runs: &[SeedRuns]) -> Result<StudySummary, String> {
    let mut runs: Vec<&SeedRuns> = all_runs.iter().filter(|runs| runs.study == study.name).collect();
    if let Some(stale) = runs.iter().find(|runs| runs.fingerprint != study.fingerprint) {
        return Err(format!(
            "the runs of seed {} of study `{}` were made with another version of the study or its files",
            stale.seed, study.name
        ));
    }
    runs.sort_by_key(|runs| runs.seed);
    let found: Vec<u64> = runs.iter().map(|runs| runs.seed).collect();
    let expected: Vec<u64> = (1..=seeds as u64).collect();
    if found != expected {
        let missing: Vec<String> = expected.iter().filter(|seed| !found.contains(seed)).map(u64::to_string).collect();
        let doubled = found.windows(2).any(|pair| pair[0] == pair[1]);
        return Err(format!(
            "study `{}` needs seeds 1 to {seeds} exactly once{}{}",
            study.name,
            if missing.is_empty() { String::new() } else { format!("; missing: {}", missing.join(", ")) },
            if doubled { "; some seeds appear twice" } else { "" }
        ));
    }
    let mut experiments = BTreeMap::new();
    for experiment in &study.experiments {
        let mut names: Vec<String> = runs
            .iter()
            .flat_map(|seed_runs| seed_runs.runs.iter().filter(|run| run.experiment == experiment.id))
            .flat_map(|run| run.measures.keys().cloned())
            .collect();
        names.sort();
        names.dedup();
        let measures = names
            .iter()
            .map(|name| {
                let values: Vec<f64> = values_by_seed(&runs, &experiment.id, name).into_values().collect();
                (name.clone(), estimate(&values))
            })
            .collect();
        let mut curves = BTreeMap::new();
        for behavior in &experiment.setup.plan().behaviors {
            let series: Vec<&Vec<Option<f64>>> = runs
                .iter()
                .filter_map(|seed_runs| seed_runs.runs.iter().find(|run| run.experiment == experiment.id))
                .filter_map(|run| run.curves.get(&behavior.name))
                .collect();
            let points = series.iter().map(|points| points.len()).max().unwrap_or(0);
            let curve = (0..points)
                .map(|point| {
                    let values: Vec<f64> =
                        series.iter().filter_map(|points| points.get(point).copied().flatten()).collect();
                    (!values.is_empty()).then(|| estimate(&values))
                })
                .collect();
            curves.insert(behavior.name.clone(), curve);
        }
        experiments.insert(
            experiment.id.clone(),
            ExperimentSummary {
                label: experiment.label.clone(),
                architecture: experiment.setup.plan().architecture.clone(),
                world: experiment.setup.world().name.clone(),
                trials: experiment.setup.trials(),
                steps: experiment.setup.steps(),
                tables_from: experiment.load_tables_from.map(|index| study.experiments[index].id.clone()),
                measures,
                curves,
            },
        );
    }
    let figures = study
        .figures
        .iter()
        .map(|figure| {
            let ours = experiments
                .get(&figure.experiment)
                .and_then(|summary: &ExperimentSummary| summary.measures.get(&figure.measure))
                .copied();
            FigureResult {
                figure: figure.clone(),
                published_within_ci: ours
                    .filter(|_| figure.reproducible)
                    .map(|ours| ours.ci95[0] <= figure.published && figure.published <= ours.ci95[1]),
                ours,
            }
        })
        .collect();
    let comparisons = study
        .comparisons
        .iter()
        .map(|comparison| {
            let compared = |experiment: &str| {
                let values = values_by_seed(&runs, experiment, &comparison.measure);
                match &comparison.relative_to {
                    None => values,
                    Some(relative) => {
                        let base = values_by_seed(&runs, experiment, relative);
                        values.into_iter().filter_map(|(seed, x)| base.get(&seed).map(|y| (seed, x - y))).collect()
                    }
                }
            };
            let (a, b) = (compared(&comparison.a), compared(&comparison.b));
            // Pair by seed: seed i gave both arms the same starts.
            let paired: Vec<(f64, f64)> = a.iter().filter_map(|(seed, x)| b.get(seed).map(|y| (*x, *y))).collect();
            let (xs, ys): (Vec<f64>, Vec<f64>) = paired.into_iter().unzip();
            let diff = paired_difference(&xs, &ys);
            let verdict = Verdict::of(&diff);
            let holds = match comparison.expect {
                Expectation::AAhead => verdict == Verdict::AAhead,
                Expectation::BAhead => verdict == Verdict::BAhead,
                Expectation::ANotAhead => verdict != Verdict::AAhead,
            };
            ComparisonResult {
                comparison: comparison.clone(),
                a_estimate: estimate(&a.values().copied().collect::<Vec<_>>()),
                b_estimate: estimate(&b.values().copied().collect::<Vec<_>>()),
                p_a_beats_b: probability_a_beats_b(&xs, &ys),
                diff,
                verdict,
                holds,
            }
        })
        .collect();
    Ok(StudySummary {
        name: study.name.clone(),
        title: study.title.clone(),
        description: study.description.clone(),
        fingerprint: study.fingerprint.clone(),
        seeds,
        experiment_order: study.experiments.iter().map(|experiment| experiment.id.clone()).collect(),
        experiments,
        figures,
        comparisons,
    })
}
