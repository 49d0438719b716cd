//! The broad phase: a uniform grid over the arena that lists, for each cell, every static
//! rectangle within the influence distance of any point of the cell. A step looks up one cell
//! and gets a short slice, with no search and no allocation, whatever the size of the map.

use crate::sim::geometry::Point;
use parry2d::bounding_volume::Aabb;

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
    pub(crate) fn build(statics: &[Aabb], width: f32, height: f32, influence: f32) -> SpatialIndex {
        // chosen: cells of half the influence distance keep each cell's list close to what the
        // robot can actually reach while keeping the table small.
        let cell = (influence / 2.0).max(1.0);
        let columns = ((width / cell).ceil() as usize).max(1);
        let rows = ((height / cell).ceil() as usize).max(1);
        let mut starts = Vec::with_capacity(columns * rows + 1);
        let mut entries = Vec::new();
        for row in 0..rows {
            for column in 0..columns {
                starts.push(entries.len() as u32);
                let mins = Point::new(column as f32 * cell - influence, row as f32 * cell - influence);
                let maxs = Point::new((column + 1) as f32 * cell + influence, (row + 1) as f32 * cell + influence);
                for (index, shape) in statics.iter().enumerate() {
                    if shape.mins.x <= maxs.x
                        && shape.maxs.x >= mins.x
                        && shape.mins.y <= maxs.y
                        && shape.maxs.y >= mins.y
                    {
                        entries.push(index as u32);
                    }
                }
            }
        }
        starts.push(entries.len() as u32);
        SpatialIndex { cell, columns, rows, starts, entries }
    }

    /// Indices of the statics that can matter to a robot centred at `point`.
    pub(crate) fn near(&self, point: Point) -> &[u32] {
        let column = ((point.x / self.cell).floor().max(0.0) as usize).min(self.columns - 1);
        let row = ((point.y / self.cell).floor().max(0.0) as usize).min(self.rows - 1);
        let cell = row * self.columns + column;
        &self.entries[self.starts[cell] as usize..self.starts[cell + 1] as usize]
    }
}
