//! The layering that ARCHITECTURE.md promises, checked on the source: the simulator uses neither
//! the learners nor the plan runtime nor the language's plans; the learners use no geometry;
//! the trial loop never reaches into a behavior; only the trial loop builds an agent.

use std::path::{Path, PathBuf};

fn sources(folder: &str) -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join(folder);
    let mut files = Vec::new();
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|extension| extension == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            files.push((path, text));
        }
    }
    assert!(!files.is_empty(), "no sources in {}", root.display());
    files
}

fn assert_absent(folder: &str, forbidden: &[&str], why: &str) {
    for (path, text) in sources(folder) {
        for word in forbidden {
            assert!(!text.contains(word), "{} uses `{word}`: {why}", path.display());
        }
    }
}

#[test]
fn the_simulator_sees_no_learner_no_runtime_and_no_plan() {
    assert_absent("sim", &["crate::learn", "crate::run", "subsume_dsl::plan"], "the simulator knows geometry only");
}

#[test]
fn the_learners_see_no_geometry() {
    assert_absent("learn", &["crate::sim", "crate::run", "parry2d", "nalgebra"], "learners see percept bits only");
}

#[test]
fn the_trial_loop_goes_through_the_agent() {
    for (path, text) in sources("run") {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name != "agent.rs" {
            assert!(!text.contains("Controller"), "{name} reaches into a behavior's controller");
        }
        if name != "trial.rs" && name != "agent.rs" {
            assert!(!text.contains("Agent::from_plan"), "{name} builds an agent outside the trial loop");
        }
    }
}

#[test]
fn only_the_parser_and_the_formatter_see_pest_and_the_plan_sees_no_source_positions() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../dsl/src");
    let mut checked = 0;
    let mut stack = vec![root];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let code: String = text.lines().filter(|line| !line.trim_start().starts_with("//")).collect();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            // The formatter lays out the parser's concrete tree, comments and parentheses kept,
            // which the syntax tree does not hold.
            if !["parse.rs", "format.rs"].contains(&name.as_str())
                && path.extension().is_some_and(|extension| extension == "rs")
            {
                assert!(!code.contains("pest::") && !code.contains("pest_derive"), "{} uses pest", path.display());
            }
            if name == "plan.rs" {
                assert!(!code.contains("Span"), "the plan holds source positions");
            }
            checked += 1;
        }
    }
    assert!(checked > 10);
}
