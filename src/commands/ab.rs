//! `subsume ab A.arch B.arch [C.arch ...] --world W [--world W2 ...]`: paired comparisons of
//! architectures. Every (architecture, world, seed) runs once; every pair of architectures is
//! compared on every world, on every measure both report, with direction-aware verdicts, the
//! per-seed values and the provenance needed to recompute anything (the JSON and CSV schema
//! is in docs/ab.md).

use crate::html::replay::{replay_section, ReplayArm};
use crate::html::report::{report_page, ReportReplay, StudySection};
use crate::inputs::{architecture_of_file, is_bare_name, read_text, setup_error, world_text};
use crate::markdown;
use crate::output::{check_destinations, print_stdout, write_file};
use crate::pictures::encode_for_path;
use crate::study::collect::CollectedRuns;
use crate::study::execute::{run_jobs, Execution};
use crate::study::file::{fingerprint, measure_names, Comparison, Expectation, Experiment, Study};
use crate::study::plots::{learning_curves, CurveSeries, LineStyle};
use crate::study::readings::Reading;
use crate::study::stats::{
    interquartile_estimate, performance_profile, Estimate, Paired, Verdict, DEFAULT_MIN_PAIRS, DEFAULT_RELATIVE_MARGIN,
    LEAST_MIN_PAIRS,
};
use crate::study::summary::{summarise_all, ComparisonResult, StudySummary};
use crate::study::write::{csv_field, format_estimate};
use serde::Serialize;
use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, RunOptions};
use subsume_runtime::run::measure_info::{measure_info, measure_label, Direction};
use subsume_runtime::run::report::curve_spacing;

#[derive(clap::Args)]
pub struct AbArguments {
    /// Two or more architecture files; every pair is compared (the first is A against the rest).
    #[arg(required = true, num_args = 2..)]
    pub architectures: Vec<PathBuf>,
    /// A world every architecture runs in; give it again for more worlds.
    #[arg(long = "world", required = true)]
    pub worlds: Vec<PathBuf>,
    /// Paired seeds: seed i gives every architecture the same starts.
    #[arg(long, default_value_t = 30, value_parser = crate::commands::limits::seeds)]
    pub seeds: usize,
    /// The protocol: `m97-original` (20 x 100 moves), `m97-large` (10 x 1000) or `mc91`
    /// (1 x 2000). Default: m97-original on a world named `original`, m97-large elsewhere.
    #[arg(long)]
    pub protocol: Option<String>,
    /// Trials per run, in place of the protocol's.
    #[arg(long, value_parser = crate::commands::limits::trials)]
    pub trials: Option<u32>,
    /// Moves per trial, in place of the protocol's.
    #[arg(long, value_parser = crate::commands::limits::steps)]
    pub steps: Option<u32>,
    /// Overrides for every architecture (`learner.beta=0.3`, `world.contact.model=carried`, ...).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Overrides for arm A only (two architectures only).
    #[arg(long = "set-a", value_name = "KEY=VALUE")]
    pub set_a: Vec<String>,
    /// Overrides for arm B only (two architectures only).
    #[arg(long = "set-b", value_name = "KEY=VALUE")]
    pub set_b: Vec<String>,
    /// The least paired seeds for a verdict; fewer give "too few seeds".
    #[arg(long, default_value_t = DEFAULT_MIN_PAIRS)]
    pub min_seeds: usize,
    /// Report verdicts without a correction for multiplicity. By default each world's
    /// comparisons are one family under Holm's step-down correction of their sign-flip tests.
    #[arg(long)]
    pub no_correction: bool,
    /// Holm's correction, which is the default now (kept so that older command lines run).
    #[arg(long, hide = true, conflicts_with = "no_correction")]
    pub holm: bool,
    /// Also give each arm's interquartile mean with a bootstrap interval (rliable's IQM).
    #[arg(long)]
    pub iqm: bool,
    /// Write each arm's performance profile per measure as CSV (world, arm, measure,
    /// threshold, share of seeds above it; 21 thresholds across the values seen).
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// Write every comparison, with per-seed values and provenance, as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write every per-seed value as CSV (world, a, b, measure, seed, a_value, b_value).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw the learning curves of the behaviors every arm has, on the first world: colour by
    /// behavior, A solid and B dashed (`.svg`, `.png` or `.pdf`).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write the report as one self-contained HTML page: every comparison with the paired runs
    /// behind it, and the arms replayed side by side on the `--replay-seeds`.
    #[arg(long)]
    pub html: Option<PathBuf>,
    /// The seeds the HTML page replays, every arm side by side on each world: `1`, `1,2`, `none`.
    #[arg(long, default_value = "1", value_parser = crate::commands::studies::parse_seed_list)]
    pub replay_seeds: crate::commands::studies::SeedList,
    /// Worker threads; results do not depend on it.
    #[arg(long, value_parser = crate::commands::limits::jobs)]
    pub jobs: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
}

/// A named protocol: trials of moves, as the studies run them.
struct NamedProtocol {
    name: String,
    trials: u32,
    steps: u32,
}

const PROTOCOLS: &[(&str, u32, u32)] = &[("m97-original", 20, 100), ("m97-large", 10, 1000), ("mc91", 1, 2000)];

fn protocol_for(arguments: &AbArguments, world_name: &str) -> Result<NamedProtocol, String> {
    let base = match &arguments.protocol {
        Some(name) => PROTOCOLS.iter().find(|(known, _, _)| known == name).copied().ok_or_else(|| {
            let names: Vec<&str> = PROTOCOLS.iter().map(|(name, _, _)| *name).collect();
            let hint = subsume_dsl::suggest::did_you_mean(name, names.iter().copied())
                .map_or(String::new(), |hint| format!("; {hint}"));
            format!("--protocol: no protocol `{name}`{hint} (protocols: {})", names.join(", "))
        })?,
        None if world_name.starts_with("original") => PROTOCOLS[0],
        None => PROTOCOLS[1],
    };
    let (trials, steps) = (arguments.trials.unwrap_or(base.1), arguments.steps.unwrap_or(base.2));
    let name = if (trials, steps) == (base.1, base.2) { base.0.to_string() } else { "custom".to_string() };
    Ok(NamedProtocol { name, trials, steps })
}

/// One arm as the JSON names it.
#[derive(Serialize)]
struct ArmRecord {
    id: String,
    architecture: String,
    overrides: Vec<String>,
    /// FNV-1a of the file's bytes and of the robot profile's canonical JSON.
    architecture_fingerprint: String,
    profile_fingerprint: String,
}

#[derive(Serialize)]
struct WorldRecord {
    path: String,
    name: String,
    fingerprint: String,
    protocol: String,
    trials: u32,
    steps: u32,
}

#[derive(Serialize)]
struct ComparisonRecord<'a> {
    world: &'a str,
    a: &'a str,
    b: &'a str,
    measure: &'a str,
    label: String,
    unit: &'static str,
    direction: Direction,
    a_estimate: Estimate,
    b_estimate: Estimate,
    #[serde(skip_serializing_if = "Option::is_none")]
    a_iqm: Option<Estimate>,
    #[serde(skip_serializing_if = "Option::is_none")]
    b_iqm: Option<Estimate>,
    #[serde(flatten)]
    paired: &'a Paired,
    /// Of the seeds run, how many have no value in A and in B.
    missing: [usize; 2],
    seeds: &'a [u64],
    a_values: &'a [f64],
    b_values: &'a [f64],
}

fn arm_id(index: usize) -> String {
    // A, B, ..., Z, then A27 and on: ids stay short and sort as the arguments did.
    if index < 26 {
        char::from(b'A' + index as u8).to_string()
    } else {
        format!("A{}", index + 1)
    }
}

pub fn run(arguments: &AbArguments) -> Result<ExitCode, String> {
    if arguments.seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    arguments.replay_seeds.check_within(arguments.seeds, "--replay-seeds")?;
    if arguments.min_seeds < LEAST_MIN_PAIRS {
        return Err(format!(
            "--min-seeds must be at least {LEAST_MIN_PAIRS}: an exact sign-flip test of fewer pairs can never reach \
             p < 0.05, so its verdicts would not be supported"
        ));
    }
    if arguments.architectures.len() != 2 && !(arguments.set_a.is_empty() && arguments.set_b.is_empty()) {
        return Err("--set-a and --set-b need exactly two architectures; use --set for all of them".into());
    }
    let outputs: Vec<(&str, &std::path::Path)> = [
        ("--json", &arguments.json),
        ("--csv", &arguments.csv),
        ("--plot", &arguments.plot),
        ("--html", &arguments.html),
        ("--profile", &arguments.profile),
    ]
    .into_iter()
    .filter_map(|(flag, path)| path.as_deref().map(|path| (flag, path)))
    .collect();
    check_destinations(&outputs, arguments.force)?;
    let mut arms = Vec::new();
    let mut compiled = Vec::new();
    for (index, path) in arguments.architectures.iter().enumerate() {
        let bytes = if is_bare_name(path) {
            crate::embedded::read_named("architectures", "arch", path)?.1
        } else {
            read_text(path)?
        };
        let (plan, profile) = architecture_of_file(path)?;
        let mut overrides = arguments.set.clone();
        overrides.extend(match index {
            0 => arguments.set_a.clone(),
            1 => arguments.set_b.clone(),
            _ => Vec::new(),
        });
        arms.push(ArmRecord {
            id: arm_id(index),
            architecture: path.display().to_string(),
            architecture_fingerprint: fingerprint(&bytes),
            profile_fingerprint: fingerprint(&serde_json::to_string(&profile).map_err(|error| error.to_string())?),
            overrides,
        });
        compiled.push((plan, profile));
    }
    if arguments.plot.is_some() {
        let names = |plan: &subsume_dsl::plan::Plan| {
            plan.behaviors.iter().map(|behavior| behavior.name.clone()).collect::<Vec<_>>()
        };
        let first = compiled.first().map(|(plan, _)| names(plan)).unwrap_or_default();
        if !first.iter().any(|behavior| compiled.iter().all(|(plan, _)| names(plan).contains(behavior))) {
            return Err(
                "--plot: the architectures share no behavior, and one behavior's reward says nothing about another's; \
                 compare their measures instead (the table, or --html)"
                    .into(),
            );
        }
    }
    let mut studies = Vec::new();
    let mut worlds = Vec::new();
    for path in &arguments.worlds {
        let (origin, text) = world_text(path)?;
        let mut experiments = Vec::new();
        let mut protocol = None;
        for (arm, (plan, profile)) in arms.iter().zip(&compiled) {
            let world_name = world_name_of(&text);
            let named = protocol_for(arguments, &world_name)?;
            let setup = subsume_runtime::run::Experiment::new(ExperimentSetup {
                plan: plan.clone(),
                profile: profile.clone(),
                world: NamedText { origin: &origin, text: &text },
                overrides: &arm.overrides,
                tables: None,
                trials: named.trials,
                steps: named.steps,
            })
            .map_err(|problems| format!("{} on {origin}: {}", arm.architecture, setup_error(&problems)))?;
            experiments.push(Experiment {
                id: arm.id.clone(),
                label: format!("{}: {}", arm.id, arm.architecture),
                setup,
                load_tables_from: None,
            });
            protocol = Some(named);
        }
        let protocol = protocol.ok_or("no architecture given")?;
        worlds.push(WorldRecord {
            path: origin.clone(),
            name: experiments[0].setup.world().name.clone(),
            fingerprint: fingerprint(&text),
            protocol: protocol.name,
            trials: protocol.trials,
            steps: protocol.steps,
        });
        // Every pair, on every measure both arms report.
        let mut comparisons = Vec::new();
        for first in 0..experiments.len() {
            for second in first + 1..experiments.len() {
                let in_second = measure_names(&experiments[second]);
                for measure in measure_names(&experiments[first]).into_iter().filter(|name| in_second.contains(name)) {
                    comparisons.push(Comparison {
                        claim: measure.clone(),
                        source: "ab".into(),
                        measure,
                        relative_to: None,
                        relative: Default::default(),
                        b_measure: None,
                        a: experiments[first].id.clone(),
                        b: experiments[second].id.clone(),
                        // ab states no claim; the verdict is the finding.
                        expect: Expectation::Equivalent,
                        margin: None,
                        unreproducible: None,
                    });
                }
            }
        }
        studies.push(Study {
            name: format!("ab-{}", worlds.len()),
            reading: Reading::as_written(),
            worlds_swapped: Vec::new(),
            title: format!("A/B comparison on {origin}"),
            description: String::new(),
            fingerprint: String::new(),
            experiments,
            figures: Vec::new(),
            comparisons,
            curves: Vec::new(),
            bars: Vec::new(),
            trajectories: Vec::new(),
            min_seeds: arguments.min_seeds,
            notes: Vec::new(),
        });
    }
    let jobs: Vec<(usize, u64)> =
        (0..studies.len()).flat_map(|study| (1..=arguments.seeds as u64).map(move |seed| (study, seed))).collect();
    let execution = Execution { jobs: arguments.jobs, quiet: arguments.quiet, journal: None };
    // No output directory: measures beyond a block wait in the system's temporary directory.
    let mut runs = CollectedRuns::new(&studies, &std::env::temp_dir());
    run_jobs(&studies, &jobs, &execution, &AtomicBool::new(false), &mut runs)?;
    let summaries = summarise_all(&studies, arguments.seeds, &runs, !arguments.no_correction, arguments.jobs)?;
    let mut shown = String::new();
    for arm in &arms {
        let _ = writeln!(shown, "{} = {}{}", arm.id, arm.architecture, overrides_note(&arm.overrides));
    }
    for (world, summary) in worlds.iter().zip(&summaries) {
        print_world(&mut shown, world, summary, arguments);
    }
    if let Some(path) = &arguments.json {
        let comparisons: Vec<ComparisonRecord> = worlds
            .iter()
            .zip(&summaries)
            .flat_map(|(world, summary)| {
                summary.comparisons.iter().map(move |result| record(&world.path, result, arguments.iqm))
            })
            .collect();
        let document = serde_json::json!({
            "format": "subsume-ab",
            "version": 2,
            "tool_version": env!("CARGO_PKG_VERSION"),
            "seeds": (1..=arguments.seeds as u64).collect::<Vec<_>>(),
            "min_seeds": arguments.min_seeds,
            "holm": !arguments.no_correction,
            "default_relative_margin": DEFAULT_RELATIVE_MARGIN,
            "arms": arms,
            "worlds": worlds,
            "comparisons": comparisons,
        });
        let text = serde_json::to_string_pretty(&document).map_err(|error| error.to_string())? + "\n";
        write_file(path, text.as_bytes(), arguments.force)?;
    }
    if let Some(path) = &arguments.csv {
        let mut text = String::from("world,a,b,measure,seed,a_value,b_value\n");
        for (world, summary) in worlds.iter().zip(&summaries) {
            for result in &summary.comparisons {
                for ((seed, a), b) in result.seeds.iter().zip(&result.a_values).zip(&result.b_values) {
                    text.push_str(&format!(
                        "{},{},{},{},{seed},{a},{b}\n",
                        csv_field(&world.path),
                        result.comparison.a,
                        result.comparison.b,
                        result.comparison.measure
                    ));
                }
            }
        }
        write_file(path, text.as_bytes(), arguments.force)?;
    }
    if let Some(path) = &arguments.profile {
        let mut text = String::from("world,arm,measure,threshold,share_above\n");
        for (world, summary) in worlds.iter().zip(&summaries) {
            // Each arm once per measure: from its first comparison on that measure.
            let mut done: Vec<(String, String)> = Vec::new();
            for result in &summary.comparisons {
                let (low, high) = result
                    .a_values
                    .iter()
                    .chain(&result.b_values)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), value| (low.min(*value), high.max(*value)));
                let thresholds: Vec<f64> = (0..=20).map(|step| low + (high - low) * f64::from(step) / 20.0).collect();
                for (arm, values) in
                    [(&result.comparison.a, &result.a_values), (&result.comparison.b, &result.b_values)]
                {
                    let key = (arm.clone(), result.comparison.measure.clone());
                    if done.contains(&key) || values.is_empty() {
                        continue;
                    }
                    for (threshold, share) in thresholds.iter().zip(performance_profile(values, &thresholds)) {
                        text.push_str(&format!(
                            "{},{arm},{},{threshold},{share}\n",
                            csv_field(&world.path),
                            result.comparison.measure
                        ));
                    }
                    done.push(key);
                }
            }
        }
        write_file(path, text.as_bytes(), arguments.force)?;
    }
    if let (Some(path), Some(summary), Some(world)) = (&arguments.plot, summaries.first(), worlds.first()) {
        // Only the behaviors every arm has are comparable: a behavior's reward is its own.
        // Colour is the behavior, the line style the arm (A solid, B dashed, then dotted).
        let styles = ["", "7 4", "2 3", "8 3 2 3"];
        let mut series = Vec::new();
        for (behavior_index, behavior) in shared_behaviors(&arms, summary).iter().enumerate() {
            for (arm_index, arm) in arms.iter().enumerate() {
                if let Some(curve) =
                    summary.experiments.get(&arm.id).and_then(|experiment| experiment.curves.get(behavior))
                {
                    series.push(CurveSeries {
                        label: format!(
                            "{} ({}): {behavior}",
                            arm.id,
                            ["A", "B", "C", "D"].get(arm_index).unwrap_or(&"")
                        ),
                        points: curve.clone(),
                        style: LineStyle {
                            colour: crate::pictures::palette::colour(behavior_index),
                            dash: styles[arm_index % styles.len()],
                        },
                    });
                }
            }
        }
        let every = curve_spacing(world.trials, world.steps) as f64;
        let names: Vec<&str> = arms.iter().map(|arm| arm.id.as_str()).collect();
        let title = format!("{} on {}: reward so far of the behaviors they share", names.join(" vs "), world.name);
        let svg = learning_curves(&title, "reward so far (per move)", &series, every);
        write_file(path, &encode_for_path(&svg, path)?, arguments.force)?;
    }
    if let Some(path) = &arguments.html {
        write_file(path, html_report(&arms, &worlds, &studies, &summaries, arguments)?.as_bytes(), arguments.force)?;
    }
    // Printed after every file is written, so that a closed pipe loses nothing.
    print_stdout(&shown)?;
    Ok(ExitCode::SUCCESS)
}

/// The behaviors (by name) whose learning curves every arm has, in the first arm's order.
fn shared_behaviors(arms: &[ArmRecord], summary: &StudySummary) -> Vec<String> {
    let curves_of = |arm: &ArmRecord| {
        summary
            .experiments
            .get(&arm.id)
            .map(|experiment| experiment.curves.keys().cloned().collect::<Vec<_>>())
            .unwrap_or_default()
    };
    let Some(first) = arms.first() else { return Vec::new() };
    curves_of(first).into_iter().filter(|behavior| arms.iter().all(|arm| curves_of(arm).contains(behavior))).collect()
}

fn overrides_note(overrides: &[String]) -> String {
    if overrides.is_empty() {
        String::new()
    } else {
        format!(" with --set {}", overrides.join(" --set "))
    }
}

fn record<'a>(world: &'a str, result: &'a ComparisonResult, iqm: bool) -> ComparisonRecord<'a> {
    let info = measure_info(&result.comparison.measure).map(|(info, _)| info);
    ComparisonRecord {
        world,
        a: &result.comparison.a,
        b: &result.comparison.b,
        measure: &result.comparison.measure,
        label: measure_label(&result.comparison.measure),
        unit: info.map_or("", |info| info.unit),
        direction: info.map_or(Direction::Neither, |info| info.direction),
        a_estimate: result.a_estimate,
        b_estimate: result.b_estimate,
        a_iqm: iqm.then(|| interquartile_estimate(&result.a_values)),
        b_iqm: iqm.then(|| interquartile_estimate(&result.b_values)),
        paired: &result.paired,
        missing: result.missing,
        seeds: &result.seeds,
        a_values: &result.a_values,
        b_values: &result.b_values,
    }
}

/// The page of `--html`: per world, the comparisons as a table whose rows link to the paired
/// runs behind them, and every arm replayed side by side on each replay seed.
fn html_report(
    arms: &[ArmRecord],
    worlds: &[WorldRecord],
    studies: &[Study],
    summaries: &[StudySummary],
    arguments: &AbArguments,
) -> Result<String, String> {
    let mut preamble = String::from("# subsume A/B comparison\n\n");
    for arm in arms {
        let _ = writeln!(
            preamble,
            "- {} = {}{}",
            markdown::text(&arm.id),
            markdown::code(&arm.architecture),
            markdown::text(&overrides_note(&arm.overrides))
        );
    }
    let mut sections = Vec::new();
    for ((world, study), summary) in worlds.iter().zip(studies).zip(summaries) {
        let mut markdown = format!(
            "## {}\n\nOn {} ({}): protocol {}, {} trials x {} moves, {} paired seeds.\n\n\
             | measure | better | A mean [95% CI] | B mean [95% CI] | A - B [95% CI] | P pair | P all | verdict | runs |\n\
             |---|---|---|---|---|---|---|---|---|\n",
            markdown::text(&summary.name),
            markdown::code(&world.path),
            markdown::text(&world.name),
            world.protocol,
            world.trials,
            world.steps,
            arguments.seeds
        );
        for (index, result) in summary.comparisons.iter().enumerate() {
            let cells = comparison_cells(result, arguments.iqm);
            let better = match cells.direction {
                "^" => "higher",
                "v" => "lower",
                _ => "neither",
            };
            let _ = writeln!(
                markdown,
                "| {} ({} vs {}) | {better} | {} | {} | {} | {:.2} | {:.2} | {} | [{} seeds](report.html#{}) |",
                markdown::text(&cells.measure),
                markdown::text(&result.comparison.a),
                markdown::text(&result.comparison.b),
                cells.a,
                cells.b,
                cells.difference,
                result.paired.p_improvement_paired,
                result.paired.p_improvement_unpaired,
                cells.verdict,
                result.seeds.len(),
                crate::study::write::comparison_anchor(&summary.name, index)
            );
        }
        let mut replays = Vec::new();
        for seed in &arguments.replay_seeds.0 {
            let traces: Vec<(String, subsume_runtime::run::trace::Trace)> = study
                .experiments
                .iter()
                .map(|experiment| {
                    let output = experiment.setup.run(*seed, RunOptions { record_trace: true, reload_tables: None });
                    output
                        .trace
                        .map(|trace| (experiment.label.clone(), trace))
                        .ok_or("internal error: no trace recorded")
                })
                .collect::<Result<_, _>>()?;
            let replay_arms: Vec<ReplayArm> = traces
                .iter()
                .map(|(label, trace)| ReplayArm { title: format!("{label}, seed {seed}"), trace })
                .collect();
            replays.push(ReportReplay {
                experiments: study.experiments.iter().map(|experiment| experiment.id.clone()).collect(),
                seed: *seed,
                html: replay_section(&format!("{}-{seed}", summary.name), &replay_arms)?,
            });
        }
        sections.push(StudySection { summary, markdown, figures: Vec::new(), replays });
    }
    let every_seed_in = if arguments.json.is_some() {
        "every seed is in the file of <code>--json</code>"
    } else {
        "<code>--json FILE</code> writes every seed"
    };
    Ok(report_page("subsume A/B comparison", &preamble, &sections, "", every_seed_in))
}

/// One comparison's cells, as the table and the page show them.
struct Cells {
    direction: &'static str,
    measure: String,
    a: String,
    b: String,
    difference: String,
    verdict: String,
}

fn comparison_cells(result: &ComparisonResult, iqm: bool) -> Cells {
    let direction = match measure_info(&result.comparison.measure).map(|(info, _)| info.direction) {
        Some(Direction::HigherIsBetter) => "^",
        Some(Direction::LowerIsBetter) => "v",
        _ => " ",
    };
    let constant = |values: &[f64]| values.len() > 1 && values.iter().all(|value| *value == values[0]);
    let note = match (constant(&result.a_values), constant(&result.b_values), result.paired.verdict) {
        (_, _, Verdict::Constant) => "",
        (true, true, _) => " (both arms constant)",
        (true, false, _) => " (A constant)",
        (false, true, _) => " (B constant)",
        _ => "",
    };
    let missing = match result.missing {
        [0, 0] => String::new(),
        [a, b] => format!(" ({a} and {b} seeds without a value)"),
    };
    let iqm = if iqm {
        format!(
            "  IQM {} / {}",
            format_estimate(&interquartile_estimate(&result.a_values)),
            format_estimate(&interquartile_estimate(&result.b_values))
        )
    } else {
        String::new()
    };
    Cells {
        direction,
        measure: measure_label(&result.comparison.measure),
        a: format_estimate(&result.a_estimate),
        b: format_estimate(&result.b_estimate),
        difference: format_estimate(&result.paired.difference),
        verdict: format!("{}{note}{missing}{iqm}", result.paired.verdict.describe()),
    }
}

fn print_world(out: &mut String, world: &WorldRecord, summary: &StudySummary, arguments: &AbArguments) {
    let _ = writeln!(
        out,
        "\non {} ({}): protocol {}, {} trials x {} moves, {} paired seeds",
        world.path, world.name, world.protocol, world.trials, world.steps, arguments.seeds
    );
    let mut pair = (String::new(), String::new());
    for result in &summary.comparisons {
        let this = (result.comparison.a.clone(), result.comparison.b.clone());
        if this != pair {
            pair = this;
            let _ = writeln!(
                out,
                "\n{} against {}\n{:<46} {:>24} {:>24} {:>24} {:>7} {:>7}  verdict",
                pair.0, pair.1, "measure", "A mean [95% CI]", "B mean [95% CI]", "A - B [95% CI]", "P pair", "P all"
            );
        }
        let cells = comparison_cells(result, arguments.iqm);
        let _ = writeln!(
            out,
            "{:<46} {:>24} {:>24} {:>24} {:>7.2} {:>7.2}  {}",
            format!("{} {}", cells.direction, cells.measure),
            cells.a,
            cells.b,
            cells.difference,
            result.paired.p_improvement_paired,
            result.paired.p_improvement_unpaired,
            cells.verdict
        );
    }
    let _ = writeln!(
        out,
        "\n{} comparisons on this world; {}. ^ higher is better, v lower is better, blank: neither (verdict \
         says higher or lower). Means: Student t 95% intervals for unbounded measures, percentile bootstrap for \
         bounded ones; A - B: paired by seed, Student t. P pair: share of seeds on which A is better than B \
         (lower where lower is better; higher where neither is better); P all: rliable's probability of \
         improvement over all pairs of runs, the same way round. \
         Equivalent: the 90% interval of A - B lies within +-{}% of B's mean (two one-sided tests). No verdict \
         below {} paired seeds.",
        summary.comparisons.len(),
        crate::study::write::correction_words(summary),
        DEFAULT_RELATIVE_MARGIN * 100.0,
        arguments.min_seeds
    );
}

/// The `name` of a world file's text, or `world` when it cannot be read (the experiment's
/// setup reports the file's problems properly).
fn world_name_of(text: &str) -> String {
    toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|table| table.get("name").and_then(|name| name.as_str()).map(str::to_string))
        .unwrap_or_else(|| "world".into())
}
