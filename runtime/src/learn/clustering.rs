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
    /// Per action, its clusters' factors by bit (derived; see `FactorColumns`).
    columns: Vec<FactorColumns>,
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
    /// For each setting of the first `PREFIX_BITS` bits, the product of their factors taken in
    /// bit order from 1.0: the first steps of `membership`'s product, looked up instead of
    /// multiplied. The same arithmetic in the same order, so memberships are identical. Kept
    /// true by `refresh` after every change of `probabilities`.
    prefix: Vec<f32>,
}

/// One action's clusters' factors for the bits after the prefix, laid out bit by bit across the
/// clusters (`off[bit][cluster]` is `1 - p`, `on[bit][cluster]` is `p`): a state selects one row
/// per bit for every cluster alike, so the memberships of all clusters are multiplied a row at
/// a time, several clusters per instruction, each cluster's product still taken in bit order.
/// Derived from the clusters' probabilities and kept in step with every change of them.
#[derive(Debug, Clone, Default)]
struct FactorColumns {
    off: Vec<Vec<f32>>,
    on: Vec<Vec<f32>>,
}

impl FactorColumns {
    fn new(rest_bits: usize) -> FactorColumns {
        FactorColumns { off: vec![Vec::new(); rest_bits], on: vec![Vec::new(); rest_bits] }
    }

    fn of(clusters: &[Cluster], rest_bits: usize) -> FactorColumns {
        let mut columns = FactorColumns::new(rest_bits);
        for cluster in clusters {
            columns.push(cluster);
        }
        columns
    }

    /// The factors of the probabilities after the prefix.
    fn rest(cluster: &Cluster) -> &[f32] {
        &cluster.probabilities[cluster.probabilities.len().min(PREFIX_BITS)..]
    }

    fn push(&mut self, cluster: &Cluster) {
        for ((off, on), &p) in self.off.iter_mut().zip(&mut self.on).zip(FactorColumns::rest(cluster)) {
            off.push(1.0 - p);
            on.push(p);
        }
    }

    fn set(&mut self, index: usize, cluster: &Cluster) {
        for ((off, on), &p) in self.off.iter_mut().zip(&mut self.on).zip(FactorColumns::rest(cluster)) {
            off[index] = 1.0 - p;
            on[index] = p;
        }
    }

    fn remove(&mut self, index: usize) {
        for (off, on) in self.off.iter_mut().zip(&mut self.on) {
            off.remove(index);
            on.remove(index);
        }
    }
}

/// How many memberships are computed together, on the stack (every cluster of an action when
/// it has at most `MAX_CLUSTERS`, as a learner's always has).
const MEMBERSHIP_CHUNK: usize = MAX_CLUSTERS;

/// How many leading bits `Cluster::prefix` covers (256 entries).
const PREFIX_BITS: usize = 8;

impl Cluster {
    pub(crate) fn new(probabilities: Vec<f32>, value: f32, count: f32) -> Cluster {
        let mut cluster = Cluster { probabilities, value, count, prefix: Vec::new() };
        cluster.refresh();
        cluster
    }

    /// Recomputes the prefix products from the probabilities.
    fn refresh(&mut self) {
        let bits = self.probabilities.len().min(PREFIX_BITS);
        // Doubling, bit by bit: the products over the first k + 1 bits are those over the first
        // k times bit k's factor, the very multiplications of the fold from 1.0 in bit order,
        // in 510 multiplications instead of 2,048. In place, each new half written beside the
        // old as two slices, which the compiler multiplies several entries at a time; every
        // entry is written, so a prefix of the right length is not cleared first.
        if self.prefix.len() != 1 << bits {
            self.prefix.clear();
            self.prefix.resize(1 << bits, 0.0);
        }
        self.prefix[0] = 1.0;
        for bit in 0..bits {
            let p = self.probabilities[bit];
            let (low, high) = self.prefix[..2 << bit].split_at_mut(1 << bit);
            for (low, high) in low.iter_mut().zip(high) {
                let product = *low;
                *low = product * (1.0 - p);
                *high = product * p;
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
            columns: vec![FactorColumns::new(bits.saturating_sub(PREFIX_BITS)); actions],
        }
    }

    pub(crate) fn clusters(&self) -> &[Vec<Cluster>] {
        &self.clusters
    }

    /// Replaces an action's clusters, as loaded from a table file.
    pub(crate) fn set_clusters(&mut self, action: usize, clusters: Vec<Cluster>) {
        self.forget_latest(action);
        self.columns[action] = FactorColumns::of(&clusters, self.bits.saturating_sub(PREFIX_BITS));
        self.clusters[action] = clusters;
    }

    /// P(state in cluster): the product of p or 1 - p over the bits, in bit order. The one
    /// cluster at a time form of `for_each_membership`, which the tests hold it to.
    #[cfg(test)]
    fn membership(&self, cluster: &Cluster, state: u32) -> f32 {
        let first = self.bits.min(PREFIX_BITS);
        let start = cluster.prefix[(state & ((1 << first) - 1)) as usize];
        cluster.probabilities[first..].iter().enumerate().fold(start, |product, (offset, &p)| {
            product * if state & (1 << (first + offset)) != 0 { p } else { 1.0 - p }
        })
    }

    /// Calls `visit(index, P(state in cluster))` for every cluster of `action`, in order.
    fn for_each_membership(&self, state: u32, action: usize, mut visit: impl FnMut(usize, f32)) {
        let clusters = &self.clusters[action];
        let columns = &self.columns[action];
        let first = self.bits.min(PREFIX_BITS);
        let low = (state & ((1 << first) - 1)) as usize;
        let mut chunk = [0.0f32; MEMBERSHIP_CHUNK];
        for start in (0..clusters.len()).step_by(MEMBERSHIP_CHUNK) {
            let end = (start + MEMBERSHIP_CHUNK).min(clusters.len());
            let products = &mut chunk[..end - start];
            for (product, cluster) in products.iter_mut().zip(&clusters[start..end]) {
                *product = cluster.prefix[low];
            }
            for bit in first..self.bits {
                let row = if state & (1 << bit) != 0 { &columns.on[bit - first] } else { &columns.off[bit - first] };
                for (product, factor) in products.iter_mut().zip(&row[start..end]) {
                    *product *= factor;
                }
            }
            for (offset, product) in products.iter().enumerate() {
                visit(start + offset, *product);
            }
        }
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
                cluster.refresh();
                cluster.value += beta * (target - cluster.value);
                cluster.count += 1.0;
                self.columns[action].set(index, cluster);
                index
            }
            None => {
                let probabilities =
                    (0..self.bits).map(|bit| if state & (1 << bit) != 0 { 1.0 - FLOOR } else { FLOOR }).collect();
                let cluster = Cluster::new(probabilities, updated, 1.0);
                self.columns[action].push(&cluster);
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
                self.columns[action].remove(other);
                if other < index {
                    index -= 1;
                }
                let kept = &mut self.clusters[action][index];
                let total = kept.count + absorbed.count;
                for (p, q) in kept.probabilities.iter_mut().zip(&absorbed.probabilities) {
                    *p = (*p * kept.count + q * absorbed.count) / total;
                }
                kept.refresh();
                kept.value = (kept.value * kept.count + absorbed.value * absorbed.count) / total;
                kept.count = total;
                self.columns[action].set(index, kept);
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
    fn memberships_from_the_prefix_table_equal_the_whole_product() {
        let clustering = Clustering::new(18, 1, 0.01, 0.5, 0.5);
        let mut seed = 12345u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            seed
        };
        for _ in 0..200 {
            let probabilities: Vec<f32> = (0..18).map(|_| (next() % 1000) as f32 / 1000.0).collect();
            let cluster = Cluster::new(probabilities.clone(), 0.0, 1.0);
            for _ in 0..50 {
                let state = next() & ((1 << 18) - 1);
                let whole = (0..18).fold(1.0f32, |product, bit| {
                    let p = probabilities[bit];
                    product * if state & (1 << bit) != 0 { p } else { 1.0 - p }
                });
                assert_eq!(clustering.membership(&cluster, state).to_bits(), whole.to_bits());
            }
        }
    }

    #[test]
    fn memberships_by_columns_equal_each_clusters_own_product_through_changes() {
        let mut clustering = Clustering::new(18, 2, 0.01, 0.5, 0.3);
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
                    .map(|(index, cluster)| (index, clustering.membership(cluster, probe)))
                    .collect();
                assert_eq!(found.len(), expected.len());
                for ((index, ours), (_, theirs)) in found.iter().zip(&expected) {
                    assert_eq!(ours.to_bits(), theirs.to_bits(), "cluster {index} of action {action}");
                }
            }
        }
        assert!(clustering.created > 10, "the test should make and merge clusters");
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
