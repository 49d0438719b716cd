//! `subsume run ARCH --world WORLD [--trials N] [--steps M] [--seed S] [--set K=V]...`

use crate::inputs::{architecture_of_file, print_setup_warnings, read_text, setup_error, world_text};
use crate::output::{check_destinations, print_stdout, write_file};
use crate::report_text::{run_csv, run_tables};
use std::path::PathBuf;
use std::process::ExitCode;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, RunOptions, TablesText, UnsignedTables};
use subsume_runtime::run::Experiment;

#[derive(clap::Args)]
pub struct RunArguments {
    /// The architecture file (`.arch`).
    pub architecture: PathBuf,
    /// The world file (`.toml`).
    #[arg(long)]
    pub world: PathBuf,
    /// Trials; each restarts the world, tables carry over.
    #[arg(long, default_value_t = 20, value_parser = crate::commands::limits::trials)]
    pub trials: u32,
    /// Moves per trial.
    #[arg(long, default_value_t = 100, value_parser = crate::commands::limits::steps)]
    pub steps: u32,
    /// The seed of every random draw of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Override a parameter: `learner.beta=0.3`, `behavior.pusher.history=3`, ...
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Write the measures as JSON (deterministic: same inputs, same bytes).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the measures as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write everything the run did, move by move (poses, percepts, actions, rewards, the
    /// behavior in control and why), for `subsume render --trace` and `subsume replay`.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write a replay of the run: one HTML file that plays it back in a browser.
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// Write the learned tables at the end of the run.
    #[arg(long)]
    pub save_tables: Option<PathBuf>,
    /// Reload these tables before every trial (the transfer protocol).
    #[arg(long)]
    pub load_tables: Option<PathBuf>,
    /// Load a table file that carries no checksum (format version 1, saved before subsume
    /// signed its tables): such a file cannot show that a value was damaged or edited, so it is
    /// refused unless asked for.
    #[arg(long, requires = "load_tables")]
    pub allow_unsigned: bool,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
}

pub fn run(arguments: &RunArguments) -> Result<ExitCode, String> {
    let (plan, profile) = architecture_of_file(&arguments.architecture)?;
    let (world_origin, world_text) = world_text(&arguments.world)?;
    let tables_origin = arguments.load_tables.as_ref().map(|path| path.display().to_string());
    let tables_text = arguments.load_tables.as_deref().map(read_text).transpose()?;
    // Check every output before the run, so that a long run never ends in a refused write.
    let outputs: Vec<(&str, &std::path::Path)> = [
        ("--json", &arguments.json),
        ("--csv", &arguments.csv),
        ("--trace", &arguments.trace),
        ("--replay", &arguments.replay),
        ("--save-tables", &arguments.save_tables),
    ]
    .into_iter()
    .filter_map(|(flag, path)| path.as_deref().map(|path| (flag, path)))
    .collect();
    check_destinations(&outputs, arguments.force)?;
    let experiment = Experiment::new(ExperimentSetup {
        plan,
        profile,
        world: NamedText { origin: &world_origin, text: &world_text },
        overrides: &arguments.overrides,
        tables: tables_origin.as_deref().zip(tables_text.as_deref()).map(|(origin, text)| TablesText {
            file: NamedText { origin, text },
            unsigned: if arguments.allow_unsigned { UnsignedTables::Load } else { UnsignedTables::Refuse },
        }),
        trials: arguments.trials,
        steps: arguments.steps,
    })
    .map_err(|problems| setup_error(&problems))?;
    print_setup_warnings(experiment.warnings());
    let record_trace = arguments.trace.is_some() || arguments.replay.is_some();
    let output = experiment.run(arguments.seed, RunOptions { record_trace, reload_tables: None });
    let json = |value: &dyn erased::Json| value.to_json();
    // Every output is tried, whatever became of the one before (a full disk may take the trace
    // and leave room for the tables), and every failure is reported together.
    let mut outputs: Vec<(&std::path::Path, OutputText)> = Vec::new();
    if let Some(path) = &arguments.json {
        outputs.push((path, Box::new(|| json(&output.report))));
    }
    if let Some(path) = &arguments.csv {
        outputs.push((path, Box::new(|| Ok(run_csv(&output.report)))));
    }
    if let (Some(path), Some(trace)) = (&arguments.trace, &output.trace) {
        // Compact: a trace holds several numbers per move.
        outputs.push((path, Box::new(|| Ok(serde_json::to_string(trace).map_err(|error| error.to_string())? + "\n"))));
    }
    if let (Some(path), Some(trace)) = (&arguments.replay, &output.trace) {
        outputs.push((
            path,
            Box::new(|| {
                let title = format!("{} on {}, seed {}", trace.architecture, trace.world, trace.seed);
                let arm = crate::html::replay::ReplayArm { title: title.clone(), trace };
                crate::html::replay::replay_page(&title, &[arm])
            }),
        ));
    }
    if let Some(path) = &arguments.save_tables {
        outputs.push((path, Box::new(|| output.tables().to_json())));
    }
    let failures: Vec<String> = outputs
        .iter()
        .filter_map(|(path, text)| text().and_then(|text| write_file(path, text.as_bytes(), arguments.force)).err())
        .collect();
    if !failures.is_empty() {
        let written = outputs.len() - failures.len();
        return Err(format!(
            "{}{}",
            failures.join("\nerror: "),
            if written > 0 {
                format!("\n({written} of {} outputs were written)", outputs.len())
            } else {
                String::new()
            }
        ));
    }
    if !outputs.is_empty() {
        let written: Vec<String> = outputs.iter().map(|(path, _)| path.display().to_string()).collect();
        crate::say!("wrote {}", written.join(", "));
    }
    // Printed after every file is written, so that a closed pipe loses nothing.
    print_stdout(&run_tables(&output.report))?;
    Ok(ExitCode::SUCCESS)
}

/// How one output's text is made (when it is written, so that one output's failure to be made
/// or written does not stop the next).
type OutputText<'a> = Box<dyn Fn() -> Result<String, String> + 'a>;

/// Pretty JSON of any of the run's documents, with a trailing newline.
mod erased {
    pub trait Json {
        fn to_json(&self) -> Result<String, String>;
    }

    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> Result<String, String> {
            serde_json::to_string_pretty(self).map(|text| text + "\n").map_err(|error| error.to_string())
        }
    }
}
