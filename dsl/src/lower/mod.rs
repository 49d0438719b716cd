//! Stage 2: syntax tree to plan. Resolves every name against the robot profile and the file's
//! own declarations, applies learner settings, builds the wiring graph, and reports each
//! problem it meets without stopping, so that one run lists every error of a file.
//!
//! One file per job, each an `impl Lowerer` block or free functions: [`names`] (the robot and
//! the `let`s), [`settings`] (learner and behavior settings, shared with `--set`),
//! [`behaviors`] (behaviors, rewards, policies), [`expressions`] (predicates), [`wiring`]
//! (subsumption and FSM graphs).

mod behaviors;
mod expressions;
mod names;
pub mod settings;
mod wiring;

use crate::ast;
use crate::diagnostic::Diagnostic;
use crate::plan::*;
use crate::robot::{ProfileLibrary, RobotProfile};
use crate::source::Span;
use settings::{LearnerDraft, SettingReader};
use std::collections::HashMap;

/// Where each part of a plan came from, for diagnostics found after lowering. Kept beside the
/// plan rather than in it, so that the plan stays free of source positions.
#[derive(Debug, Clone, Default)]
pub(crate) struct Provenance {
    /// The name span of each plan behavior, by index.
    pub(crate) behavior_names: Vec<Span>,
    /// The span of the `subsumption` or `fsm` block.
    pub(crate) wiring: Span,
}

/// What lowering produced: the plan (even when there were errors, so that graph validation can
/// still run on what was understood), the robot profile it resolved, and every problem.
pub(crate) struct Lowered {
    pub(crate) plan: Plan,
    pub(crate) profile: Option<RobotProfile>,
    pub(crate) provenance: Provenance,
    pub(crate) diagnostics: Vec<Diagnostic>,
}

/// Built-in names of the language; a `let` may not take one.
pub(crate) const BUILTIN_NAMES: &[&str] =
    &["always", "never", "bump", "stuck", "forward", "expired", "prev", "sonar", "action"];

/// Lowers a parsed architecture. Callers must not run the plan when there were errors.
pub(crate) fn lower(architecture: &ast::Architecture, profiles: &ProfileLibrary) -> Lowered {
    let mut lowerer = Lowerer {
        profile: None,
        lets: HashMap::new(),
        diagnostics: Vec::new(),
        condition_size: 0,
        condition_too_large: false,
        failed_lets: Default::default(),
        condition_uses_failed_let: false,
    };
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

/// The state of one lowering: the resolved profile, the file's lets, the problems so far.
struct Lowerer {
    profile: Option<RobotProfile>,
    /// Each `let` by name: its lowered predicate (`None` while in a cycle) and its name span.
    lets: HashMap<String, (Option<Predicate>, Span)>,
    diagnostics: Vec<Diagnostic>,
    /// Tests the condition being lowered holds so far, counting every `let` it inlines.
    condition_size: usize,
    /// The condition passed [`MAX_CONDITION_SIZE`]; it lowers to `never` with one diagnostic.
    condition_too_large: bool,
    /// `let`s whose own lowering failed: conditions built on them fail without a new message.
    failed_lets: std::collections::HashSet<String>,
    /// The condition being lowered uses a failed `let`.
    condition_uses_failed_let: bool,
}

/// The most tests (predicate nodes) one condition may expand to through its `let`s. A `let`
/// is inlined wherever it is used, so a chain of lets that each use the one before twice
/// doubles with every line: this bound keeps a small file from taking minutes and gigabytes.
pub const MAX_CONDITION_SIZE: usize = 10_000;

/// The deepest one condition may nest, counting the `let`s it inlines: every later stage walks
/// predicates recursively, so depth is bounded as well as size.
pub const MAX_CONDITION_DEPTH: usize = 256;

/// What an expression is being lowered for, which decides what it may mention.
#[derive(Clone, Copy, PartialEq)]
enum Context {
    /// A reward case, an applicability test, a policy rule or a `let`.
    Ordinary,
    /// Inside `prev.`: the state before the latest move.
    Previous,
}

impl Lowerer {
    fn error(&mut self, diagnostic: Diagnostic) {
        self.diagnostics.push(diagnostic);
    }

    /// Lowers one whole condition (a `let`, an applicability test, a reward case, a policy
    /// rule or a state-machine guard), refusing one that expands past [`MAX_CONDITION_SIZE`].
    fn lower_condition(&mut self, expr: &ast::Expr) -> Predicate {
        self.condition_size = 0;
        self.condition_too_large = false;
        self.condition_uses_failed_let = false;
        let predicate = self.lower_expr(expr, Context::Ordinary);
        if self.condition_uses_failed_let {
            return Predicate::Const(false);
        }
        let (size, depth) = predicate_shape(&predicate);
        if self.condition_too_large || size > MAX_CONDITION_SIZE || depth > MAX_CONDITION_DEPTH {
            self.error(
                Diagnostic::new(
                    crate::diagnostic::Code::ExpressionTooLarge,
                    expr.span(),
                    format!(
                        "this condition expands to more than {MAX_CONDITION_SIZE} tests, or nests deeper than \
                         {MAX_CONDITION_DEPTH}, through its `let`s"
                    ),
                )
                .with_label("too large once every `let` is inlined")
                .with_hint(
                    "a `let` is copied wherever it is used; use each `let` once per condition, or fewer of them",
                ),
            );
            return Predicate::Const(false);
        }
        predicate
    }

    /// A reader of setting values that reports into this lowering's diagnostics.
    fn settings(&mut self) -> SettingReader<'_> {
        let state_bits = self.profile.as_ref().map_or(crate::robot::MAX_STATE_BITS, RobotProfile::state_bit_count);
        SettingReader::new(&mut self.diagnostics, state_bits)
    }

    fn architecture_learner(&mut self, blocks: &[ast::LearnerBlock]) -> LearnerDraft {
        for extra in blocks.iter().skip(1) {
            self.error(
                Diagnostic::new(
                    crate::diagnostic::Code::DuplicateItem,
                    extra.span,
                    "an architecture has one top-level `learner` block",
                )
                .with_label("second `learner` block")
                .with_hint("merge the two blocks"),
            );
        }
        blocks.first().map(|block| self.settings().learner_block(block)).unwrap_or_default()
    }
}

/// The number of nodes of a predicate and its depth, counted without recursion.
pub(crate) fn predicate_shape(predicate: &Predicate) -> (usize, usize) {
    let mut stack = vec![(predicate, 1usize)];
    let (mut size, mut deepest) = (0, 0);
    while let Some((node, depth)) = stack.pop() {
        size += 1;
        deepest = deepest.max(depth);
        match node {
            Predicate::Not(operand) => stack.push((operand, depth + 1)),
            Predicate::And(operands) | Predicate::Or(operands) => {
                stack.extend(operands.iter().map(|operand| (operand, depth + 1)))
            }
            Predicate::Const(_) | Predicate::Sensor { .. } | Predicate::Action { .. } => {}
        }
    }
    (size, deepest)
}
