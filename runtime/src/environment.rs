//! A small environment API for driving the simulator from your own Rust code:
//! `reset(seed)` gives the first percept, `step(action)` what happened.

use crate::body::RobotBody;
use crate::sensors::Percept;
use crate::simulator::{reset, step, SimState, StepOutcome};
use crate::world::World;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::sync::Arc;

pub struct Environment {
    world: Arc<World>,
    body: RobotBody,
    state: Option<SimState>,
    rng: Pcg64Mcg,
}

impl Environment {
    pub fn new(world: Arc<World>, body: RobotBody) -> Environment {
        Environment { world, body, state: None, rng: Pcg64Mcg::seed_from_u64(0) }
    }

    /// Starts a trial whose random draws (the start heading) all come from `seed`.
    pub fn reset(&mut self, seed: u64) -> Percept {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
        let state = reset(&self.world, &self.body, &mut self.rng, self.state.take());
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
