//! Arbitration: which behavior is in control this step. Subsumption by priority with
//! applicability and history; or a finite-state machine with ordered rules, `from any` first,
//! and history counters that reset on entry and count down to `expired`.

use crate::run::predicate::{Compiled, Moment3};
use crate::run::trace::NO_BEHAVIOR;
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
        /// Why the latest choice was made (see [`Arbiter::reason`]).
        reason: u16,
    },
    Fsm {
        start: usize,
        /// Per state, its rules in the order they are tried (`from any` first).
        rules: Vec<Vec<(Rule, usize)>>,
        history: Vec<u32>,
        current: usize,
        counter: u32,
        /// Per state, the number of its "no rule fired" reason; its rules follow it.
        reason_offsets: Vec<u16>,
        reason: u16,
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
                reason: NO_BEHAVIOR,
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
                reason_offsets: (0..plan.behaviors.len())
                    .scan(1usize, |next, state| {
                        let offset = *next;
                        *next += 1 + machine.rules_for(state).len();
                        Some(u16::try_from(offset).unwrap_or(NO_BEHAVIOR))
                    })
                    .collect(),
                reason: 0,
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
            Arbiter::Subsumption { priority, applicable, history, remaining, reason } => {
                // Every behavior's applicability and history advance each step, in control or not.
                let mut chosen = None;
                *reason = NO_BEHAVIOR;
                for &behavior in priority.iter() {
                    let (wants, by_history) = if applicable[behavior].holds(moment) {
                        remaining[behavior] = history[behavior];
                        (true, false)
                    } else if remaining[behavior] > 0 {
                        remaining[behavior] -= 1;
                        (true, true)
                    } else {
                        (false, false)
                    };
                    if wants && chosen.is_none() {
                        chosen = Some(behavior);
                        *reason = (2 * behavior + usize::from(by_history)) as u16;
                    }
                }
                chosen
            }
            Arbiter::Fsm { rules, history, current, counter, reason_offsets, reason, .. } => {
                if first {
                    *reason = 0;
                    return Some(*current);
                }
                let fired = rules[*current].iter().enumerate().find_map(|(index, (rule, target))| {
                    let fires = match rule {
                        Rule::When(predicate) => predicate.holds(moment),
                        Rule::Expired => *counter == 0,
                    };
                    fires.then_some((index, *target))
                });
                let offset = reason_offsets[*current];
                match fired {
                    Some((index, target)) => {
                        *reason = offset.saturating_add(1 + index as u16);
                        *current = target;
                        *counter = history[target];
                    }
                    None => {
                        *reason = offset;
                        *counter = counter.saturating_sub(1);
                    }
                }
                Some(*current)
            }
        }
    }

    /// Why the latest choice was made, as an index into [`crate::run::trace::reason_texts`]:
    /// under subsumption `2 b` when behavior `b` applied and `2 b + 1` when it kept control by
    /// its history ([`NO_BEHAVIOR`] when none wanted control); under an FSM 0 for a trial's
    /// start, then per state its "no rule fired" and each of its rules in the order tried.
    pub fn reason(&self) -> u16 {
        match self {
            Arbiter::Subsumption { reason, .. } | Arbiter::Fsm { reason, .. } => *reason,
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
