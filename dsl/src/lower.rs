//! Stage 2: syntax tree to plan. Resolves every name against the robot profile and the file's
//! own declarations, applies learner overrides, builds the wiring graph, and reports each
//! problem it meets without stopping, so that one run lists every error of a file.

use crate::ast::{self, Expr, Value};
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::*;
use crate::robot::{ProfileLibrary, RobotProfile};
use crate::source::Span;
use crate::suggest::did_you_mean;
use petgraph::graph::{DiGraph, NodeIndex};
use std::collections::{BTreeMap, HashMap};

/// Where each part of a plan came from, for diagnostics found after lowering. Kept beside the
/// plan rather than in it, so that the plan stays free of source positions.
#[derive(Debug, Clone, Default)]
pub struct Provenance {
    /// The name span of each plan behavior, by index.
    pub behavior_names: Vec<Span>,
    /// The span of the `subsumption` or `fsm` block.
    pub wiring: Span,
}

/// What lowering produced: the plan (even when there were errors, so that graph validation can
/// still run on what was understood), the robot profile it resolved, and every problem.
pub struct Lowered {
    pub plan: Plan,
    pub profile: Option<RobotProfile>,
    pub provenance: Provenance,
    pub diagnostics: Vec<Diagnostic>,
}

/// Built-in names of the language; a `let` may not take one.
pub const BUILTIN_NAMES: &[&str] =
    &["always", "never", "bump", "stuck", "forward", "expired", "prev", "sonar", "action"];

/// Lowers a parsed architecture. The plan is returned even when errors were found, so that
/// graph validation can still run on what was understood; callers must not run it then.
pub fn lower(architecture: &ast::Architecture, profiles: &ProfileLibrary) -> Lowered {
    let mut lowerer = Lowerer { profile: None, lets: HashMap::new(), diagnostics: Vec::new() };
    lowerer.resolve_robot(architecture, profiles);
    lowerer.lower_lets(&architecture.lets);
    let defaults = lowerer.architecture_learner(&architecture.learners);
    let wired_as_fsm = matches!(architecture.wirings.first(), Some(ast::Wiring::Fsm { .. }));
    let behaviors = lowerer.lower_behaviors(&architecture.behaviors, &defaults, wired_as_fsm);
    let provenance = Provenance {
        behavior_names: behaviors.iter().map(|(_, span)| *span).collect(),
        wiring: architecture.wirings.first().map_or(architecture.name.span, |wiring| wiring.span()),
    };
    let names: Vec<&str> = behaviors.iter().map(|(behavior, _)| behavior.name.as_str()).collect();
    let wiring = lowerer.lower_wiring(architecture, &names);
    let profile = lowerer.profile.clone();
    let plan = Plan {
        format_version: PLAN_FORMAT_VERSION,
        architecture: architecture.name.text.clone(),
        robot: profile
            .as_ref()
            .map_or_else(|| architecture.robots.first().map_or(String::new(), |r| r.text.clone()), |p| p.name.clone()),
        actions: profile.as_ref().map_or_else(Vec::new, |p| p.actions.iter().map(|a| a.name.clone()).collect()),
        forward_action: profile.as_ref().map_or(0, |p| p.forward_action_index()),
        state_bits: profile
            .as_ref()
            .map_or_else(Vec::new, |p| (0..p.state_bit_count()).map(|bit| p.bit_name(bit)).collect()),
        behaviors: behaviors.into_iter().map(|(behavior, _)| behavior).collect(),
        wiring,
    };
    Lowered { plan, profile, provenance, diagnostics: lowerer.diagnostics }
}

/// Applies one learner setting (as `--set` gives it) to resolved settings. `span` positions
/// are those of `field` and `value` in the text the caller will render diagnostics against.
pub fn apply_learner_setting(
    settings: &mut LearnerSettings,
    field: &ast::Name,
    value: &Value,
    profile: Option<&RobotProfile>,
) -> Vec<Diagnostic> {
    let mut lowerer = Lowerer { profile: profile.cloned(), lets: HashMap::new(), diagnostics: Vec::new() };
    let block = ast::LearnerBlock {
        span: field.span,
        settings: vec![ast::Setting { name: field.clone(), value: value.clone() }],
    };
    let draft = lowerer.learner_draft(&block);
    if lowerer.diagnostics.is_empty() {
        if let Some((method, _)) = draft.method {
            settings.method = method;
        }
        if let Some((generalize, _)) = draft.generalize {
            settings.generalize = generalize;
        }
        settings.beta = draft.beta.unwrap_or(settings.beta);
        settings.gamma = draft.gamma.unwrap_or(settings.gamma);
        settings.explore = draft.explore.unwrap_or(settings.explore);
        settings.backup = draft.backup.unwrap_or(settings.backup);
        settings.table = draft.table.unwrap_or(settings.table);
        settings.spread = draft.spread.unwrap_or(settings.spread);
    }
    lowerer.diagnostics
}

/// Checks a whole number setting of a behavior (`history`, `stall_limit`) as the file would.
pub fn behavior_number(value: &Value, what: &str, min: u32) -> Result<u32, Vec<Diagnostic>> {
    let mut lowerer = Lowerer { profile: None, lets: HashMap::new(), diagnostics: Vec::new() };
    match lowerer.whole(value, what, min, 1_000_000) {
        Some(number) => Ok(number),
        None => Err(lowerer.diagnostics),
    }
}

struct Lowerer {
    profile: Option<RobotProfile>,
    /// Each `let` by name: its lowered predicate (`None` while in a cycle) and its name span.
    lets: HashMap<String, (Option<Predicate>, Span)>,
    diagnostics: Vec<Diagnostic>,
}

/// What an expression is being lowered for, which decides what it may mention.
#[derive(Clone, Copy, PartialEq)]
enum Context {
    /// A reward case, an applicability test, a policy rule or a `let`.
    Ordinary,
    /// Inside `prev.`: the state before the latest move.
    Previous,
}

/// One learner block's fields, each with the span of its value, before defaults are applied.
#[derive(Debug, Clone, Default)]
struct LearnerDraft {
    method: Option<(Method, Span)>,
    beta: Option<f64>,
    gamma: Option<f64>,
    explore: Option<f64>,
    generalize: Option<(Generalize, Span)>,
    backup: Option<u32>,
    table: Option<TableStorage>,
    spread: Option<Spread>,
}

const LEARNER_FIELDS: &[&str] = &["method", "beta", "gamma", "explore", "generalize", "backup", "table", "spread"];

impl Lowerer {
    fn error(&mut self, diagnostic: Diagnostic) {
        self.diagnostics.push(diagnostic);
    }

    fn resolve_robot(&mut self, architecture: &ast::Architecture, profiles: &ProfileLibrary) {
        for extra in architecture.robots.iter().skip(1) {
            self.error(
                Diagnostic::new(Code::DuplicateItem, extra.span, "an architecture names its robot once")
                    .with_label("second `robot`")
                    .with_hint("remove this line"),
            );
        }
        let Some(robot) = architecture.robots.first() else {
            self.error(
                Diagnostic::new(
                    Code::MissingRobot,
                    architecture.name.span,
                    format!("architecture `{}` names no robot", architecture.name.text),
                )
                .with_label("no `robot` line in this architecture")
                .with_hint("add `robot obelix` as its first line"),
            );
            return;
        };
        match profiles.find(&robot.text) {
            Ok(Some(profile)) => self.profile = Some(profile),
            Ok(None) => {
                let known = profiles.known_names();
                let hint = did_you_mean(&robot.text, known.iter().map(String::as_str))
                    .unwrap_or_else(|| format!("known robots: {}", known.join(", ")));
                self.error(
                    Diagnostic::new(Code::UnknownRobot, robot.span, format!("unknown robot `{}`", robot.text))
                        .with_label("no robot profile of this name")
                        .with_hint(hint),
                );
            }
            Err(error) => self.error(
                Diagnostic::new(
                    Code::UnknownRobot,
                    robot.span,
                    format!("the profile of robot `{}` cannot be read", robot.text),
                )
                .with_label("broken robot profile")
                .with_hint(error.to_string()),
            ),
        }
    }

    fn lower_lets(&mut self, lets: &[ast::Let]) {
        // Declare every let first (so order in the file does not matter), then lower them in
        // dependency order; a let in a cycle is reported and lowers to nothing.
        let mut declared: Vec<&ast::Let> = Vec::new();
        for let_ in lets {
            if BUILTIN_NAMES.contains(&let_.name.text.as_str()) {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateLet,
                        let_.name.span,
                        format!("`{}` is a built-in name", let_.name.text),
                    )
                    .with_label("a `let` cannot take a built-in name")
                    .with_hint("choose another name"),
                );
            } else if let Some((_, first)) = self.lets.get(&let_.name.text) {
                let first = *first;
                self.error(
                    Diagnostic::new(
                        Code::DuplicateLet,
                        let_.name.span,
                        format!("`{}` is defined twice", let_.name.text),
                    )
                    .with_label("second definition")
                    .with_hint(format!("the first is at byte {}; rename or remove one", first.start)),
                );
            } else {
                self.lets.insert(let_.name.text.clone(), (None, let_.name.span));
                declared.push(let_);
            }
        }
        let index: HashMap<&str, NodeIndex> = HashMap::new();
        let mut graph: DiGraph<usize, ()> = DiGraph::new();
        let mut index = index;
        for (position, let_) in declared.iter().enumerate() {
            index.insert(let_.name.text.as_str(), graph.add_node(position));
        }
        for (position, let_) in declared.iter().enumerate() {
            let mut references = Vec::new();
            collect_references(&let_.value, &mut references);
            for reference in references {
                if let Some(dependency) = index.get(reference.as_str()) {
                    graph.add_edge(*dependency, NodeIndex::new(position), ());
                }
            }
        }
        let mut cyclic = vec![false; declared.len()];
        for component in petgraph::algo::tarjan_scc(&graph) {
            let self_loop = component.len() == 1 && graph.contains_edge(component[0], component[0]);
            if component.len() > 1 || self_loop {
                let mut members: Vec<usize> = component.iter().map(|node| graph[*node]).collect();
                members.sort_unstable();
                for member in &members {
                    cyclic[*member] = true;
                }
                let names: Vec<String> =
                    members.iter().map(|member| format!("`{}`", declared[*member].name.text)).collect();
                let first = declared[members[0]];
                self.error(
                    Diagnostic::new(
                        Code::LetCycle,
                        first.name.span,
                        format!("{} refer to each other in a cycle", names.join(", ")),
                    )
                    .with_label("this `let` depends on itself")
                    .with_hint("a `let` may only use names defined without it"),
                );
            }
        }
        let acyclic = petgraph::visit::NodeFiltered::from_fn(&graph, |node| !cyclic[graph[node]]);
        let order = petgraph::algo::toposort(&acyclic, None).unwrap_or_default();
        for node in order {
            let let_ = declared[graph[node]];
            let predicate = self.lower_expr(&let_.value, Context::Ordinary);
            if let Some(entry) = self.lets.get_mut(&let_.name.text) {
                entry.0 = Some(predicate);
            }
        }
    }

    fn architecture_learner(&mut self, blocks: &[ast::LearnerBlock]) -> LearnerDraft {
        for extra in blocks.iter().skip(1) {
            self.error(
                Diagnostic::new(Code::DuplicateItem, extra.span, "an architecture has one top-level `learner` block")
                    .with_label("second `learner` block")
                    .with_hint("merge the two blocks"),
            );
        }
        blocks.first().map(|block| self.learner_draft(block)).unwrap_or_default()
    }

    fn learner_draft(&mut self, block: &ast::LearnerBlock) -> LearnerDraft {
        let mut draft = LearnerDraft::default();
        let mut seen: BTreeMap<&str, Span> = BTreeMap::new();
        for setting in &block.settings {
            let field = setting.name.text.as_str();
            if !LEARNER_FIELDS.contains(&field) {
                self.error(
                    Diagnostic::new(
                        Code::UnknownSetting,
                        setting.name.span,
                        format!("unknown learner setting `{field}`"),
                    )
                    .with_label("not a learner setting")
                    .with_optional_hint(did_you_mean(field, LEARNER_FIELDS.iter().copied()))
                    .with_hint(format!("learner settings: {}", LEARNER_FIELDS.join(", "))),
                );
                continue;
            }
            if seen.insert(field, setting.name.span).is_some() {
                self.error(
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
            let value = &setting.value;
            match field {
                "method" => draft.method = self.method(value).map(|method| (method, value.span())),
                "beta" => draft.beta = self.fraction(value, "beta", false),
                "gamma" => draft.gamma = self.fraction(value, "gamma", false),
                "explore" => draft.explore = self.fraction(value, "explore", true),
                "generalize" => draft.generalize = self.generalize(value).map(|generalize| (generalize, value.span())),
                "backup" => draft.backup = self.whole(value, "backup", 0, 64),
                "table" => draft.table = self.table(value),
                "spread" => draft.spread = self.spread(value),
                _ => {}
            }
        }
        draft
    }

    fn resolve_learner(&mut self, defaults: &LearnerDraft, own: &LearnerDraft) -> LearnerSettings {
        let fallback = LearnerSettings::default();
        let method = own.method.clone().or_else(|| defaults.method.clone());
        let generalize = own.generalize.clone().or_else(|| defaults.generalize.clone());
        if let (Some((Method::Clustering { .. }, method_span)), Some((_, generalize_span))) = (&method, &generalize) {
            // Point at whichever of the two the behavior itself wrote: that is the line to change.
            let span = if own.method.is_some() { *method_span } else { *generalize_span };
            self.error(
                Diagnostic::new(
                    Code::GeneralizeWithClustering,
                    span,
                    "`generalize` cannot be combined with `method = clustering(..)`",
                )
                .with_label("clustering generalises by itself")
                .with_hint(
                    "clustering merges similar states into clusters; remove `generalize` where clustering is used",
                ),
            );
        }
        LearnerSettings {
            method: method.map_or(fallback.method, |(method, _)| method),
            beta: own.beta.or(defaults.beta).unwrap_or(fallback.beta),
            gamma: own.gamma.or(defaults.gamma).unwrap_or(fallback.gamma),
            explore: own.explore.or(defaults.explore).unwrap_or(fallback.explore),
            generalize: generalize.map_or(fallback.generalize, |(generalize, _)| generalize),
            backup: own.backup.or(defaults.backup).unwrap_or(fallback.backup),
            table: own.table.or(defaults.table).unwrap_or(fallback.table),
            spread: own.spread.or(defaults.spread).unwrap_or(fallback.spread),
        }
    }

    fn number(&mut self, value: &Value, what: &str) -> Option<f64> {
        match value {
            Value::Number { value, .. } if value.is_finite() => Some(*value),
            Value::Number { span, text, .. } => {
                self.error(
                    Diagnostic::new(Code::OutOfRange, *span, format!("`{text}` is too large for `{what}`"))
                        .with_label("not a finite number"),
                );
                None
            }
            other => {
                self.error(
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
        let ok = if zero_allowed { (0.0..=1.0).contains(&number) } else { number > 0.0 && number <= 1.0 };
        if ok {
            Some(number)
        } else {
            let range = if zero_allowed { "[0, 1]" } else { "(0, 1]" };
            self.error(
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

    fn whole(&mut self, value: &Value, what: &str, min: u32, max: u32) -> Option<u32> {
        let number = self.number(value, what)?;
        self.whole_in_range(number, value.span(), what, min, max)
    }

    fn whole_in_range(&mut self, number: f64, span: Span, what: &str, min: u32, max: u32) -> Option<u32> {
        if number.fract() != 0.0 || number < f64::from(min) || number > f64::from(max) {
            self.error(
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
                        self.error(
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
            other => {
                let (text, span) = value_head(other);
                self.error(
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
        let bits = self.profile.as_ref().map_or(crate::robot::MAX_STATE_BITS, |profile| profile.state_bit_count());
        match value {
            Value::Word(word) if word.text == "none" => Some(Generalize::None),
            Value::Call { function, arguments, .. } if function.text == "hamming" => {
                let values = self.arguments(arguments, &["radius"], "hamming")?;
                let Some(radius) = values[0] else {
                    self.error(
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
                self.error(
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
        self.error(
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
                        self.error(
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
                    self.error(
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
                self.error(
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

    fn lower_behaviors(
        &mut self,
        behaviors: &[ast::Behavior],
        defaults: &LearnerDraft,
        wired_as_fsm: bool,
    ) -> Vec<(BehaviorPlan, Span)> {
        let mut lowered: Vec<(BehaviorPlan, Span)> = Vec::new();
        for behavior in behaviors {
            if lowered.iter().any(|(existing, _)| existing.name == behavior.name.text) {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateBehavior,
                        behavior.name.span,
                        format!("behavior `{}` is declared twice", behavior.name.text),
                    )
                    .with_label("second declaration")
                    .with_hint("rename or remove one"),
                );
                continue;
            }
            let plan = self.lower_behavior(behavior, defaults, wired_as_fsm);
            lowered.push((plan, behavior.name.span));
        }
        lowered
    }

    fn lower_behavior(
        &mut self,
        behavior: &ast::Behavior,
        defaults: &LearnerDraft,
        wired_as_fsm: bool,
    ) -> BehaviorPlan {
        let mut applicable = None;
        let mut history = None;
        let mut stall_limit = None;
        let mut reward: Option<Vec<RewardCase>> = None;
        let mut policy: Option<Control> = None;
        let mut learner: Option<LearnerDraft> = None;
        let mut seen: Vec<(&str, Span)> = Vec::new();
        for item in &behavior.items {
            let (kind, span) = match item {
                ast::BehaviorItem::Applicable { span, .. } => ("applicable", *span),
                ast::BehaviorItem::History { span, .. } => ("history", *span),
                ast::BehaviorItem::StallLimit { span, .. } => ("stall_limit", *span),
                ast::BehaviorItem::Reward { span, .. } => ("reward", *span),
                ast::BehaviorItem::PolicyRandom { span } | ast::BehaviorItem::PolicyRules { span, .. } => {
                    ("policy", *span)
                }
                ast::BehaviorItem::Learner(block) => ("learner", block.span),
            };
            if seen.iter().any(|(earlier, _)| *earlier == kind) {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateItem,
                        span,
                        format!("behavior `{}` has two `{kind}` clauses", behavior.name.text),
                    )
                    .with_label("second clause")
                    .with_hint("keep one"),
                );
                continue;
            }
            seen.push((kind, span));
            match item {
                ast::BehaviorItem::Applicable { condition, span } => {
                    if wired_as_fsm {
                        self.error(
                            Diagnostic::new(Code::IgnoredSetting, *span, "`applicable` has no effect under an `fsm`")
                                .with_label("ignored")
                                .with_hint("the state machine's rules decide which behavior is active"),
                        );
                    }
                    applicable = Some(self.lower_expr(condition, Context::Ordinary));
                }
                ast::BehaviorItem::History { value, .. } => {
                    history = self.whole_in_range(value.value, value.span, "history", 0, 1_000_000)
                }
                ast::BehaviorItem::StallLimit { value, .. } => {
                    stall_limit = self.whole_in_range(value.value, value.span, "stall_limit", 1, 1_000_000)
                }
                ast::BehaviorItem::Reward { span, cases } => reward = Some(self.lower_reward(*span, cases)),
                ast::BehaviorItem::PolicyRandom { .. } => policy = Some(Control::RandomPolicy),
                ast::BehaviorItem::PolicyRules { span, rules } => policy = Some(self.lower_policy(*span, rules)),
                ast::BehaviorItem::Learner(block) => learner = Some(self.learner_draft(block)),
            }
        }
        let control = match policy {
            Some(policy) => {
                if let Some(block) = behavior.items.iter().find_map(|item| match item {
                    ast::BehaviorItem::Learner(block) => Some(block),
                    _ => None,
                }) {
                    self.error(
                        Diagnostic::new(
                            Code::IgnoredSetting,
                            block.span,
                            "a `learner` block has no effect on a fixed `policy`",
                        )
                        .with_label("ignored"),
                    );
                }
                policy
            }
            None => {
                if reward.is_none() {
                    self.error(
                        Diagnostic::new(
                            Code::MissingReward,
                            behavior.name.span,
                            format!("behavior `{}` learns but has no reward", behavior.name.text),
                        )
                        .with_label("no `reward { .. }` and no `policy`")
                        .with_hint("add `reward { +1 if forward\n 0 otherwise }` or a fixed `policy`"),
                    );
                }
                Control::Learned(self.resolve_learner(defaults, &learner.unwrap_or_default()))
            }
        };
        BehaviorPlan {
            name: behavior.name.text.clone(),
            applicable: if wired_as_fsm {
                Predicate::Const(true)
            } else {
                applicable.unwrap_or(Predicate::Const(true))
            },
            history: history.unwrap_or(0),
            stall_limit,
            reward: reward.unwrap_or_default(),
            control,
        }
    }

    fn lower_reward(&mut self, span: Span, cases: &[ast::RewardCase]) -> Vec<RewardCase> {
        let mut lowered = Vec::new();
        let mut closed = false;
        for case in cases {
            if closed {
                self.error(
                    Diagnostic::new(
                        Code::UnreachableCase,
                        case.span,
                        "this case comes after `otherwise` and is never chosen",
                    )
                    .with_label("unreachable")
                    .with_hint("move it above `otherwise` or remove it"),
                );
                continue;
            }
            let Some(reward) = self.number(&number_value(&case.reward), "reward") else { continue };
            let when = match &case.condition {
                ast::Condition::Otherwise(_) => {
                    closed = true;
                    Predicate::Const(true)
                }
                ast::Condition::If(expr) => self.lower_expr(expr, Context::Ordinary),
            };
            lowered.push(RewardCase { reward, when });
        }
        if !closed {
            self.error(
                Diagnostic::new(Code::MissingOtherwise, span, "this reward list has no `otherwise` case")
                    .with_label("some steps would have no reward")
                    .with_hint("end the list with `0 otherwise`"),
            );
        }
        lowered
    }

    fn lower_policy(&mut self, span: Span, rules: &[ast::PolicyRule]) -> Control {
        let mut lowered = Vec::new();
        let mut closed = false;
        for rule in rules {
            if closed {
                self.error(
                    Diagnostic::new(
                        Code::UnreachableCase,
                        rule.span,
                        "this rule comes after `otherwise` and is never chosen",
                    )
                    .with_label("unreachable")
                    .with_hint("move it above `otherwise` or remove it"),
                );
                continue;
            }
            let action = self.action(&rule.action);
            let when = match &rule.condition {
                ast::Condition::Otherwise(_) => {
                    closed = true;
                    Predicate::Const(true)
                }
                ast::Condition::If(expr) => self.lower_expr(expr, Context::Ordinary),
            };
            if let Some(action) = action {
                lowered.push(PolicyRule { action, when });
            }
        }
        if !closed {
            self.error(
                Diagnostic::new(Code::MissingOtherwise, span, "this policy has no `otherwise` rule")
                    .with_label("some steps would have no action")
                    .with_hint("end the list with an action and `otherwise`, such as `left45 otherwise`"),
            );
        }
        Control::RulePolicy(lowered)
    }

    fn action(&mut self, name: &ast::Name) -> Option<usize> {
        let profile = self.profile.as_ref()?;
        match profile.action_index(&name.text) {
            Some(index) => Some(index),
            None => {
                let names: Vec<String> = profile.actions.iter().map(|action| action.name.clone()).collect();
                self.error(
                    Diagnostic::new(
                        Code::UnknownAction,
                        name.span,
                        format!("robot `{}` has no action `{}`", profile.name, name.text),
                    )
                    .with_label("unknown action")
                    .with_optional_hint(did_you_mean(&name.text, names.iter().map(String::as_str)))
                    .with_hint(format!("its actions: {}", names.join(", "))),
                );
                None
            }
        }
    }

    fn lower_expr(&mut self, expr: &Expr, context: Context) -> Predicate {
        match expr {
            Expr::Path { segments, span } => self.lower_path(segments, *span, context),
            Expr::Reduce { reducer, path, span } => {
                let test = match reducer {
                    ast::Reducer::Any => BitTest::AnyOn,
                    ast::Reducer::All => BitTest::AllOn,
                };
                let (path, context) = match path.first() {
                    Some(first) if first.text == "prev" && context == Context::Ordinary => {
                        (&path[1..], Context::Previous)
                    }
                    _ => (&path[..], context),
                };
                match path.first() {
                    Some(first) if first.text == "sonar" => self.sonar(path, *span, test, context),
                    _ => {
                        self.error(
                            Diagnostic::new(Code::UnreducedSonar, *span, "`any(..)` and `all(..)` take a sonar list")
                                .with_label("not a sonar list")
                                .with_hint("write `any(sonar.front.near)`; test `bump` or `stuck` without `any`"),
                        );
                        Predicate::Const(false)
                    }
                }
            }
            Expr::ActionIs { actions, span } => {
                if context == Context::Previous {
                    self.error(
                        Diagnostic::new(Code::BadPrev, *span, "the action before the latest one is not kept")
                            .with_label("no previous action"),
                    );
                    return Predicate::Const(false);
                }
                let mut indices: Vec<usize> = actions.iter().filter_map(|action| self.action(action)).collect();
                indices.sort_unstable();
                indices.dedup();
                Predicate::Action { actions: indices }
            }
            Expr::Not { operand, .. } => Predicate::Not(Box::new(self.lower_expr(operand, context))),
            Expr::And { operands, .. } => {
                Predicate::And(operands.iter().map(|operand| self.lower_expr(operand, context)).collect())
            }
            Expr::Or { operands, .. } => {
                Predicate::Or(operands.iter().map(|operand| self.lower_expr(operand, context)).collect())
            }
        }
    }

    fn moment(context: Context) -> Moment {
        match context {
            Context::Ordinary => Moment::Now,
            Context::Previous => Moment::Before,
        }
    }

    fn flag_bit(&self, bump: bool) -> usize {
        self.profile.as_ref().map_or(0, |profile| if bump { profile.bump_bit() } else { profile.stuck_bit() })
    }

    fn lower_path(&mut self, segments: &[ast::Name], span: Span, context: Context) -> Predicate {
        let first = &segments[0];
        let rest = &segments[1..];
        let single = rest.is_empty();
        match first.text.as_str() {
            "always" if single => Predicate::Const(true),
            "never" if single => Predicate::Const(false),
            "bump" | "stuck" if single => {
                if self.profile.is_none() {
                    return Predicate::Const(false);
                }
                Predicate::Sensor {
                    test: BitTest::AnyOn,
                    moment: Self::moment(context),
                    bits: vec![self.flag_bit(first.text == "bump")],
                }
            }
            "forward" if single => {
                if context == Context::Previous {
                    self.error(
                        Diagnostic::new(Code::BadPrev, span, "the action before the latest one is not kept")
                            .with_label("no previous action")
                            .with_hint("`forward` already means the latest move"),
                    );
                    return Predicate::Const(false);
                }
                Predicate::Action {
                    actions: self
                        .profile
                        .as_ref()
                        .map_or_else(Vec::new, |profile| vec![profile.forward_action_index()]),
                }
            }
            "expired" if single => {
                self.error(
                    Diagnostic::new(
                        Code::MisplacedExpired,
                        span,
                        "`expired` can only stand alone as an `fsm` rule's condition",
                    )
                    .with_label("not allowed here")
                    .with_hint("write `expired -> STATE` in a `from` block"),
                );
                Predicate::Const(false)
            }
            "prev" => {
                if context == Context::Previous {
                    self.error(
                        Diagnostic::new(
                            Code::BadPrev,
                            span,
                            "`prev.` can be used once: only the state before the latest move is kept",
                        )
                        .with_label("`prev.` twice"),
                    );
                    return Predicate::Const(false);
                }
                if single {
                    self.error(
                        Diagnostic::new(Code::BadPrev, span, "`prev` needs a percept after it")
                            .with_label("`prev` alone")
                            .with_hint("write `prev.bump`, `prev.stuck` or `prev.NAME`"),
                    );
                    return Predicate::Const(false);
                }
                self.lower_path(rest, span, Context::Previous)
            }
            "sonar" => {
                self.error(
                    Diagnostic::new(Code::UnreducedSonar, span, "a sonar list is not a truth value")
                        .with_label("a list of bits")
                        .with_hint(format!(
                            "reduce it: `any({0})` or `all({0})`",
                            segments.iter().map(|s| s.text.as_str()).collect::<Vec<_>>().join(".")
                        )),
                );
                Predicate::Const(false)
            }
            name if single && self.lets.contains_key(name) => {
                let predicate = self.lets[name].0.clone().unwrap_or(Predicate::Const(false));
                match context {
                    Context::Ordinary => predicate,
                    Context::Previous => match shift_to_before(&predicate) {
                        Some(shifted) => shifted,
                        None => {
                            self.error(
                                Diagnostic::new(
                                    Code::BadPrev,
                                    span,
                                    format!("`prev.{name}` needs `{name}` to read only the current percepts"),
                                )
                                .with_label("uses an action or `prev.` already")
                                .with_hint("only the state before the latest move is kept, and no earlier action"),
                            );
                            Predicate::Const(false)
                        }
                    },
                }
            }
            _ => {
                let written: Vec<&str> = segments.iter().map(|segment| segment.text.as_str()).collect();
                let written = written.join(".");
                let mut candidates: Vec<&str> = self.lets.keys().map(String::as_str).collect();
                candidates.extend(["always", "never", "bump", "stuck", "forward", "expired"]);
                candidates.sort_unstable();
                let mut diagnostic = Diagnostic::new(Code::UnknownName, span, format!("unknown name `{written}`"))
                    .with_label("not a percept, `let` or keyword")
                    .with_optional_hint(did_you_mean(&written, candidates.iter().copied()));
                if first.text == "action" {
                    diagnostic = diagnostic.with_hint("test the action with `action == NAME` or `action in { .. }`");
                } else if diagnostic.hints.is_empty() {
                    diagnostic =
                        diagnostic.with_hint("define it with `let NAME = ...` or use a percept such as `bump`");
                }
                self.error(diagnostic);
                Predicate::Const(false)
            }
        }
    }

    fn sonar(&mut self, path: &[ast::Name], span: Span, test: BitTest, context: Context) -> Predicate {
        let Some(profile) = self.profile.clone() else { return Predicate::Const(false) };
        if path.len() != 3 {
            self.error(
                Diagnostic::new(Code::UnreducedSonar, span, "a sonar list reads `sonar.GROUP.BIN`")
                    .with_label("wrong shape")
                    .with_hint(format!(
                        "groups: {}; bins: {}",
                        profile.sonar.groups.keys().cloned().collect::<Vec<_>>().join(", "),
                        profile.sonar.bins.iter().map(|bin| bin.name.clone()).collect::<Vec<_>>().join(", ")
                    )),
            );
            return Predicate::Const(false);
        }
        let (group, bin) = (&path[1], &path[2]);
        let mut ok = true;
        if !profile.sonar.groups.contains_key(&group.text) {
            let groups: Vec<&str> = profile.sonar.groups.keys().map(String::as_str).collect();
            self.error(
                Diagnostic::new(
                    Code::UnknownSonarGroup,
                    group.span,
                    format!("robot `{}` has no sonar group `{}`", profile.name, group.text),
                )
                .with_label("unknown sonar group")
                .with_optional_hint(did_you_mean(&group.text, groups.iter().copied()))
                .with_hint(format!("its groups: {}", groups.join(", "))),
            );
            ok = false;
        }
        if profile.bin_index(&bin.text).is_none() {
            let bins: Vec<&str> = profile.sonar.bins.iter().map(|bin| bin.name.as_str()).collect();
            self.error(
                Diagnostic::new(
                    Code::UnknownSonarBin,
                    bin.span,
                    format!("robot `{}` has no sonar bin `{}`", profile.name, bin.text),
                )
                .with_label("unknown range bin")
                .with_optional_hint(did_you_mean(&bin.text, bins.iter().copied()))
                .with_hint(format!("its bins: {}", bins.join(", "))),
            );
            ok = false;
        }
        match profile.group_bits(&group.text, &bin.text) {
            Some(bits) if ok => Predicate::Sensor { test, moment: Self::moment(context), bits },
            _ => Predicate::Const(false),
        }
    }

    fn lower_wiring(&mut self, architecture: &ast::Architecture, names: &[&str]) -> Wiring {
        if architecture.wirings.is_empty() {
            self.error(
                Diagnostic::new(
                    Code::BadWiringCount,
                    architecture.name.span,
                    format!("architecture `{}` has no wiring", architecture.name.text),
                )
                .with_label("no `subsumption` or `fsm` block")
                .with_hint("add `subsumption { a > b }` or `fsm { start a ... }`"),
            );
        }
        for extra in architecture.wirings.iter().skip(1) {
            self.error(
                Diagnostic::new(Code::BadWiringCount, extra.span(), "an architecture has one wiring block")
                    .with_label("second wiring block")
                    .with_hint("use one `subsumption` or one `fsm` block"),
            );
        }
        match architecture.wirings.first() {
            Some(ast::Wiring::Fsm { span, starts, blocks }) => self.lower_fsm(*span, starts, blocks, names),
            Some(ast::Wiring::Subsumption { span, chains }) => self.lower_subsumption(*span, chains, names),
            None => Wiring::Subsumption(SubsumptionNetwork { graph: DiGraph::new() }),
        }
    }

    fn behavior_reference(&mut self, name: &ast::Name, names: &[&str], code: Code, what: &str) -> Option<usize> {
        match names.iter().position(|known| *known == name.text) {
            Some(index) => Some(index),
            None => {
                self.error(
                    Diagnostic::new(code, name.span, format!("{what} `{}` is not a declared behavior", name.text))
                        .with_label("not declared")
                        .with_optional_hint(did_you_mean(&name.text, names.iter().copied()))
                        .with_hint(format!("declare it with `behavior {} {{ .. }}`", name.text)),
                );
                None
            }
        }
    }

    fn lower_subsumption(&mut self, span: Span, chains: &[Vec<ast::Name>], names: &[&str]) -> Wiring {
        let mut graph = DiGraph::new();
        if chains.is_empty() {
            self.error(
                Diagnostic::new(Code::BadWiringCount, span, "this `subsumption` block wires no behavior")
                    .with_label("empty")
                    .with_hint("list behaviors from the highest priority down: `a > b > c`"),
            );
        }
        for extra in chains.iter().skip(1) {
            let chain_span = extra[0].span.join(extra[extra.len() - 1].span);
            self.error(
                Diagnostic::new(Code::MultipleChains, chain_span, "a `subsumption` block holds one priority chain")
                    .with_label("second chain")
                    .with_hint("join the chains into one: `a > b > c`"),
            );
        }
        let Some(chain) = chains.first() else { return Wiring::Subsumption(SubsumptionNetwork { graph }) };
        let mut members: Vec<usize> = Vec::new();
        for name in chain {
            let Some(index) = self.behavior_reference(name, names, Code::UndeclaredBehavior, "wired behavior") else {
                continue;
            };
            if members.contains(&index) {
                self.error(
                    Diagnostic::new(
                        Code::RepeatedInChain,
                        name.span,
                        format!("`{}` appears twice in the chain", name.text),
                    )
                    .with_label("repeated")
                    .with_hint("each behavior has one place in the priority order"),
                );
                continue;
            }
            members.push(index);
        }
        // The chain lists the highest priority first; build from the bottom up, so that each
        // suppressor takes the line below on its side and the next behavior up on its top.
        let nodes: Vec<NodeIndex> =
            members.iter().map(|index| graph.add_node(SubsumptionNode::Behavior(*index))).collect();
        let motor = graph.add_node(SubsumptionNode::Motor);
        if let Some((lowest, higher)) = nodes.split_last() {
            let mut line = *lowest;
            for upper in higher.iter().rev() {
                let suppressor = graph.add_node(SubsumptionNode::Suppressor);
                graph.add_edge(line, suppressor, SuppressorInput::Side);
                graph.add_edge(*upper, suppressor, SuppressorInput::Top);
                line = suppressor;
            }
            graph.add_edge(line, motor, SuppressorInput::Output);
        }
        Wiring::Subsumption(SubsumptionNetwork { graph })
    }

    fn lower_fsm(&mut self, span: Span, starts: &[ast::Name], blocks: &[ast::FromBlock], names: &[&str]) -> Wiring {
        let mut graph = DiGraph::new();
        let any = graph.add_node(FsmNode::AnyState);
        let states: Vec<NodeIndex> = (0..names.len()).map(|index| graph.add_node(FsmNode::Behavior(index))).collect();
        for extra in starts.iter().skip(1) {
            self.error(
                Diagnostic::new(Code::DuplicateItem, extra.span, "a state machine has one `start`")
                    .with_label("second `start`")
                    .with_hint("keep one"),
            );
        }
        let start = match starts.first() {
            Some(start) => self.behavior_reference(start, names, Code::UnknownState, "start state"),
            None => {
                self.error(
                    Diagnostic::new(Code::MissingStart, span, "this state machine has no `start`")
                        .with_label("no `start` line")
                        .with_optional_hint(names.first().map(|first| format!("add `start {first}`"))),
                );
                None
            }
        };
        let mut order = 0;
        let mut seen_blocks: Vec<&str> = Vec::new();
        for block in blocks {
            if seen_blocks.contains(&block.state.text.as_str()) {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateItem,
                        block.state.span,
                        format!("state `{}` has two `from` blocks", block.state.text),
                    )
                    .with_label("second block")
                    .with_hint("merge their rules into one block, in the order they should be tried"),
                );
                continue;
            }
            seen_blocks.push(&block.state.text);
            let source = if block.state.text == "any" {
                Some(any)
            } else {
                self.behavior_reference(&block.state, names, Code::UnknownState, "state").map(|index| states[index])
            };
            for rule in &block.rules {
                let guard = match &rule.guard {
                    Expr::Path { segments, .. } if segments.len() == 1 && segments[0].text == "expired" => {
                        Guard::Expired
                    }
                    guard => Guard::When(self.lower_expr(guard, Context::Ordinary)),
                };
                let target = self.behavior_reference(&rule.target, names, Code::UnknownState, "target state");
                if let (Some(source), Some(target)) = (source, target) {
                    graph.add_edge(source, states[target], Transition { order, guard });
                }
                order += 1;
            }
        }
        Wiring::Fsm(StateMachine { start: start.unwrap_or(0), graph })
    }
}

/// Names an expression refers to that could be `let`s, for the dependency graph.
fn collect_references(expr: &Expr, references: &mut Vec<String>) {
    match expr {
        Expr::Path { segments, .. } => {
            let name = if segments[0].text == "prev" { segments.get(1) } else { segments.first() };
            if let Some(name) = name {
                references.push(name.text.clone());
            }
        }
        Expr::Reduce { .. } | Expr::ActionIs { .. } => {}
        Expr::Not { operand, .. } => collect_references(operand, references),
        Expr::And { operands, .. } | Expr::Or { operands, .. } => {
            for operand in operands {
                collect_references(operand, references);
            }
        }
    }
}

/// The same predicate read one state earlier, or `None` if it tests an action or `prev.` already.
fn shift_to_before(predicate: &Predicate) -> Option<Predicate> {
    Some(match predicate {
        Predicate::Const(value) => Predicate::Const(*value),
        Predicate::Sensor { test, moment: Moment::Now, bits } => {
            Predicate::Sensor { test: *test, moment: Moment::Before, bits: bits.clone() }
        }
        Predicate::Sensor { moment: Moment::Before, .. } | Predicate::Action { .. } => return None,
        Predicate::Not(operand) => Predicate::Not(Box::new(shift_to_before(operand)?)),
        Predicate::And(operands) => Predicate::And(operands.iter().map(shift_to_before).collect::<Option<_>>()?),
        Predicate::Or(operands) => Predicate::Or(operands.iter().map(shift_to_before).collect::<Option<_>>()?),
    })
}

fn number_value(number: &ast::Number) -> Value {
    Value::Number { value: number.value, text: number.text.clone(), span: number.span }
}

/// The word a value starts with and its span, for "unknown X" messages.
fn value_head(value: &Value) -> (String, Span) {
    match value {
        Value::Number { text, span, .. } => (text.clone(), *span),
        Value::Word(name) => (name.text.clone(), name.span),
        Value::Call { function, .. } => (function.text.clone(), function.span),
    }
}
