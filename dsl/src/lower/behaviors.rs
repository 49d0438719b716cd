//! Behaviors: their clauses, reward lists and fixed policies.

use super::settings::{resolve_learner, LearnerDraft};
use super::Lowerer;
use crate::ast::{self, Value};
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::*;
use crate::source::Span;
use crate::suggest::did_you_mean;

impl Lowerer {
    pub(super) fn lower_behaviors(
        &mut self,
        behaviors: &[ast::Behavior],
        defaults: &LearnerDraft,
        wired_as_fsm: bool,
    ) -> Vec<(BehaviorPlan, Span)> {
        let mut lowered: Vec<(BehaviorPlan, Span)> = Vec::new();
        for behavior in behaviors {
            if let Some((_, first)) = lowered.iter().find(|(existing, _)| existing.name == behavior.name.text) {
                let first = *first;
                self.error(
                    Diagnostic::new(
                        Code::DuplicateBehavior,
                        behavior.name.span,
                        format!("behavior `{}` is declared twice", behavior.name.text),
                    )
                    .with_label("second declaration")
                    .with_related(first, "first declaration here")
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
        let mut applicable_written = String::from("always");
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
                    applicable = Some(self.lower_condition(condition));
                    applicable_written = condition.written();
                }
                ast::BehaviorItem::History { value, .. } => {
                    history = self.settings().whole_in_range(value.value, value.span, "history", 0, 1_000_000)
                }
                ast::BehaviorItem::StallLimit { value, .. } => {
                    stall_limit = self.settings().whole_in_range(value.value, value.span, "stall_limit", 1, 1_000_000)
                }
                ast::BehaviorItem::Reward { span, cases } => reward = Some(self.lower_reward(*span, cases)),
                ast::BehaviorItem::PolicyRandom { .. } => policy = Some(Control::RandomPolicy),
                ast::BehaviorItem::PolicyRules { span, rules } => policy = Some(self.lower_policy(*span, rules)),
                ast::BehaviorItem::Learner(block) => learner = Some(self.settings().learner_block(block)),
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
                Control::Learned(resolve_learner(&mut self.diagnostics, defaults, &learner.unwrap_or_default()))
            }
        };
        BehaviorPlan {
            name: behavior.name.text.clone(),
            applicable: if wired_as_fsm {
                Predicate::Const(true)
            } else {
                applicable.unwrap_or(Predicate::Const(true))
            },
            applicable_written: if wired_as_fsm { "always".into() } else { applicable_written },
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
            let Some(reward) = self.settings().number(&number_value(&case.reward), "reward") else { continue };
            let when = match &case.condition {
                ast::Condition::Otherwise(_) => {
                    closed = true;
                    Predicate::Const(true)
                }
                ast::Condition::If(expr) => self.lower_condition(expr),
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
                // Its action is still checked: a misspelt one is reported too.
                self.action(&rule.action);
                continue;
            }
            let action = self.action(&rule.action);
            let when = match &rule.condition {
                ast::Condition::Otherwise(_) => {
                    closed = true;
                    Predicate::Const(true)
                }
                ast::Condition::If(expr) => self.lower_condition(expr),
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

    pub(super) fn action(&mut self, name: &ast::Name) -> Option<usize> {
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
}

fn number_value(number: &ast::Number) -> Value {
    Value::Number { value: number.value, text: number.text.clone(), span: number.span }
}
