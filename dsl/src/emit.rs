//! Renderings of a plan: the stable text form that snapshots use, and Graphviz of the wiring.

use crate::plan::*;
use petgraph::visit::EdgeRef;
use std::fmt::Write;

/// The plan as stable, human-readable text: one line per fact, in plan order.
pub fn plan_text(plan: &Plan) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "architecture {} (plan format {})", plan.architecture, plan.format_version);
    let _ = writeln!(
        out,
        "robot {}: actions [{}], forward = {}",
        plan.robot,
        plan.actions.join(", "),
        action_name(plan, plan.forward_action)
    );
    let _ = writeln!(out, "state bits: {}", plan.state_bits.join(" "));
    for (index, behavior) in plan.behaviors.iter().enumerate() {
        let _ = writeln!(out, "\nbehavior {index} {}", behavior.name);
        let _ = writeln!(out, "  applicable: {}", predicate_text(plan, &behavior.applicable));
        let _ = writeln!(out, "  history: {}", behavior.history);
        let _ = writeln!(
            out,
            "  stall_limit: {}",
            behavior.stall_limit.map_or("none".to_string(), |limit| limit.to_string())
        );
        match &behavior.control {
            Control::Learned(learner) => {
                let _ = writeln!(
                    out,
                    "  learner: method {}, beta {}, gamma {}, explore {}, generalize {}, backup {}, table {}, spread {}, percolate {}, ties {}",
                    method_text(&learner.method),
                    learner.beta,
                    learner.gamma,
                    learner.explore,
                    generalize_text(&learner.generalize),
                    learner.backup,
                    match learner.table {
                        TableStorage::Dense => "dense",
                        TableStorage::Sparse => "sparse",
                    },
                    match learner.spread {
                        Spread::All => "all",
                        Spread::Existing => "existing",
                    },
                    match learner.percolate {
                        Percolate::Own => "own",
                        Percolate::Across => "across",
                        Percolate::Reward => "reward",
                    },
                    match learner.ties {
                        Ties::Forward => "forward",
                        Ties::Random => "random",
                    }
                );
            }
            Control::RandomPolicy => {
                let _ = writeln!(out, "  policy: random");
            }
            Control::RulePolicy(rules) => {
                let _ = writeln!(out, "  policy:");
                for rule in rules {
                    let _ =
                        writeln!(out, "    {} {}", action_name(plan, rule.action), condition_text(plan, &rule.when));
                }
            }
        }
        let _ = writeln!(out, "  reward:");
        for case in &behavior.reward {
            let _ = writeln!(out, "    {:+} {}", case.reward, condition_text(plan, &case.when));
        }
    }
    let _ = writeln!(out);
    match &plan.wiring {
        Wiring::Subsumption(network) => {
            let priority: Vec<&str> = network.priority().iter().map(|index| behavior_name(plan, *index)).collect();
            let _ = writeln!(out, "subsumption, highest priority first: {}", priority.join(" > "));
            let _ = writeln!(out, "  nodes:");
            for node in network.graph.node_indices() {
                let _ = writeln!(out, "    n{}: {}", node.index(), subsumption_node_text(plan, network.graph[node]));
            }
            let _ = writeln!(out, "  edges:");
            for edge in network.graph.edge_references() {
                let _ =
                    writeln!(out, "    n{} -> n{} ({:?})", edge.source().index(), edge.target().index(), edge.weight());
            }
        }
        Wiring::Fsm(machine) => {
            let _ = writeln!(out, "fsm, start {}", behavior_name(plan, machine.start));
            let mut edges: Vec<_> = machine.graph.edge_references().collect();
            edges.sort_by_key(|edge| edge.weight().order);
            for edge in edges {
                let _ = writeln!(
                    out,
                    "  rule {}: from {} when {} -> {}",
                    edge.weight().order,
                    fsm_node_text(plan, machine.graph[edge.source()]),
                    guard_text(plan, &edge.weight().guard),
                    fsm_node_text(plan, machine.graph[edge.target()])
                );
            }
        }
    }
    out
}

/// Graphviz of the wiring: behaviors as boxes, suppressors as circles marked `S`, the motor
/// output as a double circle; FSM edges carry their guards.
pub fn dot(plan: &Plan) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph {} {{", quote(&plan.architecture));
    let _ = writeln!(out, "  rankdir=LR;");
    match &plan.wiring {
        Wiring::Subsumption(network) => {
            for node in network.graph.node_indices() {
                let attributes = match network.graph[node] {
                    SubsumptionNode::Behavior(index) => {
                        format!("label={}, shape=box", quote(behavior_name(plan, index)))
                    }
                    SubsumptionNode::Suppressor => "label=\"S\", shape=circle".to_string(),
                    SubsumptionNode::Motor => "label=\"motor\", shape=doublecircle".to_string(),
                };
                let _ = writeln!(out, "  n{} [{attributes}];", node.index());
            }
            for edge in network.graph.edge_references() {
                let label = match edge.weight() {
                    SuppressorInput::Top => " [label=\"suppresses\"]",
                    SuppressorInput::Side => " [style=dashed]",
                    SuppressorInput::Output => "",
                };
                let _ = writeln!(out, "  n{} -> n{}{label};", edge.source().index(), edge.target().index());
            }
        }
        Wiring::Fsm(machine) => {
            for node in machine.graph.node_indices() {
                let attributes = match machine.graph[node] {
                    FsmNode::Behavior(index) if index == machine.start => {
                        format!("label={}, shape=box, peripheries=2", quote(behavior_name(plan, index)))
                    }
                    FsmNode::Behavior(index) => format!("label={}, shape=box", quote(behavior_name(plan, index))),
                    FsmNode::AnyState => "label=\"any\", shape=plaintext".to_string(),
                };
                let _ = writeln!(out, "  n{} [{attributes}];", node.index());
            }
            let mut edges: Vec<_> = machine.graph.edge_references().collect();
            edges.sort_by_key(|edge| edge.weight().order);
            for edge in edges {
                // Labelled as written, with its `let` names; the expansion is the tooltip.
                let transition = edge.weight();
                let expansion = guard_text(plan, &transition.guard);
                let written = match &transition.guard {
                    Guard::When(_) if !transition.written.is_empty() => transition.written.clone(),
                    _ => expansion.clone(),
                };
                let label = format!("{}: {written}", transition.order);
                let _ = writeln!(
                    out,
                    "  n{} -> n{} [label={}, tooltip={}];",
                    edge.source().index(),
                    edge.target().index(),
                    quote(&label),
                    quote(&expansion)
                );
            }
        }
    }
    out.push_str("}\n");
    out
}

fn quote(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

fn behavior_name(plan: &Plan, index: usize) -> &str {
    plan.behaviors.get(index).map_or("?", |behavior| behavior.name.as_str())
}

fn action_name(plan: &Plan, index: usize) -> &str {
    plan.actions.get(index).map_or("?", String::as_str)
}

fn subsumption_node_text(plan: &Plan, node: SubsumptionNode) -> String {
    match node {
        SubsumptionNode::Behavior(index) => format!("behavior {}", behavior_name(plan, index)),
        SubsumptionNode::Suppressor => "suppressor".into(),
        SubsumptionNode::Motor => "motor".into(),
    }
}

fn fsm_node_text(plan: &Plan, node: FsmNode) -> String {
    match node {
        FsmNode::AnyState => "any".into(),
        FsmNode::Behavior(index) => behavior_name(plan, index).to_string(),
    }
}

fn guard_text(plan: &Plan, guard: &Guard) -> String {
    match guard {
        Guard::Expired => "expired".into(),
        Guard::When(predicate) => predicate_text(plan, predicate),
    }
}

fn method_text(method: &Method) -> String {
    match method {
        Method::Q => "q".into(),
        Method::Clustering { epsilon, delta, rho } => {
            format!("clustering(epsilon = {epsilon}, delta = {delta}, rho = {rho})")
        }
    }
}

fn generalize_text(generalize: &Generalize) -> String {
    match generalize {
        Generalize::None => "none".into(),
        Generalize::Hamming { radius } => format!("hamming({radius})"),
        Generalize::WeightedHamming { radius, bump, stuck, near, other } => {
            format!(
                "weighted_hamming(radius = {radius}, bump = {bump}, stuck = {stuck}, near = {near}, other = {other})"
            )
        }
    }
}

/// A predicate in the language's own notation, with bits named by the robot profile.
/// A condition as the language writes it (with every `let` inlined).
pub fn predicate_text(plan: &Plan, predicate: &Predicate) -> String {
    match predicate {
        Predicate::Const(true) => "always".into(),
        Predicate::Const(false) => "never".into(),
        Predicate::Sensor { test, moment, bits } => {
            let names: Vec<&str> =
                bits.iter().map(|bit| plan.state_bits.get(*bit).map_or("?", String::as_str)).collect();
            let prefix = match moment {
                Moment::Now => "",
                Moment::Before => "prev.",
            };
            match (names.as_slice(), test) {
                ([one], _) => format!("{prefix}{one}"),
                (_, BitTest::AnyOn) => format!("{prefix}any[{}]", names.join(" ")),
                (_, BitTest::AllOn) => format!("{prefix}all[{}]", names.join(" ")),
            }
        }
        Predicate::Action { actions } => {
            let names: Vec<&str> = actions.iter().map(|action| action_name(plan, *action)).collect();
            match names.as_slice() {
                [one] => format!("action == {one}"),
                _ => format!("action in {{{}}}", names.join(", ")),
            }
        }
        Predicate::Not(operand) => format!("not {}", wrapped(plan, operand)),
        Predicate::And(operands) => {
            operands.iter().map(|operand| wrapped(plan, operand)).collect::<Vec<_>>().join(" and ")
        }
        Predicate::Or(operands) => {
            operands.iter().map(|operand| wrapped(plan, operand)).collect::<Vec<_>>().join(" or ")
        }
    }
}

fn wrapped(plan: &Plan, predicate: &Predicate) -> String {
    match predicate {
        Predicate::And(_) | Predicate::Or(_) => format!("({})", predicate_text(plan, predicate)),
        _ => predicate_text(plan, predicate),
    }
}

/// A case's condition as written: `if ...`, or `otherwise` for the one that always holds.
fn condition_text(plan: &Plan, predicate: &Predicate) -> String {
    match predicate {
        Predicate::Const(true) => "otherwise".into(),
        other => format!("if {}", predicate_text(plan, other)),
    }
}
