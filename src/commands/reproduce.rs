//! `subsume reproduce`: the shipped studies of [MC91] and [M97], with every published figure
//! beside ours and every published comparison checked, under the default reading and under
//! every alternative reading of `studies/readings.toml` (the robustness table).

use crate::commands::studies::{run_studies, StudyOptions};
use crate::embedded::{self, READINGS, REPRODUCED_STUDIES};
use crate::study::file::{load_builtin_study_under, Study};
use crate::study::readings::{load_readings, Reading};
use std::path::Path;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ReproduceArguments {
    #[command(flatten)]
    pub options: StudyOptions,
    /// The readings to run besides the default: `all` (every reading of studies/readings.toml),
    /// `none`, or a comma-separated list of reading ids.
    #[arg(long, default_value = "all")]
    pub readings: String,
}

pub fn run(arguments: &ReproduceArguments) -> Result<ExitCode, String> {
    let (studies, readings) = reproduced_studies(&arguments.readings)?;
    run_studies(studies, &arguments.options, Some(&readings))
}

/// The reproduced studies under the readings `choice` names (`all`, `none` or a list of
/// ids): the default reading's first, then each other reading's.
pub fn reproduced_studies(choice: &str) -> Result<(Vec<Study>, Vec<Reading>), String> {
    let (origin, text) = embedded::read_builtin(Path::new(""), READINGS)?;
    let mut readings = load_readings(&origin, &text)?;
    match choice {
        "all" => {}
        "none" => readings.truncate(1),
        list => {
            let wanted: Vec<&str> = list.split(',').map(str::trim).collect();
            let known: Vec<String> = readings.iter().map(|reading| reading.id.clone()).collect();
            if let Some(unknown) = wanted.iter().find(|id| !known.iter().any(|known| known == *id)) {
                let hint = subsume_dsl::suggest::did_you_mean(unknown, known.iter().map(String::as_str))
                    .map_or(String::new(), |hint| format!("; {hint}"));
                return Err(format!("--readings: no reading `{unknown}`{hint} (readings: {})", known.join(", ")));
            }
            let mut index = 0;
            readings.retain(|reading| {
                index += 1;
                index == 1 || wanted.contains(&reading.id.as_str())
            });
        }
    }
    let mut studies = Vec::new();
    for reading in &readings {
        let mut swapped = Vec::new();
        for path in REPRODUCED_STUDIES {
            let study = load_builtin_study_under(path, reading)?;
            swapped.extend(study.worlds_swapped.iter().cloned());
            studies.push(study);
        }
        if let Some(unused) = reading.worlds.keys().find(|world| !swapped.contains(world)) {
            return Err(format!(
                "{}: reading `{}` swaps `{unused}`, which no reproduced study uses",
                origin.describe(),
                reading.id
            ));
        }
    }
    Ok((studies, readings))
}
