//! [MC91]'s statistical clustering: a learner that generalises by grouping states whose bit
//! statistics and values are alike, instead of by a fixed neighbourhood.

use crate::learn::table::{Row, MAX_ACTIONS};
use std::cell::Cell;

/// [MC91]'s statistical clustering: per action, clusters of states, each a vector of bit
/// probabilities with a Q value. Probabilities stay within `[FLOOR, 1 - FLOOR]` so that no
/// cluster gives any state probability zero.
#[derive(Debug, Clone)]
pub(crate) struct Clustering {
    bits: usize,
    epsilon: f32,
    delta: f32,
    rho: f32,
    /// Per action its clusters; changed only through methods, which keep `latest` true.
    clusters: Vec<Vec<Cluster>>,
    /// Clusters ever made, merged or not.
    pub(crate) created: usize,
    /// The latest row of values computed: its state, the row, and which actions' values are
    /// still those of their clusters. A step computes the row of the state it moved to (for the
    /// update's target) and, after learning changed one action's clusters, the same state's
    /// row again (to choose the next action): only the changed action is computed again. The
    /// same arithmetic in the same order, so the values are identical.
    latest: Cell<Option<(u32, Row, u8)>>,
    /// Scratch space for one update's memberships, kept so that an update allocates nothing.
    memberships: Vec<f32>,
    /// Per action, its clusters' factors side by side (derived; see `MembershipLanes`).
    lanes: Vec<MembershipLanes>,
}

impl PartialEq for Clustering {
    /// The learned state only; the cache of the latest row is not part of it.
    fn eq(&self, other: &Clustering) -> bool {
        (self.bits, self.epsilon, self.delta, self.rho, &self.clusters, self.created)
            == (other.bits, other.epsilon, other.delta, other.rho, &other.clusters, other.created)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cluster {
    pub(crate) probabilities: Vec<f32>,
    pub(crate) value: f32,
    pub(crate) count: f32,
}

impl Cluster {
    pub(crate) fn new(probabilities: Vec<f32>, value: f32, count: f32) -> Cluster {
        Cluster { probabilities, value, count }
    }
}

/// How many clusters' memberships are multiplied side by side: eight `f32`s, two SSE vectors
/// (one AVX vector where the target has it).
const LANES: usize = 8;

/// How many leading bits a membership looks up instead of multiplying (256 entries a cluster).
const PREFIX_BITS: usize = 8;

/// One action's clusters as its memberships are computed: in blocks of [`LANES`] clusters, the
/// `k`-th cluster in lane `k % LANES` of block `k / LANES`, so that a state's memberships of a
/// whole block are made by one pass over the bits with the clusters side by side, with no
/// branch on the state's bits and loops whose lengths do not change from call to call (a loop
/// over the clusters per bit, as before, mispredicted its end at every bit). Each lane's
/// product is the definition's, in bit order from 1.0, as
/// [`Clustering::membership_by_definition`], so every membership is identical. A block's
/// rows lie together, so that a membership reads one block's memory at a time.
///
/// Each table has a fixed number of rows per block, each row a value per lane. Derived from
/// the clusters' probabilities and kept in step with every change of them. A lane past the
/// last cluster holds whatever it held (zeros, or a cluster since removed): its product is
/// made with the others' and never given to anyone.
#[derive(Debug, Clone, Default)]
struct MembershipLanes {
    /// How many bits the prefix covers (`min(bits, PREFIX_BITS)`), and how many follow it.
    prefix_bits: usize,
    rest_bits: usize,
    /// Per block, for each setting of the prefix bits, each lane's product of their factors
    /// taken in bit order from 1.0: row `setting`.
    prefix: Vec<[f32; LANES]>,
    /// Per block, for each bit after the prefix, each lane's factor when the bit is off
    /// (`1 - p`) and on (`p`): row `2 * bit + on`.
    factors: Vec<[f32; LANES]>,
    /// How many clusters the lanes hold.
    clusters: usize,
}

impl MembershipLanes {
    fn new(bits: usize) -> MembershipLanes {
        let prefix_bits = bits.min(PREFIX_BITS);
        MembershipLanes { prefix_bits, rest_bits: bits - prefix_bits, ..MembershipLanes::default() }
    }

    fn of(clusters: &[Cluster], bits: usize) -> MembershipLanes {
        let mut lanes = MembershipLanes::new(bits);
        for cluster in clusters {
            lanes.push(cluster);
        }
        lanes
    }

    /// The rows per block of the prefix and factor tables.
    fn rows(&self) -> [usize; 2] {
        [1 << self.prefix_bits, 2 * self.rest_bits]
    }

    fn tables(&mut self) -> [&mut Vec<[f32; LANES]>; 2] {
        [&mut self.prefix, &mut self.factors]
    }

    /// Adds a cluster after the others.
    fn push(&mut self, cluster: &Cluster) {
        if self.clusters.is_multiple_of(LANES) {
            let rows = self.rows();
            for (table, rows) in self.tables().into_iter().zip(rows) {
                table.resize(table.len() + rows, [0.0; LANES]);
            }
        }
        self.clusters += 1;
        self.set(self.clusters - 1, cluster);
    }

    /// Writes cluster `index`'s lanes from its probabilities.
    fn set(&mut self, index: usize, cluster: &Cluster) {
        let (block, lane) = (index / LANES, index % LANES);
        let [prefix_rows, factor_rows] = self.rows();
        // The prefix products by doubling, bit by bit: the products over the first k + 1 bits
        // are those over the first k times bit k's factor, the very multiplications of the
        // fold from 1.0 in bit order, in 510 multiplications instead of 2,048. Made side by
        // side in one array, which the compiler multiplies several entries at a time, then
        // written to the cluster's lane.
        let mut products = [0.0f32; 1 << PREFIX_BITS];
        products[0] = 1.0;
        for (bit, &p) in cluster.probabilities[..self.prefix_bits].iter().enumerate() {
            let (low, high) = products[..2 << bit].split_at_mut(1 << bit);
            for (low, high) in low.iter_mut().zip(high) {
                let product = *low;
                *low = product * (1.0 - p);
                *high = product * p;
            }
        }
        for (row, product) in self.prefix[block * prefix_rows..][..prefix_rows].iter_mut().zip(products) {
            row[lane] = product;
        }
        let factors = self.factors[block * factor_rows..][..factor_rows].chunks_exact_mut(2);
        for (rows, &p) in factors.zip(&cluster.probabilities[self.prefix_bits..]) {
            rows[0][lane] = 1.0 - p;
            rows[1][lane] = p;
        }
    }

    /// Removes cluster `index`, moving each later one a lane down.
    fn remove(&mut self, index: usize) {
        let (clusters, rows) = (self.clusters, self.rows());
        for (table, rows) in self.tables().into_iter().zip(rows) {
            for moved in index + 1..clusters {
                let (from, to) = ((moved / LANES, moved % LANES), ((moved - 1) / LANES, (moved - 1) % LANES));
                for row in 0..rows {
                    table[to.0 * rows + row][to.1] = table[from.0 * rows + row][from.1];
                }
            }
            // A lane freed at the end is written whole by the next `push`; a block left empty
            // goes.
            table.truncate((clusters - 1).div_ceil(LANES) * rows);
        }
        self.clusters -= 1;
    }

    /// Calls `visit(index, P(state in cluster))` for every cluster, in order.
    #[inline]
    fn for_each(&self, state: u32, mut visit: impl FnMut(usize, f32)) {
        let [prefix_rows, factor_rows] = self.rows();
        let setting = (state & ((1 << self.prefix_bits) - 1)) as usize;
        let rest = state >> self.prefix_bits;
        for block in 0..self.clusters.div_ceil(LANES) {
            let mut products = self.prefix[block * prefix_rows + setting];
            let factors = self.factors[block * factor_rows..][..factor_rows].chunks_exact(2);
            for (bit, rows) in factors.enumerate() {
                let factor = &rows[((rest >> bit) & 1) as usize];
                for (product, factor) in products.iter_mut().zip(factor) {
                    *product *= factor;
                }
            }
            let first = block * LANES;
            for (lane, product) in products.iter().enumerate().take(self.clusters - first) {
                visit(first + lane, *product);
            }
        }
    }
}

/// chosen: bit probabilities never reach 0 or 1, so a single unusual bit lowers a state's
/// membership by a factor of 19 rather than to zero.
pub(crate) const FLOOR: f32 = 0.05;

/// chosen: at most this many clusters per action; past it, a state that matches none is merged
/// into its most probable cluster instead, which bounds memory and time per step.
pub(crate) const MAX_CLUSTERS: usize = 256;

impl Clustering {
    pub fn new(bits: usize, actions: usize, epsilon: f32, delta: f32, rho: f32) -> Clustering {
        Clustering {
            bits,
            epsilon,
            delta,
            rho,
            clusters: vec![Vec::new(); actions],
            created: 0,
            latest: Cell::new(None),
            memberships: Vec::new(),
            lanes: vec![MembershipLanes::new(bits); actions],
        }
    }

    pub(crate) fn clusters(&self) -> &[Vec<Cluster>] {
        &self.clusters
    }

    /// Replaces an action's clusters, as loaded from a table file.
    pub(crate) fn set_clusters(&mut self, action: usize, clusters: Vec<Cluster>) {
        self.forget_latest(action);
        self.lanes[action] = MembershipLanes::of(&clusters, self.bits);
        self.clusters[action] = clusters;
    }

    /// P(state in cluster): the product of p or 1 - p over the bits, in bit order from 1.0.
    /// The definition `for_each_membership` is held to.
    #[cfg(test)]
    fn membership_by_definition(cluster: &Cluster, state: u32) -> f32 {
        cluster
            .probabilities
            .iter()
            .enumerate()
            .fold(1.0, |product, (bit, &p)| product * if state & (1 << bit) != 0 { p } else { 1.0 - p })
    }

    /// Calls `visit(index, P(state in cluster))` for every cluster of `action`, in order.
    fn for_each_membership(&self, state: u32, action: usize, visit: impl FnMut(usize, f32)) {
        self.lanes[action].for_each(state, visit);
    }

    /// Q(state, a) = sum of P(s in c) Q(c) over a's clusters, over the sum of P(s in c).
    pub(crate) fn value(&self, state: u32, action: usize) -> f32 {
        let (mut weighted, mut total) = (0.0f32, 0.0f32);
        let clusters = &self.clusters[action];
        self.for_each_membership(state, action, |index, membership| {
            weighted += membership * clusters[index].value;
            total += membership;
        });
        if total > 0.0 {
            weighted / total
        } else {
            0.0
        }
    }

    pub(crate) fn values(&self, state: u32) -> Row {
        let (mut row, mut fresh) = match self.latest.get() {
            Some((latest, row, fresh)) if latest == state => (row, fresh),
            _ => ([0.0; MAX_ACTIONS], 0),
        };
        for (action, slot) in row.iter_mut().enumerate().take(self.clusters.len()) {
            if fresh & (1 << action) == 0 {
                *slot = self.value(state, action);
                fresh |= 1 << action;
            }
        }
        self.latest.set(Some((state, row, fresh)));
        row
    }

    /// The clusters of `action` changed: its value in the latest row must be computed again.
    fn forget_latest(&self, action: usize) {
        if let Some((state, row, fresh)) = self.latest.get() {
            self.latest.set(Some((state, row, fresh & !(1 << action))));
        }
    }

    /// One update towards `target` for (state, action): the state's new estimate joins the most
    /// probable cluster that it matches (P > epsilon and estimates within delta), or starts a
    /// new cluster; the changed cluster then absorbs any cluster within rho whose value is
    /// within delta.
    pub(crate) fn learn(&mut self, state: u32, action: usize, target: f32, beta: f32) {
        self.forget_latest(action);
        // Each cluster's membership once, for the estimate (summed in the order `value` sums)
        // and for the match.
        let mut memberships = std::mem::take(&mut self.memberships);
        memberships.clear();
        let (mut weighted, mut total) = (0.0f32, 0.0f32);
        let clusters = &self.clusters[action];
        self.for_each_membership(state, action, |index, membership| {
            weighted += membership * clusters[index].value;
            total += membership;
            memberships.push(membership);
        });
        let estimate = if total > 0.0 { weighted / total } else { 0.0 };
        let updated = estimate + beta * (target - estimate);
        let mut best: Option<(usize, f32)> = None;
        for (index, (cluster, &membership)) in self.clusters[action].iter().zip(&memberships).enumerate() {
            let matches = membership > self.epsilon && (updated - cluster.value).abs() < self.delta;
            if matches && best.is_none_or(|(_, p)| membership > p) {
                best = Some((index, membership));
            }
        }
        if best.is_none() && self.clusters[action].len() >= MAX_CLUSTERS {
            best = memberships.iter().copied().enumerate().max_by(|a, b| a.1.total_cmp(&b.1));
        }
        self.memberships = memberships;
        let changed = match best {
            Some((index, _)) => {
                let cluster = &mut self.clusters[action][index];
                let count = cluster.count;
                for bit in 0..self.bits {
                    let on = if state & (1 << bit) != 0 { 1.0 } else { 0.0 };
                    let p = (cluster.probabilities[bit] * count + on) / (count + 1.0);
                    cluster.probabilities[bit] = p.clamp(FLOOR, 1.0 - FLOOR);
                }
                cluster.value += beta * (target - cluster.value);
                cluster.count += 1.0;
                self.lanes[action].set(index, cluster);
                index
            }
            None => {
                let probabilities =
                    (0..self.bits).map(|bit| if state & (1 << bit) != 0 { 1.0 - FLOOR } else { FLOOR }).collect();
                let cluster = Cluster::new(probabilities, updated, 1.0);
                self.lanes[action].push(&cluster);
                self.clusters[action].push(cluster);
                self.created += 1;
                self.clusters[action].len() - 1
            }
        };
        self.merge_into(action, changed);
    }

    fn merge_into(&mut self, action: usize, index: usize) {
        let mut index = index;
        let mut other = 0;
        while other < self.clusters[action].len() {
            if other == index {
                other += 1;
                continue;
            }
            let (a, b) = (&self.clusters[action][index], &self.clusters[action][other]);
            // The cheap test first: most clusters differ in value, and then their distance
            // does not matter.
            let distance =
                || a.probabilities.iter().zip(&b.probabilities).map(|(x, y)| (x - y) * (x - y)).sum::<f32>().sqrt();
            if (a.value - b.value).abs() < self.delta && distance() < self.rho {
                let absorbed = self.clusters[action].remove(other);
                self.lanes[action].remove(other);
                if other < index {
                    index -= 1;
                }
                let kept = &mut self.clusters[action][index];
                let total = kept.count + absorbed.count;
                for (p, q) in kept.probabilities.iter_mut().zip(&absorbed.probabilities) {
                    *p = (*p * kept.count + q * absorbed.count) / total;
                }
                kept.value = (kept.value * kept.count + absorbed.value * absorbed.count) / total;
                kept.count = total;
                self.lanes[action].set(index, kept);
                other = 0;
            } else {
                other += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memberships_from_the_lanes_equal_the_whole_product() {
        // 203 clusters (25 full blocks of lanes and one with three), for states of 18 bits (a
        // prefix and ten more) and of 5 (a prefix only).
        let mut seed = 12345u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            seed
        };
        for bits in [18usize, 5] {
            let mut clustering = Clustering::new(bits, 1, 0.01, 0.5, 0.5);
            let clusters: Vec<Cluster> = (0..203)
                .map(|_| Cluster::new((0..bits).map(|_| (next() % 1000) as f32 / 1000.0).collect(), 0.0, 1.0))
                .collect();
            clustering.set_clusters(0, clusters.clone());
            for _ in 0..500 {
                let state = next() & ((1 << bits) - 1);
                let mut found = Vec::new();
                clustering.for_each_membership(state, 0, |index, membership| found.push((index, membership.to_bits())));
                let whole: Vec<(usize, u32)> = clusters
                    .iter()
                    .enumerate()
                    .map(|(index, cluster)| (index, Clustering::membership_by_definition(cluster, state).to_bits()))
                    .collect();
                assert_eq!(found, whole);
            }
        }
    }

    #[test]
    fn memberships_by_lanes_equal_each_clusters_own_product_through_changes() {
        // A rho wide enough that clusters merge often, moving the later ones down a lane.
        let mut clustering = Clustering::new(18, 2, 0.01, 0.5, 1.5);
        let mut seed = 777u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            seed
        };
        for round in 0..3000 {
            let (state, action) = (next() & ((1 << 18) - 1), (next() % 2) as usize);
            clustering.learn(state, action, (next() % 100) as f32 / 50.0 - 1.0, 0.5);
            if round % 100 == 99 {
                let kept = clustering.clusters[1].clone();
                clustering.set_clusters(1, kept);
            }
            let probe = next() & ((1 << 18) - 1);
            for action in 0..2 {
                let mut found = Vec::new();
                clustering.for_each_membership(probe, action, |index, membership| found.push((index, membership)));
                let expected: Vec<(usize, f32)> = clustering.clusters[action]
                    .iter()
                    .enumerate()
                    .map(|(index, cluster)| (index, Clustering::membership_by_definition(cluster, probe)))
                    .collect();
                assert_eq!(found.len(), expected.len());
                for ((index, ours), (_, theirs)) in found.iter().zip(&expected) {
                    assert_eq!(ours.to_bits(), theirs.to_bits(), "cluster {index} of action {action}");
                }
            }
        }
        // Clusters were made past a block of lanes and merged, moving later ones down a lane.
        let kept: usize = clustering.clusters.iter().map(Vec::len).sum();
        assert!(clustering.clusters.iter().any(|clusters| clusters.len() > LANES), "{kept}");
        assert!(kept + 10 < clustering.created, "made {}, kept {kept}", clustering.created);
    }

    #[test]
    fn one_cluster_merge_by_hand() {
        let mut clustering = Clustering::new(2, 1, 0.2, 0.5, 0.5);
        // State 0b01 starts a cluster with p = [0.95, 0.05] and value 0.5 * 1 = 0.5.
        clustering.learn(0b01, 0, 1.0, 0.5);
        assert_eq!(clustering.clusters[0].len(), 1);
        assert!((clustering.value(0b01, 0) - 0.5).abs() < 1e-6);
        // State 0b10 has P = 0.05 * 0.05 < epsilon: a second cluster, p = [0.05, 0.95].
        clustering.learn(0b10, 0, 1.0, 0.5);
        assert_eq!(clustering.clusters[0].len(), 2);
        // State 0b11 matches both (P = 0.0475 each... below epsilon 0.2): a third cluster whose
        // distance to each of the others is sqrt(0.9^2) = 0.9 > rho, so nothing merges yet.
        clustering.learn(0b11, 0, 1.0, 0.5);
        assert_eq!(clustering.clusters[0].len(), 3);
        // A looser rho merges the two nearest clusters with equal values into one.
        let mut loose = Clustering::new(2, 1, 0.2, 0.5, 1.0);
        loose.learn(0b01, 0, 1.0, 0.5);
        loose.learn(0b11, 0, 1.0, 0.5);
        assert_eq!(loose.clusters[0].len(), 1, "{:?}", loose.clusters);
        let merged = &loose.clusters[0][0];
        assert_eq!(merged.count, 2.0);
        assert!((merged.probabilities[0] - 0.95).abs() < 1e-6);
        assert!((merged.probabilities[1] - 0.5).abs() < 1e-6);
        assert_eq!(loose.created, 2);
    }
}
