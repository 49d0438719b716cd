//! The front door of every run: an [`Experiment`] is built once from a compiled architecture
//! (its plan and the robot profile it resolved), a world, `--set` overrides, the trial counts
//! and tables to load. Building it checks all of them together and reports every problem;
//! once built, it runs any seed, and the same seed always gives the same numbers.

use crate::learn::codec::StateCodec;
use crate::run::agent::Agent;
use crate::run::file_overrides::{self, Target};
use crate::run::report::RunReport;
use crate::run::tables_file::{TableLayout, TablesFile};
use crate::run::trace::Trace;
use crate::run::trial::run_trials;
use crate::sim::body::RobotBody;
use crate::sim::world::World;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use subsume_dsl::diagnostic::Diagnostic;
use subsume_dsl::file_problems::FileProblems;
use subsume_dsl::overrides::{apply_override, check_overridden_plan};
use subsume_dsl::plan::Plan;
use subsume_dsl::robot::RobotProfile;
use subsume_dsl::source::SourceFile;

/// The most trials of one run: far above any protocol of the studies, and a bound on the
/// per-trial records of a trace.
pub const MAX_TRIALS: u32 = 1_000_000;

/// The most moves of one trial.
pub const MAX_STEPS: u32 = 100_000_000;

/// One run's shape: trials of `steps` moves, every draw derived from `seed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Protocol {
    pub trials: u32,
    pub steps: u32,
    pub seed: u64,
}

/// A text and the name it is shown under in messages (a path, or `<built-in ...>`).
#[derive(Debug, Clone, Copy)]
pub struct NamedText<'a> {
    pub origin: &'a str,
    pub text: &'a str,
}

/// A table file's text, and whether one without a checksum may be loaded.
#[derive(Debug, Clone, Copy)]
pub struct TablesText<'a> {
    pub file: NamedText<'a>,
    pub unsigned: UnsignedTables,
}

/// What to do with a table file that carries no checksum (format version 1, from before
/// checksums): such a file cannot show that it was damaged or edited, so it is refused unless
/// the user says it is meant (`--allow-unsigned`: old files, or tables written on purpose).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnsignedTables {
    Refuse,
    Load,
}

/// Everything an experiment is made of, before it is checked.
pub struct ExperimentSetup<'a> {
    /// The compiled plan and the robot profile the compiler resolved for it.
    pub plan: Plan,
    pub profile: RobotProfile,
    /// The world file's text; it is checked against the robot's body.
    pub world: NamedText<'a>,
    /// `KEY=VALUE` overrides, applied in order, each checked like the architecture file.
    pub overrides: &'a [String],
    /// A table file to reload before every trial (the transfer protocol of [M97]).
    pub tables: Option<TablesText<'a>>,
    pub trials: u32,
    pub steps: u32,
}

/// Why an experiment cannot be built. A setup gathers every problem before it refuses.
#[derive(Debug, Clone)]
pub enum SetupProblem {
    /// Trial or move counts out of range.
    Protocol(String),
    /// Override number `index` is not valid; its diagnostics refer to `source`, the override's text.
    Override {
        index: usize,
        source: SourceFile,
        diagnostics: Vec<Diagnostic>,
    },
    /// World or robot override number `index` (`text`) cannot be applied.
    Setting {
        index: usize,
        text: String,
        message: String,
    },
    /// The plan after every override is not runnable.
    Plan(String),
    /// The robot profile after its overrides is not valid, or no longer fits the plan.
    Robot(String),
    /// The world file, or the world after its overrides, is not valid: every problem found.
    World(FileProblems),
    Tables(String),
}

impl std::fmt::Display for SetupProblem {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetupProblem::Setting { text, message, .. } => write!(formatter, "--set {text}: {message}"),
            SetupProblem::Protocol(message)
            | SetupProblem::Robot(message)
            | SetupProblem::Plan(message)
            | SetupProblem::Tables(message) => write!(formatter, "{message}"),
            SetupProblem::World(problems) => write!(formatter, "{problems}"),
            SetupProblem::Override { source, diagnostics, .. } => {
                let messages: Vec<String> = diagnostics
                    .iter()
                    .map(|diagnostic| format!("{} {}", diagnostic.code.as_str(), diagnostic.message))
                    .collect();
                write!(formatter, "override `{}`: {}", source.text, messages.join("; "))
            }
        }
    }
}

/// A checked experiment, ready to run any seed.
#[derive(Debug, Clone)]
pub struct Experiment {
    plan: Plan,
    profile: Arc<RobotProfile>,
    body: Arc<RobotBody>,
    codec: StateCodec,
    world: Arc<World>,
    trials: u32,
    steps: u32,
    tables: Option<Arc<TablesFile>>,
    /// The overrides it was set up with, which every run's report records.
    overrides: Vec<String>,
    /// Overrides that drew only warnings: the experiment runs, and the caller shows them.
    warnings: Vec<SetupProblem>,
}

/// How one run of an experiment differs from its defaults.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Record where the robot and boxes went, and what was covered.
    pub record_trace: bool,
    /// Reload these tables before every trial, in place of the experiment's own table file (a
    /// study passes the tables an earlier experiment learned with the same seed). They must
    /// have been checked with [`Experiment::accepts_layout`].
    pub reload_tables: Option<&'a TablesFile>,
}

/// What one run gives.
pub struct RunOutput {
    pub report: RunReport,
    pub trace: Option<Trace>,
    /// The agent as the run left it, for saving its tables.
    pub agent: Agent,
}

impl RunOutput {
    /// The learned tables at the end of the run, as a table file.
    pub fn tables(&self) -> TablesFile {
        TablesFile::from_agent(&self.agent)
    }
}

/// The key an override `KEY=VALUE` sets, trimmed: two overrides of one key set the same thing.
pub fn override_key(text: &str) -> &str {
    text.split_once('=').map_or(text, |(key, _)| key).trim()
}

/// The profile with `--set robot.KEY=VALUE` edits, checked as a profile file would be, and
/// required to keep the state encoding and actions the plan was compiled against.
fn edited_profile(
    profile: RobotProfile,
    plan: &Plan,
    edits: &[(usize, &String, &str)],
) -> Result<RobotProfile, Vec<SetupProblem>> {
    if edits.is_empty() {
        return Ok(profile);
    }
    let name = profile.name.clone();
    let mut document = toml::Table::try_from(&profile)
        .map_err(|error| vec![SetupProblem::Robot(format!("robot `{name}`: {error}"))])?;
    let mut problems = Vec::new();
    for (index, text, edit) in edits {
        if let Err(message) = file_overrides::apply(&mut document, edit) {
            problems.push(SetupProblem::Setting { index: *index, text: text.to_string(), message });
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let listed: Vec<String> = edits.iter().map(|(_, text, _)| format!("--set {text}")).collect();
    let origin = format!("`{name}` after {}", listed.join(" "));
    let edited =
        RobotProfile::from_document(&origin, document).map_err(|error| vec![SetupProblem::Robot(error.to_string())])?;
    let bits: Vec<String> = (0..edited.state_bit_count()).map(|bit| edited.bit_name(bit)).collect();
    let actions: Vec<String> = edited.actions.iter().map(|action| action.name.clone()).collect();
    if bits != plan.state_bits || actions != plan.actions || edited.forward_action_index() != plan.forward_action {
        return Err(vec![SetupProblem::Robot(format!(
            "robot `{name}`: these overrides change the state bits or actions the architecture was compiled \
             against; write a profile file with the change instead"
        ))]);
    }
    Ok(edited)
}

/// The world with `--set world.KEY=VALUE` edits, checked as the world file would be; `None`
/// when an edit itself could not be applied (reported into `problems`).
fn edited_world(
    world: NamedText,
    edits: &[(usize, &String, &str)],
    body: &RobotBody,
    problems: &mut Vec<SetupProblem>,
) -> Result<Option<World>, FileProblems> {
    let mut document: toml::Table = match toml::from_str(world.text) {
        Ok(document) => document,
        // The file itself is broken: report it as the file would be reported.
        Err(_) => return World::from_toml(world.origin, world.text, body).map(Some),
    };
    let before = problems.len();
    for (index, text, edit) in edits {
        if let Err(message) = file_overrides::apply(&mut document, edit) {
            problems.push(SetupProblem::Setting { index: *index, text: text.to_string(), message });
        }
    }
    if problems.len() > before {
        return Ok(None);
    }
    let listed: Vec<String> = edits.iter().map(|(_, text, _)| format!("--set {text}")).collect();
    let origin = format!("{} after {}", world.origin, listed.join(" "));
    World::from_document(&origin, document, body).map(Some)
}

impl Experiment {
    /// Checks a setup: counts, every override (in order), the resulting plan, the world against
    /// the robot's body, the table file against the plan. Every problem found is returned.
    pub fn new(setup: ExperimentSetup) -> Result<Experiment, Vec<SetupProblem>> {
        let mut problems = Vec::new();
        if !(1..=MAX_TRIALS).contains(&setup.trials) || !(1..=MAX_STEPS).contains(&setup.steps) {
            problems.push(SetupProblem::Protocol(format!(
                "trials must be from 1 to {MAX_TRIALS} and steps from 1 to {MAX_STEPS} (found {} trials of {} steps)",
                setup.trials, setup.steps
            )));
        }
        let mut plan = setup.plan;
        // The same key twice would silently keep the last value: refuse it.
        for (index, text) in setup.overrides.iter().enumerate() {
            let key =
                |text: &str| text.split_once('=').map_or(text.trim().to_string(), |(key, _)| key.trim().to_string());
            if setup.overrides[..index].iter().any(|earlier| key(earlier) == key(text)) {
                problems.push(SetupProblem::Setting {
                    index,
                    text: text.clone(),
                    message: format!("`{}` is set twice; give it once", key(text)),
                });
            }
        }
        let mut edits = (Vec::new(), Vec::new());
        let mut plan_overrides = Vec::new();
        for (index, text) in setup.overrides.iter().enumerate() {
            match file_overrides::target_of(text) {
                (Target::World, edit) => edits.0.push((index, text, edit)),
                (Target::Robot, edit) => edits.1.push((index, text, edit)),
                (Target::Plan, _) => plan_overrides.push((index, text)),
            }
        }
        let (world_edits, robot_edits) = edits;
        // A profile whose edits fail is reported, and the rest is checked against the original.
        let profile = match edited_profile(setup.profile.clone(), &plan, &robot_edits) {
            Ok(profile) => profile,
            Err(mut found) => {
                problems.append(&mut found);
                setup.profile
            }
        };
        let mut warnings = Vec::new();
        for (index, text) in plan_overrides {
            if let Err((source, diagnostics)) = apply_override(&mut plan, text, Some(&profile)) {
                // An override that only draws warnings (it sets what nothing uses) runs.
                let problem = SetupProblem::Override { index, source, diagnostics };
                if matches!(&problem, SetupProblem::Override { diagnostics, .. } if diagnostics.iter().any(Diagnostic::is_error))
                {
                    problems.push(problem);
                } else {
                    warnings.push(problem);
                }
            }
        }
        if let Err(message) = check_overridden_plan(&plan) {
            problems.push(SetupProblem::Plan(message));
        }
        let body = RobotBody::from_profile(&profile);
        let codec = StateCodec::from_profile(&profile);
        let world = if world_edits.is_empty() {
            World::from_toml(setup.world.origin, setup.world.text, &body).map(Some)
        } else {
            edited_world(setup.world, &world_edits, &body, &mut problems)
        };
        let world = world.unwrap_or_else(|found| {
            problems.push(SetupProblem::World(found));
            None
        });
        let tables = match setup.tables {
            None => None,
            Some(TablesText { file, unsigned }) => {
                let layout = TableLayout::of_plan(&plan, &codec);
                match TablesFile::from_json(file.origin, file.text, unsigned)
                    .and_then(|tables| tables.check_fits(&layout, &codec, file.origin).map(|()| tables))
                {
                    Ok(tables) => Some(Arc::new(tables)),
                    Err(message) => {
                        problems.push(SetupProblem::Tables(message));
                        None
                    }
                }
            }
        };
        match world {
            Some(world) if problems.is_empty() => Ok(Experiment {
                plan,
                profile: Arc::new(profile),
                body: Arc::new(body),
                codec,
                world: Arc::new(world),
                trials: setup.trials,
                steps: setup.steps,
                tables,
                overrides: setup.overrides.to_vec(),
                warnings,
            }),
            _ => Err(problems),
        }
    }

    /// The `KEY=VALUE` overrides it was set up with, in order.
    pub(crate) fn overrides(&self) -> &[String] {
        &self.overrides
    }

    /// Runs the experiment with one seed.
    pub fn run(&self, seed: u64, options: RunOptions) -> RunOutput {
        let tables = options.reload_tables.or(self.tables.as_deref());
        let world = self.world.for_run(seed);
        run_trials(self, &world, self.protocol(seed), tables, options.record_trace)
    }

    /// How this experiment's learned tables are laid out.
    pub fn table_layout(&self) -> TableLayout {
        TableLayout::of_plan(&self.plan, &self.codec)
    }

    /// Checks that tables laid out as `layout` (another experiment's, say) can be reloaded
    /// into this one's runs.
    pub fn accepts_layout(&self, layout: &TableLayout, origin: &str) -> Result<(), String> {
        self.table_layout().check_accepts(layout, origin)
    }

    pub(crate) fn protocol(&self, seed: u64) -> Protocol {
        Protocol { trials: self.trials, steps: self.steps, seed }
    }

    /// The plan after every override.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    pub fn profile(&self) -> &RobotProfile {
        &self.profile
    }

    pub fn body(&self) -> &RobotBody {
        &self.body
    }

    /// The world as its file gives it: without the layout of a world that draws one per run.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world a run with `seed` takes place in.
    pub fn world_for(&self, seed: u64) -> std::borrow::Cow<'_, World> {
        self.world.for_run(seed)
    }

    pub(crate) fn codec(&self) -> &StateCodec {
        &self.codec
    }

    pub fn trials(&self) -> u32 {
        self.trials
    }

    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Overrides that drew only warnings.
    pub fn warnings(&self) -> &[SetupProblem] {
        &self.warnings
    }

    /// The table file this experiment reloads before every trial, if any.
    pub fn tables(&self) -> Option<&TablesFile> {
        self.tables.as_deref()
    }
}
