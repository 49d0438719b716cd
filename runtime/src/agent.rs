//! The agent: a compiled plan's behaviors (their rewards and controllers) and its arbiter.

use crate::arbitration::Arbiter;
use crate::codec::StateCodec;
use crate::learner::Learner;
use crate::predicate::{Compiled, Moment3};
use rand::Rng;
use subsume_dsl::plan::{Control, Plan};

#[derive(Debug, Clone)]
pub struct Agent {
    pub architecture: String,
    pub behaviors: Vec<Behavior>,
    pub arbiter: Arbiter,
    pub codec: StateCodec,
    pub forward: usize,
    pub actions: usize,
}

#[derive(Debug, Clone)]
pub struct Behavior {
    pub name: String,
    /// Reward cases, first match wins; the last always holds.
    pub reward: Vec<(f32, Compiled)>,
    /// The smallest and largest reward a case can give, for the performance rating.
    pub reward_range: Option<(f32, f32)>,
    pub stall_limit: Option<u32>,
    pub controller: Controller,
}

#[derive(Debug, Clone)]
pub enum Controller {
    Learned(Box<Learner>),
    Random,
    Rules(Vec<(usize, Compiled)>),
}

impl Agent {
    pub fn from_plan(plan: &Plan, codec: StateCodec) -> Agent {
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
            behaviors,
            arbiter: Arbiter::from_plan(plan),
            codec,
            forward: plan.forward_action,
            actions,
        }
    }

    /// The action `behavior` picks in the latest transition's state, drawing from `rng` for
    /// exploration and random policies.
    pub fn act<R: Rng>(&self, behavior: usize, moment: &Moment3, rng: &mut R) -> usize {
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

    /// The reward of `behavior` for the latest transition; `None` if it has no reward list.
    pub fn reward(&self, behavior: usize, moment: &Moment3) -> Option<f32> {
        self.behaviors[behavior].reward.iter().find(|(_, when)| when.holds(moment)).map(|(value, _)| *value)
    }

    /// Names of the behaviors that learn, in plan order: the ones a table file holds.
    pub fn learned_behaviors(&self) -> impl Iterator<Item = (usize, &Learner)> {
        self.behaviors.iter().enumerate().filter_map(|(index, behavior)| match &behavior.controller {
            Controller::Learned(learner) => Some((index, learner.as_ref())),
            _ => None,
        })
    }
}
