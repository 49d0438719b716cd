//! Reading the user's files: architectures compiled with the right robot profiles, and the
//! rendering of their diagnostics.

use std::io::IsTerminal;
use std::path::Path;
use subsume_dsl::diagnostic::{render, Colour};
use subsume_dsl::plan::Plan;
use subsume_dsl::robot::{ProfileLibrary, RobotProfile};
use subsume_dsl::source::SourceFile;
use subsume_dsl::Compiled;
use subsume_runtime::run::experiment::SetupProblem;

/// Reads and compiles one architecture file.
pub fn compile_file(path: &Path) -> Result<(SourceFile, Compiled), String> {
    if is_bare_name(path) {
        // A bare name is a shipped architecture, compiled against the built-in profiles.
        let (origin, text) = crate::embedded::read_named("architectures", "arch", path)?;
        return Ok(subsume_dsl::compile_bytes(&origin.describe(), text.as_bytes(), &ProfileLibrary::default()));
    }
    let bytes =
        subsume_dsl::user_file::read_bytes(path).map_err(|error| format!("cannot read {}: {error}", path.display()))?;
    Ok(subsume_dsl::compile_bytes(&path.display().to_string(), &bytes, &ProfileLibrary::for_architecture(path)))
}

/// A name without a folder or an extension: the name of a shipped file.
pub fn is_bare_name(path: &Path) -> bool {
    let text = path.to_string_lossy();
    !text.is_empty() && !text.contains(['/', '\\']) && path.extension().is_none()
}

/// The text of a world the user named: a path on disk, or a shipped world by bare name.
/// Returns the name to show in messages, and the text.
pub fn world_text(path: &Path) -> Result<(String, String), String> {
    let (origin, text) = crate::embedded::read_named("worlds", "toml", path)?;
    Ok((origin.describe(), text))
}

/// When diagnostics are coloured (`--color`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColourChoice {
    /// When standard error is a terminal and `NO_COLOR` is unset.
    Auto,
    Always,
    Never,
}

/// The one process-wide presentation setting, chosen once by `--color` before any command
/// runs; it changes how messages look, never what a command computes or writes to a file.
static COLOUR_CHOICE: std::sync::OnceLock<ColourChoice> = std::sync::OnceLock::new();

pub fn choose_colour(choice: ColourChoice) {
    let _ = COLOUR_CHOICE.set(choice);
}

/// Whether diagnostics on standard error are coloured.
pub fn stderr_colour() -> Colour {
    let terminal = || std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    match COLOUR_CHOICE.get().copied().unwrap_or(ColourChoice::Auto) {
        ColourChoice::Always => Colour::Terminal,
        ColourChoice::Never => Colour::Plain,
        ColourChoice::Auto if terminal() => Colour::Terminal,
        ColourChoice::Auto => Colour::Plain,
    }
}

/// Prints every diagnostic of a compiled file to standard error.
pub fn print_diagnostics(source: &SourceFile, compiled: &Compiled) {
    print_diagnostics_of(source, &compiled.diagnostics);
}

pub fn print_diagnostics_of(source: &SourceFile, diagnostics: &[subsume_dsl::diagnostic::Diagnostic]) {
    let colour = stderr_colour();
    for diagnostic in diagnostics {
        crate::say!("{}\n", render(diagnostic, source, colour));
    }
}

/// Compiles a file and returns its plan with the robot profile it was resolved against, or
/// prints its diagnostics and returns an error.
pub fn architecture_of_file(path: &Path) -> Result<(Plan, RobotProfile), String> {
    let (source, compiled) = compile_file(path)?;
    print_diagnostics(&source, &compiled);
    match (compiled.plan, compiled.profile) {
        (Some(plan), Some(profile)) => Ok((plan, profile)),
        _ => Err(format!("{} has errors; nothing was run", path.display())),
    }
}

/// Prints the problems of an experiment's setup (override diagnostics rendered like the
/// language's) and returns one error that says nothing was run.
pub fn setup_error(problems: &[SetupProblem]) -> String {
    let (shown, message) = setup_problems_text(problems, stderr_colour());
    crate::output::print_stderr(&shown);
    message
}

/// The problems of an experiment's setup as the command line shows them: the rendered
/// diagnostics and world problems, and the one-line error that says nothing was run.
pub fn setup_problems_text(problems: &[SetupProblem], colour: Colour) -> (String, String) {
    let mut shown = String::new();
    let mut messages = Vec::new();
    for problem in problems {
        match problem {
            SetupProblem::Override { source, diagnostics, .. } => {
                for diagnostic in diagnostics {
                    shown.push_str(&format!("{}\n\n", render(diagnostic, source, colour)));
                }
                messages.push(format!("--set {} is not valid", source.text));
            }
            SetupProblem::World(problems) => {
                shown.push_str(&format!("{}\n\n", problems.render(colour)));
                messages.push(format!("world {} is not valid", problems.source.name));
            }
            other => messages.push(other.to_string()),
        }
    }
    (shown, format!("{}; nothing was run", messages.join("\nerror: ")))
}

/// Prints the warnings an experiment's setup drew (its run goes ahead).
pub fn print_setup_warnings(warnings: &[SetupProblem]) {
    for warning in warnings {
        if let SetupProblem::Override { source, diagnostics, .. } = warning {
            print_diagnostics_of(source, diagnostics);
        }
    }
}

/// Reads a file the user named, as text.
pub fn read_text(path: &Path) -> Result<String, String> {
    subsume_dsl::user_file::read_text(path).map_err(|error| format!("cannot read {}: {error}", path.display()))
}

/// The body of a robot profile, found as architectures find theirs (beside `near`, then built in).
pub fn load_body(robot: &str, near: &Path) -> Result<subsume_runtime::sim::body::RobotBody, String> {
    let profile = ProfileLibrary::for_architecture(near)
        .find(robot)
        .map_err(|error| error.to_string())?
        .ok_or_else(|| format!("unknown robot `{robot}`"))?;
    Ok(subsume_runtime::sim::body::RobotBody::from_profile(&profile))
}

/// Loads and checks a world file for a robot body.
pub fn load_world(
    path: &Path,
    body: &subsume_runtime::sim::body::RobotBody,
) -> Result<subsume_runtime::sim::world::World, String> {
    let (origin, text) = world_text(path)?;
    subsume_runtime::sim::world::World::from_toml(&origin, &text, body).map_err(|problems| {
        crate::say!("{}\n", problems.render(stderr_colour()));
        format!("world {origin} is not valid")
    })
}
