//! Table files: the learned tables of an architecture's behaviors, versioned, with the state
//! encoding and behaviors they belong to, so that they are never loaded into the wrong robot.

use crate::learn::clustering::{Cluster, MAX_CLUSTERS};
use crate::learn::codec::StateCodec;
use crate::learn::learner::{LearnedValues, TableEncoding};
use crate::run::agent::Agent;
use crate::run::experiment::UnsignedTables;
use serde::{Deserialize, Serialize};
use subsume_dsl::plan::{Control, Plan};

pub(crate) const TABLES_FORMAT: &str = "subsume-tables";
/// Version 2 added `checksum`; version 1 files (without one) load only when asked
/// ([`UnsignedTables::Load`]).
pub(crate) const TABLES_VERSION: u32 = 2;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TablesFile {
    pub format: String,
    pub version: u32,
    pub architecture: String,
    pub robot: String,
    /// The raw state bits, by name, in the order the keys encode them.
    pub state_bits: Vec<String>,
    pub behaviors: Vec<BehaviorTables>,
    /// CRC-32 of the file's content without this field, so that a changed value (a flipped
    /// bit on disk, a hand edit) is refused rather than loaded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checksum: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviorTables {
    pub name: String,
    /// `dense-states`, `reduced-9` (weighted Hamming) or `clusters`.
    pub encoding: TableEncoding,
    pub actions: usize,
    /// Non-zero rows: key and one value per action.
    #[serde(default)]
    pub rows: Vec<(u32, Vec<f32>)>,
    /// Per action, the clusters (`clusters` encoding only).
    #[serde(default)]
    pub clusters: Vec<Vec<ClusterRecord>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusterRecord {
    pub probabilities: Vec<f32>,
    pub value: f32,
    pub count: f32,
}

/// What a set of tables must match to be loaded: the robot's state encoding, the action
/// count, and the learning behaviors in plan order, each with its table encoding. Computed from
/// a plan without building any learner, and from a table file without loading it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableLayout {
    pub(crate) architecture: String,
    pub(crate) robot: String,
    pub(crate) state_bits: Vec<String>,
    pub(crate) actions: usize,
    pub(crate) behaviors: Vec<(String, TableEncoding)>,
}

impl TableLayout {
    pub(crate) fn of_plan(plan: &Plan, codec: &StateCodec) -> TableLayout {
        let behaviors = plan
            .behaviors
            .iter()
            .filter_map(|behavior| match &behavior.control {
                Control::Learned(settings) => {
                    Some((behavior.name.clone(), TableEncoding::for_settings(settings, codec)))
                }
                _ => None,
            })
            .collect();
        TableLayout {
            architecture: plan.architecture.clone(),
            robot: plan.robot.clone(),
            state_bits: plan.state_bits.clone(),
            actions: plan.actions.len(),
            behaviors,
        }
    }

    /// Checks that tables laid out as `tables` can be loaded into a run laid out as `self`:
    /// the same robot encoding, the same learning behaviors in the same order, each with the
    /// same kind of table and as many actions. Learner rates may differ.
    pub(crate) fn check_accepts(&self, tables: &TableLayout, origin: &str) -> Result<(), String> {
        if tables.robot != self.robot || tables.state_bits != self.state_bits {
            let first_difference = tables
                .state_bits
                .iter()
                .zip(&self.state_bits)
                .position(|(theirs, ours)| theirs != ours)
                .map(|bit| {
                    format!(
                        "; state bit {bit} is `{}` in the tables and `{}` here",
                        tables.state_bits[bit], self.state_bits[bit]
                    )
                })
                .unwrap_or_default();
            return Err(format!(
                "{origin}: these tables were learned with robot `{}`'s encoding of {} state bits, but architecture \
                 `{}` runs robot `{}` with {} state bits{first_difference}; learn the tables again with this robot",
                tables.robot,
                tables.state_bits.len(),
                self.architecture,
                self.robot,
                self.state_bits.len()
            ));
        }
        if tables.behaviors != self.behaviors {
            let describe = |list: &[(String, TableEncoding)]| {
                list.iter().map(|(name, encoding)| format!("{name} ({encoding})")).collect::<Vec<_>>().join(", ")
            };
            return Err(format!(
                "{origin}: these tables hold behaviors [{}] but architecture `{}` learns [{}]",
                describe(&tables.behaviors),
                self.architecture,
                describe(&self.behaviors)
            ));
        }
        if !tables.behaviors.is_empty() && tables.actions != self.actions {
            return Err(format!("{origin}: these tables have {} actions, not {}", tables.actions, self.actions));
        }
        Ok(())
    }
}

impl TablesFile {
    /// The tables of every learning behavior of an agent.
    pub(crate) fn from_agent(agent: &Agent) -> TablesFile {
        let actions = agent.action_count();
        let behaviors = agent
            .learners()
            .map(|(name, learner)| {
                let (rows, clusters) = match learner.export() {
                    LearnedValues::Rows(rows) => (rows, Vec::new()),
                    LearnedValues::Clusters(per_action) => (
                        Vec::new(),
                        per_action
                            .into_iter()
                            .map(|clusters| {
                                clusters
                                    .into_iter()
                                    .map(|cluster| ClusterRecord {
                                        probabilities: cluster.probabilities,
                                        value: cluster.value,
                                        count: cluster.count,
                                    })
                                    .collect()
                            })
                            .collect(),
                    ),
                };
                BehaviorTables { name: name.to_string(), encoding: learner.encoding(), actions, rows, clusters }
            })
            .collect();
        TablesFile {
            format: TABLES_FORMAT.into(),
            version: TABLES_VERSION,
            architecture: agent.architecture.clone(),
            robot: agent.robot.clone(),
            state_bits: agent.state_bits.clone(),
            behaviors,
            checksum: None,
        }
    }

    /// The file's text: pretty JSON with the checksum of its content. Tables kept in memory
    /// (a study's, for its transfer experiments) are never checksummed; only what is written.
    pub fn to_json(&self) -> Result<String, String> {
        let signed = TablesFile { checksum: Some(self.content_checksum()), ..self.clone() };
        serde_json::to_string_pretty(&signed).map(|text| text + "\n").map_err(|error| error.to_string())
    }

    /// The checksum of everything but the checksum itself: CRC-32 of the compact JSON, which
    /// serde writes the same way for the same values (floats print as their shortest
    /// round-trip form).
    fn content_checksum(&self) -> String {
        let unsigned = TablesFile { checksum: None, ..self.clone() };
        let text = serde_json::to_string(&unsigned).unwrap_or_default();
        format!("crc32:{:08x}", crc32fast::hash(text.as_bytes()))
    }

    /// Reads a table file, with a clear message for another format, a newer version, or a
    /// corrupt or truncated file.
    pub fn from_json(origin: &str, text: &str, unsigned: UnsignedTables) -> Result<TablesFile, String> {
        let header: serde_json::Value = serde_json::from_str(text)
            .map_err(|error| format!("{origin}: not a readable table file (corrupt or truncated?): {error}"))?;
        match header.get("format").and_then(|format| format.as_str()) {
            Some(TABLES_FORMAT) => {}
            _ => return Err(format!("{origin}: not a subsume table file (field `format` is not `{TABLES_FORMAT}`)")),
        }
        match header.get("version").and_then(|version| version.as_u64()) {
            Some(version) if version > u64::from(TABLES_VERSION) => {
                return Err(format!(
                    "{origin}: table format version {version} is newer than this subsume reads ({TABLES_VERSION}); \
                     upgrade subsume"
                ))
            }
            Some(0) => {
                return Err(format!(
                    "{origin}: table format version 0 does not exist (this subsume writes {TABLES_VERSION})"
                ))
            }
            Some(_) => {}
            None => return Err(format!("{origin}: field `version` is missing or not a number")),
        }
        let tables: TablesFile = serde_json::from_value(header).map_err(|error| format!("{origin}: {error}"))?;
        if tables.version < 2 && unsigned == UnsignedTables::Refuse {
            return Err(format!(
                "{origin}: a version {} table file carries no checksum, so a damaged or edited value would load \
                 unnoticed; save the tables again with this subsume, or pass --allow-unsigned to load it as it is",
                tables.version
            ));
        }
        if tables.version >= 2 {
            let expected = tables.content_checksum();
            match &tables.checksum {
                None => {
                    return Err(format!("{origin}: field `checksum` is missing; the file is damaged or was edited"))
                }
                Some(found) if *found != expected => {
                    return Err(format!(
                        "{origin}: the checksum does not match the content ({found} written, {expected} computed); \
                         the file was damaged or edited after it was saved; save the tables again"
                    ))
                }
                Some(_) => {}
            }
        }
        Ok(tables)
    }

    /// How these tables are laid out, to compare with a run's [`TableLayout`].
    pub(crate) fn layout(&self) -> TableLayout {
        TableLayout {
            architecture: self.architecture.clone(),
            robot: self.robot.clone(),
            state_bits: self.state_bits.clone(),
            actions: self.behaviors.first().map_or(0, |behavior| behavior.actions),
            behaviors: self.behaviors.iter().map(|behavior| (behavior.name.clone(), behavior.encoding)).collect(),
        }
    }

    /// Checks that these tables fit a run laid out as `layout`, and that every row and cluster
    /// is well formed for it.
    pub(crate) fn check_fits(&self, layout: &TableLayout, codec: &StateCodec, origin: &str) -> Result<(), String> {
        layout.check_accepts(&self.layout(), origin)?;
        for behavior in &self.behaviors {
            if behavior.actions != layout.actions {
                return Err(format!(
                    "{origin}: behavior `{}` has {} actions, not {}",
                    behavior.name, behavior.actions, layout.actions
                ));
            }
            let keys = behavior.encoding.keys(codec).unwrap_or(0);
            let bad_row = |(key, row): &(u32, Vec<f32>)| {
                u64::from(*key) >= keys || row.len() != behavior.actions || row.iter().any(|value| !value.is_finite())
            };
            if behavior.rows.iter().any(bad_row) {
                return Err(format!("{origin}: behavior `{}` has a malformed row", behavior.name));
            }
            let bad_cluster = |record: &ClusterRecord| {
                record.probabilities.len() != layout.state_bits.len()
                    || !record.value.is_finite()
                    || !(record.count.is_finite() && record.count > 0.0)
                    || record.probabilities.iter().any(|p| !(0.0..=1.0).contains(p))
            };
            if behavior.clusters.len() > behavior.actions || behavior.clusters.iter().flatten().any(bad_cluster) {
                return Err(format!("{origin}: behavior `{}` has a malformed cluster", behavior.name));
            }
            if let Some(many) = behavior.clusters.iter().map(Vec::len).find(|count| *count > MAX_CLUSTERS) {
                return Err(format!(
                    "{origin}: behavior `{}` has {many} clusters for one action; a learner keeps at most {MAX_CLUSTERS}",
                    behavior.name
                ));
            }
            let mut keys: Vec<u32> = behavior.rows.iter().map(|(key, _)| *key).collect();
            keys.sort_unstable();
            if keys.windows(2).any(|pair| pair[0] == pair[1]) {
                return Err(format!("{origin}: behavior `{}` lists one state's row twice", behavior.name));
            }
        }
        Ok(())
    }

    /// Replaces the agent's tables with these (already checked with `check_fits`).
    pub(crate) fn load_into(&self, agent: &mut Agent) {
        for ((_, learner), tables) in agent.learners_mut().zip(&self.behaviors) {
            let values = match tables.encoding {
                TableEncoding::Clusters => LearnedValues::Clusters(
                    tables
                        .clusters
                        .iter()
                        .map(|records| {
                            records
                                .iter()
                                .map(|record| Cluster::new(record.probabilities.clone(), record.value, record.count))
                                .collect()
                        })
                        .collect(),
                ),
                TableEncoding::DenseStates | TableEncoding::Reduced { .. } => LearnedValues::Rows(tables.rows.clone()),
            };
            learner.import(&values);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(robot: &str, bits: &[&str]) -> TableLayout {
        TableLayout {
            architecture: "a".into(),
            robot: robot.into(),
            state_bits: bits.iter().map(|bit| bit.to_string()).collect(),
            actions: 5,
            behaviors: Vec::new(),
        }
    }

    #[test]
    fn another_state_encoding_is_described_by_its_first_difference() {
        let ours = layout("obelix", &["s0.near", "s0.far", "bump", "stuck"]);
        let theirs = layout("obelix", &["s0.near", "s0.mid", "s0.far", "bump", "stuck"]);
        let message = ours.check_accepts(&theirs, "t.json").unwrap_err();
        assert!(message.contains("5 state bits"), "{message}");
        assert!(message.contains("with 4 state bits"), "{message}");
        assert!(message.contains("state bit 1 is `s0.mid` in the tables and `s0.far` here"), "{message}");
        assert!(ours.check_accepts(&ours.clone(), "t.json").is_ok());
    }
}
