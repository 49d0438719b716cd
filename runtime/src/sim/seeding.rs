//! Random streams. Every draw of a run comes from a stream derived from the run's seed and a
//! stream number, so that nearby seeds give unrelated streams and two architectures given one
//! seed start their trials alike (their agents draw from a stream of their own).

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// A 64-bit mix (splitmix64) so that nearby seeds give unrelated streams.
pub(crate) fn mix(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The stream of the agent's own draws (exploration, random policies, stall moves). Trial
/// streams are numbered from [`FIRST_TRIAL_STREAM`] up by a `u32` trial index, so they stay
/// below 2^33 and can never be this stream.
const AGENT_STREAM: u64 = u64::MAX;

/// The stream of a generated world's layout (see `sim::generate`).
const LAYOUT_STREAM: u64 = u64::MAX - 1;

/// The stream of trial 0's start; trial `t` uses `FIRST_TRIAL_STREAM + t`.
const FIRST_TRIAL_STREAM: u64 = 1;

/// The generator of trial `trial`'s start (the start heading, when the world draws it).
pub(crate) fn trial_start_rng(seed: u64, trial: u32) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(mix(seed, FIRST_TRIAL_STREAM + u64::from(trial)))
}

/// The generator of the layout a world draws for `seed` (a run's seed, or the world file's own
/// fixed layout seed).
pub(crate) fn layout_rng(seed: u64) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(mix(seed, LAYOUT_STREAM))
}

/// The generator of the agent's draws over a whole run.
pub(crate) fn agent_rng(seed: u64) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(mix(seed, AGENT_STREAM))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_trial_stream_is_the_agent_stream() {
        // The old layout put the agent at stream 0xA6E2, which trial 0xA6E1 also used.
        let last_trial = FIRST_TRIAL_STREAM + u64::from(u32::MAX);
        assert!(LAYOUT_STREAM > last_trial && AGENT_STREAM > LAYOUT_STREAM);
        assert_ne!(mix(7, AGENT_STREAM), mix(7, FIRST_TRIAL_STREAM + 0xA6E1));
    }
}
