//! A behavior's reward rules, compiled: the first case whose condition holds on the latest
//! transition gives the reward. The agent rewards the behavior in control with them; outside
//! code (the Python environment) rewards any transition with a named behavior's rules.

use crate::run::predicate::{Compiled, Moment3};
use subsume_dsl::plan::BehaviorPlan;

#[derive(Debug, Clone)]
pub struct RewardRules {
    cases: Vec<(f32, Compiled)>,
}

impl RewardRules {
    pub fn of(behavior: &BehaviorPlan) -> RewardRules {
        RewardRules {
            cases: behavior.reward.iter().map(|case| (case.reward as f32, Compiled::from_plan(&case.when))).collect(),
        }
    }

    /// The reward of a transition; `None` for a behavior without reward cases.
    pub fn reward(&self, moment: &Moment3) -> Option<f32> {
        self.cases.iter().find(|(_, when)| when.holds(moment)).map(|(value, _)| *value)
    }

    /// The smallest and largest reward a case can give, for the performance rating.
    pub fn range(&self) -> Option<(f32, f32)> {
        (!self.cases.is_empty()).then(|| {
            self.cases
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(low, high), (value, _)| (low.min(*value), high.max(*value)))
        })
    }
}
