//! Expressions: percept tests, `let` references, `prev.`, actions, and their combinations,
//! lowered to predicates over named state bits.

use super::{Context, Lowerer};
use crate::ast::{self, Expr};
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::*;
use crate::source::Span;
use crate::suggest::did_you_mean;

impl Lowerer {
    pub(super) fn lower_expr(&mut self, expr: &Expr, context: Context) -> Predicate {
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
                if actions.is_empty() {
                    self.error(
                        Diagnostic::new(
                            Code::EmptyActionSet,
                            *span,
                            "`action in { }` names no action, so it never holds",
                        )
                        .with_label("always false")
                        .with_hint("name the actions it should match, such as `action in { left22, right22 }`"),
                    );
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
                if self.failed_lets.contains(name) {
                    self.condition_uses_failed_let = true;
                }
                // Count what inlining costs before copying it, so that a doubling chain of lets
                // stops at the bound instead of building its whole expansion.
                let (size, depth) = self.lets[name].0.as_ref().map_or((1, 1), super::predicate_shape);
                self.condition_size += size;
                if self.condition_too_large
                    || self.condition_size > super::MAX_CONDITION_SIZE
                    || depth > super::MAX_CONDITION_DEPTH
                {
                    self.condition_too_large = true;
                    return Predicate::Const(false);
                }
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
