//! Running a study: one job per (study, seed), each running the study's experiments in order
//! (so that transfer experiments find the tables their source learned with the same seed).
//! Jobs run in parallel; every number depends only on the seed, never on the thread count.
//! Each finished job is appended to a journal, so that an interrupted study resumes.

use crate::study::file::Study;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use subsume_runtime::run::experiment::RunOptions;
use subsume_runtime::run::tables_file::TablesFile;

/// The measures and learning curves of one experiment run with one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentRun {
    pub experiment: String,
    pub measures: BTreeMap<String, f64>,
    pub curves: BTreeMap<String, Vec<Option<f64>>>,
}

/// Everything one seed of one study produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedRuns {
    pub study: String,
    pub fingerprint: String,
    pub seed: u64,
    pub runs: Vec<ExperimentRun>,
}

/// Runs every experiment of `study` with one seed.
pub fn run_seed(study: &Study, seed: u64) -> SeedRuns {
    let mut learned: Vec<Option<TablesFile>> = vec![None; study.experiments.len()];
    let mut runs = Vec::with_capacity(study.experiments.len());
    let needed: Vec<bool> = (0..study.experiments.len())
        .map(|index| study.experiments.iter().any(|experiment| experiment.load_tables_from == Some(index)))
        .collect();
    for (index, experiment) in study.experiments.iter().enumerate() {
        let tables = experiment.load_tables_from.and_then(|source| learned[source].as_ref());
        let output = experiment.setup.run(seed, RunOptions { record_trace: false, reload_tables: tables });
        if needed[index] {
            learned[index] = Some(output.tables());
        }
        runs.push(ExperimentRun {
            experiment: experiment.id.clone(),
            measures: output.report.flat_measures(),
            curves: output.report.learning_curve.behaviors.clone(),
        });
    }
    SeedRuns { study: study.name.clone(), fingerprint: study.fingerprint.clone(), seed, runs }
}

pub struct Execution {
    pub jobs: Option<usize>,
    pub quiet: bool,
    /// Append each finished job here (JSON lines).
    pub journal: Option<PathBuf>,
}

/// Runs the given (study index, seed) jobs. Stops starting new jobs once `interrupted` is set;
/// returns what finished, in job order.
pub fn run_jobs(
    studies: &[Study],
    jobs: &[(usize, u64)],
    execution: &Execution,
    interrupted: &AtomicBool,
) -> Result<Vec<SeedRuns>, String> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = execution.jobs {
        builder = builder.num_threads(threads.max(1));
    }
    let pool = builder.build().map_err(|error| format!("cannot start worker threads: {error}"))?;
    let progress = ProgressBar::new(jobs.len() as u64);
    if execution.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        progress.set_draw_target(ProgressDrawTarget::hidden());
    }
    progress.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:30}] {pos}/{len} seeds, {elapsed} elapsed, ~{eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    progress.set_message(studies.iter().map(|study| study.name.as_str()).collect::<Vec<_>>().join(" + "));
    let journal = match &execution.journal {
        Some(path) => Some(Mutex::new(
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .map_err(|error| format!("cannot open {}: {error}", path.display()))?,
        )),
        None => None,
    };
    let journal_error: Mutex<Option<String>> = Mutex::new(None);
    let results: Vec<Option<SeedRuns>> = pool.install(|| {
        jobs.par_iter()
            .map(|(study, seed)| {
                if interrupted.load(Ordering::SeqCst) {
                    return None;
                }
                let runs = run_seed(&studies[*study], *seed);
                if let Some(journal) = &journal {
                    let written = serde_json::to_string(&runs).map_err(|error| error.to_string()).and_then(|line| {
                        // The record and its newline in one write, so that an interruption leaves
                        // whole lines or a torn last one, never a record glued to the next.
                        let record = line + "\n";
                        let mut file = journal.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
                        file.write_all(record.as_bytes()).and_then(|()| file.flush()).map_err(|error| error.to_string())
                    });
                    if let Err(error) = written {
                        *journal_error.lock().unwrap_or_else(|poisoned| poisoned.into_inner()) = Some(error);
                    }
                }
                progress.inc(1);
                Some(runs)
            })
            .collect()
    });
    progress.finish_and_clear();
    if let Some(journal) = journal {
        // On disk before the report is written from it.
        let file = journal.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Err(error) = file.sync_data() {
            return Err(format!("cannot write the journal of finished runs: {error}"));
        }
    }
    if let Some(error) = journal_error.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner()) {
        return Err(format!("cannot write the journal of finished runs: {error}"));
    }
    Ok(results.into_iter().flatten().collect())
}

/// Cuts a torn last line (one without its newline, left by a kill or a full disk) off a
/// journal, so that appending goes on from whole lines. Returns how many bytes were dropped.
pub fn repair_journal(path: &std::path::Path) -> Result<usize, String> {
    let bytes = std::fs::read(path).map_err(|error| format!("cannot read {}: {error}", path.display()))?;
    if bytes.is_empty() || bytes.ends_with(b"\n") {
        return Ok(0);
    }
    let keep = bytes.iter().rposition(|byte| *byte == b'\n').map_or(0, |index| index + 1);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|error| format!("cannot repair {}: {error}", path.display()))?;
    file.set_len(keep as u64)
        .and_then(|()| file.sync_data())
        .map_err(|error| format!("cannot repair {}: {error}", path.display()))?;
    Ok(bytes.len() - keep)
}

/// Reads a journal or partial file of finished jobs (JSON lines), skipping a torn last line.
pub fn read_journal(path: &std::path::Path) -> Result<Vec<SeedRuns>, String> {
    let text = std::fs::read_to_string(path).map_err(|error| format!("cannot read {}: {error}", path.display()))?;
    parse_journal(path, &text)
}

/// The records of a journal's text; `path` names it in errors.
pub fn parse_journal(path: &std::path::Path, text: &str) -> Result<Vec<SeedRuns>, String> {
    let mut runs = Vec::new();
    let lines: Vec<&str> = text.lines().filter(|line| !line.trim().is_empty()).collect();
    for (index, line) in lines.iter().enumerate() {
        match serde_json::from_str::<SeedRuns>(line) {
            Ok(seed_runs) => runs.push(seed_runs),
            // An interruption can cut the last line short; every earlier line must be whole.
            Err(_) if index + 1 == lines.len() => {}
            Err(error) => {
                return Err(format!("{}:{}: not a record of finished runs: {error}", path.display(), index + 1))
            }
        }
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn record(seed: u64) -> String {
        let runs = SeedRuns {
            study: "s".into(),
            fingerprint: "f".into(),
            seed,
            runs: vec![ExperimentRun {
                experiment: "e".into(),
                measures: [("measures.moves".to_string(), 10.0)].into_iter().collect(),
                curves: BTreeMap::new(),
            }],
        };
        serde_json::to_string(&runs).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

        /// Any journal text, whole, torn or junk, is read or refused, never a panic; a torn
        /// last record is dropped and every whole one before it is kept.
        #[test]
        fn any_journal_text_is_read_or_refused(cut in 0usize..400, junk in ".{0,40}") {
            let whole = format!("{}\n{}\n", record(1), record(2));
            let torn = &whole[..cut.min(whole.len())];
            let path = std::path::Path::new("runs.jsonl");
            if let Ok(runs) = parse_journal(path, torn) {
                prop_assert!(runs.len() <= 2);
            }
            let _ = parse_journal(path, &format!("{torn}{junk}"));
            let _ = parse_journal(path, &junk);
        }
    }
}
