//! `subsume compile FILE --emit plan|json|dot`

use crate::inputs::architecture_of_file;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CompileArguments {
    /// One architecture file.
    pub file: PathBuf,
    /// What to print: the plan as stable text, as JSON, or the wiring as Graphviz.
    #[arg(long, value_enum, default_value_t = Emit::Plan)]
    pub emit: Emit,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Emit {
    Plan,
    Json,
    Dot,
}

pub fn run(arguments: &CompileArguments) -> Result<ExitCode, String> {
    let (plan, _) = architecture_of_file(&arguments.file)?;
    let text = match arguments.emit {
        Emit::Plan => subsume_dsl::emit::plan_text(&plan),
        Emit::Json => serde_json::to_string_pretty(&plan).map_err(|error| error.to_string())? + "\n",
        Emit::Dot => subsume_dsl::emit::dot(&plan),
    };
    crate::output::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
