//! Predicates of a plan, compiled to bit masks and evaluated on the latest transition.

use subsume_dsl::plan::{BitTest, Moment, Predicate};

/// The latest transition: the percept before the move, the action, the percept after it.
/// Before the first move of a trial, `before == now` and there is no action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Moment3 {
    pub before: u32,
    pub action: Option<usize>,
    pub now: u32,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Compiled {
    Const(bool),
    AnyOn {
        mask: u32,
        before: bool,
    },
    AllOn {
        mask: u32,
        before: bool,
    },
    /// The action is in this set of action bits.
    Action(u32),
    Not(Box<Compiled>),
    And(Vec<Compiled>),
    Or(Vec<Compiled>),
}

impl Compiled {
    pub(crate) fn from_plan(predicate: &Predicate) -> Compiled {
        match predicate {
            Predicate::Const(value) => Compiled::Const(*value),
            Predicate::Sensor { test, moment, bits } => {
                let mask = bits.iter().fold(0u32, |mask, bit| mask | (1 << bit));
                let before = *moment == Moment::Before;
                match test {
                    BitTest::AnyOn => Compiled::AnyOn { mask, before },
                    BitTest::AllOn => Compiled::AllOn { mask, before },
                }
            }
            Predicate::Action { actions } => {
                Compiled::Action(actions.iter().fold(0, |mask, action| mask | (1 << action)))
            }
            Predicate::Not(operand) => Compiled::Not(Box::new(Compiled::from_plan(operand))),
            Predicate::And(operands) => Compiled::And(operands.iter().map(Compiled::from_plan).collect()),
            Predicate::Or(operands) => Compiled::Or(operands.iter().map(Compiled::from_plan).collect()),
        }
    }

    pub(crate) fn holds(&self, moment: &Moment3) -> bool {
        match self {
            Compiled::Const(value) => *value,
            Compiled::AnyOn { mask, before } => (if *before { moment.before } else { moment.now }) & mask != 0,
            Compiled::AllOn { mask, before } => (if *before { moment.before } else { moment.now }) & mask == *mask,
            Compiled::Action(mask) => moment.action.is_some_and(|action| mask & (1 << action) != 0),
            Compiled::Not(operand) => !operand.holds(moment),
            Compiled::And(operands) => operands.iter().all(|operand| operand.holds(moment)),
            Compiled::Or(operands) => operands.iter().any(|operand| operand.holds(moment)),
        }
    }
}
