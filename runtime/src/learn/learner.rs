//! The table learner: one-step Q-learning on a table, spread to similar states (Hamming or
//! weighted Hamming), with reward percolation back over the behavior's last moves; or, with
//! `method = clustering(..)`, [MC91]'s statistical clustering in place of the table. A learner
//! sees percept bits and rewards, never geometry.

use crate::learn::clustering::{Cluster, Clustering};
use crate::learn::codec::StateCodec;
use crate::learn::table::{QTable, Row, MAX_ACTIONS};
use rand::Rng;
use serde::{Deserialize, Serialize};
use subsume_dsl::plan::{Generalize, LearnerSettings, Method, Percolate, Spread, TableStorage, Ties};

/// One move of a behavior: state, action, reward, next state (raw percept bits).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Transition {
    pub(crate) state: u32,
    pub(crate) action: usize,
    pub(crate) reward: f32,
    pub(crate) next: u32,
}

/// The dense keys of a move's state and next state (`None` for a state no sensor makes),
/// computed once per move by the agent: a learner keyed by dense state reads its keys here
/// instead of computing them again; others ignore them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct DenseKeys {
    pub(crate) state: Option<u32>,
    pub(crate) next: Option<u32>,
}

/// What a learner's keys mean, so that learned values are only ever loaded into a learner that
/// reads them the same way. Written in table files as `dense-states`, `reduced-N`, `clusters`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum TableEncoding {
    /// Keys are dense indices of the robot's reachable raw states.
    DenseStates,
    /// Keys are codes of the profile's reduced state of this many bits (weighted Hamming).
    Reduced { bits: u32 },
    /// No table: clusters per action.
    Clusters,
}

impl TableEncoding {
    /// The encoding a learner with these settings uses. [`Learner::new`] builds its model from
    /// the same function, so a plan's encoding is known without building a learner.
    pub fn for_settings(settings: &LearnerSettings, codec: &StateCodec) -> TableEncoding {
        match (&settings.method, &settings.generalize) {
            (Method::Clustering { .. }, _) => TableEncoding::Clusters,
            (Method::Q, Generalize::WeightedHamming { .. }) => {
                TableEncoding::Reduced { bits: codec.reduced_bit_count() as u32 }
            }
            (Method::Q, Generalize::None | Generalize::Hamming { .. }) => TableEncoding::DenseStates,
        }
    }

    /// How many keys a table of this encoding has (`None` for clusters).
    pub(crate) fn keys(self, codec: &StateCodec) -> Option<u64> {
        match self {
            TableEncoding::DenseStates => Some(codec.dense_states as u64),
            TableEncoding::Reduced { bits } => Some(1u64 << bits.min(63)),
            TableEncoding::Clusters => None,
        }
    }
}

impl std::fmt::Display for TableEncoding {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TableEncoding::DenseStates => write!(formatter, "dense-states"),
            TableEncoding::Reduced { bits } => write!(formatter, "reduced-{bits}"),
            TableEncoding::Clusters => write!(formatter, "clusters"),
        }
    }
}

impl From<TableEncoding> for String {
    fn from(encoding: TableEncoding) -> String {
        encoding.to_string()
    }
}

impl TryFrom<String> for TableEncoding {
    type Error = String;

    fn try_from(text: String) -> Result<TableEncoding, String> {
        match text.as_str() {
            "dense-states" => Ok(TableEncoding::DenseStates),
            "clusters" => Ok(TableEncoding::Clusters),
            other => other
                .strip_prefix("reduced-")
                .and_then(|bits| bits.parse::<u32>().ok())
                .filter(|bits| *bits <= 30)
                .map(|bits| TableEncoding::Reduced { bits })
                .ok_or_else(|| {
                    format!("unknown table encoding `{other}` (expected `dense-states`, `reduced-N` or `clusters`)")
                }),
        }
    }
}

/// A learner's values, as table files keep them: the non-zero rows of a table, or the clusters.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LearnedValues {
    Rows(Vec<(u32, Vec<f32>)>),
    Clusters(Vec<Vec<Cluster>>),
}

#[derive(Debug, Clone)]
pub(crate) struct Learner {
    pub(crate) settings: LearnerSettings,
    actions: usize,
    encoding: TableEncoding,
    model: Model,
    /// The behavior's latest moves, newest last, for percolation (`backup`).
    recent: RecentMoves,
    /// Keys updated in their own right, as a bitset: where `spread = existing` may spread to.
    updated: Vec<u64>,
}

#[derive(Debug, Clone)]
enum Model {
    /// Keys are dense raw-state keys (Hamming or no spread) or reduced codes (weighted Hamming).
    Table {
        table: QTable,
        keying: Keying,
    },
    Clusters(Clustering),
}

#[derive(Debug, Clone)]
enum Keying {
    Dense {
        radius: u32,
    },
    /// Reduced codes, and each code's neighbours within the weighted radius.
    Reduced {
        neighbours: Vec<Vec<u32>>,
    },
}

impl Learner {
    pub fn new(settings: &LearnerSettings, codec: &StateCodec, actions: usize) -> Learner {
        let encoding = TableEncoding::for_settings(settings, codec);
        let model = match (&settings.method, encoding) {
            (Method::Clustering { epsilon, delta, rho }, _) => {
                Model::Clusters(Clustering::new(codec.state_bits, actions, *epsilon as f32, *delta as f32, *rho as f32))
            }
            (Method::Q, encoding) => {
                let keying = match settings.generalize {
                    Generalize::None => Keying::Dense { radius: 0 },
                    Generalize::Hamming { radius } => Keying::Dense { radius },
                    Generalize::WeightedHamming { radius, bump, stuck, near, other } => {
                        Keying::Reduced { neighbours: codec.weighted_neighbours(radius, [bump, stuck, near, other]) }
                    }
                };
                let keys = encoding.keys(codec).unwrap_or(0) as usize;
                let table = match settings.table {
                    TableStorage::Dense => QTable::dense(keys, actions),
                    TableStorage::Sparse => QTable::sparse(actions),
                };
                Model::Table { table, keying }
            }
        };
        let keys = match &model {
            Model::Table { keying: Keying::Reduced { neighbours }, .. } => neighbours.len(),
            _ => codec.dense_states,
        };
        let updated = if settings.spread == Spread::Existing { vec![0; keys.div_ceil(64)] } else { Vec::new() };
        Learner { settings: settings.clone(), actions, encoding, model, recent: RecentMoves::default(), updated }
    }

    pub(crate) fn encoding(&self) -> TableEncoding {
        self.encoding
    }

    /// The learned values, for a table file.
    pub(crate) fn export(&self) -> LearnedValues {
        match &self.model {
            Model::Table { table, .. } => LearnedValues::Rows(table.nonzero_rows()),
            Model::Clusters(clustering) => LearnedValues::Clusters(clustering.clusters().to_vec()),
        }
    }

    /// Replaces the learned values with these (checked against this learner's encoding by the
    /// caller). Rows loaded count as updated in their own right, so `spread = existing` may
    /// reach them; clusters are replaced per action listed.
    pub(crate) fn import(&mut self, values: &LearnedValues) {
        match (&mut self.model, values) {
            (Model::Table { table, .. }, LearnedValues::Rows(rows)) => {
                table.zero();
                for (key, row) in rows {
                    for (action, value) in row.iter().enumerate() {
                        table.load(*key, action, *value);
                    }
                }
                for (key, _) in rows {
                    if let Some(word) = self.updated.get_mut(*key as usize / 64) {
                        *word |= 1 << (key % 64);
                    }
                }
            }
            (Model::Clusters(clustering), LearnedValues::Clusters(per_action)) => {
                let actions = clustering.clusters().len();
                for (action, clusters) in per_action.iter().enumerate().take(actions) {
                    clustering.set_clusters(action, clusters.clone());
                }
            }
            // A mismatch is refused when the tables are checked, before any run.
            _ => {}
        }
    }

    /// Q(state, a) for every action.
    pub(crate) fn values(&self, codec: &StateCodec, state: u32) -> Row {
        match &self.model {
            Model::Table { table, keying } => match key_of(codec, keying, state) {
                Some(key) => table.row(key),
                None => [0.0; MAX_ACTIONS],
            },
            Model::Clusters(clusters) => clusters.values(state),
        }
    }

    /// The greedy action; under `ties = forward`, `forward` when the row is all zero (never
    /// seen), as in [M97], and the first largest value otherwise; under `ties = random`, one of
    /// the largest values drawn from `rng` (which nothing else draws from here).
    /// `dense_key` is the state's dense key.
    pub(crate) fn greedy<R: Rng>(
        &self,
        codec: &StateCodec,
        state: u32,
        dense_key: Option<u32>,
        forward: usize,
        rng: &mut R,
    ) -> usize {
        match (&self.model, self.settings.ties) {
            (Model::Table { table, keying }, Ties::Forward) => key_given(codec, keying, state, dense_key)
                .and_then(|key| table.stored_row(key))
                .map_or(forward, |row| greedy_in(row, forward)),
            (Model::Clusters(clusters), Ties::Forward) => greedy_in(&clusters.values(state)[..self.actions], forward),
            (Model::Table { table, keying }, Ties::Random) => {
                let row = key_given(codec, keying, state, dense_key).and_then(|key| table.stored_row(key));
                let zeros = [0.0; MAX_ACTIONS];
                random_among_largest(row.unwrap_or(&zeros[..self.actions]), rng)
            }
            (Model::Clusters(clusters), Ties::Random) => {
                random_among_largest(&clusters.values(state)[..self.actions], rng)
            }
        }
    }

    /// Learns from one move: the one-step update with structural spread, then, with `percolate
    /// = own`, percolation of the new values back over the behavior's previous `backup` moves
    /// (each replayed as a plain one-step update, newest first, so a reward reaches `backup`
    /// moves into the past). Under `percolate = across` with a backup depth, returns the
    /// update's temporal-difference error, under `percolate = reward` the move's reward, which
    /// the agent carries to other behaviors' moves; otherwise `None`, and the error is not
    /// computed (it costs a lookup every step).
    pub(crate) fn learn(&mut self, codec: &StateCodec, transition: Transition, dense: DenseKeys) -> Option<f32> {
        let (beta, gamma) = (self.settings.beta as f32, self.settings.gamma as f32);
        // Table keys are found once per move and kept with it for the percolation replays.
        let keyed = match &self.model {
            Model::Table { keying, .. } => Keyed {
                transition,
                state_key: key_given(codec, keying, transition.state, dense.state),
                next_key: key_given(codec, keying, transition.next, dense.next),
            },
            Model::Clusters(_) => Keyed { transition, state_key: None, next_key: None },
        };
        let depth = self.settings.backup as usize;
        let error = match self.settings.percolate {
            _ if depth == 0 => None,
            Percolate::Own => None,
            Percolate::Across => Some(self.target(&keyed, gamma) - self.value(codec, &keyed)),
            Percolate::Reward => Some(transition.reward),
        };
        self.update(codec, keyed, beta, gamma, true);
        if depth > 0 && self.settings.percolate == Percolate::Own {
            for back in 0..self.recent.len {
                let earlier = self.recent.back(back);
                self.update(codec, earlier, beta, gamma, false);
            }
            self.recent.push(keyed, depth);
        }
        error
    }

    /// Q(state, action) of a keyed move, before its update.
    fn value(&self, codec: &StateCodec, keyed: &Keyed) -> f32 {
        match (&self.model, keyed.state_key) {
            (Model::Table { table, .. }, Some(key)) => table.value(key, keyed.transition.action),
            (Model::Table { .. }, None) => 0.0,
            (Model::Clusters(_), _) => self.values(codec, keyed.transition.state)[keyed.transition.action],
        }
    }

    /// Adds `amount` to Q(state, action) alone, without spread: another behavior's update
    /// percolating into this table (`percolate = across`). Clusters take it as a one-step update
    /// of rate 1 towards their estimate plus `amount`.
    pub(crate) fn shift(&mut self, codec: &StateCodec, state: u32, action: usize, amount: f32) {
        match &mut self.model {
            Model::Table { table, keying } => {
                let Some(key) = key_of(codec, keying, state) else { return };
                let current = table.value(key, action);
                table.nudge(key, action, current + amount, 1.0);
                if let Some(word) = self.updated.get_mut(key as usize / 64) {
                    *word |= 1 << (key % 64);
                }
            }
            Model::Clusters(clusters) => {
                let current = clusters.value(state, action);
                clusters.learn(state, action, current + amount, 1.0);
            }
        }
    }

    /// Forgets the recent moves, so that percolation never crosses a trial boundary.
    pub(crate) fn end_trial(&mut self) {
        self.recent.len = 0;
    }

    fn target(&self, keyed: &Keyed, gamma: f32) -> f32 {
        let best = match &self.model {
            Model::Table { table, .. } => keyed.next_key.map_or(0.0, |key| table.best_value(key)),
            Model::Clusters(clusters) => {
                clusters.values(keyed.transition.next)[..self.actions].iter().copied().fold(f32::NEG_INFINITY, f32::max)
            }
        };
        keyed.transition.reward + gamma * best
    }

    fn update(&mut self, codec: &StateCodec, keyed: Keyed, beta: f32, gamma: f32, spread: bool) {
        let target = self.target(&keyed, gamma);
        let transition = keyed.transition;
        match &mut self.model {
            Model::Table { table, keying } => {
                let Some(key) = keyed.state_key else { return };
                table.nudge(key, transition.action, target, beta);
                if let Some(word) = self.updated.get_mut(key as usize / 64) {
                    *word |= 1 << (key % 64);
                }
                if !spread {
                    return;
                }
                // With `spread = existing` the bitset is allocated, and only marked keys take the spread.
                let (updated, action) = (&self.updated, transition.action);
                match keying {
                    Keying::Dense { radius: 1 } => {
                        let mut keys = [0u32; 32];
                        let count = codec.hamming_one_keys(transition.state, key, &mut keys);
                        table.nudge_each(&keys[..count], updated, action, target, beta);
                    }
                    Keying::Reduced { neighbours } => {
                        table.nudge_each(&neighbours[key as usize], updated, action, target, beta);
                    }
                    Keying::Dense { radius } => {
                        // Wider radii are enumerated, and nudged in batches, in the same order.
                        let mut gathered = [0u32; SPREAD_BATCH];
                        let mut count = 0;
                        codec.for_each_hamming_neighbour(transition.state, *radius, &mut |_, neighbour| {
                            gathered[count] = neighbour;
                            count += 1;
                            if count == SPREAD_BATCH {
                                table.nudge_each(&gathered, updated, action, target, beta);
                                count = 0;
                            }
                        });
                        table.nudge_each(&gathered[..count], updated, action, target, beta);
                    }
                }
            }
            Model::Clusters(clusters) => clusters.learn(transition.state, transition.action, target, beta),
        }
    }

    /// Table entries (or clusters) changed by learning: the "entries reached" measure.
    pub(crate) fn entries_changed(&self) -> usize {
        match &self.model {
            Model::Table { table, .. } => table.entries_changed(),
            Model::Clusters(clusters) => clusters.created,
        }
    }
}

/// How many keys of a wider Hamming spread are gathered before they are nudged together.
const SPREAD_BATCH: usize = 32;

/// The first action of greatest value, or `forward` when every value is zero (a row never
/// seen).
/// One of the largest values of `row`, uniformly.
fn random_among_largest<R: Rng>(row: &[f32], rng: &mut R) -> usize {
    let largest = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let tied = row.iter().filter(|value| **value == largest).count();
    let pick = if tied > 1 { rng.random_range(0..tied) } else { 0 };
    row.iter().enumerate().filter(|(_, value)| **value == largest).nth(pick).map_or(0, |(action, _)| action)
}

fn greedy_in(row: &[f32], forward: usize) -> usize {
    if row.iter().all(|value| *value == 0.0) {
        return forward;
    }
    let mut best = 0;
    for action in 1..row.len() {
        if row[action] > row[best] {
            best = action;
        }
    }
    best
}

fn key_of(codec: &StateCodec, keying: &Keying, state: u32) -> Option<u32> {
    match keying {
        Keying::Dense { .. } => codec.dense_key(state),
        Keying::Reduced { .. } => Some(codec.reduced_code(state)),
    }
}

/// A state's table key, given its dense key.
#[inline]
fn key_given(codec: &StateCodec, keying: &Keying, state: u32, dense_key: Option<u32>) -> Option<u32> {
    match keying {
        Keying::Dense { .. } => dense_key,
        Keying::Reduced { .. } => Some(codec.reduced_code(state)),
    }
}

/// A move with its table keys (`None` for an unreachable state, or under clustering).
#[derive(Debug, Clone, Copy, Default)]
struct Keyed {
    transition: Transition,
    state_key: Option<u32>,
    next_key: Option<u32>,
}

/// The last few moves of one behavior, in a fixed ring (no allocation or shifting per move).
#[derive(Debug, Clone)]
struct RecentMoves {
    moves: [Keyed; RECENT_MOVES],
    /// Where the newest move is.
    newest: usize,
    len: usize,
}

/// The most moves a behavior's percolation reaches back (a plan's `backup` is at most this).
const RECENT_MOVES: usize = 64;

impl Default for RecentMoves {
    fn default() -> RecentMoves {
        RecentMoves { moves: [Keyed::default(); RECENT_MOVES], newest: 0, len: 0 }
    }
}

impl RecentMoves {
    /// Keeps `transition` as the newest move, and the `depth - 1` before it.
    fn push(&mut self, transition: Keyed, depth: usize) {
        self.newest = (self.newest + 1) % RECENT_MOVES;
        self.moves[self.newest] = transition;
        self.len = (self.len + 1).min(depth.min(RECENT_MOVES));
    }

    /// The move `back` moves before the newest (0 the newest itself).
    fn back(&self, back: usize) -> Keyed {
        self.moves[(self.newest + RECENT_MOVES - back) % RECENT_MOVES]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use subsume_dsl::robot::ProfileLibrary;

    fn codec() -> StateCodec {
        StateCodec::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap())
    }

    /// One move learned, its dense keys computed here as the agent computes them.
    fn learn(learner: &mut Learner, codec: &StateCodec, transition: Transition) -> Option<f32> {
        let dense = DenseKeys { state: codec.dense_key(transition.state), next: codec.dense_key(transition.next) };
        learner.learn(codec, transition, dense)
    }

    fn settings(generalize: Generalize, backup: u32) -> LearnerSettings {
        // Spread to every neighbour, so that each neighbour's update can be checked by hand.
        LearnerSettings { beta: 0.5, gamma: 0.9, generalize, backup, spread: Spread::All, ..LearnerSettings::default() }
    }

    #[test]
    fn one_update_by_hand() {
        let codec = codec();
        let mut learner = Learner::new(&settings(Generalize::None, 0), &codec, 5);
        // Q(s, forward) = 0 + 0.5 * (3 + 0.9 * 0 - 0) = 1.5; then with Q(t, left22) = 1.5 known,
        // Q(t', forward) from a move into t: 0.5 * (-1 + 0.9 * 1.5) = 0.175.
        let (s, t) = (1 << 6, 1 << 16);
        learn(&mut learner, &codec, Transition { state: s, action: 0, reward: 3.0, next: t });
        assert_eq!(learner.values(&codec, s)[0], 1.5);
        learn(&mut learner, &codec, Transition { state: t, action: 1, reward: 3.0, next: 0 });
        assert_eq!(learner.values(&codec, t)[1], 1.5);
        learn(&mut learner, &codec, Transition { state: 0, action: 0, reward: -1.0, next: t });
        assert!((learner.values(&codec, 0)[0] - 0.175).abs() < 1e-6);
        assert_eq!(learner.entries_changed(), 3);
        let rng = &mut rand_pcg::Pcg64Mcg::new(1);
        assert_eq!(learner.greedy(&codec, s, codec.dense_key(s), 0, rng), 0);
        assert_eq!(learner.greedy(&codec, 1 << 4, codec.dense_key(1 << 4), 0, rng), 0, "an unseen state picks forward");
        assert_eq!(learner.greedy(&codec, t, codec.dense_key(t), 0, rng), 1);
    }

    #[test]
    fn ties_go_forward_or_are_drawn_among_the_largest_values() {
        let codec = codec();
        let (seen, unseen) = (1 << 6, 1 << 4);
        let picks = |ties: Ties| {
            let mut learner = Learner::new(&LearnerSettings { ties, ..settings(Generalize::None, 0) }, &codec, 5);
            // Actions 1 and 3 of `seen` tie at 0.5; the others stay 0.
            learn(&mut learner, &codec, Transition { state: seen, action: 1, reward: 1.0, next: 0 });
            learn(&mut learner, &codec, Transition { state: seen, action: 3, reward: 1.0, next: 0 });
            assert_eq!(learner.values(&codec, seen)[1], learner.values(&codec, seen)[3]);
            let rng = &mut rand_pcg::Pcg64Mcg::new(7);
            let mut counts = [[0u32; 5]; 2];
            for _ in 0..2000 {
                counts[0][learner.greedy(&codec, seen, codec.dense_key(seen), 0, rng)] += 1;
                counts[1][learner.greedy(&codec, unseen, codec.dense_key(unseen), 0, rng)] += 1;
            }
            counts
        };
        // `forward`: the first of the tied values, and forward on a row never seen.
        assert_eq!(picks(Ties::Forward), [[0, 2000, 0, 0, 0], [2000, 0, 0, 0, 0]]);
        // `random`: only the tied actions, about half each; every action on a row never seen.
        let [seen_counts, unseen_counts] = picks(Ties::Random);
        assert_eq!(seen_counts[0] + seen_counts[2] + seen_counts[4], 0, "{seen_counts:?}");
        assert!(seen_counts[1].abs_diff(1000) < 100 && seen_counts[3].abs_diff(1000) < 100, "{seen_counts:?}");
        assert!(unseen_counts.iter().all(|count| count.abs_diff(400) < 80), "{unseen_counts:?}");
    }

    #[test]
    fn percolating_the_reward_hands_on_the_reward_and_the_error_form_its_error() {
        let codec = codec();
        let (s, t) = (1 << 6, 1 << 16);
        let with = |percolate: Percolate| {
            let mut learner = Learner::new(&LearnerSettings { percolate, ..settings(Generalize::None, 5) }, &codec, 5);
            // A first update makes Q(s, 0) = 1.5, so that the second's error (-3 + 0 - 1.5) and
            // its reward (-3) differ.
            learn(&mut learner, &codec, Transition { state: s, action: 0, reward: 3.0, next: t });
            learn(&mut learner, &codec, Transition { state: s, action: 0, reward: -3.0, next: t })
        };
        assert_eq!(with(Percolate::Own), None);
        assert_eq!(with(Percolate::Across), Some(-3.0 - 1.5));
        assert_eq!(with(Percolate::Reward), Some(-3.0));
    }

    #[test]
    fn hamming_spread_updates_every_reachable_neighbour_with_the_same_target() {
        let codec = codec();
        let mut learner = Learner::new(&settings(Generalize::Hamming { radius: 1 }, 0), &codec, 5);
        let s = (1 << 6) | (1 << 16);
        learn(&mut learner, &codec, Transition { state: s, action: 2, reward: 1.0, next: 0 });
        // The state itself and its 17 reachable one-bit neighbours (see the codec's test).
        assert_eq!(learner.entries_changed(), 18);
        assert_eq!(learner.values(&codec, 1 << 16)[2], 0.5);
        assert_eq!(learner.values(&codec, s | (1 << 17))[2], 0.5);
        assert_eq!(learner.values(&codec, 1 << 6)[2], 0.5, "BUMP off is one bit away");
        assert_eq!(learner.values(&codec, 0)[2], 0.0, "two bits away");
    }

    #[test]
    fn spread_existing_reaches_only_states_updated_in_their_own_right() {
        let codec = codec();
        let mut existing = settings(Generalize::Hamming { radius: 1 }, 0);
        existing.spread = Spread::Existing;
        let mut learner = Learner::new(&existing, &codec, 5);
        let (s, neighbour) = (1 << 6, 0);
        learn(&mut learner, &codec, Transition { state: s, action: 0, reward: 2.0, next: 1 << 2 });
        assert_eq!(learner.entries_changed(), 1, "no neighbour exists yet");
        learn(&mut learner, &codec, Transition { state: neighbour, action: 1, reward: 2.0, next: neighbour });
        learn(&mut learner, &codec, Transition { state: s, action: 0, reward: 2.0, next: neighbour });
        // Now the neighbour exists (updated for action 1), so the spread reaches its action 0.
        assert!(learner.values(&codec, neighbour)[0] > 0.0);
        assert!(learner.values(&codec, 1 << 4)[0] == 0.0, "a neighbour never updated stays untouched");
    }

    #[test]
    fn weighted_hamming_spreads_over_reduced_codes() {
        let codec = codec();
        let weighted = Generalize::WeightedHamming { radius: 2, bump: 5, stuck: 5, near: 2, other: 1 };
        let mut learner = Learner::new(&settings(weighted, 0), &codec, 5);
        learn(&mut learner, &codec, Transition { state: 0, action: 0, reward: 2.0, next: 0 });
        // Code 0 and its 10 neighbours (4 near flips, 3 single and 3 double far flips).
        assert_eq!(learner.entries_changed(), 11);
        // Unit 3 near and unit 4 near both map to the front-centre near bit: the same key.
        assert_eq!(learner.values(&codec, 1 << 6)[0], 1.0);
        assert_eq!(learner.values(&codec, 1 << 8)[0], 1.0);
        assert_eq!(learner.values(&codec, 1 << 16)[0], 0.0, "BUMP is never generalised across");
    }

    #[test]
    fn one_backup_by_hand() {
        let codec = codec();
        let mut learner = Learner::new(&settings(Generalize::None, 5), &codec, 5);
        let (a, b, c) = (1 << 0, 1 << 2, 1 << 4);
        // Move a -> b with reward 0, then b -> c with reward 2.
        learn(&mut learner, &codec, Transition { state: a, action: 0, reward: 0.0, next: b });
        assert_eq!(learner.values(&codec, a)[0], 0.0);
        learn(&mut learner, &codec, Transition { state: b, action: 0, reward: 2.0, next: c });
        // Q(b) = 0.5 * 2 = 1; percolation replays a -> b: Q(a) = 0.5 * (0 + 0.9 * 1) = 0.45.
        assert_eq!(learner.values(&codec, b)[0], 1.0);
        assert!((learner.values(&codec, a)[0] - 0.45).abs() < 1e-6);
        // Without backup the reward stays one step deep.
        let mut plain = Learner::new(&settings(Generalize::None, 0), &codec, 5);
        learn(&mut plain, &codec, Transition { state: a, action: 0, reward: 0.0, next: b });
        learn(&mut plain, &codec, Transition { state: b, action: 0, reward: 2.0, next: c });
        assert_eq!(plain.values(&codec, a)[0], 0.0);
    }

    #[test]
    fn dense_and_sparse_tables_learn_the_same_values() {
        let codec = codec();
        let mut dense = Learner::new(&settings(Generalize::Hamming { radius: 1 }, 3), &codec, 5);
        let mut sparse_settings = settings(Generalize::Hamming { radius: 1 }, 3);
        sparse_settings.table = TableStorage::Sparse;
        let mut sparse = Learner::new(&sparse_settings, &codec, 5);
        let mut state = 0u32;
        for index in 0..500u32 {
            let next = [0, 1 << 0, 1 << 3, (1 << 6) | (1 << 16), 1 << 17, 1 << 9][(index as usize * 7) % 6];
            let transition = Transition { state, action: (index % 5) as usize, reward: (index % 3) as f32 - 1.0, next };
            learn(&mut dense, &codec, transition);
            learn(&mut sparse, &codec, transition);
            state = next;
        }
        let (Model::Table { table: a, .. }, Model::Table { table: b, .. }) = (&dense.model, &sparse.model) else {
            panic!("tables expected")
        };
        assert_eq!(a.nonzero_rows(), b.nonzero_rows());
        assert_eq!(a.entries_changed(), b.entries_changed());
    }
}
