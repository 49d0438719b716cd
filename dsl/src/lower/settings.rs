//! Settings: every learner field (its name, how its value is read and checked, how it applies)
//! in one list, and the checks of behavior numbers. Lowering reads a file's settings through
//! it; `--set` reads overrides through the very same code.

use crate::ast::{self, Name, Value};
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::{Generalize, LearnerSettings, Method, Percolate, Spread, TableStorage, Ties};
use crate::robot::RobotProfile;
use crate::source::Span;
use crate::suggest::did_you_mean;

/// One learner field's checked value.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LearnerSetting {
    Method(Method),
    Beta(f64),
    Gamma(f64),
    Explore(f64),
    Generalize(Generalize),
    Backup(u32),
    Table(TableStorage),
    Spread(Spread),
    Percolate(Percolate),
    Ties(Ties),
}

type ReadField = for<'a, 'b> fn(&mut SettingReader<'a>, &'b Value) -> Option<LearnerSetting>;

/// Every learner field and how its value is read: the one list of learner fields.
const LEARNER_FIELDS: &[(&str, ReadField)] = &[
    ("method", |reader, value| reader.method(value).map(LearnerSetting::Method)),
    ("beta", |reader, value| reader.fraction(value, "beta", false).map(LearnerSetting::Beta)),
    ("gamma", |reader, value| reader.fraction(value, "gamma", false).map(LearnerSetting::Gamma)),
    ("explore", |reader, value| reader.fraction(value, "explore", true).map(LearnerSetting::Explore)),
    ("generalize", |reader, value| reader.generalize(value).map(LearnerSetting::Generalize)),
    ("backup", |reader, value| reader.whole(value, "backup", 0, 64).map(LearnerSetting::Backup)),
    ("table", |reader, value| reader.table(value).map(LearnerSetting::Table)),
    ("spread", |reader, value| reader.spread(value).map(LearnerSetting::Spread)),
    ("percolate", |reader, value| reader.percolate(value).map(LearnerSetting::Percolate)),
    ("ties", |reader, value| reader.ties(value).map(LearnerSetting::Ties)),
];

/// What a learner field means, the values it takes and its default: what editors show on
/// hover and offer as completions. A test checks it lists exactly the fields read above, and
/// that writing each default changes no plan.
#[derive(Debug, Clone, Copy)]
pub struct LearnerFieldDoc {
    pub name: &'static str,
    pub meaning: &'static str,
    /// Values to offer, written as in a file.
    pub values: &'static [&'static str],
    pub default: &'static str,
}

pub const LEARNER_FIELD_DOCS: &[LearnerFieldDoc] = &[
    LearnerFieldDoc {
        name: "method",
        meaning: "how the behavior learns: one-step Q-learning, or [MC91]'s statistical clustering",
        values: &["q", "clustering(epsilon = 0.01, delta = 0.5, rho = 0.5)"],
        default: "q",
    },
    LearnerFieldDoc { name: "beta", meaning: "the learning rate, in (0, 1]", values: &["0.5"], default: "0.5" },
    LearnerFieldDoc {
        name: "gamma",
        meaning: "the discount of later rewards, in (0, 1]",
        values: &["0.9"],
        default: "0.9",
    },
    LearnerFieldDoc {
        name: "explore",
        meaning: "the chance of a uniformly random action instead of the greedy one, in [0, 1]",
        values: &["0.0", "0.1"],
        default: "0.0",
    },
    LearnerFieldDoc {
        name: "generalize",
        meaning: "which similar states an update also reaches (not with clustering)",
        values: &["none", "hamming(1)", "weighted_hamming(radius = 2, bump = 5, stuck = 5, near = 2, other = 1)"],
        default: "none",
    },
    LearnerFieldDoc {
        name: "backup",
        meaning: "the depth of reward percolation to earlier moves, 0 to 64 (0: off)",
        values: &["0", "5"],
        default: "0",
    },
    LearnerFieldDoc {
        name: "table",
        meaning: "how Q tables are stored: the same numbers either way",
        values: &["dense", "sparse"],
        default: "dense",
    },
    LearnerFieldDoc {
        name: "spread",
        meaning: "which similar states a generalised update reaches: those already written, or all",
        values: &["existing", "all"],
        default: "existing",
    },
    LearnerFieldDoc {
        name: "percolate",
        meaning: "whose earlier moves percolation reaches: the behavior's own, or across behaviors (the error, or the reward itself)",
        values: &["own", "across", "reward"],
        default: "own",
    },
    LearnerFieldDoc {
        name: "ties",
        meaning: "how the greedy action breaks ties: forward on an unseen row and the first largest value, or at random among the largest",
        values: &["forward", "random"],
        default: "forward",
    },
];

impl LearnerSetting {
    fn apply(&self, settings: &mut LearnerSettings) {
        match self {
            LearnerSetting::Method(method) => settings.method = method.clone(),
            LearnerSetting::Beta(beta) => settings.beta = *beta,
            LearnerSetting::Gamma(gamma) => settings.gamma = *gamma,
            LearnerSetting::Explore(explore) => settings.explore = *explore,
            LearnerSetting::Generalize(generalize) => settings.generalize = generalize.clone(),
            LearnerSetting::Backup(backup) => settings.backup = *backup,
            LearnerSetting::Table(table) => settings.table = *table,
            LearnerSetting::Spread(spread) => settings.spread = *spread,
            LearnerSetting::Percolate(percolate) => settings.percolate = *percolate,
            LearnerSetting::Ties(ties) => settings.ties = *ties,
        }
    }
}

/// One learner block's settings, each with the span of its value, before defaults apply.
#[derive(Debug, Clone, Default)]
pub(crate) struct LearnerDraft {
    settings: Vec<(LearnerSetting, Span)>,
}

impl LearnerDraft {
    fn method(&self) -> Option<(&Method, Span)> {
        self.settings.iter().find_map(|(setting, span)| match setting {
            LearnerSetting::Method(method) => Some((method, *span)),
            _ => None,
        })
    }

    /// Where a generalisation other than `none` was written: `generalize = none` beside
    /// clustering says what clustering does anyway, so it is allowed.
    fn generalize_span(&self) -> Option<Span> {
        self.settings.iter().find_map(|(setting, span)| {
            matches!(setting, LearnerSetting::Generalize(generalize) if *generalize != Generalize::None)
                .then_some(*span)
        })
    }
}

/// A behavior's learner settings: the defaults of [`LearnerSettings`], then the architecture's
/// `learner` block, then the behavior's own. Clustering generalises by itself, so it may not be
/// combined with a written `generalize`.
pub(crate) fn resolve_learner(
    diagnostics: &mut Vec<Diagnostic>,
    defaults: &LearnerDraft,
    own: &LearnerDraft,
) -> LearnerSettings {
    let method = own.method().or_else(|| defaults.method());
    let generalize = own.generalize_span().or_else(|| defaults.generalize_span());
    if let (Some((Method::Clustering { .. }, method_span)), Some(generalize_span)) = (method, generalize) {
        // Point at whichever of the two the behavior itself wrote: that is the line to change.
        let span = if own.method().is_some() { method_span } else { generalize_span };
        diagnostics.push(
            Diagnostic::new(
                Code::GeneralizeWithClustering,
                span,
                "`generalize` cannot be combined with `method = clustering(..)`",
            )
            .with_label("clustering generalises by itself")
            .with_hint("clustering merges similar states into clusters; remove `generalize` where clustering is used"),
        );
    }
    let mut settings = LearnerSettings::default();
    for (setting, _) in defaults.settings.iter().chain(&own.settings) {
        setting.apply(&mut settings);
    }
    settings
}

/// Applies one learner setting (as `--set` gives it) to resolved settings. Spans are those of
/// `field` and `value` in the text the caller will render diagnostics against.
pub(crate) fn apply_learner_setting(
    settings: &mut LearnerSettings,
    field: &Name,
    value: &Value,
    profile: Option<&RobotProfile>,
) -> Vec<Diagnostic> {
    let mut diagnostics = Vec::new();
    let state_bits = profile.map_or(crate::robot::MAX_STATE_BITS, RobotProfile::state_bit_count);
    let mut reader = SettingReader::new(&mut diagnostics, state_bits);
    if let Some(setting) = reader.learner_field(field, value) {
        setting.apply(settings);
    }
    diagnostics
}

/// Checks a whole number setting of a behavior (`history`, `stall_limit`) as the file would.
pub(crate) fn behavior_number(value: &Value, what: &str, min: u32) -> Result<u32, Vec<Diagnostic>> {
    let mut diagnostics = Vec::new();
    let number = SettingReader::new(&mut diagnostics, crate::robot::MAX_STATE_BITS).whole(value, what, min, 1_000_000);
    number.ok_or(diagnostics)
}

/// Reads and checks setting values, reporting each problem into `diagnostics`.
pub(crate) struct SettingReader<'a> {
    diagnostics: &'a mut Vec<Diagnostic>,
    /// The robot's raw state bits, the largest Hamming radius that means anything.
    state_bits: usize,
}

impl<'a> SettingReader<'a> {
    pub(crate) fn new(diagnostics: &'a mut Vec<Diagnostic>, state_bits: usize) -> SettingReader<'a> {
        SettingReader { diagnostics, state_bits }
    }

    /// A whole `learner { .. }` block: unknown and repeated fields are reported and skipped.
    pub(crate) fn learner_block(&mut self, block: &ast::LearnerBlock) -> LearnerDraft {
        let mut draft = LearnerDraft::default();
        let mut seen: Vec<&str> = Vec::new();
        for setting in &block.settings {
            let field = setting.name.text.as_str();
            if LEARNER_FIELDS.iter().any(|(name, _)| *name == field) && seen.contains(&field) {
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::DuplicateItem,
                        setting.name.span,
                        format!("`{field}` is set twice in one block"),
                    )
                    .with_label("second setting")
                    .with_hint("keep one"),
                );
                continue;
            }
            seen.push(field);
            if let Some(value) = self.learner_field(&setting.name, &setting.value) {
                draft.settings.push((value, setting.value.span()));
            }
        }
        draft
    }

    /// One learner field and its value.
    fn learner_field(&mut self, field: &Name, value: &Value) -> Option<LearnerSetting> {
        match LEARNER_FIELDS.iter().find(|(name, _)| *name == field.text) {
            Some((_, read)) => read(self, value),
            None => {
                let names = LEARNER_FIELDS.iter().map(|(name, _)| *name);
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::UnknownSetting,
                        field.span,
                        format!("unknown learner setting `{}`", field.text),
                    )
                    .with_label("not a learner setting")
                    .with_optional_hint(did_you_mean(&field.text, names.clone()))
                    .with_hint(format!("learner settings: {}", names.collect::<Vec<_>>().join(", "))),
                );
                None
            }
        }
    }

    pub(crate) fn number(&mut self, value: &Value, what: &str) -> Option<f64> {
        match value {
            // Numbers are used as f32 (rewards, rates): they must stay finite there.
            Value::Number { value, .. } if value.is_finite() && (*value as f32).is_finite() => Some(*value),
            Value::Number { span, text, .. } => {
                self.diagnostics.push(
                    Diagnostic::new(Code::OutOfRange, *span, format!("`{text}` is too large for `{what}`"))
                        .with_label("not a finite number"),
                );
                None
            }
            other => {
                self.diagnostics.push(
                    Diagnostic::new(Code::BadSettingValue, other.span(), format!("`{what}` takes a number"))
                        .with_label("not a number"),
                );
                None
            }
        }
    }

    /// A number in (0, 1], or in [0, 1] when `zero_allowed`.
    fn fraction(&mut self, value: &Value, what: &str, zero_allowed: bool) -> Option<f64> {
        let number = self.number(value, what)?;
        // A rate is used as an f32: one that rounds to zero there would silently turn learning off.
        let ok = if zero_allowed { (0.0..=1.0).contains(&number) } else { (number as f32) > 0.0 && number <= 1.0 };
        if ok {
            Some(number)
        } else {
            let range = if zero_allowed { "[0, 1]" } else { "(0, 1]" };
            self.diagnostics.push(
                Diagnostic::new(
                    Code::OutOfRange,
                    value.span(),
                    format!("`{what}` must lie in {range}, found {number}"),
                )
                .with_label("out of range")
                .with_hint(format!("{what} is a {}", if what == "explore" { "probability" } else { "rate" })),
            );
            None
        }
    }

    pub(crate) fn whole(&mut self, value: &Value, what: &str, min: u32, max: u32) -> Option<u32> {
        let number = self.number(value, what)?;
        self.whole_in_range(number, value.span(), what, min, max)
    }

    pub(crate) fn whole_in_range(&mut self, number: f64, span: Span, what: &str, min: u32, max: u32) -> Option<u32> {
        if number.fract() != 0.0 {
            self.diagnostics.push(
                Diagnostic::new(Code::OutOfRange, span, format!("`{what}` takes a whole number, found {number}"))
                    .with_label("not a whole number")
                    .with_hint(format!(
                        "write a whole number from {min} to {max}, such as {}",
                        number.round().clamp(f64::from(min), f64::from(max))
                    )),
            );
            None
        } else if number < f64::from(min) || number > f64::from(max) {
            self.diagnostics.push(
                Diagnostic::new(
                    Code::OutOfRange,
                    span,
                    format!("`{what}` must be a whole number from {min} to {max}, found {number}"),
                )
                .with_label("out of range"),
            );
            None
        } else {
            Some(number as u32)
        }
    }

    fn method(&mut self, value: &Value) -> Option<Method> {
        match value {
            Value::Word(word) if word.text == "q" => Some(Method::Q),
            Value::Call { function, arguments, .. } if function.text == "clustering" => {
                // chosen defaults: with bit probabilities kept in [0.05, 0.95], a fresh cluster gives
                // its own state P = 0.95^18 = 0.40 and a state one bit away 0.02, so epsilon = 0.01
                // admits states within about one bit; delta and rho as in [MC91]'s examples' scale.
                let values = self.arguments(arguments, &["epsilon", "delta", "rho"], "clustering")?;
                let epsilon = values.first().copied().flatten().unwrap_or(0.01);
                let delta = values.get(1).copied().flatten().unwrap_or(0.5);
                let rho = values.get(2).copied().flatten().unwrap_or(0.5);
                for (name, number, span) in
                    [("epsilon", epsilon, value.span()), ("delta", delta, value.span()), ("rho", rho, value.span())]
                {
                    if number <= 0.0 || (name == "epsilon" && number >= 1.0) {
                        self.diagnostics.push(
                            Diagnostic::new(
                                Code::OutOfRange,
                                span,
                                format!(
                                    "clustering's `{name}` must be positive{}, found {number}",
                                    if name == "epsilon" { " and below 1" } else { "" }
                                ),
                            )
                            .with_label("out of range"),
                        );
                        return None;
                    }
                }
                Some(Method::Clustering { epsilon, delta, rho })
            }
            // A known method written the wrong way: say how it is written, not that it is unknown.
            Value::Call { function, .. } if function.text == "q" => {
                self.diagnostics.push(
                    Diagnostic::new(Code::BadSettingValue, value.span(), "`q` takes no arguments")
                        .with_label("written as a call")
                        .with_hint(
                            "write `method = q`; its rates are the learner fields `beta`, `gamma` and `explore`",
                        ),
                );
                None
            }
            Value::Word(name) if name.text == "clustering" => {
                self.diagnostics.push(
                    Diagnostic::new(Code::BadSettingValue, name.span, "`clustering` needs its three arguments")
                        .with_label("no arguments")
                        .with_hint("write `method = clustering(epsilon = 0.01, delta = 0.5, rho = 0.5)`"),
                );
                None
            }
            other => {
                let (text, span) = value_head(other);
                self.diagnostics.push(
                    Diagnostic::new(Code::BadSettingValue, span, format!("unknown learning method `{text}`"))
                        .with_label("not a method")
                        .with_optional_hint(did_you_mean(&text, ["q", "clustering"]))
                        .with_hint("methods: `q`, `clustering(epsilon = .., delta = .., rho = ..)`"),
                );
                None
            }
        }
    }

    fn generalize(&mut self, value: &Value) -> Option<Generalize> {
        let bits = self.state_bits;
        match value {
            Value::Word(word) if word.text == "none" => Some(Generalize::None),
            Value::Call { function, arguments, .. } if function.text == "hamming" => {
                let values = self.arguments(arguments, &["radius"], "hamming")?;
                let Some(radius) = values[0] else {
                    self.diagnostics.push(
                        Diagnostic::new(Code::BadSettingValue, value.span(), "`hamming` needs its radius")
                            .with_label("no radius")
                            .with_hint("write `hamming(1)`"),
                    );
                    return None;
                };
                let radius = self.whole_in_range(radius, value.span(), "hamming radius", 0, bits as u32)?;
                Some(Generalize::Hamming { radius })
            }
            Value::Call { function, arguments, .. } if function.text == "weighted_hamming" => {
                let names = ["radius", "bump", "stuck", "near", "other"];
                let values = self.arguments(arguments, &names, "weighted_hamming")?;
                // [MC91]: radius 2, BUMP and STUCK weigh 5, NEAR bits 2, other bits 1.
                let defaults = [2.0, 5.0, 5.0, 2.0, 1.0];
                let mut resolved = [0u32; 5];
                for index in 0..5 {
                    let number = values[index].unwrap_or(defaults[index]);
                    resolved[index] =
                        self.whole_in_range(number, value.span(), names[index], if index == 0 { 0 } else { 1 }, 1000)?;
                }
                let [radius, bump, stuck, near, other] = resolved;
                Some(Generalize::WeightedHamming { radius, bump, stuck, near, other })
            }
            other => {
                let (text, span) = value_head(other);
                self.diagnostics.push(
                    Diagnostic::new(Code::BadSettingValue, span, format!("unknown generalisation `{text}`"))
                        .with_label("not a generalisation")
                        .with_optional_hint(did_you_mean(&text, ["none", "hamming", "weighted_hamming"]))
                        .with_hint("choices: `none`, `hamming(k)`, `weighted_hamming(radius = 2, bump = 5, stuck = 5, near = 2, other = 1)`"),
                );
                None
            }
        }
    }

    fn table(&mut self, value: &Value) -> Option<TableStorage> {
        let choices = [("dense", TableStorage::Dense), ("sparse", TableStorage::Sparse)];
        self.word_choice(value, &choices, "table storage", "choices: `dense`, `sparse`")
    }

    fn spread(&mut self, value: &Value) -> Option<Spread> {
        let choices = [("all", Spread::All), ("existing", Spread::Existing)];
        let hint = "choices: `all` (every similar state), `existing` (only states already updated)";
        self.word_choice(value, &choices, "spread", hint)
    }

    fn percolate(&mut self, value: &Value) -> Option<Percolate> {
        let choices = [("own", Percolate::Own), ("across", Percolate::Across), ("reward", Percolate::Reward)];
        let hint = "choices: `own` (the behavior's own earlier moves), `across` (the update's error to the robot's \
                    earlier moves, whichever behavior made them), `reward` (the reward itself, likewise)";
        self.word_choice(value, &choices, "percolation", hint)
    }

    fn ties(&mut self, value: &Value) -> Option<Ties> {
        let choices = [("forward", Ties::Forward), ("random", Ties::Random)];
        let hint = "choices: `forward` (forward on an unseen row, else the first largest value), `random` (at \
                    random among the largest values)";
        self.word_choice(value, &choices, "tie rule", hint)
    }

    /// A setting whose value is one word out of a few; anything else is reported with the
    /// closest choice.
    fn word_choice<T: Copy>(&mut self, value: &Value, choices: &[(&str, T)], what: &str, hint: &str) -> Option<T> {
        if let Value::Word(word) = value {
            if let Some((_, choice)) = choices.iter().find(|(name, _)| *name == word.text) {
                return Some(*choice);
            }
        }
        let (text, span) = value_head(value);
        let last_word = what.rsplit(' ').next().unwrap_or(what);
        self.diagnostics.push(
            Diagnostic::new(Code::BadSettingValue, span, format!("unknown {what} `{text}`"))
                .with_label(format!("not a {last_word}"))
                .with_optional_hint(did_you_mean(&text, choices.iter().map(|(name, _)| *name)))
                .with_hint(hint),
        );
        None
    }

    /// Reads a call's arguments by name (or by position), each a number; `None` after an error.
    fn arguments(&mut self, arguments: &[ast::Argument], names: &[&str], function: &str) -> Option<Vec<Option<f64>>> {
        let mut values: Vec<Option<f64>> = vec![None; names.len()];
        let mut ok = true;
        for (position, argument) in arguments.iter().enumerate() {
            let slot = match &argument.name {
                Some(name) => match names.iter().position(|known| *known == name.text) {
                    Some(slot) => slot,
                    None => {
                        self.diagnostics.push(
                            Diagnostic::new(
                                Code::UnknownSetting,
                                name.span,
                                format!("`{function}` has no argument `{}`", name.text),
                            )
                            .with_label("unknown argument")
                            .with_optional_hint(did_you_mean(&name.text, names.iter().copied()))
                            .with_hint(format!("its arguments: {}", names.join(", "))),
                        );
                        ok = false;
                        continue;
                    }
                },
                None if position < names.len() => position,
                None => {
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::BadSettingValue,
                            argument.value.span(),
                            format!("`{function}` takes at most {} arguments", names.len()),
                        )
                        .with_label("one too many"),
                    );
                    ok = false;
                    continue;
                }
            };
            if values[slot].is_some() {
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::DuplicateItem,
                        argument.value.span(),
                        format!("`{}` is given twice", names[slot]),
                    )
                    .with_label("second value"),
                );
                ok = false;
                continue;
            }
            match self.number(&argument.value, names[slot]) {
                Some(number) => values[slot] = Some(number),
                None => ok = false,
            }
        }
        ok.then_some(values)
    }
}

/// The word a value starts with and its span, for "unknown X" messages.
fn value_head(value: &Value) -> (String, Span) {
    match value {
        Value::Number { text, span, .. } => (text.clone(), *span),
        Value::Word(name) => (name.text.clone(), name.span),
        Value::Call { function, .. } => (function.text.clone(), function.span),
    }
}

#[cfg(test)]
mod documentation_tests {
    use super::{LEARNER_FIELDS, LEARNER_FIELD_DOCS};

    #[test]
    fn every_learner_field_is_documented_and_its_default_changes_no_plan() {
        let documented: Vec<&str> = LEARNER_FIELD_DOCS.iter().map(|field| field.name).collect();
        let read: Vec<&str> = LEARNER_FIELDS.iter().map(|(name, _)| *name).collect();
        assert_eq!(documented, read);
        let text = |learner: &str| {
            format!(
                "architecture a {{ robot obelix {learner} behavior w {{ applicable always \
                 reward {{ +1 if forward 0 otherwise }} }} subsumption {{ w }} }}"
            )
        };
        let plan = |text: &str| crate::compile_str("a.arch", text).expect("it compiles").plan_text();
        let without = plan(&text(""));
        for field in LEARNER_FIELD_DOCS {
            let with = plan(&text(&format!("learner {{ {} = {} }}", field.name, field.default)));
            assert_eq!(with, without, "`{} = {}` is not the default", field.name, field.default);
            for value in field.values {
                let written = text(&format!("learner {{ {} = {value} }}", field.name));
                assert!(
                    crate::compile_str("a.arch", &written).is_ok(),
                    "`{} = {value}` is offered but refused",
                    field.name
                );
            }
        }
    }
}
