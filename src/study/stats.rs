//! Statistics a reviewer accepts. Every quantity has one method, named in the output:
//! - the mean of a measure over seeds: a Student-t 95% interval for an unbounded measure, a
//!   seeded percentile bootstrap for a bounded one (its interval never leaves the range);
//! - a paired comparison: the mean of the per-seed differences A - B with a seeded percentile
//!   bootstrap 95% interval (and a 90% one for equivalence), a sign-flip randomisation p-value
//!   (for Holm's correction), and two probabilities of improvement, paired and unpaired;
//! - a verdict that knows the measure's direction: better, worse, higher, lower, equivalent
//!   within a margin (two one-sided tests, in their interval-inclusion form), inconclusive, too
//!   few seeds, or constant;
//! - a prediction interval for one more run, to ask whether a single published run is a value
//!   our runs could give.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};
use subsume_runtime::run::measure_info::{Direction, Range};

/// How an interval was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntervalMethod {
    StudentT,
    BootstrapPercentile,
    /// Fewer than two values: no interval.
    None,
}

/// A mean and its 95% interval over `n` values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub mean: f64,
    pub ci95: [f64; 2],
    pub n: usize,
    pub method: IntervalMethod,
}

/// Resamples of every bootstrap here.
pub const BOOTSTRAP_RESAMPLES: usize = 4000;

/// The seed of every resampling, so that every interval is the same on every run.
const RESAMPLING_SEED: u64 = 0x5eed_b007;

fn undefined(n: usize) -> Estimate {
    Estimate { mean: f64::NAN, ci95: [f64::NAN, f64::NAN], n, method: IntervalMethod::None }
}

fn mean_of(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// The two-sided `level` quantile of Student's t with `freedom` degrees of freedom.
fn t_quantile(level: f64, freedom: usize) -> f64 {
    StudentsT::new(0.0, 1.0, freedom as f64).map_or(1.96, |t| t.inverse_cdf(0.5 + level / 2.0))
}

/// The mean of the values with a Student-t 95% interval (no interval for fewer than two).
pub fn estimate(values: &[f64]) -> Estimate {
    let n = values.len();
    if n == 0 {
        return undefined(0);
    }
    let mean = mean_of(values);
    if n == 1 {
        return Estimate { mean, ci95: [f64::NAN, f64::NAN], n, method: IntervalMethod::None };
    }
    Estimate { mean, ci95: t_interval(values, 0.95), n, method: IntervalMethod::StudentT }
}

/// The Student-t interval of the mean at `level` (two or more values).
fn t_interval(values: &[f64], level: f64) -> [f64; 2] {
    let n = values.len();
    let mean = mean_of(values);
    let variance = values.iter().map(|value| (value - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = t_quantile(level, n - 1) * (variance / n as f64).sqrt();
    [mean - half, mean + half]
}

/// [`estimate`] from the count, sum and sum of squares of the values (each exact, rounded once),
/// for values that are not kept. The variance is `(squares - sum^2 / n) / (n - 1)`, which loses
/// digits only when the spread is below a billionth of the mean, where the interval is nil anyway.
pub fn estimate_from_sums(n: usize, sum: f64, squares: f64) -> Estimate {
    if n == 0 {
        return undefined(0);
    }
    let mean = sum / n as f64;
    if n == 1 {
        return Estimate { mean, ci95: [f64::NAN, f64::NAN], n, method: IntervalMethod::None };
    }
    let variance = ((squares - sum * (sum / n as f64)) / (n - 1) as f64).max(0.0);
    let half = t_quantile(0.95, n - 1) * (variance / n as f64).sqrt();
    Estimate { mean, ci95: [mean - half, mean + half], n, method: IntervalMethod::StudentT }
}

/// The mean of a measure's values with the interval its range calls for.
pub fn estimate_in(values: &[f64], range: Range) -> Estimate {
    if range.is_bounded() {
        bounded_estimates(&[values]).remove(0)
    } else {
        estimate(values)
    }
}

/// [`estimate_in`] of many bounded measures at once (a percentile bootstrap each, or no interval
/// for fewer than two values), each result the same bits as alone.
///
/// The bootstraps of measures with the same number of values draw the same resample indices
/// (one seed, one length), so they share one pass of draws: each draw adds the value at that
/// index of every measure. A study's bounded measures (counts, rates, ratings: dozens an
/// experiment) thus cost one stream of random draws instead of one each; each measure's sums
/// still add its own values in draw order.
pub fn bounded_estimates(columns: &[&[f64]]) -> Vec<Estimate> {
    let mut estimates: Vec<Option<Estimate>> = vec![None; columns.len()];
    let mut lengths: Vec<usize> = columns.iter().map(|values| values.len()).collect();
    lengths.sort_unstable();
    lengths.dedup();
    for n in lengths {
        let indices: Vec<usize> = (0..columns.len()).filter(|index| columns[*index].len() == n).collect();
        if n < 2 {
            for index in indices {
                estimates[index] = Some(estimate(columns[index]));
            }
            continue;
        }
        let group: Vec<&[f64]> = indices.iter().map(|index| columns[*index]).collect();
        for (index, means) in indices.into_iter().zip(bootstrap_means(&group)) {
            estimates[index] = Some(Estimate {
                mean: mean_of(columns[index]),
                ci95: percentile_interval(&means, 0.95),
                n,
                method: IntervalMethod::BootstrapPercentile,
            });
        }
    }
    estimates.into_iter().map(|estimate| estimate.expect("every column has a length")).collect()
}

/// Columns a bootstrap sums side by side: a block of eight values, one cache line, whose sums
/// the compiler keeps in registers.
const BLOCK_COLUMNS: usize = 8;

/// Eight columns' values of one seed, aligned to a cache line.
#[derive(Clone, Copy)]
#[repr(align(64))]
struct SeedBlock([f64; BLOCK_COLUMNS]);

/// The sorted means of [`BOOTSTRAP_RESAMPLES`] resamples of each column (all of one length,
/// at least one value), from the fixed resampling seed.
///
/// Each resample's draws are made first, in the order one column's bootstrap makes them; then
/// the columns are summed eight at a time over those draws, each column's values added in
/// draw order (so the same bits as a column bootstrapped alone). Summing a block at a time
/// keeps its sums in registers and reads the block's values of every seed from one array of
/// a cache line a seed (640 KB at 10,000 seeds), where summing every column at each draw read
/// and wrote the sums in memory and read a row of the whole table at random.
fn bootstrap_means(columns: &[&[f64]]) -> Vec<Vec<f64>> {
    let (n, width) = (columns[0].len(), columns.len());
    let blocks = width.div_ceil(BLOCK_COLUMNS);
    // Block-major, then seed: block b of seed s at `b * n + s`; columns past the last are 0.
    let mut table = vec![SeedBlock([0.0; BLOCK_COLUMNS]); blocks * n];
    for (column, values) in columns.iter().enumerate() {
        let (block, lane) = (column / BLOCK_COLUMNS, column % BLOCK_COLUMNS);
        for (seed, value) in values.iter().enumerate() {
            table[block * n + seed].0[lane] = *value;
        }
    }
    // `Sum for f64` folds from its value for no items; starting there keeps every bit, even the
    // sign of a zero.
    let start: f64 = std::iter::empty::<f64>().sum();
    let mut rng = Pcg64Mcg::seed_from_u64(RESAMPLING_SEED);
    let mut means = vec![Vec::with_capacity(BOOTSTRAP_RESAMPLES); width];
    let mut drawn = vec![0usize; n];
    for _ in 0..BOOTSTRAP_RESAMPLES {
        for seed in &mut drawn {
            *seed = rng.random_range(0..n);
        }
        for block in 0..blocks {
            let seeds = &table[block * n..(block + 1) * n];
            let sums = block_sums(seeds, &drawn, start);
            let first = block * BLOCK_COLUMNS;
            for (lane, sum) in sums.iter().enumerate().take(width - first) {
                means[first + lane].push(sum / n as f64);
            }
        }
    }
    for column in &mut means {
        column.sort_by(f64::total_cmp);
    }
    means
}

/// The sums of one block's values over the seeds `drawn`, in draw order, each from `start`.
/// A function of its own, so that its eight sums stay in registers: inside the bootstrap's
/// loops the compiler kept them in memory, which made every draw wait on the last one's store.
#[inline(never)]
fn block_sums(seeds: &[SeedBlock], drawn: &[usize], start: f64) -> [f64; BLOCK_COLUMNS] {
    let mut sums = [start; BLOCK_COLUMNS];
    for seed in drawn {
        let values = &seeds[*seed].0;
        for lane in 0..BLOCK_COLUMNS {
            sums[lane] += values[lane];
        }
    }
    sums
}

/// The percentile interval at `level` of sorted bootstrap means.
fn percentile_interval(sorted: &[f64], level: f64) -> [f64; 2] {
    let last = sorted.len() - 1;
    let at = |quantile: f64| sorted[((quantile * last as f64).round() as usize).min(last)];
    [at((1.0 - level) / 2.0), at((1.0 + level) / 2.0)]
}

/// rliable's interquartile mean: the mean of the middle half, a quarter of the values cut from
/// each end (as scipy's `trim_mean(values, 0.25)`).
pub fn interquartile_mean(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted.len() / 4;
    let middle = &sorted[cut..sorted.len() - cut];
    if middle.is_empty() {
        f64::NAN
    } else {
        mean_of(middle)
    }
}

/// The interquartile mean with a seeded percentile bootstrap 95% interval.
pub fn interquartile_estimate(values: &[f64]) -> Estimate {
    let n = values.len();
    if n < 2 {
        return Estimate { mean: interquartile_mean(values), ci95: [f64::NAN; 2], n, method: IntervalMethod::None };
    }
    let mut rng = Pcg64Mcg::seed_from_u64(RESAMPLING_SEED);
    let mut resampled: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| interquartile_mean(&(0..n).map(|_| values[rng.random_range(0..n)]).collect::<Vec<_>>()))
        .collect();
    resampled.sort_by(f64::total_cmp);
    Estimate {
        mean: interquartile_mean(values),
        ci95: percentile_interval(&resampled, 0.95),
        n,
        method: IntervalMethod::BootstrapPercentile,
    }
}

/// rliable's performance profile: for each threshold, the share of runs above it.
pub fn performance_profile(values: &[f64], thresholds: &[f64]) -> Vec<f64> {
    thresholds
        .iter()
        .map(|threshold| values.iter().filter(|value| *value > threshold).count() as f64 / values.len().max(1) as f64)
        .collect()
}

/// A 95% prediction interval for one more run: mean +- t s sqrt(1 + 1/n).
pub fn prediction_interval(values: &[f64]) -> Option<[f64; 2]> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let mean = mean_of(values);
    let sd = (values.iter().map(|value| (value - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let half = t_quantile(0.95, n - 1) * sd * (1.0 + 1.0 / n as f64).sqrt();
    Some([mean - half, mean + half])
}

/// rliable's probability of improvement, unpaired: P(X > Y) + P(X = Y) / 2 over every pair of
/// a run of A and a run of B.
///
/// Counted through B sorted, each run of A placed in it by two binary searches, instead of by
/// every pair (10^8 pairs a comparison at 10,000 seeds): the wins and ties are whole numbers and
/// the pairwise sum of ones and halves is exact, so the score is the same bits either way.
pub fn probability_of_improvement(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    if a.iter().chain(b).any(|value| value.is_nan()) {
        let score: f64 = a.iter().flat_map(|x| b.iter().map(move |y| win(*x, *y))).sum();
        return score / (a.len() * b.len()) as f64;
    }
    let mut sorted = b.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    let (mut wins, mut ties) = (0u64, 0u64);
    for x in a {
        let below = sorted.partition_point(|y| y < x);
        let up_to = sorted.partition_point(|y| y <= x);
        wins += below as u64;
        ties += (up_to - below) as u64;
    }
    // Twice the score is a whole number below 2^53: exact, and halved exactly.
    let score = (2 * wins + ties) as f64 / 2.0;
    score / (a.len() * b.len()) as f64
}

/// The paired probability of improvement: the share of seeds on which A beats B (ties half).
pub fn paired_probability_of_improvement(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return f64::NAN;
    }
    a.iter().zip(b).map(|(x, y)| win(*x, *y)).sum::<f64>() / a.len() as f64
}

fn win(x: f64, y: f64) -> f64 {
    if x > y {
        1.0
    } else if x == y {
        0.5
    } else {
        0.0
    }
}

/// Flips drawn for the randomisation test past [`EXACT_FLIPS_UP_TO`] pairs.
const RANDOM_FLIPS: usize = 20_000;

/// Up to this many pairs, every sign pattern is enumerated.
const EXACT_FLIPS_UP_TO: usize = 16;

/// Flip patterns the randomisation test sums side by side (a divisor of [`RANDOM_FLIPS`]).
const FLIP_STREAMS: usize = 4;
const _: () = assert!(RANDOM_FLIPS.is_multiple_of(FLIP_STREAMS));

/// Two-sided sign-flip randomisation p-value of the paired differences' mean: under no
/// effect each difference is as likely negative as positive. Exact for up to 16 pairs, else
/// from seeded random flips (with the observed pattern counted, so it is never 0).
pub fn sign_flip_p_value(differences: &[f64]) -> f64 {
    let n = differences.len();
    if n == 0 {
        return f64::NAN;
    }
    let observed = differences.iter().sum::<f64>().abs();
    // A hair of tolerance so that the observed pattern itself always counts.
    let tolerance = 1e-12 * (1.0 + observed);
    let at_least = |sum: f64| sum.abs() >= observed - tolerance;
    if n <= EXACT_FLIPS_UP_TO {
        let patterns = 1u32 << n;
        let extreme = (0..patterns)
            .filter(|pattern| {
                at_least(
                    differences.iter().enumerate().map(|(i, d)| if pattern & (1 << i) != 0 { -d } else { *d }).sum(),
                )
            })
            .count();
        return extreme as f64 / f64::from(patterns);
    }
    // A flip is the sign bit's, which is what negation does to every number: the same bits as
    // `-d`, without a branch on a coin toss (mispredicted half the time, 20,000 flips of every
    // seed per comparison).
    let flipped = |d: f64, flip: bool| f64::from_bits(d.to_bits() ^ (u64::from(flip) << 63));
    // Flip pattern k takes the k-th n coins of one seeded stream. `FLIP_STREAMS` patterns are
    // summed side by side, each from its own copy of the stream advanced to its first coin
    // (then past the patterns of the others), so that the generator's steps and the sums of
    // several patterns overlap instead of waiting on each other: the same coins, in the same
    // order within each sum, as one stream drawn pattern after pattern.
    let stream = Pcg64Mcg::seed_from_u64(RESAMPLING_SEED);
    let mut streams: [Pcg64Mcg; FLIP_STREAMS] = std::array::from_fn(|index| {
        let mut copy = stream.clone();
        copy.advance((index * n) as u128);
        copy
    });
    let start: f64 = std::iter::empty::<f64>().sum();
    let mut extreme = 0;
    for _ in 0..RANDOM_FLIPS / FLIP_STREAMS {
        let mut sums = [start; FLIP_STREAMS];
        for d in differences {
            for (sum, stream) in sums.iter_mut().zip(&mut streams) {
                *sum += flipped(*d, stream.random::<bool>());
            }
        }
        extreme += sums.iter().filter(|sum| at_least(**sum)).count();
        for stream in &mut streams {
            stream.advance(((FLIP_STREAMS - 1) * n) as u128);
        }
    }
    (extreme + 1) as f64 / (RANDOM_FLIPS + 1) as f64
}

/// The least pairs at which a family of `family` sign-flip tests can confirm anything under
/// Holm: its smallest p-value must be below `0.05 / family` at Holm's first step. Up to 16 pairs
/// the exact test's smallest p is `2 / 2^n`; past them the random flips' is `1 / 20,001`, which
/// passes for any family under 1,000.
pub fn seeds_holm_needs(family: usize) -> usize {
    let threshold = 0.05 / family.max(1) as f64;
    (1..=EXACT_FLIPS_UP_TO).find(|n| 2.0 / f64::from(1u32 << n) < threshold).unwrap_or(EXACT_FLIPS_UP_TO + 1)
}

/// Holm's step-down correction: adjusted p-values in the input order.
pub fn holm(p_values: &[f64]) -> Vec<f64> {
    let m = p_values.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|a, b| p_values[*a].total_cmp(&p_values[*b]));
    let mut adjusted = vec![f64::NAN; m];
    let mut running = 0.0f64;
    for (rank, index) in order.into_iter().enumerate() {
        running = running.max(((m - rank) as f64 * p_values[index]).min(1.0));
        adjusted[index] = running;
    }
    adjusted
}

/// What a paired comparison finds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    ABetter,
    AWorse,
    /// For a measure without a better direction.
    AHigher,
    ALower,
    /// The 90% interval of the difference lies within the margin.
    Equivalent,
    Inconclusive,
    /// Fewer paired seeds than the minimum: no verdict is given.
    TooFewSeeds,
    /// Both arms gave one and the same value on every seed.
    Constant,
    /// More than [`MAX_MISSING_SHARE`] of the seeds have no value in an arm (a behavior that
    /// never took control has no average reward): the seeds left are a selected sample.
    TooManyMissing,
}

impl Verdict {
    pub fn describe(self) -> &'static str {
        match self {
            Verdict::ABetter => "A better",
            Verdict::AWorse => "A worse",
            Verdict::AHigher => "A higher",
            Verdict::ALower => "A lower",
            Verdict::Equivalent => "equivalent",
            Verdict::Inconclusive => "inconclusive",
            Verdict::TooFewSeeds => "too few seeds",
            Verdict::Constant => "constant",
            Verdict::TooManyMissing => "too many seeds without a value",
        }
    }
}

/// chosen: a verdict needs a value on at least nine seeds in ten in each arm. Seeds without one
/// are those on which a behavior never took control, which is not chance: in the runs the
/// issue was found on, the four seeds a learner lost of thirty were its worst. Past a tenth the
/// paired seeds are a selected sample, and a verdict on them would speak for runs it left out.
pub const MAX_MISSING_SHARE: f64 = 0.1;

/// The least paired seeds for any verdict, unless a study or `ab` says otherwise.
pub const DEFAULT_MIN_PAIRS: usize = 10;

/// The fewest paired seeds a study or `ab` may ask a verdict of: an exact two-sided sign-flip
/// test of n pairs cannot give p below 2 / 2^n, which is 0.0625 at 5 pairs, so fewer than 6
/// could only ever give verdicts the test behind them does not support.
pub const LEAST_MIN_PAIRS: usize = 6;

/// chosen: without a margin stated for a claim, two arms are equivalent when their difference
/// stays within a tenth of the reference arm's mean; a smaller difference is not one these
/// papers would call an effect.
pub const DEFAULT_RELATIVE_MARGIN: f64 = 0.1;

/// How a comparison is judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judgement {
    pub direction: Direction,
    /// Equivalence margin, absolute; `None` to use [`DEFAULT_RELATIVE_MARGIN`] of B's mean.
    pub margin: Option<f64>,
    pub min_pairs: usize,
}

/// Everything a paired comparison of A and B reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// A - B over the paired seeds, with its 95% Student-t interval.
    pub difference: Estimate,
    /// The 90% Student-t interval of A - B (two one-sided tests at 5%).
    pub difference_ci90: [f64; 2],
    /// The equivalence margin used.
    pub margin: f64,
    /// The share of seeds on which A is better than B (ties half): lower for a lower-is-better
    /// measure, higher otherwise.
    pub p_improvement_paired: f64,
    /// rliable's probability of improvement over every pair of runs, the same way round.
    pub p_improvement_unpaired: f64,
    /// Two-sided sign-flip randomisation p-value, and after Holm's correction when applied.
    pub p_value: f64,
    pub p_value_holm: Option<f64>,
    pub verdict: Verdict,
}

/// Compares paired values (`a[i]` and `b[i]` from seed i).
pub fn compare(a: &[f64], b: &[f64], judgement: Judgement) -> Paired {
    let differences: Vec<f64> = a.iter().zip(b).map(|(a, b)| a - b).collect();
    let n = differences.len();
    let margin = judgement.margin.unwrap_or_else(|| DEFAULT_RELATIVE_MARGIN * mean_of(b).abs());
    if n == 0 {
        return Paired {
            difference: undefined(0),
            difference_ci90: [f64::NAN, f64::NAN],
            margin,
            p_improvement_paired: f64::NAN,
            p_improvement_unpaired: f64::NAN,
            p_value: f64::NAN,
            p_value_holm: None,
            verdict: Verdict::TooFewSeeds,
        };
    }
    // chosen: the paired differences' Student-t intervals, 95% for a direction and 90% for
    // equivalence (two one-sided t tests at 5%, statsmodels' `ttost_paired`). The percentile
    // bootstrap used before is too narrow at the seed counts studies run: over disjoint 10-seed
    // A/A blocks it declared 10% of identical arms different, where the t test keeps near 5%
    // (`calibration_tests` below measures it on runs of a real architecture).
    let (difference, difference_ci90) = if n >= 2 {
        (estimate(&differences), t_interval(&differences, 0.90))
    } else {
        (Estimate { mean: differences[0], ci95: [f64::NAN, f64::NAN], n, method: IntervalMethod::None }, [f64::NAN; 2])
    };
    let constant = a.iter().chain(b).all(|value| *value == a[0]);
    let verdict = if constant {
        Verdict::Constant
    } else if n < judgement.min_pairs.max(2) {
        Verdict::TooFewSeeds
    } else {
        directional(&difference, difference_ci90, margin, judgement.direction)
    };
    // The probabilities of improvement are of A being better, as rliable defines them: for a
    // lower-is-better measure, of A being lower (and, without a better direction, higher).
    let (better_a, better_b): (Vec<f64>, Vec<f64>) = match judgement.direction {
        Direction::LowerIsBetter => (a.iter().map(|x| -x).collect(), b.iter().map(|y| -y).collect()),
        Direction::HigherIsBetter | Direction::Neither => (a.to_vec(), b.to_vec()),
    };
    Paired {
        difference,
        difference_ci90,
        margin,
        p_improvement_paired: paired_probability_of_improvement(&better_a, &better_b),
        p_improvement_unpaired: probability_of_improvement(&better_a, &better_b),
        p_value: sign_flip_p_value(&differences),
        p_value_holm: None,
        verdict,
    }
}

fn directional(difference: &Estimate, ci90: [f64; 2], margin: f64, direction: Direction) -> Verdict {
    let higher = difference.ci95[0] > 0.0;
    let lower = difference.ci95[1] < 0.0;
    match (higher, lower, direction) {
        (true, _, Direction::HigherIsBetter) | (_, true, Direction::LowerIsBetter) => Verdict::ABetter,
        (true, _, Direction::LowerIsBetter) | (_, true, Direction::HigherIsBetter) => Verdict::AWorse,
        (true, _, Direction::Neither) => Verdict::AHigher,
        (_, true, Direction::Neither) => Verdict::ALower,
        _ if -margin <= ci90[0] && ci90[1] <= margin => Verdict::Equivalent,
        _ => Verdict::Inconclusive,
    }
}

impl Paired {
    /// Applies Holm's correction to a family of comparisons: a firm direction stands only if
    /// its adjusted p-value is below 5% as well.
    pub fn correct_family(family: &mut [&mut Paired]) {
        let adjusted = holm(&family.iter().map(|paired| paired.p_value).collect::<Vec<_>>());
        for (paired, p) in family.iter_mut().zip(adjusted) {
            paired.p_value_holm = Some(p);
            let firm =
                matches!(paired.verdict, Verdict::ABetter | Verdict::AWorse | Verdict::AHigher | Verdict::ALower);
            if firm && p >= 0.05 {
                paired.verdict = Verdict::Inconclusive;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn judged(direction: Direction) -> Judgement {
        Judgement { direction, margin: None, min_pairs: 3 }
    }

    /// The percentile bootstrap of one measure as first written: its own stream of draws,
    /// summed with `Iterator::sum`. The shared-draw version must give the same bits.
    fn bootstrap_alone(values: &[f64]) -> [f64; 2] {
        let n = values.len();
        let mut rng = Pcg64Mcg::seed_from_u64(RESAMPLING_SEED);
        let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
            .map(|_| (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64)
            .collect();
        means.sort_by(f64::total_cmp);
        let at = |quantile: f64| {
            means[((quantile * (BOOTSTRAP_RESAMPLES - 1) as f64).round() as usize).min(BOOTSTRAP_RESAMPLES - 1)]
        };
        [at(0.025), at(0.975)]
    }

    /// The random sign flips are negations: the p-value is the bits of the test written with
    /// `-d`, for differences with zeros of both signs.
    #[test]
    fn random_sign_flips_are_negations() {
        let reference = |differences: &[f64]| {
            let observed = differences.iter().sum::<f64>().abs();
            let tolerance = 1e-12 * (1.0 + observed);
            let mut rng = Pcg64Mcg::seed_from_u64(RESAMPLING_SEED);
            let extreme = (0..RANDOM_FLIPS)
                .filter(|_| {
                    differences.iter().map(|d| if rng.random::<bool>() { -d } else { *d }).sum::<f64>().abs()
                        >= observed - tolerance
                })
                .count();
            (extreme + 1) as f64 / (RANDOM_FLIPS + 1) as f64
        };
        let mut rng = Pcg64Mcg::seed_from_u64(5);
        for (shift, pairs) in [(0.0, 40), (0.1, 40), (0.4, 40), (0.05, 17), (0.02, 101)] {
            let differences: Vec<f64> =
                (0..pairs).map(|index| if index % 7 == 0 { -0.0 } else { rng.random::<f64>() - 0.5 + shift }).collect();
            assert_eq!(sign_flip_p_value(&differences).to_bits(), reference(&differences).to_bits());
        }
    }

    /// The probability of improvement counted by sorting is the pairwise sum's bits, with ties,
    /// signed zeros and repeated values.
    #[test]
    fn probability_of_improvement_by_sorting_is_the_pairwise_sum() {
        let pairwise = |a: &[f64], b: &[f64]| {
            let score: f64 = a.iter().flat_map(|x| b.iter().map(move |y| win(*x, *y))).sum();
            score / (a.len() * b.len()) as f64
        };
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        for _ in 0..300 {
            let (n, m) = (rng.random_range(1..40), rng.random_range(1..40));
            let draw = |rng: &mut Pcg64Mcg| match rng.random_range(0..4) {
                0 => 0.0,
                1 => -0.0,
                2 => f64::from(rng.random_range(-3..4)),
                _ => rng.random::<f64>() - 0.5,
            };
            let a: Vec<f64> = (0..n).map(|_| draw(&mut rng)).collect();
            let b: Vec<f64> = (0..m).map(|_| draw(&mut rng)).collect();
            assert_eq!(probability_of_improvement(&a, &b).to_bits(), pairwise(&a, &b).to_bits(), "{a:?} {b:?}");
        }
    }

    #[test]
    fn bootstraps_sharing_their_draws_give_each_measure_its_own_interval_bit_for_bit() {
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        // Columns of several lengths, interleaved, with ties, zeros of both signs and one value.
        // Eleven of one length make a block of eight and a part of one.
        let lengths = [37usize, 5, 37, 1, 5, 200, 37, 0, 23, 23, 23, 23, 23, 23, 23, 23, 23, 23, 23];
        let columns: Vec<Vec<f64>> = lengths
            .iter()
            .enumerate()
            .map(|(index, length)| {
                (0..*length)
                    .map(|seed| match (index + seed) % 5 {
                        0 => -0.0,
                        1 => 0.0,
                        2 => (rng.random_range(0..4) as f64) * 0.25,
                        _ => rng.random::<f64>() * 1e3,
                    })
                    .collect()
            })
            .collect();
        let slices: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        for (values, shared) in columns.iter().zip(bounded_estimates(&slices)) {
            assert_eq!(shared.n, values.len());
            if values.len() < 2 {
                assert_eq!(shared.method, IntervalMethod::None);
                continue;
            }
            let alone = bootstrap_alone(values);
            assert_eq!(shared.ci95.map(f64::to_bits), alone.map(f64::to_bits), "{} values", values.len());
            assert_eq!(shared.method, IntervalMethod::BootstrapPercentile);
        }
    }

    #[test]
    fn a_t_interval_computed_by_hand() {
        // Mean 2, sample sd 1, n 3: half width t(0.975, 2) * 1 / sqrt 3 = 4.303 / 1.732 = 2.484.
        let estimate = estimate(&[1.0, 2.0, 3.0]);
        assert_eq!(estimate.mean, 2.0);
        assert!((estimate.ci95[1] - 2.0 - 2.4842).abs() < 1e-3, "{estimate:?}");
        assert!(super::estimate(&[5.0]).ci95[0].is_nan(), "one value has no interval");
    }

    #[test]
    fn a_bounded_measure_never_gets_an_interval_outside_its_range() {
        // Mostly zeros: a t interval would go below zero, the bootstrap cannot.
        let values = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 0.0];
        assert!(estimate(&values).ci95[0] < 0.0);
        let bounded = estimate_in(&values, Range::Percentage);
        assert!(bounded.ci95[0] >= 0.0 && bounded.ci95[1] <= 100.0, "{bounded:?}");
        assert_eq!(bounded.method, IntervalMethod::BootstrapPercentile);
        assert_eq!(estimate_in(&values, Range::Unbounded).method, IntervalMethod::StudentT);
    }

    #[test]
    fn the_interquartile_mean_and_a_performance_profile_by_hand() {
        // Eight values: a quarter (two) cut from each end leaves 3, 4, 5, 6, mean 4.5.
        assert_eq!(interquartile_mean(&[100.0, 1.0, 3.0, 4.0, 5.0, 6.0, -50.0, 7.0]), 4.5);
        let estimate = interquartile_estimate(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        assert!(estimate.ci95[0] <= 4.5 && 4.5 <= estimate.ci95[1]);
        assert_eq!(performance_profile(&[1.0, 2.0, 3.0, 4.0], &[0.0, 2.0, 4.0]), vec![1.0, 0.5, 0.0]);
    }

    #[test]
    fn a_prediction_interval_by_hand() {
        // Mean 2, sd 1, n 3: 4.303 x 1 x sqrt(4/3) = 4.969.
        let [low, high] = prediction_interval(&[1.0, 2.0, 3.0]).unwrap();
        assert!((high - 2.0 - 4.9686).abs() < 1e-3 && (2.0 - low - 4.9686).abs() < 1e-3);
    }

    #[test]
    fn probabilities_of_improvement_paired_and_unpaired() {
        // Unpaired: pairs (2,1) win, (2,3) lose, (3,1) win, (3,3) tie: 2.5 of 4.
        assert_eq!(probability_of_improvement(&[2.0, 3.0], &[1.0, 3.0]), 2.5 / 4.0);
        // Paired: seed 1 (2 vs 1) win, seed 2 (3 vs 3) tie: 1.5 of 2.
        assert_eq!(paired_probability_of_improvement(&[2.0, 3.0], &[1.0, 3.0]), 0.75);
    }

    #[test]
    fn the_sign_flip_test_is_exact_for_few_pairs() {
        // Four positive differences: of 16 sign patterns, only all-plus and all-minus reach the
        // observed |sum|, so p = 2 / 16.
        assert_eq!(sign_flip_p_value(&[1.0, 2.0, 3.0, 4.0]), 0.125);
        // Differences that cancel: every pattern is at least as extreme as a zero sum.
        assert_eq!(sign_flip_p_value(&[1.0, -1.0]), 1.0);
    }

    #[test]
    fn holm_matches_a_worked_example() {
        // p = 0.01, 0.04, 0.03, 0.005 (m = 4): sorted 0.005, 0.01, 0.03, 0.04 get 4x, 3x, 2x, 1x
        // = 0.02, 0.03, 0.06, 0.04 -> running maximum 0.02, 0.03, 0.06, 0.06.
        let adjusted = holm(&[0.01, 0.04, 0.03, 0.005]);
        let expected = [0.03, 0.06, 0.06, 0.02];
        for (got, want) in adjusted.iter().zip(expected) {
            assert!((got - want).abs() < 1e-12, "{adjusted:?}");
        }
    }

    #[test]
    fn verdicts_know_the_direction_and_the_sample_size() {
        let a = [3.0, 4.0, 5.0, 4.0];
        let b = [1.0, 1.5, 2.0, 1.0];
        assert_eq!(compare(&a, &b, judged(Direction::HigherIsBetter)).verdict, Verdict::ABetter);
        assert_eq!(compare(&a, &b, judged(Direction::LowerIsBetter)).verdict, Verdict::AWorse);
        assert_eq!(compare(&a, &b, judged(Direction::Neither)).verdict, Verdict::AHigher);
        let few = Judgement { direction: Direction::HigherIsBetter, margin: None, min_pairs: 10 };
        assert_eq!(compare(&a, &b, few).verdict, Verdict::TooFewSeeds);
        assert_eq!(compare(&[2.0, 2.0, 2.0], &[2.0, 2.0, 2.0], judged(Direction::Neither)).verdict, Verdict::Constant);
    }

    /// Holm's first step needs the smallest p-value below 0.05 / m; the exact sign-flip test's
    /// smallest at n pairs is 2 / 2^n.
    #[test]
    fn the_seeds_a_family_needs_follow_the_exact_tests_smallest_p() {
        assert_eq!(seeds_holm_needs(1), 6, "2/32 = 0.0625 > 0.05, 2/64 passes");
        assert_eq!(seeds_holm_needs(14), 10, "0.05/14 = 0.0036: 2/512 fails, 2/1024 passes");
        assert_eq!(seeds_holm_needs(34), 11);
        assert_eq!(seeds_holm_needs(5000), 17, "past 16 pairs the random flips' 1/20,001");
    }

    /// The probabilities of improvement say how often A is better, as the verdict beside them
    /// does: on a lower-is-better measure, a lower A is an improvement.
    #[test]
    fn probabilities_of_improvement_follow_the_direction() {
        let (low, high) = ([1.0, 1.5, 2.0, 1.0], [3.0, 4.0, 5.0, 4.0]);
        let lower_is_better = compare(&low, &high, judged(Direction::LowerIsBetter));
        assert_eq!(lower_is_better.verdict, Verdict::ABetter);
        assert_eq!((lower_is_better.p_improvement_paired, lower_is_better.p_improvement_unpaired), (1.0, 1.0));
        let higher_is_better = compare(&low, &high, judged(Direction::HigherIsBetter));
        assert_eq!(higher_is_better.verdict, Verdict::AWorse);
        assert_eq!((higher_is_better.p_improvement_paired, higher_is_better.p_improvement_unpaired), (0.0, 0.0));
        // Without a better direction they are of A higher, as the verdict (`A lower`) is worded.
        let neither = compare(&low, &high, judged(Direction::Neither));
        assert_eq!((neither.verdict, neither.p_improvement_paired), (Verdict::ALower, 0.0));
    }

    #[test]
    fn equivalence_needs_the_whole_90_percent_interval_inside_the_margin() {
        // Differences of +-0.1 around 10: inside a margin of 1 (a tenth of 10), equivalent.
        let b = [10.0, 10.0, 10.0, 10.0, 10.0, 10.0];
        let a = [10.1, 9.9, 10.1, 9.9, 10.0, 10.0];
        assert_eq!(compare(&a, &b, judged(Direction::HigherIsBetter)).verdict, Verdict::Equivalent);
        // The same centre with differences of +-5: the interval reaches past 1, inconclusive.
        let wide = [15.0, 5.0, 15.0, 5.0, 10.0, 10.0];
        assert_eq!(compare(&wide, &b, judged(Direction::HigherIsBetter)).verdict, Verdict::Inconclusive);
        let tight = Judgement { direction: Direction::HigherIsBetter, margin: Some(0.01), min_pairs: 3 };
        assert_eq!(compare(&a, &b, tight).verdict, Verdict::Inconclusive, "a margin stated for the claim wins");
    }

    #[test]
    fn holm_can_withdraw_a_firm_verdict() {
        let a = [3.0, 4.0, 5.0];
        let b = [1.0, 1.5, 2.0];
        let mut first = compare(&a, &b, judged(Direction::HigherIsBetter));
        let mut second = compare(&a, &b, judged(Direction::HigherIsBetter));
        assert_eq!(first.verdict, Verdict::ABetter);
        // Three pairs: the exact p-value is 2 / 8 = 0.25, above 5% whatever the correction.
        Paired::correct_family(&mut [&mut first, &mut second]);
        assert_eq!(first.verdict, Verdict::Inconclusive);
        assert_eq!(first.p_value_holm, Some(0.5));
    }
}
