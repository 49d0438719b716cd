//! From runs to results: per experiment and measure, the mean and interval over seeds; each
//! published figure beside ours; each published comparison with its paired verdict.

use crate::study::collect::{CollectedRuns, StudyRuns};
use crate::study::execute::worker_pool;
use crate::study::file::{comparison_direction, Comparison, Figure, Study};
use crate::study::stats::{
    bounded_estimates, compare, estimate, estimate_in, prediction_interval, Estimate, Judgement, Paired,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use subsume_runtime::run::measure_info::{measure_info, Range};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudySummary {
    pub name: String,
    pub title: String,
    pub description: String,
    pub fingerprint: String,
    pub seeds: usize,
    /// The least paired seeds for a verdict.
    pub min_seeds: usize,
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
    /// Where 95% of single runs like ours fall: a published figure is one run, so it is
    /// compared with this, not with the interval of our mean.
    pub prediction95: Option<[f64; 2]>,
    /// Whether the published figure lies inside the prediction interval.
    pub published_within_prediction: Option<bool>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparisonResult {
    /// The published comparison, as the study file gives it.
    #[serde(flatten)]
    pub comparison: Comparison,
    pub a_estimate: Estimate,
    pub b_estimate: Estimate,
    #[serde(flatten)]
    pub paired: Paired,
    pub holds: bool,
    /// The paired seeds and each arm's value on them, for recomputing anything.
    pub seeds: Vec<u64>,
    pub a_values: Vec<f64>,
    pub b_values: Vec<f64>,
}

/// The range of a measure's values, by its full name (unbounded when unknown).
fn range_of(measure: &str) -> Range {
    measure_info(measure).map_or(Range::Unbounded, |(info, _)| info.range)
}

/// An interval cut to the measure's range: a count is never negative.
fn clamp_to(measure: &str, low: f64, high: f64) -> [f64; 2] {
    let (floor, ceiling) = range_of(measure).bounds();
    let clamp = |value: f64| value.max(floor.unwrap_or(f64::NEG_INFINITY)).min(ceiling.unwrap_or(f64::INFINITY));
    [clamp(low), clamp(high)]
}

/// Summarises every study, in parallel on `--jobs` worker threads (one per core when `None`),
/// in the studies' order.
pub fn summarise_all(
    studies: &[Study],
    seeds: usize,
    collected: &CollectedRuns,
    holm: bool,
    jobs: Option<usize>,
) -> Result<Vec<StudySummary>, String> {
    worker_pool(jobs)?.install(|| studies.par_iter().map(|study| summarise(study, seeds, collected, holm)).collect())
}

/// Summarises one study from its seeds' runs. Every seed `1..=seeds` must be present once.
///
/// Measures and comparisons are summarised in parallel on the current rayon pool: a bounded
/// measure's bootstrap interval costs 4,000 resamples of every seed, and each is seeded on its
/// own, so the order in which they are computed changes no bit.
/// With `holm`, the study's comparisons are one family under Holm's correction.
pub fn summarise(study: &Study, seeds: usize, collected: &CollectedRuns, holm: bool) -> Result<StudySummary, String> {
    let empty = StudyRuns::new(&study.name, &study.fingerprint, &std::env::temp_dir());
    let runs = collected.study(&study.name).unwrap_or(&empty);
    if let Some(stale) = runs.stale_seed {
        return Err(format!(
            "the runs of seed {stale} of study `{}` were made with another version of the study or its files",
            study.name
        ));
    }
    let mut found: Vec<u64> = runs.seeds.clone();
    found.sort_unstable();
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
    // Each experiment's measures at once: its bounded ones share one stream of bootstrap draws.
    let measures_of: Vec<BTreeMap<String, Estimate>> = study
        .experiments
        .par_iter()
        .map(|experiment| {
            let names = runs.measure_names(&experiment.id);
            let values: Vec<Vec<f64>> = names
                .iter()
                .map(|name| Ok(runs.values_by_seed(&experiment.id, name)?.into_values().collect()))
                .collect::<Result<_, String>>()?;
            let (bounded, unbounded): (Vec<usize>, Vec<usize>) =
                (0..names.len()).partition(|index| range_of(&names[*index]).is_bounded());
            let columns: Vec<&[f64]> = bounded.iter().map(|index| values[*index].as_slice()).collect();
            let mut measures: BTreeMap<String, Estimate> =
                bounded.iter().map(|index| names[*index].clone()).zip(bounded_estimates(&columns)).collect();
            for index in unbounded {
                measures.insert(names[index].clone(), estimate(&values[index]));
            }
            Ok(measures)
        })
        .collect::<Result<_, String>>()?;
    let mut experiments = BTreeMap::new();
    for (experiment, measures) in study.experiments.iter().zip(measures_of) {
        let mut curves = BTreeMap::new();
        for behavior in &experiment.setup.plan().behaviors {
            let curve = runs.curve(&experiment.id, &behavior.name).unwrap_or_default();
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
            let values: Vec<f64> = runs.values_by_seed(&figure.experiment, &figure.measure)?.into_values().collect();
            let prediction95 = prediction_interval(&values).map(|[low, high]| clamp_to(&figure.measure, low, high));
            Ok(FigureResult {
                figure: figure.clone(),
                published_within_prediction: prediction95
                    .filter(|_| figure.reproducible)
                    .map(|[low, high]| low <= figure.published && figure.published <= high),
                prediction95,
                ours,
            })
        })
        .collect::<Result<_, String>>()?;
    let mut comparisons: Vec<ComparisonResult> = study
        .comparisons
        .par_iter()
        .map(|comparison| {
            let compared = |experiment: &str| -> Result<BTreeMap<u64, f64>, String> {
                let values = runs.values_by_seed(experiment, &comparison.measure)?;
                Ok(match &comparison.relative_to {
                    None => values,
                    Some(relative) => {
                        let base = runs.values_by_seed(experiment, relative)?;
                        values.into_iter().filter_map(|(seed, x)| base.get(&seed).map(|y| (seed, x - y))).collect()
                    }
                })
            };
            let (a, b) = (compared(&comparison.a)?, compared(&comparison.b)?);
            // Pair by seed: seed i gave both arms the same starts.
            let paired: Vec<(u64, f64, f64)> =
                a.iter().filter_map(|(seed, x)| b.get(seed).map(|y| (*seed, *x, *y))).collect();
            let seeds: Vec<u64> = paired.iter().map(|(seed, _, _)| *seed).collect();
            let xs: Vec<f64> = paired.iter().map(|(_, x, _)| *x).collect();
            let ys: Vec<f64> = paired.iter().map(|(_, _, y)| *y).collect();
            let direction = comparison_direction(&comparison.measure, comparison.relative_to.is_some());
            let range = if comparison.relative_to.is_some() { Range::Unbounded } else { range_of(&comparison.measure) };
            let judgement = Judgement { direction, margin: comparison.margin, min_pairs: study.min_seeds };
            let result = compare(&xs, &ys, judgement);
            // An arm's own measure was estimated above from the same values by seed: taken from
            // there rather than bootstrapped again.
            let arm_estimate = |experiment: &str, values: &BTreeMap<u64, f64>| {
                let summarised = experiments.get(experiment).and_then(|summary: &ExperimentSummary| {
                    summary.measures.get(&comparison.measure).filter(|_| comparison.relative_to.is_none())
                });
                summarised.copied().unwrap_or_else(|| estimate_in(&values.values().copied().collect::<Vec<_>>(), range))
            };
            Ok(ComparisonResult {
                comparison: comparison.clone(),
                a_estimate: arm_estimate(&comparison.a, &a),
                b_estimate: arm_estimate(&comparison.b, &b),
                holds: false,
                paired: result,
                seeds,
                a_values: xs,
                b_values: ys,
            })
        })
        .collect::<Result<_, String>>()?;
    if holm {
        let mut family: Vec<&mut Paired> = comparisons.iter_mut().map(|result| &mut result.paired).collect();
        Paired::correct_family(&mut family);
    }
    for result in &mut comparisons {
        result.holds = result.comparison.expect.holds(result.paired.verdict);
    }
    Ok(StudySummary {
        name: study.name.clone(),
        title: study.title.clone(),
        description: study.description.clone(),
        fingerprint: study.fingerprint.clone(),
        seeds,
        min_seeds: study.min_seeds,
        experiment_order: study.experiments.iter().map(|experiment| experiment.id.clone()).collect(),
        experiments,
        figures,
        comparisons,
    })
}

/// A comparison of `a` against `b` (seeds 1, 2, ...) where higher is better, for the tests of
/// what reads comparisons.
#[cfg(test)]
pub(crate) fn comparison_for_tests(expect: crate::study::file::Expectation, a: &[f64], b: &[f64]) -> ComparisonResult {
    use crate::study::stats::Judgement;
    use subsume_runtime::run::measure_info::Direction;
    let paired = compare(a, b, Judgement { direction: Direction::HigherIsBetter, margin: None, min_pairs: 3 });
    ComparisonResult {
        comparison: Comparison {
            claim: "c".into(),
            source: "s".into(),
            measure: "measures.distance_ft".into(),
            relative_to: None,
            a: "a".into(),
            b: "b".into(),
            expect,
            margin: None,
        },
        a_estimate: estimate(a),
        b_estimate: estimate(b),
        holds: expect.holds(paired.verdict),
        paired,
        seeds: (1..=a.len() as u64).collect(),
        a_values: a.to_vec(),
        b_values: b.to_vec(),
    }
}
