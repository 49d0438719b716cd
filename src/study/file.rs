//! The study file: experiments (architecture, world, protocol, overrides, tables to load), the
//! published figures to print beside ours, the comparisons whose direction must hold, and the
//! pictures to draw. Everything is checked before any run starts; errors name file and line.

use crate::embedded::{self, Origin};
use crate::inputs::{print_diagnostics, profile_library_for};
use crate::study::readings::Reading;
use crate::study::stats::{Verdict, DEFAULT_MIN_PAIRS};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use subsume_dsl::source::SourceFile;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, SetupProblem};
use subsume_runtime::run::measure_info::{measure_info, Direction};
use subsume_runtime::run::report::RunReport;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    name: Spanned<String>,
    title: String,
    #[serde(default)]
    description: String,
    experiments: Vec<ExperimentFile>,
    #[serde(default)]
    figures: Vec<FigureFile>,
    #[serde(default)]
    comparisons: Vec<ComparisonFile>,
    #[serde(default)]
    curves: Vec<CurveFile>,
    #[serde(default)]
    bars: Vec<BarsFile>,
    #[serde(default)]
    trajectories: Vec<Spanned<String>>,
    /// The least paired seeds for a verdict (default 10).
    #[serde(default)]
    min_seeds: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    id: Spanned<String>,
    #[serde(default)]
    label: String,
    architecture: Spanned<String>,
    world: Spanned<String>,
    trials: Spanned<u32>,
    steps: Spanned<u32>,
    #[serde(default)]
    set: Vec<Spanned<String>>,
    #[serde(default)]
    load_tables_from: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FigureFile {
    table: String,
    row: String,
    experiment: Spanned<String>,
    measure: Spanned<String>,
    published: f64,
    #[serde(default)]
    source: String,
    /// `false` for a published figure that the published definitions cannot produce.
    #[serde(default = "yes")]
    reproducible: bool,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ComparisonFile {
    claim: String,
    source: String,
    measure: Spanned<String>,
    /// Compare `measure` minus this measure, per seed, instead of `measure` itself.
    #[serde(default)]
    relative_to: Option<Spanned<String>>,
    a: Spanned<String>,
    b: Spanned<String>,
    expect: Spanned<Expectation>,
    /// The equivalence margin, in the measure's unit; a tenth of B's mean when absent.
    #[serde(default)]
    margin: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveFile {
    title: String,
    behavior: Spanned<String>,
    experiments: Vec<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BarsFile {
    title: String,
    measure: Spanned<String>,
    experiments: Vec<Spanned<String>>,
}

/// What a comparison claims, in the measure's own direction: A better or B better (for a
/// measure that has a better direction), A higher or A lower (for one that has none, and for
/// a `relative_to` difference), or the two equivalent within a margin ("does not help").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Expectation {
    ABetter,
    BBetter,
    AHigher,
    ALower,
    Equivalent,
}

impl Expectation {
    /// Whether a verdict bears the claim out.
    pub fn holds(self, verdict: Verdict) -> bool {
        matches!(
            (self, verdict),
            (Expectation::ABetter, Verdict::ABetter)
                | (Expectation::BBetter, Verdict::AWorse)
                | (Expectation::AHigher, Verdict::AHigher)
                | (Expectation::ALower, Verdict::ALower)
                | (Expectation::Equivalent, Verdict::Equivalent)
        )
    }
}

/// A checked study, ready to run.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file's name, with `@READING` for a reading other than the default.
    pub name: String,
    /// The reading the study was loaded under.
    pub reading: Reading,
    /// The worlds of the study file that the reading swapped, as the file writes them.
    pub worlds_swapped: Vec<String>,
    pub title: String,
    pub description: String,
    /// A hash of the study's text and every file it uses, so that partial results of one
    /// version of a study are never merged with another's.
    pub fingerprint: String,
    pub experiments: Vec<Experiment>,
    pub figures: Vec<Figure>,
    pub comparisons: Vec<Comparison>,
    pub curves: Vec<Curve>,
    pub bars: Vec<Bars>,
    pub trajectories: Vec<usize>,
    /// The least paired seeds for a verdict.
    pub min_seeds: usize,
}

/// One experiment of a study: a checked run setup under the study's name for it.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub id: String,
    pub label: String,
    pub setup: subsume_runtime::run::Experiment,
    /// Reload the tables this earlier experiment learned with the same seed, before every trial.
    pub load_tables_from: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Figure {
    pub table: String,
    pub row: String,
    pub experiment: String,
    pub measure: String,
    pub published: f64,
    pub source: String,
    /// A published figure that the published definitions cannot produce (a zero-reward share of
    /// a reward table without a zero case): shown, never compared.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub reproducible: bool,
}

fn is_true(value: &bool) -> bool {
    *value
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Comparison {
    pub claim: String,
    pub source: String,
    pub measure: String,
    /// When set, each arm's value per seed is `measure` minus this measure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_to: Option<String>,
    pub a: String,
    pub b: String,
    pub expect: Expectation,
    /// The equivalence margin stated for this claim, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct Curve {
    pub title: String,
    pub behavior: String,
    pub experiments: Vec<String>,
}

#[derive(Debug, Clone)]
pub struct Bars {
    pub title: String,
    pub measure: String,
    pub experiments: Vec<String>,
}

/// Where in the study file a value was written, as `path:line:col`.
struct Located<'a> {
    origin: &'a str,
    text: &'a str,
}

impl Located<'_> {
    fn at<T>(&self, spanned: &Spanned<T>) -> String {
        let source = SourceFile::new(self.origin, self.text);
        let (line, column) = source.line_column(spanned.span().start);
        format!("{}:{line}:{column}", self.origin)
    }
}

/// Loads and checks a study: every file it names exists and compiles, every override and
/// measure is valid, tables load only into experiments that can take them. All problems are
/// gathered; none of them lets a run start.
pub fn load_study(path: &Path) -> Result<Study, String> {
    let (origin, text) = embedded::read_named("studies", "toml", path)?;
    load_study_text(origin, &text, &Reading::as_written())
}

/// Loads a built-in study under a reading: the reading's overrides and swapped maps in every
/// experiment.
pub fn load_builtin_study_under(path: &str, reading: &Reading) -> Result<Study, String> {
    let (origin, text) = embedded::read_builtin(Path::new(""), path)?;
    load_study_text(origin, &text, reading)
}

/// Checks a study given as text; paths in it are relative to the origin's directory.
pub fn load_study_text(origin: Origin, text: &str, reading: &Reading) -> Result<Study, String> {
    let text = text.to_string();
    let origin_name = origin.describe();
    let parsed: StudyFile = toml::from_str(&text).map_err(|error| {
        let location = error
            .span()
            .map(|span| {
                let (line, column) = SourceFile::new(&origin_name, &text).line_column(span.start);
                format!("{origin_name}:{line}:{column}")
            })
            .unwrap_or_else(|| origin_name.clone());
        format!("{location}: {}", error.message())
    })?;
    let located = Located { origin: &origin_name, text: &text };
    let directory = match &origin {
        Origin::Disk(path) => path.parent().map(Path::to_path_buf).unwrap_or_default(),
        Origin::Builtin(name) => Path::new(name).parent().map(Path::to_path_buf).unwrap_or_default(),
    };
    let mut problems: Vec<String> = Vec::new();
    // Names become file and folder names of the report: they may not reach outside it.
    if !is_file_name(parsed.name.get_ref()) {
        problems.push(format!(
            "{}: study name `{}` must be letters, digits, `-`, `_` or `.`, not starting with `.`",
            located.at(&parsed.name),
            parsed.name.get_ref()
        ));
    }
    for experiment in &parsed.experiments {
        if !is_file_name(experiment.id.get_ref()) {
            problems.push(format!(
                "{}: experiment id `{}` must be letters, digits, `-`, `_` or `.`, not starting with `.`",
                located.at(&experiment.id),
                experiment.id.get_ref()
            ));
        }
    }
    let mut fingerprint_text = text.clone();
    if !reading.is_default() {
        // A reading changes what every experiment runs: its runs are never mixed with another's.
        fingerprint_text.push_str(&serde_json::to_string(reading).map_err(|error| error.to_string())?);
    }
    let mut worlds_swapped = Vec::new();
    let mut experiments: Vec<Experiment> = Vec::new();
    for experiment in &parsed.experiments {
        let id = experiment.id.get_ref().clone();
        if experiments.iter().any(|earlier| earlier.id == id) {
            problems.push(format!("{}: experiment `{id}` is defined twice", located.at(&experiment.id)));
            continue;
        }
        if reading.worlds.contains_key(experiment.world.get_ref())
            && !worlds_swapped.contains(experiment.world.get_ref())
        {
            worlds_swapped.push(experiment.world.get_ref().clone());
        }
        match load_experiment(&origin, &directory, experiment, &experiments, &located, &mut fingerprint_text, reading) {
            Ok(loaded) => experiments.push(loaded),
            Err(mut errors) => problems.append(&mut errors),
        }
    }
    let ids: Vec<&str> = experiments.iter().map(|experiment| experiment.id.as_str()).collect();
    let find = |name: &Spanned<String>, problems: &mut Vec<String>| -> Option<usize> {
        let found = ids.iter().position(|id| *id == name.get_ref());
        if found.is_none() {
            let hint = subsume_dsl::suggest::did_you_mean(name.get_ref(), ids.iter().copied())
                .map_or(String::new(), |hint| format!("; {hint}"));
            problems.push(format!("{}: no experiment `{}`{hint}", located.at(name), name.get_ref()));
        }
        found
    };
    let check_measure = |experiment: usize, measure: &Spanned<String>, problems: &mut Vec<String>| {
        let names = measure_names(&experiments[experiment]);
        if !names.iter().any(|name| name == measure.get_ref()) {
            let hint = subsume_dsl::suggest::did_you_mean(measure.get_ref(), names.iter().map(String::as_str))
                .map_or(String::new(), |hint| format!("; {hint}"));
            problems.push(format!(
                "{}: experiment `{}` has no measure `{}`{hint}",
                located.at(measure),
                experiments[experiment].id,
                measure.get_ref()
            ));
        }
    };
    let mut figures = Vec::new();
    for figure in &parsed.figures {
        if let Some(index) = find(&figure.experiment, &mut problems) {
            check_measure(index, &figure.measure, &mut problems);
            figures.push(Figure {
                table: figure.table.clone(),
                row: figure.row.clone(),
                experiment: figure.experiment.get_ref().clone(),
                measure: figure.measure.get_ref().clone(),
                published: figure.published,
                source: figure.source.clone(),
                reproducible: figure.reproducible,
            });
        }
    }
    let mut comparisons = Vec::new();
    for comparison in &parsed.comparisons {
        let (a, b) = (find(&comparison.a, &mut problems), find(&comparison.b, &mut problems));
        if let (Some(a), Some(b)) = (a, b) {
            check_measure(a, &comparison.measure, &mut problems);
            check_measure(b, &comparison.measure, &mut problems);
            if let Some(relative) = &comparison.relative_to {
                check_measure(a, relative, &mut problems);
                check_measure(b, relative, &mut problems);
            }
            let direction = comparison_direction(comparison.measure.get_ref(), comparison.relative_to.is_some());
            let expect = *comparison.expect.get_ref();
            let directional = matches!(expect, Expectation::ABetter | Expectation::BBetter);
            if directional && direction == Direction::Neither {
                problems.push(format!(
                    "{}: `{}` has no better direction{}; expect `a_higher` or `a_lower` instead",
                    located.at(&comparison.expect),
                    comparison.measure.get_ref(),
                    if comparison.relative_to.is_some() { " once taken relative to another measure" } else { "" }
                ));
            }
            if matches!(expect, Expectation::AHigher | Expectation::ALower) && direction != Direction::Neither {
                problems.push(format!(
                    "{}: `{}` has a better direction; expect `a_better` or `b_better` instead",
                    located.at(&comparison.expect),
                    comparison.measure.get_ref()
                ));
            }
            if let Some(margin) = comparison.margin {
                if !(margin.is_finite() && margin > 0.0) {
                    problems.push(format!(
                        "{}: `margin` must be a positive number, found {margin}",
                        located.at(&comparison.expect)
                    ));
                }
            }
            comparisons.push(Comparison {
                claim: comparison.claim.clone(),
                source: comparison.source.clone(),
                measure: comparison.measure.get_ref().clone(),
                relative_to: comparison.relative_to.as_ref().map(|relative| relative.get_ref().clone()),
                a: comparison.a.get_ref().clone(),
                b: comparison.b.get_ref().clone(),
                expect: *comparison.expect.get_ref(),
                margin: comparison.margin,
            });
        }
    }
    let mut curves = Vec::new();
    for curve in &parsed.curves {
        let members: Vec<Option<usize>> = curve.experiments.iter().map(|id| find(id, &mut problems)).collect();
        for index in members.iter().flatten() {
            if !experiments[*index]
                .setup
                .plan()
                .behaviors
                .iter()
                .any(|behavior| &behavior.name == curve.behavior.get_ref())
            {
                problems.push(format!(
                    "{}: experiment `{}` has no behavior `{}`",
                    located.at(&curve.behavior),
                    experiments[*index].id,
                    curve.behavior.get_ref()
                ));
            }
        }
        curves.push(Curve {
            title: curve.title.clone(),
            behavior: curve.behavior.get_ref().clone(),
            experiments: curve.experiments.iter().map(|id| id.get_ref().clone()).collect(),
        });
    }
    let mut bars = Vec::new();
    for chart in &parsed.bars {
        for id in &chart.experiments {
            if let Some(index) = find(id, &mut problems) {
                check_measure(index, &chart.measure, &mut problems);
            }
        }
        bars.push(Bars {
            title: chart.title.clone(),
            measure: chart.measure.get_ref().clone(),
            experiments: chart.experiments.iter().map(|id| id.get_ref().clone()).collect(),
        });
    }
    let trajectories = parsed.trajectories.iter().filter_map(|id| find(id, &mut problems)).collect();
    if !problems.is_empty() {
        return Err(format!("{origin_name} is not a valid study; nothing was run:\n  {}", problems.join("\n  ")));
    }
    Ok(Study {
        name: if reading.is_default() {
            parsed.name.into_inner()
        } else {
            format!("{}@{}", parsed.name.get_ref(), reading.id)
        },
        reading: reading.clone(),
        worlds_swapped,
        title: parsed.title,
        description: parsed.description,
        fingerprint: fingerprint(&fingerprint_text),
        experiments,
        figures,
        comparisons,
        curves,
        bars,
        trajectories,
        min_seeds: parsed.min_seeds.unwrap_or(DEFAULT_MIN_PAIRS),
    })
}

/// Whether a name is safe as a file name inside the output folder.
fn is_file_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// Which way a comparison's quantity improves: its measure's direction, or none for a
/// difference of two measures.
pub fn comparison_direction(measure: &str, relative: bool) -> Direction {
    if relative {
        return Direction::Neither;
    }
    measure_info(measure).map_or(Direction::Neither, |(info, _)| info.direction)
}

/// The measures a run of this experiment reports.
pub fn measure_names(experiment: &Experiment) -> Vec<String> {
    RunReport::measure_names(experiment.setup.plan().behaviors.iter().map(|behavior| behavior.name.as_str()))
}

fn load_experiment(
    origin: &Origin,
    directory: &Path,
    experiment: &ExperimentFile,
    earlier: &[Experiment],
    located: &Located,
    fingerprint_text: &mut String,
    reading: &Reading,
) -> Result<Experiment, Vec<String>> {
    let id = experiment.id.get_ref();
    let mut problems = Vec::new();
    let architecture = embedded::read_beside(origin, directory, experiment.architecture.get_ref());
    let world_path = reading.worlds.get(experiment.world.get_ref()).unwrap_or(experiment.world.get_ref());
    let world = embedded::read_beside(origin, directory, world_path);
    let ((architecture_origin, architecture_text), (world_origin, world_text)) = match (architecture, world) {
        (Ok(architecture), Ok(world)) => (architecture, world),
        (architecture, world) => {
            if let Err(error) = architecture {
                problems.push(format!("{}: {error}", located.at(&experiment.architecture)));
            }
            if let Err(error) = world {
                problems.push(format!("{}: {error}", located.at(&experiment.world)));
            }
            return Err(problems);
        }
    };
    fingerprint_text.push_str(&architecture_text);
    fingerprint_text.push_str(&world_text);
    let architecture_path = match &architecture_origin {
        Origin::Disk(path) => path.clone(),
        Origin::Builtin(name) => PathBuf::from(name),
    };
    let library = profile_library_for(&architecture_path);
    let (source, compiled) =
        subsume_dsl::compile_bytes(&architecture_origin.describe(), architecture_text.as_bytes(), &library);
    let (Some(plan), Some(profile)) = (compiled.plan.clone(), compiled.profile.clone()) else {
        print_diagnostics(&source, &compiled);
        problems.push(format!(
            "{}: {} has errors (shown above)",
            located.at(&experiment.architecture),
            architecture_origin.describe()
        ));
        return Err(problems);
    };
    // The profile's canonical JSON: stable bytes whatever file or built-in copy it came from.
    fingerprint_text.push_str(&serde_json::to_string(&profile).map_err(|error| vec![error.to_string()])?);
    let learns =
        plan.behaviors.iter().any(|behavior| matches!(behavior.control, subsume_dsl::plan::Control::Learned(_)));
    let mut overrides: Vec<String> = experiment.set.iter().map(|text| text.get_ref().clone()).collect();
    let from_reading: Vec<String> = reading.overrides_for(learns, &overrides).cloned().collect();
    overrides.extend(from_reading);
    let world_name = world_origin.describe();
    let setup = subsume_runtime::run::Experiment::new(ExperimentSetup {
        plan,
        profile,
        world: NamedText { origin: &world_name, text: &world_text },
        overrides: &overrides,
        tables: None,
        trials: *experiment.trials.get_ref(),
        steps: *experiment.steps.get_ref(),
    });
    let setup = match setup {
        Ok(setup) => setup,
        Err(setup_problems) => {
            for problem in setup_problems {
                let at = match &problem {
                    SetupProblem::Protocol(_) => located.at(&experiment.trials),
                    SetupProblem::Override { index, .. } | SetupProblem::Setting { index, .. } => {
                        match experiment.set.get(*index) {
                            Some(written) => located.at(written),
                            // An override the reading added, not the file.
                            None => format!("{} (reading `{}`)", located.at(&experiment.id), reading.id),
                        }
                    }
                    SetupProblem::Plan(_) | SetupProblem::Robot(_) | SetupProblem::Tables(_) => {
                        located.at(&experiment.id)
                    }
                    SetupProblem::World(_) => located.at(&experiment.world),
                };
                problems.push(format!("{at}: experiment `{id}`: {problem}"));
            }
            return Err(problems);
        }
    };
    let load_tables_from = match &experiment.load_tables_from {
        None => None,
        Some(source) => match earlier.iter().position(|earlier| earlier.id == *source.get_ref()) {
            None => {
                problems.push(format!(
                    "{}: `load_tables_from` names `{}`, which is not an experiment defined above this one",
                    located.at(source),
                    source.get_ref()
                ));
                None
            }
            Some(index) => {
                let origin = format!("tables of `{}`", source.get_ref());
                if let Err(error) = setup.accepts_layout(&earlier[index].setup.table_layout(), &origin) {
                    problems.push(format!("{}: {error}", located.at(source)));
                }
                Some(index)
            }
        },
    };
    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(Experiment {
        id: id.clone(),
        label: if experiment.label.is_empty() { id.clone() } else { experiment.label.clone() },
        setup,
        load_tables_from,
    })
}

/// FNV-1a over the text, as 16 hex digits: stable across platforms and versions.
pub fn fingerprint(text: &str) -> String {
    let hash = text
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325u64, |hash, byte| (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3));
    format!("{hash:016x}")
}

#[cfg(test)]
mod fuzz {
    use super::*;
    use proptest::prelude::*;

    /// A few random edits of `text` from `seed`: byte changes, cuts and spliced tokens.
    fn mutate(text: &str, seed: u64) -> String {
        use rand::{Rng, SeedableRng};
        const TOKENS: &[&str] = &[
            "1e39",
            "nan",
            "-1",
            "\"../x\"",
            "[",
            "]",
            "=",
            "\"",
            "\n",
            "[[comparisons]]\n",
            "expect = \"up\"\n",
            "\u{feff}",
        ];
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut bytes = text.as_bytes().to_vec();
        for _ in 0..rng.random_range(1..5) {
            let at = rng.random_range(0..bytes.len().max(1));
            match rng.random_range(0..3) {
                0 if at < bytes.len() => bytes[at] = rng.random(),
                1 => {
                    let end = (at + rng.random_range(1..60)).min(bytes.len());
                    bytes.drain(at.min(end)..end);
                }
                _ => {
                    let token = TOKENS[rng.random_range(0..TOKENS.len())];
                    let at = at.min(bytes.len());
                    bytes.splice(at..at, token.bytes());
                }
            }
        }
        String::from_utf8_lossy(&bytes).into_owned()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 60, failure_persistence: None, ..ProptestConfig::default() })]

        /// A mutated shipped study loads or is refused with a message, never a panic.
        #[test]
        fn mutated_studies_load_or_are_refused(seed in any::<u64>(), which in 0usize..2) {
            let path = ["studies/mc91.toml", "studies/m97.toml"][which];
            let (origin, text) = embedded::read_builtin(Path::new(""), path).unwrap();
            let _ = load_study_text(origin, &mutate(&text, seed), &Reading::as_written());
        }
    }
}
