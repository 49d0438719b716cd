//! Arbitration: which behavior is in control this step. Subsumption by priority with
//! applicability and history; or a finite-state machine with ordered rules, `from any` first,
//! and history counters that reset on entry and count down to `expired`.

use crate::run::predicate::{Compiled, Moment3};
use subsume_dsl::plan::{Guard, Plan, Wiring};

#[derive(Debug, Clone)]
pub enum Arbiter {
    Subsumption {
        /// Highest priority first.
        priority: Vec<usize>,
        applicable: Vec<Compiled>,
        history: Vec<u32>,
        /// Steps of history left per behavior.
        remaining: Vec<u32>,
    },
    Fsm {
        start: usize,
        /// Per state, its rules in the order they are tried (`from any` first).
        rules: Vec<Vec<(Rule, usize)>>,
        history: Vec<u32>,
        current: usize,
        counter: u32,
    },
}

#[derive(Debug, Clone)]
pub enum Rule {
    When(Compiled),
    Expired,
}

impl Arbiter {
    pub fn from_plan(plan: &Plan) -> Arbiter {
        let history: Vec<u32> = plan.behaviors.iter().map(|behavior| behavior.history).collect();
        match &plan.wiring {
            Wiring::Subsumption(network) => Arbiter::Subsumption {
                priority: network.priority(),
                applicable: plan.behaviors.iter().map(|behavior| Compiled::from_plan(&behavior.applicable)).collect(),
                remaining: vec![0; history.len()],
                history,
            },
            Wiring::Fsm(machine) => Arbiter::Fsm {
                start: machine.start,
                rules: (0..plan.behaviors.len())
                    .map(|state| {
                        machine
                            .rules_for(state)
                            .into_iter()
                            .map(|(guard, target)| {
                                let rule = match guard {
                                    Guard::Expired => Rule::Expired,
                                    Guard::When(predicate) => Rule::When(Compiled::from_plan(&predicate)),
                                };
                                (rule, target)
                            })
                            .collect()
                    })
                    .collect(),
                current: machine.start,
                counter: history.get(machine.start).copied().unwrap_or(0),
                history,
            },
        }
    }

    /// Back to the start of a trial: no history left; the FSM in its start state.
    pub fn reset(&mut self) {
        match self {
            Arbiter::Subsumption { remaining, .. } => remaining.iter_mut().for_each(|left| *left = 0),
            Arbiter::Fsm { start, current, counter, history, .. } => {
                *current = *start;
                *counter = history[*start];
            }
        }
    }

    /// The behavior in control for this step, given the latest transition; `None` when no
    /// subsumption behavior wants control. `first` is the trial's first decision, when an FSM
    /// stays in its freshly entered start state.
    pub fn choose(&mut self, moment: &Moment3, first: bool) -> Option<usize> {
        match self {
            Arbiter::Subsumption { priority, applicable, history, remaining } => {
                // Every behavior's applicability and history advance each step, in control or not.
                let mut chosen = None;
                for &behavior in priority.iter() {
                    let wants = if applicable[behavior].holds(moment) {
                        remaining[behavior] = history[behavior];
                        true
                    } else if remaining[behavior] > 0 {
                        remaining[behavior] -= 1;
                        true
                    } else {
                        false
                    };
                    if wants && chosen.is_none() {
                        chosen = Some(behavior);
                    }
                }
                chosen
            }
            Arbiter::Fsm { rules, history, current, counter, .. } => {
                if first {
                    return Some(*current);
                }
                let fired = rules[*current].iter().find_map(|(rule, target)| {
                    let fires = match rule {
                        Rule::When(predicate) => predicate.holds(moment),
                        Rule::Expired => *counter == 0,
                    };
                    fires.then_some(*target)
                });
                match fired {
                    Some(target) => {
                        *current = target;
                        *counter = history[target];
                    }
                    None => *counter = counter.saturating_sub(1),
                }
                Some(*current)
            }
        }
    }

    /// The FSM's history counter, for tests and traces.
    pub fn counter(&self) -> Option<u32> {
        match self {
            Arbiter::Fsm { counter, .. } => Some(*counter),
            Arbiter::Subsumption { .. } => None,
        }
    }
}
