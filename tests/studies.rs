//! Studies end to end: reproduce, thread counts, shards and merge, resume, bad study files, ab.

mod common;

use common::*;
use std::path::Path;
use std::process::Command;

fn results(directory: &Path) -> String {
    std::fs::read_to_string(directory.join("results.json")).expect("results.json written")
}

#[test]
fn reproduce_writes_the_report_and_the_same_numbers_whatever_the_thread_count() {
    let (one, two) = (scratch("jobs1", false), scratch("jobs2", false));
    let output = subsume(&["reproduce", "--seeds", "2", "--jobs", "1", "--quiet", "--out", path_str(&one)]);
    assert!(output.status.success(), "{}", text(&output));
    let shown = text(&output);
    for table in
        ["[MC91] Table 2", "[M97] Table 1", "[M97] Table 3", "[M97] Table 4", "[M97] Table 5", "Published comparisons"]
    {
        assert!(shown.contains(table), "the report lacks {table}");
    }
    for file in [
        "report.md",
        "results.json",
        "results.csv",
        "pictures/mc91-curve-1-finder.svg",
        "pictures/m97-bars-1.svg",
        "pictures/m97-trajectory-sparse-6.svg",
    ] {
        assert!(one.join(file).is_file(), "{file} missing");
    }
    let output = subsume(&["reproduce", "--seeds", "2", "--jobs", "2", "--quiet", "--out", path_str(&two)]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(results(&one) == results(&two), "the thread count changed a number");
    let refused = subsume(&["reproduce", "--seeds", "2", "--quiet", "--out", path_str(&one)]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused).contains("--force"), "{}", text(&refused));
}

#[test]
fn shards_merge_into_the_unsharded_report_and_a_resumed_run_completes() {
    let study = "tests/studies/small.toml";
    let (whole, first, second, merged, resumed) = (
        scratch("whole", false),
        scratch("shard1", false),
        scratch("shard2", false),
        scratch("merged", false),
        scratch("resumed", false),
    );
    let output = subsume(&["study", study, "--seeds", "5", "--quiet", "--out", path_str(&whole)]);
    assert!(output.status.success(), "{}", text(&output));
    for (shard, directory) in [("1/2", &first), ("2/2", &second)] {
        let output =
            subsume(&["study", study, "--seeds", "5", "--quiet", "--shard", shard, "--out", path_str(directory)]);
        assert!(output.status.success(), "{}", text(&output));
        assert!(!directory.join("results.json").exists(), "a shard writes only its partial runs");
    }
    let output = subsume(&[
        "merge",
        path_str(&first.join("runs.jsonl")),
        path_str(&second.join("runs.jsonl")),
        "--study",
        study,
        "--out",
        path_str(&merged),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(results(&whole) == results(&merged), "sharded and unsharded runs differ");
    let output = subsume(&[
        "merge",
        path_str(&first.join("runs.jsonl")),
        "--study",
        study,
        "--out",
        path_str(&scratch("half", false)),
    ]);
    assert_eq!(output.status.code(), Some(1), "a missing shard must be refused");
    assert!(text(&output).contains("missing"), "{}", text(&output));
    // An interrupted run leaves a journal; here shard 1's stands in for it.
    std::fs::create_dir_all(&resumed).unwrap();
    std::fs::copy(first.join("runs.jsonl"), resumed.join("runs.jsonl")).unwrap();
    let output = subsume(&["study", study, "--seeds", "5", "--quiet", "--resume", "--out", path_str(&resumed)]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("resuming"), "{}", text(&output));
    assert!(results(&whole) == results(&resumed), "a resumed run differs");
}

#[test]
fn a_bad_study_is_rejected_before_any_run_with_file_and_line() {
    let directory = scratch("bad", false);
    std::fs::create_dir_all(&directory).unwrap();
    let good = std::fs::read_to_string(workspace().join("tests/studies/small.toml"))
        .unwrap()
        .replace("../../", &format!("{}/", workspace().display()));
    for (broken, expected) in [
        (good.replace("obelix3.arch", "obelix9.arch"), "obelix9.arch"),
        (
            good.replace(
                "measure = \"measures.distance_ft\"\npublished",
                "measure = \"measures.distanse_ft\"\npublished",
            ),
            "did you mean `measures.distance_ft`",
        ),
        (good.replace("learner.beta=0.3", "learner.beta=7"), "E0501"),
        (good.replace("load_tables_from = \"six\"", "load_tables_from = \"three\""), "hold behaviors [finder"),
        (good.replace("trials = 1", "trails = 1"), "trails"),
    ] {
        let file = directory.join("broken.toml");
        std::fs::write(&file, broken).unwrap();
        let out = directory.join("out");
        let output = subsume(&["study", path_str(&file), "--seeds", "2", "--quiet", "--out", path_str(&out)]);
        assert_eq!(output.status.code(), Some(1));
        let shown = text(&output);
        assert!(
            shown.contains("broken.toml:") && shown.contains(expected),
            "expected `{expected}` with a line:\n{shown}"
        );
        assert!(!out.join("runs.jsonl").exists(), "nothing may run for a bad study");
    }
}

#[test]
fn ab_prints_verdicts_and_writes_the_documented_json() {
    let directory = scratch("ab", false);
    std::fs::create_dir_all(&directory).unwrap();
    let json = directory.join("ab.json");
    let plot = directory.join("ab.svg");
    let output = subsume(&[
        "ab",
        "architectures/obelix6.arch",
        "architectures/obelix3.arch",
        "--world",
        "worlds/sparse.toml",
        "--seeds",
        "4",
        "--trials",
        "2",
        "--steps",
        "300",
        "--quiet",
        "--json",
        path_str(&json),
        "--plot",
        path_str(&plot),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let shown = text(&output);
    assert!(
        shown.contains("distance_ft")
            && (shown.contains("A ahead") || shown.contains("B ahead") || shown.contains("no difference")),
        "{shown}"
    );
    let document: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let distance = &document["measures"]["distance_ft"];
    for arm in ["a", "b", "diff"] {
        assert!(distance[arm]["mean"].is_number(), "{arm}.mean");
        assert_eq!(distance[arm]["ci95"].as_array().map(Vec::len), Some(2), "{arm}.ci95");
    }
    assert!(distance["p_a_beats_b"].is_number());
    assert!(document["learning_curves"]["a"]["wander"].is_array());
    assert!(std::fs::read_to_string(&plot).unwrap().starts_with("<svg"));
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_the_finished_runs_and_says_how_to_resume() {
    let out = scratch("interrupted", false);
    let child = Command::new(env!("CARGO_BIN_EXE_subsume"))
        .args([
            "study",
            "tests/studies/small.toml",
            "--seeds",
            "2000",
            "--jobs",
            "1",
            "--quiet",
            "--out",
            path_str(&out),
        ])
        .current_dir(workspace())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until some seeds are journaled, then interrupt as a terminal's Ctrl-C would.
    let journal = out.join("runs.jsonl");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |text| text.lines().count()) < 3 {
        assert!(started.elapsed().as_secs() < 60, "no seed finished in a minute");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130), "{}", text(&output));
    assert!(text(&output).contains("--resume"), "{}", text(&output));
    let kept = std::fs::read_to_string(&journal).unwrap().lines().count();
    assert!((3..2000).contains(&kept), "{kept} runs kept");
}
