//! Honest statistics over seeds: means with Student-t 95% intervals, paired differences with
//! a percentile bootstrap interval, and the probability that A beats B as rliable defines it.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A mean and its 95% confidence interval over `n` values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub mean: f64,
    pub ci95: [f64; 2],
    pub n: usize,
}

/// The mean of the values with a t interval; a single value has an interval of itself.
pub fn estimate(values: &[f64]) -> Estimate {
    let n = values.len();
    if n == 0 {
        return Estimate { mean: f64::NAN, ci95: [f64::NAN, f64::NAN], n };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Estimate { mean, ci95: [mean, mean], n };
    }
    let variance = values.iter().map(|value| (value - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let critical = StudentsT::new(0.0, 1.0, (n - 1) as f64).map_or(1.96, |t| t.inverse_cdf(0.975));
    let half = critical * (variance / n as f64).sqrt();
    Estimate { mean, ci95: [mean - half, mean + half], n }
}

/// Resamples used for the bootstrap interval of a paired difference.
pub const BOOTSTRAP_RESAMPLES: usize = 4000;

/// The mean of the paired differences `a[i] - b[i]` with a 95% percentile bootstrap interval.
/// The resampling generator is seeded, so the interval is reproducible.
pub fn paired_difference(a: &[f64], b: &[f64]) -> Estimate {
    let differences: Vec<f64> = a.iter().zip(b).map(|(a, b)| a - b).collect();
    let n = differences.len();
    if n == 0 {
        return Estimate { mean: f64::NAN, ci95: [f64::NAN, f64::NAN], n };
    }
    let mean = differences.iter().sum::<f64>() / n as f64;
    let mut rng = Pcg64Mcg::seed_from_u64(0x5eed_b007);
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..n).map(|_| differences[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |quantile: f64| {
        means[((quantile * (BOOTSTRAP_RESAMPLES - 1) as f64).round() as usize).min(BOOTSTRAP_RESAMPLES - 1)]
    };
    Estimate { mean, ci95: [at(0.025), at(0.975)], n }
}

/// rliable's probability of improvement: P(X > Y) + P(X = Y) / 2 over every pair of a run of
/// A and a run of B.
pub fn probability_a_beats_b(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let score: f64 = a
        .iter()
        .flat_map(|x| {
            b.iter().map(move |y| {
                if x > y {
                    1.0
                } else if x == y {
                    0.5
                } else {
                    0.0
                }
            })
        })
        .sum();
    score / (a.len() * b.len()) as f64
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    AAhead,
    BAhead,
    NoDifference,
}

impl Verdict {
    /// A is ahead when the whole interval of the difference is above zero, B when below.
    pub fn of(difference: &Estimate) -> Verdict {
        if difference.ci95[0] > 0.0 {
            Verdict::AAhead
        } else if difference.ci95[1] < 0.0 {
            Verdict::BAhead
        } else {
            Verdict::NoDifference
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Verdict::AAhead => "A ahead",
            Verdict::BAhead => "B ahead",
            Verdict::NoDifference => "no difference at this sample size",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_t_interval_computed_by_hand() {
        // Mean 2, sample sd 1, n 3: half width t(0.975, 2) * 1 / sqrt 3 = 4.303 / 1.732 = 2.484.
        let estimate = estimate(&[1.0, 2.0, 3.0]);
        assert_eq!(estimate.mean, 2.0);
        assert!((estimate.ci95[1] - 2.0 - 2.4842).abs() < 1e-3, "{estimate:?}");
    }

    #[test]
    fn probability_of_improvement_counts_ties_as_half() {
        // Pairs (2,1) win, (2,3) lose, (3,1) win, (3,3) tie: 2.5 of 4.
        assert_eq!(probability_a_beats_b(&[2.0, 3.0], &[1.0, 3.0]), 2.5 / 4.0);
    }

    #[test]
    fn verdicts_follow_the_interval() {
        let ahead = paired_difference(&[3.0, 4.0, 5.0, 4.0], &[1.0, 1.5, 2.0, 1.0]);
        assert_eq!(Verdict::of(&ahead), Verdict::AAhead);
        let mixed = paired_difference(&[1.0, 2.0, 1.0, 2.0], &[2.0, 1.0, 2.0, 1.0]);
        assert_eq!(Verdict::of(&mixed), Verdict::NoDifference);
    }
}
