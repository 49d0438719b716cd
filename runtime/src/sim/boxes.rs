//! The boxes of a trial and their broad phase: a uniform grid over the arena, with the boxes
//! kept in the order of their cells (every cell's boxes side by side, the cells row by row), so
//! that the boxes of a row of cells are one run of one array. Sensing and motion ask for the
//! boxes near one point and never scan them all, so that a room of a hundred boxes costs a
//! step about what a room of three does.
//!
//! A query reads each row of the cells it spans as one run (three or four runs, rather than a
//! list per cell: the ends of a dozen short lists were most of what a crowded room's queries
//! cost in mispredicted branches). A box pushed into another cell moves along the array by
//! swapping it across the cells in between, which allocates nothing. The order in which a query
//! visits boxes is therefore not their order in the world file: every caller must give a result
//! that does not depend on it (a minimum, with ties broken by the box's index).

use crate::sim::geometry::{grid_cell, Point};
use crate::sim::world::World;

/// The most cells along the arena's longer side. A huge arena gets larger cells rather than a
/// grid whose clearing at every trial's start would cost more than the boxes it sorts.
const MAX_SIDE_CELLS: usize = 256;

#[derive(Debug, Clone, Default)]
pub struct Boxes {
    centers: Vec<Point>,
    cell: f32,
    columns: usize,
    rows: usize,
    /// `starts[c]..starts[c + 1]` are the slots of cell `c`.
    starts: Vec<u32>,
    /// The boxes in the order of their cells, each slot's box and a copy of its centre, so that
    /// a query reads one array.
    slot_boxes: Vec<u32>,
    slot_centers: Vec<Point>,
    /// Each box's slot and cell.
    slot_of: Vec<u32>,
    cell_of: Vec<u32>,
    /// Scratch space for rebuilding the slots.
    found: Vec<u32>,
    /// Scratch space for [`Boxes::hits_in_order`], kept so that a step allocates nothing.
    hits: Vec<(u32, f32)>,
}

impl Boxes {
    /// The world's boxes at their starts.
    pub(crate) fn at_start(world: &World) -> Boxes {
        let mut boxes = Boxes::default();
        boxes.reset(world);
        boxes
    }

    /// Puts every box back at its start, reusing this set's memory.
    pub(crate) fn reset(&mut self, world: &World) {
        // chosen: cells as wide as the reach of one step (the sonar's, or a push's), so that a
        // query looks at a few cells whatever the arena's size.
        self.cell = world.influence.max(1.0).max((world.width.max(world.height) / MAX_SIDE_CELLS as f32).ceil());
        self.columns = ((world.width / self.cell).ceil() as usize).max(1);
        self.rows = ((world.height / self.cell).ceil() as usize).max(1);
        self.centers.clear();
        self.centers.extend_from_slice(&world.box_starts);
        self.cell_of.clear();
        for index in 0..self.centers.len() {
            let cell = self.cell_index(self.centers[index]);
            self.cell_of.push(cell);
        }
        // A counting sort by cell, each cell's boxes in the world file's order.
        let cells = self.columns * self.rows;
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        for cell in &self.cell_of {
            self.starts[*cell as usize + 1] += 1;
        }
        for cell in 0..cells {
            self.starts[cell + 1] += self.starts[cell];
        }
        self.slot_boxes.clear();
        self.slot_boxes.resize(self.centers.len(), 0);
        self.slot_centers.clear();
        self.slot_centers.resize(self.centers.len(), Point::origin());
        self.slot_of.clear();
        self.slot_of.resize(self.centers.len(), 0);
        // `found` counts each cell's boxes placed so far while the slots fill.
        self.found.clear();
        self.found.resize(cells, 0);
        for index in 0..self.centers.len() {
            let cell = self.cell_of[index] as usize;
            let slot = self.starts[cell] + self.found[cell];
            self.found[cell] += 1;
            self.place(index, slot as usize);
        }
        self.found.clear();
    }

    /// Every box's centre, in the world file's order.
    pub fn centers(&self) -> &[Point] {
        &self.centers
    }

    pub fn len(&self) -> usize {
        self.centers.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centers.is_empty()
    }

    /// Moves one box to `center`, keeping the slots in the order of the cells.
    pub(crate) fn move_to(&mut self, index: usize, center: Point) {
        self.centers[index] = center;
        let (from, to) = (self.cell_of[index] as usize, self.cell_index(center) as usize);
        let mut slot = self.slot_of[index] as usize;
        // Across each cell boundary between the two cells: to the end (or the start) of its
        // cell by a swap, and then past the boundary by moving it by one.
        for cell in from..to {
            let last = self.starts[cell + 1] as usize - 1;
            self.swap_slots(slot, last);
            self.starts[cell + 1] -= 1;
            slot = last;
        }
        for cell in (to + 1..=from).rev() {
            let first = self.starts[cell] as usize;
            self.swap_slots(slot, first);
            self.starts[cell] += 1;
            slot = first;
        }
        self.cell_of[index] = to as u32;
        self.slot_centers[slot] = center;
    }

    /// Calls `visit` with the index of every box whose centre lies within `reach` of `point` in
    /// both coordinates, and maybe with some farther ones; never twice with one box.
    pub(crate) fn near(&self, point: Point, reach: f32, mut visit: impl FnMut(usize, Point)) {
        let (first_column, last_column) = self.span(point.x - reach, point.x + reach, self.columns);
        let (first_row, last_row) = self.span(point.y - reach, point.y + reach, self.rows);
        for row in first_row..=last_row {
            let first = self.starts[row * self.columns + first_column] as usize;
            let end = self.starts[row * self.columns + last_column + 1] as usize;
            for (index, center) in self.slot_boxes[first..end].iter().zip(&self.slot_centers[first..end]) {
                visit(*index as usize, *center);
            }
        }
    }

    /// What `hit` finds for each box near `point` (as [`Boxes::near`] visits them), the boxes
    /// it finds something for in the boxes' own order: for a caller whose result depends on the
    /// order (a push shortens its limit as it meets boxes, and a contact just past the shortened
    /// limit is then not counted). Only the hits are sorted, few or none on most steps, not
    /// every box near.
    pub(crate) fn hits_in_order(
        &mut self,
        point: Point,
        reach: f32,
        mut hit: impl FnMut(usize, Point) -> Option<f32>,
    ) -> &[(u32, f32)] {
        let mut hits = std::mem::take(&mut self.hits);
        hits.clear();
        self.near(point, reach, |index, center| {
            if let Some(found) = hit(index, center) {
                hits.push((index as u32, found));
            }
        });
        hits.sort_unstable_by_key(|(index, _)| *index);
        self.hits = hits;
        &self.hits
    }

    /// The cells from `low` to `high` along one axis, clamped to the grid (a box pushed to the
    /// arena's edge still belongs to the edge cell).
    fn span(&self, low: f32, high: f32, count: usize) -> (usize, usize) {
        (grid_cell(low, self.cell, count), grid_cell(high, self.cell, count))
    }

    fn cell_index(&self, center: Point) -> u32 {
        let column = grid_cell(center.x, self.cell, self.columns);
        let row = grid_cell(center.y, self.cell, self.rows);
        (row * self.columns + column) as u32
    }

    /// Puts box `index` in `slot`.
    fn place(&mut self, index: usize, slot: usize) {
        self.slot_boxes[slot] = index as u32;
        self.slot_centers[slot] = self.centers[index];
        self.slot_of[index] = slot as u32;
    }

    fn swap_slots(&mut self, a: usize, b: usize) {
        self.slot_boxes.swap(a, b);
        self.slot_centers.swap(a, b);
        self.slot_of[self.slot_boxes[a] as usize] = a as u32;
        self.slot_of[self.slot_boxes[b] as usize] = b as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::body::RobotBody;
    use proptest::prelude::*;
    use subsume_dsl::robot::ProfileLibrary;

    fn world_with_boxes(count: usize) -> World {
        let profile = ProfileLibrary::default().find("obelix").unwrap().unwrap();
        let body = RobotBody::from_profile(&profile);
        let mut text = String::from(
            "name = \"boxes\"\nunits = \"in\"\ncoverage_cell = 3.0\nbox_size = 12.0\n[arena]\nwidth = 600.0\n\
             height = 400.0\n[start]\nposition = [20.0, 20.0]\nheading = 0.0\n",
        );
        for index in 0..count {
            let (x, y) = (60.0 + (index % 20) as f32 * 26.0, 60.0 + (index / 20) as f32 * 26.0);
            text.push_str(&format!("[[boxes]]\ncenter = [{x}, {y}]\n"));
        }
        World::from_toml("boxes", &text, &body).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]

        /// After any sequence of moves, a query visits every box within its reach exactly once,
        /// as a scan of all boxes would find them.
        #[test]
        fn queries_find_every_box_a_scan_finds(
            moves in proptest::collection::vec((0usize..100, 0.0f32..600.0, 0.0f32..400.0), 0..60),
            x in -50.0f32..650.0, y in -50.0f32..450.0, reach in 0.0f32..200.0,
        ) {
            let world = world_with_boxes(100);
            let mut boxes = Boxes::at_start(&world);
            for (index, cx, cy) in moves {
                boxes.move_to(index, Point::new(cx, cy));
                // Every slot lies in its box's cell and holds its centre.
                for (slot, box_index) in boxes.slot_boxes.iter().enumerate() {
                    let cell = boxes.cell_of[*box_index as usize] as usize;
                    prop_assert!((boxes.starts[cell]..boxes.starts[cell + 1]).contains(&(slot as u32)));
                    prop_assert_eq!(boxes.slot_of[*box_index as usize] as usize, slot);
                    prop_assert_eq!(boxes.slot_centers[slot], boxes.centers()[*box_index as usize]);
                }
            }
            let point = Point::new(x, y);
            let mut visited = vec![0u32; boxes.len()];
            boxes.near(point, reach, |index, center| {
                assert_eq!(center, boxes.centers()[index]);
                visited[index] += 1;
            });
            for (index, center) in boxes.centers().iter().enumerate() {
                prop_assert!(visited[index] <= 1);
                if (center.x - x).abs() <= reach && (center.y - y).abs() <= reach {
                    prop_assert_eq!(visited[index], 1, "box {} at {:?} missed", index, center);
                }
            }
            // The hits, those of every third box here, come in the boxes' order, each once.
            let expected: Vec<(u32, f32)> = (0..boxes.len())
                .filter(|index| visited[*index] == 1 && index % 3 == 0)
                .map(|index| (index as u32, boxes.centers()[index].x))
                .collect();
            let hits = boxes.hits_in_order(point, reach, |index, center| (index % 3 == 0).then_some(center.x));
            prop_assert_eq!(hits, &expected[..]);
        }
    }
}
