//! The broad phase: a uniform grid over the arena that lists, for each cell, every static
//! rectangle within the influence distance of any point of the cell. A step looks up one cell
//! and gets a short slice, with no search and no allocation, whatever the size of the map.

use crate::sim::geometry::{grid_cell, Point};
use parry2d::bounding_volume::Aabb;

/// The most cells along the arena's longer side: at most a million cells in all.
const MAX_SIDE_CELLS: usize = 1000;

#[derive(Debug, Clone, Default)]
pub(crate) struct SpatialIndex {
    cell: f32,
    columns: usize,
    rows: usize,
    /// `starts[c]..starts[c + 1]` indexes `entries` for cell `c`.
    starts: Vec<u32>,
    entries: Vec<u32>,
}

impl SpatialIndex {
    /// `influence` is how far from the robot's centre a static can matter to one step.
    ///
    /// Built in time proportional to what it stores: each static is entered into the cells it
    /// can influence (two passes, counting then filling), never by testing every cell against
    /// every static. Each cell's list keeps the statics in their order.
    pub(crate) fn build(statics: &[Aabb], width: f32, height: f32, influence: f32) -> SpatialIndex {
        // chosen: cells of half the influence distance keep each cell's list close to what the
        // robot can actually reach; in a huge arena cells grow so that the grid has at most
        // MAX_CELLS cells, and memory does not grow with empty floor.
        let cell = (influence / 2.0).max(1.0).max((width.max(height) / MAX_SIDE_CELLS as f32).ceil());
        let columns = ((width / cell).ceil() as usize).max(1);
        let rows = ((height / cell).ceil() as usize).max(1);
        // The cells a static can matter to: those whose influence-grown box meets it.
        let span = |low: f32, high: f32, count: usize| -> (usize, usize) {
            let first = ((low - influence) / cell - 1.0).floor().max(0.0) as usize;
            let last = (((high + influence) / cell).floor().max(0.0) as usize).min(count - 1);
            (first.min(count - 1), last)
        };
        let reaches = |shape: &Aabb, column: usize, row: usize| {
            let mins = Point::new(column as f32 * cell - influence, row as f32 * cell - influence);
            let maxs = Point::new((column + 1) as f32 * cell + influence, (row + 1) as f32 * cell + influence);
            shape.mins.x <= maxs.x && shape.maxs.x >= mins.x && shape.mins.y <= maxs.y && shape.maxs.y >= mins.y
        };
        let mut counts = vec![0u32; columns * rows];
        let each_cell = |fill: &mut dyn FnMut(usize, u32)| {
            for (index, shape) in statics.iter().enumerate() {
                let (first_column, last_column) = span(shape.mins.x, shape.maxs.x, columns);
                let (first_row, last_row) = span(shape.mins.y, shape.maxs.y, rows);
                for row in first_row..=last_row {
                    for column in first_column..=last_column {
                        if reaches(shape, column, row) {
                            fill(row * columns + column, index as u32);
                        }
                    }
                }
            }
        };
        each_cell(&mut |cell, _| counts[cell] += 1);
        let mut starts = Vec::with_capacity(columns * rows + 1);
        let mut total = 0u32;
        for count in &counts {
            starts.push(total);
            total += count;
        }
        starts.push(total);
        let mut entries = vec![0u32; total as usize];
        let mut next: Vec<u32> = starts[..columns * rows].to_vec();
        each_cell(&mut |cell, index| {
            entries[next[cell] as usize] = index;
            next[cell] += 1;
        });
        SpatialIndex { cell, columns, rows, starts, entries }
    }

    /// Indices of the statics that can matter to a robot centred at `point`. Inlined into
    /// sensing and the forward move, which ask it every step.
    #[inline]
    pub(crate) fn near(&self, point: Point) -> &[u32] {
        let column = grid_cell(point.x, self.cell, self.columns);
        let row = grid_cell(point.y, self.cell, self.rows);
        let cell = row * self.columns + column;
        &self.entries[self.starts[cell] as usize..self.starts[cell + 1] as usize]
    }
}
