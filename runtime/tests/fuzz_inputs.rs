//! Fuzzing every input kind the runtime reads: mutated world files, robot profiles, table files
//! and traces must give a result or an error, never a panic or a hang. Time-boxed by case counts
//! (a few seconds in all) so that it runs in every CI build.

mod common;

use common::{setup, shipped};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use subsume_dsl::robot::{ProfileLibrary, RobotProfile, BUILTIN_PROFILES};
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, TablesText, UnsignedTables};
use subsume_runtime::run::tables_file::TablesFile;
use subsume_runtime::run::trace::Trace;
use subsume_runtime::run::Experiment;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::world::World;

/// Tokens that a mutation splices in: the values and punctuation that stress checks most.
const TOKENS: &[&str] = &[
    "1e39",
    "-1e39",
    "nan",
    "inf",
    "-0.0",
    "0",
    "1e-50",
    "18446744073709551615",
    "-1",
    "\"random\"",
    "[",
    "]",
    "[1.0, 2.0, 3.0]",
    "{",
    "}",
    "=",
    ",",
    "\"",
    "\n",
    "[[obstacles]]\n",
    "[[boxes]]\n",
    "[generate]\n",
    "layout = \"per_run\"\n",
    "boxes = 100000\n",
    "[contact]\n",
    "model = \"slip\"\n",
    "friction = 1e39\n",
    "\u{feff}",
    "\r",
    "\0",
    "é",
    "true",
    "999999999",
];

/// A deterministic mutation of `text`: a few edits drawn from `seed`.
fn mutate(text: &str, seed: u64) -> String {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut bytes: Vec<u8> = text.as_bytes().to_vec();
    for _ in 0..rng.random_range(1..6) {
        if bytes.is_empty() {
            break;
        }
        let at = rng.random_range(0..bytes.len());
        match rng.random_range(0..5) {
            0 => bytes[at] = rng.random(),
            1 => {
                let end = (at + rng.random_range(1..40)).min(bytes.len());
                bytes.drain(at..end);
            }
            2 | 3 => {
                let token = TOKENS[rng.random_range(0..TOKENS.len())];
                bytes.splice(at..at, token.bytes());
            }
            _ => {
                // Replace a number's digits by a token, where the mutation lands on one.
                let end = (at..bytes.len()).find(|index| !bytes[*index].is_ascii_digit()).unwrap_or(bytes.len());
                let token = TOKENS[rng.random_range(0..TOKENS.len())];
                bytes.splice(at..end, token.bytes());
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn body() -> RobotBody {
    RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_worlds_load_or_are_refused(seed in any::<u64>(), which in 0usize..5) {
        let name = ["original", "original-calibrated", "cluttered", "sparse-generated", "cluttered-generated"][which];
        let text = mutate(&shipped(&format!("worlds/{name}.toml")), seed);
        if let Ok(world) = World::from_toml("fuzz.toml", &text, &body()) {
            // A world that loads must also draw its per-run layouts.
            let _ = world.for_run(seed);
        }
    }

    #[test]
    fn mutated_profiles_load_or_are_refused(seed in any::<u64>()) {
        let text = mutate(BUILTIN_PROFILES[0].1, seed);
        if let Ok(profile) = RobotProfile::from_toml("fuzz.toml", &text) {
            let _ = RobotBody::from_profile(&profile);
        }
    }

    #[test]
    fn mutated_table_files_load_or_are_refused(seed in any::<u64>()) {
        let experiment = setup(&shipped("architectures/obelix3.arch"), &shipped("worlds/original.toml"), &[], 1, 30).unwrap();
        let tables = experiment.run(1, Default::default()).tables().to_json().unwrap();
        let mutated = mutate(&tables, seed);
        // A mutation that still reads as tables is signed again, so that the checks behind the
        // checksum are fuzzed too; any other is given as it is (and the checksum refuses it).
        let text = match serde_json::from_str::<TablesFile>(&mutated) {
            Ok(readable) => readable.to_json().unwrap(),
            Err(_) => mutated,
        };
        let source = subsume_dsl::source::SourceFile::new("obelix3.arch", shipped("architectures/obelix3.arch"));
        let compiled = subsume_dsl::compile(&source, &ProfileLibrary::default());
        let world = shipped("worlds/original.toml");
        let loaded = Experiment::new(ExperimentSetup {
            plan: compiled.plan.unwrap(),
            profile: compiled.profile.unwrap(),
            world: NamedText { origin: "world.toml", text: &world },
            overrides: &[],
            tables: Some(TablesText { file: NamedText { origin: "fuzz.json", text: &text }, unsigned: UnsignedTables::Refuse }),
            trials: 1,
            steps: 5,
        });
        if let Ok(experiment) = loaded {
            let _ = experiment.run(1, Default::default());
        }
    }

    #[test]
    fn mutated_traces_load_or_are_refused(seed in any::<u64>()) {
        let experiment = setup(&shipped("architectures/obelix6.arch"), &shipped("worlds/original.toml"), &[], 2, 20).unwrap();
        let options = subsume_runtime::run::experiment::RunOptions { record_trace: true, reload_tables: None };
        let trace = serde_json::to_string(&experiment.run(1, options).trace.unwrap()).unwrap();
        if let Ok(read) = Trace::from_json("fuzz.json", &mutate(&trace, seed)) {
            // A trace that loads can be read at every move without a panic.
            for trial in &read.trials {
                let _ = trial.boxes_after(trial.moves());
                let _ = trial.box_paths();
            }
        }
    }
}
