//! `subsume reproduce`: the shipped studies of [MC91] and [M97], with every published figure
//! beside ours and every published comparison checked.

use crate::commands::studies::{run_studies, StudyOptions};
use crate::embedded::REPRODUCED_STUDIES;
use crate::study::file::load_study;
use std::path::Path;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ReproduceArguments {
    #[command(flatten)]
    pub options: StudyOptions,
}

pub fn run(arguments: &ReproduceArguments) -> Result<ExitCode, String> {
    let studies =
        REPRODUCED_STUDIES.iter().map(|path| load_study(Path::new("."), path)).collect::<Result<Vec<_>, _>>()?;
    run_studies(studies, &arguments.options)
}
