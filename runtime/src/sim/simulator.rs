//! The simulator: a world's dynamic state, and the step that takes it, an action, and returns
//! what happened. State is passed explicitly; there are no globals, and every random draw comes
//! from the generator the caller passes.

use crate::sim::body::{Motion, RobotBody};
use crate::sim::boxes::Boxes;
use crate::sim::coverage::CoverageGrid;
use crate::sim::geometry::{Point, Vector};
use crate::sim::motion::forward;
use crate::sim::sensors::{sense, Percept, SensingScratch};
use crate::sim::world::{StartHeading, World};
use rand::Rng;
use std::f32::consts::TAU;

/// What changes during a trial.
#[derive(Debug, Clone)]
pub struct SimState {
    pub position: Point,
    /// Radians, counter-clockwise from +x, kept in `[0, 2 pi)`.
    pub heading: f32,
    /// The boxes where they are now (`Boxes::centers`), with their broad phase.
    pub boxes: Boxes,
    /// The latest forward move was blocked.
    pub(crate) stuck: bool,
    pub coverage: CoverageGrid,
    /// The box of the latest forward contact, so that resting against a box is one touch.
    last_contact: Option<usize>,
    pub percept: Percept,
    /// Scratch space for sensing (see [`SensingScratch`]); not part of the state.
    sensing: SensingScratch,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    pub percept: Percept,
    /// The robot's centre moved.
    pub moved: bool,
    /// Inches the robot's centre travelled.
    pub distance: f32,
    /// A forward move was blocked (STUCK).
    pub stuck: bool,
    /// The box the robot was in contact with on a forward move, if any.
    pub touched_box: Option<usize>,
    /// The contact began with this step (it is a new box touch).
    pub new_touch: bool,
    /// The box moved, and by how much (Manhattan, inches).
    pub pushed_box: Option<(usize, f32)>,
    /// Coverage cells first swept by this step; `SimState::coverage` lists them.
    pub newly_covered_cells: u32,
}

/// A new trial: robot at the world's start with the start heading (drawn from `rng` when the
/// world says random), boxes at their starts, a clean coverage grid (the start disk marked).
pub fn reset<R: Rng>(world: &World, body: &RobotBody, rng: &mut R, reuse: Option<SimState>) -> SimState {
    let heading = match world.start_heading {
        StartHeading::Fixed(angle) => angle.rem_euclid(TAU),
        StartHeading::Random => rng.random::<f32>() * TAU,
    };
    let mut state = match reuse {
        Some(mut state) => {
            state.boxes.reset(world);
            state.coverage.clear();
            state
        }
        None => SimState {
            position: world.start_position,
            heading,
            boxes: Boxes::at_start(world),
            stuck: false,
            coverage: CoverageGrid::new(world.width, world.height, world.coverage_cell),
            last_contact: None,
            percept: Percept::default(),
            sensing: SensingScratch::default(),
        },
    };
    state.position = world.start_position;
    state.heading = heading;
    state.stuck = false;
    state.last_contact = None;
    state.sensing.forget();
    state.coverage.sweep(state.position, state.position, world.coverage_radius);
    state.percept = sense(world, body, state.position, state.heading, &state.boxes, false, &mut state.sensing);
    state
}

/// One action. Deterministic: the same state and action give the same outcome.
pub fn step(world: &World, body: &RobotBody, state: &mut SimState, action: usize) -> StepOutcome {
    let mut outcome = StepOutcome::default();
    match body.actions.get(action).copied().unwrap_or(Motion::Turn(0.0)) {
        Motion::Turn(angle) => {
            state.heading = (state.heading + angle).rem_euclid(TAU);
            state.stuck = state.stuck && body.stuck_held_through_turns;
            state.coverage.forget_latest();
        }
        Motion::Forward(length) => {
            let from = state.position;
            let unit = state.sensing.heading_unit(body, state.heading);
            let moved = forward(world, body.radius, &mut state.position, unit, &mut state.boxes, length);
            state.stuck = moved.blocked;
            outcome.distance = moved.advance;
            outcome.moved = moved.advance > 0.0;
            outcome.touched_box = moved.touched_box;
            outcome.new_touch = moved.touched_box.is_some() && moved.touched_box != state.last_contact;
            state.last_contact = moved.touched_box;
            if let (Some(pushed), true) = (moved.touched_box, moved.box_shift != Vector::zeros()) {
                // [M97] measures box travel in Manhattan distance.
                outcome.pushed_box = Some((pushed, moved.box_shift.x.abs() + moved.box_shift.y.abs()));
            }
            if outcome.moved {
                outcome.newly_covered_cells = match moved.corner {
                    // A slide along a wall: the path bends at the wall.
                    Some(corner) => {
                        let first = state.coverage.sweep(from, corner, world.coverage_radius);
                        first + state.coverage.sweep_on(corner, state.position, world.coverage_radius)
                    }
                    None => state.coverage.sweep(from, state.position, world.coverage_radius),
                };
            } else {
                state.coverage.forget_latest();
            }
        }
    }
    outcome.stuck = state.stuck;
    state.percept = sense(world, body, state.position, state.heading, &state.boxes, state.stuck, &mut state.sensing);
    outcome.percept = state.percept;
    outcome
}
