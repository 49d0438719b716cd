//! `subsume`: compile and run behavior-based robot architectures that learn.

mod commands;
mod inputs;
mod output;
mod pictures;
mod report_text;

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
    /// Run an architecture in a world: trials of moves, learning, measures.
    Run(commands::run::RunArguments),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(arguments) => commands::check::run(&arguments),
        Command::Compile(arguments) => commands::compile::run(&arguments),
        Command::Render(arguments) => commands::render::run(&arguments),
        Command::Run(arguments) => commands::run::run(&arguments),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}
