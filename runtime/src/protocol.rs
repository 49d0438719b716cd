//! The protocol: trials of N moves on one world; each trial restarts the world (same start,
//! heading drawn from the seed), tables carry over between trials, or are reloaded before every
//! trial (the transfer protocol of [M97]). One run gives one report.

use crate::agent::{Agent, Controller};
use crate::body::RobotBody;
use crate::codec::StateCodec;
use crate::coverage::CoverageGrid;
use crate::learner::Transition;
use crate::measures::{
    behavior_measures, robot_measures, BehaviorMeasures, BehaviorTally, LearningCurve, RobotMeasures, RobotTally,
};
use crate::predicate::Moment3;
use crate::simulator::{reset, step, SimState};
use crate::tables_file::TablesFile;
use crate::trace::{Trace, TrialTrace};
use crate::world::World;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use subsume_dsl::plan::Plan;
use subsume_dsl::robot::RobotProfile;

pub const REPORT_FORMAT: &str = "subsume-run";
pub const REPORT_VERSION: u32 = 1;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Protocol {
    pub trials: u32,
    pub steps: u32,
    pub seed: u64,
}

/// How many points the learning curve has (at most; fewer for very short runs).
pub const CURVE_POINTS: u64 = 100;

/// A run's results: deterministic for the same plan, world, protocol and tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    pub format: String,
    pub version: u32,
    pub architecture: String,
    pub world: String,
    pub robot: String,
    pub protocol: Protocol,
    pub tables_loaded: bool,
    pub measures: RobotMeasures,
    pub behaviors: BTreeMap<String, BehaviorMeasures>,
    /// Behavior names in plan order, for printing.
    pub behavior_order: Vec<String>,
    pub learning_curve: LearningCurve,
}

impl RunReport {
    /// Every measure as `measures.NAME` or `behaviors.BEHAVIOR.NAME`, leaving out those that
    /// are undefined (a behavior that never had control has no average reward).
    pub fn flat_measures(&self) -> BTreeMap<String, f64> {
        let mut flat = BTreeMap::new();
        if let Ok(serde_json::Value::Object(measures)) = serde_json::to_value(&self.measures) {
            for (name, value) in measures {
                if let Some(number) = value.as_f64() {
                    flat.insert(format!("measures.{name}"), number);
                }
            }
        }
        for (behavior, measures) in &self.behaviors {
            if let Ok(serde_json::Value::Object(measures)) = serde_json::to_value(measures) {
                for (name, value) in measures {
                    if let Some(number) = value.as_f64() {
                        flat.insert(format!("behaviors.{behavior}.{name}"), number);
                    }
                }
            }
        }
        flat
    }

    /// The measure names a report of this architecture can have, for checking a study. Read
    /// off the serialised measure types, so the list can never drift from what `--json` writes.
    pub fn measure_names(behaviors: &[String]) -> Vec<String> {
        let keys = |value: serde_json::Value| -> Vec<String> {
            value.as_object().map(|object| object.keys().cloned().collect()).unwrap_or_default()
        };
        let robot = keys(serde_json::to_value(RobotMeasures::default()).unwrap_or_default());
        let behavior = keys(serde_json::to_value(BehaviorMeasures::default()).unwrap_or_default());
        let mut names: Vec<String> = robot.iter().map(|name| format!("measures.{name}")).collect();
        for name in behaviors {
            names.extend(behavior.iter().map(|measure| format!("behaviors.{name}.{measure}")));
        }
        names
    }
}

pub struct RunOutput {
    pub report: RunReport,
    pub trace: Option<Trace>,
    /// The agent as the run left it, for saving its tables.
    pub agent: Agent,
}

/// What a run needs besides the plan and the world.
pub struct RunSetup<'a> {
    pub profile: &'a RobotProfile,
    pub body: &'a RobotBody,
    pub world: &'a World,
    pub protocol: Protocol,
    /// Tables to reload before every trial (already checked against the plan).
    pub load_tables: Option<&'a TablesFile>,
    pub record_trace: bool,
}

/// A 64-bit mix (splitmix64) so that nearby seeds give unrelated streams.
pub fn mix(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The stream of the agent's own draws (exploration, random policies, stall moves); each trial's
/// start comes from its own stream, so that two architectures given one seed start alike.
const AGENT_STREAM: u64 = 0xA6E2;

pub fn run(plan: &Plan, setup: &RunSetup) -> RunOutput {
    let codec = StateCodec::from_profile(setup.profile);
    let mut agent = Agent::from_plan(plan, codec.clone());
    let (world, body, protocol) = (setup.world, setup.body, setup.protocol);
    let mut agent_rng = Pcg64Mcg::seed_from_u64(mix(protocol.seed, AGENT_STREAM));
    let mut tallies: Vec<BehaviorTally> =
        agent.behaviors.iter().map(|_| BehaviorTally::new(codec.dense_states)).collect();
    let mut robot = RobotTally::default();
    let mut run_coverage = CoverageGrid::new(world.width, world.height, world.coverage_cell);
    let total_steps = u64::from(protocol.trials) * u64::from(protocol.steps);
    let every = (total_steps / CURVE_POINTS).max(1);
    let mut curve: Vec<Vec<Option<f64>>> = vec![Vec::new(); agent.behaviors.len()];
    let mut trace = setup.record_trace.then(|| {
        Trace::new(
            &world.name,
            &plan.architecture,
            world.coverage_cell,
            CoverageGrid::new(world.width, world.height, world.coverage_cell).columns(),
        )
    });
    let mut state: Option<SimState> = None;
    let mut moves = 0u64;
    for trial in 0..protocol.trials {
        if let Some(tables) = setup.load_tables {
            tables.load_into(&mut agent);
        }
        let mut world_rng = Pcg64Mcg::seed_from_u64(mix(protocol.seed, u64::from(trial) + 1));
        let mut sim = reset(world, body, &mut world_rng, state.take());
        for cell in sim.coverage.newly_covered() {
            run_coverage.mark(*cell);
        }
        agent.arbiter.reset();
        for behavior in agent.behaviors.iter_mut() {
            if let Controller::Learned(learner) = &mut behavior.controller {
                learner.end_trial();
            }
        }
        let mut trial_trace = trace.as_ref().map(|_| TrialTrace {
            robot: vec![[sim.position.x, sim.position.y, sim.heading]],
            boxes: sim.boxes.iter().map(|center| vec![[center.x, center.y]]).collect(),
            covered_cells: sim.coverage.newly_covered().to_vec(),
            active: Vec::new(),
            behaviors: agent.behaviors.iter().map(|behavior| behavior.name.clone()).collect(),
        });
        let mut moment = Moment3 { before: sim.percept.bits(), action: None, now: sim.percept.bits() };
        let mut without_forward = 0u32;
        for index in 0..protocol.steps {
            let active = agent.arbiter.choose(&moment, index == 0);
            let state_bits = moment.now;
            let mut action = match active {
                Some(behavior) => agent.act(behavior, &moment, &mut agent_rng),
                None => {
                    robot.idle_steps += 1;
                    agent.forward
                }
            };
            if let Some(limit) = active.and_then(|behavior| agent.behaviors[behavior].stall_limit) {
                if without_forward >= limit {
                    action = agent_rng.random_range(0..agent.actions);
                    robot.stall_moves += 1;
                    without_forward = 0;
                }
            }
            let outcome = step(world, body, &mut sim, action);
            if action == agent.forward && !outcome.stuck {
                without_forward = 0;
            } else {
                without_forward += 1;
            }
            let next = Moment3 { before: state_bits, action: Some(action), now: outcome.percept.bits() };
            if let Some(behavior) = active {
                let reward = agent.reward(behavior, &next);
                tallies[behavior].record(codec.dense_key(state_bits), reward);
                if let (Controller::Learned(learner), Some(reward)) =
                    (&mut agent.behaviors[behavior].controller, reward)
                {
                    learner.learn(&codec, Transition { state: state_bits, action, reward, next: next.now });
                }
            }
            robot.moves += 1;
            robot.distance_in += f64::from(outcome.distance);
            robot.box_touches += u64::from(outcome.new_touch);
            if let Some((pushed, distance)) = outcome.pushed_box {
                robot.box_pushing_steps += 1;
                robot.box_distance_in += f64::from(distance);
                if let Some(trial_trace) = trial_trace.as_mut() {
                    let center = sim.boxes[pushed];
                    trial_trace.boxes[pushed].push([center.x, center.y]);
                }
            }
            for cell in sim.coverage.newly_covered() {
                run_coverage.mark(*cell);
            }
            if let Some(trial_trace) = trial_trace.as_mut() {
                trial_trace.robot.push([sim.position.x, sim.position.y, sim.heading]);
                trial_trace.covered_cells.extend_from_slice(sim.coverage.newly_covered());
                trial_trace.active.push(active.map_or(u16::MAX, |behavior| behavior as u16));
            }
            moves += 1;
            if moves % every == 0 {
                for (points, tally) in curve.iter_mut().zip(&tallies) {
                    points.push(tally.average_reward());
                }
            }
            moment = next;
        }
        if let (Some(trace), Some(trial_trace)) = (trace.as_mut(), trial_trace) {
            trace.trials.push(trial_trace);
        }
        state = Some(sim);
    }
    let entries: Vec<u64> = agent
        .behaviors
        .iter()
        .map(|behavior| match &behavior.controller {
            Controller::Learned(learner) => learner.entries_changed() as u64,
            _ => 0,
        })
        .collect();
    let behaviors = agent
        .behaviors
        .iter()
        .enumerate()
        .map(|(index, behavior)| {
            (
                behavior.name.clone(),
                behavior_measures(&tallies[index], robot.moves, behavior.reward_range, entries[index]),
            )
        })
        .collect();
    let report = RunReport {
        format: REPORT_FORMAT.into(),
        version: REPORT_VERSION,
        architecture: plan.architecture.clone(),
        world: world.name.clone(),
        robot: plan.robot.clone(),
        protocol,
        tables_loaded: setup.load_tables.is_some(),
        measures: robot_measures(&robot, &tallies, f64::from(run_coverage.covered_area()), entries.iter().sum()),
        behaviors,
        behavior_order: agent.behaviors.iter().map(|behavior| behavior.name.clone()).collect(),
        learning_curve: LearningCurve {
            every_steps: every,
            behaviors: agent.behaviors.iter().map(|behavior| behavior.name.clone()).zip(curve).collect(),
        },
    };
    RunOutput { report, trace, agent }
}
