//! Exact sums of floats: Shewchuk's non-overlapping partials ("Adaptive Precision
//! Floating-Point Arithmetic", 1997), rounded once when read with the correction for halfway
//! cases that Python's `math.fsum` makes. The value does not depend on the order of the terms,
//! and two sums add exactly, so a study's curves come out the same whether its seeds were summed
//! in one process, in batches of a journal, or in shards merged later.
//!
//! Written here rather than taken from a crate: the `fsum` crate sums as well but does not let
//! its partials be stored and added, which is what journals and merges need.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ExactSum {
    /// Non-overlapping, increasing in magnitude; their exact sum is the value.
    partials: Vec<f64>,
}

impl ExactSum {
    /// Adds `value` exactly (a finite one; see [`ExactSum::is_finite`]).
    pub fn add(&mut self, value: f64) {
        let mut x = value;
        let mut kept = 0;
        for index in 0..self.partials.len() {
            let mut y = self.partials[index];
            if x.abs() < y.abs() {
                std::mem::swap(&mut x, &mut y);
            }
            // hi + lo == x + y exactly (Fast2Sum, |x| >= |y|).
            let hi = x + y;
            let lo = y - (hi - x);
            if lo != 0.0 {
                self.partials[kept] = lo;
                kept += 1;
            }
            x = hi;
        }
        self.partials.truncate(kept);
        self.partials.push(x);
    }

    /// Adds another sum exactly.
    pub fn add_sum(&mut self, other: &ExactSum) {
        for partial in &other.partials {
            self.add(*partial);
        }
    }

    /// Whether every partial is finite: a sum read from a file must be, to mean anything.
    pub fn is_finite(&self) -> bool {
        self.partials.iter().all(|partial| partial.is_finite())
    }

    /// The exact sum rounded to the nearest float (ties to even).
    pub fn value(&self) -> f64 {
        let Some((&top, rest)) = self.partials.split_last() else { return 0.0 };
        let mut total = top;
        let mut below = rest.len();
        // Add partials from the top while the running sum stays exact.
        while below > 0 {
            below -= 1;
            let x = self.partials[below];
            let previous = total;
            total = previous + x;
            let error = x - (total - previous);
            if error != 0.0 {
                // Rounded: a halfway case may need the next partial's sign to round the right way.
                if below > 0
                    && ((error < 0.0 && self.partials[below - 1] < 0.0)
                        || (error > 0.0 && self.partials[below - 1] > 0.0))
                {
                    let doubled = error * 2.0;
                    let candidate = total + doubled;
                    if doubled == candidate - total {
                        return candidate;
                    }
                }
                return total;
            }
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sum_of(values: &[f64]) -> ExactSum {
        let mut sum = ExactSum::default();
        for value in values {
            sum.add(*value);
        }
        sum
    }

    #[test]
    fn cancellation_and_halfway_cases_round_as_fsum_does() {
        assert_eq!(sum_of(&[1e100, 1.0, -1e100]).value(), 1.0);
        assert_eq!(sum_of(&[0.1; 10]).value(), 1.0);
        assert_eq!(sum_of(&[1e-16, 1.0, 1e16]).value(), 1.0000000000000002e16);
        assert_eq!(sum_of(&[]).value(), 0.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 500, failure_persistence: None, ..ProptestConfig::default() })]

        /// The value is the correctly rounded sum: the same in any order and in any split into
        /// sums added together, and equal to the `fsum` crate's.
        #[test]
        fn order_and_grouping_do_not_change_the_value(
            values in proptest::collection::vec(-1e12f64..1e12, 0..60), split in 0usize..60,
        ) {
            let whole = sum_of(&values);
            let mut reversed: Vec<f64> = values.clone();
            reversed.reverse();
            prop_assert_eq!(whole.value().to_bits(), sum_of(&reversed).value().to_bits());
            let split = split.min(values.len());
            let mut grouped = sum_of(&values[..split]);
            grouped.add_sum(&sum_of(&values[split..]));
            prop_assert_eq!(whole.value().to_bits(), grouped.value().to_bits());
            prop_assert_eq!(whole.value().to_bits(), fsum::FSum::with_all(&values).value().to_bits());
        }
    }
}
