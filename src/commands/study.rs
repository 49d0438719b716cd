//! `subsume study FILE`: run one study file.

use crate::commands::studies::{run_studies, StudyOptions};
use crate::study::file::load_study;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct StudyArguments {
    /// The study file (`.toml`), or the bare name of a built-in study (`m97`, `mc91`).
    pub file: PathBuf,
    #[command(flatten)]
    pub options: StudyOptions,
}

pub fn run(arguments: &StudyArguments) -> Result<ExitCode, String> {
    run_studies(vec![load_study(&arguments.file)?], &arguments.options, None)
}
