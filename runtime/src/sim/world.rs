//! World files: the static floor map (arena, walls, fixed obstacles, boxes, start pose), read
//! from TOML and checked before anything runs. A broken file is named with the field at fault.

use crate::sim::body::RobotBody;
use crate::sim::generate::{Generator, LayoutSeed, Scene, CHECKED_LAYOUTS, MOST_COVERED};
use crate::sim::geometry::{rectangle, rectangles_overlap, Point, Vector};
use crate::sim::seeding::layout_rng;
use crate::sim::spatial_index::SpatialIndex;
use parry2d::bounding_volume::{Aabb, BoundingVolume};
use parry2d::math::Isometry;
use parry2d::shape::{Ball, Cuboid};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The world file as written. Lengths are in `units`; angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WorldFile {
    pub name: String,
    /// `in`, `ft`, `cm` or `m`; everything is converted to inches on load.
    pub units: Units,
    pub arena: ArenaFile,
    pub start: StartFile,
    /// Side of the coverage grid's square cells.
    pub coverage_cell: f64,
    /// Diameter of the disk that marks coverage cells as the robot passes; the robot's own
    /// body when not given.
    #[serde(default)]
    pub coverage_footprint: Option<f64>,
    /// Side of every (square) box; [MC91]'s boxes are about one cubic foot.
    pub box_size: f64,
    /// How boxes respond to the robot; the default contact model when absent.
    #[serde(default)]
    pub contact: Option<ContactFile>,
    /// Obstacles and boxes drawn from parameters, besides those listed.
    #[serde(default)]
    pub generate: Option<GenerateFile>,
    #[serde(default)]
    pub obstacles: Vec<ObstacleFile>,
    #[serde(default)]
    pub boxes: Vec<BoxFile>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Units {
    In,
    Ft,
    Cm,
    M,
}

impl Units {
    pub(crate) fn inches(self) -> f64 {
        match self {
            Units::In => 1.0,
            Units::Ft => 12.0,
            Units::Cm => 1.0 / 2.54,
            Units::M => 100.0 / 2.54,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ArenaFile {
    pub width: f64,
    pub height: f64,
}

/// The `[generate]` section, in the file's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GenerateFile {
    /// `"per_run"` for a fresh layout from every run's seed, or a whole number: one layout.
    pub layout: LayoutFile,
    #[serde(default)]
    pub obstacles: u32,
    /// Smallest and largest side along x, and along y.
    #[serde(default)]
    pub obstacle_width: Option<[f64; 2]>,
    #[serde(default)]
    pub obstacle_height: Option<[f64; 2]>,
    #[serde(default)]
    pub boxes: u32,
    #[serde(default)]
    pub clearance: Option<f64>,
    #[serde(default)]
    pub start_corner: Option<StartCornerFile>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub(crate) enum LayoutFile {
    Seed(u64),
    Word(PerRunWord),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum PerRunWord {
    PerRun,
}

/// A square around the start position that takes the first `obstacles` generated obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StartCornerFile {
    pub side: f64,
    pub obstacles: u32,
}

/// The `[contact]` section: `model = "slip" | "carried"`, and `friction` for `slip`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ContactFile {
    pub model: ContactModelWord,
    #[serde(default)]
    pub friction: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum ContactModelWord {
    Slip,
    Carried,
}

/// How a pushed box moves. Boxes only translate in both readings ([M97]: "boxes are only
/// allowed to move translationally").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoxContact {
    /// The box moves with the robot along the robot's heading and never slips off it: contact,
    /// once made, is kept for as long as the robot drives forward.
    Carried,
    /// Coulomb contact between the robot's rim and the box. When the heading lies inside the
    /// friction cone around the contact normal (|tangential| <= friction x normal) the box sticks
    /// and moves with the robot; outside it, the box is pushed along the cone's edge, as far
    /// along the normal as the robot advances, and the robot slides along the face, so that it
    /// can lose the box.
    Slip { friction: f32 },
}

/// chosen: friction 0.4 between the robot's bumper and a box, from the middle of the range
/// usually given for plastic on cardboard (about 0.3 to 0.5); it is not fitted to any result.
pub const DEFAULT_FRICTION: f64 = 0.4;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StartFile {
    pub position: [f64; 2],
    /// A heading in degrees, or `"random"`: drawn uniformly from the seed at every reset.
    pub heading: HeadingFile,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub(crate) enum HeadingFile {
    Degrees(f64),
    Random(RandomWord),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum RandomWord {
    Random,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObstacleFile {
    pub center: [f64; 2],
    pub size: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoxFile {
    pub center: [f64; 2],
}

/// A world that failed to load: which file, which field, what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldError {
    pub(crate) file: String,
    pub(crate) field: String,
    pub(crate) message: String,
    /// Line and column (from 1) of the field in the file, where it can be found.
    pub(crate) at: Option<(usize, usize)>,
}

impl std::fmt::Display for WorldError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.at {
            Some((line, column)) => write!(formatter, "{}:{line}:{column}", self.file)?,
            None => write!(formatter, "{}", self.file)?,
        }
        if self.field.is_empty() {
            write!(formatter, ": {}", self.message)
        } else {
            write!(formatter, ": field `{}`: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for WorldError {}

/// The start heading of every trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StartHeading {
    Fixed(f32),
    Random,
}

/// The most cells of a coverage grid: 128 KB of marks, and a bound on what a trace lists per
/// trial (a cell is listed once, when first covered).
pub const MAX_COVERAGE_CELLS: usize = 1_000_000;

/// The static part of a simulation, in inches: what never moves. Built once, shared by every
/// trial and every thread.
#[derive(Debug, Clone)]
pub struct World {
    pub name: String,
    pub width: f32,
    pub height: f32,
    /// Walls first (four, just outside the arena), then the fixed obstacles of the file.
    pub statics: Vec<Aabb>,
    pub(crate) wall_count: usize,
    pub start_position: Point,
    pub start_heading: StartHeading,
    pub box_size: f32,
    pub box_starts: Vec<Point>,
    pub coverage_cell: f32,
    /// Radius of the disk that marks coverage cells, inches. chosen: the robot's body by default.
    /// [M97] marked the pixels under the robot's on-screen image, which its captions say
    /// "appears much bigger than its size really is", but gives no size for it; a world can
    /// set `coverage_footprint` to model a larger image.
    pub coverage_radius: f32,
    /// How pushed boxes move.
    pub contact: BoxContact,
    /// The generator of a layout drawn for every run seed; `None` when the layout is fixed
    /// (listed, or generated once from the file's own seed).
    pub per_run_layout: Option<Generator>,
    /// How far from the robot's centre a static can matter to one step, for the broad phase.
    pub(crate) influence: f32,
    pub(crate) robot_radius: f32,
    /// Which statics can matter near each point, for the step loop.
    pub(crate) index: SpatialIndex,
}

impl World {
    /// Reads a world file from disk.
    pub fn load(path: &Path, body: &RobotBody) -> Result<World, WorldError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| WorldError {
            file: file.clone(),
            field: String::new(),
            message: error.to_string(),
            at: None,
        })?;
        World::from_toml(&file, &text, body)
    }

    /// Parses and checks a world. `file` names the source in errors.
    pub fn from_toml(file: &str, text: &str, body: &RobotBody) -> Result<World, WorldError> {
        let parsed: WorldFile = toml::from_str(text).map_err(|error| {
            let message = plain_message(error.message());
            // A missing field is reported at its table, named as the field that is missing.
            let missing = message.strip_prefix("missing field `").and_then(|rest| rest.split('`').next());
            let field = match (error.span(), missing) {
                (Some(span), Some(name)) => {
                    // The span covers the table that lacks the field: name it from its header.
                    let rest = text.get(span.start..).unwrap_or_default().trim_start();
                    match rest.strip_prefix('[').map(|header| header.trim_start_matches('[')) {
                        Some(header) => {
                            format!("{}.{name}", header.split(']').next().unwrap_or_default().trim())
                        }
                        None => name.to_string(),
                    }
                }
                (Some(span), None) => field_at(text, span.start),
                (None, _) => String::new(),
            };
            WorldError {
                file: file.to_string(),
                field,
                message,
                at: error.span().map(|span| line_column(text, span.start)),
            }
        })?;
        World::from_file(file, &parsed, body).map_err(|mut error| {
            error.at = locate(text, &error.field);
            error
        })
    }

    /// Checks a world given as a TOML document (a world file with `--set world.KEY=VALUE`
    /// edits applied). `file` names the source in errors.
    pub(crate) fn from_document(file: &str, document: toml::Table, body: &RobotBody) -> Result<World, WorldError> {
        let parsed: WorldFile = document.try_into().map_err(|error: toml::de::Error| WorldError {
            file: file.to_string(),
            field: String::new(),
            message: plain_message(error.message()),
            at: None,
        })?;
        World::from_file(file, &parsed, body)
    }

    pub(crate) fn from_file(file: &str, world: &WorldFile, body: &RobotBody) -> Result<World, WorldError> {
        let fail = |field: String, message: String| WorldError { file: file.to_string(), field, message, at: None };
        let scale = world.units.inches();
        // Lengths are used as f32 inches: from a hundredth of an inch (the skin kept between
        // surfaces) to 1e6 in, so that none rounds to zero or overflows.
        let positive = |field: &str, value: f64| -> Result<f32, WorldError> {
            if value.is_finite() && value * scale >= 0.01 && value * scale < 1e6 {
                Ok((value * scale) as f32)
            } else {
                Err(fail(field.to_string(), format!("expected a length from 0.01 in to 1e6 in, found {value}")))
            }
        };
        let coordinate = |field: &str, value: f64| -> Result<f32, WorldError> {
            if value.is_finite() && value.abs() * scale < 1e6 {
                Ok((value * scale) as f32)
            } else {
                Err(fail(field.to_string(), format!("expected a finite coordinate, found {value}")))
            }
        };
        let width = positive("arena.width", world.arena.width)?;
        let height = positive("arena.height", world.arena.height)?;
        let coverage_cell = positive("coverage_cell", world.coverage_cell)?;
        if (f64::from(width) / f64::from(coverage_cell)).ceil() * (f64::from(height) / f64::from(coverage_cell)).ceil()
            > MAX_COVERAGE_CELLS as f64
        {
            return Err(fail(
                "coverage_cell".into(),
                format!(
                    "the coverage grid would have more than {MAX_COVERAGE_CELLS} cells; use cells of at least {:.2} in",
                    (f64::from(width) * f64::from(height) / MAX_COVERAGE_CELLS as f64).sqrt() / scale
                ),
            ));
        }
        let box_size = positive("box_size", world.box_size)?;
        let coverage_radius = match world.coverage_footprint {
            Some(diameter) => positive("coverage_footprint", diameter)? / 2.0,
            None => body.radius,
        };
        let contact = match &world.contact {
            // chosen: `slip` is the default reading. [M97] designs ALIGN for the moment the robot
            // "should lose contact with the box" and reports ALIGN active 5% of the time; under
            // `carried` contact is never lost and ALIGN is dead (0.02% of moves). [MC91]'s boxes
            // also slip off a robot that does not push through their centre; [M97]'s boxes only
            // translate, so the box translates here.
            None => BoxContact::Slip { friction: DEFAULT_FRICTION as f32 },
            Some(ContactFile { model: ContactModelWord::Carried, friction: None }) => BoxContact::Carried,
            Some(ContactFile { model: ContactModelWord::Carried, friction: Some(_) }) => {
                return Err(fail(
                    "contact.friction".into(),
                    "friction applies to `model = \"slip\"` only; remove it or choose `slip`".into(),
                ))
            }
            Some(ContactFile { model: ContactModelWord::Slip, friction }) => {
                let friction = friction.unwrap_or(DEFAULT_FRICTION);
                if !(friction.is_finite() && (0.0..=100.0).contains(&friction)) {
                    return Err(fail(
                        "contact.friction".into(),
                        format!("expected a friction coefficient from 0 to 100, found {friction}"),
                    ));
                }
                BoxContact::Slip { friction: friction as f32 }
            }
        };
        let arena = Aabb::new(Point::origin(), Point::new(width, height));
        let thickness = 12.0;
        let mut statics = vec![
            Aabb::new(Point::new(-thickness, -thickness), Point::new(0.0, height + thickness)),
            Aabb::new(Point::new(width, -thickness), Point::new(width + thickness, height + thickness)),
            Aabb::new(Point::new(0.0, -thickness), Point::new(width, 0.0)),
            Aabb::new(Point::new(0.0, height), Point::new(width, height + thickness)),
        ];
        let wall_count = statics.len();
        for (index, obstacle) in world.obstacles.iter().enumerate() {
            let field = format!("obstacles[{index}]");
            let center = Point::new(
                coordinate(&format!("{field}.center"), obstacle.center[0])?,
                coordinate(&format!("{field}.center"), obstacle.center[1])?,
            );
            let size = Vector::new(
                positive(&format!("{field}.size"), obstacle.size[0])?,
                positive(&format!("{field}.size"), obstacle.size[1])?,
            );
            let shape = rectangle(center, size);
            if !arena.intersects(&shape) {
                return Err(fail(format!("{field}.center"), "the obstacle lies wholly outside the arena".into()));
            }
            statics.push(shape);
        }
        let start_position = Point::new(
            coordinate("start.position", world.start.position[0])?,
            coordinate("start.position", world.start.position[1])?,
        );
        let start_heading = match world.start.heading {
            HeadingFile::Degrees(degrees) if (-360.0..=360.0).contains(&degrees) => {
                StartHeading::Fixed((degrees as f32).to_radians())
            }
            HeadingFile::Degrees(degrees) => {
                return Err(fail(
                    "start.heading".into(),
                    format!("expected degrees from -360 to 360, or \"random\", found {degrees}"),
                ))
            }
            HeadingFile::Random(_) => StartHeading::Random,
        };
        let robot = Ball::new(body.radius);
        let robot_pose = Isometry::translation(start_position.x, start_position.y);
        let inside = |aabb: &Aabb| arena.contains(aabb);
        let robot_box =
            Aabb::new(start_position - Vector::repeat(body.radius), start_position + Vector::repeat(body.radius));
        if !inside(&robot_box) {
            return Err(fail("start.position".into(), "the robot's disk does not fit inside the arena there".into()));
        }
        for (index, obstacle) in statics.iter().enumerate().skip(wall_count) {
            if overlaps_disk(obstacle, &robot, &robot_pose) {
                return Err(fail(
                    "start.position".into(),
                    format!("the robot's disk at the start overlaps obstacles[{}]", index - wall_count),
                ));
            }
        }
        let mut box_starts = Vec::with_capacity(world.boxes.len());
        let mut box_shapes: Vec<Aabb> = Vec::with_capacity(world.boxes.len());
        for (index, placed) in world.boxes.iter().enumerate() {
            let field = format!("boxes[{index}].center");
            let center = Point::new(coordinate(&field, placed.center[0])?, coordinate(&field, placed.center[1])?);
            let shape = rectangle(center, Vector::repeat(box_size));
            if !inside(&shape) {
                return Err(fail(field, "the box does not fit inside the arena there".into()));
            }
            if let Some(obstacle) =
                statics.iter().skip(wall_count).position(|obstacle| rectangles_overlap(obstacle, &shape))
            {
                return Err(fail(field, format!("the box overlaps obstacles[{obstacle}]")));
            }
            if let Some(other) = box_shapes.iter().position(|other| rectangles_overlap(other, &shape)) {
                return Err(fail(field, format!("the box overlaps boxes[{other}]")));
            }
            if overlaps_disk(&shape, &robot, &robot_pose) {
                return Err(fail(field, "the box overlaps the robot's start position".into()));
            }
            box_shapes.push(shape);
            box_starts.push(center);
        }
        let generator = match &world.generate {
            None => None,
            Some(generate) => {
                Some(generator_of(generate, scale, (width, height), start_position, box_size, body, &fail)?)
            }
        };
        let per_run_layout = match &generator {
            Some(generator) if generator.layout == LayoutSeed::PerRun => Some(generator.clone()),
            _ => None,
        };
        let mut world = World {
            name: world.name.clone(),
            width,
            height,
            statics,
            wall_count,
            start_position,
            start_heading,
            box_size,
            box_starts,
            coverage_cell,
            coverage_radius,
            contact,
            per_run_layout,
            influence: body.influence(box_size),
            robot_radius: body.radius,
            index: SpatialIndex::default(),
        };
        if let Some(generator) = &generator {
            // A generator that cannot place its items fails here, not in a run: a fixed layout
            // is drawn now, and a per-run one for its first seeds.
            let seeds = match generator.layout {
                LayoutSeed::Fixed(seed) => seed..=seed,
                LayoutSeed::PerRun => 1..=CHECKED_LAYOUTS,
            };
            for seed in seeds {
                let mut checked = world.clone();
                let missing = checked.generate(generator, seed);
                if missing > 0 {
                    return Err(fail(
                        "generate".into(),
                        format!(
                            "{missing} generated items found no place in the layout of seed {seed}; lower \
                             `generate.obstacles` or `generate.boxes`, or widen the arena"
                        ),
                    ));
                }
                if generator.layout != LayoutSeed::PerRun {
                    world = checked;
                }
            }
        }
        world.index = SpatialIndex::build(&world.statics, world.width, world.height, world.influence);
        Ok(world)
    }

    /// Adds a generated layout to this world's own items; returns how many could not be placed.
    fn generate(&mut self, generator: &Generator, seed: u64) -> u32 {
        let scene = Scene {
            width: self.width,
            height: self.height,
            start: self.start_position,
            robot_radius: self.robot_radius,
            box_size: self.box_size,
            statics: &mut self.statics,
            walls: self.wall_count,
            boxes: &mut self.box_starts,
        };
        let missing = generator.place(scene, &mut layout_rng(seed));
        self.index = SpatialIndex::build(&self.statics, self.width, self.height, self.influence);
        missing
    }

    /// The world a run with `seed` takes place in: this one, or, for a per-run layout, this
    /// one's own items with the layout drawn for the seed (the same for every architecture).
    pub fn for_run(&self, seed: u64) -> std::borrow::Cow<'_, World> {
        match &self.per_run_layout {
            None => std::borrow::Cow::Borrowed(self),
            Some(generator) => {
                let mut world = self.clone();
                world.per_run_layout = None;
                world.generate(generator, seed);
                std::borrow::Cow::Owned(world)
            }
        }
    }

    /// The fixed obstacles of the file, without the walls.
    pub fn obstacles(&self) -> &[Aabb] {
        &self.statics[self.wall_count..]
    }

    pub fn box_shape(&self, center: Point) -> Aabb {
        rectangle(center, Vector::repeat(self.box_size))
    }
}

/// Checks a `[generate]` section and converts it to inches.
fn generator_of(
    generate: &GenerateFile,
    scale: f64,
    (width, height): (f32, f32),
    start: Point,
    box_size: f32,
    body: &RobotBody,
    fail: &dyn Fn(String, String) -> WorldError,
) -> Result<Generator, WorldError> {
    let range = |field: &str, value: Option<[f64; 2]>| -> Result<(f32, f32), WorldError> {
        let Some([low, high]) = value else {
            return if generate.obstacles == 0 {
                Ok((1.0, 1.0))
            } else {
                Err(fail(format!("generate.{field}"), "give the smallest and largest side, as [low, high]".into()))
            };
        };
        if low.is_finite() && high.is_finite() && low * scale >= 0.01 && low <= high && high * scale < 1e6 {
            Ok(((low * scale) as f32, (high * scale) as f32))
        } else {
            Err(fail(format!("generate.{field}"), format!("expected 0 < low <= high, found [{low}, {high}]")))
        }
    };
    // chosen: by default generated items keep the robot's diameter apart, so that the robot can
    // pass between any two of them and every box can be reached.
    let clearance = match generate.clearance {
        None => 2.0 * body.radius,
        Some(clearance) if clearance.is_finite() && clearance >= 0.0 && clearance * scale < 1e6 => {
            (clearance * scale) as f32
        }
        Some(clearance) => {
            return Err(fail("generate.clearance".into(), format!("expected a length of 0 or more, found {clearance}")))
        }
    };
    let start_corner = match &generate.start_corner {
        None => None,
        Some(corner) => {
            if !(corner.side.is_finite() && corner.side > 0.0 && corner.side * scale < 1e6) {
                return Err(fail(
                    "generate.start_corner.side".into(),
                    format!("expected a positive length, found {}", corner.side),
                ));
            }
            if corner.obstacles > generate.obstacles {
                return Err(fail(
                    "generate.start_corner.obstacles".into(),
                    format!("{} corner obstacles, but only {} obstacles in all", corner.obstacles, generate.obstacles),
                ));
            }
            Some(((corner.side * scale) as f32, corner.obstacles))
        }
    };
    let generator = Generator {
        layout: match generate.layout {
            LayoutFile::Seed(seed) => LayoutSeed::Fixed(seed),
            LayoutFile::Word(PerRunWord::PerRun) => LayoutSeed::PerRun,
        },
        obstacles: generate.obstacles,
        obstacle_width: range("obstacle_width", generate.obstacle_width)?,
        obstacle_height: range("obstacle_height", generate.obstacle_height)?,
        boxes: generate.boxes,
        clearance,
        start_corner,
    };
    let coverage = generator.coverage(width * height, box_size);
    if coverage > MOST_COVERED {
        return Err(fail(
            "generate".into(),
            format!(
                "the generated items with their clearance would take {:.0}% of the arena, more than the {:.0}% \
                 that can be placed reliably; lower `generate.obstacles`, `generate.boxes`, the obstacle sizes \
                 or `generate.clearance`",
                100.0 * coverage,
                100.0 * MOST_COVERED
            ),
        ));
    }
    if let Some((side, count)) = start_corner {
        let corner = Generator { obstacles: count, boxes: 0, ..generator.clone() };
        // The corner is the square of this side centred on the start, as far as it lies in the arena.
        let span = |center: f32, limit: f32| (center + side / 2.0).min(limit) - (center - side / 2.0).max(0.0);
        let corner_area = span(start.x, width) * span(start.y, height);
        if corner.coverage(corner_area, box_size) > MOST_COVERED {
            return Err(fail(
                "generate.start_corner".into(),
                format!(
                    "{count} obstacles cannot be placed reliably in a corner of side {side} in; widen it or lower the count"
                ),
            ));
        }
    }
    Ok(generator)
}

/// Parry's exact disk-against-cuboid test, used where correctness matters more than speed.
pub(crate) fn overlaps_disk(rectangle: &Aabb, disk: &Ball, disk_pose: &Isometry<f32>) -> bool {
    let half = rectangle.half_extents();
    let center = rectangle.center();
    // Shrunk by a ten-thousandth of an inch so that touching is not overlapping.
    let cuboid = Cuboid::new(half.map(|h| (h - 1e-4).max(h * 0.5)));
    let pose = Isometry::translation(center.x, center.y);
    parry2d::query::intersection_test(disk_pose, disk, &pose, &cuboid).unwrap_or(false)
}

/// serde's words for the two untagged choices of a world file, said as the file's author would.
fn plain_message(message: &str) -> String {
    if message.contains("untagged enum HeadingFile") {
        "expected degrees from -360 to 360, or \"random\"".into()
    } else if message.contains("untagged enum LayoutFile") {
        "expected a whole number (one layout) or \"per_run\"".into()
    } else {
        message.to_string()
    }
}

/// Line and column (from 1) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |last| last.chars().count()) + 1;
    (line, column)
}

/// Where a field (`arena.width`, `obstacles[2].center`, `coverage_cell`) is written in a
/// world file: the line and column of its key, found by walking the file's tables.
fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    if field.is_empty() {
        return None;
    }
    // `obstacles[2].center` -> table `obstacles`, its third occurrence, key `center`.
    let (table, key) = match field.rsplit_once('.') {
        Some((table, key)) => (table.to_string(), key.to_string()),
        None => (String::new(), field.to_string()),
    };
    let (table_name, wanted) = match table.split_once('[') {
        Some((name, rest)) => (name.to_string(), rest.trim_end_matches(']').parse::<usize>().ok()),
        None => (table.clone(), None),
    };
    let mut current = String::new();
    let mut occurrences: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut current_occurrence = 0;
    for (index, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(header) = trimmed.strip_prefix("[[") {
            current = header.split("]]").next().unwrap_or_default().trim().to_string();
            let count = occurrences.entry(current.clone()).or_insert(0);
            current_occurrence = *count;
            *count += 1;
            continue;
        }
        if let Some(header) = trimmed.strip_prefix('[') {
            current = header.split(']').next().unwrap_or_default().trim().to_string();
            current_occurrence = 0;
            continue;
        }
        let in_table = current == table_name && wanted.is_none_or(|wanted| wanted == current_occurrence);
        let name = trimmed.split('=').next().unwrap_or_default().trim();
        if in_table && name == key && trimmed.contains('=') {
            return Some((index + 1, line.len() - trimmed.len() + 1));
        }
    }
    // A field of a table that is not written (a whole table missing): at the table header.
    None
}

/// The dotted key whose value starts nearest before `offset`, for naming a field in a TOML error.
fn field_at(text: &str, offset: usize) -> String {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let mut table = String::new();
    let mut key = String::new();
    for line in before.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            table = line.trim_matches(|c| c == '[' || c == ']').to_string();
            key.clear();
        } else if let Some((name, _)) = line.split_once('=') {
            key = name.trim().to_string();
        }
    }
    match (table.is_empty(), key.is_empty()) {
        (true, _) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}
