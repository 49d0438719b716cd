//! Table files: the learned tables of an architecture's behaviors, versioned, with the state
//! encoding and behaviors they belong to, so that they are never loaded into the wrong robot.

use crate::agent::{Agent, Controller};
use crate::learner::{Cluster, Keying, Model};
use crate::table::QTable;
use serde::{Deserialize, Serialize};

pub const TABLES_FORMAT: &str = "subsume-tables";
pub const TABLES_VERSION: u32 = 1;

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
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviorTables {
    pub name: String,
    /// `dense-states`, `reduced-9` (weighted Hamming) or `clusters`.
    pub encoding: String,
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

fn encoding_of(model: &Model) -> String {
    match model {
        Model::Table { keying: Keying::Dense { .. }, .. } => "dense-states".into(),
        Model::Table { keying: Keying::Reduced { neighbours }, .. } => {
            format!("reduced-{}", neighbours.len().trailing_zeros())
        }
        Model::Clusters(_) => "clusters".into(),
    }
}

impl TablesFile {
    /// The tables of every learning behavior of an agent.
    pub fn from_agent(agent: &Agent, robot: &str, state_bits: &[String]) -> TablesFile {
        let behaviors = agent
            .learned_behaviors()
            .map(|(index, learner)| {
                let name = agent.behaviors[index].name.clone();
                let encoding = encoding_of(&learner.model);
                match &learner.model {
                    Model::Table { table, .. } => BehaviorTables {
                        name,
                        encoding,
                        actions: table.actions(),
                        rows: table.nonzero_rows(),
                        clusters: Vec::new(),
                    },
                    Model::Clusters(clustering) => BehaviorTables {
                        name,
                        encoding,
                        actions: clustering.clusters.len(),
                        rows: Vec::new(),
                        clusters: clustering
                            .clusters
                            .iter()
                            .map(|per_action| {
                                per_action
                                    .iter()
                                    .map(|cluster| ClusterRecord {
                                        probabilities: cluster.probabilities.clone(),
                                        value: cluster.value,
                                        count: cluster.count,
                                    })
                                    .collect()
                            })
                            .collect(),
                    },
                }
            })
            .collect();
        TablesFile {
            format: TABLES_FORMAT.into(),
            version: TABLES_VERSION,
            architecture: agent.architecture.clone(),
            robot: robot.into(),
            state_bits: state_bits.to_vec(),
            behaviors,
        }
    }

    /// Reads a table file, with a clear message for another format, a newer version, or a
    /// corrupt or truncated file.
    pub fn from_json(origin: &str, text: &str) -> Result<TablesFile, String> {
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
            Some(_) => {}
            None => return Err(format!("{origin}: field `version` is missing or not a number")),
        }
        serde_json::from_value(header).map_err(|error| format!("{origin}: {error}"))
    }

    /// Checks that these tables belong to `agent`: the same robot encoding, the same learning
    /// behaviors in the same order, each with the same kind of table. Learner rates may differ.
    pub fn check_fits(&self, agent: &Agent, robot: &str, state_bits: &[String], origin: &str) -> Result<(), String> {
        if self.robot != robot || self.state_bits != state_bits {
            return Err(format!(
                "{origin}: these tables are for robot `{}` with another state encoding; the architecture uses `{robot}`",
                self.robot
            ));
        }
        let expected: Vec<(String, String)> = agent
            .learned_behaviors()
            .map(|(index, learner)| (agent.behaviors[index].name.clone(), encoding_of(&learner.model)))
            .collect();
        let found: Vec<(String, String)> =
            self.behaviors.iter().map(|behavior| (behavior.name.clone(), behavior.encoding.clone())).collect();
        if expected != found {
            let describe = |list: &[(String, String)]| {
                list.iter().map(|(name, encoding)| format!("{name} ({encoding})")).collect::<Vec<_>>().join(", ")
            };
            return Err(format!(
                "{origin}: these tables hold behaviors [{}] but architecture `{}` learns [{}]",
                describe(&found),
                agent.architecture,
                describe(&expected)
            ));
        }
        for behavior in &self.behaviors {
            if behavior.actions != agent.actions {
                return Err(format!(
                    "{origin}: behavior `{}` has {} actions, not {}",
                    behavior.name, behavior.actions, agent.actions
                ));
            }
            let keys = match behavior.encoding.strip_prefix("reduced-") {
                Some(bits) => 1u64 << bits.parse::<u32>().unwrap_or(0).min(30),
                None => agent.codec.dense_states as u64,
            };
            let bad_row = |(key, row): &(u32, Vec<f32>)| {
                u64::from(*key) >= keys || row.len() != behavior.actions || row.iter().any(|value| !value.is_finite())
            };
            if behavior.rows.iter().any(bad_row) {
                return Err(format!("{origin}: behavior `{}` has a malformed row", behavior.name));
            }
            let bad_cluster = |record: &ClusterRecord| {
                record.probabilities.len() != state_bits.len()
                    || !record.value.is_finite()
                    || !(record.count.is_finite() && record.count > 0.0)
                    || record.probabilities.iter().any(|p| !(0.0..=1.0).contains(p))
            };
            if behavior.clusters.len() > behavior.actions || behavior.clusters.iter().flatten().any(bad_cluster) {
                return Err(format!("{origin}: behavior `{}` has a malformed cluster", behavior.name));
            }
        }
        Ok(())
    }

    /// Replaces the agent's tables with these (already checked with `check_fits`).
    pub fn load_into(&self, agent: &mut Agent) {
        let mut stored = self.behaviors.iter();
        for behavior in agent.behaviors.iter_mut() {
            let Controller::Learned(learner) = &mut behavior.controller else { continue };
            let Some(tables) = stored.next() else { return };
            match &mut learner.model {
                Model::Table { table, .. } => {
                    load_table(table, tables);
                    for (key, _) in &tables.rows {
                        learner.mark_updated(*key);
                    }
                }
                Model::Clusters(clustering) => {
                    for (action, records) in tables.clusters.iter().enumerate().take(clustering.clusters.len()) {
                        clustering.clusters[action] = records
                            .iter()
                            .map(|record| Cluster {
                                probabilities: record.probabilities.clone(),
                                value: record.value,
                                count: record.count,
                            })
                            .collect();
                    }
                }
            }
        }
    }
}

fn load_table(table: &mut QTable, tables: &BehaviorTables) {
    table.zero();
    for (key, row) in &tables.rows {
        for (action, value) in row.iter().enumerate() {
            table.load(*key, action, *value);
        }
    }
}
