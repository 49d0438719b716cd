//! Traces: everything a run did, move by move, for replays and pictures. Written by
//! `subsume run --trace` (and kept for the chosen seeds of studies), read by `subsume render`
//! and `subsume replay`.
//!
//! Version 2 records, per move, the percepts, the action, the reward, the behavior in control
//! and why it was in control (the FSM rule that fired), besides where the robot and boxes went.
//! Version 1 traces lack them and are refused with a message that says how to make a new one.

use serde::{Deserialize, Serialize};
use subsume_dsl::plan::{Guard, Plan, Transition, Wiring};
use subsume_dsl::robot::RobotProfile;

pub(crate) const TRACE_FORMAT: &str = "subsume-trace";
pub(crate) const TRACE_VERSION: u32 = 2;

/// What `reasons` says when no behavior wanted control (subsumption): the robot went forward.
pub const NO_BEHAVIOR: u16 = u16::MAX;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trace {
    pub format: String,
    pub version: u32,
    pub architecture: String,
    pub world: String,
    /// The arena's width and height, inches: with the name, what ties the trace to its world.
    pub arena_in: [f32; 2],
    /// The fixed obstacles of the run's layout, as min x, min y, max x, max y, inches.
    pub obstacles: Vec<[f32; 4]>,
    /// The unit the world file was written in, and inches per unit, for labels.
    pub unit: (String, f32),
    /// The run's seed.
    pub seed: u64,
    pub behaviors: Vec<String>,
    pub actions: Vec<String>,
    /// The raw state bits, by name; bit `i` of a percept is `state_bits[i]`.
    pub state_bits: Vec<String>,
    pub sensors: SensorSketch,
    pub wiring: WiringSketch,
    /// Why a behavior was in control, indexed by a move's `reasons` entry.
    pub reasons: Vec<String>,
    /// Side of a coverage cell, inches, and the grid's width in cells (cells are row-major).
    pub coverage_cell_in: f32,
    pub coverage_columns: usize,
    /// Side of every box, inches.
    pub box_size_in: f32,
    pub trials: Vec<TrialTrace>,
}

/// The robot's sensors as the replay draws them: the body, the sonar cones and their bins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSketch {
    pub radius_in: f32,
    pub cone_deg: f32,
    /// Per unit, where it sits on the rim and where it points, degrees from the heading.
    pub units: Vec<[f32; 2]>,
    /// Per bin, its name and range, inches.
    pub bins: Vec<(String, f32, f32)>,
    /// Per unit and bin, the state bit that reports it.
    pub unit_bits: Vec<Vec<usize>>,
    pub bump_bit: usize,
    pub stuck_bit: usize,
}

/// The wiring of the architecture, enough to draw it and light the behavior in control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum WiringSketch {
    /// Behaviors from the highest priority to the lowest.
    Subsumption { priority: Vec<usize> },
    /// States are behaviors; rules in the order they are tried, `from: None` for `from any`.
    Fsm { start: usize, rules: Vec<RuleSketch> },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleSketch {
    /// The rule's number in the plan (`compile --emit text` and dot): file order, from 0.
    /// Missing in traces written before it was recorded, which number rules as listed.
    #[serde(default)]
    pub number: Option<usize>,
    pub from: Option<usize>,
    pub to: usize,
    /// `expired`, or the rule's condition as written, with its `let` names.
    pub label: String,
    /// The condition with every `let` expanded.
    pub expansion: String,
}

/// One trial, move by move. A trial of `n` moves has `n + 1` poses and percepts (the start,
/// then after every move) and `n` of everything else.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialTrace {
    /// x, y (inches), heading (radians).
    pub robot: Vec<[f32; 3]>,
    /// The state bits the robot sensed, as a bit set.
    pub percepts: Vec<u32>,
    /// Where every box starts.
    pub box_starts: Vec<[f32; 2]>,
    /// Every push: the move (from 0), the box, and where it ended.
    pub pushes: Vec<(u32, u16, [f32; 2])>,
    /// Every coverage cell swept, in the order they were first covered in this trial.
    pub covered_cells: Vec<u32>,
    /// Per pose, how many of `covered_cells` were covered by then.
    pub covered_until: Vec<u32>,
    /// Per move: the behavior in control (`NO_BEHAVIOR` when none), the action, the reward the
    /// behavior in control received (`None` when none did), and why it was in control (an index
    /// into the trace's `reasons`, `NO_BEHAVIOR` when none was).
    pub active: Vec<u16>,
    pub actions: Vec<u8>,
    pub rewards: Vec<Option<f32>>,
    pub reasons: Vec<u16>,
    /// Per move, whether it was a random move at the behavior's stall limit.
    pub stalled: Vec<bool>,
}

impl TrialTrace {
    pub fn moves(&self) -> usize {
        self.actions.len()
    }

    /// Where every box is after `moves` moves.
    pub fn boxes_after(&self, moves: usize) -> Vec<[f32; 2]> {
        let mut boxes = self.box_starts.clone();
        for (at, pushed, to) in &self.pushes {
            if (*at as usize) < moves {
                if let Some(place) = boxes.get_mut(usize::from(*pushed)) {
                    *place = *to;
                }
            }
        }
        boxes
    }

    /// Each box's path: its start and every place it was pushed to.
    pub fn box_paths(&self) -> Vec<Vec<[f32; 2]>> {
        let mut paths: Vec<Vec<[f32; 2]>> = self.box_starts.iter().map(|start| vec![*start]).collect();
        for (_, pushed, to) in &self.pushes {
            if let Some(path) = paths.get_mut(usize::from(*pushed)) {
                path.push(*to);
            }
        }
        paths
    }
}

impl Trace {
    pub(crate) fn new(plan: &Plan, profile: &RobotProfile, world: &crate::sim::world::World, seed: u64) -> Trace {
        let bins = profile.sonar.bins.len();
        Trace {
            format: TRACE_FORMAT.into(),
            version: TRACE_VERSION,
            architecture: plan.architecture.clone(),
            world: world.name.clone(),
            arena_in: [world.width, world.height],
            obstacles: world
                .obstacles()
                .iter()
                .map(|obstacle| [obstacle.mins.x, obstacle.mins.y, obstacle.maxs.x, obstacle.maxs.y])
                .collect(),
            unit: (world.unit_word.to_string(), world.unit_inches),
            seed,
            behaviors: plan.behaviors.iter().map(|behavior| behavior.name.clone()).collect(),
            actions: plan.actions.clone(),
            state_bits: plan.state_bits.clone(),
            sensors: SensorSketch {
                radius_in: profile.body.radius_in as f32,
                cone_deg: profile.sonar.cone_deg as f32,
                units: profile.sonar.units.iter().map(|unit| [unit.mount_deg as f32, unit.facing_deg as f32]).collect(),
                bins: profile
                    .sonar
                    .bins
                    .iter()
                    .map(|bin| (bin.name.clone(), bin.min_in as f32, bin.max_in as f32))
                    .collect(),
                unit_bits: (0..profile.sonar.units.len())
                    .map(|unit| (0..bins).map(|bin| profile.sonar_bit(unit, bin)).collect())
                    .collect(),
                bump_bit: profile.bump_bit(),
                stuck_bit: profile.stuck_bit(),
            },
            wiring: WiringSketch::of_plan(plan),
            reasons: reason_texts(plan),
            coverage_cell_in: world.coverage_cell,
            coverage_columns: crate::sim::coverage::CoverageGrid::new(world.width, world.height, world.coverage_cell)
                .columns(),
            box_size_in: world.box_size,
            trials: Vec::new(),
        }
    }

    /// Reads a trace, refusing another format, an older or a newer version with a clear message.
    pub fn from_json(origin: &str, text: &str) -> Result<Trace, String> {
        let header: serde_json::Value = serde_json::from_str(text)
            .map_err(|error| format!("{origin}: not a readable trace (corrupt or truncated?): {error}"))?;
        if header.get("format").and_then(|format| format.as_str()) != Some(TRACE_FORMAT) {
            return Err(format!("{origin}: not a subsume trace (field `format` is not `{TRACE_FORMAT}`)"));
        }
        match header.get("version").and_then(|version| version.as_u64()) {
            Some(version) if version > u64::from(TRACE_VERSION) => {
                return Err(format!(
                "{origin}: trace version {version} is newer than this subsume reads ({TRACE_VERSION}); upgrade subsume"
            ))
            }
            Some(version) if version < u64::from(TRACE_VERSION) => {
                return Err(format!(
                    "{origin}: trace version {version} records no percepts, actions, rewards or rules, which replays \
                     need; record the run again with `subsume run ... --trace FILE`"
                ))
            }
            Some(_) => {}
            None => return Err(format!("{origin}: field `version` is missing or not a number")),
        }
        let trace: Trace = serde_json::from_value(header).map_err(|error| format!("{origin}: {error}"))?;
        trace.check().map_err(|message| format!("{origin}: {message}"))?;
        Ok(trace)
    }

    /// The columns of every trial agree in length and every index is in range, so that a
    /// viewer can read any move without checking.
    fn check(&self) -> Result<(), String> {
        self.check_header()?;
        let [width, height] = self.arena_in;
        // Poses are inside the arena, give or take a robot's reach past a wall's skin.
        let slack = 100.0;
        let inside = |x: f32, y: f32| (-slack..=width + slack).contains(&x) && (-slack..=height + slack).contains(&y);
        let bits = self.state_bits.len();
        let columns = self.coverage_columns;
        let cells = columns as u64 * (f64::from(height / self.coverage_cell_in).ceil() as u64).max(1);
        for (number, trial) in self.trials.iter().enumerate() {
            let sane =
                trial.robot.iter().all(|[x, y, heading]| inside(*x, *y) && heading.is_finite() && heading.abs() <= 1e3)
                    && trial.box_starts.iter().all(|[x, y]| inside(*x, *y))
                    && trial.pushes.iter().all(|(_, _, [x, y])| inside(*x, *y))
                    && trial.percepts.iter().all(|percept| bits >= 32 || percept >> bits == 0)
                    && trial.covered_cells.iter().all(|cell| u64::from(*cell) < cells);
            if !sane {
                return Err(format!(
                    "trial {}: a pose, box, percept or covered cell lies outside the {width} x {height} in arena or \
                     the {bits} state bits the trace declares",
                    number + 1
                ));
            }
        }
        for (number, trial) in self.trials.iter().enumerate() {
            let moves = trial.actions.len();
            let whole = trial.robot.len() == moves + 1
                && trial.percepts.len() == moves + 1
                && trial.covered_until.len() == moves + 1
                && [trial.active.len(), trial.rewards.len(), trial.reasons.len(), trial.stalled.len()]
                    .iter()
                    .all(|length| *length == moves);
            if !whole {
                return Err(format!("trial {}: its columns have different lengths", number + 1));
            }
            let in_range = trial.active.iter().all(|a| *a == NO_BEHAVIOR || usize::from(*a) < self.behaviors.len())
                && trial.actions.iter().all(|a| usize::from(*a) < self.actions.len())
                && trial.reasons.iter().all(|r| *r == NO_BEHAVIOR || usize::from(*r) < self.reasons.len())
                && trial
                    .pushes
                    .iter()
                    .all(|(at, pushed, _)| (*at as usize) < moves && usize::from(*pushed) < trial.box_starts.len())
                && trial.covered_until.iter().all(|until| *until as usize <= trial.covered_cells.len())
                && trial.robot.iter().flatten().all(|value| value.is_finite());
            if !in_range {
                return Err(format!("trial {}: an index or value is out of range", number + 1));
            }
        }
        Ok(())
    }

    /// The numbers every drawing of the trace divides or scales by are real and in the range a
    /// world can have (lengths 0.01 in to 1e6 in, as `World` checks them), and the trace has
    /// something to show.
    fn check_header(&self) -> Result<(), String> {
        let length = |value: f32| value.is_finite() && (0.01..=1e6).contains(&value);
        if self.trials.is_empty() {
            return Err("it records no trial; record a run with `subsume run ... --trace FILE`".into());
        }
        if !self.arena_in.iter().all(|side| length(*side)) {
            return Err(format!("the arena {:?} in is not two lengths from 0.01 to 1e6 in", self.arena_in));
        }
        if !length(self.coverage_cell_in) || !length(self.box_size_in) || !length(self.unit.1) {
            return Err(format!(
                "the coverage cell ({} in), box size ({} in) or unit ({}) is not a length from 0.01 to 1e6 in",
                self.coverage_cell_in, self.box_size_in, self.unit.1
            ));
        }
        let columns = (self.arena_in[0] / self.coverage_cell_in).ceil() as usize;
        if self.coverage_columns == 0 || self.coverage_columns.abs_diff(columns) > 1 {
            return Err(format!(
                "{} coverage columns do not fit a {} in arena in {} in cells",
                self.coverage_columns, self.arena_in[0], self.coverage_cell_in
            ));
        }
        let rows = (self.arena_in[1] / self.coverage_cell_in).ceil() as u64;
        if self.coverage_columns as u64 * rows > 1_000_000 {
            return Err(format!(
                "its coverage grid has {} cells; a world has at most 1,000,000",
                self.coverage_columns as u64 * rows
            ));
        }
        if !self.obstacles.iter().flatten().all(|value| value.is_finite() && value.abs() <= 2e6) {
            return Err("an obstacle's corner is not a finite length".into());
        }
        let bits = self.state_bits.len();
        let sensors = &self.sensors;
        let sensible = length(sensors.radius_in)
            && sensors.cone_deg.is_finite()
            && (0.0..=360.0).contains(&sensors.cone_deg)
            && sensors.units.iter().flatten().all(|angle| angle.is_finite() && angle.abs() <= 360.0)
            && sensors.bins.iter().all(|(_, near, far)| near.is_finite() && far.is_finite() && near <= far)
            && sensors.unit_bits.iter().flatten().all(|bit| *bit < bits)
            && sensors.bump_bit < bits
            && sensors.stuck_bit < bits;
        if !sensible {
            return Err(format!(
                "the sensors' sketch names a bit past the {bits} state bits, or a range or angle that is not one"
            ));
        }
        Ok(())
    }

    /// Whether this trace was recorded in `world` (same name, arena and obstacles: a world whose
    /// layout is drawn per run must be given for the trace's seed); the message names both.
    pub fn check_world(&self, origin: &str, world: &crate::sim::world::World) -> Result<(), String> {
        if self.world != world.name || self.arena_in != [world.width, world.height] {
            return Err(format!(
                "{origin} was recorded in world `{}` ({} x {} in), not in `{}` ({} x {} in); draw it on its own world",
                self.world, self.arena_in[0], self.arena_in[1], world.name, world.width, world.height
            ));
        }
        let obstacles: Vec<[f32; 4]> = world
            .obstacles()
            .iter()
            .map(|obstacle| [obstacle.mins.x, obstacle.mins.y, obstacle.maxs.x, obstacle.maxs.y])
            .collect();
        if obstacles != self.obstacles {
            return Err(format!(
                "{origin} records {} obstacles that are not those of `{}` for seed {} ({} there): the world file \
                 changed since the run, or the trace is of another file of that name; draw it on the world it was \
                 recorded in",
                self.obstacles.len(),
                world.name,
                self.seed,
                obstacles.len()
            ));
        }
        Ok(())
    }
}

impl WiringSketch {
    pub fn of_plan(plan: &Plan) -> WiringSketch {
        match &plan.wiring {
            Wiring::Subsumption(network) => WiringSketch::Subsumption { priority: network.priority() },
            Wiring::Fsm(machine) => WiringSketch::Fsm {
                start: machine.start,
                rules: machine
                    .described_rules()
                    .into_iter()
                    .map(|(from, transition, to)| RuleSketch {
                        number: Some(transition.order),
                        from,
                        to,
                        label: written_label(&transition),
                        expansion: guard_label(plan, &transition.guard),
                    })
                    .collect(),
            },
        }
    }
}

/// A rule's guard as written, or as lowered when the plan does not carry the written form.
fn written_label(transition: &Transition) -> String {
    match &transition.guard {
        Guard::Expired => "expired".into(),
        Guard::When(_) if !transition.written.is_empty() => transition.written.clone(),
        Guard::When(_) => String::new(),
    }
}

fn guard_label(plan: &Plan, guard: &Guard) -> String {
    match guard {
        Guard::Expired => "expired".into(),
        Guard::When(predicate) => subsume_dsl::emit::predicate_text(plan, predicate),
    }
}

/// What each reason index means, in the order the arbiter numbers them (see
/// [`crate::run::arbitration::Arbiter::reason`]).
pub(crate) fn reason_texts(plan: &Plan) -> Vec<String> {
    match &plan.wiring {
        Wiring::Subsumption(_) => plan
            .behaviors
            .iter()
            .flat_map(|behavior| {
                let condition = if behavior.applicable_written.is_empty() {
                    subsume_dsl::emit::predicate_text(plan, &behavior.applicable)
                } else {
                    behavior.applicable_written.clone()
                };
                [
                    format!("`{}` applies: {condition}", behavior.name),
                    format!("`{}` keeps control by its history ({} moves)", behavior.name, behavior.history),
                ]
            })
            .collect(),
        Wiring::Fsm(machine) => {
            let name = |index: usize| plan.behaviors.get(index).map_or("?", |behavior| behavior.name.as_str());
            let mut texts = vec![format!("the trial starts in `{}`", name(machine.start))];
            for state in 0..plan.behaviors.len() {
                texts.push(format!("no rule fired: stays in `{}`", name(state)));
                for (from, transition, to) in machine.described_rules_for(state) {
                    let written = from.map_or("from any".to_string(), |from| format!("from `{}`", name(from)));
                    let mut label = written_label(&transition);
                    if label.is_empty() {
                        label = guard_label(plan, &transition.guard);
                    }
                    texts.push(format!("`{}` -> `{}` ({written}): {label}", name(state), name(to)));
                }
            }
            texts
        }
    }
}
