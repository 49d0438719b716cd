//! `subsume check FILE...`

use crate::inputs::{compile_file, print_diagnostics};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CheckArguments {
    /// Architecture files (`.arch`).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

pub fn run(arguments: &CheckArguments) -> Result<ExitCode, String> {
    let (mut errors, mut warnings, mut unreadable) = (0usize, 0usize, 0usize);
    for path in &arguments.files {
        match compile_file(path) {
            Ok((source, compiled)) => {
                print_diagnostics(&source, &compiled);
                let file_errors = compiled.diagnostics.iter().filter(|diagnostic| diagnostic.is_error()).count();
                errors += file_errors;
                warnings += compiled.diagnostics.len() - file_errors;
            }
            Err(message) => {
                crate::say!("error: {message}\n");
                unreadable += 1;
            }
        }
    }
    crate::say!(
        "checked {} file{}: {errors} error{}, {warnings} warning{}{}",
        arguments.files.len(),
        plural(arguments.files.len()),
        plural(errors),
        plural(warnings),
        if unreadable > 0 { format!(", {unreadable} unreadable") } else { String::new() }
    );
    Ok(if errors + unreadable > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn plural(count: usize) -> &'static str {
    if count == 1 {
        ""
    } else {
        "s"
    }
}
