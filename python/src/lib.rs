//! `subsume._subsume`: the native half of the Python package. The simulator stepped one robot
//! or a batch of robots at a time, with the rewards of an architecture's behavior; the compiler;
//! runs, comparisons and studies as the command line makes them. Python-facing classes and
//! types live in the `subsume` package beside it. Every error is a `SubsumeError` carrying the
//! text the command line prints; nothing panics across the boundary.

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::borrow::Cow;
use std::sync::Arc;
use subsume::api;
use subsume_runtime::run::predicate::Moment3;
use subsume_runtime::run::reward::RewardRules;
use subsume_runtime::run::Experiment;
use subsume_runtime::sim::environment::Environment;

pyo3::create_exception!(
    _subsume,
    SubsumeError,
    PyException,
    "A problem subsume reports: the same text as its command line."
);

fn failed(message: impl Into<String>) -> PyErr {
    SubsumeError::new_err(message.into())
}

/// What a robot did in the current trial so far.
#[derive(Debug, Clone, Copy, Default)]
struct Totals {
    reward: f64,
    distance_in: f64,
    box_touches: u32,
    box_pushing_steps: u32,
    box_distance_in: f64,
    covered_cells: u32,
}

/// One robot in one world, started as the protocol starts its trials, rewarded by one behavior.
struct Robot {
    experiment: Arc<Experiment>,
    reward: Arc<RewardRules>,
    /// The world of the seed the robot runs (worlds with generated layouts differ per seed).
    environment: Environment,
    world_seed: Option<u64>,
    seed: u64,
    trial: u32,
    step: u32,
    before: u32,
    totals: Totals,
}

impl Robot {
    fn new(experiment: Arc<Experiment>, reward: Arc<RewardRules>) -> Robot {
        let environment = Environment::new(Arc::new(experiment.world().clone()), experiment.body().clone());
        Robot {
            experiment,
            reward,
            environment,
            world_seed: None,
            seed: 0,
            trial: 0,
            step: 0,
            before: 0,
            totals: Totals::default(),
        }
    }

    /// Starts trial `trial` of a run with `seed`; the first percept's bits.
    fn reset(&mut self, seed: u64, trial: u32) -> u32 {
        if let Cow::Owned(world) = self.experiment.world_for(seed) {
            if self.world_seed != Some(seed) {
                self.environment = Environment::new(Arc::new(world), self.experiment.body().clone());
                self.world_seed = Some(seed);
            }
        }
        let percept = self.environment.reset_trial(seed, trial).bits();
        (self.seed, self.trial, self.step, self.before, self.totals) = (seed, trial, 0, percept, Totals::default());
        percept
    }

    /// One move: the percept's bits, the reward, and whether the trial reached its last move.
    fn step(&mut self, action: usize) -> (u32, f32, bool) {
        let outcome = self.environment.step(action);
        let now = outcome.percept.bits();
        let reward = self.reward.reward(&Moment3 { before: self.before, action: Some(action), now }).unwrap_or(0.0);
        let totals = &mut self.totals;
        totals.reward += f64::from(reward);
        totals.distance_in += f64::from(outcome.distance);
        totals.box_touches += u32::from(outcome.new_touch);
        if let Some((_, moved)) = outcome.pushed_box {
            totals.box_pushing_steps += 1;
            totals.box_distance_in += f64::from(moved);
        }
        totals.covered_cells += outcome.newly_covered_cells;
        self.before = now;
        self.step += 1;
        (now, reward, self.step >= self.experiment.steps())
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let info = PyDict::new(py);
        let state = self.environment.state().ok_or_else(|| failed("call reset() before asking for info"))?;
        let world = self.environment.world();
        info.set_item("seed", self.seed)?;
        info.set_item("trial", self.trial)?;
        info.set_item("step", self.step)?;
        info.set_item("pose", (state.position.x, state.position.y, state.heading.to_degrees()))?;
        let boxes: Vec<(f32, f32)> = state.boxes.centers().iter().map(|point| (point.x, point.y)).collect();
        info.set_item("boxes", PyList::new(py, boxes)?)?;
        let measures = PyDict::new(py);
        let totals = &self.totals;
        let cell_sqft = f64::from(world.coverage_cell * world.coverage_cell) / 144.0;
        measures.set_item("moves", self.step)?;
        measures.set_item("reward", totals.reward)?;
        measures.set_item("distance_ft", totals.distance_in / 12.0)?;
        measures.set_item("box_touches", totals.box_touches)?;
        measures.set_item("box_pushing_steps", totals.box_pushing_steps)?;
        measures.set_item("box_distance_ft", totals.box_distance_in / 12.0)?;
        measures.set_item("area_sqft", f64::from(totals.covered_cells) * cell_sqft)?;
        info.set_item("measures", measures)?;
        Ok(info)
    }
}

/// The experiment and reward rules a robot needs, from the arguments every class takes.
fn setup(
    world: &str,
    architecture: &str,
    behavior: Option<&str>,
    max_steps: u32,
    sets: &[String],
) -> PyResult<(Arc<Experiment>, Arc<RewardRules>)> {
    let experiment = api::experiment(architecture, world, sets, 1, max_steps).map_err(failed)?;
    let behaviors = &experiment.plan().behaviors;
    let names: Vec<&str> = behaviors.iter().map(|behavior| behavior.name.as_str()).collect();
    let chosen = match behavior {
        Some(name) => behaviors.iter().find(|behavior| behavior.name == name).ok_or_else(|| {
            failed(format!(
                "architecture `{}` has no behavior `{name}`; its behaviors: {}",
                experiment.plan().architecture,
                names.join(", ")
            ))
        })?,
        None if behaviors.len() == 1 => &behaviors[0],
        None => {
            return Err(failed(format!(
                "architecture `{}` has {} behaviors; name the one whose rewards to use (behavior=): {}",
                experiment.plan().architecture,
                behaviors.len(),
                names.join(", ")
            )))
        }
    };
    if chosen.reward.is_empty() {
        return Err(failed(format!("behavior `{}` has no reward rules", chosen.name)));
    }
    let reward = Arc::new(RewardRules::of(chosen));
    Ok((Arc::new(experiment), reward))
}

/// The robot of `ObelixEnv`: reset and step one robot.
#[pyclass(module = "subsume._subsume")]
struct Obelix {
    robot: Robot,
}

#[pymethods]
impl Obelix {
    #[new]
    #[pyo3(signature = (world, architecture, behavior, max_steps, sets))]
    fn new(
        world: &str,
        architecture: &str,
        behavior: Option<&str>,
        max_steps: u32,
        sets: Vec<String>,
    ) -> PyResult<Obelix> {
        let (experiment, reward) = setup(world, architecture, behavior, max_steps, &sets)?;
        Ok(Obelix { robot: Robot::new(experiment, reward) })
    }

    /// Starts trial `trial` of a run with `seed`; returns the first percept's bits.
    fn reset(&mut self, seed: u64, trial: u32) -> u32 {
        self.robot.reset(seed, trial)
    }

    /// One move; returns the percept's bits, the reward and whether the trial is over.
    fn step(&mut self, action: usize) -> PyResult<(u32, f32, bool)> {
        check_action(&self.robot, action)?;
        if self.robot.environment.state().is_none() {
            return Err(failed("call reset() before step()"));
        }
        Ok(self.robot.step(action))
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.robot.info(py)
    }

    /// The dense index of a percept's bits among the robot's reachable states.
    fn state_index(&self, bits: u32) -> PyResult<usize> {
        state_index(&self.robot.experiment, bits)
    }

    #[getter]
    fn action_names(&self) -> Vec<String> {
        action_names(&self.robot.experiment)
    }

    #[getter]
    fn bit_names(&self) -> Vec<String> {
        bit_names(&self.robot.experiment)
    }

    #[getter]
    fn state_count(&self) -> usize {
        self.robot.experiment.profile().dense_state_count()
    }

    #[getter]
    fn max_steps(&self) -> u32 {
        self.robot.experiment.steps()
    }

    #[getter]
    fn world_name(&self) -> String {
        self.robot.environment.world().name.clone()
    }

    /// The world as it stands, drawn as `subsume render` draws a world.
    fn svg(&self) -> PyResult<String> {
        let state = self.robot.environment.state().ok_or_else(|| failed("call reset() before rendering"))?;
        let title =
            format!("{} trial {}, move {}", self.robot.environment.world().name, self.robot.trial + 1, self.robot.step);
        Ok(api::state_svg(self.robot.environment.world(), self.robot.environment.body(), state, &title))
    }

    /// The drawing as RGB pixels: (bytes, width, height).
    fn rgb<'py>(&self, py: Python<'py>, scale: f32) -> PyResult<(Bound<'py, PyBytes>, u32, u32)> {
        let svg = self.svg()?;
        let (pixels, width, height) = api::svg_rgb(&svg, scale).map_err(failed)?;
        Ok((PyBytes::new(py, &pixels), width, height))
    }
}

fn state_index(experiment: &Experiment, bits: u32) -> PyResult<usize> {
    experiment
        .profile()
        .dense_index(bits)
        .ok_or_else(|| failed(format!("{bits:#x} is not a state the robot can sense")))
}

fn action_names(experiment: &Experiment) -> Vec<String> {
    experiment.profile().actions.iter().map(|action| action.name.clone()).collect()
}

fn bit_names(experiment: &Experiment) -> Vec<String> {
    let profile = experiment.profile();
    (0..profile.state_bit_count()).map(|bit| profile.bit_name(bit)).collect()
}

fn check_action(robot: &Robot, action: usize) -> PyResult<()> {
    let count = robot.experiment.profile().actions.len();
    if action >= count {
        return Err(failed(format!(
            "action {action} is out of range: robot `{}` has {count} actions (0 to {})",
            robot.experiment.profile().name,
            count - 1
        )));
    }
    Ok(())
}

/// Many robots stepped in one call, for vectorised environments. A robot whose trial ended
/// starts its seed's next trial on the following step (gymnasium's next-step autoreset): that
/// step ignores its action and gives the new trial's first percept, reward 0.
#[pyclass(module = "subsume._subsume")]
struct ObelixBatch {
    robots: Vec<Robot>,
    ended: Vec<bool>,
}

#[pymethods]
impl ObelixBatch {
    #[new]
    #[pyo3(signature = (count, world, architecture, behavior, max_steps, sets))]
    fn new(
        count: usize,
        world: &str,
        architecture: &str,
        behavior: Option<&str>,
        max_steps: u32,
        sets: Vec<String>,
    ) -> PyResult<ObelixBatch> {
        if count == 0 || count > 1_000_000 {
            return Err(failed(format!("a batch holds 1 to 1,000,000 robots, not {count}")));
        }
        let (experiment, reward) = setup(world, architecture, behavior, max_steps, &sets)?;
        let robots = (0..count).map(|_| Robot::new(experiment.clone(), reward.clone())).collect();
        Ok(ObelixBatch { robots, ended: vec![false; count] })
    }

    /// Starts trial 0 of each robot's seed; the first percepts' bits as little-endian u32.
    fn reset<'py>(&mut self, py: Python<'py>, seeds: Vec<u64>) -> PyResult<Bound<'py, PyBytes>> {
        if seeds.len() != self.robots.len() {
            return Err(failed(format!("{} seeds for {} robots", seeds.len(), self.robots.len())));
        }
        let bits: Vec<u32> = self.robots.iter_mut().zip(seeds).map(|(robot, seed)| robot.reset(seed, 0)).collect();
        self.ended.iter_mut().for_each(|ended| *ended = false);
        Ok(PyBytes::new(py, &bytes_of_u32(&bits)))
    }

    /// One move of every robot (`actions`: one byte per robot). Returns the percepts' bits
    /// (u32), rewards (f32) and which trials ended (one byte each), all little-endian.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &[u8],
    ) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyBytes>, Bound<'py, PyBytes>)> {
        if actions.len() != self.robots.len() {
            return Err(failed(format!("{} actions for {} robots", actions.len(), self.robots.len())));
        }
        for (robot, &action) in self.robots.iter().zip(actions) {
            check_action(robot, usize::from(action))?;
            if robot.environment.state().is_none() {
                return Err(failed("call reset() before step()"));
            }
        }
        let robots = &mut self.robots;
        let ended = &mut self.ended;
        let (bits, rewards, truncated) = py.detach(|| {
            let mut bits = Vec::with_capacity(robots.len());
            let mut rewards = Vec::with_capacity(robots.len());
            let mut truncated = Vec::with_capacity(robots.len());
            for ((robot, &action), ended) in robots.iter_mut().zip(actions).zip(ended.iter_mut()) {
                if *ended {
                    let (seed, trial) = (robot.seed, robot.trial + 1);
                    bits.push(robot.reset(seed, trial));
                    rewards.push(0.0f32);
                    truncated.push(0u8);
                    *ended = false;
                    continue;
                }
                let (now, reward, over) = robot.step(usize::from(action));
                bits.push(now);
                rewards.push(reward);
                truncated.push(u8::from(over));
                *ended = over;
            }
            (bits, rewards, truncated)
        });
        let rewards: Vec<u8> = rewards.iter().flat_map(|reward| reward.to_le_bytes()).collect();
        Ok((PyBytes::new(py, &bytes_of_u32(&bits)), PyBytes::new(py, &rewards), PyBytes::new(py, &truncated)))
    }

    fn info<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyDict>> {
        self.robots.get(index).ok_or_else(|| failed(format!("no robot {index}")))?.info(py)
    }

    /// The dense state indices (little-endian u32) of percept bits as `step` and `reset` give them.
    fn state_indices<'py>(&self, py: Python<'py>, bits: &[u8]) -> PyResult<Bound<'py, PyBytes>> {
        let experiment = &self.robots[0].experiment;
        let indices = bits
            .chunks_exact(4)
            .map(|word| {
                state_index(experiment, u32::from_le_bytes([word[0], word[1], word[2], word[3]])).map(|i| i as u32)
            })
            .collect::<PyResult<Vec<u32>>>()?;
        Ok(PyBytes::new(py, &bytes_of_u32(&indices)))
    }

    #[getter]
    fn action_names(&self) -> Vec<String> {
        action_names(&self.robots[0].experiment)
    }

    #[getter]
    fn bit_names(&self) -> Vec<String> {
        bit_names(&self.robots[0].experiment)
    }

    #[getter]
    fn state_count(&self) -> usize {
        self.robots[0].experiment.profile().dense_state_count()
    }
}

fn bytes_of_u32(values: &[u32]) -> Vec<u8> {
    values.iter().flat_map(|value| value.to_le_bytes()).collect()
}

/// Compiles an architecture (its text, a path, or a shipped one's name). Returns whether it
/// compiled, the plan as JSON and as its stable text (empty when it did not), the diagnostics
/// as JSON, and their rendering.
#[pyfunction]
fn compile(source: &str) -> PyResult<(bool, String, String, String, String)> {
    let (file, compiled) = api::compile(source).map_err(failed)?;
    let diagnostics = serde_json::Value::Array(api::diagnostics_json(&file, &compiled)).to_string();
    let rendered = api::rendered_diagnostics(&file, &compiled);
    match &compiled.plan {
        Some(plan) => {
            let json = serde_json::to_string(plan).map_err(|error| failed(error.to_string()))?;
            Ok((true, json, subsume_dsl::emit::plan_text(plan), diagnostics, rendered))
        }
        None => Ok((false, String::new(), String::new(), diagnostics, rendered)),
    }
}

/// Formats architecture text in the canonical layout (as `subsume fmt`).
#[pyfunction]
fn format(text: &str) -> PyResult<String> {
    subsume_dsl::format_bytes("<text>", text.as_bytes()).map_err(|problem| failed(problem.rendered()))
}

/// One run as `subsume run` makes it: its JSON report, and its trace when asked.
#[pyfunction]
#[pyo3(signature = (architecture, world, trials, steps, seed, sets, trace))]
#[allow(clippy::too_many_arguments)] // the Python function's arguments, one to one
fn run(
    py: Python<'_>,
    architecture: &str,
    world: &str,
    trials: u32,
    steps: u32,
    seed: u64,
    sets: Vec<String>,
    trace: bool,
) -> PyResult<(String, Option<String>)> {
    let experiment = api::experiment(architecture, world, &sets, trials, steps).map_err(failed)?;
    py.detach(|| api::run(&experiment, seed, trace)).map_err(failed)
}

/// `subsume ab ARGUMENTS...`: the JSON document `ab --json` writes.
#[pyfunction]
fn ab(py: Python<'_>, arguments: Vec<String>) -> PyResult<String> {
    py.detach(|| api::ab(&arguments)).map_err(failed)
}

/// `subsume study FILE --out OUT ARGUMENTS...`: the study's results.json.
#[pyfunction]
fn study(py: Python<'_>, file: &str, out: &str, arguments: Vec<String>) -> PyResult<String> {
    py.detach(|| api::study(file, std::path::Path::new(out), &arguments)).map_err(failed)
}

#[pymodule]
fn _subsume(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("SubsumeError", module.py().get_type::<SubsumeError>())?;
    module.add_class::<Obelix>()?;
    module.add_class::<ObelixBatch>()?;
    module.add_function(wrap_pyfunction!(compile, module)?)?;
    module.add_function(wrap_pyfunction!(format, module)?)?;
    module.add_function(wrap_pyfunction!(run, module)?)?;
    module.add_function(wrap_pyfunction!(ab, module)?)?;
    module.add_function(wrap_pyfunction!(study, module)?)?;
    Ok(())
}
