//! The learner's view of a percept: table keys and structural neighbours. It sees bit vectors
//! and the profile's encoding, never geometry.

use subsume_dsl::robot::{BitClass, RobotProfile};

/// Maps raw percepts to dense table keys (the reachable-state encoding of the profile) and
/// enumerates Hamming neighbours among reachable states.
#[derive(Debug, Clone, PartialEq)]
pub struct StateCodec {
    pub(crate) state_bits: usize,
    units: usize,
    bins: usize,
    /// `radix^unit * 4`: the key weight of each unit's reading.
    unit_weight: Vec<u32>,
    flag_shift: usize,
    pub(crate) dense_states: usize,
    /// Each unit's bin bits to its digit (0 none, 1 + bin), `u8::MAX` when more than one bin is
    /// on: a table lookup instead of counting bits, since this runs many times per step.
    digit_of_reading: Vec<u8>,
    /// The dense key is summed over chunks of whole units (four units of two bins: 8 bits): per
    /// chunk, a table from its bits to its share of the key, `u32::MAX` where a unit has more
    /// than one bin on. Two lookups instead of eight digit lookups and multiplications.
    key_chunks: Vec<KeyChunk>,
    /// The 9-bit reduction of [MC91]: per reduced bit, the raw mask it ORs and its class.
    reduced: Vec<(u32, BitClass)>,
}

/// One chunk of units of the dense key: its bits start at `shift`, `mask` wide.
#[derive(Debug, Clone, PartialEq)]
struct KeyChunk {
    shift: u32,
    mask: u32,
    share: Vec<u32>,
    /// Per reading of the chunk, what each one-bit neighbour adds to the key (wrapping), unit
    /// by unit and bin by bin, `width` slots per reading of which the first
    /// `neighbour_counts[reading]` are used: the Hamming(1) spread of every update reads its
    /// keys from here instead of working out each unit's digit (190 instructions a step before).
    neighbour_deltas: Vec<u32>,
    neighbour_counts: Vec<u8>,
    width: usize,
}

/// The key share of a chunk's readings, from the digit of each unit and its weight.
fn key_chunks(units: usize, bins: usize, unit_weight: &[u32], digit_of_reading: &[u8]) -> Vec<KeyChunk> {
    let per_chunk = (8 / bins.max(1)).max(1);
    (0..units)
        .step_by(per_chunk)
        .map(|first| {
            let count = per_chunk.min(units - first);
            let width = count * bins;
            let share = (0..1u32 << width)
                .map(|bits| {
                    (0..count)
                        .try_fold(0u32, |sum, offset| {
                            match digit_of_reading[((bits >> (offset * bins)) & ((1 << bins) - 1)) as usize] {
                                u8::MAX => None,
                                digit => Some(sum + u32::from(digit) * unit_weight[first + offset]),
                            }
                        })
                        .unwrap_or(u32::MAX)
                })
                .collect();
            let mut neighbour_deltas = vec![0u32; (1usize << width) * width];
            let mut neighbour_counts = vec![0u8; 1usize << width];
            for bits in 0..1u32 << width {
                let slots = &mut neighbour_deltas[bits as usize * width..][..width];
                let mut used = 0;
                for offset in 0..count {
                    let reading = (bits >> (offset * bins)) & ((1 << bins) - 1);
                    // A unit with two bins on has no key; its state is never spread from, and
                    // it is read as no reading, as the digit-by-digit enumeration does.
                    let digit = match digit_of_reading[reading as usize] {
                        u8::MAX => 0,
                        digit => u32::from(digit),
                    };
                    let weight = unit_weight[first + offset];
                    if digit == 0 {
                        for bin in 0..bins as u32 {
                            slots[used] = (bin + 1).wrapping_mul(weight);
                            used += 1;
                        }
                    } else {
                        // Only clearing the unit's bin stays reachable; setting another makes two bins on.
                        slots[used] = 0u32.wrapping_sub(digit * weight);
                        used += 1;
                    }
                }
                neighbour_counts[bits as usize] = used as u8;
            }
            KeyChunk {
                shift: (first * bins) as u32,
                mask: (1 << width) - 1,
                share,
                neighbour_deltas,
                neighbour_counts,
                width,
            }
        })
        .collect()
}

/// The dense keys of the last two percepts asked for, so that a move computes each percept's
/// key once: the greedy choice, the update (its state and next state) and the measures all ask
/// for it, and each move's new percept is the next move's state. Each entry is keyed by its
/// percept, so the memo never answers for another one, whatever the order of the questions.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct DenseKeyMemo {
    entries: [Option<(u32, Option<u32>)>; 2],
    /// The slot written last; a new percept replaces the other one.
    newest: usize,
}

impl DenseKeyMemo {
    pub(crate) fn key(&mut self, codec: &StateCodec, state: u32) -> Option<u32> {
        for (known, key) in self.entries.iter().flatten() {
            if *known == state {
                return *key;
            }
        }
        let key = codec.dense_key(state);
        self.newest ^= 1;
        self.entries[self.newest] = Some((state, key));
        key
    }
}

impl StateCodec {
    pub fn from_profile(profile: &RobotProfile) -> StateCodec {
        let (units, bins) = (profile.sonar.units.len(), profile.sonar.bins.len());
        let radix = (bins + 1) as u32;
        let unit_weight: Vec<u32> = (0..units).map(|unit| radix.pow(unit as u32) * 4).collect();
        let digit_of_reading: Vec<u8> = (0..1u32 << bins)
            .map(|reading| match reading.count_ones() {
                0 => 0,
                1 => reading.trailing_zeros() as u8 + 1,
                _ => u8::MAX,
            })
            .collect();
        StateCodec {
            key_chunks: key_chunks(units, bins, &unit_weight, &digit_of_reading),
            state_bits: profile.state_bit_count(),
            units,
            bins,
            unit_weight,
            flag_shift: units * bins,
            dense_states: profile.dense_state_count(),
            digit_of_reading,
            reduced: profile
                .reduced_bits
                .iter()
                .map(|reduced| {
                    let mask = reduced
                        .bits
                        .iter()
                        .filter_map(|name| profile.bit_index(name))
                        .fold(0u32, |mask, bit| mask | (1 << bit));
                    (mask, reduced.class)
                })
                .collect(),
        }
    }

    /// Writes into `keys` the dense keys of the reachable states one bit away from `state`
    /// (whose dense key is `key`), in the order [`StateCodec::for_each_hamming_neighbour`]
    /// visits them, and returns how many there are: the spread's common case, without a call per
    /// neighbour. There is at most one key per state bit, and a profile has at most
    /// `MAX_STATE_BITS` (30) of them.
    pub(crate) fn hamming_one_keys(&self, state: u32, key: u32, keys: &mut [u32; 32]) -> usize {
        let mut count = 0;
        for chunk in &self.key_chunks {
            let reading = ((state >> chunk.shift) & chunk.mask) as usize;
            let used = usize::from(chunk.neighbour_counts[reading]);
            for delta in &chunk.neighbour_deltas[reading * chunk.width..][..used] {
                keys[count] = key.wrapping_add(*delta);
                count += 1;
            }
        }
        for flag in 0..2 {
            keys[count] = key ^ (1 << flag);
            count += 1;
        }
        count
    }

    /// The digit (0 none, 1 + bin) of a unit, or `None` when more than one bin bit is on.
    fn digit(&self, state: u32, unit: usize) -> Option<u32> {
        let reading = (state >> (unit * self.bins)) & ((1 << self.bins) - 1);
        match self.digit_of_reading[reading as usize] {
            u8::MAX => None,
            digit => Some(u32::from(digit)),
        }
    }

    /// The dense key of a reachable state; `None` for a state no sensor can produce.
    pub(crate) fn dense_key(&self, state: u32) -> Option<u32> {
        if state >> self.state_bits != 0 {
            return None;
        }
        let mut key = (state >> self.flag_shift) & 0b11;
        for chunk in &self.key_chunks {
            match chunk.share[((state >> chunk.shift) & chunk.mask) as usize] {
                u32::MAX => return None,
                share => key += share,
            }
        }
        Some(key)
    }

    /// Calls `visit(state, key)` for every reachable state other than `state` whose bit vector
    /// differs from it in at most `radius` bits.
    pub(crate) fn for_each_hamming_neighbour(&self, state: u32, radius: u32, visit: &mut impl FnMut(u32, u32)) {
        if radius == 0 {
            return;
        }
        if radius == 1 {
            // The common case, in closed form: flipping one bit changes one unit's digit or one flag.
            let Some(key) = self.dense_key(state) else { return };
            for unit in 0..self.units {
                let digit = self.digit(state, unit).unwrap_or(0);
                for bin in 0..self.bins {
                    let bit = unit * self.bins + bin;
                    let flipped = state ^ (1 << bit);
                    let new_digit = if digit == 0 {
                        bin as u32 + 1
                    } else if digit == bin as u32 + 1 {
                        0
                    } else {
                        continue; // two bins on one unit: unreachable
                    };
                    let new_key = key - digit * self.unit_weight[unit] + new_digit * self.unit_weight[unit];
                    visit(flipped, new_key);
                }
            }
            for flag in 0..2 {
                let flipped = state ^ (1 << (self.flag_shift + flag));
                visit(flipped, key ^ (1 << flag));
            }
            return;
        }
        let mut chosen = [0usize; 32];
        self.combinations(state, 0, 0, radius as usize, &mut chosen, visit);
    }

    fn combinations(
        &self,
        state: u32,
        first: usize,
        depth: usize,
        radius: usize,
        chosen: &mut [usize; 32],
        visit: &mut impl FnMut(u32, u32),
    ) {
        for bit in first..self.state_bits {
            chosen[depth] = bit;
            let flipped = chosen[..=depth].iter().fold(state, |acc, bit| acc ^ (1 << bit));
            if let Some(key) = self.dense_key(flipped) {
                visit(flipped, key);
            }
            if depth + 1 < radius {
                self.combinations(state, bit + 1, depth + 1, radius, chosen, visit);
            }
        }
    }

    /// The [MC91] reduced code of a raw state: bit i is on when any raw bit of reduced bit i is.
    pub(crate) fn reduced_code(&self, state: u32) -> u32 {
        self.reduced
            .iter()
            .enumerate()
            .fold(0, |code, (index, (mask, _))| code | (u32::from(state & mask != 0) << index))
    }

    pub(crate) fn reduced_bit_count(&self) -> usize {
        self.reduced.len()
    }

    /// For each reduced code, the other codes within weighted distance `radius`, with weights
    /// per class ([MC91]: BUMP and STUCK 5, NEAR 2, other 1).
    pub(crate) fn weighted_neighbours(&self, radius: u32, weights: [u32; 4]) -> Vec<Vec<u32>> {
        let count = 1u32 << self.reduced.len();
        let weight = |index: usize| match self.reduced[index].1 {
            BitClass::Bump => weights[0],
            BitClass::Stuck => weights[1],
            BitClass::Near => weights[2],
            BitClass::Other => weights[3],
        };
        // The distance depends only on which bits differ: the masks within the radius are found
        // once, and each code's neighbours are the code with one of them flipped, in increasing
        // order as a scan of every code would list them.
        let near_masks: Vec<u32> = (1..count)
            .filter(|mask| {
                let distance: u32 = (0..self.reduced.len()).filter(|bit| mask & (1 << bit) != 0).map(weight).sum();
                distance <= radius
            })
            .collect();
        (0..count)
            .map(|code| {
                let mut neighbours: Vec<u32> = near_masks.iter().map(|mask| code ^ mask).collect();
                neighbours.sort_unstable();
                neighbours
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use subsume_dsl::robot::ProfileLibrary;

    fn codec() -> (StateCodec, RobotProfile) {
        let profile = ProfileLibrary::default().find("obelix").unwrap().unwrap();
        (StateCodec::from_profile(&profile), profile)
    }

    #[test]
    fn dense_keys_by_chunk_are_the_sum_of_every_units_digit() {
        let (codec, _) = codec();
        for state in 0..1u32 << codec.state_bits {
            let digits: Option<u32> = (0..codec.units)
                .map(|unit| codec.digit(state, unit).map(|digit| digit * codec.unit_weight[unit]))
                .sum();
            let expected = digits.map(|sum| sum + ((state >> codec.flag_shift) & 0b11));
            assert_eq!(codec.dense_key(state), expected, "state {state:#x}");
        }
        assert_eq!(codec.dense_key(1 << codec.state_bits), None);
    }

    #[test]
    fn the_key_memo_answers_as_the_codec_whatever_the_order_of_the_questions() {
        let (codec, _) = codec();
        let mut memo = DenseKeyMemo::default();
        let states = [0u32, 1 << 6, 0b11 << 6, 1 << 16, 1 << 6, 0, 1 << 30, 1 << 16, 1 << 16, 0b11 << 6, 5];
        for (index, state) in states.iter().cycle().take(200).enumerate() {
            let state = state ^ ((index as u32 % 7) << 2);
            assert_eq!(memo.key(&codec, state), codec.dense_key(state), "state {state:#x}");
        }
    }

    #[test]
    fn dense_keys_agree_with_the_profile() {
        let (codec, profile) = codec();
        for index in (0..profile.dense_state_count()).step_by(7) {
            let state = profile.state_of_dense_index(index);
            assert_eq!(codec.dense_key(state), Some(index as u32));
        }
    }

    #[test]
    fn the_hamming_one_keys_are_what_the_closed_form_visits_for_every_key() {
        let (codec, profile) = codec();
        let mut keys = [0u32; 32];
        for key in 0..profile.dense_state_count() as u32 {
            let state = profile.state_of_dense_index(key as usize);
            let mut visited = Vec::new();
            codec.for_each_hamming_neighbour(state, 1, &mut |_, neighbour| visited.push(neighbour));
            let count = codec.hamming_one_keys(state, key, &mut keys);
            assert_eq!(&keys[..count], visited.as_slice(), "key {key}");
        }
    }

    #[test]
    fn hamming_one_neighbours_of_a_state_computed_by_hand() {
        let (codec, _) = codec();
        // Unit 3 reads near (bit 6), BUMP on (bit 16). One-bit flips that stay reachable:
        // unit 3 near off (1); unit 3 far on would make near+far: unreachable; each of the other
        // seven units gains near or far (14); BUMP off, STUCK on (2). 17 in all.
        let state = (1 << 6) | (1 << 16);
        let mut neighbours = Vec::new();
        codec.for_each_hamming_neighbour(state, 1, &mut |neighbour, key| {
            assert_eq!(codec.dense_key(neighbour), Some(key));
            neighbours.push(neighbour);
        });
        assert_eq!(neighbours.len(), 17);
        assert!(neighbours.contains(&(1 << 16)));
        assert!(neighbours.contains(&((1 << 6) | (1 << 17) | (1 << 16))));
        // The general enumeration agrees with the closed form at radius 1.
        let mut general = Vec::new();
        codec.combinations(state, 0, 0, 1, &mut [0; 32], &mut |neighbour, _| general.push(neighbour));
        general.sort_unstable();
        neighbours.sort_unstable();
        assert_eq!(general, neighbours);
    }

    #[test]
    fn weighted_neighbours_are_those_a_scan_of_every_pair_finds() {
        let (codec, _) = codec();
        let weights = [5, 5, 2, 1];
        for radius in [0, 1, 2, 3, 5] {
            let found = codec.weighted_neighbours(radius, weights);
            let count = 1u32 << codec.reduced_bit_count();
            for code in 0..count {
                let scanned: Vec<u32> = (0..count)
                    .filter(|other| *other != code)
                    .filter(|other| {
                        let differing = code ^ other;
                        let distance: u32 = (0..codec.reduced_bit_count())
                            .filter(|bit| differing & (1 << bit) != 0)
                            .map(|bit| match codec.reduced[bit].1 {
                                BitClass::Bump => weights[0],
                                BitClass::Stuck => weights[1],
                                BitClass::Near => weights[2],
                                BitClass::Other => weights[3],
                            })
                            .sum();
                        distance <= radius
                    })
                    .collect();
                assert_eq!(found[code as usize], scanned, "code {code} radius {radius}");
            }
        }
    }

    #[test]
    fn weighted_neighbours_never_cross_bump_or_stuck() {
        let (codec, _) = codec();
        let neighbours = codec.weighted_neighbours(2, [5, 5, 2, 1]);
        assert_eq!(codec.reduced_bit_count(), 9);
        // From code 0: flip any one NEAR bit (4 ways), any one or two of the 3 far bits (3 + 3).
        assert_eq!(neighbours[0].len(), 4 + 3 + 3);
        let bump = 1 << 7;
        assert!(neighbours
            .iter()
            .enumerate()
            .all(|(code, list)| list.iter().all(|other| (*other ^ code as u32) & (bump | bump << 1) == 0)));
    }
}
