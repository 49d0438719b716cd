//! The agent: a compiled plan's behaviors (their rewards and controllers) and its arbiter. It
//! owns both halves of a move: [`Agent::decide`] picks the behavior in control and its action,
//! [`Agent::observe`] rewards that behavior for what happened and lets it learn. The trial loop
//! never reaches into a behavior.

use crate::learn::codec::{DenseKeyMemo, StateCodec};
use crate::learn::learner::{DenseKeys, Learner, Transition};
use crate::run::arbitration::Arbiter;
use crate::run::predicate::{Compiled, Moment3};
use crate::run::reward::RewardRules;
use rand::Rng;
use subsume_dsl::plan::{Control, Percolate, Plan};

#[derive(Debug, Clone)]
pub struct Agent {
    pub(crate) architecture: String,
    pub(crate) robot: String,
    /// The raw state bits by name, in the order table keys encode them.
    pub(crate) state_bits: Vec<String>,
    behaviors: Vec<Behavior>,
    arbiter: Arbiter,
    codec: StateCodec,
    /// The latest percepts' dense keys, each computed once.
    keys: DenseKeyMemo,
    forward: usize,
    actions: usize,
    /// Moves since the behavior in control last moved forward unobstructed, for stall limits.
    without_forward: u32,
    /// The robot's latest moves, whoever made them, for `percolate = across`.
    recent: RobotMoves,
}

/// One move of the robot: the behavior in control (`None` when none was), state and action.
#[derive(Debug, Clone, Copy, Default)]
struct RobotMove {
    behavior: Option<usize>,
    state: u32,
    action: usize,
}

/// The robot's last moves in a ring (no allocation or copying per move). Kept only when some
/// behavior percolates across behaviors.
#[derive(Debug, Clone)]
struct RobotMoves {
    kept: bool,
    moves: [RobotMove; 64],
    /// Where the newest move is.
    newest: usize,
    len: usize,
}

impl RobotMoves {
    fn new(kept: bool) -> RobotMoves {
        RobotMoves { kept, moves: [RobotMove::default(); 64], newest: 0, len: 0 }
    }

    fn push(&mut self, latest: RobotMove) {
        if self.kept {
            self.newest = (self.newest + self.moves.len() - 1) % self.moves.len();
            self.moves[self.newest] = latest;
            self.len = (self.len + 1).min(self.moves.len());
        }
    }

    /// The `k`-th latest move, 0 the newest.
    fn back(&self, k: usize) -> RobotMove {
        self.moves[(self.newest + k) % self.moves.len()]
    }
}

#[derive(Debug, Clone)]
struct Behavior {
    name: String,
    /// Reward cases, first match wins; the last always holds.
    reward: RewardRules,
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
    /// Why the behavior is in control (see `Arbiter::reason`), for traces.
    pub(crate) reason: u16,
}

impl Agent {
    pub(crate) fn from_plan(plan: &Plan, codec: StateCodec) -> Agent {
        let actions = plan.actions.len();
        let behaviors = plan
            .behaviors
            .iter()
            .map(|behavior| {
                let reward = RewardRules::of(behavior);
                let reward_range = reward.range();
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
            keys: DenseKeyMemo::default(),
            forward: plan.forward_action,
            actions,
            without_forward: 0,
            recent: RobotMoves::new(plan.behaviors.iter().any(|behavior| {
                matches!(&behavior.control, Control::Learned(settings) if settings.percolate != Percolate::Own)
            })),
        }
    }

    /// Starts a trial: the arbiter returns to its start, and percolation never crosses a trial
    /// boundary. Learned values carry over.
    pub(crate) fn begin_trial(&mut self) {
        self.arbiter.reset();
        self.without_forward = 0;
        self.recent.len = 0;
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
        let reason = self.arbiter.reason();
        let Some(behavior) = active else {
            return Decision { active, action: self.forward, stalled: false, reason };
        };
        let now_key = self.keys.key(&self.codec, moment.now);
        let mut action = self.act(behavior, moment, now_key, rng);
        let mut stalled = false;
        if let Some(limit) = self.behaviors[behavior].stall_limit {
            if self.without_forward >= limit {
                action = rng.random_range(0..self.actions);
                stalled = true;
                self.without_forward = 0;
            }
        }
        Decision { active, action, stalled, reason }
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
        let latest = RobotMove { behavior: decision.active, state: next.before, action: decision.action };
        let Some(behavior) = decision.active else {
            self.recent.push(latest);
            return None;
        };
        let reward = self.behaviors[behavior].reward.reward(next);
        let mut across = None;
        if let (Controller::Learned(learner), Some(reward)) = (&mut self.behaviors[behavior].controller, reward) {
            let transition = Transition { state: next.before, action: decision.action, reward, next: next.now };
            let dense = DenseKeys {
                state: self.keys.key(&self.codec, next.before),
                next: self.keys.key(&self.codec, next.now),
            };
            if let Some(error) = learner.learn(&self.codec, transition, dense) {
                let settings = &learner.settings;
                across = Some((error, settings.beta as f32, settings.gamma as f32, settings.backup as usize));
            }
        }
        if let Some((error, beta, gamma, depth)) = across {
            self.percolate_across(error, beta, gamma, depth);
        }
        self.recent.push(latest);
        reward
    }

    /// `percolate = across` (or `reward`): the latest update's error (or reward) reaches the
    /// robot's previous `depth` moves, discounted by `gamma` per move back, in the table of
    /// whichever behavior made each.
    fn percolate_across(&mut self, error: f32, beta: f32, gamma: f32, depth: usize) {
        let mut discount = 1.0f32;
        for k in 0..self.recent.len.min(depth) {
            let earlier = self.recent.back(k);
            discount *= gamma;
            let Some(maker) = earlier.behavior else { continue };
            if let Controller::Learned(learner) = &mut self.behaviors[maker].controller {
                learner.shift(&self.codec, earlier.state, earlier.action, beta * discount * error);
            }
        }
    }

    /// The dense key of a percept (`None` for one no sensor makes), from the memo of the latest.
    pub(crate) fn dense_key(&mut self, state: u32) -> Option<u32> {
        self.keys.key(&self.codec, state)
    }

    /// The action `behavior` picks in the latest transition's state, whose dense key is `now_key`.
    fn act<R: Rng>(&self, behavior: usize, moment: &Moment3, now_key: Option<u32>, rng: &mut R) -> usize {
        match &self.behaviors[behavior].controller {
            Controller::Learned(learner) => {
                let explore = learner.settings.explore;
                if explore > 0.0 && rng.random::<f64>() < explore {
                    rng.random_range(0..self.actions)
                } else {
                    learner.greedy(&self.codec, moment.now, now_key, self.forward, rng)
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

#[cfg(test)]
mod tests {
    use super::*;
    use subsume_dsl::robot::ProfileLibrary;
    use subsume_dsl::source::SourceFile;

    fn agent(percolate: &str) -> Agent {
        let text = format!(
            "architecture two {{\n robot obelix\n learner {{ backup = 1\n percolate = {percolate} }}\n\
             behavior a {{ reward {{ 0 otherwise }} }}\n behavior b {{ applicable bump\n reward {{ -3 otherwise }} }}\n\
             subsumption {{ b > a }}\n}}\n"
        );
        let compiled = subsume_dsl::compile(&SourceFile::new("two.arch", text), &ProfileLibrary::default());
        let profile = compiled.profile.unwrap();
        Agent::from_plan(&compiled.plan.unwrap(), StateCodec::from_profile(&profile))
    }

    fn value(agent: &Agent, behavior: &str, state: u32, action: usize) -> f32 {
        let (_, learner) = agent.learners().find(|(name, _)| *name == behavior).unwrap();
        learner.values(&agent.codec, state)[action]
    }

    #[test]
    fn across_percolation_punishes_the_move_another_behavior_made_before() {
        // a moves s1 -> s2 for reward 0; then b, in s2, gets -3. With Q all zero b's error is
        // -3, and a's move one step back takes beta x gamma x error = 0.5 x 0.9 x -3 = -1.35.
        let (s1, s2, s3) = (1 << 0, 1 << 16, 1 << 2);
        for (percolate, expected) in [("across", -1.35f32), ("own", 0.0)] {
            let mut agent = agent(percolate);
            agent.begin_trial();
            let first = Decision { active: Some(0), action: 0, stalled: false, reason: 0 };
            agent.observe(&first, &Moment3 { before: s1, action: Some(0), now: s2 }, true);
            let second = Decision { active: Some(1), action: 1, stalled: false, reason: 0 };
            agent.observe(&second, &Moment3 { before: s2, action: Some(1), now: s3 }, false);
            assert!((value(&agent, "b", s2, 1) + 1.5).abs() < 1e-6, "b's own update");
            let punished = value(&agent, "a", s1, 0);
            assert!((punished - expected).abs() < 1e-6, "{percolate}: a's earlier move holds {punished}");
        }
    }
}
