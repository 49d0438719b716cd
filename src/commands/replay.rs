//! `subsume replay TRACE [TRACE] -o FILE.html`: a replay page of one run, or of two side by
//! side on one timeline (the two arms of an `ab` on the same seed, say).

use crate::html::replay::{replay_page, ReplayArm};
use crate::output::{check_destinations, write_file};
use std::path::PathBuf;
use std::process::ExitCode;
use subsume_runtime::run::trace::Trace;

#[derive(clap::Args)]
pub struct ReplayArguments {
    /// One or two traces written by `subsume run --trace`.
    #[arg(required = true, num_args = 1..=2)]
    pub traces: Vec<PathBuf>,
    /// The page to write (`.html`).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Overwrite the page if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(arguments: &ReplayArguments) -> Result<ExitCode, String> {
    check_destinations(&[("--output", arguments.output.as_path())], arguments.force)?;
    let mut traces = Vec::new();
    for path in &arguments.traces {
        let origin = path.display().to_string();
        let text = subsume_dsl::user_file::read_text(path).map_err(|error| format!("cannot read {origin}: {error}"))?;
        traces.push(Trace::from_json(&origin, &text)?);
    }
    let arms: Vec<ReplayArm> = traces
        .iter()
        .map(|trace| ReplayArm {
            title: format!("{} on {}, seed {}", trace.architecture, trace.world, trace.seed),
            trace,
        })
        .collect();
    let title = arms.iter().map(|arm| arm.title.as_str()).collect::<Vec<_>>().join(" | ");
    write_file(&arguments.output, replay_page(&title, &arms)?.as_bytes(), arguments.force)?;
    crate::say!("wrote {}", arguments.output.display());
    Ok(ExitCode::SUCCESS)
}
