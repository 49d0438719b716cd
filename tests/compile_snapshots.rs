//! Data-driven compiler tests: every shipped architecture's plan, and the diagnostics of every
//! failing example in `tests/diagnostics/`, are snapshot-tested. Each diagnostic code has one
//! example file named after it, and that file must produce that code.

use std::path::{Path, PathBuf};
use subsume_dsl::diagnostic::{render, Code, Colour};
use subsume_dsl::robot::ProfileLibrary;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_in(directory: &str, extension: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(workspace().join(directory))
        .expect("the folder exists")
        .map(|entry| entry.expect("readable entry").path())
        .filter(|path| path.extension().is_some_and(|found| found == extension))
        .collect();
    files.sort();
    files
}

/// Compiles one file and returns what a user would see: the plan text, or the diagnostics.
fn compile_fixture(path: &Path) -> (String, Vec<Code>) {
    let bytes = std::fs::read(path).expect("readable fixture");
    let name = path.strip_prefix(workspace()).unwrap_or(path).display().to_string();
    let (source, compiled) =
        subsume_dsl::compile_bytes(&name, &bytes, &ProfileLibrary::with_directories([workspace().join("robots")]));
    let codes = compiled.diagnostics.iter().map(|diagnostic| diagnostic.code).collect();
    let mut text: String =
        compiled.diagnostics.iter().map(|diagnostic| render(diagnostic, &source, Colour::Plain) + "\n\n").collect();
    if let Some(plan) = &compiled.plan {
        text.push_str(&subsume_dsl::emit::plan_text(plan));
    }
    (text, codes)
}

#[test]
fn every_shipped_architecture_compiles_to_its_snapshot() {
    let files = files_in("architectures", "arch");
    assert!(files.len() >= 9, "the shipped architectures are missing");
    for path in files {
        let (text, codes) = compile_fixture(&path);
        assert!(codes.is_empty(), "{} should compile cleanly:\n{text}", path.display());
        let name = format!("plan_{}", path.file_stem().unwrap().to_string_lossy());
        insta::assert_snapshot!(name, text);
    }
}

#[test]
fn every_failing_example_gives_its_code_and_snapshot() {
    for path in files_in("tests/diagnostics", "arch") {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let (text, codes) = compile_fixture(&path);
        assert!(!codes.is_empty(), "{stem} should produce diagnostics");
        if let Some(code) = Code::from_code_str(&stem[..5]) {
            assert!(codes.contains(&code), "{stem} should produce {}, got {codes:?}:\n{text}", code.as_str());
        }
        insta::assert_snapshot!(format!("diagnostics_{stem}"), text);
    }
}

#[test]
fn every_code_has_a_failing_example() {
    let stems: Vec<String> = files_in("tests/diagnostics", "arch")
        .iter()
        .map(|path| path.file_stem().unwrap().to_string_lossy().to_string())
        .collect();
    for code in Code::ALL {
        assert!(
            stems.iter().any(|stem| stem.starts_with(code.as_str())),
            "no example in tests/diagnostics/ for {}",
            code.as_str()
        );
    }
}

#[test]
fn one_run_reports_every_error_of_a_file() {
    let (_, codes) = compile_fixture(&workspace().join("tests/diagnostics/E0000-every-error-at-once.arch"));
    for expected in [
        Code::UnknownSonarGroup,
        Code::OutOfRange,
        Code::UnknownSetting,
        Code::MissingOtherwise,
        Code::UnknownName,
        Code::UnknownAction,
        Code::UndeclaredBehavior,
    ] {
        assert!(codes.contains(&expected), "missing {expected:?} in {codes:?}");
    }
}

#[test]
fn the_contract_policy_example_compiles() {
    let text = r#"
architecture handwritten {
    robot obelix
    let front_near = any(sonar.front.near);
    behavior only {
        applicable always;
        policy {
            forward if front_near
            left45 otherwise
        }
    }
    subsumption { only, }
}
"#;
    let source = subsume_dsl::source::SourceFile::new("inline.arch", text);
    let compiled = subsume_dsl::compile(&source, &ProfileLibrary::default());
    assert!(compiled.diagnostics.is_empty(), "{:?}", compiled.diagnostics);
    assert!(compiled.plan.is_some());
}

#[test]
fn the_six_behavior_plan_has_its_graph() {
    let (text, codes) = compile_fixture(&workspace().join("architectures/obelix6.arch"));
    assert!(codes.is_empty());
    let rules = text.lines().filter(|line| line.trim_start().starts_with("rule ")).count();
    assert_eq!(rules, 13, "one edge per rule:\n{text}");
}
