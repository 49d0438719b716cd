//! Helpers shared by the runtime's integration tests. Each test binary uses some of them.
#![allow(dead_code)]

use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::SourceFile;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, SetupProblem};
use subsume_runtime::run::Experiment;

/// An architecture of one behavior with a fixed policy, always in control.
pub fn fixed_policy(policy: &str) -> String {
    format!(
        "architecture fixed {{\n robot obelix\n behavior only {{\n applicable always\n policy {{ {policy} }}\n \
         reward {{ 0 otherwise }}\n }}\n subsumption {{ only }}\n}}\n"
    )
}

/// A 10 x 10 ft room with the robot in the middle, facing +x; a 1 in coverage grid; `extra`
/// lines at the top level of the file.
pub fn room(extra: &str) -> String {
    format!(
        "name = \"room\"\nunits = \"in\"\ncoverage_cell = 1.0\nbox_size = 12.0\n{extra}\n[arena]\nwidth = 120.0\n\
         height = 120.0\n[start]\nposition = [60.0, 60.0]\nheading = 0.0\n"
    )
}

/// Sets up an experiment of an architecture's text in a world's text.
pub fn setup(
    architecture: &str,
    world: &str,
    overrides: &[&str],
    trials: u32,
    steps: u32,
) -> Result<Experiment, Vec<SetupProblem>> {
    let source = SourceFile::new("test.arch", architecture);
    let compiled = subsume_dsl::compile(&source, &ProfileLibrary::default());
    assert!(compiled.plan.is_some(), "{:?}", compiled.diagnostics);
    let overrides: Vec<String> = overrides.iter().map(|text| text.to_string()).collect();
    Experiment::new(ExperimentSetup {
        plan: compiled.plan.unwrap(),
        profile: compiled.profile.unwrap(),
        world: NamedText { origin: "world.toml", text: world },
        overrides: &overrides,
        tables: None,
        trials,
        steps,
    })
}

/// The text of a shipped file, from the workspace root.
pub fn shipped(path: &str) -> String {
    std::fs::read_to_string(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}
