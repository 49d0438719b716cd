//! The syntax tree: what the file says, with a span on every node, before any name is resolved.

use crate::source::Span;

/// A name as written, with where it was written.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Name {
    pub text: String,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Architecture {
    pub span: Span,
    pub name: Name,
    pub robots: Vec<Name>,
    pub lets: Vec<Let>,
    pub learners: Vec<LearnerBlock>,
    pub behaviors: Vec<Behavior>,
    pub wirings: Vec<Wiring>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Let {
    pub span: Span,
    pub name: Name,
    pub value: Expr,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LearnerBlock {
    pub span: Span,
    pub settings: Vec<Setting>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Setting {
    pub name: Name,
    pub value: Value,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    Number { value: f64, text: String, span: Span },
    Word(Name),
    Call { function: Name, arguments: Vec<Argument>, span: Span },
}

impl Value {
    pub(crate) fn span(&self) -> Span {
        match self {
            Value::Number { span, .. } | Value::Call { span, .. } => *span,
            Value::Word(name) => name.span,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Argument {
    pub name: Option<Name>,
    pub value: Value,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Behavior {
    pub span: Span,
    pub name: Name,
    pub items: Vec<BehaviorItem>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum BehaviorItem {
    Applicable { span: Span, condition: Expr },
    History { span: Span, value: Number },
    StallLimit { span: Span, value: Number },
    Reward { span: Span, cases: Vec<RewardCase> },
    PolicyRandom { span: Span },
    PolicyRules { span: Span, rules: Vec<PolicyRule> },
    Learner(LearnerBlock),
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Number {
    pub value: f64,
    pub text: String,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RewardCase {
    pub span: Span,
    pub reward: Number,
    pub condition: Condition,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PolicyRule {
    pub span: Span,
    pub action: Name,
    pub condition: Condition,
}

/// `if EXPR` or `otherwise`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Condition {
    If(Expr),
    Otherwise(Span),
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Wiring {
    Subsumption { span: Span, chains: Vec<Vec<Name>> },
    Fsm { span: Span, starts: Vec<Name>, blocks: Vec<FromBlock> },
}

impl Wiring {
    pub(crate) fn span(&self) -> Span {
        match self {
            Wiring::Subsumption { span, .. } | Wiring::Fsm { span, .. } => *span,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FromBlock {
    pub span: Span,
    /// The state the rules apply in; `any` means every state.
    pub state: Name,
    pub rules: Vec<Rule>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rule {
    pub span: Span,
    pub guard: Expr,
    pub target: Name,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Reducer {
    Any,
    All,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Expr {
    /// A dotted name: `bump`, `front_near`, `prev.stuck`, `sonar.front.near`, `expired`.
    Path {
        segments: Vec<Name>,
        span: Span,
    },
    Reduce {
        reducer: Reducer,
        path: Vec<Name>,
        span: Span,
    },
    ActionIs {
        actions: Vec<Name>,
        span: Span,
    },
    Not {
        operand: Box<Expr>,
        span: Span,
    },
    And {
        operands: Vec<Expr>,
        span: Span,
    },
    Or {
        operands: Vec<Expr>,
        span: Span,
    },
}

impl Expr {
    /// The expression as the file writes it, with its `let` names, one space between words and
    /// parentheses only where precedence needs them.
    pub(crate) fn written(&self) -> String {
        let path = |segments: &[Name]| segments.iter().map(|name| name.text.as_str()).collect::<Vec<_>>().join(".");
        let grouped = |expr: &Expr| match expr {
            Expr::And { .. } | Expr::Or { .. } => format!("({})", expr.written()),
            _ => expr.written(),
        };
        match self {
            Expr::Path { segments, .. } => path(segments),
            Expr::Reduce { reducer, path: segments, .. } => {
                let word = match reducer {
                    Reducer::Any => "any",
                    Reducer::All => "all",
                };
                format!("{word}({})", path(segments))
            }
            Expr::ActionIs { actions, .. } if actions.len() == 1 => format!("action == {}", actions[0].text),
            Expr::ActionIs { actions, .. } => {
                format!(
                    "action in {{{}}}",
                    actions.iter().map(|name| name.text.as_str()).collect::<Vec<_>>().join(", ")
                )
            }
            Expr::Not { operand, .. } => format!("not {}", grouped(operand)),
            Expr::And { operands, .. } => operands
                .iter()
                .map(|operand| match operand {
                    Expr::Or { .. } => format!("({})", operand.written()),
                    _ => operand.written(),
                })
                .collect::<Vec<_>>()
                .join(" and "),
            Expr::Or { operands, .. } => operands.iter().map(Expr::written).collect::<Vec<_>>().join(" or "),
        }
    }

    pub(crate) fn span(&self) -> Span {
        match self {
            Expr::Path { span, .. }
            | Expr::Reduce { span, .. }
            | Expr::ActionIs { span, .. }
            | Expr::Not { span, .. }
            | Expr::And { span, .. }
            | Expr::Or { span, .. } => *span,
        }
    }
}
