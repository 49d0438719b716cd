//! Robot profiles: a robot's sensors, actions and state encoding, shipped as data files.
//!
//! The compiler checks names against a profile, the simulator reads its geometry and the
//! learner its state encoding. A profile is plain data; nothing here knows the language.

use crate::file_problems::{written_number, FieldProblem, FileProblems};
use crate::source::SourceFile;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The profiles compiled into the binary, so that `subsume` works from any directory.
pub const BUILTIN_PROFILES: &[(&str, &str)] = &[("obelix", include_str!("../../robots/obelix.toml"))];

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotProfile {
    pub name: String,
    pub body: Body,
    pub forward_action: String,
    pub actions: Vec<Action>,
    pub sonar: Sonar,
    pub bump: Bump,
    /// When STUCK goes off again; `[stuck] rule = "last_move"` when absent.
    #[serde(default)]
    pub stuck: Stuck,
    pub reduced_bits: Vec<ReducedBit>,
}

/// The `[stuck]` section: what STUCK reports.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stuck {
    pub rule: StuckRule,
}

/// STUCK is [MC91]'s forward-motor current over a threshold. The studies do not say what it
/// reads after a turn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StuckRule {
    /// chosen (the default): STUCK says whether the latest move was a blocked forward move, so a
    /// turn clears it. A turn in place draws no forward current, so the sensor goes quiet. Under
    /// this rule UNWEDGE's "+1 if not forward and not stuck" is earned by any turn.
    #[default]
    LastMove,
    /// STUCK stays on through turns until a forward move succeeds: the robot "remembers" being
    /// wedged, and UNWEDGE is rewarded only for turns that lead to a free forward move.
    UntilForward,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    pub radius_in: f64,
}

/// One action: a straight move of `forward_in` inches or a turn in place of `turn_deg`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Action {
    pub name: String,
    #[serde(default)]
    pub forward_in: f64,
    #[serde(default)]
    pub turn_deg: f64,
}

impl Action {
    /// The move in words: "straight ahead 12 in", "turn left 22.5 deg in place".
    pub fn motion(&self) -> String {
        let number = crate::file_problems::written_number;
        match (self.forward_in, self.turn_deg) {
            (forward, turn) if forward > 0.0 && turn != 0.0 => {
                format!("{} in forward, then turn {} deg", number(forward), number(turn))
            }
            (forward, _) if forward > 0.0 => format!("straight ahead {} in", number(forward)),
            (_, turn) if turn > 0.0 => format!("turn left {} deg in place", number(turn)),
            (_, turn) => format!("turn right {} deg in place", number(-turn)),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sonar {
    pub cone_deg: f64,
    pub closer_reads_first_bin: bool,
    pub bins: Vec<SonarBin>,
    pub units: Vec<SonarUnit>,
    pub groups: std::collections::BTreeMap<String, Vec<usize>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarBin {
    pub name: String,
    pub min_in: f64,
    pub max_in: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarUnit {
    pub mount_deg: f64,
    pub facing_deg: f64,
}

impl SonarBin {
    /// The bin in words: "an echo from 0 to 18 in".
    pub fn range(&self) -> String {
        let number = crate::file_problems::written_number;
        format!("an echo from {} to {} in", number(self.min_in), number(self.max_in))
    }
}

impl SonarUnit {
    /// Where the unit sits in words: "on the rim at 90 deg, looking 90 deg from the heading".
    pub fn placement(&self) -> String {
        let number = crate::file_problems::written_number;
        format!(
            "on the rim at {} deg, looking {} deg from the heading",
            number(self.mount_deg),
            number(self.facing_deg)
        )
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bump {
    pub range_in: f64,
    pub half_angle_deg: f64,
}

/// One bit of the reduced state used by weighted Hamming generalisation: the OR of raw bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReducedBit {
    pub name: String,
    pub class: BitClass,
    pub bits: Vec<String>,
}

/// The weight class of a reduced bit ([MC91]: BUMP and STUCK 5, NEAR 2, the rest 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BitClass {
    Bump,
    Stuck,
    Near,
    Other,
}

/// The most state bits a table key can hold (it is a `u32`, and bit sets are `u32` masks).
pub const MAX_STATE_BITS: usize = 30;

/// The most reachable states a profile may have: a dense table of five actions is then 20 MB.
pub const MAX_DENSE_STATES: usize = 1 << 20;

/// The most reduced bits for weighted Hamming: 4,096 codes, whose neighbour lists are built
/// by comparing every pair.
pub const MAX_REDUCED_BITS: usize = 12;

/// The longest length a profile may give, inches (a sonar's reach, a forward move).
pub const MAX_LENGTH_IN: f64 = 10_000.0;

impl RobotProfile {
    /// Reads and checks a profile, gathering every problem. `origin` names the file in errors.
    pub fn from_toml(origin: &str, text: &str) -> Result<RobotProfile, FileProblems> {
        let source = SourceFile::new(origin, text);
        let profile: RobotProfile = toml::from_str(text)
            .map_err(|error| FileProblems::from_toml_error(source.clone(), &error, &str::to_string))?;
        let problems = profile.check();
        if problems.is_empty() {
            Ok(profile)
        } else {
            Err(FileProblems::new(source, problems))
        }
    }

    /// Checks a profile given as a TOML document (a profile with `--set robot.KEY=VALUE`
    /// edits applied). `origin` names it in errors, which name fields only.
    pub fn from_document(origin: &str, document: toml::Table) -> Result<RobotProfile, FileProblems> {
        let source = SourceFile::new(origin, "");
        let profile: RobotProfile = document
            .try_into()
            .map_err(|error: toml::de::Error| FileProblems::from_toml_error(source.clone(), &error, &str::to_string))?;
        let problems = profile.check();
        if problems.is_empty() {
            Ok(profile)
        } else {
            Err(FileProblems::new(source, problems))
        }
    }

    /// Every problem of a parsed profile: the numbers one by one, then the structure they
    /// make. The state-space checks run only on a sound structure, since they count with it.
    fn check(&self) -> Vec<FieldProblem> {
        let mut problems = Vec::new();
        // Every number is used as an f32: it must be finite there, and inside a range that keeps
        // the geometry meaningful.
        let mut bounded = |field: String, value: f64, low: f64, high: f64| {
            if !(value.is_finite() && (value as f32).is_finite() && value >= low && value <= high) {
                problems.push(FieldProblem::new(
                    field,
                    format!("expected a number from {low} to {high}, found {}", written_number(value)),
                ));
            }
        };
        bounded("body.radius_in".into(), self.body.radius_in, 1e-3, MAX_LENGTH_IN);
        bounded("sonar.cone_deg".into(), self.sonar.cone_deg, 1e-3, 179.0);
        bounded("bump.range_in".into(), self.bump.range_in, 1e-3, MAX_LENGTH_IN);
        bounded("bump.half_angle_deg".into(), self.bump.half_angle_deg, 1e-3, 90.0);
        for (index, action) in self.actions.iter().enumerate() {
            bounded(format!("actions[{index}].forward_in"), action.forward_in, 0.0, MAX_LENGTH_IN);
            bounded(format!("actions[{index}].turn_deg"), action.turn_deg, -360.0, 360.0);
        }
        for (index, unit) in self.sonar.units.iter().enumerate() {
            bounded(format!("sonar.units[{index}].mount_deg"), unit.mount_deg, -360.0, 360.0);
            bounded(format!("sonar.units[{index}].facing_deg"), unit.facing_deg, -360.0, 360.0);
        }
        for (index, bin) in self.sonar.bins.iter().enumerate() {
            bounded(format!("sonar.bins[{index}].min_in"), bin.min_in, 0.0, MAX_LENGTH_IN);
            bounded(format!("sonar.bins[{index}].max_in"), bin.max_in, 0.0, MAX_LENGTH_IN);
        }
        let mut fail = |field: &str, message: String| problems.push(FieldProblem::new(field, message));
        if self.actions.is_empty() || self.actions.len() > 8 {
            fail("actions", format!("expected 1 to 8 actions, found {}", self.actions.len()));
        }
        for (index, action) in self.actions.iter().enumerate() {
            if let Some(first) = self.actions[..index].iter().position(|earlier| earlier.name == action.name) {
                fail(
                    &format!("actions[{index}].name"),
                    format!("`{}` already names actions[{first}]; give every action its own name", action.name),
                );
            }
        }
        match self.action_index(&self.forward_action) {
            None => {
                let names: Vec<&str> = self.actions.iter().map(|action| action.name.as_str()).collect();
                fail(
                    "forward_action",
                    format!("`{}` is not one of the actions ({})", self.forward_action, names.join(", ")),
                );
            }
            // `forward` in the rewards and the distance travelled mean this action: it must go
            // straight ahead.
            Some(index) if !(self.actions[index].forward_in > 0.0 && self.actions[index].turn_deg == 0.0) => {
                let action = &self.actions[index];
                fail(
                    "forward_action",
                    format!(
                        "`{}` {}, but the forward action must move straight ahead (forward_in > 0, turn_deg = 0)",
                        action.name,
                        action.motion()
                    ),
                );
            }
            Some(_) => {}
        }
        if self.sonar.units.is_empty() {
            fail("sonar.units", "list at least one sonar unit".into());
        }
        if self.sonar.bins.is_empty() || self.sonar.bins.len() > 8 {
            fail("sonar.bins", format!("expected 1 to 8 bins, found {}", self.sonar.bins.len()));
        }
        let mut previous_max = 0.0;
        for (index, bin) in self.sonar.bins.iter().enumerate() {
            if !(bin.min_in >= previous_max && bin.max_in > bin.min_in) {
                fail(
                    &format!("sonar.bins[{index}]"),
                    format!(
                        "a bin must start at or after the previous one's end ({previous_max} in) and have min_in < max_in"
                    ),
                );
            }
            previous_max = bin.max_in;
        }
        for (group, units) in &self.sonar.groups {
            if let Some(unit) = units.iter().find(|unit| **unit >= self.sonar.units.len()) {
                fail(
                    &format!("sonar.groups.{group}"),
                    format!(
                        "names unit {unit}, but there are {} units (0 to {})",
                        self.sonar.units.len(),
                        self.sonar.units.len().saturating_sub(1)
                    ),
                );
            }
        }
        if self.reduced_bits.len() > MAX_REDUCED_BITS {
            fail(
                "reduced_bits",
                format!("lists {} bits; weighted Hamming takes at most {MAX_REDUCED_BITS}", self.reduced_bits.len()),
            );
        }
        if !problems.is_empty() {
            return problems;
        }
        if self.dense_state_count_checked().is_none_or(|count| count > MAX_DENSE_STATES) {
            problems.push(FieldProblem::new(
                "sonar.units",
                format!(
                    "{} units of {} bins give more than {MAX_DENSE_STATES} reachable states; use fewer units or bins",
                    self.sonar.units.len(),
                    self.sonar.bins.len()
                ),
            ));
        } else if self.state_bit_count() > MAX_STATE_BITS {
            problems.push(FieldProblem::new(
                "sonar.units",
                format!(
                    "the profile has {} state bits; at most {MAX_STATE_BITS} fit a table key",
                    self.state_bit_count()
                ),
            ));
        }
        for (index, reduced) in self.reduced_bits.iter().enumerate() {
            for bit in &reduced.bits {
                if self.bit_index(bit).is_none() {
                    problems.push(FieldProblem::new(
                        format!("reduced_bits[{index}].bits"),
                        format!(
                            "`{bit}` is no state bit (they are `s0.{}` .. `bump`, `stuck`)",
                            self.sonar.bins[0].name
                        ),
                    ));
                }
            }
        }
        problems
    }

    /// Raw state bits: one per unit and bin (unit-major), then BUMP, then STUCK.
    pub fn state_bit_count(&self) -> usize {
        self.sonar.units.len() * self.sonar.bins.len() + 2
    }

    pub fn sonar_bit(&self, unit: usize, bin: usize) -> usize {
        unit * self.sonar.bins.len() + bin
    }

    pub fn bump_bit(&self) -> usize {
        self.sonar.units.len() * self.sonar.bins.len()
    }

    pub fn stuck_bit(&self) -> usize {
        self.bump_bit() + 1
    }

    /// The name of raw state bit `index`: `s3.near`, `bump`, `stuck`.
    pub fn bit_name(&self, index: usize) -> String {
        let bins = self.sonar.bins.len();
        if index == self.bump_bit() {
            "bump".into()
        } else if index == self.stuck_bit() {
            "stuck".into()
        } else {
            format!("s{}.{}", index / bins, self.sonar.bins[index % bins].name)
        }
    }

    pub fn bit_index(&self, name: &str) -> Option<usize> {
        (0..self.state_bit_count()).find(|index| self.bit_name(*index) == name)
    }

    pub fn action_index(&self, name: &str) -> Option<usize> {
        self.actions.iter().position(|action| action.name == name)
    }

    pub fn forward_action_index(&self) -> usize {
        self.action_index(&self.forward_action).unwrap_or(0)
    }

    pub fn bin_index(&self, name: &str) -> Option<usize> {
        self.sonar.bins.iter().position(|bin| bin.name == name)
    }

    /// The raw bits of one bin over one sonar group, or `None` if either name is unknown.
    pub fn group_bits(&self, group: &str, bin: &str) -> Option<Vec<usize>> {
        let units = self.sonar.groups.get(group)?;
        let bin = self.bin_index(bin)?;
        Some(units.iter().map(|unit| self.sonar_bit(*unit, bin)).collect())
    }

    /// The number of reachable states: each unit reads one bin or none, BUMP and STUCK are free.
    /// For OBELIX, 3^8 x 2 x 2 = 26,244 ([M97]).
    pub fn dense_state_count(&self) -> usize {
        (self.sonar.bins.len() + 1).pow(self.sonar.units.len() as u32) * 4
    }

    /// The reachable state count, `None` when it overflows.
    fn dense_state_count_checked(&self) -> Option<usize> {
        u32::try_from(self.sonar.units.len())
            .ok()
            .and_then(|units| (self.sonar.bins.len() + 1).checked_pow(units))
            .and_then(|count| count.checked_mul(4))
    }

    /// The dense index of a reachable raw state, in mixed radix (unit readings, then flags);
    /// `None` when a unit has more than one bin bit on, which no sensor can produce.
    pub fn dense_index(&self, state: u32) -> Option<usize> {
        let bins = self.sonar.bins.len();
        let radix = bins + 1;
        let mut index = 0usize;
        for unit in (0..self.sonar.units.len()).rev() {
            let reading = (state >> (unit * bins)) & ((1 << bins) - 1);
            let digit = match reading.count_ones() {
                0 => 0,
                1 => reading.trailing_zeros() as usize + 1,
                _ => return None,
            };
            index = index * radix + digit;
        }
        let flags = ((state >> self.bump_bit()) & 0b11) as usize;
        Some(index * 4 + flags)
    }

    /// The raw state of a dense index: the inverse of `dense_index`.
    pub fn state_of_dense_index(&self, mut index: usize) -> u32 {
        let bins = self.sonar.bins.len();
        let radix = bins + 1;
        let mut state = ((index % 4) as u32) << self.bump_bit();
        index /= 4;
        for unit in 0..self.sonar.units.len() {
            let digit = index % radix;
            index /= radix;
            if digit > 0 {
                state |= 1 << (unit * bins + digit - 1);
            }
        }
        state
    }

    /// Whether a raw state is one the sensors can produce.
    pub fn is_reachable(&self, state: u32) -> bool {
        state >> self.state_bit_count() == 0 && self.dense_index(state).is_some()
    }
}

/// Finds robot profiles by name: first `NAME.toml` in each search directory, then the built-in
/// ones. Files on disk take precedence so that a user can edit a shipped profile.
#[derive(Debug, Clone, Default)]
pub struct ProfileLibrary {
    pub search_directories: Vec<PathBuf>,
}

impl ProfileLibrary {
    pub fn with_directories(directories: impl IntoIterator<Item = PathBuf>) -> ProfileLibrary {
        ProfileLibrary { search_directories: directories.into_iter().collect() }
    }

    /// The profiles an architecture file at `path` finds: `robots/` beside it, one level up
    /// from it (the shipped layout: `architectures/` and `robots/` side by side), and in the
    /// working directory, before the built-in ones.
    pub fn for_architecture(path: &Path) -> ProfileLibrary {
        let directory = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut directories =
            vec![directory.join("robots"), directory.join("..").join("robots"), PathBuf::from("robots")];
        directories.dedup();
        ProfileLibrary::with_directories(directories)
    }

    /// `Ok(None)` when no profile of that name exists anywhere; `Err` when one exists but is broken.
    pub fn find(&self, name: &str) -> Result<Option<RobotProfile>, FileProblems> {
        if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Ok(None);
        }
        for directory in &self.search_directories {
            let path = directory.join(format!("{name}.toml"));
            if path.is_file() {
                return load_profile_file(&path).map(Some);
            }
        }
        match BUILTIN_PROFILES.iter().find(|(builtin, _)| *builtin == name) {
            Some((builtin, text)) => RobotProfile::from_toml(&format!("<built-in {builtin}>"), text).map(Some),
            None => Ok(None),
        }
    }

    /// Every profile name this library can find, for suggestions.
    pub fn known_names(&self) -> Vec<String> {
        let mut names: Vec<String> = BUILTIN_PROFILES.iter().map(|(name, _)| name.to_string()).collect();
        for directory in &self.search_directories {
            if let Ok(entries) = std::fs::read_dir(directory) {
                for entry in entries.flatten() {
                    let path = entry.path();
                    if path.extension().is_some_and(|extension| extension == "toml") {
                        if let Some(stem) = path.file_stem().and_then(|stem| stem.to_str()) {
                            names.push(stem.to_string());
                        }
                    }
                }
            }
        }
        names.sort();
        names.dedup();
        names
    }
}

fn load_profile_file(path: &Path) -> Result<RobotProfile, FileProblems> {
    let origin = path.display().to_string();
    let text = crate::user_file::read_text(path)
        .map_err(|error| FileProblems::whole_file(&origin, format!("cannot read it: {error}")))?;
    RobotProfile::from_toml(&origin, &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obelix() -> RobotProfile {
        ProfileLibrary::default().find("obelix").unwrap().unwrap()
    }

    #[test]
    fn obelix_has_the_published_state_space() {
        let profile = obelix();
        assert_eq!(profile.state_bit_count(), 18);
        assert_eq!(profile.dense_state_count(), 26_244);
        assert_eq!(profile.bit_name(7), "s3.far");
        assert_eq!(profile.bit_index("stuck"), Some(17));
    }

    #[test]
    fn dense_index_round_trips_over_every_reachable_state() {
        let profile = obelix();
        for index in 0..profile.dense_state_count() {
            let state = profile.state_of_dense_index(index);
            assert_eq!(profile.dense_index(state), Some(index));
        }
        assert_eq!(profile.dense_index(0b11), None, "near and far on one unit is unreachable");
    }

    #[test]
    fn a_broken_profile_names_the_field() {
        let text = BUILTIN_PROFILES[0].1.replace("radius_in = 6.0", "radius_in = -6.0");
        let error = RobotProfile::from_toml("bad.toml", &text).unwrap_err();
        assert!(error.to_string().contains("body.radius_in"), "{error}");
        let text = BUILTIN_PROFILES[0].1.replace("cone_deg = 20.0", "cone_degrees = 20.0");
        let error = RobotProfile::from_toml("bad.toml", &text).unwrap_err();
        assert!(error.to_string().contains("cone_degrees"), "{error}");
    }
}
