//! From runs to results: per experiment and measure, the mean and interval over seeds; each
//! published figure beside ours; each published comparison with its paired verdict.

use crate::study::collect::{CollectedRuns, StudyRuns};
use crate::study::execute::worker_pool;
use crate::study::file::{comparison_direction, Comparison, Figure, Note, Study};
use crate::study::stats::{
    bounded_estimates, compare, estimate, estimate_in, prediction_interval, seeds_holm_needs, Estimate, Judgement,
    Paired, Verdict, MAX_MISSING_SHARE,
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
    /// Why some figures or claims cannot be reproduced as published.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<Note>,
    /// The multiplicity correction its verdicts were judged under; `None` when uncorrected.
    pub correction: Option<FamilyCorrection>,
}

/// Holm's correction over one family of comparisons: the study's counted claims (or a world's
/// measures in `ab`) whose arms are not constant and have enough seeds for a verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FamilyCorrection {
    /// How many comparisons the family holds.
    pub family: usize,
    /// The least paired seeds at which the family's smallest possible sign-flip p-value passes
    /// Holm's first threshold (`0.05 / family`); below it no verdict can be firm.
    pub seeds_needed: usize,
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
    /// Of the seeds run, how many have no value in A and in B (a behavior that never took
    /// control has no per-behavior measure there); said in the report, never dropped in silence.
    pub missing: [usize; 2],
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
        let mut extra: Vec<u64> = found.iter().copied().filter(|seed| *seed > seeds as u64).collect();
        extra.dedup();
        let extra_note = match (extra.first(), extra.last()) {
            (Some(first), Some(last)) => format!(
                "; the runs also hold seed{} {}, from a run with more seeds: give --seeds {last} to include them, \
                 or another --out",
                if extra.len() == 1 { "" } else { "s" },
                if extra.len() <= 8 {
                    extra.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")
                } else {
                    format!("{first} to {last} ({} seeds)", extra.len())
                }
            ),
            _ => String::new(),
        };
        return Err(format!(
            "study `{}` needs seeds 1 to {seeds} exactly once{}{}{extra_note}",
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
    let seeds_run = seeds;
    let mut comparisons: Vec<ComparisonResult> = study
        .comparisons
        .par_iter()
        .map(|comparison| {
            let compared = |experiment: &str, arm_is_b: bool| -> Result<BTreeMap<u64, f64>, String> {
                let values = runs.values_by_seed(experiment, comparison.measure_of(arm_is_b))?;
                Ok(match &comparison.relative_to {
                    None => values,
                    Some(relative) => {
                        let base = runs.values_by_seed(experiment, relative)?;
                        values
                            .into_iter()
                            .filter_map(|(seed, x)| {
                                base.get(&seed)
                                    .and_then(|y| comparison.relative.apply(x, *y))
                                    .map(|value| (seed, value))
                            })
                            .collect()
                    }
                })
            };
            let (a, b) = (compared(&comparison.a, false)?, compared(&comparison.b, true)?);
            // Pair by seed: seed i gave both arms the same starts.
            let paired: Vec<(u64, f64, f64)> =
                a.iter().filter_map(|(seed, x)| b.get(seed).map(|y| (*seed, *x, *y))).collect();
            let seeds: Vec<u64> = paired.iter().map(|(seed, _, _)| *seed).collect();
            let xs: Vec<f64> = paired.iter().map(|(_, x, _)| *x).collect();
            let ys: Vec<f64> = paired.iter().map(|(_, _, y)| *y).collect();
            let direction = comparison_direction(&comparison.measure, comparison.relative_to.is_some());
            let range = if comparison.relative_to.is_some() { Range::Unbounded } else { range_of(&comparison.measure) };
            let judgement = Judgement { direction, margin: comparison.margin, min_pairs: study.min_seeds };
            let mut result = compare(&xs, &ys, judgement);
            let missing = [seeds_run.saturating_sub(a.len()), seeds_run.saturating_sub(b.len())];
            let most_missing = missing[0].max(missing[1]) as f64;
            if seeds_run > 0
                && most_missing > MAX_MISSING_SHARE * seeds_run as f64
                && result.verdict != Verdict::Constant
            {
                result.verdict = Verdict::TooManyMissing;
            }
            // An arm's own measure was estimated above from the same values by seed: taken from
            // there rather than bootstrapped again.
            let arm_estimate = |experiment: &str, arm_is_b: bool, values: &BTreeMap<u64, f64>| {
                let summarised = experiments.get(experiment).and_then(|summary: &ExperimentSummary| {
                    summary.measures.get(comparison.measure_of(arm_is_b)).filter(|_| comparison.relative_to.is_none())
                });
                summarised.copied().unwrap_or_else(|| estimate_in(&values.values().copied().collect::<Vec<_>>(), range))
            };
            Ok(ComparisonResult {
                comparison: comparison.clone(),
                a_estimate: arm_estimate(&comparison.a, false, &a),
                b_estimate: arm_estimate(&comparison.b, true, &b),
                holds: false,
                paired: result,
                missing,
                seeds,
                a_values: xs,
                b_values: ys,
            })
        })
        .collect::<Result<_, String>>()?;
    // The family: the claims that are counted and can get a verdict at all (a constant measure
    // or one with too few seeds says nothing, and only widens the correction).
    let correction = holm.then(|| {
        let mut family: Vec<&mut Paired> = comparisons
            .iter_mut()
            .filter(|result| result.comparison.unreproducible.is_none())
            .map(|result| &mut result.paired)
            .filter(|paired| {
                !matches!(paired.verdict, Verdict::Constant | Verdict::TooFewSeeds | Verdict::TooManyMissing)
            })
            .collect();
        Paired::correct_family(&mut family);
        FamilyCorrection { family: family.len(), seeds_needed: seeds_holm_needs(family.len()) }
    });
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
        notes: study.notes.clone(),
        correction,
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
            relative: Default::default(),
            b_measure: None,
            a: "a".into(),
            b: "b".into(),
            expect,
            margin: None,
            unreproducible: None,
        },
        a_estimate: estimate(a),
        b_estimate: estimate(b),
        holds: expect.holds(paired.verdict),
        paired,
        missing: [0, 0],
        seeds: (1..=a.len() as u64).collect(),
        a_values: a.to_vec(),
        b_values: b.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::embedded::Origin;
    use crate::study::collect::SeedBatch;
    use crate::study::file::{load_study_text, Expectation};
    use crate::study::readings::Reading;
    use crate::study::stats::Verdict;

    /// A study of the claim encodings that read more than one measure: a ratio of two measures
    /// per arm, and a measure that B names otherwise.
    const CLAIMS: &str = r#"
name = "claims"
title = "claim encodings"

[[experiments]]
id = "learner"
architecture = "../architectures/obelix3.arch"
world = "../worlds/original.toml"
trials = 1
steps = 10

[[experiments]]
id = "random"
architecture = "../architectures/random.arch"
world = "../worlds/original.toml"
trials = 1
steps = 10

[[experiments]]
id = "six"
architecture = "../architectures/obelix6.arch"
world = "../worlds/original.toml"
trials = 1
steps = 10

[[comparisons]]
claim = "random's share of the learner is larger at unwedging than at finding"
source = "test"
measure = "behaviors.unwedger.performance_rating"
relative_to = "behaviors.finder.performance_rating"
relative = "ratio"
a = "learner"
b = "random"
expect = "a_lower"

[[comparisons]]
claim = "the same, as a difference"
source = "test"
measure = "behaviors.unwedger.performance_rating"
relative_to = "behaviors.finder.performance_rating"
a = "learner"
b = "random"
expect = "a_lower"

[[comparisons]]
claim = "six spends less time unwedging"
source = "test"
measure = "behaviors.unwedge.active_pct"
b_measure = "behaviors.unwedger.active_pct"
a = "six"
b = "learner"
expect = "a_lower"
"#;

    /// The journal line of one hand-made seed, as `runs.jsonl` holds it.
    fn journal_line(fingerprint: &str, seed: u64) -> String {
        let wobble = (seed as f64 * 0.37).sin() * 0.02;
        // The learner's unwedging rating is twice its finding rating; random's is 2.5 times
        // its own, but random's lead of unwedging over finding (0.3) is smaller than the
        // learner's (0.4): the ratio and the difference point opposite ways. Seed 12's random
        // finder never earned above its minimum: no ratio there.
        let random_finder = if seed == 12 { 0.0 } else { 0.2 + wobble };
        format!(
            r#"{{"study":"claims","fingerprint":"{fingerprint}","seeds":[{seed}],"measures":{{
            "learner":{{"behaviors.finder.performance_rating":[{lf}],"behaviors.unwedger.performance_rating":[{lu}],"behaviors.unwedger.active_pct":[{la}]}},
            "random":{{"behaviors.finder.performance_rating":[{random_finder}],"behaviors.unwedger.performance_rating":[{ru}]}},
            "six":{{"behaviors.unwedge.active_pct":[{sa}]}}}},"curves":{{}}}}"#,
            lf = 0.4 + wobble,
            lu = 0.8 + 2.0 * wobble,
            la = 65.0 + 100.0 * wobble,
            ru = 0.5 + 2.5 * wobble,
            sa = 50.0 - 50.0 * wobble,
        )
        .replace('\n', "")
    }

    #[test]
    fn ratios_and_measures_named_otherwise_are_compared_as_the_claim_states() {
        let study =
            load_study_text(Origin::Builtin("studies/claims.toml".into()), CLAIMS, &Reading::as_written()).unwrap();
        let scratch = tempfile::tempdir().unwrap();
        let mut collected = CollectedRuns::new(std::slice::from_ref(&study), scratch.path());
        for seed in 1..=12 {
            let batch: SeedBatch = serde_json::from_str(&journal_line(&study.fingerprint, seed)).unwrap();
            collected.add(&batch).unwrap();
        }
        let summary = summarise(&study, 12, &collected, false).unwrap();
        let [ratio, difference, renamed] = &summary.comparisons[..] else { panic!("three comparisons") };
        // The ratio: 2 against 2.5 on every seed but the one without a ratio.
        assert_eq!(ratio.seeds, (1..=11).collect::<Vec<u64>>());
        for (learner, random) in ratio.a_values.iter().zip(&ratio.b_values) {
            assert!((learner - 2.0).abs() < 1e-9 && (random - 2.5).abs() < 1e-9, "{learner} {random}");
        }
        assert_eq!(ratio.paired.verdict, Verdict::ALower);
        assert!(ratio.holds);
        // The difference form of the same measures finds the learner's lead larger.
        assert_eq!(difference.seeds.len(), 12);
        assert_eq!(difference.paired.verdict, Verdict::AHigher);
        assert!(!difference.holds);
        // B's own name for the measure: the 3-behavior robot's `unwedger`.
        assert_eq!(
            renamed.comparison.compared_quantity(),
            "behaviors.unwedge.active_pct against behaviors.unwedger.active_pct"
        );
        assert!((renamed.b_estimate.mean - 65.0).abs() < 2.0 && (renamed.a_estimate.mean - 50.0).abs() < 2.0);
        assert_eq!(renamed.paired.verdict, Verdict::ALower);
        assert!(renamed.holds && renamed.comparison.expect == Expectation::ALower);
    }

    #[test]
    fn a_claim_unreproducible_as_published_is_shown_with_its_note_and_not_counted() {
        let text = CLAIMS.replacen(
            "expect = \"a_lower\"\n\n[[comparisons]]\nclaim = \"the same, as a difference\"",
            "expect = \"a_lower\"\nunreproducible = \"two-steps\"\n\n[[comparisons]]\nclaim = \"the same, as a difference\"",
            1,
        ) + "\n[[notes]]\nid = \"two-steps\"\ntitle = \"The tables need two steps\"\ntext = \"Because.\"\n";
        let study =
            load_study_text(Origin::Builtin("studies/claims.toml".into()), &text, &Reading::as_written()).unwrap();
        let scratch = tempfile::tempdir().unwrap();
        let mut collected = CollectedRuns::new(std::slice::from_ref(&study), scratch.path());
        for seed in 1..=12 {
            collected.add(&serde_json::from_str(&journal_line(&study.fingerprint, seed)).unwrap()).unwrap();
        }
        let summary = summarise(&study, 12, &collected, false).unwrap();
        assert_eq!(summary.comparisons[0].comparison.unreproducible.as_deref(), Some("two-steps"));
        assert!(summary.comparisons[0].holds, "its verdict is still worked out");
        let page = crate::study::write::study_markdown(&summary);
        // The ratio claim holds but is not counted; of the other two, the renamed one holds.
        assert!(
            page.contains("1 of 2 published comparisons hold (3 comparisons in this study, 1 of them unreproducible"),
            "{page}"
        );
        assert!(page.contains("unreproducible as published (yes)"), "{page}");
        assert!(
            page.contains("### Unreproducible as published")
                && page.contains("**The tables need two steps**. Because.")
        );
        // A note cited and never written is refused, with the nearest one named.
        let broken = text.replace("unreproducible = \"two-steps\"", "unreproducible = \"two-step\"");
        let problems = load_study_text(Origin::Builtin("studies/claims.toml".into()), &broken, &Reading::as_written())
            .unwrap_err();
        assert!(
            problems.rendered.contains("no note `two-step`") && problems.rendered.contains("two-steps"),
            "{}",
            problems.rendered
        );
    }

    #[test]
    fn a_relation_without_its_measure_and_a_b_measure_of_another_kind_are_refused() {
        let broken = CLAIMS
            .replacen(
                "relative_to = \"behaviors.finder.performance_rating\"\nrelative = \"ratio\"",
                "relative = \"ratio\"",
                1,
            )
            .replace(
                "b_measure = \"behaviors.unwedger.active_pct\"",
                "b_measure = \"behaviors.unwedger.average_reward\"",
            );
        let problems = load_study_text(Origin::Builtin("studies/claims.toml".into()), &broken, &Reading::as_written())
            .unwrap_err();
        assert!(problems.rendered.contains("`relative` needs `relative_to`"), "{}", problems.rendered);
        assert!(problems.rendered.contains("is not the same kind of measure"), "{}", problems.rendered);
    }
}
