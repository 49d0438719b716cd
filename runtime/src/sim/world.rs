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
use serde::{Deserialize, Deserializer, Serialize};
use std::path::Path;
use subsume_dsl::file_problems::{written_number, FieldProblem, FileProblems};
use subsume_dsl::source::SourceFile;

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

    /// The unit as written in a file.
    pub(crate) fn word(self) -> &'static str {
        match self {
            Units::In => "in",
            Units::Ft => "ft",
            Units::Cm => "cm",
            Units::M => "m",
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
    pub obstacle_width: Option<Pair>,
    #[serde(default)]
    pub obstacle_height: Option<Pair>,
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

/// The `[contact]` section: `model = "slip" | "carried"` (`slip` when absent), `friction` for
/// `slip`, and `walls = "stop" | "slide"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ContactFile {
    #[serde(default)]
    pub model: Option<ContactModelWord>,
    #[serde(default)]
    pub friction: Option<f64>,
    #[serde(default)]
    pub walls: Option<WallContact>,
    #[serde(default)]
    pub off_centre: Option<OffCentre>,
}

/// What a push off a box's centre does to the box, under `slip`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OffCentre {
    /// The box drifts sideways, away from the side pushed, as far as quasi-static pushing
    /// moves a uniform square's centre (`motion::off_centre_drift`), without turning.
    ///
    /// chosen: the default. [MC91]: "boxes tend to rotate if they are not pushed with a force
    /// directed through their center of drag. OBELIX has to learn to keep the box centered in its
    /// field of view, by turning whenever the box rotates to one side of the robot"; [M97]'s
    /// ALIGN is there for the moment the robot loses contact with the box while pushing, and its
    /// boxes "are only allowed to move translationally". A box that only translates can still
    /// go to one side of the robot as the turning box would: its centre's sideways motion is
    /// kept, its turn dropped. Nothing in it is fitted: the drift is the mechanics of a uniform
    /// square, with the contact's friction.
    #[default]
    Drift,
    /// The box moves as if pushed through its centre wherever it is pushed: the project's model
    /// before, the reading `no-drift`.
    None,
}

/// What the robot does when a forward move meets a wall or an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallContact {
    /// It stops at the contact, and the move is blocked (STUCK).
    ///
    /// chosen: the default. [MC91]: "it is very likely that it will bump into walls and other
    /// immovable obstacles and become stalled or wedged", and STUCK is the motor current of a
    /// stalled forward move; neither paper has the robot glide along what it meets.
    #[default]
    Stop,
    /// It slides along the face, under the same Coulomb contact as a box (the world's friction
    /// between bumper and surface): met inside the friction cone it stops (STUCK, as `stop`);
    /// outside it, it goes on along the face by `sin - friction x cos` of the angle from the
    /// face's normal per inch of the step left, and is STUCK only if that slide is cut short.
    Slide,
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

/// Two numbers written `[x, y]`: exactly two, so that a slip such as `[1, 2, 3]` is an error
/// rather than a silently dropped value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(transparent)]
pub(crate) struct Pair(pub [f64; 2]);

impl<'de> Deserialize<'de> for Pair {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Pair, D::Error> {
        let values = Vec::<f64>::deserialize(deserializer)?;
        <[f64; 2]>::try_from(values.as_slice()).map(Pair).map_err(|_| {
            serde::de::Error::custom(format!("expected two numbers, [x, y]; found {} numbers", values.len()))
        })
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StartFile {
    pub position: Pair,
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
    pub center: Pair,
    pub size: Pair,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoxFile {
    pub center: Pair,
}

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
    /// The unit the file was written in (`ft`), and inches per unit, for labels and scale bars.
    pub unit_word: &'static str,
    pub unit_inches: f32,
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
    /// What the robot does at a wall or obstacle it meets obliquely.
    pub walls: WallContact,
    /// What a push off a box's centre does (under `slip`).
    pub off_centre: OffCentre,
    /// The friction between the robot's bumper and a wall, for `walls = "slide"`.
    pub wall_friction: f32,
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
    pub fn load(path: &Path, body: &RobotBody) -> Result<World, FileProblems> {
        let file = path.display().to_string();
        let text = subsume_dsl::user_file::read_text(path)
            .map_err(|error| FileProblems::whole_file(&file, format!("cannot read it: {error}")))?;
        World::from_toml(&file, &text, body)
    }

    /// Parses and checks a world, gathering every problem of the file. `file` names the source
    /// in errors.
    pub fn from_toml(file: &str, text: &str, body: &RobotBody) -> Result<World, FileProblems> {
        let source = SourceFile::new(file, text);
        let parsed: WorldFile = toml::from_str(text)
            .map_err(|error| FileProblems::from_toml_error(source.clone(), &error, &plain_message))?;
        World::from_file(&parsed, body).map_err(|problems| FileProblems::new(source, problems))
    }

    /// Checks a world given as a TOML document (a world file with `--set world.KEY=VALUE`
    /// edits applied). `file` names the source in errors, which name fields only.
    pub(crate) fn from_document(file: &str, document: toml::Table, body: &RobotBody) -> Result<World, FileProblems> {
        let source = SourceFile::new(file, "");
        let parsed: WorldFile = document
            .try_into()
            .map_err(|error: toml::de::Error| FileProblems::from_toml_error(source.clone(), &error, &plain_message))?;
        World::from_file(&parsed, body).map_err(|problems| FileProblems::new(source, problems))
    }

    /// Checks a parsed world in three rounds, each reporting every problem it finds: the
    /// numbers one by one, then how the items sit in the arena, then whether a generated
    /// layout can be placed. A round runs only when the one before found nothing, since it
    /// needs the values the earlier one checked.
    pub(crate) fn from_file(world: &WorldFile, body: &RobotBody) -> Result<World, Vec<FieldProblem>> {
        let mut check = Checks { scale: world.units.inches(), problems: Vec::new() };
        // The name is shown in titles, pictures and pages: one line of printable text.
        if world.name.trim().is_empty() || world.name.chars().any(char::is_control) || world.name.chars().count() > 200
        {
            check.fail::<()>("name", "a world's name must be one line of 1 to 200 printable characters");
        }
        let width = check.length("arena.width", world.arena.width);
        let height = check.length("arena.height", world.arena.height);
        let coverage_cell = check.length("coverage_cell", world.coverage_cell);
        let box_size = check.length("box_size", world.box_size);
        let coverage_radius = match world.coverage_footprint {
            Some(diameter) => check.length("coverage_footprint", diameter).map(|diameter| diameter / 2.0),
            None => Some(body.radius),
        };
        let contact = match &world.contact {
            // chosen: `slip` is the default reading. [M97] designs ALIGN for the moment the robot
            // "should lose contact with the box" and reports ALIGN active 5% of the time; under
            // `carried` contact is never lost and ALIGN is dead (0.02% of moves). [MC91]'s boxes
            // also slip off a robot that does not push through their centre; [M97]'s boxes only
            // translate, so the box translates here.
            None | Some(ContactFile { model: None | Some(ContactModelWord::Slip), friction: None, .. }) => {
                Some(BoxContact::Slip { friction: DEFAULT_FRICTION as f32 })
            }
            Some(ContactFile { model: Some(ContactModelWord::Carried), friction: None, .. }) => {
                Some(BoxContact::Carried)
            }
            Some(ContactFile { model: Some(ContactModelWord::Carried), friction: Some(_), .. }) => check
                .fail("contact.friction", "friction applies to `model = \"slip\"` only; remove it or choose `slip`"),
            Some(ContactFile { model: None | Some(ContactModelWord::Slip), friction: Some(friction), .. }) => {
                let friction = *friction;
                if friction.is_finite() && (0.0..=100.0).contains(&friction) {
                    Some(BoxContact::Slip { friction: friction as f32 })
                } else {
                    check.fail(
                        "contact.friction",
                        format!("expected a friction coefficient from 0 to 100, found {}", written_number(friction)),
                    )
                }
            }
        };
        let walls = world.contact.as_ref().and_then(|contact| contact.walls).unwrap_or_default();
        let off_centre = world.contact.as_ref().and_then(|contact| contact.off_centre);
        if off_centre.is_some() && contact == Some(BoxContact::Carried) {
            check.fail::<()>(
                "contact.off_centre",
                "off_centre applies to `model = \"slip\"` only; remove it or choose `slip`",
            );
        }
        let off_centre = off_centre.unwrap_or_default();
        // The same bumper against a wall as against a box (checked above where it is given).
        let wall_friction =
            world.contact.as_ref().and_then(|contact| contact.friction).unwrap_or(DEFAULT_FRICTION) as f32;
        let obstacles: Vec<Option<Aabb>> = world
            .obstacles
            .iter()
            .enumerate()
            .map(|(index, obstacle)| {
                let center = check.point(&format!("obstacles[{index}].center"), &obstacle.center);
                let size = check.size(&format!("obstacles[{index}].size"), &obstacle.size);
                Some(rectangle(center?, size?))
            })
            .collect();
        let start_position = check.point("start.position", &world.start.position);
        let start_heading = match world.start.heading {
            HeadingFile::Degrees(degrees) if (-360.0..=360.0).contains(&degrees) => {
                Some(StartHeading::Fixed((degrees as f32).to_radians()))
            }
            HeadingFile::Degrees(degrees) => check.fail(
                "start.heading",
                format!("expected degrees from -360 to 360, or \"random\", found {}", written_number(degrees)),
            ),
            HeadingFile::Random(_) => Some(StartHeading::Random),
        };
        let box_centers: Vec<Option<Point>> = world
            .boxes
            .iter()
            .enumerate()
            .map(|(index, placed)| check.point(&format!("boxes[{index}].center"), &placed.center))
            .collect();
        let (
            Some(width),
            Some(height),
            Some(coverage_cell),
            Some(box_size),
            Some(coverage_radius),
            Some(contact),
            Some(start_position),
            Some(start_heading),
            Some(obstacles),
            Some(box_centers),
        ) = (
            width,
            height,
            coverage_cell,
            box_size,
            coverage_radius,
            contact,
            start_position,
            start_heading,
            obstacles.into_iter().collect::<Option<Vec<Aabb>>>(),
            box_centers.into_iter().collect::<Option<Vec<Point>>>(),
        )
        else {
            return Err(check.problems);
        };

        // Second round: how the items sit in the arena.
        if (f64::from(width) / f64::from(coverage_cell)).ceil() * (f64::from(height) / f64::from(coverage_cell)).ceil()
            > MAX_COVERAGE_CELLS as f64
        {
            check.fail::<()>(
                "coverage_cell",
                format!(
                    "the coverage grid would have more than {MAX_COVERAGE_CELLS} cells; use cells of at least {:.2} {}",
                    (f64::from(width) * f64::from(height) / MAX_COVERAGE_CELLS as f64).sqrt() / check.scale,
                    world.units.word()
                ),
            );
        }
        let arena = Aabb::new(Point::origin(), Point::new(width, height));
        let thickness = 12.0;
        let mut statics = vec![
            Aabb::new(Point::new(-thickness, -thickness), Point::new(0.0, height + thickness)),
            Aabb::new(Point::new(width, -thickness), Point::new(width + thickness, height + thickness)),
            Aabb::new(Point::new(0.0, -thickness), Point::new(width, 0.0)),
            Aabb::new(Point::new(0.0, height), Point::new(width, height + thickness)),
        ];
        let wall_count = statics.len();
        for (index, shape) in obstacles.iter().enumerate() {
            if !arena.intersects(shape) {
                check.fail::<()>(format!("obstacles[{index}].center"), "the obstacle lies wholly outside the arena");
            }
        }
        statics.extend(obstacles.iter().copied());
        let robot = Ball::new(body.radius);
        let robot_pose = Isometry::translation(start_position.x, start_position.y);
        let robot_box =
            Aabb::new(start_position - Vector::repeat(body.radius), start_position + Vector::repeat(body.radius));
        if !arena.contains(&robot_box) {
            check.fail::<()>("start.position", "the robot's disk does not fit inside the arena there");
        }
        for (index, obstacle) in obstacles.iter().enumerate() {
            if overlaps_disk(obstacle, &robot, &robot_pose) {
                check
                    .fail::<()>("start.position", format!("the robot's disk at the start overlaps obstacles[{index}]"));
            }
        }
        // Each box against the obstacles and the boxes before it, through grids rather than
        // every pair, so that a world of many boxes loads in time proportional to its size (a
        // scan of every pair took 0.14 s for 10,000 boxes, and would take about 14 s for
        // 100,000). Either grid lists, for each box, a superset of what it can overlap, in index
        // order, so the first overlap named is the one a scan would name.
        let obstacle_grid = if box_centers.is_empty() {
            SpatialIndex::default()
        } else {
            SpatialIndex::build(&obstacles, width, height, box_size)
        };
        let mut earlier_boxes = BoxGrid::new(box_size);
        for (index, center) in box_centers.iter().enumerate() {
            let field = format!("boxes[{index}].center");
            let shape = rectangle(*center, Vector::repeat(box_size));
            let overlapped_obstacle = || {
                let mut candidates = obstacle_grid.near(*center).iter().map(|index| *index as usize);
                candidates.find(|obstacle| rectangles_overlap(&obstacles[*obstacle], &shape))
            };
            if !arena.contains(&shape) {
                check.fail::<()>(&field, "the box does not fit inside the arena there");
            } else if let Some(obstacle) = overlapped_obstacle() {
                check.fail::<()>(&field, format!("the box overlaps obstacles[{obstacle}]"));
            } else if let Some(other) = earlier_boxes.first_overlapping(&shape) {
                check.fail::<()>(&field, format!("the box overlaps boxes[{other}]"));
            } else if overlaps_disk(&shape, &robot, &robot_pose) {
                check.fail::<()>(&field, "the box overlaps the robot's start position");
            }
            earlier_boxes.insert(index, shape);
        }
        let generator = world
            .generate
            .as_ref()
            .and_then(|generate| generator_of(generate, &mut check, (width, height), start_position, box_size, body));
        if !check.problems.is_empty() {
            return Err(check.problems);
        }
        let per_run_layout = match &generator {
            Some(generator) if generator.layout == LayoutSeed::PerRun => Some(generator.clone()),
            _ => None,
        };
        let mut world = World {
            name: world.name.clone(),
            width,
            height,
            unit_word: world.units.word(),
            unit_inches: check.scale as f32,
            statics,
            wall_count,
            start_position,
            start_heading,
            box_size,
            box_starts: box_centers,
            coverage_cell,
            coverage_radius,
            contact,
            walls,
            wall_friction,
            off_centre,
            per_run_layout,
            influence: body.influence(box_size),
            robot_radius: body.radius,
            index: SpatialIndex::default(),
        };
        // Third round: a generator that cannot place its items fails here, not in a run: a
        // fixed layout is drawn now, and a per-run one for its first seeds.
        if let Some(generator) = &generator {
            let seeds = match generator.layout {
                LayoutSeed::Fixed(seed) => seed..=seed,
                LayoutSeed::PerRun => 1..=CHECKED_LAYOUTS,
            };
            for seed in seeds {
                let mut checked = world.clone();
                let missing = checked.generate(generator, seed);
                if missing > 0 {
                    check.fail::<()>(
                        "generate",
                        format!(
                            "{missing} generated items found no place in the layout of seed {seed}; lower \
                             `generate.obstacles` or `generate.boxes`, or widen the arena"
                        ),
                    );
                    return Err(check.problems);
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

/// The problems found while a world is checked, and the unit its lengths are converted from.
struct Checks {
    /// Inches per unit of the file.
    scale: f64,
    problems: Vec<FieldProblem>,
}

impl Checks {
    /// Records a problem; returns nothing, so that a check can end in `check.fail(...)`.
    fn fail<T>(&mut self, field: impl Into<String>, message: impl Into<String>) -> Option<T> {
        self.problems.push(FieldProblem::new(field, message));
        None
    }

    /// A length in inches. Lengths are used as f32 inches: from a hundredth of an inch (the
    /// skin kept between surfaces) to 1e6 in, so that none rounds to zero or overflows.
    fn length(&mut self, field: &str, value: f64) -> Option<f32> {
        if value.is_finite() && value * self.scale >= 0.01 && value * self.scale < 1e6 {
            Some((value * self.scale) as f32)
        } else {
            self.fail(field, format!("expected a length from 0.01 in to 1e6 in, found {}", written_number(value)))
        }
    }

    fn coordinate(&mut self, field: &str, value: f64) -> Option<f32> {
        if value.is_finite() && value.abs() * self.scale < 1e6 {
            Some((value * self.scale) as f32)
        } else {
            self.fail(field, format!("expected a finite coordinate within 1e6 in, found {}", written_number(value)))
        }
    }

    fn point(&mut self, field: &str, pair: &Pair) -> Option<Point> {
        let x = self.coordinate(&format!("{field}[0]"), pair.0[0]);
        let y = self.coordinate(&format!("{field}[1]"), pair.0[1]);
        Some(Point::new(x?, y?))
    }

    fn size(&mut self, field: &str, pair: &Pair) -> Option<Vector> {
        let x = self.length(&format!("{field}[0]"), pair.0[0]);
        let y = self.length(&format!("{field}[1]"), pair.0[1]);
        Some(Vector::new(x?, y?))
    }
}

/// Checks a `[generate]` section and converts it to inches.
fn generator_of(
    generate: &GenerateFile,
    check: &mut Checks,
    (width, height): (f32, f32),
    start: Point,
    box_size: f32,
    body: &RobotBody,
) -> Option<Generator> {
    let scale = check.scale;
    let range = |check: &mut Checks, field: &str, value: &Option<Pair>| -> Option<(f32, f32)> {
        let Some(Pair([low, high])) = *value else {
            return if generate.obstacles == 0 {
                Some((1.0, 1.0))
            } else {
                check.fail(format!("generate.{field}"), "give the smallest and largest side, as [low, high]")
            };
        };
        if low.is_finite() && high.is_finite() && low * scale >= 0.01 && low <= high && high * scale < 1e6 {
            Some(((low * scale) as f32, (high * scale) as f32))
        } else {
            check.fail(
                format!("generate.{field}"),
                format!("expected 0 < low <= high, found [{}, {}]", written_number(low), written_number(high)),
            )
        }
    };
    let obstacle_width = range(check, "obstacle_width", &generate.obstacle_width);
    let obstacle_height = range(check, "obstacle_height", &generate.obstacle_height);
    // chosen: by default generated items keep the robot's diameter apart, so that the robot can
    // pass between any two of them and every box can be reached.
    let clearance = match generate.clearance {
        None => Some(2.0 * body.radius),
        Some(clearance) if clearance.is_finite() && clearance >= 0.0 && clearance * scale < 1e6 => {
            Some((clearance * scale) as f32)
        }
        Some(clearance) => check
            .fail("generate.clearance", format!("expected a length of 0 or more, found {}", written_number(clearance))),
    };
    let start_corner = match &generate.start_corner {
        None => Some(None),
        Some(corner) if !(corner.side.is_finite() && corner.side > 0.0 && corner.side * scale < 1e6) => check.fail(
            "generate.start_corner.side",
            format!("expected a positive length, found {}", written_number(corner.side)),
        ),
        Some(corner) if corner.obstacles > generate.obstacles => check.fail(
            "generate.start_corner.obstacles",
            format!("{} corner obstacles, but only {} obstacles in all", corner.obstacles, generate.obstacles),
        ),
        Some(corner) => Some(Some(((corner.side * scale) as f32, corner.obstacles))),
    };
    let generator = Generator {
        layout: match generate.layout {
            LayoutFile::Seed(seed) => LayoutSeed::Fixed(seed),
            LayoutFile::Word(PerRunWord::PerRun) => LayoutSeed::PerRun,
        },
        obstacles: generate.obstacles,
        obstacle_width: obstacle_width?,
        obstacle_height: obstacle_height?,
        boxes: generate.boxes,
        clearance: clearance?,
        start_corner: start_corner?,
    };
    let coverage = generator.coverage(width * height, box_size);
    if coverage > MOST_COVERED {
        return check.fail(
            "generate",
            format!(
                "the generated items with their clearance would take {:.0}% of the arena, more than the {:.0}% \
                 that can be placed reliably; lower `generate.obstacles`, `generate.boxes`, the obstacle sizes \
                 or `generate.clearance`",
                100.0 * coverage,
                100.0 * MOST_COVERED
            ),
        );
    }
    if let Some((side, count)) = generator.start_corner {
        let corner = Generator { obstacles: count, boxes: 0, ..generator.clone() };
        // The corner is the square of this side centred on the start, as far as it lies in the arena.
        let span = |center: f32, limit: f32| (center + side / 2.0).min(limit) - (center - side / 2.0).max(0.0);
        let corner_area = span(start.x, width) * span(start.y, height);
        if corner.coverage(corner_area, box_size) > MOST_COVERED {
            return check.fail(
                "generate.start_corner",
                format!(
                    "{count} obstacles cannot be placed reliably in a corner of side {side} in; widen it or lower the count"
                ),
            );
        }
    }
    Some(generator)
}

/// The boxes of a world file seen so far, by the grid cell that holds each centre. Cells are
/// twice a box wide, so that two boxes that overlap (centres less than a box apart on each
/// axis) have their centres in the same or neighbouring cells, with room to spare for the
/// rounding of the division that finds a cell.
struct BoxGrid {
    cell: f32,
    cells: rustc_hash::FxHashMap<(i64, i64), Vec<(usize, Aabb)>>,
}

impl BoxGrid {
    fn new(box_size: f32) -> BoxGrid {
        BoxGrid { cell: (2.0 * box_size).max(f32::MIN_POSITIVE), cells: Default::default() }
    }

    fn cell_of(&self, shape: &Aabb) -> (i64, i64) {
        let center = shape.center();
        ((center.x / self.cell).floor() as i64, (center.y / self.cell).floor() as i64)
    }

    fn insert(&mut self, index: usize, shape: Aabb) {
        let cell = self.cell_of(&shape);
        self.cells.entry(cell).or_default().push((index, shape));
    }

    /// The lowest index of a box seen so far that overlaps `shape`, a box of the same size.
    fn first_overlapping(&self, shape: &Aabb) -> Option<usize> {
        let (column, row) = self.cell_of(shape);
        let neighbours = (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (column + dx, row + dy)));
        let candidates = neighbours.filter_map(|cell| self.cells.get(&cell)).flatten();
        candidates.filter(|(_, other)| rectangles_overlap(other, shape)).map(|(index, _)| *index).min()
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use subsume_dsl::robot::ProfileLibrary;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

        /// The box checks, through their grids, name for each box what a scan of every pair
        /// names: the first obstacle, or else the first earlier box, that it overlaps.
        #[test]
        fn box_overlaps_are_those_a_scan_of_every_pair_finds(
            boxes in proptest::collection::vec((0u32..40, 0u32..28), 0..40),
            obstacles in proptest::collection::vec((0u32..40, 0u32..28, 1u32..8, 1u32..8), 0..6),
        ) {
            // Centres on a 3 in lattice of a 120 x 84 in arena, so that 12 in boxes often
            // overlap, touch, or miss by a lattice step, and some stick out of the arena.
            let body = RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap());
            let mut text = String::from(
                "name = \"room\"\nunits = \"in\"\ncoverage_cell = 3.0\nbox_size = 12.0\n[arena]\nwidth = 120.0\n\
                 height = 84.0\n[start]\nposition = [100.0, 70.0]\nheading = 0.0\n",
            );
            let obstacle_shapes: Vec<Aabb> = obstacles
                .iter()
                .map(|(x, y, w, h)| rectangle(Point::new(*x as f32 * 3.0, *y as f32 * 3.0), Vector::new(*w as f32 * 3.0, *h as f32 * 3.0)))
                .collect();
            for shape in &obstacle_shapes {
                let (center, size) = (shape.center(), shape.extents());
                text.push_str(&format!("[[obstacles]]\ncenter = [{}, {}]\nsize = [{}, {}]\n", center.x, center.y, size.x, size.y));
            }
            for (x, y) in &boxes {
                text.push_str(&format!("[[boxes]]\ncenter = [{}, {}]\n", *x as f32 * 3.0, *y as f32 * 3.0));
            }
            let found: Vec<(String, String)> = match World::from_toml("room.toml", &text, &body) {
                Ok(_) => Vec::new(),
                Err(problems) => problems.problems.into_iter().filter(|problem| problem.field.starts_with("boxes[")).map(|problem| (problem.field, problem.message)).collect(),
            };
            let arena = Aabb::new(Point::origin(), Point::new(120.0, 84.0));
            let (robot, pose) = (Ball::new(body.radius), Isometry::translation(100.0, 70.0));
            let mut expected = Vec::new();
            let mut earlier: Vec<Aabb> = Vec::new();
            for (index, (x, y)) in boxes.iter().enumerate() {
                let shape = rectangle(Point::new(*x as f32 * 3.0, *y as f32 * 3.0), Vector::repeat(12.0));
                let message = if !arena.contains(&shape) {
                    Some("the box does not fit inside the arena there".to_string())
                } else if let Some(obstacle) = obstacle_shapes.iter().position(|obstacle| rectangles_overlap(obstacle, &shape)) {
                    Some(format!("the box overlaps obstacles[{obstacle}]"))
                } else if let Some(other) = earlier.iter().position(|other| rectangles_overlap(other, &shape)) {
                    Some(format!("the box overlaps boxes[{other}]"))
                } else if overlaps_disk(&shape, &robot, &pose) {
                    Some("the box overlaps the robot's start position".to_string())
                } else {
                    None
                };
                expected.extend(message.map(|message| (format!("boxes[{index}].center"), message)));
                earlier.push(shape);
            }
            prop_assert_eq!(found, expected);
        }
    }
}
