//! `subsume`: compile and run behavior-based robot architectures that learn.

mod commands;
mod embedded;
mod html;
mod inputs;
mod output;
mod pictures;
mod report_text;
mod study;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "subsume", version, about = "Compile and run behavior-based robot architectures that learn.")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check architecture files and print every diagnostic; exit 1 on any error.
    Check(commands::check::CheckArguments),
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
    /// List every measure: unit, which direction is better, range, definition.
    Measures(commands::measures::MeasuresArguments),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(arguments) => commands::check::run(&arguments),
        Command::Compile(arguments) => commands::compile::run(&arguments),
        Command::Render(arguments) => commands::render::run(&arguments),
        Command::Replay(arguments) => commands::replay::run(&arguments),
        Command::Run(arguments) => commands::run::run(&arguments),
        Command::Reproduce(arguments) => commands::reproduce::run(&arguments),
        Command::Study(arguments) => commands::study::run(&arguments),
        Command::Ab(arguments) => commands::ab::run(&arguments),
        Command::Merge(arguments) => commands::merge::run(&arguments),
        Command::Measures(arguments) => commands::measures::run(&arguments),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            crate::say!("error: {message}");
            ExitCode::from(1)
        }
    }
}
