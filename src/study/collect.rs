//! Folding finished seed runs into what a study's summary needs, one seed at a time, so that a
//! study's memory does not grow with its learning curves: each seed's measures are kept (the
//! paired tests and bootstrap intervals need them by seed, and the report lists them), while
//! its curves are added into exact sums per sample point and then dropped.
//!
//! The sums are exact (`fsum`, Shewchuk's partials) and rounded once when read, so a curve's
//! mean is the correctly rounded mean of its seeds' values, whatever the order in which seeds
//! finish, the number of threads, or how the seeds were split into shards.

use crate::study::execute::SeedRuns;
use crate::study::file::Study;
use crate::study::stats::{estimate_from_sums, Estimate};
use fsum::FSum;
use std::collections::{BTreeMap, HashSet};

/// Every seed run of a set of studies, folded as it arrives.
#[derive(Debug, Clone, Default)]
pub struct CollectedRuns {
    studies: Vec<StudyRuns>,
    /// (study index, seed) of every run folded, to skip finished seeds on resume.
    finished: HashSet<(usize, u64)>,
}

/// What one study's seeds have produced so far.
#[derive(Debug, Clone, Default)]
pub struct StudyRuns {
    pub name: String,
    pub fingerprint: String,
    /// Every seed folded, in arrival order (a seed folded twice appears twice).
    pub seeds: Vec<u64>,
    /// A seed whose runs were made by another version of the study, if any.
    pub stale_seed: Option<u64>,
    /// Per experiment and measure, each seed's value (in arrival order).
    measures: BTreeMap<String, BTreeMap<String, Vec<(u64, f64)>>>,
    /// Per experiment and behavior, the learning curve's sums at each sample point.
    curves: BTreeMap<String, BTreeMap<String, Vec<PointSums>>>,
}

/// The seeds' values at one point of a learning curve, summed exactly.
#[derive(Debug, Clone, Default)]
struct PointSums {
    count: usize,
    sum: FSum,
    /// The squares, each added as its rounded product and that product's exact error (a fused
    /// multiply-add), so that the sum of squares is exact too.
    squares: FSum,
}

impl CollectedRuns {
    pub fn new(studies: &[Study]) -> CollectedRuns {
        CollectedRuns {
            studies: studies
                .iter()
                .map(|study| StudyRuns {
                    name: study.name.clone(),
                    fingerprint: study.fingerprint.clone(),
                    ..StudyRuns::default()
                })
                .collect(),
            finished: HashSet::new(),
        }
    }

    /// Folds one seed's runs in; refuses runs of a study that is not one of these.
    pub fn add(&mut self, runs: SeedRuns) -> Result<(), String> {
        let Some(index) = self.studies.iter().position(|study| study.name == runs.study) else {
            return Err(format!("the runs of study `{}` belong to none of the studies given", runs.study));
        };
        self.finished.insert((index, runs.seed));
        self.studies[index].add(runs);
        Ok(())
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
    fn add(&mut self, runs: SeedRuns) {
        if runs.fingerprint != self.fingerprint {
            self.stale_seed.get_or_insert(runs.seed);
        }
        self.seeds.push(runs.seed);
        for run in runs.runs {
            let measures = self.measures.entry(run.experiment.clone()).or_default();
            for (name, value) in run.measures {
                measures.entry(name).or_default().push((runs.seed, value));
            }
            let curves = self.curves.entry(run.experiment).or_default();
            for (behavior, points) in run.curves {
                let sums = curves.entry(behavior).or_default();
                if sums.len() < points.len() {
                    sums.resize_with(points.len(), PointSums::default);
                }
                for (sums, value) in sums.iter_mut().zip(points) {
                    if let Some(value) = value {
                        sums.count += 1;
                        sums.sum.add(value);
                        let square = value * value;
                        sums.squares.add(square);
                        sums.squares.add(value.mul_add(value, -square));
                    }
                }
            }
        }
    }

    /// The names of the measures of one experiment, in order.
    pub fn measure_names(&self, experiment: &str) -> Vec<String> {
        self.measures.get(experiment).map(|measures| measures.keys().cloned().collect()).unwrap_or_default()
    }

    /// One measure of one experiment, by seed (seeds where it is undefined are absent).
    pub fn values_by_seed(&self, experiment: &str, measure: &str) -> BTreeMap<u64, f64> {
        self.measures
            .get(experiment)
            .and_then(|measures| measures.get(measure))
            .map(|values| values.iter().copied().collect())
            .unwrap_or_default()
    }

    /// A behavior's learning curve in one experiment: the mean and interval over seeds at each
    /// sample point (`None` where no seed has a value), or `None` when no seed recorded it.
    pub fn curve(&self, experiment: &str, behavior: &str) -> Option<Vec<Option<Estimate>>> {
        let points = self.curves.get(experiment)?.get(behavior)?;
        Some(
            points
                .iter()
                .map(|sums| {
                    (sums.count > 0).then(|| estimate_from_sums(sums.count, sums.sum.value(), sums.squares.value()))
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
        let mut runs = StudyRuns { name: "s".into(), fingerprint: "f".into(), ..StudyRuns::default() };
        for seed in order {
            runs.add(seed_runs(*seed, curves(*seed)));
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
    fn points_without_values_stay_undefined_and_short_curves_count_where_they_reach() {
        let curve = |seed: u64| if seed == 1 { vec![Some(1.0), None, Some(3.0)] } else { vec![Some(2.0)] };
        let runs = study_runs(&[1, 2], &curve);
        let estimates = runs.curve("e", "finder").unwrap();
        assert_eq!(estimates.len(), 3);
        assert_eq!(estimates[0].unwrap().mean, 1.5);
        assert_eq!(estimates[0].unwrap().n, 2);
        assert!(estimates[1].is_none());
        assert_eq!(estimates[2].unwrap().n, 1);
        assert_eq!(runs.values_by_seed("e", "measures.moves").into_iter().collect::<Vec<_>>(), [(1, 1.0), (2, 2.0)]);
    }
}
