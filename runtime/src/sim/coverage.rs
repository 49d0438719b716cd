//! The coverage grid: which cells of a fine grid the robot's disk has ever overlapped.

use crate::sim::geometry::{capsule_overlaps, grid_cell, Point};
use parry2d::bounding_volume::Aabb;

#[derive(Debug, Clone, PartialEq)]
pub struct CoverageGrid {
    cell: f32,
    columns: usize,
    rows: usize,
    marked: Vec<u64>,
    covered: u32,
    /// Cells newly marked by the latest sweep, reused from step to step.
    newly: Vec<u32>,
}

impl CoverageGrid {
    pub fn new(width: f32, height: f32, cell: f32) -> CoverageGrid {
        let columns = ((width / cell).ceil() as usize).max(1);
        let rows = ((height / cell).ceil() as usize).max(1);
        CoverageGrid {
            cell,
            columns,
            rows,
            marked: vec![0; (columns * rows).div_ceil(64)],
            covered: 0,
            newly: Vec::new(),
        }
    }

    /// Forgets every mark, keeping the allocation.
    pub(crate) fn clear(&mut self) {
        self.marked.iter_mut().for_each(|word| *word = 0);
        self.covered = 0;
        self.newly.clear();
    }

    /// Marks every cell that a disk of `radius` overlaps while moving from `from` to `to`, and
    /// returns how many of them were not marked before.
    pub(crate) fn sweep(&mut self, from: Point, to: Point, radius: f32) -> u32 {
        self.newly.clear();
        self.sweep_on(from, to, radius)
    }

    /// As [`CoverageGrid::sweep`], adding to the cells the latest sweep marked rather than
    /// starting a new list: the second leg of a path that bends (a slide along a wall).
    pub(crate) fn sweep_on(&mut self, from: Point, to: Point, radius: f32) -> u32 {
        let before = self.newly.len();
        let (low_x, high_x) = (from.x.min(to.x) - radius, from.x.max(to.x) + radius);
        let (low_y, high_y) = (from.y.min(to.y) - radius, from.y.max(to.y) + radius);
        let first_column = grid_cell(low_x, self.cell, self.columns);
        let last_column = grid_cell(high_x, self.cell, self.columns);
        let first_row = grid_cell(low_y, self.cell, self.rows);
        let last_row = grid_cell(high_y, self.cell, self.rows);
        // Half-open ranges: an inclusive range's iterator tests for its end twice a turn.
        for row in first_row..last_row + 1 {
            // Most of a step's rows were swept already: a row whose cells are all marked is
            // skipped word by word, without a test per cell.
            if self.all_marked(row * self.columns + first_column, row * self.columns + last_column) {
                continue;
            }
            for column in first_column..last_column + 1 {
                let index = row * self.columns + column;
                let (word, bit) = (index / 64, 1u64 << (index % 64));
                if self.marked[word] & bit != 0 {
                    continue;
                }
                let cell = Aabb::new(
                    Point::new(column as f32 * self.cell, row as f32 * self.cell),
                    Point::new((column + 1) as f32 * self.cell, (row + 1) as f32 * self.cell),
                );
                if capsule_overlaps(&cell, from, to, radius) {
                    self.marked[word] |= bit;
                    self.covered += 1;
                    self.newly.push(index as u32);
                }
            }
        }
        (self.newly.len() - before) as u32
    }

    /// Whether every cell from index `first` to `last` (inclusive) is marked: the first and last
    /// words under masks, whole words between (a row of a sweep is one or two words, so the
    /// common case is a single masked test, not a loop).
    fn all_marked(&self, first: usize, last: usize) -> bool {
        let (first_word, last_word) = (first / 64, last / 64);
        // Bits from `first % 64` up, and bits up to `last % 64`, of their words.
        let (from_first, to_last) = (u64::MAX << (first % 64), u64::MAX >> (63 - last % 64));
        if first_word == last_word {
            let mask = from_first & to_last;
            return self.marked[first_word] & mask == mask;
        }
        self.marked[first_word] & from_first == from_first
            && self.marked[first_word + 1..last_word].iter().all(|word| *word == u64::MAX)
            && self.marked[last_word] & to_last == to_last
    }

    pub fn covered_cells(&self) -> u32 {
        self.covered
    }

    pub fn covered_area(&self) -> f32 {
        self.covered as f32 * self.cell * self.cell
    }

    pub(crate) fn columns(&self) -> usize {
        self.columns
    }

    /// Forgets which cells the latest sweep marked, for a step that sweeps nothing (a turn).
    pub(crate) fn forget_latest(&mut self) {
        self.newly.clear();
    }

    /// The cells the latest sweep marked, as row-major indices.
    pub(crate) fn newly_covered(&self) -> &[u32] {
        &self.newly
    }
}

impl CoverageGrid {
    /// Marks one cell by index; returns whether it was new. For merging trials into a run.
    pub(crate) fn mark(&mut self, index: u32) -> bool {
        let index = index as usize;
        let (word, bit) = (index / 64, 1u64 << (index % 64));
        match self.marked.get_mut(word) {
            Some(slot) if *slot & bit == 0 => {
                *slot |= bit;
                self.covered += 1;
                true
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod all_marked_tests {
    #[test]
    fn a_run_of_cells_is_all_marked_only_when_each_is() {
        let mut grid = super::CoverageGrid::new(200.0, 10.0, 1.0);
        for index in [3usize, 60, 61, 62, 63, 64, 65, 130] {
            grid.marked[index / 64] |= 1 << (index % 64);
        }
        assert!(grid.all_marked(60, 65) && grid.all_marked(3, 3) && grid.all_marked(130, 130));
        assert!(!grid.all_marked(59, 65) && !grid.all_marked(60, 66) && !grid.all_marked(3, 130));
        for first in 0..200 {
            for last in first..(first + 70).min(2000) {
                let each = (first..=last).all(|index| grid.marked[index / 64] & (1 << (index % 64)) != 0);
                assert_eq!(grid.all_marked(first, last), each, "{first}..={last}");
            }
        }
    }
}
