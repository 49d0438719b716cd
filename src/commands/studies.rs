//! Running studies from the command line: `subsume reproduce`, `subsume study`, and the
//! shared machinery of seeds, shards, journals, interruption, and the report on disk.

use crate::html::replay::{replay_section, ReplayArm};
use crate::html::report::{report_page, ReportFigure, ReportReplay, StudySection};
use crate::output::{print_stdout, write_file, write_file_with};
use crate::pictures::encode_at;
use crate::pictures::map::{map_svg, PathColour, TrialView};
use crate::study::collect::CollectedRuns;
use crate::study::execute::{fold_journal, repair_journal, run_jobs, Execution};
use crate::study::file::Study;
use crate::study::plots::{bar_chart, learning_curves, Bar, CurveSeries, LineStyle};
use crate::study::readings::Reading;
use crate::study::robustness::{robustness, Robustness};
use crate::study::summary::{summarise_all, StudySummary};
use crate::study::write::{
    csv, headline, markdown_preamble, report_title, study_markdown, write_comparisons_csv, write_json,
};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;
use subsume_runtime::run::experiment::RunOptions;
use subsume_runtime::run::measure_info::measure_label;
use subsume_runtime::run::report::curve_spacing;
use subsume_runtime::run::trace::Trace;

#[derive(clap::Args, Clone)]
pub struct StudyOptions {
    /// Seeds per experiment (seed i gives every experiment the same starts).
    #[arg(long, default_value_t = 30, value_parser = crate::commands::limits::seeds)]
    pub seeds: usize,
    /// Where the report, data and pictures go.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Replace an existing report in `--out`.
    #[arg(long)]
    pub force: bool,
    /// Continue an interrupted run in `--out`, keeping the seeds it finished.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_parser = crate::commands::limits::jobs)]
    pub jobs: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run only the K-th of N disjoint slices of the seeds, writing a partial result to merge.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    #[command(flatten)]
    pub report: ReportOptions,
    /// Report verdicts without a correction for multiplicity. By default each study's
    /// comparisons are one family under Holm's step-down correction of their sign-flip tests.
    #[arg(long)]
    pub no_correction: bool,
    /// Holm's correction, which is the default now (kept so that older command lines run).
    #[arg(long, hide = true, conflicts_with = "no_correction")]
    pub holm: bool,
    /// Ctrl-C stops the study and keeps its finished seeds. A program that embeds subsume (the
    /// Python package) keeps its own Ctrl-C handling instead: one handler is all a process has.
    #[arg(skip = true)]
    pub catch_interrupts: bool,
}

/// What the report keeps besides its tables: PNG copies, and which seeds it replays.
#[derive(clap::Args, Debug, Clone)]
pub struct ReportOptions {
    /// Also write every picture as PNG and as PDF.
    #[arg(long)]
    pub png: bool,
    /// Pixels per inch of the PNGs (a figure is 7.5 in wide at its own size).
    #[arg(long, default_value_t = crate::pictures::DEFAULT_PNG_DPI, value_parser = parse_dpi)]
    pub png_dpi: f32,
    /// The seeds whose runs `report.html` replays, for every experiment the study draws a
    /// trajectory of: `1`, `1,2,5`, or `none`. Each replay of 10,000 moves adds about 0.35 MB.
    #[arg(long, default_value = "1", value_parser = parse_seed_list)]
    pub replay_seeds: SeedList,
    /// Print the whole report (report.md) instead of its headline and where the files are.
    #[arg(long)]
    pub print: bool,
}

/// A resolution from 24 to 1200 pixels per inch.
pub fn parse_dpi(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(dpi) if (24.0..=1200.0).contains(&dpi) => Ok(dpi),
        _ => Err(format!("`{text}`: give pixels per inch from 24 to 1200")),
    }
}

/// A list of seeds given on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeedList(pub Vec<u64>);

impl SeedList {
    /// Refuses a seed the run does not make: a replay of it would show a run the study never
    /// ran (its numbers in no table of the report).
    pub fn check_within(&self, seeds: usize, flag: &str) -> Result<(), String> {
        match self.0.iter().find(|seed| **seed > seeds as u64) {
            Some(seed) => Err(format!(
                "{flag}: seed {seed} is not among the {seeds} seeds run (1 to {seeds}); replay seeds that are"
            )),
            None => Ok(()),
        }
    }
}

pub fn parse_seed_list(text: &str) -> Result<SeedList, String> {
    if text.trim() == "none" {
        return Ok(SeedList(Vec::new()));
    }
    let seeds = text
        .split(',')
        .map(|seed| {
            seed.trim().parse::<u64>().map_err(|_| format!("`{seed}` is not a seed; give seeds as 1,2,3 or `none`"))
        })
        .collect::<Result<Vec<u64>, String>>()?;
    if seeds.len() > 100 {
        return Err("at most 100 replay seeds (each replay is kept in the page)".into());
    }
    if seeds.contains(&0) {
        return Err("seeds are numbered from 1".into());
    }
    if let Some((_, seed)) = seeds.iter().enumerate().find(|(index, seed)| seeds[..*index].contains(seed)) {
        return Err(format!("seed {seed} is given twice"));
    }
    Ok(SeedList(seeds))
}

fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let (k, n) = text.split_once('/').ok_or("write the shard as K/N, for example 2/4")?;
    let (k, n): (usize, usize) =
        (k.trim().parse().map_err(|_| "K is not a number")?, n.trim().parse().map_err(|_| "N is not a number")?);
    if n == 0 || k == 0 || k > n {
        return Err(format!("shard {k}/{n}: need 1 <= K <= N"));
    }
    Ok((k, n))
}

const JOURNAL: &str = "runs.jsonl";

/// What a shard's folder says about the run it is part of, beside its journal, so that a
/// merge knows how many shards and seeds to expect.
pub const SHARD_FILE: &str = "shard.json";
pub const SHARD_FORMAT: &str = "subsume-shard";

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardRecord {
    pub format: String,
    pub version: u32,
    pub shard: usize,
    pub of: usize,
    pub seeds: usize,
    pub holm: bool,
    /// Each study's name and fingerprint.
    pub studies: Vec<(String, String)>,
}

/// Every (study, seed) job, in a fixed order; a shard takes every N-th.
pub fn jobs_for(studies: &[Study], seeds: usize, shard: Option<(usize, usize)>) -> Vec<(usize, u64)> {
    let all = (0..studies.len()).flat_map(|study| (1..=seeds as u64).map(move |seed| (study, seed)));
    match shard {
        None => all.collect(),
        Some((k, n)) => all.enumerate().filter(|(index, _)| index % n == k - 1).map(|(_, job)| job).collect(),
    }
}

pub fn run_studies(
    studies: Vec<Study>,
    options: &StudyOptions,
    readings: Option<&[Reading]>,
) -> Result<ExitCode, String> {
    if options.seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    options.report.replay_seeds.check_within(options.seeds, "--replay-seeds")?;
    let started = Instant::now();
    let out = &options.out;
    let journal = out.join(JOURNAL);
    prepare_output_directory(out, options)?;
    let _lock = lock_output_directory(out)?;
    if options.resume && journal.exists() {
        let dropped = repair_journal(&journal)?;
        if dropped > 0 {
            crate::say!("resuming: dropped a torn last record ({dropped} bytes) from {}", journal.display());
        }
    }
    // The journal's records are folded one at a time, never held together.
    let mut done = CollectedRuns::new(&studies, out);
    let (mut journaled, mut stale) = (0, Vec::new());
    if options.resume && journal.exists() {
        fold_journal(&journal, &mut |runs| {
            journaled += runs.seeds.len();
            let current = studies.iter().any(|study| study.name == runs.study && study.fingerprint == runs.fingerprint);
            if current {
                done.add(&runs)
            } else {
                stale.push(runs.study);
                Ok(())
            }
        })?;
    }
    if !stale.is_empty() {
        stale.sort();
        stale.dedup();
        // An edited study (or an edited file it names) makes different runs: they are not mixed.
        crate::say!(
            "resuming: {} of {journaled} seed runs in {} were made by another version of {} (a study file, \
             architecture, world or robot profile changed since); they are run again",
            journaled - done.len(),
            journal.display(),
            stale.join(", ")
        );
    }
    let jobs: Vec<(usize, u64)> = jobs_for(&studies, options.seeds, options.shard)
        .into_iter()
        .filter(|(study, seed)| !done.has(*study, *seed))
        .collect();
    if options.resume && !done.is_empty() {
        crate::say!("resuming: {} seed runs already finished, {} to go", done.len(), jobs.len());
    }
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    if options.catch_interrupts {
        // Ctrl-C, SIGTERM and SIGHUP: the running seeds finish (each is a second or less), the
        // journal takes every finished seed, and the resume command is printed; a second signal
        // ends the process at once. A second handler cannot be installed in one process; a
        // failure here only loses that handling.
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    let execution = Execution { jobs: options.jobs, quiet: options.quiet, journal: Some(journal.clone()) };
    run_jobs(&studies, &jobs, &execution, &interrupted, &mut done)?;
    if interrupted.load(Ordering::SeqCst) {
        let mut command: Vec<String> = std::env::args().collect();
        if !command.iter().any(|argument| argument == "--resume") {
            command.push("--resume".into());
        }
        crate::say!(
            "interrupted: {} seed runs are kept in {}; resume with `{}`",
            done.len(),
            journal.display(),
            command.join(" ")
        );
        return Ok(ExitCode::from(130));
    }
    if let Some((k, n)) = options.shard {
        let record = ShardRecord {
            format: SHARD_FORMAT.into(),
            version: 1,
            shard: k,
            of: n,
            seeds: options.seeds,
            holm: !options.no_correction,
            studies: studies.iter().map(|study| (study.name.clone(), study.fingerprint.clone())).collect(),
        };
        let text = serde_json::to_string_pretty(&record).map_err(|error| error.to_string())? + "\n";
        write_file(&out.join(SHARD_FILE), text.as_bytes(), true)?;
        crate::say!(
            "shard {k}/{n}: {} seed runs written to {}; combine every shard with `subsume merge PARTS... --out DIR`",
            done.len(),
            journal.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let summaries = summarise_all(&studies, options.seeds, &done, !options.no_correction, options.jobs)?;
    let table = readings.filter(|readings| readings.len() > 1).map(|readings| robustness(readings, &summaries));
    // The report is the default reading's; the other readings appear in the robustness table.
    let (studies, summaries): (Vec<Study>, Vec<StudySummary>) =
        studies.into_iter().zip(summaries).filter(|(study, _)| study.reading.is_default()).unzip();
    write_report(&studies, &summaries, out, &options.report, table.as_ref())?;
    crate::say!(
        "{} seeds per experiment in {:.1} s; report in {}",
        options.seeds,
        started.elapsed().as_secs_f64(),
        out.join("report.md").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The lock file of an output folder.
pub(crate) const LOCK_FILE: &str = ".subsume.lock";

/// Takes the output folder for this process alone: a second run on the same `--out` is
/// refused while the first holds the lock (released when the process ends, however it ends).
pub(crate) fn lock_output_directory(out: &Path) -> Result<std::fs::File, String> {
    let path = out.join(LOCK_FILE);
    let mut options = std::fs::OpenOptions::new();
    options.create(true).truncate(false).write(true);
    // A planted link is not followed: the lock is a file of the folder's own.
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NOFOLLOW);
    let file = options.open(&path).map_err(|error| format!("cannot lock {}: {error}", out.display()))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => {
            Err(format!("{} is in use by another subsume run; wait for it or choose another --out", out.display()))
        }
        Err(std::fs::TryLockError::Error(error)) => Err(format!("cannot lock {}: {error}", out.display())),
    }
}

/// Refuses to mix with, or overwrite, an earlier report unless asked to.
fn prepare_output_directory(out: &Path, options: &StudyOptions) -> Result<(), String> {
    let occupied = std::fs::read_dir(out)
        .map(|entries| entries.flatten().any(|entry| entry.file_name() != LOCK_FILE))
        .unwrap_or(false);
    if occupied && !options.force && !options.resume {
        let resumable = out.join(JOURNAL).exists();
        return Err(format!(
            "{} already holds results; pass --force to replace them{}, or choose another --out",
            out.display(),
            if resumable { ", --resume to continue the interrupted run it holds" } else { "" }
        ));
    }
    if occupied && options.resume && !options.force && !out.join(JOURNAL).exists() {
        // Without a journal there is nothing to resume, and resuming would write over the
        // results the folder holds.
        return Err(format!(
            "--resume: {} holds results but no journal of an interrupted run ({JOURNAL}), so there is nothing \
             to resume; pass --force to replace its results, or choose another --out",
            out.display()
        ));
    }
    if options.resume && out.join("report.md").exists() {
        // Resuming rewrites the report from every finished seed; the one it replaces is kept.
        std::fs::rename(out.join("report.md"), out.join("report.previous.md"))
            .map_err(|error| format!("cannot keep the previous report in {}: {error}", out.display()))?;
        crate::say!(
            "resuming: the report, results and pictures in {} are rewritten; the previous report is kept as report.previous.md",
            out.display()
        );
    }
    std::fs::create_dir_all(out).map_err(|error| format!("cannot create {}: {error}", out.display()))?;
    if options.force && !options.resume {
        let journal = out.join(JOURNAL);
        if journal.exists() {
            std::fs::remove_file(&journal).map_err(|error| format!("cannot replace {}: {error}", journal.display()))?;
        }
    }
    Ok(())
}

/// Writes report.md, report.html, results.json, results.csv and the pictures, and prints the
/// report.
pub fn write_report(
    studies: &[Study],
    summaries: &[StudySummary],
    out: &Path,
    options: &ReportOptions,
    robustness: Option<&Robustness>,
) -> Result<(), String> {
    let title = report_title(summaries);
    let headline = headline(summaries, robustness);
    let mut report = markdown_preamble(&title, &headline);
    let tail = robustness.map_or(String::new(), Robustness::markdown);
    let pictures = out.join("pictures");
    let mut sections = Vec::new();
    for (study, summary) in studies.iter().zip(summaries) {
        let mut figures: Vec<(String, ReportFigure)> = Vec::new();
        for curve in &study.curves {
            let series: Vec<_> = curve
                .experiments
                .iter()
                .filter_map(|id| {
                    let experiment = summary.experiments.get(id)?;
                    Some((experiment.label.clone(), experiment.curves.get(&curve.behavior)?.clone()))
                })
                .enumerate()
                .map(|(index, (label, points))| CurveSeries { label, points, style: LineStyle::nth(index) })
                .collect();
            let every = study
                .experiments
                .iter()
                .find(|experiment| curve.experiments.contains(&experiment.id))
                .map_or(1.0, |experiment| curve_spacing(experiment.setup.trials(), experiment.setup.steps()) as f64);
            let y_label = format!("{} reward so far (per move)", curve.behavior.to_uppercase());
            let svg = learning_curves(&curve.title, &y_label, &series, every);
            let name = format!("{}-curve-{}", study.name, safe_file_part(&curve.behavior));
            figures.push((name, ReportFigure { title: curve.title.clone(), svg, caption: CURVE_CAPTION.into() }));
        }
        for chart in &study.bars {
            let bars: Vec<_> = chart
                .experiments
                .iter()
                .filter_map(|id| {
                    let experiment = summary.experiments.get(id)?;
                    let estimate = *experiment.measures.get(&chart.measure)?;
                    // Grouped by world; the bar is the experiment without its world's name.
                    let series = experiment
                        .label
                        .replace(&format!(", {}", experiment.world), "")
                        .replace(&format!("{}, ", experiment.world), "");
                    Some(Bar { group: experiment.world.clone(), series, estimate })
                })
                .collect();
            let svg = bar_chart(&chart.title, &measure_label(&chart.measure), &bars);
            let name = format!("{}-bars-{}", study.name, safe_file_part(&chart.title));
            figures.push((name, ReportFigure { title: chart.title.clone(), svg, caption: BAR_CAPTION.into() }));
        }
        let mut replays = Vec::new();
        for index in &study.trajectories {
            let experiment = &study.experiments[*index];
            let trace = traced_run(study, *index, 1)?;
            let svg = trajectory_picture(study, *index, &trace)?;
            let caption = "the last trial of seed 1; the path is coloured by the behavior in control".to_string();
            let title = format!("{}: trajectory", experiment.label);
            figures
                .push((format!("{}-trajectory-{}", study.name, experiment.id), ReportFigure { title, svg, caption }));
            for seed in &options.replay_seeds.0 {
                // Seed 1 is the picture's run; any other seed is run once more, for its trace only.
                let other;
                let trace = if *seed == 1 {
                    &trace
                } else {
                    other = traced_run(study, *index, *seed)?;
                    &other
                };
                let title = format!("{}, seed {seed}", experiment.label);
                let arm = ReplayArm { title, trace };
                let id = format!("{}-{}-{seed}", study.name, experiment.id);
                replays.push(ReportReplay {
                    experiments: vec![experiment.id.clone()],
                    seed: *seed,
                    html: replay_section(&id, &[arm])?,
                });
            }
        }
        // Names come from titles; two alike get a number.
        let mut seen: Vec<String> = Vec::new();
        for (name, _) in figures.iter_mut() {
            let base = name.clone();
            let mut number = 1;
            while seen.contains(name) {
                number += 1;
                *name = format!("{base}-{number}");
            }
            seen.push(name.clone());
        }
        let study_text = study_markdown(summary);
        let mut markdown = study_text.clone();
        if !figures.is_empty() {
            markdown.push_str("### Figures\n\n");
            for (name, figure) in &figures {
                markdown.push_str(&format!(
                    "- [{}](pictures/{name}.svg): {}\n",
                    crate::markdown::text(&figure.title),
                    crate::markdown::text(&figure.caption)
                ));
            }
            markdown.push('\n');
        }
        report.push_str(&markdown);
        for (name, figure) in &figures {
            for extension in if options.png { vec!["svg", "png", "pdf"] } else { vec!["svg"] } {
                let path = pictures.join(format!("{name}.{extension}"));
                write_file(&path, &encode_at(&figure.svg, &path, options.png_dpi)?, true)?;
            }
        }
        // The page repeats the study's Markdown without its list of picture files.
        sections.push(StudySection {
            summary,
            markdown: study_text,
            figures: figures.into_iter().map(|(_, figure)| figure).collect(),
            replays,
        });
    }
    report.push_str(&tail);
    write_file(&out.join("report.md"), report.as_bytes(), true)?;
    // One large output at a time: each is written, and dropped, before the next is made.
    let every_seed_in = "every seed is in <code>comparisons.csv</code> and <code>results.json</code> beside this page";
    let page = report_page(&title, &markdown_preamble(&title, &headline), &sections, &tail, every_seed_in);
    write_file(&out.join("report.html"), page.as_bytes(), true)?;
    drop((page, sections));
    write_file_with(&out.join("results.json"), true, |file| write_json(summaries, robustness, file))?;
    write_file(&out.join("results.csv"), csv(summaries).as_bytes(), true)?;
    write_file_with(&out.join("comparisons.csv"), true, |file| write_comparisons_csv(summaries, file))?;
    // Printed after every file is written, so that a closed pipe loses nothing: the headline
    // and where everything is (the whole report with --print).
    if options.print {
        return print_stdout(&report);
    }
    let mut shown = headline.join("\n");
    shown.push_str(&format!(
        "\nreport: {} (and report.md); data: results.json, results.csv, comparisons.csv in {}\n",
        out.join("report.html").display(),
        out.display()
    ));
    print_stdout(&shown)
}

/// What a learning curve's band is.
const CURVE_CAPTION: &str = "mean over seeds; the band is the 95% confidence interval of the mean at each point";
/// What a bar chart's whiskers are.
const BAR_CAPTION: &str = "mean over seeds; whiskers are 95% confidence intervals of the mean (Student t, or a percentile bootstrap for a bounded measure)";

/// A measure or title as part of a file name: letters, digits and `-` only.
fn safe_file_part(text: &str) -> String {
    // A leading citation (`[M97] ...`) repeats the study's name.
    let text = match text.trim_start().strip_prefix('[').and_then(|rest| rest.split_once(']')) {
        Some((_, rest)) => rest,
        None => text,
    };
    let mut part: String =
        text.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    while part.contains("--") {
        part = part.replace("--", "-");
    }
    part.trim_matches('-').chars().take(60).collect()
}

/// The trace of one experiment's run with `seed` (after its source experiment, for a transfer
/// experiment, so that it loads the same tables).
fn traced_run(study: &Study, index: usize, seed: u64) -> Result<Trace, String> {
    let experiment = &study.experiments[index];
    let tables = experiment.load_tables_from.map(|source| {
        study.experiments[source].setup.run(seed, RunOptions { record_trace: false, reload_tables: None }).tables()
    });
    let output = experiment.setup.run(seed, RunOptions { record_trace: true, reload_tables: tables.as_ref() });
    output.trace.ok_or_else(|| "internal error: no trace recorded".to_string())
}

/// The robot's path and coverage in the last trial of a traced run of one experiment.
fn trajectory_picture(study: &Study, index: usize, trace: &Trace) -> Result<String, String> {
    let experiment = &study.experiments[index];
    let trial = trace.trials.last().ok_or("internal error: an empty trace")?;
    let world = experiment.setup.world_for(trace.seed);
    let title = format!("{}: trial {} of seed {}", experiment.label, trace.trials.len(), trace.seed);
    let view = TrialView { trace, trial, colour: PathColour::Behavior };
    Ok(map_svg(&world, experiment.setup.body(), Some(&view), &title))
}
