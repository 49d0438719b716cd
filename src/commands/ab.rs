//! `subsume ab A.arch B.arch --world W`: an A/B comparison of two architectures with paired
//! seeds, intervals, the probability that A beats B, and a verdict per measure.

use crate::inputs::{architecture_of_file, read_text, setup_error};
use crate::output::write_file;
use crate::pictures::encode_for_path;
use crate::study::execute::{run_jobs, Execution};
use crate::study::file::{measure_names, Comparison, Expectation, Experiment, Study};
use crate::study::plots::learning_curves;
use crate::study::stats::Estimate;
use crate::study::summary::summarise;
use crate::study::write::format_estimate;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText};
use subsume_runtime::run::report::curve_spacing;

#[derive(clap::Args)]
pub struct AbArguments {
    /// Arm A: an architecture file.
    pub a: PathBuf,
    /// Arm B: an architecture file.
    pub b: PathBuf,
    /// The world both arms run in.
    #[arg(long)]
    pub world: PathBuf,
    /// Paired seeds: seed i gives both arms the same starts.
    #[arg(long, default_value_t = 30)]
    pub seeds: usize,
    #[arg(long, default_value_t = 10)]
    pub trials: u32,
    #[arg(long, default_value_t = 1000)]
    pub steps: u32,
    /// Overrides for arm A (`learner.beta=0.3`, ...).
    #[arg(long = "set-a", value_name = "KEY=VALUE")]
    pub set_a: Vec<String>,
    /// Overrides for arm B.
    #[arg(long = "set-b", value_name = "KEY=VALUE")]
    pub set_b: Vec<String>,
    /// Write the comparison as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Draw both arms' learning curves (`.svg` or `.png`).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Worker threads; results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    #[arg(long)]
    pub quiet: bool,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
}

#[derive(serde::Serialize)]
struct Arm {
    mean: f64,
    ci95: [f64; 2],
}

impl From<&Estimate> for Arm {
    fn from(estimate: &Estimate) -> Arm {
        Arm { mean: estimate.mean, ci95: estimate.ci95 }
    }
}

#[derive(serde::Serialize)]
struct MeasureComparison {
    a: Arm,
    b: Arm,
    diff: Arm,
    p_a_beats_b: f64,
    verdict: crate::study::stats::Verdict,
}

pub fn run(arguments: &AbArguments) -> Result<ExitCode, String> {
    if arguments.seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    for path in [&arguments.json, &arguments.plot].into_iter().flatten() {
        if path.exists() && !arguments.force {
            return Err(format!("{} already exists; pass --force to overwrite it", path.display()));
        }
    }
    let world_text = read_text(&arguments.world)?;
    let world_origin = arguments.world.display().to_string();
    let arm = |id: &str, architecture: &PathBuf, overrides: &[String]| -> Result<Experiment, String> {
        let (plan, profile) = architecture_of_file(architecture)?;
        let setup = subsume_runtime::run::Experiment::new(ExperimentSetup {
            plan,
            profile,
            world: NamedText { origin: &world_origin, text: &world_text },
            overrides,
            tables: None,
            trials: arguments.trials,
            steps: arguments.steps,
        })
        .map_err(|problems| format!("arm {id}: {}", setup_error(&problems)))?;
        Ok(Experiment {
            id: id.into(),
            label: format!("{id}: {}", architecture.display()),
            setup,
            load_tables_from: None,
        })
    };
    let experiments = vec![arm("A", &arguments.a, &arguments.set_a)?, arm("B", &arguments.b, &arguments.set_b)?];
    // Compare every measure both arms have: the robot's, and those of behaviors of one name.
    let in_b = measure_names(&experiments[1]);
    let comparisons = measure_names(&experiments[0])
        .into_iter()
        .filter(|name| in_b.contains(name))
        .map(|measure| Comparison {
            claim: measure.clone(),
            source: "ab".into(),
            measure,
            relative_to: None,
            a: "A".into(),
            b: "B".into(),
            expect: Expectation::AAhead,
        })
        .collect();
    let study = Study {
        name: "ab".into(),
        reading: crate::study::readings::Reading::as_written(),
        worlds_swapped: Vec::new(),
        title: "A/B comparison".into(),
        description: String::new(),
        fingerprint: String::new(),
        experiments,
        figures: Vec::new(),
        comparisons,
        curves: Vec::new(),
        bars: Vec::new(),
        trajectories: Vec::new(),
    };
    let jobs: Vec<(usize, u64)> = (1..=arguments.seeds as u64).map(|seed| (0, seed)).collect();
    let execution = Execution { jobs: arguments.jobs, quiet: arguments.quiet, journal: None };
    let runs = run_jobs(std::slice::from_ref(&study), &jobs, &execution, &AtomicBool::new(false))?;
    let summary = summarise(&study, arguments.seeds, &runs)?;
    println!(
        "A = {}\nB = {}\non {}, {} paired seeds of {} trials x {} moves\n",
        arguments.a.display(),
        arguments.b.display(),
        arguments.world.display(),
        arguments.seeds,
        arguments.trials,
        arguments.steps
    );
    println!(
        "{:<38} {:>26} {:>26} {:>26} {:>8}  verdict",
        "measure", "A mean [95% CI]", "B mean [95% CI]", "A - B [95% CI]", "P(A>B)"
    );
    let mut measures = BTreeMap::new();
    for comparison in &summary.comparisons {
        if comparison.diff.n == 0 {
            continue;
        }
        println!(
            "{:<38} {:>26} {:>26} {:>26} {:>8.2}  {}",
            comparison.comparison.measure,
            format_estimate(&comparison.a_estimate),
            format_estimate(&comparison.b_estimate),
            format_estimate(&comparison.diff),
            comparison.p_a_beats_b,
            comparison.verdict.describe()
        );
        let key = comparison
            .comparison
            .measure
            .strip_prefix("measures.")
            .unwrap_or(&comparison.comparison.measure)
            .to_string();
        measures.insert(
            key,
            MeasureComparison {
                a: (&comparison.a_estimate).into(),
                b: (&comparison.b_estimate).into(),
                diff: (&comparison.diff).into(),
                p_a_beats_b: comparison.p_a_beats_b,
                verdict: comparison.verdict,
            },
        );
    }
    let curves = |id: &str| summary.experiments.get(id).map(|experiment| experiment.curves.clone()).unwrap_or_default();
    if let Some(path) = &arguments.json {
        let document = serde_json::json!({
            "format": "subsume-ab",
            "version": 1,
            "a": arguments.a.display().to_string(),
            "b": arguments.b.display().to_string(),
            "world": arguments.world.display().to_string(),
            "seeds": arguments.seeds,
            "trials": arguments.trials,
            "steps": arguments.steps,
            "measures": measures,
            "learning_curves": { "a": curves("A"), "b": curves("B") },
        });
        let text = serde_json::to_string_pretty(&document).map_err(|error| error.to_string())? + "\n";
        write_file(path, text.as_bytes(), arguments.force)?;
    }
    if let Some(path) = &arguments.plot {
        let mut series = Vec::new();
        for arm in ["A", "B"] {
            for (behavior, curve) in curves(arm) {
                series.push((format!("{arm}: {behavior}"), curve));
            }
        }
        let every = curve_spacing(arguments.trials, arguments.steps) as f64;
        let svg = learning_curves("Learning curves, A against B", "average reward so far", &series, every);
        write_file(path, &encode_for_path(&svg, path)?, arguments.force)?;
    }
    Ok(ExitCode::SUCCESS)
}
