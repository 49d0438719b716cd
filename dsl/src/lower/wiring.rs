//! Wiring: the subsumption network (suppressor nodes and the motor) or the state machine (one
//! node per behavior, an `any` node, one edge per rule in rule order), as petgraph graphs.

use super::Lowerer;
use crate::ast::{self, Expr};
use crate::diagnostic::{Code, Diagnostic};
use crate::plan::*;
use crate::source::Span;
use crate::suggest::did_you_mean;
use petgraph::graph::{DiGraph, NodeIndex};

impl Lowerer {
    pub(super) fn lower_wiring(&mut self, architecture: &ast::Architecture, names: &[&str]) -> Wiring {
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
        let mut seen_blocks: Vec<(&str, Span)> = Vec::new();
        let mut tried_before: Vec<(&str, Guard, Span)> = Vec::new();
        for block in blocks {
            if let Some((_, first)) = seen_blocks.iter().find(|(name, _)| *name == block.state.text) {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateItem,
                        block.state.span,
                        format!("state `{}` has two `from` blocks", block.state.text),
                    )
                    .with_label("second block")
                    .with_related(*first, "first block here")
                    .with_hint(format!(
                        "move these rules into the first `from {}` block, in the order they should be tried",
                        block.state.text
                    )),
                );
                continue;
            }
            seen_blocks.push((&block.state.text, block.state.span));
            let source = if block.state.text == "any" {
                Some(any)
            } else {
                self.behavior_reference(&block.state, names, Code::UnknownState, "state").map(|index| states[index])
            };
            let any_block = block.state.text == "any";
            for rule in &block.rules {
                let guard = match &rule.guard {
                    Expr::Path { segments, .. } if segments.len() == 1 && segments[0].text == "expired" => {
                        Guard::Expired
                    }
                    guard => Guard::When(self.lower_condition(guard)),
                };
                // A rule whose guard an earlier rule tried in the same state already has can
                // never fire: within one block, or after a `from any` rule (tried first).
                let earlier = tried_before.iter().find(|(state, earlier_guard, _)| {
                    *earlier_guard == guard && (*state == block.state.text || (*state == "any" && !any_block))
                });
                if let Some((state, _, first)) = earlier {
                    let owner = if *state == "any" { "`from any`" } else { "this block" };
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::ShadowedRule,
                            rule.span,
                            format!("this rule never fires: an earlier rule of {owner} has the same condition"),
                        )
                        .with_label("shadowed")
                        .with_related(*first, "tried first, with the same condition")
                        .with_hint("remove it, or change one of the two conditions"),
                    );
                }
                tried_before.push((block.state.text.as_str(), guard.clone(), rule.span));
                let target = self.behavior_reference(&rule.target, names, Code::UnknownState, "target state");
                if let (Some(source), Some(target)) = (source, target) {
                    graph.add_edge(source, states[target], Transition { order, guard, written: rule.guard.written() });
                }
                order += 1;
            }
        }
        Wiring::Fsm(StateMachine { start: start.unwrap_or(0), graph })
    }
}
