//! Readings: modelling choices the papers leave open, each applied to every experiment of a
//! study (`studies/readings.toml`), so that one run shows which published conclusions survive
//! every reading.

use crate::embedded::Origin;
use serde::Deserialize;
use std::collections::BTreeMap;
use subsume_runtime::run::experiment::override_key;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReadingsFile {
    readings: Vec<Reading>,
}

/// One reading: overrides for every experiment and maps to swap.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Reading {
    pub id: String,
    pub label: String,
    /// Why this reading is worth running, in a sentence.
    pub argument: String,
    #[serde(default)]
    pub set: Vec<String>,
    /// World paths as the study files write them, to the map that replaces each.
    #[serde(default)]
    pub worlds: BTreeMap<String, String>,
}

impl Reading {
    /// The reading that changes nothing: what a study file says.
    pub fn as_written() -> Reading {
        Reading {
            id: "default".into(),
            label: "defaults".into(),
            argument: String::new(),
            set: Vec::new(),
            worlds: BTreeMap::new(),
        }
    }

    pub fn is_default(&self) -> bool {
        self.set.is_empty() && self.worlds.is_empty()
    }

    /// The name of the study file `study` run under this reading: `study` itself for the
    /// default, `study@READING` otherwise, so that no two readings' runs share a name.
    pub fn study_name(&self, study: &str) -> String {
        if self.is_default() {
            study.to_string()
        } else {
            format!("{study}@{}", self.id)
        }
    }

    /// The overrides this reading adds to an experiment: its learner ones only where the
    /// architecture learns, and none for a key the experiment sets itself (an experiment that
    /// fixes a reading on purpose, as a sensitivity experiment does, keeps it).
    pub fn overrides_for<'a>(&'a self, learns: bool, own: &'a [String]) -> impl Iterator<Item = &'a String> {
        self.set.iter().filter(move |text| {
            (learns || !text.starts_with("learner."))
                && !own.iter().any(|mine| override_key(mine) == override_key(text))
        })
    }
}

/// Reads the readings file: ids unique and usable in file names, the first one the default.
pub fn load_readings(origin: &Origin, text: &str) -> Result<Vec<Reading>, String> {
    let name = origin.describe();
    let parsed: ReadingsFile = toml::from_str(text).map_err(|error| format!("{name}: {}", error.message()))?;
    let mut problems = Vec::new();
    for (index, reading) in parsed.readings.iter().enumerate() {
        if reading.id.is_empty() || !reading.id.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            problems.push(format!("readings[{index}].id `{}` must be letters, digits, `-` or `_`", reading.id));
        }
        if parsed.readings[..index].iter().any(|earlier| earlier.id == reading.id) {
            problems.push(format!("readings[{index}].id `{}` is used twice", reading.id));
        }
    }
    match parsed.readings.first() {
        Some(first) if first.is_default() => {}
        _ => problems.push("the first reading must be the default one, with no `set` and no `worlds`".into()),
    }
    if problems.is_empty() {
        Ok(parsed.readings)
    } else {
        Err(format!("{name} is not a valid readings file:\n  {}", problems.join("\n  ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn origin() -> Origin {
        Origin::Builtin("readings.toml".into())
    }

    #[test]
    fn the_shipped_readings_load_with_the_default_first() {
        let text = include_str!("../../studies/readings.toml");
        let readings = load_readings(&origin(), text).unwrap();
        assert!(readings[0].is_default());
        assert!(readings.len() >= 6);
        assert!(readings.iter().skip(1).all(|reading| !reading.is_default()));
    }

    #[test]
    fn bad_readings_are_refused_with_every_problem() {
        let text = "[[readings]]\nid = \"carried\"\nlabel = \"l\"\nargument = \"a\"\nset = [\"world.contact.model=carried\"]\n\
                    [[readings]]\nid = \"carried\"\nlabel = \"l\"\nargument = \"a\"\n\
                    [[readings]]\nid = \"../up\"\nlabel = \"l\"\nargument = \"a\"\n";
        let error = load_readings(&origin(), text).unwrap_err();
        assert!(
            error.contains("used twice") && error.contains("`../up`") && error.contains("first reading"),
            "{error}"
        );
        let error = load_readings(&origin(), "[[readings]]\nid = \"x\"\nlabel = \"l\"\n").unwrap_err();
        assert!(error.contains("argument"), "{error}");
    }

    #[test]
    fn learner_overrides_reach_only_learning_architectures() {
        let reading = Reading {
            id: "r".into(),
            label: "r".into(),
            argument: "a".into(),
            set: vec!["learner.spread=all".into(), "world.contact.model=carried".into()],
            worlds: BTreeMap::new(),
        };
        assert_eq!(reading.overrides_for(true, &[]).count(), 2);
        assert_eq!(reading.overrides_for(false, &[]).collect::<Vec<_>>(), vec!["world.contact.model=carried"]);
        let own = vec!["learner.spread = existing".to_string()];
        assert_eq!(reading.overrides_for(true, &own).collect::<Vec<_>>(), vec!["world.contact.model=carried"]);
    }
}
