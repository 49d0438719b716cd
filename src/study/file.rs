//! The study file: experiments (architecture, world, protocol, overrides, tables to load), the
//! published figures to print beside ours, the comparisons whose direction must hold, and the
//! pictures to draw. Everything is checked before any run starts; errors name file and line.

use crate::embedded::{self, Origin};
use crate::inputs::stderr_colour;
use crate::study::readings::Reading;
use crate::study::stats::{Verdict, DEFAULT_MIN_PAIRS, LEAST_MIN_PAIRS};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use subsume_dsl::diagnostic::render;
use subsume_dsl::file_problems::{FieldProblem, FileProblems};
use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::{SourceFile, Span};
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
    experiments: Spanned<Vec<ExperimentFile>>,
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
    min_seeds: Option<Spanned<usize>>,
    /// Why some published figures or claims cannot be reproduced as published, each named
    /// once and cited by those it concerns.
    #[serde(default)]
    notes: Vec<NoteFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NoteFile {
    id: Spanned<String>,
    title: String,
    text: String,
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
    published: Spanned<f64>,
    #[serde(default)]
    source: String,
    /// `false` for a published figure that the published definitions cannot produce.
    #[serde(default = "yes")]
    reproducible: bool,
    /// The note that says why the published figure cannot be reproduced as published.
    #[serde(default)]
    unreproducible: Option<Spanned<String>>,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ComparisonFile {
    claim: String,
    /// Where the claim is published; a user's own hypothesis has none.
    #[serde(default)]
    source: String,
    measure: Spanned<String>,
    /// Compare `measure` minus this measure, per seed, instead of `measure` itself.
    #[serde(default)]
    relative_to: Option<Spanned<String>>,
    /// How `measure` is taken relative to `relative_to`: their difference (the default) or
    /// their ratio.
    #[serde(default)]
    relative: Option<Spanned<Relation>>,
    /// B's measure when it is A's under another name (the same behavior named otherwise in the
    /// other architecture); of the same kind as `measure`.
    #[serde(default)]
    b_measure: Option<Spanned<String>>,
    a: Spanned<String>,
    b: Spanned<String>,
    expect: Spanned<Expectation>,
    /// The equivalence margin, in the measure's unit; a tenth of B's mean when absent.
    #[serde(default)]
    margin: Option<f64>,
    /// The note that says why the claim cannot be reproduced as published: its verdict is
    /// shown, and not counted for or against the reproduction.
    #[serde(default)]
    unreproducible: Option<Spanned<String>>,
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

/// How a comparison takes its measure relative to another, per seed and arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Relation {
    /// `measure - relative_to`.
    #[default]
    Difference,
    /// `measure / relative_to`, for a claim about shares ("random comes close to the learner only
    /// at unwedging": random's rating as a share of the learner's); a seed whose `relative_to` is
    /// not positive has no ratio and is left out of the pairs.
    Ratio,
}

impl Relation {
    pub fn is_difference(&self) -> bool {
        *self == Relation::Difference
    }

    /// The relation's name as a study file writes it.
    pub fn name(self) -> &'static str {
        match self {
            Relation::Difference => "difference",
            Relation::Ratio => "ratio",
        }
    }

    /// The operator between the two measures in a table: `-` or `/`.
    pub fn symbol(self) -> &'static str {
        match self {
            Relation::Difference => "-",
            Relation::Ratio => "/",
        }
    }

    /// One arm's value on one seed, `None` where it is undefined.
    pub fn apply(self, measure: f64, relative_to: f64) -> Option<f64> {
        match self {
            Relation::Difference => Some(measure - relative_to),
            Relation::Ratio => (relative_to > 0.0).then(|| measure / relative_to).filter(|ratio| ratio.is_finite()),
        }
    }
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
    pub notes: Vec<Note>,
}

/// Why published figures or claims cannot be reproduced as published, cited by id.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Note {
    pub id: String,
    pub title: String,
    pub text: String,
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
    /// The study note on why the figure cannot be reproduced as published.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unreproducible: Option<String>,
}

fn is_true(value: &bool) -> bool {
    *value
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Comparison {
    pub claim: String,
    pub source: String,
    pub measure: String,
    /// When set, each arm's value per seed is `measure` minus (or over, by `relative`) this
    /// measure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_to: Option<String>,
    #[serde(default, skip_serializing_if = "Relation::is_difference")]
    pub relative: Relation,
    /// B's own name for the measure, when it differs from A's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_measure: Option<String>,
    pub a: String,
    pub b: String,
    pub expect: Expectation,
    /// The equivalence margin stated for this claim, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// The study note on why the claim cannot be reproduced as published.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unreproducible: Option<String>,
}

/// A claim with its source in brackets, or alone when it has none (a user's own hypothesis).
pub fn cited(claim: &str, source: &str) -> String {
    if source.trim().is_empty() {
        claim.to_string()
    } else {
        format!("{claim} ({source})")
    }
}

impl Comparison {
    /// The measure one arm is compared on: `measure`, or for B its `b_measure`.
    pub fn measure_of(&self, arm_is_b: bool) -> &str {
        match (&self.b_measure, arm_is_b) {
            (Some(b_measure), true) => b_measure,
            _ => &self.measure,
        }
    }

    /// What is compared, in a table's words: `m`, `m - r`, `m / r`, or `m` against `b`.
    pub fn compared_quantity(&self) -> String {
        match (&self.relative_to, &self.b_measure) {
            (Some(relative), _) => format!("{} {} {relative}", self.measure, self.relative.symbol()),
            (None, Some(b_measure)) => format!("{} against {b_measure}", self.measure),
            (None, None) => self.measure.clone(),
        }
    }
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

/// A problem placed where in the study file its value was written.
fn problem_at<T>(spanned: &Spanned<T>, message: String) -> FieldProblem {
    problem_spanning(spanned.span(), message)
}

fn problem_spanning(span: std::ops::Range<usize>, message: String) -> FieldProblem {
    FieldProblem { span: Some(Span::new(span.start, span.end)), ..FieldProblem::new("", message) }
}

/// Loads and checks a study: every file it names exists and compiles, every override and
/// measure is valid, tables load only into experiments that can take them. All problems are
/// gathered; none of them lets a run start.
pub fn load_study(path: &Path) -> Result<Study, String> {
    let (origin, text) = embedded::read_named("studies", "toml", path)?;
    load_study_text(origin, &text, &Reading::as_written()).map_err(StudyProblems::shown)
}

/// Why a study cannot run: every problem, rendered as diagnostics (of the study file and of
/// the architectures and worlds it names), and a one-line summary.
#[derive(Debug, Clone)]
pub struct StudyProblems {
    pub rendered: String,
    pub summary: String,
}

impl StudyProblems {
    fn new(summary: String) -> StudyProblems {
        StudyProblems { rendered: String::new(), summary }
    }

    /// Prints the rendered problems to standard error and gives the summary, for a command
    /// to report as its error.
    pub fn shown(self) -> String {
        if !self.rendered.is_empty() {
            crate::say!("{}", self.rendered.trim_end());
            crate::say!("");
        }
        self.summary
    }
}

/// Loads a built-in study under a reading: the reading's overrides and swapped maps in every
/// experiment.
pub fn load_builtin_study_under(path: &str, reading: &Reading) -> Result<Study, String> {
    let (origin, text) = embedded::read_builtin(Path::new(""), path)?;
    load_study_text(origin, &text, reading).map_err(StudyProblems::shown)
}

/// Checks a study given as text; paths in it are relative to the origin's directory.
pub fn load_study_text(origin: Origin, text: &str, reading: &Reading) -> Result<Study, StudyProblems> {
    let text = text.to_string();
    let origin_name = origin.describe();
    let parsed: StudyFile = toml::from_str(&text).map_err(|error| {
        let problems =
            FileProblems::from_toml_error(SourceFile::new(&origin_name, text.as_str()), &error, &str::to_string);
        StudyProblems {
            rendered: problems.render(stderr_colour()),
            summary: format!("{origin_name} is not a valid study (shown above); nothing was run"),
        }
    })?;
    let directory = match &origin {
        Origin::Disk(path) => path.parent().map(Path::to_path_buf).unwrap_or_default(),
        Origin::Builtin(name) => Path::new(name).parent().map(Path::to_path_buf).unwrap_or_default(),
    };
    let mut problems: Vec<FieldProblem> = Vec::new();
    // Names become file and folder names of the report: they may not reach outside it.
    if !is_file_name(parsed.name.get_ref()) {
        problems.push(problem_at(
            &parsed.name,
            format!(
                "study name `{}` must be letters, digits, `-`, `_` or `.`, not starting with `.`",
                parsed.name.get_ref()
            ),
        ));
    }
    if parsed.experiments.get_ref().is_empty() {
        problems.push(problem_at(&parsed.experiments, "a study needs at least one experiment".into()));
    }
    if let Some(min_seeds) = &parsed.min_seeds {
        if *min_seeds.get_ref() < LEAST_MIN_PAIRS {
            problems.push(problem_at(
                min_seeds,
                format!(
                    "`min_seeds` must be at least {LEAST_MIN_PAIRS}: an exact sign-flip test of fewer pairs can never \
                     reach p < 0.05, so its verdicts would not be supported"
                ),
            ));
        }
    }
    for experiment in parsed.experiments.get_ref() {
        if !is_file_name(experiment.id.get_ref()) {
            problems.push(problem_at(
                &experiment.id,
                format!(
                    "experiment id `{}` must be letters, digits, `-`, `_` or `.`, not starting with `.`",
                    experiment.id.get_ref()
                ),
            ));
        }
    }
    let mut fingerprint_text = text.clone();
    if !reading.is_default() {
        // A reading changes what every experiment runs: its runs are never mixed with another's.
        fingerprint_text
            .push_str(&serde_json::to_string(reading).map_err(|error| StudyProblems::new(error.to_string()))?);
    }
    let mut worlds_swapped = Vec::new();
    let mut experiments: Vec<Experiment> = Vec::new();
    let mut failed: Vec<String> = Vec::new();
    // Diagnostics of the files the study names, shown before the study's own problems.
    let mut shown = String::new();
    for experiment in parsed.experiments.get_ref() {
        let id = experiment.id.get_ref().clone();
        if experiments.iter().any(|earlier| earlier.id == id) {
            problems.push(problem_at(&experiment.id, format!("experiment `{id}` is defined twice")));
            continue;
        }
        if reading.worlds.contains_key(experiment.world.get_ref())
            && !worlds_swapped.contains(experiment.world.get_ref())
        {
            worlds_swapped.push(experiment.world.get_ref().clone());
        }
        match load_experiment(
            &origin,
            &directory,
            experiment,
            (&experiments, &failed),
            (&mut fingerprint_text, &mut shown),
            reading,
        ) {
            Ok(loaded) => experiments.push(loaded),
            Err(mut errors) => {
                problems.append(&mut errors);
                failed.push(id);
            }
        }
    }
    let ids: Vec<&str> = experiments.iter().map(|experiment| experiment.id.as_str()).collect();
    // An experiment that failed to load is already reported; what names it is not reported again.
    let find = |name: &Spanned<String>, problems: &mut Vec<FieldProblem>| -> Option<usize> {
        let found = ids.iter().position(|id| *id == name.get_ref());
        if found.is_none() && !failed.contains(name.get_ref()) {
            let hint = subsume_dsl::suggest::did_you_mean(name.get_ref(), ids.iter().copied())
                .map_or(String::new(), |hint| format!("; {hint}"));
            problems.push(problem_at(name, format!("no experiment `{}`{hint}", name.get_ref())));
        }
        found
    };
    let check_measure = |experiment: usize, measure: &Spanned<String>, problems: &mut Vec<FieldProblem>| {
        let names = measure_names(&experiments[experiment]);
        if !names.iter().any(|name| name == measure.get_ref()) {
            let hint = subsume_dsl::suggest::did_you_mean(measure.get_ref(), names.iter().map(String::as_str))
                .map_or(String::new(), |hint| format!("; {hint}"));
            problems.push(problem_at(
                measure,
                format!("experiment `{}` has no measure `{}`{hint}", experiments[experiment].id, measure.get_ref()),
            ));
        }
    };
    let mut notes: Vec<Note> = Vec::new();
    for note in &parsed.notes {
        if notes.iter().any(|earlier| earlier.id == *note.id.get_ref()) {
            problems.push(problem_at(&note.id, format!("note `{}` is defined twice", note.id.get_ref())));
        }
        notes.push(Note {
            id: note.id.get_ref().clone(),
            title: note.title.clone(),
            text: note.text.trim().to_string(),
        });
    }
    let note_ids: Vec<String> = notes.iter().map(|note| note.id.clone()).collect();
    let cited_note = |cited: &Option<Spanned<String>>, problems: &mut Vec<FieldProblem>| {
        let cited = cited.as_ref()?;
        if !note_ids.contains(cited.get_ref()) {
            let hint = subsume_dsl::suggest::did_you_mean(cited.get_ref(), note_ids.iter().map(String::as_str))
                .map_or(String::new(), |hint| format!("; {hint}"));
            problems.push(problem_at(cited, format!("no note `{}` in this study{hint}", cited.get_ref())));
        }
        Some(cited.get_ref().clone())
    };
    let mut figures = Vec::new();
    for figure in &parsed.figures {
        if !figure.published.get_ref().is_finite() {
            problems.push(problem_at(
                &figure.published,
                format!("a published figure must be a finite number, found {}", figure.published.get_ref()),
            ));
        }
        if let Some(index) = find(&figure.experiment, &mut problems) {
            check_measure(index, &figure.measure, &mut problems);
            figures.push(Figure {
                table: figure.table.clone(),
                row: figure.row.clone(),
                experiment: figure.experiment.get_ref().clone(),
                measure: figure.measure.get_ref().clone(),
                published: *figure.published.get_ref(),
                source: figure.source.clone(),
                reproducible: figure.reproducible && figure.unreproducible.is_none(),
                unreproducible: cited_note(&figure.unreproducible, &mut problems),
            });
        }
    }
    let mut comparisons = Vec::new();
    for comparison in &parsed.comparisons {
        let (a, b) = (find(&comparison.a, &mut problems), find(&comparison.b, &mut problems));
        if let (Some(a), Some(b)) = (a, b) {
            let b_measure = comparison.b_measure.as_ref().map_or(comparison.measure.get_ref(), Spanned::get_ref);
            if a == b && b_measure == comparison.measure.get_ref() {
                problems.push(problem_at(
                    &comparison.b,
                    format!(
                        "experiment `{}` is compared with itself on the same measure: every paired difference is \
                         zero, so the comparison says nothing",
                        comparison.a.get_ref()
                    ),
                ));
            }
            check_measure(a, &comparison.measure, &mut problems);
            check_measure(b, comparison.b_measure.as_ref().unwrap_or(&comparison.measure), &mut problems);
            if let Some(relative) = &comparison.relative_to {
                check_measure(a, relative, &mut problems);
                check_measure(b, relative, &mut problems);
            } else if let Some(relation) = &comparison.relative {
                problems.push(problem_at(relation, "`relative` needs `relative_to`, the measure it relates to".into()));
            }
            if let Some(b_measure) = &comparison.b_measure {
                // The same unit, direction and range: a verdict and its margin mean the same on
                // both sides.
                let kind = |name: &str| measure_info(name).map(|(info, _)| (info.unit, info.direction, info.range));
                if comparison.relative_to.is_some() {
                    problems.push(problem_at(b_measure, "`b_measure` cannot be used with `relative_to`".into()));
                } else if kind(b_measure.get_ref()) != kind(comparison.measure.get_ref()) {
                    problems.push(problem_at(
                        b_measure,
                        format!(
                            "`b_measure` `{}` is not the same kind of measure as `{}` (unit, direction and range)",
                            b_measure.get_ref(),
                            comparison.measure.get_ref()
                        ),
                    ));
                }
            }
            let direction = comparison_direction(comparison.measure.get_ref(), comparison.relative_to.is_some());
            let expect = *comparison.expect.get_ref();
            let directional = matches!(expect, Expectation::ABetter | Expectation::BBetter);
            if directional && direction == Direction::Neither {
                problems.push(problem_at(
                    &comparison.expect,
                    format!(
                        "`{}` has no better direction{}; expect `a_higher` or `a_lower` instead",
                        comparison.measure.get_ref(),
                        if comparison.relative_to.is_some() { " once taken relative to another measure" } else { "" }
                    ),
                ));
            }
            if matches!(expect, Expectation::AHigher | Expectation::ALower) && direction != Direction::Neither {
                problems.push(problem_at(
                    &comparison.expect,
                    format!(
                        "`{}` has a better direction; expect `a_better` or `b_better` instead",
                        comparison.measure.get_ref()
                    ),
                ));
            }
            if let Some(margin) = comparison.margin {
                if !(margin.is_finite() && margin > 0.0) {
                    problems.push(problem_at(
                        &comparison.expect,
                        format!("`margin` must be a positive number, found {margin}"),
                    ));
                }
            }
            comparisons.push(Comparison {
                claim: comparison.claim.clone(),
                source: comparison.source.clone(),
                measure: comparison.measure.get_ref().clone(),
                relative_to: comparison.relative_to.as_ref().map(|relative| relative.get_ref().clone()),
                relative: comparison.relative.as_ref().map(|relation| *relation.get_ref()).unwrap_or_default(),
                b_measure: comparison.b_measure.as_ref().map(|measure| measure.get_ref().clone()),
                a: comparison.a.get_ref().clone(),
                b: comparison.b.get_ref().clone(),
                expect: *comparison.expect.get_ref(),
                margin: comparison.margin,
                unreproducible: cited_note(&comparison.unreproducible, &mut problems),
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
                problems.push(problem_at(
                    &curve.behavior,
                    format!("experiment `{}` has no behavior `{}`", experiments[*index].id, curve.behavior.get_ref()),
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
        let count = problems.len();
        shown.push_str(&FileProblems::new(SourceFile::new(&origin_name, text), problems).render(stderr_colour()));
        let plural = if count == 1 { "problem" } else { "problems" };
        return Err(StudyProblems {
            rendered: shown,
            summary: format!("{origin_name} is not a valid study ({count} {plural}, shown above); nothing was run"),
        });
    }
    Ok(Study {
        name: reading.study_name(parsed.name.get_ref()),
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
        min_seeds: parsed.min_seeds.as_ref().map_or(DEFAULT_MIN_PAIRS, |seeds| *seeds.get_ref()),
        notes,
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
    (earlier, failed): (&[Experiment], &[String]),
    (fingerprint_text, shown): (&mut String, &mut String),
    reading: &Reading,
) -> Result<Experiment, Vec<FieldProblem>> {
    let id = experiment.id.get_ref();
    let mut problems = Vec::new();
    let architecture =
        embedded::read_beside_named(origin, directory, ("architectures", "arch"), experiment.architecture.get_ref());
    let world_path = reading.worlds.get(experiment.world.get_ref()).unwrap_or(experiment.world.get_ref());
    let world = embedded::read_beside_named(origin, directory, ("worlds", "toml"), world_path);
    let ((architecture_origin, architecture_text), (world_origin, world_text)) = match (architecture, world) {
        (Ok(architecture), Ok(world)) => (architecture, world),
        (architecture, world) => {
            if let Err(error) = architecture {
                problems.push(problem_at(&experiment.architecture, error.to_string()));
            }
            if let Err(error) = world {
                problems.push(problem_at(&experiment.world, error.to_string()));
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
    let library = ProfileLibrary::for_architecture(&architecture_path);
    let (source, compiled) =
        subsume_dsl::compile_bytes(&architecture_origin.describe(), architecture_text.as_bytes(), &library);
    let (Some(plan), Some(profile)) = (compiled.plan.clone(), compiled.profile.clone()) else {
        for diagnostic in &compiled.diagnostics {
            shown.push_str(&render(diagnostic, &source, stderr_colour()));
            shown.push_str("\n\n");
        }
        problems.push(problem_at(
            &experiment.architecture,
            format!("{} has errors (shown above)", architecture_origin.describe()),
        ));
        return Err(problems);
    };
    // The profile's canonical JSON: stable bytes whatever file or built-in copy it came from.
    fingerprint_text
        .push_str(&serde_json::to_string(&profile).map_err(|error| vec![FieldProblem::new("", error.to_string())])?);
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
                let written_at = match &problem {
                    SetupProblem::Protocol(_) => {
                        if (1..=subsume_runtime::run::experiment::MAX_TRIALS).contains(experiment.trials.get_ref()) {
                            experiment.steps.span()
                        } else {
                            experiment.trials.span()
                        }
                    }
                    SetupProblem::Override { index, .. } | SetupProblem::Setting { index, .. } => {
                        // An override a reading added is not in the file: it is placed at the id.
                        experiment.set.get(*index).map_or(experiment.id.span(), Spanned::span)
                    }
                    SetupProblem::Plan(_) | SetupProblem::Robot(_) | SetupProblem::Tables(_) => experiment.id.span(),
                    SetupProblem::World(_) => experiment.world.span(),
                };
                let message = match &problem {
                    SetupProblem::World(world_problems) => {
                        shown.push_str(&world_problems.render(stderr_colour()));
                        shown.push_str("\n\n");
                        format!("experiment `{id}`: world {} is not valid (shown above)", world_problems.source.name)
                    }
                    SetupProblem::Override { index, .. } | SetupProblem::Setting { index, .. }
                        if experiment.set.get(*index).is_none() =>
                    {
                        format!("experiment `{id}`: {problem} (an override of reading `{}`)", reading.id)
                    }
                    _ => format!("experiment `{id}`: {problem}"),
                };
                problems.push(problem_spanning(written_at, message));
            }
            return Err(problems);
        }
    };
    let load_tables_from = match &experiment.load_tables_from {
        None => None,
        Some(source) => match earlier.iter().position(|earlier| earlier.id == *source.get_ref()) {
            // That experiment failed to load, and is reported already.
            None if failed.contains(source.get_ref()) => None,
            None => {
                problems.push(problem_at(
                    source,
                    format!(
                        "`load_tables_from` names `{}`, which is not an experiment defined above this one",
                        source.get_ref()
                    ),
                ));
                None
            }
            Some(index) => {
                let origin = format!("tables of `{}`", source.get_ref());
                if let Err(error) = setup.accepts_layout(&earlier[index].setup.table_layout(), &origin) {
                    problems.push(problem_at(source, error.to_string()));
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
