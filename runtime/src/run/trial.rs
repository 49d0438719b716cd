//! The trial loop: trials of N moves on one world. Each trial restarts the world (same start,
//! heading drawn from the trial's own stream), tables carry over between trials or are reloaded
//! before every trial (the transfer protocol of [M97]). The loop moves the simulator, asks the
//! agent to decide and observe, and tallies the measures; it never reaches into a behavior.

use crate::learn::learner::TableEncoding;
use crate::run::agent::Agent;
use crate::run::experiment::{Experiment, Protocol, RunOutput};
use crate::run::measures::{behavior_measures, robot_measures, BehaviorTally, CoveredArea, LearningCurve, RobotTally};
use crate::run::predicate::Moment3;
use crate::run::report::{curve_spacing, RunReport, REPORT_FORMAT, REPORT_VERSION};
use crate::run::tables_file::TablesFile;
use crate::run::trace::{Trace, TrialTrace, NO_BEHAVIOR};
use crate::sim::coverage::CoverageGrid;
use crate::sim::seeding::{agent_rng, trial_start_rng};
use crate::sim::simulator::{reset, step, SimState};
use crate::sim::world::World;

/// The least Manhattan distance a box must move in one step for the step to count as a
/// box-pushing step ([MC91] Table 2: "the number of steps during which the robot was actually
/// pushing a box"). chosen: 0.1 in, under a hundredth of the 12 in forward step and ten times
/// the 0.01 in skin kept between resting surfaces. A box pressed obliquely into a wall creeps
/// along it by less than that, and nobody watching would call it pushed: of 3,760 pushes of
/// obelix3 and obelix6 on the three maps (8 seeds each), 7.3% moved a box less than 0.01 in and
/// 8.9% less than 0.1 in. Such a creep still counts towards the distance boxes were pushed.
pub(crate) const PUSH_STEP_LEAST_IN: f32 = 0.1;

pub(crate) fn run_trials(
    experiment: &Experiment,
    world: &World,
    protocol: Protocol,
    tables: Option<&TablesFile>,
    record_trace: bool,
) -> RunOutput {
    let (body, plan) = (experiment.body(), experiment.plan());
    let codec = experiment.codec();
    let mut agent = Agent::from_plan(plan, codec.clone());
    let mut agent_draws = agent_rng(protocol.seed);
    let mut tallies: Vec<BehaviorTally> =
        (0..agent.behavior_count()).map(|_| BehaviorTally::new(codec.dense_states)).collect();
    if let Some(tables) = tables {
        for (tally, name) in tallies.iter_mut().zip(agent.behavior_names()) {
            tally.already_reached(loaded_states(tables, name, experiment));
        }
    }
    let mut robot = RobotTally::default();
    let mut run_coverage = CoverageGrid::new(world.width, world.height, world.coverage_cell);
    let every = curve_spacing(protocol.trials, protocol.steps);
    let mut curve: Vec<Vec<Option<f64>>> = vec![Vec::new(); agent.behavior_count()];
    let behavior_names: Vec<String> = agent.behavior_names().map(str::to_string).collect();
    let (bump, stuck) = (1u32 << experiment.profile().bump_bit(), 1u32 << experiment.profile().stuck_bit());
    let mut trace = record_trace.then(|| Trace::new(plan, experiment.profile(), world, protocol.seed));
    let mut state: Option<SimState> = None;
    // Moves left until the next learning-curve point: a countdown rather than a remainder of the
    // move count, whose 64-bit division was the slowest instruction of a step.
    let mut until_curve_point = every;
    let mut trials_area = 0.0f64;
    for trial in 0..protocol.trials {
        if let Some(tables) = tables {
            tables.load_into(&mut agent);
        }
        let mut sim = reset(world, body, &mut trial_start_rng(protocol.seed, trial), state.take());
        for cell in sim.coverage.newly_covered() {
            run_coverage.mark(*cell);
        }
        agent.begin_trial();
        let mut trial_trace = trace.as_ref().map(|_| TrialTrace {
            robot: vec![[sim.position.x, sim.position.y, sim.heading]],
            percepts: vec![sim.percept.bits()],
            box_starts: sim.boxes.centers().iter().map(|center| [center.x, center.y]).collect(),
            covered_cells: sim.coverage.newly_covered().to_vec(),
            covered_until: vec![sim.coverage.newly_covered().len() as u32],
            ..TrialTrace::default()
        });
        let mut moment = Moment3 { before: sim.percept.bits(), action: None, now: sim.percept.bits() };
        for index in 0..protocol.steps {
            let decision = agent.decide(&moment, index == 0, &mut agent_draws);
            if decision.active.is_none() {
                robot.idle_steps += 1;
            }
            if decision.stalled {
                robot.stall_moves += 1;
            }
            let outcome = step(world, body, &mut sim, decision.action);
            let next = Moment3 { before: moment.now, action: Some(decision.action), now: outcome.percept.bits() };
            let moved_forward = decision.action == plan.forward_action && !outcome.stuck;
            let reward = agent.observe(&decision, &next, moved_forward);
            if let Some(behavior) = decision.active {
                let late = 2 * robot.moves >= u64::from(protocol.trials) * u64::from(protocol.steps);
                tallies[behavior].record(agent.dense_key(next.before), reward, late);
            }
            robot.moves += 1;
            robot.distance_in += f64::from(outcome.distance);
            robot.box_touches += u64::from(outcome.new_touch);
            let forward = decision.action == plan.forward_action;
            if forward && next.before & bump != 0 && next.now & bump != 0 && next.now & stuck == 0 {
                robot.box_pushing_steps_sensed += 1;
            }
            if let Some((pushed, distance)) = outcome.pushed_box {
                robot.box_pushing_steps += u64::from(distance >= PUSH_STEP_LEAST_IN);
                robot.box_distance_in += f64::from(distance);
                if let Some(trial_trace) = trial_trace.as_mut() {
                    let center = sim.boxes.centers()[pushed];
                    trial_trace.pushes.push((index, pushed as u16, [center.x, center.y]));
                }
            }
            for cell in sim.coverage.newly_covered() {
                run_coverage.mark(*cell);
            }
            if let Some(trial_trace) = trial_trace.as_mut() {
                trial_trace.robot.push([sim.position.x, sim.position.y, sim.heading]);
                trial_trace.percepts.push(next.now);
                trial_trace.covered_cells.extend_from_slice(sim.coverage.newly_covered());
                trial_trace.covered_until.push(trial_trace.covered_cells.len() as u32);
                trial_trace.active.push(decision.active.map_or(NO_BEHAVIOR, |behavior| behavior as u16));
                trial_trace.actions.push(decision.action as u8);
                trial_trace.rewards.push(reward);
                trial_trace.reasons.push(if decision.active.is_some() { decision.reason } else { NO_BEHAVIOR });
                trial_trace.stalled.push(decision.stalled);
            }
            until_curve_point -= 1;
            if until_curve_point == 0 {
                until_curve_point = every;
                for (points, tally) in curve.iter_mut().zip(&tallies) {
                    points.push(tally.average_reward());
                }
            }
            moment = next;
        }
        if let (Some(trace), Some(trial_trace)) = (trace.as_mut(), trial_trace) {
            trace.trials.push(trial_trace);
        }
        trials_area += f64::from(sim.coverage.covered_area());
        state = Some(sim);
    }
    let entries = agent.entries_reached();
    let behaviors = behavior_names
        .iter()
        .enumerate()
        .map(|(index, name)| {
            (name.clone(), behavior_measures(&tallies[index], robot.moves, agent.reward_range(index), entries[index]))
        })
        .collect();
    let report = RunReport {
        format: REPORT_FORMAT.into(),
        version: REPORT_VERSION,
        architecture: plan.architecture.clone(),
        world: world.name.clone(),
        robot: plan.robot.clone(),
        protocol,
        overrides: experiment.overrides().to_vec(),
        tables_loaded: tables.is_some(),
        measures: robot_measures(
            &robot,
            &tallies,
            CoveredArea { trials_sum_sq_in: trials_area, union_sq_in: f64::from(run_coverage.covered_area()) },
            entries.iter().sum(),
        ),
        behaviors,
        behavior_order: behavior_names.clone(),
        learning_curve: LearningCurve {
            every_steps: every,
            behaviors: behavior_names.into_iter().zip(curve).collect(),
        },
    };
    RunOutput { report, trace, agent }
}

/// The dense keys of the states a behavior's loaded tables hold: a row of its own for a dense
/// table, a row of their reduced code for weighted Hamming, none for clusters (a cluster
/// covers states only by degree).
fn loaded_states(tables: &TablesFile, behavior: &str, experiment: &Experiment) -> Vec<u32> {
    let Some(loaded) = tables.behaviors.iter().find(|loaded| loaded.name == behavior) else { return Vec::new() };
    match loaded.encoding {
        TableEncoding::DenseStates => loaded.rows.iter().map(|(key, _)| *key).collect(),
        TableEncoding::Reduced { .. } => {
            let codes: std::collections::BTreeSet<u32> = loaded.rows.iter().map(|(key, _)| *key).collect();
            let (codec, profile) = (experiment.codec(), experiment.profile());
            (0..codec.dense_states)
                .filter(|index| codes.contains(&codec.reduced_code(profile.state_of_dense_index(*index))))
                .map(|index| index as u32)
                .collect()
        }
        TableEncoding::Clusters => Vec::new(),
    }
}
