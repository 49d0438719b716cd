//! Folding finished seed runs into what a study's summary needs, a seed or a journal's batch of
//! seeds at a time, so that a study's memory does not grow with its seeds: each seed's measures
//! are kept (the paired tests and bootstrap intervals need them by seed, and the report lists
//! them) in a [`MeasureStore`], which holds them on disk beyond a block, while its curves are
//! added into exact sums per sample point and dropped.
//!
//! The sums are exact (`exact_sum`, Shewchuk's partials) and rounded once when read, so a curve's
//! mean is the correctly rounded mean of its seeds' values, whatever the order in which seeds
//! finish, the number of threads, or how the seeds were split into shards.

use crate::study::exact_sum::ExactSum;
use crate::study::execute::SeedRuns;
use crate::study::file::Study;
use crate::study::measure_store::MeasureStore;
use crate::study::stats::{estimate_from_sums, Estimate};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashSet};
use std::path::Path;

/// Every seed run of a set of studies, folded as it arrives.
#[derive(Debug)]
pub struct CollectedRuns {
    studies: Vec<StudyRuns>,
    /// (study index, seed) of every run folded, to skip finished seeds on resume.
    finished: HashSet<(usize, u64)>,
}

/// What one study's seeds have produced so far.
#[derive(Debug)]
pub struct StudyRuns {
    pub name: String,
    pub fingerprint: String,
    /// Every seed folded, in arrival order (a seed folded twice appears twice).
    pub seeds: Vec<u64>,
    /// A seed whose runs were made by another version of the study, if any.
    pub stale_seed: Option<u64>,
    /// Per experiment and measure, each seed's value: a column in the order of `seeds`, NaN
    /// where the seed has no value (a value read or made is finite). Eight bytes a seed and
    /// measure, what its paired tests and bootstraps resample: on disk beyond a block.
    measures: MeasureStore,
    curves: CurveSums,
}

/// Some seeds of one study, as a journal keeps them: per experiment and measure, each seed's
/// value (a column in the order of `seeds`, so a measure's name is written once per batch),
/// and the exact sums of their learning curves (a curve point costs the journal its partials
/// once per batch, not its value once per seed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedBatch {
    pub study: String,
    pub fingerprint: String,
    pub seeds: Vec<u64>,
    /// `None` where a seed has no value of the measure (it was undefined in its run).
    pub measures: BTreeMap<String, BTreeMap<String, Vec<Option<f64>>>>,
    pub curves: CurveSums,
}

/// Per experiment and behavior, a learning curve's sums at each sample point.
pub type CurveSums = BTreeMap<String, BTreeMap<String, Vec<PointSums>>>;

/// The seeds' values at one point of a learning curve, summed exactly.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSums {
    count: u64,
    sum: ExactSum,
    /// The squares, each added as its rounded product and that product's exact error (a fused
    /// multiply-add), so that the sum of squares is exact too.
    squares: ExactSum,
}

impl SeedBatch {
    /// A batch of one seed's runs.
    pub fn of(runs: SeedRuns) -> SeedBatch {
        let mut curves = CurveSums::new();
        let mut measures: BTreeMap<String, BTreeMap<String, Vec<Option<f64>>>> = BTreeMap::new();
        for run in runs.runs {
            let experiment = curves.entry(run.experiment.clone()).or_default();
            for (behavior, points) in run.curves {
                let sums = experiment.entry(behavior).or_default();
                sums.resize_with(points.len(), PointSums::default);
                for (sums, value) in sums.iter_mut().zip(points) {
                    if let Some(value) = value {
                        sums.add(value);
                    }
                }
            }
            let columns = run.measures.into_iter().map(|(name, value)| (name, vec![Some(value)])).collect();
            measures.insert(run.experiment, columns);
        }
        SeedBatch { study: runs.study, fingerprint: runs.fingerprint, seeds: vec![runs.seed], measures, curves }
    }

    /// Takes in another batch of the same study and fingerprint.
    pub fn absorb(&mut self, other: SeedBatch) {
        let (before, added) = (self.seeds.len(), other.seeds.len());
        for (experiment, columns) in other.measures {
            let into = self.measures.entry(experiment).or_default();
            for (name, values) in columns {
                into.entry(name).or_insert_with(|| vec![None; before]).extend(values);
            }
        }
        // A measure the other batch lacks is undefined for its seeds.
        for column in self.measures.values_mut().flat_map(BTreeMap::values_mut) {
            column.resize(before + added, None);
        }
        self.seeds.extend(other.seeds);
        add_curves(&mut self.curves, &other.curves);
    }

    /// Why a batch read from a file cannot be used, if it cannot: every column as long as the
    /// seeds, every number finite.
    pub fn problem(&self) -> Option<String> {
        let mut columns = self.measures.values().flat_map(BTreeMap::values);
        if columns.clone().any(|column| column.len() != self.seeds.len()) {
            return Some(format!(
                "a measure does not have one value (or null) for each of the {} seeds",
                self.seeds.len()
            ));
        }
        if columns.any(|column| column.iter().flatten().any(|value| !value.is_finite())) {
            return Some("a measure is not a finite number".into());
        }
        let sums = self.curves.values().flat_map(BTreeMap::values).flatten();
        if sums.clone().any(|point| !point.sum.is_finite() || !point.squares.is_finite()) {
            return Some("a learning curve's sum is not finite".into());
        }
        None
    }
}

impl PointSums {
    fn add(&mut self, value: f64) {
        self.count += 1;
        self.sum.add(value);
        let square = value * value;
        self.squares.add(square);
        self.squares.add(value.mul_add(value, -square));
    }

    fn add_sums(&mut self, other: &PointSums) {
        self.count += other.count;
        self.sum.add_sum(&other.sum);
        self.squares.add_sum(&other.squares);
    }
}

fn add_curves(into: &mut CurveSums, from: &CurveSums) {
    for (experiment, behaviors) in from {
        let experiment = into.entry(experiment.clone()).or_default();
        for (behavior, points) in behaviors {
            let sums = experiment.entry(behavior.clone()).or_default();
            if sums.len() < points.len() {
                sums.resize_with(points.len(), PointSums::default);
            }
            for (sums, other) in sums.iter_mut().zip(points) {
                sums.add_sums(other);
            }
        }
    }
}

impl CollectedRuns {
    /// Runs of `studies` yet to come, whose measures beyond a block are kept in a scratch file
    /// made in `scratch` (an existing directory: the output directory of the run).
    pub fn new(studies: &[Study], scratch: &Path) -> CollectedRuns {
        CollectedRuns {
            studies: studies.iter().map(|study| StudyRuns::new(&study.name, &study.fingerprint, scratch)).collect(),
            finished: HashSet::new(),
        }
    }

    /// Folds a batch of seeds in; refuses runs of a study that is not one of these.
    pub fn add(&mut self, batch: &SeedBatch) -> Result<(), String> {
        let Some(index) = self.studies.iter().position(|study| study.name == batch.study) else {
            return Err(format!("the runs of study `{}` belong to none of the studies given", batch.study));
        };
        for seed in &batch.seeds {
            self.finished.insert((index, *seed));
        }
        self.studies[index].add(batch)
    }

    /// Whether the seed of the study at `study` (its index) has been folded.
    pub fn has(&self, study: usize, seed: u64) -> bool {
        self.finished.contains(&(study, seed))
    }

    /// How many seed runs were folded in all.
    pub fn len(&self) -> usize {
        self.studies.iter().map(|study| study.seeds.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The runs of the study named `name`.
    pub fn study(&self, name: &str) -> Option<&StudyRuns> {
        self.studies.iter().find(|study| study.name == name)
    }
}

impl StudyRuns {
    /// No runs yet of the study `name` with `fingerprint`; a scratch file, if needed, in `scratch`.
    pub fn new(name: &str, fingerprint: &str, scratch: &Path) -> StudyRuns {
        StudyRuns {
            name: name.to_string(),
            fingerprint: fingerprint.to_string(),
            seeds: Vec::new(),
            stale_seed: None,
            measures: MeasureStore::new(scratch),
            curves: CurveSums::new(),
        }
    }

    fn add(&mut self, batch: &SeedBatch) -> Result<(), String> {
        if batch.fingerprint != self.fingerprint {
            if let Some(seed) = batch.seeds.first() {
                self.stale_seed.get_or_insert(*seed);
            }
        }
        self.measures.add(batch.seeds.len(), &batch.measures)?;
        self.seeds.extend(&batch.seeds);
        add_curves(&mut self.curves, &batch.curves);
        Ok(())
    }

    /// The names of the measures of one experiment, in order.
    pub fn measure_names(&self, experiment: &str) -> Vec<String> {
        self.measures.measure_names(experiment)
    }

    /// One measure of one experiment, by seed (seeds where it is undefined are absent).
    pub fn values_by_seed(&self, experiment: &str, measure: &str) -> Result<BTreeMap<u64, f64>, String> {
        let values = self.measures.column(experiment, measure)?.unwrap_or_default();
        Ok(self
            .seeds
            .iter()
            .zip(values)
            .filter(|(_, value)| !value.is_nan())
            .map(|(seed, value)| (*seed, value))
            .collect())
    }

    /// A behavior's learning curve in one experiment: the mean and interval over seeds at each
    /// sample point (`None` where no seed has a value), or `None` when no seed recorded it.
    pub fn curve(&self, experiment: &str, behavior: &str) -> Option<Vec<Option<Estimate>>> {
        let points = self.curves.get(experiment)?.get(behavior)?;
        Some(
            points
                .iter()
                .map(|sums| {
                    (sums.count > 0)
                        .then(|| estimate_from_sums(sums.count as usize, sums.sum.value(), sums.squares.value()))
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::execute::ExperimentRun;
    use crate::study::stats::estimate;

    fn seed_runs(seed: u64, curve: Vec<Option<f64>>) -> SeedRuns {
        SeedRuns {
            study: "s".into(),
            fingerprint: "f".into(),
            seed,
            runs: vec![ExperimentRun {
                experiment: "e".into(),
                measures: [("measures.moves".to_string(), seed as f64)].into_iter().collect(),
                curves: [("finder".to_string(), curve)].into_iter().collect(),
            }],
        }
    }

    fn study_runs(order: &[u64], curves: &dyn Fn(u64) -> Vec<Option<f64>>) -> StudyRuns {
        let mut runs = StudyRuns::new("s", "f", &std::env::temp_dir());
        for seed in order {
            runs.add(&SeedBatch::of(seed_runs(*seed, curves(*seed)))).unwrap();
        }
        runs
    }

    #[test]
    fn curves_do_not_depend_on_the_order_seeds_arrive_in() {
        let curve = |seed: u64| (0..50).map(|point| Some((seed as f64 * 0.1 + point as f64).sin() * 1e3)).collect();
        let forward = study_runs(&(1..=40).collect::<Vec<_>>(), &curve);
        let backward = study_runs(&(1..=40).rev().collect::<Vec<_>>(), &curve);
        assert_eq!(forward.curve("e", "finder"), backward.curve("e", "finder"));
        // And they agree with the two-pass estimate of the values to within rounding.
        let exact = forward.curve("e", "finder").unwrap();
        for (point, estimate_here) in exact.iter().enumerate() {
            let values: Vec<f64> = (1..=40).map(|seed| curve(seed)[point].unwrap()).collect();
            let two_pass = estimate(&values);
            let here = estimate_here.unwrap();
            assert!((here.mean - two_pass.mean).abs() <= 1e-12 * two_pass.mean.abs().max(1.0));
            assert!((here.ci95[1] - two_pass.ci95[1]).abs() <= 1e-9 * two_pass.ci95[1].abs().max(1.0));
        }
    }

    #[test]
    fn batches_give_the_curves_and_measures_of_seeds_folded_one_by_one() {
        let curve = |seed: u64| (0..30).map(|point| Some(1.0 / (seed as f64 + point as f64 + 0.3))).collect();
        let one_by_one = study_runs(&(1..=20).collect::<Vec<_>>(), &curve);
        let mut batched = StudyRuns::new("s", "f", &std::env::temp_dir());
        for first in [1u64, 8, 15] {
            let mut batch = SeedBatch::of(seed_runs(first, curve(first)));
            for seed in first + 1..(first + 7).min(21) {
                batch.absorb(SeedBatch::of(seed_runs(seed, curve(seed))));
            }
            // Through the journal's text and back.
            let batch: SeedBatch = serde_json::from_str(&serde_json::to_string(&batch).unwrap()).unwrap();
            batched.add(&batch).unwrap();
        }
        assert_eq!(batched.curve("e", "finder"), one_by_one.curve("e", "finder"));
        assert_eq!(batched.values_by_seed("e", "measures.moves"), one_by_one.values_by_seed("e", "measures.moves"));
    }

    #[test]
    fn points_without_values_stay_undefined_and_short_curves_count_where_they_reach() {
        let curve = |seed: u64| if seed == 1 { vec![Some(1.0), None, Some(3.0)] } else { vec![Some(2.0)] };
        let runs = study_runs(&[1, 2], &curve);
        let estimates = runs.curve("e", "finder").unwrap();
        assert_eq!(estimates.len(), 3);
        assert_eq!(estimates[0].unwrap().mean, 1.5);
        assert_eq!(estimates[0].unwrap().n, 2);
        assert!(estimates[1].is_none());
        assert_eq!(estimates[2].unwrap().n, 1);
        assert_eq!(
            runs.values_by_seed("e", "measures.moves").unwrap().into_iter().collect::<Vec<_>>(),
            [(1, 1.0), (2, 2.0)]
        );
    }
}
