//! Calibration of the verdicts, measured on runs of a real architecture: A/A comparisons of
//! disjoint blocks of seeds (two arms of one architecture, each seed its own run, so their
//! difference is noise only) must be declared better or worse at about the nominal 5%, and the
//! 95% interval of A - B must cover a planted effect about 95% of the time.
//!
//! chosen: the stated band is 5% +- 2.5 points for the false-positive rate and 95% +- 2.5
//! points for coverage. The tests are not independent (some 30 measures of the same runs move
//! together), so the band is wider than a binomial one over as many tests would be; a rate
//! outside it (the percentile bootstrap's 10% at 10 seeds, say) is a calibration a reviewer
//! would not accept.

use crate::study::stats::{compare, Judgement, Verdict};
use std::collections::BTreeMap;
use std::path::Path;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, RunOptions};
use subsume_runtime::run::measure_info::{measure_info, Direction};
use subsume_runtime::run::Experiment;

/// The flat measures of `seeds` runs of obelix3 on the original room, 1 trial of 100 moves.
fn measures_by_seed(seeds: u64) -> Vec<BTreeMap<String, f64>> {
    let (_, architecture) = crate::embedded::read_named("architectures", "arch", Path::new("obelix3")).unwrap();
    let (_, world) = crate::embedded::read_named("worlds", "toml", Path::new("original")).unwrap();
    let compiled = subsume_dsl::compile_bytes(
        "obelix3.arch",
        architecture.as_bytes(),
        &subsume_dsl::robot::ProfileLibrary::default(),
    )
    .1;
    let experiment = Experiment::new(ExperimentSetup {
        plan: compiled.plan.unwrap(),
        profile: compiled.profile.unwrap(),
        world: NamedText { origin: "original.toml", text: &world },
        overrides: &[],
        tables: None,
        trials: 1,
        steps: 100,
    })
    .unwrap();
    (1..=seeds).map(|seed| experiment.run(seed, RunOptions::default()).report.flat_measures()).collect()
}

/// What the comparisons of disjoint blocks of `n` + `n` seeds found.
struct Calibration {
    /// Comparisons judged (both arms of a measure not constant).
    judged: usize,
    /// Of them, declared better, worse, higher or lower.
    firm: usize,
    /// Of them, whose 95% interval of A - B held a planted effect added to A.
    covered: usize,
}

fn calibration(runs: &[BTreeMap<String, f64>], n: usize) -> Calibration {
    use rand::{Rng, SeedableRng};
    let mut effects = rand_pcg::Pcg64Mcg::seed_from_u64(17);
    let mut result = Calibration { judged: 0, firm: 0, covered: 0 };
    let names: Vec<&String> = runs[0].keys().collect();
    for block in runs.chunks_exact(2 * n) {
        let (first, second) = block.split_at(n);
        for name in &names {
            let column = |runs: &[BTreeMap<String, f64>]| -> Option<Vec<f64>> {
                runs.iter().map(|measures| measures.get(*name).copied()).collect()
            };
            let (Some(a), Some(b)) = (column(first), column(second)) else { continue };
            let direction = measure_info(name).map_or(Direction::Neither, |(info, _)| info.direction);
            let judgement = Judgement { direction, margin: Some(0.0), min_pairs: n };
            let paired = compare(&a, &b, judgement);
            if paired.verdict == Verdict::Constant {
                continue;
            }
            result.judged += 1;
            if matches!(paired.verdict, Verdict::ABetter | Verdict::AWorse | Verdict::AHigher | Verdict::ALower) {
                result.firm += 1;
            }
            // A planted effect of one standard deviation of the measure's values in this block on
            // average, drawn afresh for every seed (exponential, so skewed: a shift by a constant
            // would only restate the A/A rate), whose mean is the effect.
            let all: Vec<f64> = a.iter().chain(&b).copied().collect();
            let mean = all.iter().sum::<f64>() / all.len() as f64;
            let effect = (all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (all.len() - 1) as f64).sqrt();
            let shifted: Vec<f64> = a.iter().map(|x| x + effect * -(1.0 - effects.random::<f64>()).ln()).collect();
            let [low, high] = compare(&shifted, &b, judgement).difference.ci95;
            if low <= effect && effect <= high {
                result.covered += 1;
            }
        }
    }
    result
}

/// At 10 seeds an arm, A/A comparisons are declared different at 5% +- 2.5 points, and the
/// interval covers a planted effect at 95% +- 2.5 points (the percentile bootstrap's rates
/// were 10.0-10.3% and 86.8%).
#[test]
fn verdicts_hold_their_level_and_intervals_cover_at_ten_seeds() {
    let runs = measures_by_seed(1200);
    let found = calibration(&runs, 10);
    let false_positives = found.firm as f64 / found.judged as f64;
    let coverage = found.covered as f64 / found.judged as f64;
    assert!(found.judged >= 1500, "only {} comparisons judged", found.judged);
    assert!((0.025..=0.075).contains(&false_positives), "A/A declared different: {false_positives:.4}");
    assert!((0.925..=0.975).contains(&coverage), "coverage of a planted effect: {coverage:.4}");
}

/// The figures the README states, at 10, 20 and 30 seeds an arm: `cargo test -p subsume --lib
/// calibration_figures -- --ignored --nocapture`.
#[test]
#[ignore = "prints the README's calibration figures; run it by name"]
fn calibration_figures() {
    let runs = measures_by_seed(6000);
    for n in [10, 20, 30] {
        let found = calibration(&runs, n);
        println!(
            "{n} seeds an arm: {} comparisons over {} blocks; A/A declared different {:.2}%, planted effect covered {:.2}%",
            found.judged,
            runs.len() / (2 * n),
            100.0 * found.firm as f64 / found.judged as f64,
            100.0 * found.covered as f64 / found.judged as f64
        );
    }
}
