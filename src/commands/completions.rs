//! `subsume completions SHELL` and `subsume man`: generated from the command-line definitions,
//! so they cannot drift from them.

use clap::CommandFactory;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CompletionsArguments {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

pub fn run(arguments: &CompletionsArguments) -> Result<ExitCode, String> {
    let mut command = crate::cli::Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(arguments.shell, &mut command, "subsume", &mut script);
    crate::output::print_stdout(&String::from_utf8_lossy(&script))?;
    Ok(ExitCode::SUCCESS)
}

pub fn man() -> Result<ExitCode, String> {
    let mut page = Vec::new();
    clap_mangen::Man::new(crate::cli::Cli::command())
        .render(&mut page)
        .map_err(|error| format!("cannot render the man page: {error}"))?;
    crate::output::print_stdout(&String::from_utf8_lossy(&page))?;
    Ok(ExitCode::SUCCESS)
}
