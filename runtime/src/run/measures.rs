//! Measures, exactly as the spec defines them: per behavior (average reward, performance
//! rating, time active, zero-value rewards, sensor states and table entries reached, entries
//! per move) and for the whole robot (distance, average move, area covered, entries per move,
//! box touches, box distance, box-pushing steps), and [MC91]'s learning curve.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Inches per foot and square inches per square foot.
const FOOT: f64 = 12.0;
const SQUARE_FOOT: f64 = 144.0;

/// Running tallies of one behavior.
#[derive(Debug, Clone)]
pub(crate) struct BehaviorTally {
    pub(crate) steps: u64,
    pub(crate) reward_sum: f64,
    pub(crate) zero_rewards: u64,
    pub(crate) rewarded_steps: u64,
    /// The rewards and rewarded moves of the second half of the run's moves (every trial
    /// together), for the averages of each half.
    late_reward_sum: f64,
    late_rewarded_steps: u64,
    /// Distinct sensor states seen while in control, as a bitset over dense keys.
    states: Vec<u64>,
    pub(crate) states_reached: u64,
}

impl BehaviorTally {
    pub fn new(dense_states: usize) -> BehaviorTally {
        BehaviorTally {
            steps: 0,
            reward_sum: 0.0,
            zero_rewards: 0,
            rewarded_steps: 0,
            late_reward_sum: 0.0,
            late_rewarded_steps: 0,
            states: vec![0; dense_states.div_ceil(64)],
            states_reached: 0,
        }
    }

    /// Marks states that count as already reached: in a transfer run, those the loaded tables
    /// hold ([M97] counts only new sensor states there).
    pub(crate) fn already_reached(&mut self, dense_keys: impl IntoIterator<Item = u32>) {
        for key in dense_keys {
            if let Some(slot) = self.states.get_mut(key as usize / 64) {
                *slot |= 1u64 << (key % 64);
            }
        }
    }

    /// One move in control; `late` when it is in the second half of the run's moves.
    pub(crate) fn record(&mut self, dense_key: Option<u32>, reward: Option<f32>, late: bool) {
        self.steps += 1;
        if let Some(reward) = reward {
            self.rewarded_steps += 1;
            self.reward_sum += f64::from(reward);
            if late {
                self.late_rewarded_steps += 1;
                self.late_reward_sum += f64::from(reward);
            }
            if reward == 0.0 {
                self.zero_rewards += 1;
            }
        }
        if let Some(key) = dense_key {
            let (word, bit) = (key as usize / 64, 1u64 << (key % 64));
            if let Some(slot) = self.states.get_mut(word) {
                if *slot & bit == 0 {
                    *slot |= bit;
                    self.states_reached += 1;
                }
            }
        }
    }

    pub(crate) fn average_reward(&self) -> Option<f64> {
        (self.rewarded_steps > 0).then(|| self.reward_sum / self.rewarded_steps as f64)
    }

    /// The average reward of the first and of the second half of the run's moves.
    fn average_reward_by_half(&self) -> [Option<f64>; 2] {
        let early_steps = self.rewarded_steps - self.late_rewarded_steps;
        let early_sum = self.reward_sum - self.late_reward_sum;
        [
            (early_steps > 0).then(|| early_sum / early_steps as f64),
            (self.late_rewarded_steps > 0).then(|| self.late_reward_sum / self.late_rewarded_steps as f64),
        ]
    }
}

/// Covered area in square inches, two ways.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CoveredArea {
    /// Each trial's covered area, added up.
    pub(crate) trials_sum_sq_in: f64,
    /// Every cell covered in any trial, once.
    pub(crate) union_sq_in: f64,
}

/// Running tallies of the whole robot.
#[derive(Debug, Clone, Default)]
pub(crate) struct RobotTally {
    pub(crate) moves: u64,
    pub(crate) distance_in: f64,
    pub(crate) box_touches: u64,
    pub(crate) box_distance_in: f64,
    pub(crate) box_pushing_steps: u64,
    pub(crate) box_pushing_steps_sensed: u64,
    pub(crate) stall_moves: u64,
    pub(crate) idle_steps: u64,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotMeasures {
    pub moves: u64,
    pub distance_ft: f64,
    pub average_move_in: f64,
    /// [M97]'s "total area covered in 10 trials": each trial's covered area, summed.
    pub area_sqft: f64,
    /// The area covered in any trial, counted once (at most the arena).
    pub area_union_sqft: f64,
    pub entries_per_move: f64,
    pub box_touches: u64,
    pub box_distance_ft: f64,
    /// Moves that displaced a box (a real displacement, never a box pinned against a wall).
    pub box_pushing_steps: u64,
    /// [MC91]'s sensor definition of pushing: a forward move with BUMP on before and after it,
    /// and not STUCK after it. It counts what the robot can perceive as pushing.
    pub box_pushing_steps_sensed: u64,
    /// Zero-value rewards over all rewarded moves, every behavior together.
    pub zero_reward_pct: Option<f64>,
    /// Random moves made because a behavior's stall limit was reached.
    pub stall_moves: u64,
    /// Steps in which no behavior wanted control (the robot moved forward).
    pub idle_steps: u64,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BehaviorMeasures {
    pub steps: u64,
    pub average_reward: Option<f64>,
    pub performance_rating: Option<f64>,
    pub active_pct: f64,
    pub zero_reward_pct: Option<f64>,
    pub states_reached: u64,
    pub entries_reached: u64,
    pub entries_per_move: Option<f64>,
    /// The average reward of the behavior's moves in the first half of the run's moves, and in
    /// the second: whether it improved over the run ([MC91] Fig. 4).
    pub average_reward_first_half: Option<f64>,
    pub average_reward_second_half: Option<f64>,
}

/// Each behavior's average reward so far, sampled every `every_steps` moves of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningCurve {
    pub every_steps: u64,
    pub behaviors: BTreeMap<String, Vec<Option<f64>>>,
}

pub(crate) fn robot_measures(
    tally: &RobotTally,
    behaviors: &[BehaviorTally],
    area: CoveredArea,
    entries_reached: u64,
) -> RobotMeasures {
    let moves = tally.moves.max(1) as f64;
    let rewarded: u64 = behaviors.iter().map(|behavior| behavior.rewarded_steps).sum();
    let zeros: u64 = behaviors.iter().map(|behavior| behavior.zero_rewards).sum();
    RobotMeasures {
        moves: tally.moves,
        distance_ft: tally.distance_in / FOOT,
        average_move_in: tally.distance_in / moves,
        area_sqft: area.trials_sum_sq_in / SQUARE_FOOT,
        area_union_sqft: area.union_sq_in / SQUARE_FOOT,
        entries_per_move: entries_reached as f64 / moves,
        box_touches: tally.box_touches,
        box_distance_ft: tally.box_distance_in / FOOT,
        box_pushing_steps: tally.box_pushing_steps,
        box_pushing_steps_sensed: tally.box_pushing_steps_sensed,
        zero_reward_pct: (rewarded > 0).then(|| 100.0 * zeros as f64 / rewarded as f64),
        stall_moves: tally.stall_moves,
        idle_steps: tally.idle_steps,
    }
}

pub(crate) fn behavior_measures(
    tally: &BehaviorTally,
    total_moves: u64,
    reward_range: Option<(f32, f32)>,
    entries_reached: u64,
) -> BehaviorMeasures {
    let average_reward = tally.average_reward();
    let [average_reward_first_half, average_reward_second_half] = tally.average_reward_by_half();
    let performance_rating = match (average_reward, reward_range) {
        (Some(average), Some((low, high))) if high > low => Some((average - f64::from(low)) / f64::from(high - low)),
        _ => None,
    };
    BehaviorMeasures {
        steps: tally.steps,
        average_reward,
        performance_rating,
        active_pct: 100.0 * tally.steps as f64 / total_moves.max(1) as f64,
        zero_reward_pct: (tally.rewarded_steps > 0)
            .then(|| 100.0 * tally.zero_rewards as f64 / tally.rewarded_steps as f64),
        states_reached: tally.states_reached,
        entries_reached,
        entries_per_move: (tally.steps > 0).then(|| entries_reached as f64 / tally.steps as f64),
        average_reward_first_half,
        average_reward_second_half,
    }
}
