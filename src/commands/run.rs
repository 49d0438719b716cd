//! `subsume run ARCH --world WORLD [--trials N] [--steps M] [--seed S] [--set K=V]...`

use crate::inputs::{plan_of_file, print_diagnostics_of, profile_library_for, world_from_text};
use crate::output::write_file;
use crate::report_text::{run_csv, run_tables};
use std::path::PathBuf;
use std::process::ExitCode;
use subsume_dsl::overrides::{apply_override, check_overridden_plan};
use subsume_runtime::body::RobotBody;
use subsume_runtime::codec::StateCodec;
use subsume_runtime::protocol::{run as run_protocol, Protocol, RunSetup};
use subsume_runtime::tables_file::TablesFile;

#[derive(clap::Args)]
pub struct RunArguments {
    /// The architecture file (`.arch`).
    pub architecture: PathBuf,
    /// The world file (`.toml`).
    #[arg(long)]
    pub world: PathBuf,
    /// Trials; each restarts the world, tables carry over.
    #[arg(long, default_value_t = 20)]
    pub trials: u32,
    /// Moves per trial.
    #[arg(long, default_value_t = 100)]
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
    /// Write the robot's and boxes' paths, for `subsume render --trace`.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write the learned tables at the end of the run.
    #[arg(long)]
    pub save_tables: Option<PathBuf>,
    /// Reload these tables before every trial (the transfer protocol).
    #[arg(long)]
    pub load_tables: Option<PathBuf>,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
}

pub fn run(arguments: &RunArguments) -> Result<ExitCode, String> {
    if arguments.trials == 0 || arguments.steps == 0 {
        return Err("--trials and --steps must be at least 1".into());
    }
    let mut plan = plan_of_file(&arguments.architecture)?;
    let profile = profile_library_for(&arguments.architecture)
        .find(&plan.robot)
        .map_err(|error| error.to_string())?
        .ok_or_else(|| format!("unknown robot `{}`", plan.robot))?;
    for text in &arguments.overrides {
        if let Err((source, diagnostics)) = apply_override(&mut plan, text, Some(&profile)) {
            print_diagnostics_of(&source, &diagnostics);
            return Err(format!("--set {text} is not valid; nothing was run"));
        }
    }
    check_overridden_plan(&plan)?;
    let body = RobotBody::from_profile(&profile);
    let world_text = std::fs::read_to_string(&arguments.world)
        .map_err(|error| format!("cannot read {}: {error}", arguments.world.display()))?;
    let world = world_from_text(&arguments.world.display().to_string(), &world_text, &body)?;
    // Check every output before the run, so that a long run never ends in a refused write.
    for path in [&arguments.json, &arguments.csv, &arguments.trace, &arguments.save_tables].into_iter().flatten() {
        if path.exists() && !arguments.force {
            return Err(format!("{} already exists; pass --force to overwrite it", path.display()));
        }
    }
    let loaded = match &arguments.load_tables {
        Some(path) => {
            let origin = path.display().to_string();
            let text = std::fs::read_to_string(path).map_err(|error| format!("cannot read {origin}: {error}"))?;
            let tables = TablesFile::from_json(&origin, &text)?;
            let probe = subsume_runtime::agent::Agent::from_plan(&plan, StateCodec::from_profile(&profile));
            tables.check_fits(&probe, &plan.robot, &plan.state_bits, &origin)?;
            Some(tables)
        }
        None => None,
    };
    let setup = RunSetup {
        profile: &profile,
        body: &body,
        world: &world,
        protocol: Protocol { trials: arguments.trials, steps: arguments.steps, seed: arguments.seed },
        load_tables: loaded.as_ref(),
        record_trace: arguments.trace.is_some(),
    };
    let output = run_protocol(&plan, &setup);
    print!("{}", run_tables(&output.report));
    let json = |value: &dyn erased::Json| value.to_json();
    if let Some(path) = &arguments.json {
        write_file(path, json(&output.report)?.as_bytes(), arguments.force)?;
    }
    if let Some(path) = &arguments.csv {
        write_file(path, run_csv(&output.report).as_bytes(), arguments.force)?;
    }
    if let (Some(path), Some(trace)) = (&arguments.trace, &output.trace) {
        write_file(path, json(trace)?.as_bytes(), arguments.force)?;
    }
    if let Some(path) = &arguments.save_tables {
        let tables = TablesFile::from_agent(&output.agent, &plan.robot, &plan.state_bits);
        write_file(path, json(&tables)?.as_bytes(), arguments.force)?;
    }
    Ok(ExitCode::SUCCESS)
}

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
