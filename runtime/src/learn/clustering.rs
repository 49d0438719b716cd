//! [MC91]'s statistical clustering: a learner that generalises by grouping states whose bit
//! statistics and values are alike, instead of by a fixed neighbourhood.

use crate::learn::table::{Row, MAX_ACTIONS};

/// [MC91]'s statistical clustering: per action, clusters of states, each a vector of bit
/// probabilities with a Q value. Probabilities stay within `[FLOOR, 1 - FLOOR]` so that no
/// cluster gives any state probability zero.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Clustering {
    bits: usize,
    epsilon: f32,
    delta: f32,
    rho: f32,
    pub(crate) clusters: Vec<Vec<Cluster>>,
    /// Clusters ever made, merged or not.
    pub(crate) created: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cluster {
    pub(crate) probabilities: Vec<f32>,
    pub(crate) value: f32,
    pub(crate) count: f32,
}

/// chosen: bit probabilities never reach 0 or 1, so a single unusual bit lowers a state's
/// membership by a factor of 19 rather than to zero.
pub(crate) const FLOOR: f32 = 0.05;

/// chosen: at most this many clusters per action; past it, a state that matches none is merged
/// into its most probable cluster instead, which bounds memory and time per step.
pub(crate) const MAX_CLUSTERS: usize = 256;

impl Clustering {
    pub fn new(bits: usize, actions: usize, epsilon: f32, delta: f32, rho: f32) -> Clustering {
        Clustering { bits, epsilon, delta, rho, clusters: vec![Vec::new(); actions], created: 0 }
    }

    /// P(state in cluster): the product of p or 1 - p over the bits.
    pub(crate) fn membership(&self, cluster: &Cluster, state: u32) -> f32 {
        (0..self.bits).fold(1.0, |product, bit| {
            let p = cluster.probabilities[bit];
            product * if state & (1 << bit) != 0 { p } else { 1.0 - p }
        })
    }

    /// Q(state, a) = sum of P(s in c) Q(c) over a's clusters, over the sum of P(s in c).
    pub(crate) fn value(&self, state: u32, action: usize) -> f32 {
        let (mut weighted, mut total) = (0.0f32, 0.0f32);
        for cluster in &self.clusters[action] {
            let membership = self.membership(cluster, state);
            weighted += membership * cluster.value;
            total += membership;
        }
        if total > 0.0 {
            weighted / total
        } else {
            0.0
        }
    }

    pub(crate) fn values(&self, state: u32) -> Row {
        let mut row = [0.0; MAX_ACTIONS];
        for (action, slot) in row.iter_mut().enumerate().take(self.clusters.len()) {
            *slot = self.value(state, action);
        }
        row
    }

    /// One update towards `target` for (state, action): the state's new estimate joins the most
    /// probable cluster that it matches (P > epsilon and estimates within delta), or starts a
    /// new cluster; the changed cluster then absorbs any cluster within rho whose value is
    /// within delta.
    pub(crate) fn learn(&mut self, state: u32, action: usize, target: f32, beta: f32) {
        let estimate = self.value(state, action);
        let updated = estimate + beta * (target - estimate);
        let mut best: Option<(usize, f32)> = None;
        for (index, cluster) in self.clusters[action].iter().enumerate() {
            let membership = self.membership(cluster, state);
            let matches = membership > self.epsilon && (updated - cluster.value).abs() < self.delta;
            if matches && best.is_none_or(|(_, p)| membership > p) {
                best = Some((index, membership));
            }
        }
        if best.is_none() && self.clusters[action].len() >= MAX_CLUSTERS {
            best = self.clusters[action]
                .iter()
                .enumerate()
                .map(|(index, cluster)| (index, self.membership(cluster, state)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
        }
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
                index
            }
            None => {
                let probabilities =
                    (0..self.bits).map(|bit| if state & (1 << bit) != 0 { 1.0 - FLOOR } else { FLOOR }).collect();
                self.clusters[action].push(Cluster { probabilities, value: updated, count: 1.0 });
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
            let distance =
                a.probabilities.iter().zip(&b.probabilities).map(|(x, y)| (x - y) * (x - y)).sum::<f32>().sqrt();
            if distance < self.rho && (a.value - b.value).abs() < self.delta {
                let absorbed = self.clusters[action].remove(other);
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
