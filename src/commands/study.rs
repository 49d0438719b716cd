//! `subsume study FILE`: run one study file.

use crate::commands::studies::{run_studies, StudyOptions};
use crate::study::file::load_study;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct StudyArguments {
    /// The study file (`.toml`).
    pub file: PathBuf,
    #[command(flatten)]
    pub options: StudyOptions,
}

pub fn run(arguments: &StudyArguments) -> Result<ExitCode, String> {
    let path = arguments.file.to_string_lossy().to_string();
    if !arguments.file.is_file() {
        return Err(format!("cannot read {path}: no such file"));
    }
    run_studies(vec![load_study(Path::new("."), &path)?], &arguments.options, None)
}
