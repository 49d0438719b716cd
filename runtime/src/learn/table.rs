//! Learning tables: Q(key, action), zero until written, in dense or sparse storage with the same
//! results. Each table also remembers which entries have ever changed, for the measures.

use rustc_hash::FxHashMap;

/// The most actions a robot may have; rows are fixed-size so that no write allocates (dense).
pub(crate) const MAX_ACTIONS: usize = 8;

pub(crate) type Row = [f32; MAX_ACTIONS];

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum QTable {
    /// One row per key, allocated up front: `keys * actions` values.
    Dense { actions: usize, values: Vec<f32>, changed: Vec<u64> },
    /// A row only once written, like [M97]'s B+ tree; reads of other keys give zero. A hash map
    /// (rustc's fast hash: keys are table keys, not input an attacker chooses), since nothing
    /// walks the rows in key order but a table file, which sorts them.
    Sparse { actions: usize, rows: FxHashMap<u32, (Row, u8)> },
}

/// [`QTable::nudge`] in a sparse table: a row is made only once a value changes.
#[inline(never)]
fn nudge_sparse(rows: &mut FxHashMap<u32, (Row, u8)>, key: u32, action: usize, target: f32, rate: f32) {
    match rows.get_mut(&key) {
        Some((row, marks)) => {
            let current = row[action];
            let new = current + rate * (target - current);
            if new != current {
                row[action] = new;
                *marks |= 1 << action;
            }
        }
        None => {
            let current = 0.0;
            let new = current + rate * (target - current);
            if new != current {
                let mut row = [0.0; MAX_ACTIONS];
                row[action] = new;
                rows.insert(key, (row, 1 << action));
            }
        }
    }
}

/// One dense entry moved a fraction `rate` of the way to `target`, its change recorded; an
/// index past the table (a key no state has) is ignored.
#[inline]
fn nudge_dense(values: &mut [f32], changed: &mut [u64], index: usize, target: f32, rate: f32) {
    let Some(value) = values.get_mut(index) else { return };
    let new = *value + rate * (target - *value);
    if new != *value {
        *value = new;
        changed[index / 64] |= 1 << (index % 64);
    }
}

impl QTable {
    pub(crate) fn dense(keys: usize, actions: usize) -> QTable {
        QTable::Dense { actions, values: vec![0.0; keys * actions], changed: vec![0; (keys * actions).div_ceil(64)] }
    }

    pub(crate) fn sparse(actions: usize) -> QTable {
        QTable::Sparse { actions, rows: FxHashMap::default() }
    }

    pub(crate) fn actions(&self) -> usize {
        match self {
            QTable::Dense { actions, .. } | QTable::Sparse { actions, .. } => *actions,
        }
    }

    /// A key's row copied into a fixed-size array (zeros past the actions, and for a key with
    /// no row).
    pub(crate) fn row(&self, key: u32) -> Row {
        let mut row = [0.0; MAX_ACTIONS];
        if let Some(stored) = self.stored_row(key) {
            row[..stored.len()].copy_from_slice(stored);
        }
        row
    }

    /// The stored values of a key's row, one per action, without copying them; `None` when the
    /// key has no row (every value zero). The step loop reads rows this way: a copy of a row of
    /// run-time length was a `memcpy` call, several a step.
    #[inline]
    pub(crate) fn stored_row(&self, key: u32) -> Option<&[f32]> {
        match self {
            QTable::Dense { actions, values, .. } => {
                let start = key as usize * actions;
                values.get(start..start + actions)
            }
            QTable::Sparse { actions, rows } => rows.get(&key).map(|(row, _)| &row[..*actions]),
        }
    }

    /// Q(key, action).
    #[inline]
    pub(crate) fn value(&self, key: u32, action: usize) -> f32 {
        self.stored_row(key).map_or(0.0, |row| row[action])
    }

    /// The greatest value of a key's row: zero for a row never written. By comparison rather
    /// than `f32::max`, whose care for NaN cost five instructions a value (six rows a step): no
    /// value is NaN (learning keeps them finite, table files are checked), and the two differ
    /// only in which zero they return of `-0.0` and `0.0`, which changes no value learned.
    #[inline]
    pub(crate) fn best_value(&self, key: u32) -> f32 {
        match self.stored_row(key) {
            Some(row) => row.iter().fold(f32::NEG_INFINITY, |best, value| if *value > best { *value } else { best }),
            None => 0.0,
        }
    }

    /// Moves Q(key, action) a fraction `rate` of the way to `target`, and records a change.
    /// Inlined for the dense table (a call of its own was a third of its cost, six a step);
    /// the sparse table's hash-map work stays out of line.
    #[inline]
    pub(crate) fn nudge(&mut self, key: u32, action: usize, target: f32, rate: f32) {
        match self {
            QTable::Dense { actions, values, changed } => {
                nudge_dense(values, changed, key as usize * *actions + action, target, rate);
            }
            QTable::Sparse { rows, .. } => nudge_sparse(rows, key, action, target, rate),
        }
    }

    /// [`QTable::nudge`] of one action in each of `keys` that `admitted` marks (a bitset over
    /// keys; every key when it is empty), in their order, with the storage looked at once: the
    /// spread nudges a dozen or more keys per update.
    pub(crate) fn nudge_each(&mut self, keys: &[u32], admitted: &[u64], action: usize, target: f32, rate: f32) {
        let admits = |key: u32| {
            admitted.is_empty() || admitted.get(key as usize / 64).is_some_and(|word| word & (1 << (key % 64)) != 0)
        };
        match self {
            // Without admission marks (the common case) the loop tests none.
            QTable::Dense { actions, values, changed } if admitted.is_empty() => {
                for key in keys {
                    nudge_dense(values, changed, *key as usize * *actions + action, target, rate);
                }
            }
            QTable::Dense { actions, values, changed } => {
                for key in keys.iter().filter(|key| admits(**key)) {
                    nudge_dense(values, changed, *key as usize * *actions + action, target, rate);
                }
            }
            QTable::Sparse { rows, .. } => {
                for key in keys.iter().filter(|key| admits(**key)) {
                    nudge_sparse(rows, *key, action, target, rate);
                }
            }
        }
    }

    /// Sets a value as loaded from a file: not a change made by learning.
    pub fn load(&mut self, key: u32, action: usize, value: f32) {
        match self {
            QTable::Dense { actions, values, .. } => {
                if let Some(slot) = values.get_mut(key as usize * *actions + action) {
                    *slot = value;
                }
            }
            QTable::Sparse { rows, .. } => {
                if value != 0.0 || rows.contains_key(&key) {
                    rows.entry(key).or_insert(([0.0; MAX_ACTIONS], 0)).0[action] = value;
                }
            }
        }
    }

    /// Entries learning has changed since the table was made or last had its marks cleared.
    pub(crate) fn entries_changed(&self) -> usize {
        match self {
            QTable::Dense { changed, .. } => changed.iter().map(|word| word.count_ones() as usize).sum(),
            QTable::Sparse { rows, .. } => rows.values().map(|(_, marks)| marks.count_ones() as usize).sum(),
        }
    }

    /// Every row with a non-zero value, in key order: what a table file stores.
    pub(crate) fn nonzero_rows(&self) -> Vec<(u32, Vec<f32>)> {
        let actions = self.actions();
        match self {
            QTable::Dense { values, .. } => values
                .chunks(actions)
                .enumerate()
                .filter(|(_, row)| row.iter().any(|value| *value != 0.0))
                .map(|(key, row)| (key as u32, row.to_vec()))
                .collect(),
            QTable::Sparse { rows, .. } => {
                let mut nonzero: Vec<(u32, Vec<f32>)> = rows
                    .iter()
                    .filter(|(_, (row, _))| row[..actions].iter().any(|value| *value != 0.0))
                    .map(|(key, (row, _))| (*key, row[..actions].to_vec()))
                    .collect();
                nonzero.sort_unstable_by_key(|(key, _)| *key);
                nonzero
            }
        }
    }

    /// Every value back to zero, keeping the change marks (for reloading tables before a
    /// trial: what learning changed in earlier trials still counts as reached).
    pub(crate) fn zero(&mut self) {
        match self {
            QTable::Dense { values, .. } => values.iter_mut().for_each(|value| *value = 0.0),
            QTable::Sparse { rows, .. } => rows.values_mut().for_each(|(row, _)| *row = [0.0; MAX_ACTIONS]),
        }
    }
}
