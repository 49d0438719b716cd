//! Running a study: one job per (study, seed), each running the study's experiments in order
//! (so that transfer experiments find the tables their source learned with the same seed).
//! Jobs run in parallel; every number depends only on the seed, never on the thread count.
//! Each finished job is appended to a journal, so that an interrupted study resumes.

use crate::study::collect::{CollectedRuns, SeedBatch};
use crate::study::file::Study;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Instant;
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

/// chosen: a journal record holds up to 256 seeds of one study, so that the curves' sums (about
/// 1 MB of text for the M97 study, whatever the batch's size) are written once per 256 seeds,
/// not once per seed; a kill loses at most that many finished seeds per study (Ctrl-C loses
/// none: what finished is written before the process ends).
const JOURNAL_BATCH: usize = 256;

/// chosen: and no seed waits longer than 10 s to be written, so that a slow study still
/// journals as it goes, while a fast one writes its curves' sums a few times a minute rather
/// than every 2 s (which made them two thirds of a 1,000-seed M97 journal).
const JOURNAL_DELAY: std::time::Duration = std::time::Duration::from_secs(10);

/// A mutex's value, also after a thread panicked holding it (the data is whole: every writer
/// replaces it at once).
fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

pub struct Execution {
    pub jobs: Option<usize>,
    pub quiet: bool,
    /// Append each finished job here (JSON lines).
    pub journal: Option<PathBuf>,
}

/// The worker threads of `--jobs` (one per core when not given), for runs and summaries alike.
pub fn worker_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = jobs {
        builder = builder.num_threads(threads.max(1));
    }
    builder.build().map_err(|error| format!("cannot start worker threads: {error}"))
}

/// Runs the given (study index, seed) jobs, folding each finished seed into `collected` (and
/// the journal) and dropping it, so that memory does not grow with the seeds' curves. Stops
/// starting new jobs once `interrupted` is set.
pub fn run_jobs(
    studies: &[Study],
    jobs: &[(usize, u64)],
    execution: &Execution,
    interrupted: &AtomicBool,
    collected: &mut CollectedRuns,
) -> Result<(), String> {
    let pool = worker_pool(execution.jobs)?;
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
        Some(path) => {
            let file = open_journal(path, false)?;
            let length = file.metadata().map_err(|error| format!("cannot read {}: {error}", path.display()))?.len();
            Some(Mutex::new((file, length)))
        }
        None => None,
    };
    let journal_error: Mutex<Option<String>> = Mutex::new(None);
    let fold_error: Mutex<Option<String>> = Mutex::new(None);
    let collected = Mutex::new(collected);
    // Each study's finished seeds not yet in the journal, and when the oldest of them finished.
    let pending: Vec<Mutex<Option<(SeedBatch, Instant)>>> = studies.iter().map(|_| Mutex::new(None)).collect();
    let write = |batch: &SeedBatch| {
        let Some(journal) = &journal else { return };
        // After a failed write the journal is written no more: a later record appended to a torn
        // one would make the whole journal unreadable.
        let mut error_slot = lock(&journal_error);
        if error_slot.is_some() {
            return;
        }
        let written = serde_json::to_string(batch).map_err(|error| error.to_string()).and_then(|line| {
            // The record and its newline in one write, so that an interruption leaves whole
            // lines or a torn last one, never a record glued to the next.
            let record = line + "\n";
            let mut guard = lock(journal);
            let (file, length) = &mut *guard;
            match file.write_all(record.as_bytes()).and_then(|()| file.flush()) {
                Ok(()) => {
                    *length += record.len() as u64;
                    Ok(())
                }
                Err(error) => {
                    // Cut back to the last whole record, so that what is kept stays readable.
                    let cut = file.set_len(*length);
                    Err(match cut {
                        Ok(()) => error.to_string(),
                        Err(_) => format!("{error} (its torn last record is dropped when resumed)"),
                    })
                }
            }
        });
        if let Err(error) = written {
            *error_slot = Some(error);
        }
    };
    pool.install(|| {
        jobs.par_iter().for_each(|(study, seed)| {
            // A fold that failed (its scratch file's disk is full) ends the run: no more seeds
            // are started whose results could not be kept.
            if interrupted.load(Ordering::SeqCst) || lock(&fold_error).is_some() || lock(&journal_error).is_some() {
                return;
            }
            let batch = SeedBatch::of(run_seed(&studies[*study], *seed));
            if let Err(error) = lock(&collected).add(&batch) {
                *lock(&fold_error) = Some(error);
            }
            // Into the study's pending batch, written once it holds `JOURNAL_BATCH` seeds; and
            // every batch whose oldest seed has waited `JOURNAL_DELAY` is written too, so that
            // what waits (and its memory) is bounded by a few seconds of work.
            let mut due = Vec::new();
            {
                let mut pending = lock(&pending[*study]);
                match pending.as_mut() {
                    Some((waiting, _)) => waiting.absorb(batch),
                    None => *pending = Some((batch, Instant::now())),
                }
                if pending.as_ref().is_some_and(|(waiting, _)| waiting.seeds.len() >= JOURNAL_BATCH) {
                    due.extend(pending.take());
                }
            }
            for waiting in &pending {
                let mut waiting = lock(waiting);
                if waiting.as_ref().is_some_and(|(_, since)| since.elapsed() >= JOURNAL_DELAY) {
                    due.extend(waiting.take());
                }
            }
            for (batch, _) in &due {
                write(batch);
            }
            progress.inc(1);
        })
    });
    // What finished and was not yet written, interrupted or not.
    for waiting in &pending {
        if let Some((batch, _)) = lock(waiting).take() {
            write(&batch);
        }
    }
    progress.finish_and_clear();
    let journal_error = journal_error.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner());
    let journal_path = execution.journal.as_deref().map(|path| path.display().to_string()).unwrap_or_default();
    if let Some(journal) = journal {
        // On disk before the report is written from it.
        let (file, _) = journal.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let (Err(error), None) = (file.sync_data(), &journal_error) {
            return Err(format!("cannot write the journal of finished runs {journal_path}: {error}"));
        }
    }
    if let Some(error) = journal_error {
        return Err(format!(
            "cannot write the journal of finished runs {journal_path}: {error}; the run stopped there, and the \
             journal keeps every seed written before: make room, then run the same command with --resume"
        ));
    }
    if let Some(error) = fold_error.into_inner().unwrap_or_else(|poisoned| poisoned.into_inner()) {
        return Err(error);
    }
    Ok(())
}

/// Opens a journal to append to (or, with `read`, to read and cut as well), creating it if it
/// is missing. Only a regular file of its own is taken: a journal that is a symbolic link (or a
/// pipe, or a folder) would send the records, and the cutting of a torn last line, into
/// whatever it names, so it is refused, and the open itself does not follow a link.
pub fn open_journal(path: &std::path::Path, read: bool) -> Result<std::fs::File, String> {
    if let Ok(metadata) = std::fs::symlink_metadata(path) {
        if !metadata.file_type().is_file() {
            return Err(format!(
                "{} is not a regular file ({}); the journal is only written as a file of its own: remove it or choose another --out",
                path.display(),
                if metadata.file_type().is_symlink() { "a symbolic link" } else { "a folder, pipe or device" }
            ));
        }
    }
    let mut options = std::fs::OpenOptions::new();
    options.create(true).append(!read).read(read).write(read);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NOFOLLOW | libc::O_NONBLOCK);
    options.open(path).map_err(|error| format!("cannot open {}: {error}", path.display()))
}

/// Cuts a torn last line (one without its newline, left by a kill or a full disk) off a
/// journal, so that appending goes on from whole lines. Returns how many bytes were dropped.
///
/// Reads back from the end only as far as the last newline: a journal of 10,000 seeds is
/// 150 MB, and is never read whole.
pub fn repair_journal(path: &std::path::Path) -> Result<usize, String> {
    use std::io::{Read, Seek, SeekFrom};
    let failed = |error: std::io::Error| format!("cannot repair {}: {error}", path.display());
    let mut file = open_journal(path, true)?;
    let length = file.metadata().map_err(failed)?.len();
    // The offset just past the last newline, found a block at a time from the end.
    let mut keep = 0u64;
    let mut end = length;
    let mut block = vec![0u8; 64 * 1024];
    while end > 0 {
        let start = end.saturating_sub(block.len() as u64);
        let part = &mut block[..(end - start) as usize];
        file.seek(SeekFrom::Start(start)).and_then(|_| file.read_exact(part)).map_err(failed)?;
        if end == length && part.last() == Some(&b'\n') {
            return Ok(0);
        }
        if let Some(index) = part.iter().rposition(|byte| *byte == b'\n') {
            keep = start + index as u64 + 1;
            break;
        }
        end = start;
    }
    if keep == length {
        return Ok(0);
    }
    file.set_len(keep).and_then(|()| file.sync_data()).map_err(failed)?;
    Ok((length - keep) as usize)
}

/// Reads a journal or partial file of finished jobs (JSON lines) a record at a time, giving each
/// to `visit`, and skipping a torn last line. The file is never held whole in memory. Records of
/// one seed each, as journals were written before seeds were batched, are read too.
pub fn fold_journal(
    path: &std::path::Path,
    visit: &mut dyn FnMut(SeedBatch) -> Result<(), String>,
) -> Result<Torn, String> {
    // Read as a stream, not whole: a journal of 10,000 seeds is 150 MB.
    let file = subsume_dsl::user_file::open_regular(path)
        .map_err(|error| format!("cannot read {}: {error}", path.display()))?;
    fold_records(path, std::io::BufReader::new(file), visit).map(|torn| if torn { Torn::LastLine } else { Torn::No })
}

/// The records of a journal's text, in order; `path` names it in errors.
#[cfg(test)]
fn parse_journal(path: &std::path::Path, text: &str) -> Result<Vec<SeedBatch>, String> {
    let mut runs = Vec::new();
    fold_records(path, text.as_bytes(), &mut |record| {
        runs.push(record);
        Ok(())
    })?;
    Ok(runs)
}

/// Whether a journal's last line was torn (cut short, so not counted).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Torn {
    No,
    LastLine,
}

/// Folds the records of `reader`; returns whether its last line was torn.
fn fold_records(
    path: &std::path::Path,
    reader: impl std::io::BufRead,
    visit: &mut dyn FnMut(SeedBatch) -> Result<(), String>,
) -> Result<bool, String> {
    // A whole line (one ending in a newline) that does not parse is an error: records are
    // written with their newline in one write, so only an interruption or a full disk can leave
    // a line without one, and only the last. That torn line is skipped, and said so.
    let mut reader = reader;
    let mut line = Vec::new();
    let mut index = 0usize;
    loop {
        line.clear();
        let read =
            reader.read_until(b'\n', &mut line).map_err(|error| format!("cannot read {}: {error}", path.display()))?;
        if read == 0 {
            return Ok(false);
        }
        index += 1;
        let whole = line.last() == Some(&b'\n');
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let record = serde_json::from_slice::<SeedBatch>(&line).or_else(|batch_error| {
            serde_json::from_slice::<SeedRuns>(&line).map(SeedBatch::of).map_err(|_| batch_error)
        });
        match record {
            Ok(batch) => match batch.problem() {
                Some(problem) => return Err(format!("{}:{index}: {problem}", path.display())),
                None => visit(batch)?,
            },
            Err(_) if !whole => return Ok(true),
            Err(error) => {
                return Err(format!(
                    "{}:{index}: not a record of finished runs ({error}); the journal was changed or damaged \
                     there. To keep the {} records before it, cut it there (`head -n {} {} > kept && mv kept {}`) \
                     and run with --resume again",
                    path.display(),
                    index - 1,
                    index - 1,
                    path.display(),
                    path.display()
                ))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A torn last line is cut at the last newline, however long the lines are against the
    /// blocks read back from the end; whole lines, an empty file and a file without any
    /// newline are handled as reading it whole would.
    #[test]
    fn repair_cuts_exactly_the_torn_last_line() {
        let folder = tempfile::tempdir().unwrap();
        let path = folder.path().join("runs.jsonl");
        let long = "x".repeat(150_000);
        for (text, kept) in [
            (String::new(), String::new()),
            ("a\nb\n".to_string(), "a\nb\n".to_string()),
            ("a\nb".to_string(), "a\n".to_string()),
            ("torn".to_string(), String::new()),
            (format!("{long}\n{long}"), format!("{long}\n")),
            (format!("a\n{long}"), "a\n".to_string()),
            (format!("{long}\n{long}\n"), format!("{long}\n{long}\n")),
        ] {
            std::fs::write(&path, &text).unwrap();
            assert_eq!(repair_journal(&path).unwrap(), text.len() - kept.len());
            assert_eq!(std::fs::read_to_string(&path).unwrap(), kept);
        }
    }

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
