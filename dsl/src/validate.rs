//! Stage 3: checks on the lowered plan as a graph: what is wired, what is reachable, what can
//! give up control. Runs only on a plan that lowered without errors.

use crate::diagnostic::{Code, Diagnostic};
use crate::lower::Provenance;
use crate::plan::*;
use petgraph::visit::{Bfs, Walker};
use std::collections::BTreeSet;

pub(crate) fn validate(plan: &Plan, provenance: &Provenance) -> Vec<Diagnostic> {
    let mut diagnostics = Vec::new();
    let wired = wired_behaviors(&plan.wiring);
    for (index, behavior) in plan.behaviors.iter().enumerate() {
        if !wired.contains(&index) {
            diagnostics.push(
                Diagnostic::new(
                    Code::UnwiredBehavior,
                    provenance.behavior_names[index],
                    format!("behavior `{}` is declared but not wired", behavior.name),
                )
                .with_label("never gets control")
                .with_hint(match plan.wiring {
                    Wiring::Subsumption(_) => {
                        format!("add `{}` to the `subsumption` chain, or remove it", behavior.name)
                    }
                    Wiring::Fsm(_) => format!("add a rule `... -> {}`, or remove it", behavior.name),
                }),
            );
        }
    }
    match &plan.wiring {
        Wiring::Subsumption(_) => {
            let has_default = wired.iter().any(|index| plan.behaviors[*index].applicable == Predicate::Const(true));
            if !has_default && !wired.is_empty() {
                diagnostics.push(
                    Diagnostic::new(Code::NoDefaultBehavior, provenance.wiring, "no behavior in this network is always applicable")
                        .with_label("some steps may have no behavior in control")
                        .with_hint("give the lowest-priority behavior `applicable always`; until then the robot moves forward when none applies"),
                );
            }
        }
        Wiring::Fsm(machine) => validate_fsm(plan, machine, provenance, &wired, &mut diagnostics),
    }
    diagnostics
}

/// Behaviors that the wiring can give control to.
fn wired_behaviors(wiring: &Wiring) -> BTreeSet<usize> {
    match wiring {
        Wiring::Subsumption(network) => network
            .graph
            .node_weights()
            .filter_map(|node| match node {
                SubsumptionNode::Behavior(index) => Some(*index),
                _ => None,
            })
            .collect(),
        Wiring::Fsm(machine) => {
            // A state takes part when it is the start, the target of a rule or has rules of its own.
            let mut wired = BTreeSet::from([machine.start]);
            for edge in machine.graph.raw_edges() {
                for node in [edge.source(), edge.target()] {
                    if let FsmNode::Behavior(index) = machine.graph[node] {
                        wired.insert(index);
                    }
                }
            }
            wired
        }
    }
}

fn validate_fsm(
    plan: &Plan,
    machine: &StateMachine,
    provenance: &Provenance,
    wired: &BTreeSet<usize>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let (Some(start), Some(any)) =
        (machine.node_of(FsmNode::Behavior(machine.start)), machine.node_of(FsmNode::AnyState))
    else {
        return;
    };
    // `from any` rules can fire in every state, so their targets are reachable from the start.
    let mut search = Bfs::new(&machine.graph, start);
    search.stack.push_back(any);
    let reachable: BTreeSet<usize> = search
        .iter(&machine.graph)
        .filter_map(|node| match machine.graph[node] {
            FsmNode::Behavior(index) => Some(index),
            FsmNode::AnyState => None,
        })
        .collect();
    let any_expires = machine.rules_for(usize::MAX).iter().any(|(guard, _)| *guard == Guard::Expired);
    for index in wired {
        let name = &plan.behaviors[*index].name;
        if !reachable.contains(index) {
            diagnostics.push(
                Diagnostic::new(
                    Code::UnreachableState,
                    provenance.behavior_names[*index],
                    format!("state `{name}` cannot be reached from `start`"),
                )
                .with_label("unreachable")
                .with_hint(format!("add a rule `... -> {name}` in a reachable state, or remove it")),
            );
        }
        let expires = any_expires || machine.rules_for(*index).iter().any(|(guard, _)| *guard == Guard::Expired);
        if !expires {
            diagnostics.push(
                Diagnostic::new(
                    Code::NoExpiredRule,
                    provenance.behavior_names[*index],
                    format!("state `{name}` can never give up control when no rule fires"),
                )
                .with_label("no `expired` rule")
                .with_hint(
                    if machine.described_rules_for(*index).iter().any(|(from, _, _)| *from == Some(*index)) {
                        // A second `from` block for the state would be E0204: add to the one there is.
                        format!("add `expired -> STATE` to the existing `from {name} {{ ... }}` block")
                    } else {
                        format!("add `from {name} {{ expired -> STATE }}`")
                    },
                ),
            );
        }
    }
}
