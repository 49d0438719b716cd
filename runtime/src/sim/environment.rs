//! A small environment API for driving the simulator from your own Rust code:
//! `reset(seed)` gives the first percept, `step(action)` what happened. Trials start exactly as
//! the protocol's do: `reset_trial(seed, trial)` replays trial `trial` of a run with `seed`.

use crate::sim::body::RobotBody;
use crate::sim::seeding::trial_start_rng;
use crate::sim::sensors::Percept;
use crate::sim::simulator::{reset, step, SimState, StepOutcome};
use crate::sim::world::World;
use std::sync::Arc;

pub struct Environment {
    world: Arc<World>,
    body: RobotBody,
    state: Option<SimState>,
}

impl Environment {
    pub fn new(world: Arc<World>, body: RobotBody) -> Environment {
        Environment { world, body, state: None }
    }

    /// Starts the first trial of a run with `seed`: the same start a protocol run gets.
    pub fn reset(&mut self, seed: u64) -> Percept {
        self.reset_trial(seed, 0)
    }

    /// Starts trial `trial` (counted from 0) of a run with `seed`, drawing its start exactly as
    /// the protocol does.
    pub fn reset_trial(&mut self, seed: u64, trial: u32) -> Percept {
        let state = reset(&self.world, &self.body, &mut trial_start_rng(seed, trial), self.state.take());
        let percept = state.percept;
        self.state = Some(state);
        percept
    }

    /// Takes one action (an index into the robot's actions). Resets with seed 0 first if needed.
    pub fn step(&mut self, action: usize) -> StepOutcome {
        if self.state.is_none() {
            self.reset(0);
        }
        let state = self.state.as_mut().expect("reset above");
        step(&self.world, &self.body, state, action)
    }

    pub fn state(&self) -> Option<&SimState> {
        self.state.as_ref()
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn body(&self) -> &RobotBody {
        &self.body
    }
}
