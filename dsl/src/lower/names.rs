//! Names: the robot an architecture runs on, and its `let`s, lowered in dependency order.

use super::{Lowerer, BUILTIN_NAMES};
use crate::ast::{self, Expr};
use crate::diagnostic::{Code, Diagnostic};
use crate::robot::ProfileLibrary;
use crate::suggest::did_you_mean;
use petgraph::graph::{DiGraph, NodeIndex};
use std::collections::HashMap;

impl Lowerer {
    pub(super) fn resolve_robot(&mut self, architecture: &ast::Architecture, profiles: &ProfileLibrary) {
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
            Err(problems) => {
                // One hint per problem of the profile, each naming its file, line and field.
                let mut diagnostic = Diagnostic::new(
                    Code::UnknownRobot,
                    robot.span,
                    format!("the profile of robot `{}` cannot be read", robot.text),
                )
                .with_label("broken robot profile");
                for line in problems.to_string().lines() {
                    diagnostic = diagnostic.with_hint(line);
                }
                self.error(diagnostic)
            }
        }
    }

    pub(super) fn lower_lets(&mut self, lets: &[ast::Let]) {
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
                    .with_related(first, "first definition here")
                    .with_hint("rename or remove one"),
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
        // Kosaraju's algorithm walks the graph without recursion (petgraph's Tarjan recurses), so a
        // chain of 100,000 lets cannot overflow the stack.
        for component in petgraph::algo::kosaraju_scc(&graph) {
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
            let before = self.diagnostics.len();
            let predicate = self.lower_condition(&let_.value);
            // A `let` with an error of its own lowers to nothing, like one in a cycle, so that
            // the `let`s built on it do not repeat the error.
            let failed = self.condition_uses_failed_let || self.diagnostics[before..].iter().any(Diagnostic::is_error);
            if failed {
                self.failed_lets.insert(let_.name.text.clone());
            }
            if let Some(entry) = self.lets.get_mut(&let_.name.text) {
                entry.0 = Some(predicate);
            }
        }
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
