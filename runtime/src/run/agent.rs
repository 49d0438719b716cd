//! The agent: a compiled plan's behaviors (their rewards and controllers) and its arbiter. It
//! owns both halves of a move: [`Agent::decide`] picks the behavior in control and its action,
//! [`Agent::observe`] rewards that behavior for what happened and lets it learn. The trial loop
//! never reaches into a behavior.

use crate::learn::codec::StateCodec;
use crate::learn::learner::{Learner, Transition};
use crate::run::arbitration::Arbiter;
use crate::run::predicate::{Compiled, Moment3};
use rand::Rng;
use subsume_dsl::plan::{Control, Plan};

#[derive(Debug, Clone)]
pub struct Agent {
    pub(crate) architecture: String,
    pub(crate) robot: String,
    /// The raw state bits by name, in the order table keys encode them.
    pub(crate) state_bits: Vec<String>,
    behaviors: Vec<Behavior>,
    arbiter: Arbiter,
    codec: StateCodec,
    forward: usize,
    actions: usize,
    /// Moves since the behavior in control last moved forward unobstructed, for stall limits.
    without_forward: u32,
}

#[derive(Debug, Clone)]
struct Behavior {
    name: String,
    /// Reward cases, first match wins; the last always holds.
    reward: Vec<(f32, Compiled)>,
    /// The smallest and largest reward a case can give, for the performance rating.
    reward_range: Option<(f32, f32)>,
    stall_limit: Option<u32>,
    controller: Controller,
}

#[derive(Debug, Clone)]
enum Controller {
    Learned(Box<Learner>),
    Random,
    Rules(Vec<(usize, Compiled)>),
}

/// What the agent chose for one move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Decision {
    /// The behavior in control; `None` when no behavior wanted control (the robot goes forward).
    pub(crate) active: Option<usize>,
    pub(crate) action: usize,
    /// The behavior's stall limit was reached, so this is a random move instead of its own.
    pub(crate) stalled: bool,
}

impl Agent {
    pub(crate) fn from_plan(plan: &Plan, codec: StateCodec) -> Agent {
        let actions = plan.actions.len();
        let behaviors = plan
            .behaviors
            .iter()
            .map(|behavior| {
                let reward: Vec<(f32, Compiled)> =
                    behavior.reward.iter().map(|case| (case.reward as f32, Compiled::from_plan(&case.when))).collect();
                let reward_range = (!reward.is_empty()).then(|| {
                    reward.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(low, high), (value, _)| {
                        (low.min(*value), high.max(*value))
                    })
                });
                let controller = match &behavior.control {
                    Control::Learned(settings) => {
                        Controller::Learned(Box::new(Learner::new(settings, &codec, actions)))
                    }
                    Control::RandomPolicy => Controller::Random,
                    Control::RulePolicy(rules) => Controller::Rules(
                        rules.iter().map(|rule| (rule.action, Compiled::from_plan(&rule.when))).collect(),
                    ),
                };
                Behavior {
                    name: behavior.name.clone(),
                    reward,
                    reward_range,
                    stall_limit: behavior.stall_limit,
                    controller,
                }
            })
            .collect();
        Agent {
            architecture: plan.architecture.clone(),
            robot: plan.robot.clone(),
            state_bits: plan.state_bits.clone(),
            behaviors,
            arbiter: Arbiter::from_plan(plan),
            codec,
            forward: plan.forward_action,
            actions,
            without_forward: 0,
        }
    }

    /// Starts a trial: the arbiter returns to its start, and percolation never crosses a trial
    /// boundary. Learned values carry over.
    pub(crate) fn begin_trial(&mut self) {
        self.arbiter.reset();
        self.without_forward = 0;
        for behavior in &mut self.behaviors {
            if let Controller::Learned(learner) = &mut behavior.controller {
                learner.end_trial();
            }
        }
    }

    /// Picks the behavior in control for the latest transition and its action, drawing from
    /// `rng` for exploration, random policies and stall moves (in that order).
    pub(crate) fn decide<R: Rng>(&mut self, moment: &Moment3, first_of_trial: bool, rng: &mut R) -> Decision {
        let active = self.arbiter.choose(moment, first_of_trial);
        let Some(behavior) = active else {
            return Decision { active, action: self.forward, stalled: false };
        };
        let mut action = self.act(behavior, moment, rng);
        let mut stalled = false;
        if let Some(limit) = self.behaviors[behavior].stall_limit {
            if self.without_forward >= limit {
                action = rng.random_range(0..self.actions);
                stalled = true;
                self.without_forward = 0;
            }
        }
        Decision { active, action, stalled }
    }

    /// Takes in what the move did: `next` is the transition it made, `moved_forward` whether it
    /// was an unobstructed forward move. The behavior in control gets its reward (returned, for
    /// the measures) and, if it learns, learns from it.
    pub(crate) fn observe(&mut self, decision: &Decision, next: &Moment3, moved_forward: bool) -> Option<f32> {
        if moved_forward {
            self.without_forward = 0;
        } else {
            self.without_forward += 1;
        }
        let behavior = decision.active?;
        let reward = self.behaviors[behavior].reward.iter().find(|(_, when)| when.holds(next)).map(|(value, _)| *value);
        if let (Controller::Learned(learner), Some(reward)) = (&mut self.behaviors[behavior].controller, reward) {
            let transition = Transition { state: next.before, action: decision.action, reward, next: next.now };
            learner.learn(&self.codec, transition);
        }
        reward
    }

    /// The action `behavior` picks in the latest transition's state.
    fn act<R: Rng>(&self, behavior: usize, moment: &Moment3, rng: &mut R) -> usize {
        match &self.behaviors[behavior].controller {
            Controller::Learned(learner) => {
                let explore = learner.settings.explore;
                if explore > 0.0 && rng.random::<f64>() < explore {
                    rng.random_range(0..self.actions)
                } else {
                    learner.greedy(&self.codec, moment.now, self.forward)
                }
            }
            Controller::Random => rng.random_range(0..self.actions),
            Controller::Rules(rules) => {
                rules.iter().find(|(_, when)| when.holds(moment)).map_or(self.forward, |(action, _)| *action)
            }
        }
    }

    pub(crate) fn behavior_names(&self) -> impl Iterator<Item = &str> {
        self.behaviors.iter().map(|behavior| behavior.name.as_str())
    }

    pub(crate) fn action_count(&self) -> usize {
        self.actions
    }

    pub(crate) fn behavior_count(&self) -> usize {
        self.behaviors.len()
    }

    pub(crate) fn reward_range(&self, behavior: usize) -> Option<(f32, f32)> {
        self.behaviors[behavior].reward_range
    }

    /// Table entries (or clusters) each behavior's learning changed; 0 for fixed policies.
    pub(crate) fn entries_reached(&self) -> Vec<u64> {
        self.behaviors
            .iter()
            .map(|behavior| match &behavior.controller {
                Controller::Learned(learner) => learner.entries_changed() as u64,
                _ => 0,
            })
            .collect()
    }

    /// The behaviors that learn, in plan order, with their learners: what a table file holds.
    pub(crate) fn learners(&self) -> impl Iterator<Item = (&str, &Learner)> {
        self.behaviors.iter().filter_map(|behavior| match &behavior.controller {
            Controller::Learned(learner) => Some((behavior.name.as_str(), learner.as_ref())),
            _ => None,
        })
    }

    pub(crate) fn learners_mut(&mut self) -> impl Iterator<Item = (&str, &mut Learner)> {
        self.behaviors.iter_mut().filter_map(|behavior| match &mut behavior.controller {
            Controller::Learned(learner) => Some((behavior.name.as_str(), learner.as_mut())),
            _ => None,
        })
    }
}
