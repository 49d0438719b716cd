//! The world generator: a world file's `[generate]` section draws obstacles and boxes from
//! parameters (how many, how large, how far apart, a cluttered corner around the start), so
//! that a study can draw a fresh layout for every seed and sample layout variance instead of
//! freezing one layout in a file. Items are placed by rejection sampling with the same tests
//! the world file's own items must pass, so a generated world is valid by construction.

use crate::sim::geometry::{point_distance, rectangle, Point, Vector};
use parry2d::bounding_volume::{Aabb, BoundingVolume};
use rand::Rng;

/// The most of the arena that generated items may cover, each counted at its mean size grown
/// by the clearance it keeps. Random sequential placement of squares jams at about 55%
/// coverage; kept below this, every item finds a place within [`TRIES`] draws in practice, and
/// a world file is refused unless the layouts of its first [`CHECKED_LAYOUTS`] seeds place
/// every item.
pub(crate) const MOST_COVERED: f64 = 0.45;

/// Per-run layouts checked when a world file is loaded.
pub(crate) const CHECKED_LAYOUTS: u64 = 16;

/// Draws per item before it is given up.
const TRIES: u32 = 20_000;

/// Checked generation parameters, in inches.
#[derive(Debug, Clone, PartialEq)]
pub struct Generator {
    /// A fresh layout per run seed, or one fixed layout from this seed.
    pub layout: LayoutSeed,
    pub obstacles: u32,
    /// Smallest and largest side of an obstacle, along x and along y.
    pub(crate) obstacle_width: (f32, f32),
    pub(crate) obstacle_height: (f32, f32),
    pub boxes: u32,
    /// The least gap between generated items, and between them and the robot's start disk.
    pub(crate) clearance: f32,
    /// A square of this side centred on the start that takes this many of the obstacles.
    pub(crate) start_corner: Option<(f32, u32)>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayoutSeed {
    PerRun,
    Fixed(u64),
}

/// What a generated layout is placed around.
pub(crate) struct Scene<'a> {
    pub(crate) width: f32,
    pub(crate) height: f32,
    pub(crate) start: Point,
    pub(crate) robot_radius: f32,
    pub(crate) box_size: f32,
    /// Walls first (`walls` of them), then obstacles; generated obstacles are appended.
    pub(crate) statics: &'a mut Vec<Aabb>,
    pub(crate) walls: usize,
    pub(crate) boxes: &'a mut Vec<Point>,
}

impl Generator {
    /// Adds this generator's obstacles (the start corner's first) and boxes to `scene`.
    /// Returns how many items could not be placed (zero whenever coverage is within bounds).
    pub(crate) fn place<R: Rng>(&self, scene: Scene, rng: &mut R) -> u32 {
        let mut missing = 0;
        let arena = Aabb::new(Point::origin(), Point::new(scene.width, scene.height));
        let corner_count = self.start_corner.map_or(0, |(_, count)| count);
        for index in 0..self.obstacles {
            let region = match self.start_corner {
                Some((side, _)) if index < corner_count => {
                    let half = Vector::repeat(side / 2.0);
                    Aabb::new(
                        Point::new((scene.start.x - half.x).max(0.0), (scene.start.y - half.y).max(0.0)),
                        Point::new(
                            (scene.start.x + half.x).min(scene.width),
                            (scene.start.y + half.y).min(scene.height),
                        ),
                    )
                }
                _ => arena,
            };
            let placed = (0..TRIES).find_map(|_| {
                let size = Vector::new(
                    rng.random_range(self.obstacle_width.0..=self.obstacle_width.1),
                    rng.random_range(self.obstacle_height.0..=self.obstacle_height.1),
                );
                let center = Point::new(
                    rng.random_range(region.mins.x..=region.maxs.x),
                    rng.random_range(region.mins.y..=region.maxs.y),
                );
                let shape = rectangle(center, size);
                let fits = arena.contains(&shape)
                    && point_distance(&shape, scene.start) >= scene.robot_radius + self.clearance
                    && scene.statics[scene.walls..].iter().all(|other| gap(&shape, other) >= self.clearance)
                    && scene.boxes.iter().all(|center| {
                        gap(&shape, &rectangle(*center, Vector::repeat(scene.box_size))) >= self.clearance
                    });
                fits.then_some(shape)
            });
            match placed {
                Some(shape) => scene.statics.push(shape),
                None => missing += 1,
            }
        }
        let half = scene.box_size / 2.0;
        for _ in 0..self.boxes {
            let placed = (0..TRIES).find_map(|_| {
                let center = Point::new(
                    rng.random_range(half..=(scene.width - half).max(half)),
                    rng.random_range(half..=(scene.height - half).max(half)),
                );
                let shape = rectangle(center, Vector::repeat(scene.box_size));
                let fits = arena.contains(&shape)
                    && point_distance(&shape, scene.start) >= scene.robot_radius + self.clearance
                    && scene.statics[scene.walls..].iter().all(|other| gap(&shape, other) >= self.clearance)
                    && scene
                        .boxes
                        .iter()
                        .all(|other| gap(&shape, &rectangle(*other, Vector::repeat(scene.box_size))) >= self.clearance);
                fits.then_some(center)
            });
            match placed {
                Some(center) => scene.boxes.push(center),
                None => missing += 1,
            }
        }
        missing
    }

    /// The share of an arena of `area` square inches that the generated items take, each at its
    /// mean size grown by the clearance it keeps.
    pub(crate) fn coverage(&self, area: f32, box_size: f32) -> f64 {
        let grown = |side: (f32, f32)| f64::from((side.0 + side.1) / 2.0 + self.clearance);
        let obstacles = f64::from(self.obstacles) * grown(self.obstacle_width) * grown(self.obstacle_height);
        let boxes = f64::from(self.boxes) * f64::from(box_size + self.clearance).powi(2);
        (obstacles + boxes) / f64::from(area)
    }
}

/// The gap between two rectangles (zero when they touch or overlap).
fn gap(a: &Aabb, b: &Aabb) -> f32 {
    let dx = (a.mins.x - b.maxs.x).max(b.mins.x - a.maxs.x).max(0.0);
    let dy = (a.mins.y - b.maxs.y).max(b.mins.y - a.maxs.y).max(0.0);
    if dx > 0.0 && dy > 0.0 {
        (dx * dx + dy * dy).sqrt()
    } else if dx > 0.0 || dy > 0.0 {
        dx.max(dy)
    } else if a.mins.x < b.maxs.x && b.mins.x < a.maxs.x && a.mins.y < b.maxs.y && b.mins.y < a.maxs.y {
        -1.0
    } else {
        0.0
    }
}
