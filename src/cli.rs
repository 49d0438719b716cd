//! The command line: every subcommand and its flags (clap), and the dispatch to `commands/`.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "subsume", version, about = "Compile and run behavior-based robot architectures that learn.")]
pub struct Cli {
    /// Colour diagnostics: `auto` (when standard error is a terminal and NO_COLOR is unset),
    /// `always` or `never`.
    #[arg(long, global = true, value_enum, default_value_t = crate::inputs::ColourChoice::Auto)]
    color: crate::inputs::ColourChoice,
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Explain a diagnostic code (`subsume explain E0308`).
    Explain(crate::commands::explain::ExplainArguments),
    /// List the built-in architectures, worlds, studies, robots and measures.
    List(crate::commands::list::ListArguments),
    /// Write a new architecture from a template that compiles.
    New(crate::commands::new::NewArguments),
    /// Print a shell completion script (`subsume completions bash > subsume.bash`).
    Completions(crate::commands::completions::CompletionsArguments),
    /// Print the man page (roff; `subsume man | man -l -`).
    Man,
    /// Check architecture files and print every diagnostic; exit 1 on any error.
    Check(crate::commands::check::CheckArguments),
    /// Lay architecture files out in the one canonical layout (`--check` for CI).
    Fmt(crate::commands::fmt::FmtArguments),
    /// Run the language server on standard input and output, for editors (see editors/README.md).
    Lsp,
    /// Compile one architecture and print its plan as text, JSON or Graphviz.
    Compile(crate::commands::compile::CompileArguments),
    /// Draw a world map as SVG or PNG, with a run's trace if given.
    Render(crate::commands::render::RenderArguments),
    /// Write an HTML replay of one run's trace, or of two side by side.
    Replay(crate::commands::replay::ReplayArguments),
    /// Run an architecture in a world: trials of moves, learning, measures.
    Run(crate::commands::run::RunArguments),
    /// Run the shipped studies of [MC91] and [M97] and compare with every published figure.
    Reproduce(crate::commands::reproduce::ReproduceArguments),
    /// Run one study file.
    Study(crate::commands::study::StudyArguments),
    /// Compare two architectures with paired seeds and honest statistics.
    Ab(crate::commands::ab::AbArguments),
    /// Combine the partial results of `--shard` runs into one report.
    Merge(crate::commands::merge::MergeArguments),
    /// What an architecture can name for a robot: actions, sonar groups and bins, BUMP, STUCK.
    Robot(crate::commands::robot::RobotArguments),
    /// List every measure: unit, which direction is better, range, definition.
    Measures(crate::commands::measures::MeasuresArguments),
}

/// Runs the command line the process was started with.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    crate::inputs::choose_colour(cli.color);
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(message) => {
            crate::say!("error: {message}");
            ExitCode::from(1)
        }
    }
}

/// Runs one subcommand.
pub(crate) fn dispatch(command: Command) -> Result<ExitCode, String> {
    match command {
        Command::Explain(arguments) => crate::commands::explain::run(&arguments),
        Command::List(arguments) => crate::commands::list::run(&arguments),
        Command::New(arguments) => crate::commands::new::run(&arguments),
        Command::Completions(arguments) => crate::commands::completions::run(&arguments),
        Command::Man => crate::commands::completions::man(),
        Command::Check(arguments) => crate::commands::check::run(&arguments),
        Command::Fmt(arguments) => crate::commands::fmt::run(&arguments),
        Command::Lsp => subsume_lsp::run(),
        Command::Compile(arguments) => crate::commands::compile::run(&arguments),
        Command::Render(arguments) => crate::commands::render::run(&arguments),
        Command::Replay(arguments) => crate::commands::replay::run(&arguments),
        Command::Run(arguments) => crate::commands::run::run(&arguments),
        Command::Reproduce(arguments) => crate::commands::reproduce::run(&arguments),
        Command::Study(arguments) => crate::commands::study::run(&arguments),
        Command::Ab(arguments) => crate::commands::ab::run(&arguments),
        Command::Merge(arguments) => crate::commands::merge::run(&arguments),
        Command::Measures(arguments) => crate::commands::measures::run(&arguments),
        Command::Robot(arguments) => crate::commands::robot::run(&arguments),
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// Every subcommand and every flag says what it does in `--help`.
    #[test]
    fn every_command_and_flag_has_help_text() {
        fn check(command: &clap::Command, path: &str) {
            for argument in command.get_arguments() {
                let id = argument.get_id().as_str();
                if ["help", "version"].contains(&id) {
                    continue;
                }
                assert!(argument.get_help().is_some(), "`{path} --{id}` has no help text");
            }
            for sub in command.get_subcommands() {
                if sub.get_name() == "help" {
                    continue;
                }
                assert!(sub.get_about().is_some(), "`{path} {}` has no help text", sub.get_name());
                check(sub, &format!("{path} {}", sub.get_name()));
            }
        }
        check(&super::Cli::command(), "subsume");
    }
}
