//! A study's measures by seed, kept in an unnamed scratch file once they outgrow a block, so
//! that a study's memory does not grow with its seeds: a 10,000-seed M97 study's 588 measures
//! are 47 MB of values, which the summary reads back one column at a time.
//!
//! Columns are numbered in the order they are first seen. Values wait in memory until a block's
//! worth has arrived; a block is then appended to the file as every column known so far, each
//! column's values of the block's seeds side by side, so that reading one column costs one read
//! a block. A column first seen after a block was written is undefined (NaN) for its seeds.
//! The file is made in the study's own output directory (where its journal is, so known to be
//! writable and to have room) and removed by the operating system when it is closed, also
//! when the process is killed.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// chosen: a block is written once it holds a mebibyte of values (131,072), so that what waits
/// in memory is bounded whatever the seed count, while reading a column back costs one read of
/// at least a few kilobytes a block for a study of hundreds of measures (M97: 222 seeds a
/// block), and a study of 30 seeds never touches the disk.
pub(crate) const BLOCK_VALUES: usize = 1 << 17;

const VALUE_BYTES: usize = std::mem::size_of::<f64>();

#[derive(Debug)]
pub(crate) struct MeasureStore {
    /// Per experiment and measure, its column's number.
    numbers: BTreeMap<String, BTreeMap<String, usize>>,
    /// The values of every column for the seeds since the last block, each as long as `waiting`.
    pending: Vec<Vec<f64>>,
    waiting: usize,
    blocks: Vec<Block>,
    /// Where the scratch file is made, when the first block is written.
    directory: PathBuf,
    file: Option<Mutex<File>>,
    file_length: u64,
    block_values: usize,
}

/// A block written to the scratch file: `columns` columns of `seeds` values each, from `offset`.
#[derive(Debug, Clone, Copy)]
struct Block {
    seeds: usize,
    columns: usize,
    offset: u64,
}

impl MeasureStore {
    /// An empty store whose scratch file, if it needs one, is made in `directory`.
    pub(crate) fn new(directory: &Path) -> MeasureStore {
        MeasureStore::with_block(directory, BLOCK_VALUES)
    }

    /// As `new`, writing a block once it holds `block_values` values (tests use small blocks).
    pub(crate) fn with_block(directory: &Path, block_values: usize) -> MeasureStore {
        MeasureStore {
            numbers: BTreeMap::new(),
            pending: Vec::new(),
            waiting: 0,
            blocks: Vec::new(),
            directory: directory.to_path_buf(),
            file: None,
            file_length: 0,
            block_values: block_values.max(1),
        }
    }

    /// How many seeds each column holds.
    pub(crate) fn seeds(&self) -> usize {
        self.blocks.iter().map(|block| block.seeds).sum::<usize>() + self.waiting
    }

    /// Appends `seeds` seeds: per experiment and measure, each seed's value (`None` or a value
    /// that is not finite where it is undefined). A column absent here is undefined for them.
    pub(crate) fn add(
        &mut self,
        seeds: usize,
        columns: &BTreeMap<String, BTreeMap<String, Vec<Option<f64>>>>,
    ) -> Result<(), String> {
        for (experiment, measures) in columns {
            for (measure, values) in measures {
                let number = self.number(experiment, measure);
                let column = &mut self.pending[number];
                column.extend(
                    values.iter().take(seeds).map(|value| value.filter(|value| value.is_finite()).unwrap_or(f64::NAN)),
                );
            }
        }
        self.waiting += seeds;
        for column in &mut self.pending {
            column.resize(self.waiting, f64::NAN);
        }
        if self.waiting * self.pending.len() >= self.block_values {
            self.write_block()?;
        }
        Ok(())
    }

    /// The number of a column, made (undefined for the seeds waiting) when first seen.
    fn number(&mut self, experiment: &str, measure: &str) -> usize {
        if let Some(number) = self.numbers.get(experiment).and_then(|measures| measures.get(measure)) {
            return *number;
        }
        let number = self.pending.len();
        self.pending.push(vec![f64::NAN; self.waiting]);
        self.numbers.entry(experiment.to_string()).or_default().insert(measure.to_string(), number);
        number
    }

    fn write_block(&mut self) -> Result<(), String> {
        let failed = |error: std::io::Error| {
            format!(
                "cannot keep the measures of finished seeds in a scratch file in {}: {error}; free some space there \
                 or run fewer seeds",
                self.directory.display()
            )
        };
        if self.file.is_none() {
            self.file = Some(Mutex::new(tempfile::tempfile_in(&self.directory).map_err(failed)?));
        }
        let mut bytes = Vec::with_capacity(self.waiting * self.pending.len() * VALUE_BYTES);
        for value in self.pending.iter().flatten() {
            bytes.extend_from_slice(&value.to_le_bytes());
        }
        let offset = self.file_length;
        if let Some(file) = &self.file {
            let mut file = lock(file);
            file.seek(SeekFrom::Start(offset)).and_then(|_| file.write_all(&bytes)).map_err(failed)?;
        }
        self.file_length += bytes.len() as u64;
        self.blocks.push(Block { seeds: self.waiting, columns: self.pending.len(), offset });
        self.waiting = 0;
        for column in &mut self.pending {
            column.clear();
        }
        Ok(())
    }

    /// The names of the measures of one experiment, in order.
    pub(crate) fn measure_names(&self, experiment: &str) -> Vec<String> {
        self.numbers.get(experiment).map(|measures| measures.keys().cloned().collect()).unwrap_or_default()
    }

    /// One column, every seed's value in the order they were added (NaN where undefined), or
    /// `None` when the experiment never had the measure.
    pub(crate) fn column(&self, experiment: &str, measure: &str) -> Result<Option<Vec<f64>>, String> {
        let Some(number) = self.numbers.get(experiment).and_then(|measures| measures.get(measure)).copied() else {
            return Ok(None);
        };
        let mut values = Vec::with_capacity(self.seeds());
        let mut bytes = Vec::new();
        for block in &self.blocks {
            if number >= block.columns {
                values.resize(values.len() + block.seeds, f64::NAN);
                continue;
            }
            bytes.resize(block.seeds * VALUE_BYTES, 0);
            let offset = block.offset + (number * block.seeds * VALUE_BYTES) as u64;
            if let Some(file) = &self.file {
                let mut file = lock(file);
                file.seek(SeekFrom::Start(offset)).and_then(|_| file.read_exact(&mut bytes)).map_err(|error| {
                    format!(
                        "cannot read back the measures kept in a scratch file in {}: {error}",
                        self.directory.display()
                    )
                })?;
            }
            values.extend(bytes.chunks_exact(VALUE_BYTES).map(|chunk| {
                let mut value = [0; VALUE_BYTES];
                value.copy_from_slice(chunk);
                f64::from_le_bytes(value)
            }));
        }
        values.extend_from_slice(&self.pending[number]);
        Ok(Some(values))
    }
}

/// A mutex's value, also after a thread panicked holding it (a read or write that failed
/// midway leaves the file's blocks as they were: a block is counted only once written).
fn lock(mutex: &Mutex<File>) -> std::sync::MutexGuard<'_, File> {
    mutex.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    type Columns = BTreeMap<String, BTreeMap<String, Vec<Option<f64>>>>;

    fn columns(entries: &[(&str, &str, Vec<Option<f64>>)]) -> Columns {
        let mut columns = Columns::new();
        for (experiment, measure, values) in entries {
            columns.entry(experiment.to_string()).or_default().insert(measure.to_string(), values.clone());
        }
        columns
    }

    /// The same seeds added to a store that writes a block every few values and to one that
    /// never does: every column reads back the same bits, also for columns first seen late.
    #[test]
    fn columns_read_back_the_same_from_blocks_and_from_memory() {
        let directory = tempfile::tempdir().unwrap();
        let mut small = MeasureStore::with_block(directory.path(), 5);
        let mut memory = MeasureStore::with_block(directory.path(), usize::MAX);
        for seed in 0..40u64 {
            let value = |scale: f64| Some((seed as f64 * scale).sin() * 1e6);
            let mut entries =
                vec![("a", "moves", value(1.1)), ("b", "reward", if seed % 3 == 0 { None } else { value(0.3) })];
            if seed >= 17 {
                entries.push(("a", "late", value(2.0)));
            }
            if seed % 5 == 0 {
                entries.push(("b", "sometimes", Some(f64::INFINITY)));
            }
            let batch = columns(&entries.into_iter().map(|(e, m, v)| (e, m, vec![v])).collect::<Vec<_>>());
            small.add(1, &batch).unwrap();
            memory.add(1, &batch).unwrap();
        }
        assert!(small.blocks.len() > 5, "the test must write blocks");
        assert!(memory.blocks.is_empty());
        for (experiment, measure) in [("a", "moves"), ("b", "reward"), ("a", "late"), ("b", "sometimes")] {
            let from_blocks = small.column(experiment, measure).unwrap().unwrap();
            let from_memory = memory.column(experiment, measure).unwrap().unwrap();
            assert_eq!(from_blocks.len(), 40);
            let bits = |values: &[f64]| values.iter().map(|value| value.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&from_blocks), bits(&from_memory), "{experiment} {measure}");
        }
        let late = small.column("a", "late").unwrap().unwrap();
        assert!(late[..17].iter().all(|value| value.is_nan()) && late[17..].iter().all(|value| value.is_finite()));
        let reward = small.column("b", "reward").unwrap().unwrap();
        assert!(reward[0].is_nan() && reward[1] == (0.3f64).sin() * 1e6);
        assert!(small.column("b", "sometimes").unwrap().unwrap().iter().all(|value| value.is_nan()));
        assert_eq!(small.column("a", "never").unwrap(), None);
        assert_eq!(small.measure_names("a"), ["late", "moves"]);
    }

    /// A batch of several seeds at once lands as the same seeds one by one.
    #[test]
    fn a_batch_of_seeds_is_its_seeds_one_by_one() {
        let directory = tempfile::tempdir().unwrap();
        let mut batched = MeasureStore::with_block(directory.path(), 7);
        let mut single = MeasureStore::with_block(directory.path(), 7);
        let values: Vec<Option<f64>> = (0..9).map(|seed| (seed != 4).then_some(seed as f64 + 0.5)).collect();
        batched.add(9, &columns(&[("e", "m", values.clone())])).unwrap();
        for value in &values {
            single.add(1, &columns(&[("e", "m", vec![*value])])).unwrap();
        }
        let read = |store: &MeasureStore| store.column("e", "m").unwrap().unwrap();
        let bits = |values: Vec<f64>| values.into_iter().map(f64::to_bits).collect::<Vec<_>>();
        assert_eq!(bits(read(&batched)), bits(read(&single)));
        assert_eq!(batched.seeds(), 9);
    }

    /// A directory where no file can be made is an error that names it, not a panic.
    #[test]
    fn a_scratch_directory_that_cannot_hold_the_file_is_an_error() {
        let directory = tempfile::tempdir().unwrap();
        let missing = directory.path().join("not-there");
        let mut store = MeasureStore::with_block(&missing, 1);
        let error = store.add(1, &columns(&[("e", "m", vec![Some(1.0)])])).unwrap_err();
        assert!(error.contains("not-there") && error.contains("scratch file"), "{error}");
    }
}
