//! `subsume merge PARTS... --out DIR`: combine the partial results of shards into the report
//! that one unsharded run gives.

use crate::commands::reproduce::reproduced_studies;
use crate::commands::studies::{lock_output_directory, write_report, LOCK_FILE};
use crate::commands::studies::{ShardRecord, SHARD_FILE, SHARD_FORMAT};
use crate::study::collect::CollectedRuns;
use crate::study::execute::{fold_journal, Torn};
use crate::study::file::load_study;
use crate::study::robustness::robustness;
use crate::study::summary::summarise_all;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct MergeArguments {
    /// The `runs.jsonl` files the shards wrote.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Where the combined report goes.
    #[arg(long)]
    pub out: PathBuf,
    /// The study files the shards ran (default: the studies `subsume reproduce` runs).
    #[arg(long = "study")]
    pub studies: Vec<PathBuf>,
    /// Replace an existing report in `--out`.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub report: crate::commands::studies::ReportOptions,
    /// Report verdicts without a correction for multiplicity (as the shards' command line
    /// said: by default each study's comparisons are one family under Holm's correction).
    #[arg(long)]
    pub no_correction: bool,
    /// Holm's correction, which is the default now (kept so that older command lines run).
    #[arg(long, hide = true, conflicts_with = "no_correction")]
    pub holm: bool,
    /// Without --study: the readings the reproduce shards ran, as `reproduce --readings` takes them.
    #[arg(long, default_value = "all")]
    pub readings: String,
}

pub fn run(arguments: &MergeArguments) -> Result<ExitCode, String> {
    let (studies, readings) = if arguments.studies.is_empty() {
        let (studies, readings) = reproduced_studies(&arguments.readings)?;
        (studies, Some(readings))
    } else {
        let studies = arguments.studies.iter().map(|path| load_study(path)).collect::<Result<Vec<_>, _>>()?;
        (studies, None)
    };
    // Every part is a shard's journal with its shard.json beside it; together they must be
    // shards 1 to N of one run, each once.
    // Beside the first shard's journal: `--out` may not exist yet, and a shard's directory has
    // held as much.
    let scratch = arguments.parts[0].parent().filter(|parent| !parent.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut runs = CollectedRuns::new(&studies, scratch);
    let mut records: Vec<ShardRecord> = Vec::new();
    for part in &arguments.parts {
        let beside = part.parent().unwrap_or(Path::new(".")).join(SHARD_FILE);
        let text = std::fs::read_to_string(&beside).map_err(|_| {
            format!(
                "{}: no {} beside it, so it is not the journal of a `--shard` run",
                part.display(),
                beside.display()
            )
        })?;
        let record: ShardRecord = serde_json::from_str(&text)
            .ok()
            .filter(|record: &ShardRecord| record.format == SHARD_FORMAT)
            .ok_or_else(|| format!("{}: not a subsume shard record", beside.display()))?;
        if let Some(first) = records.first() {
            if (first.of, first.seeds, first.holm, &first.studies)
                != (record.of, record.seeds, record.holm, &record.studies)
            {
                return Err(format!(
                    "{}: shard {}/{} is of another run than shard {}/{} (shards, seeds, studies or --no-correction differ)",
                    part.display(),
                    record.shard,
                    record.of,
                    first.shard,
                    first.of
                ));
            }
        }
        if records.iter().any(|earlier| earlier.shard == record.shard) {
            return Err(format!("{}: shard {}/{} is given twice", part.display(), record.shard, record.of));
        }
        records.push(record);
        let torn = fold_journal(part, &mut |batch| {
            if studies.iter().any(|study| study.name == batch.study) {
                runs.add(&batch)
            } else {
                Err(if arguments.studies.is_empty() {
                    format!(
                        "the parts hold runs of study `{}`, not of the studies of `reproduce`, which merge takes \
                         without --study; name the study file the shards ran with --study FILE",
                        batch.study
                    )
                } else {
                    format!("the parts hold runs of study `{}`, which was not given with --study", batch.study)
                })
            }
        })?;
        if torn == Torn::LastLine {
            crate::say!(
                "note: {}: its last record was cut short (the shard was interrupted) and is not merged; \
                 resume the shard with --resume to run those seeds again",
                part.display()
            );
        }
    }
    let expected = records.first().map_or(0, |record| record.of);
    let missing: Vec<String> = (1..=expected)
        .filter(|k| !records.iter().any(|record| record.shard == *k))
        .map(|k| format!("{k}/{expected}"))
        .collect();
    if !missing.is_empty() {
        return Err(format!("shards {} are missing; merge needs all {expected}", missing.join(", ")));
    }
    let seeds = records.first().map_or(0, |record| record.seeds);
    arguments.report.replay_seeds.check_within(seeds, "--replay-seeds")?;
    if records.first().is_some_and(|record| record.holm == arguments.no_correction) {
        return Err(
            "the shards were run with a different correction than this merge (--no-correction on one side); give the same"
                .into(),
        );
    }
    // The output folder is taken as `study` and `reproduce` take theirs: a merge and a run
    // writing one folder at once would interleave their files.
    std::fs::create_dir_all(&arguments.out)
        .map_err(|error| format!("cannot create {}: {error}", arguments.out.display()))?;
    let _lock = lock_output_directory(&arguments.out)?;
    if std::fs::read_dir(&arguments.out)
        .map(|entries| entries.flatten().any(|entry| entry.file_name() != LOCK_FILE))
        .unwrap_or(false)
        && !arguments.force
    {
        return Err(format!("{} already holds results; pass --force to replace them", arguments.out.display()));
    }
    let summaries = summarise_all(&studies, seeds, &runs, !arguments.no_correction, None)?;
    let table = readings.filter(|readings| readings.len() > 1).map(|readings| robustness(&readings, &summaries));
    let (studies, summaries): (Vec<_>, Vec<_>) =
        studies.into_iter().zip(summaries).filter(|(study, _)| study.reading.is_default()).unzip();
    write_report(&studies, &summaries, &arguments.out, &arguments.report, table.as_ref())?;
    Ok(ExitCode::SUCCESS)
}
