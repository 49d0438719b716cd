//! The boxes of a trial and their broad phase: a uniform grid over the arena whose cells list
//! the boxes centred in them, kept up to date as boxes are pushed. Sensing and motion ask for
//! the boxes near one point and never scan them all, so that a room of a hundred boxes costs a
//! step about what a room of three does.
//!
//! Each cell's boxes form a linked list threaded through one array (a head per cell, a next per
//! box), so that moving a box between cells allocates nothing. The order in which a query
//! visits boxes is therefore not their order in the world file: every caller must give a result
//! that does not depend on it (a minimum, with ties broken by the box's index).

use crate::sim::geometry::{grid_cell, Point};
use crate::sim::world::World;

/// No box: the end of a cell's list.
const NONE: u32 = u32::MAX;

/// The most cells along the arena's longer side. A huge arena gets larger cells rather than a
/// grid whose clearing at every trial's start would cost more than the boxes it sorts.
const MAX_SIDE_CELLS: usize = 256;

#[derive(Debug, Clone, Default)]
pub struct Boxes {
    centers: Vec<Point>,
    cell: f32,
    columns: usize,
    rows: usize,
    /// The first box of each cell's list.
    heads: Vec<u32>,
    /// The next box in the same cell's list.
    next: Vec<u32>,
    /// The cell each box is listed in.
    cell_of: Vec<u32>,
    /// Scratch space for [`Boxes::near_in_order`], kept so that a step allocates nothing.
    found: Vec<u32>,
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
        self.heads.clear();
        self.heads.resize(self.columns * self.rows, NONE);
        self.centers.clear();
        self.centers.extend_from_slice(&world.box_starts);
        self.next.clear();
        self.next.resize(self.centers.len(), NONE);
        self.cell_of.clear();
        self.cell_of.resize(self.centers.len(), 0);
        for index in 0..self.centers.len() {
            self.list(index);
        }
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

    /// Moves one box to `center`, keeping its cell's list right.
    pub(crate) fn move_to(&mut self, index: usize, center: Point) {
        self.centers[index] = center;
        let cell = self.cell_index(center);
        if cell != self.cell_of[index] {
            self.unlist(index);
            self.list(index);
        }
    }

    /// Calls `visit` with the index of every box whose centre lies within `reach` of `point` in
    /// both coordinates, and maybe with some farther ones; never twice with one box.
    pub(crate) fn near(&self, point: Point, reach: f32, mut visit: impl FnMut(usize, Point)) {
        let (first_column, last_column) = self.span(point.x - reach, point.x + reach, self.columns);
        let (first_row, last_row) = self.span(point.y - reach, point.y + reach, self.rows);
        for row in first_row..=last_row {
            for column in first_column..=last_column {
                let mut index = self.heads[row * self.columns + column];
                while index != NONE {
                    visit(index as usize, self.centers[index as usize]);
                    index = self.next[index as usize];
                }
            }
        }
    }

    /// [`Boxes::near`] in the boxes' own order, for a caller whose result depends on the order
    /// (a push shortens its limit as it meets boxes, and a contact just past the shortened limit
    /// is then not counted).
    pub(crate) fn near_in_order(&mut self, point: Point, reach: f32, mut visit: impl FnMut(usize, Point)) {
        let mut found = std::mem::take(&mut self.found);
        found.clear();
        self.near(point, reach, |index, _| found.push(index as u32));
        found.sort_unstable();
        for index in &found {
            visit(*index as usize, self.centers[*index as usize]);
        }
        self.found = found;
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

    fn list(&mut self, index: usize) {
        let cell = self.cell_index(self.centers[index]);
        self.cell_of[index] = cell;
        self.next[index] = self.heads[cell as usize];
        self.heads[cell as usize] = index as u32;
    }

    fn unlist(&mut self, index: usize) {
        let cell = self.cell_of[index] as usize;
        let target = index as u32;
        if self.heads[cell] == target {
            self.heads[cell] = self.next[index];
            return;
        }
        let mut at = self.heads[cell];
        while at != NONE {
            let following = self.next[at as usize];
            if following == target {
                self.next[at as usize] = self.next[index];
                return;
            }
            at = following;
        }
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
        }
    }
}
