//! `subsume compile FILE --emit plan|json|dot|svg`

use crate::inputs::architecture_of_file;
use std::path::PathBuf;
use std::process::ExitCode;
use subsume_runtime::run::trace::WiringSketch;

#[derive(clap::Args)]
pub struct CompileArguments {
    /// One architecture file.
    pub file: PathBuf,
    /// What to print: the plan as stable text, as JSON, or the wiring as Graphviz (`dot`) or
    /// as an SVG picture drawn without Graphviz (`svg`).
    #[arg(long, value_enum, default_value_t = Emit::Plan)]
    pub emit: Emit,
    /// Write to this file instead of standard output; for `--emit svg`, a `.png` file is the
    /// picture rasterised.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    pub force: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Emit {
    Plan,
    Json,
    Dot,
    Svg,
}

pub fn run(arguments: &CompileArguments) -> Result<ExitCode, String> {
    let (plan, _) = architecture_of_file(&arguments.file)?;
    let text = match arguments.emit {
        Emit::Plan => subsume_dsl::emit::plan_text(&plan),
        Emit::Json => serde_json::to_string_pretty(&plan).map_err(|error| error.to_string())? + "\n",
        Emit::Dot => subsume_dsl::emit::dot(&plan),
        Emit::Svg => {
            let behaviors: Vec<String> = plan.behaviors.iter().map(|behavior| behavior.name.clone()).collect();
            crate::pictures::wiring::wiring_svg(&WiringSketch::of_plan(&plan), &behaviors, &plan.architecture)
        }
    };
    match &arguments.output {
        Some(path) => {
            let bytes = match arguments.emit {
                Emit::Svg => crate::pictures::encode_for_path(&text, path)?,
                _ => text.into_bytes(),
            };
            crate::output::write_file(path, &bytes, arguments.force)?;
            crate::say!("wrote {}", path.display());
        }
        None => crate::output::print_stdout(&text)?,
    }
    Ok(ExitCode::SUCCESS)
}
