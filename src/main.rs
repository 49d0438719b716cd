//! `subsume`: compile and run behavior-based robot architectures that learn.

mod commands;
mod embedded;
mod html;
mod inputs;
mod lsp;
mod output;
mod pictures;
mod report_text;
mod study;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "subsume", version, about = "Compile and run behavior-based robot architectures that learn.")]
pub struct Cli {
    /// Colour diagnostics: `auto` (when standard error is a terminal and NO_COLOR is unset),
    /// `always` or `never`.
    #[arg(long, global = true, value_enum, default_value_t = inputs::ColourChoice::Auto)]
    color: inputs::ColourChoice,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Explain a diagnostic code (`subsume explain E0308`).
    Explain(commands::explain::ExplainArguments),
    /// List the built-in architectures, worlds, studies, robots and measures.
    List(commands::list::ListArguments),
    /// Write a new architecture from a template that compiles.
    New(commands::new::NewArguments),
    /// Print a shell completion script (`subsume completions bash > subsume.bash`).
    Completions(commands::completions::CompletionsArguments),
    /// Print the man page (roff; `subsume man | man -l -`).
    Man,
    /// Check architecture files and print every diagnostic; exit 1 on any error.
    Check(commands::check::CheckArguments),
    /// Lay architecture files out in the one canonical layout (`--check` for CI).
    Fmt(commands::fmt::FmtArguments),
    /// Run the language server on standard input and output, for editors (see editors/README.md).
    Lsp,
    /// Compile one architecture and print its plan as text, JSON or Graphviz.
    Compile(commands::compile::CompileArguments),
    /// Draw a world map as SVG or PNG, with a run's trace if given.
    Render(commands::render::RenderArguments),
    /// Write an HTML replay of one run's trace, or of two side by side.
    Replay(commands::replay::ReplayArguments),
    /// Run an architecture in a world: trials of moves, learning, measures.
    Run(commands::run::RunArguments),
    /// Run the shipped studies of [MC91] and [M97] and compare with every published figure.
    Reproduce(commands::reproduce::ReproduceArguments),
    /// Run one study file.
    Study(commands::study::StudyArguments),
    /// Compare two architectures with paired seeds and honest statistics.
    Ab(commands::ab::AbArguments),
    /// Combine the partial results of `--shard` runs into one report.
    Merge(commands::merge::MergeArguments),
    /// What an architecture can name for a robot: actions, sonar groups and bins, BUMP, STUCK.
    Robot(commands::robot::RobotArguments),
    /// List every measure: unit, which direction is better, range, definition.
    Measures(commands::measures::MeasuresArguments),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    inputs::choose_colour(cli.color);
    let result = match cli.command {
        Command::Explain(arguments) => commands::explain::run(&arguments),
        Command::List(arguments) => commands::list::run(&arguments),
        Command::New(arguments) => commands::new::run(&arguments),
        Command::Completions(arguments) => commands::completions::run(&arguments),
        Command::Man => commands::completions::man(),
        Command::Check(arguments) => commands::check::run(&arguments),
        Command::Fmt(arguments) => commands::fmt::run(&arguments),
        Command::Lsp => lsp::run(),
        Command::Compile(arguments) => commands::compile::run(&arguments),
        Command::Render(arguments) => commands::render::run(&arguments),
        Command::Replay(arguments) => commands::replay::run(&arguments),
        Command::Run(arguments) => commands::run::run(&arguments),
        Command::Reproduce(arguments) => commands::reproduce::run(&arguments),
        Command::Study(arguments) => commands::study::run(&arguments),
        Command::Ab(arguments) => commands::ab::run(&arguments),
        Command::Merge(arguments) => commands::merge::run(&arguments),
        Command::Measures(arguments) => commands::measures::run(&arguments),
        Command::Robot(arguments) => commands::robot::run(&arguments),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            crate::say!("error: {message}");
            ExitCode::from(1)
        }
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
