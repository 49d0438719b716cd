//! What a file defines and where it uses each name, read off the syntax tree: for editors
//! (document symbols, go-to-definition, find-references, hover). Names are not resolved
//! against a robot here; a use is matched to a definition of the file by its text.

use crate::ast::{self, BehaviorItem, Condition, Expr, Wiring};
use crate::source::Span;

/// What kind of thing a symbol of the outline is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymbolKind {
    Architecture,
    Robot,
    Let,
    Learner,
    Behavior,
    Reward,
    Policy,
    Subsumption,
    Fsm,
    /// A `from STATE { ... }` block of a state machine.
    FromBlock,
}

/// One thing the file defines, with the span of its name and of the whole item.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    pub kind: SymbolKind,
    pub name: String,
    pub name_span: Span,
    pub span: Span,
    pub children: Vec<Symbol>,
}

/// What a name refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Referent {
    Let,
    Behavior,
}

/// A name written where a definition of the file is meant: a `let` in an expression, a
/// behavior in wiring (FSM states are behaviors).
#[derive(Debug, Clone, PartialEq)]
pub struct NameUse {
    pub name: String,
    pub span: Span,
    pub referent: Referent,
}

/// A file's definitions (in file order, nested) and every use of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub architecture: Symbol,
    pub uses: Vec<NameUse>,
}

impl Outline {
    /// The definition a name of this kind refers to: its name's span and the whole item's.
    pub fn definition(&self, name: &str, referent: Referent) -> Option<&Symbol> {
        let kind = match referent {
            Referent::Let => SymbolKind::Let,
            Referent::Behavior => SymbolKind::Behavior,
        };
        self.architecture.children.iter().find(|symbol| symbol.kind == kind && symbol.name == name)
    }

    /// The definition or use whose name covers `offset`, as (name, what it refers to).
    pub fn name_at(&self, offset: usize) -> Option<(&str, Referent)> {
        let covers = |span: &Span| span.start <= offset && offset <= span.end;
        if let Some(found) = self.uses.iter().find(|found| covers(&found.span)) {
            return Some((&found.name, found.referent));
        }
        self.architecture.children.iter().find(|symbol| covers(&symbol.name_span)).and_then(|symbol| {
            match symbol.kind {
                SymbolKind::Let => Some((symbol.name.as_str(), Referent::Let)),
                SymbolKind::Behavior => Some((symbol.name.as_str(), Referent::Behavior)),
                _ => None,
            }
        })
    }

    /// Every use of a name of this kind, in file order.
    pub fn uses_of<'o>(&'o self, name: &'o str, referent: Referent) -> impl Iterator<Item = &'o NameUse> + 'o {
        self.uses.iter().filter(move |found| found.name == name && found.referent == referent)
    }
}

/// The outline of a file's text, or `None` when it does not parse.
pub fn outline(text: &str) -> Option<Outline> {
    let architecture = crate::parse::parse(text).ok()?;
    let lets: Vec<&str> = architecture.lets.iter().map(|binding| binding.name.text.as_str()).collect();
    let mut uses = Vec::new();
    let mut children = Vec::new();
    let tight = |span: Span| tight_span(text, span);
    for robot in &architecture.robots {
        children.push(leaf(SymbolKind::Robot, &robot.text, robot.span, robot.span));
    }
    for binding in &architecture.lets {
        expression_uses(&binding.value, &lets, &mut uses);
        children.push(leaf(SymbolKind::Let, &binding.name.text, binding.name.span, tight(binding.span)));
    }
    for learner in &architecture.learners {
        children.push(leaf(SymbolKind::Learner, "learner", keyword_span(learner.span, "learner"), learner.span));
    }
    for behavior in &architecture.behaviors {
        let mut items = Vec::new();
        for item in &behavior.items {
            match item {
                BehaviorItem::Applicable { condition, .. } => expression_uses(condition, &lets, &mut uses),
                BehaviorItem::Reward { span, cases } => {
                    for case in cases {
                        condition_uses(&case.condition, &lets, &mut uses);
                    }
                    items.push(leaf(SymbolKind::Reward, "reward", keyword_span(*span, "reward"), *span));
                }
                BehaviorItem::PolicyRules { span, rules } => {
                    for rule in rules {
                        condition_uses(&rule.condition, &lets, &mut uses);
                    }
                    items.push(leaf(SymbolKind::Policy, "policy", keyword_span(*span, "policy"), *span));
                }
                BehaviorItem::Learner(learner) => items.push(leaf(
                    SymbolKind::Learner,
                    "learner",
                    keyword_span(learner.span, "learner"),
                    learner.span,
                )),
                BehaviorItem::History { .. } | BehaviorItem::StallLimit { .. } | BehaviorItem::PolicyRandom { .. } => {}
            }
        }
        children.push(Symbol {
            kind: SymbolKind::Behavior,
            name: behavior.name.text.clone(),
            name_span: behavior.name.span,
            span: behavior.span,
            children: items,
        });
    }
    for wiring in &architecture.wirings {
        children.push(wiring_symbol(wiring, &lets, &mut uses));
    }
    children.sort_by_key(|symbol| symbol.span.start);
    uses.sort_by_key(|found| found.span.start);
    Some(Outline {
        architecture: Symbol {
            kind: SymbolKind::Architecture,
            name: architecture.name.text.clone(),
            name_span: architecture.name.span,
            span: architecture.span,
            children,
        },
        uses,
    })
}

fn leaf(kind: SymbolKind, name: &str, name_span: Span, span: Span) -> Symbol {
    Symbol { kind, name: name.to_string(), name_span, span, children: Vec::new() }
}

/// The span of an item's leading keyword, given the item's span.
fn keyword_span(span: Span, keyword: &str) -> Span {
    Span::new(span.start, (span.start + keyword.len()).min(span.end))
}

/// A span without the whitespace and comments pest's span of a rule can end with.
fn tight_span(text: &str, span: Span) -> Span {
    let mut written = text[span.start..span.end].trim_end();
    loop {
        let last_line = written.rfind('\n').map_or(0, |index| index + 1);
        match crate::source::comment_start(&written[last_line..]) {
            Some(start) => written = written[..last_line + start].trim_end(),
            None => return Span::new(span.start, span.start + written.len()),
        }
    }
}

fn wiring_symbol(wiring: &Wiring, lets: &[&str], uses: &mut Vec<NameUse>) -> Symbol {
    let behavior_use =
        |name: &ast::Name| NameUse { name: name.text.clone(), span: name.span, referent: Referent::Behavior };
    match wiring {
        Wiring::Subsumption { span, chains } => {
            uses.extend(chains.iter().flatten().map(behavior_use));
            leaf(SymbolKind::Subsumption, "subsumption", keyword_span(*span, "subsumption"), *span)
        }
        Wiring::Fsm { span, starts, blocks } => {
            uses.extend(starts.iter().map(behavior_use));
            let mut children = Vec::new();
            for block in blocks {
                if block.state.text != "any" {
                    uses.push(behavior_use(&block.state));
                }
                for rule in &block.rules {
                    expression_uses(&rule.guard, lets, uses);
                    uses.push(behavior_use(&rule.target));
                }
                children.push(Symbol {
                    kind: SymbolKind::FromBlock,
                    name: format!("from {}", block.state.text),
                    name_span: block.state.span,
                    span: block.span,
                    children: Vec::new(),
                });
            }
            Symbol {
                kind: SymbolKind::Fsm,
                name: "fsm".into(),
                name_span: keyword_span(*span, "fsm"),
                span: *span,
                children,
            }
        }
    }
}

fn condition_uses(condition: &Condition, lets: &[&str], uses: &mut Vec<NameUse>) {
    if let Condition::If(expr) = condition {
        expression_uses(expr, lets, uses);
    }
}

/// The `let` names an expression uses: a path's first segment, or its second after `prev`.
fn expression_uses(expr: &Expr, lets: &[&str], uses: &mut Vec<NameUse>) {
    match expr {
        Expr::Path { segments, .. } => {
            let named = match segments.as_slice() {
                [only] => Some(only),
                [first, second] if first.text == "prev" => Some(second),
                _ => None,
            };
            if let Some(name) = named.filter(|name| lets.contains(&name.text.as_str())) {
                uses.push(NameUse { name: name.text.clone(), span: name.span, referent: Referent::Let });
            }
        }
        Expr::Not { operand, .. } => expression_uses(operand, lets, uses),
        Expr::And { operands, .. } | Expr::Or { operands, .. } => {
            for operand in operands {
                expression_uses(operand, lets, uses);
            }
        }
        Expr::Reduce { .. } | Expr::ActionIs { .. } => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "architecture a {
    robot obelix
    let front = any(sonar.front.near)  # ahead
    behavior find { applicable front reward { +1 if prev.front 0 otherwise } }
    behavior push { applicable bump reward { +1 if forward 0 otherwise } }
    fsm { start find from find { front -> push } from any { stuck -> find } }
}
";

    #[test]
    fn definitions_and_uses_are_found_in_file_order() {
        let outline = outline(TEXT).unwrap();
        let kinds: Vec<SymbolKind> = outline.architecture.children.iter().map(|symbol| symbol.kind).collect();
        assert_eq!(
            kinds,
            [SymbolKind::Robot, SymbolKind::Let, SymbolKind::Behavior, SymbolKind::Behavior, SymbolKind::Fsm]
        );
        let let_span = outline.architecture.children[1].span;
        assert_eq!(&TEXT[let_span.start..let_span.end], "let front = any(sonar.front.near)");
        let front_uses: Vec<&str> =
            outline.uses_of("front", Referent::Let).map(|found| &TEXT[found.span.start..found.span.end]).collect();
        assert_eq!(front_uses, ["front", "front", "front"], "applicable, prev.front and the guard");
        assert_eq!(outline.uses_of("find", Referent::Behavior).count(), 3, "start, from and a target");
        let offset = TEXT.find("-> push").unwrap() + 4;
        assert_eq!(outline.name_at(offset), Some(("push", Referent::Behavior)));
        assert_eq!(
            outline.definition("push", Referent::Behavior).unwrap().name_span.start,
            TEXT.find("push {").unwrap()
        );
    }
}
