//! Regression tests of the hardening work: each fails without its fix.

mod common;

use common::{path_str, scratch, subsume, text, workspace};
use std::process::{Command, Stdio};

/// `subsume run ... --json r.json | true`: the pipe is closed long before the run ends, and
/// the results must still be written, with a quiet exit.
#[test]
fn a_closed_stdout_loses_no_result_and_does_not_panic() {
    let directory = scratch("closed-pipe", true);
    let json = directory.join("r.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_subsume"))
        .current_dir(workspace())
        .args(["run", "architectures/obelix3.arch", "--world", "worlds/original.toml", "--trials", "10"])
        .args(["--steps", "2000", "--json", path_str(&json)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(std::fs::read_to_string(&json).unwrap().contains("subsume-run"));
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_stdout_is_an_error_message() {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_subsume"))
        .current_dir(workspace())
        .args(["compile", "architectures/obelix6.arch", "--emit", "json"])
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot write to standard output") && !stderr.contains("panicked"), "{stderr}");
}

#[test]
fn counts_past_their_limits_are_refused_before_anything_runs() {
    for arguments in [
        vec!["reproduce", "--seeds", "18446744073709551615"],
        vec!["reproduce", "--seeds", "1000000000"],
        vec!["study", "studies/m97.toml", "--jobs", "100000"],
        vec![
            "ab",
            "architectures/obelix6.arch",
            "architectures/obelix3.arch",
            "--world",
            "worlds/sparse.toml",
            "--seeds",
            "0",
        ],
        vec!["run", "architectures/obelix3.arch", "--world", "worlds/original.toml", "--trials", "4000000000"],
        vec!["run", "architectures/obelix3.arch", "--world", "worlds/original.toml", "--steps", "0"],
    ] {
        let output = subsume(&arguments);
        assert_eq!(output.status.code(), Some(2), "{arguments:?}: {}", text(&output));
        assert!(text(&output).contains("must be from") || text(&output).contains("invalid value"), "{}", text(&output));
        assert!(!text(&output).contains("panicked"));
    }
}

#[test]
fn deep_and_exploding_architectures_are_refused_quickly() {
    let directory = scratch("deep-input", true);
    // 100,000 `not`s (400 KB): the syntax tree keeps only their parity.
    let nots = format!(
        "architecture a {{\n robot obelix\n behavior b {{\n applicable {}bump\n reward {{ 1 otherwise }}\n }}\n \
         subsumption {{ b }}\n}}\n",
        "not ".repeat(100_000)
    );
    // A chain of 40 lets that each use the one before twice: 2^40 tests if inlined.
    let mut lets = String::from("architecture a {\n robot obelix\n let e0 = bump\n");
    for index in 1..40 {
        lets.push_str(&format!(" let e{index} = e{} and e{}\n", index - 1, index - 1));
    }
    lets.push_str(" behavior b {\n applicable e39\n reward { 1 otherwise }\n }\n subsumption { b }\n}\n");
    // A 100,000-line chain of lets, each negating the one before.
    let mut chain = String::from("architecture a {\n robot obelix\n let n0 = bump\n");
    for index in 1..100_000 {
        chain.push_str(&format!(" let n{index} = not n{}\n", index - 1));
    }
    chain.push_str(" behavior b {\n applicable n99999\n reward { 1 otherwise }\n }\n subsumption { b }\n}\n");
    for (name, source, code) in [("nots", nots, None), ("doubling", lets, Some("E0005")), ("chain", chain, None)] {
        let path = directory.join(format!("{name}.arch"));
        std::fs::write(&path, source).unwrap();
        let started = std::time::Instant::now();
        let output = subsume(&["check", path_str(&path)]);
        let shown = text(&output);
        assert!(!shown.contains("overflow") && !shown.contains("panicked"), "{name}: {shown}");
        assert!(started.elapsed().as_secs() < 20, "{name} took {:?}", started.elapsed());
        match code {
            Some(code) => assert!(output.status.code() == Some(1) && shown.contains(code), "{name}: {shown}"),
            None => assert!(output.status.code().is_some(), "{name} was killed: {shown}"),
        }
    }
}

fn small_study() -> String {
    std::fs::read_to_string(workspace().join("tests/studies/small.toml"))
        .unwrap()
        .replace("../../", &format!("{}/", workspace().display()))
}

#[test]
fn a_torn_journal_line_is_dropped_and_reported_on_resume() {
    let directory = scratch("torn", true);
    let study = directory.join("study.toml");
    std::fs::write(&study, small_study()).unwrap();
    let out = directory.join("out");
    let run = |seeds: &str, resume: bool| {
        let mut arguments = vec!["study", path_str(&study), "--seeds", seeds, "--quiet", "--out", path_str(&out)];
        if resume {
            arguments.push("--resume");
        }
        subsume(&arguments)
    };
    assert!(run("2", false).status.success());
    // A kill in the middle of a write leaves a record without its newline.
    let journal = out.join("runs.jsonl");
    let mut bytes = std::fs::read(&journal).unwrap();
    bytes.extend_from_slice(b"{\"study\":\"small\",\"fingerprint\":\"0\",\"se");
    std::fs::write(&journal, bytes).unwrap();
    let output = run("3", true);
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("dropped a torn last record"), "{}", text(&output));
    assert!(out.join("report.previous.md").exists(), "the report a resume replaces is kept");
    // The journal is whole again: a further resume and the report read it.
    let output = run("4", true);
    assert!(output.status.success(), "{}", text(&output));
    let lines = std::fs::read_to_string(&journal).unwrap();
    // Each record holds a batch of seeds; together they hold seeds 1 to 4 once each.
    let mut seeds: Vec<u64> = lines
        .lines()
        .flat_map(|line| {
            let record: serde_json::Value = serde_json::from_str(line).unwrap();
            record["seeds"].as_array().unwrap().iter().map(|seed| seed.as_u64().unwrap()).collect::<Vec<_>>()
        })
        .collect();
    seeds.sort_unstable();
    assert_eq!(seeds, [1, 2, 3, 4], "{lines}");
    assert!(lines.ends_with('\n'));
    // An edited study does not reuse the runs of the old one, and says so.
    std::fs::write(&study, small_study().replacen("steps = ", "steps = 1", 1)).unwrap();
    let output = run("4", true);
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("4 of 4 seed runs"), "{}", text(&output));
    assert!(text(&output).contains("they are run again"), "{}", text(&output));
}

#[test]
fn a_second_run_on_a_locked_output_folder_is_refused() {
    let directory = scratch("locked", true);
    let study = directory.join("study.toml");
    std::fs::write(&study, small_study()).unwrap();
    let out = directory.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let lock =
        std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(out.join(".subsume.lock")).unwrap();
    lock.try_lock().unwrap();
    let output = subsume(&["study", path_str(&study), "--seeds", "1", "--quiet", "--out", path_str(&out)]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("in use by another subsume run"), "{}", text(&output));
    drop(lock);
    let output = subsume(&["study", path_str(&study), "--seeds", "1", "--quiet", "--out", path_str(&out)]);
    assert!(output.status.success(), "{}", text(&output));
}

#[test]
fn names_that_would_leave_the_output_folder_are_refused() {
    let directory = scratch("traversal", true);
    for (from, to) in [("name = \"small\"", "name = \"../escaped\""), ("id = \"three\"", "id = \"../../three\"")] {
        let study = directory.join("study.toml");
        std::fs::write(&study, small_study().replace(from, to)).unwrap();
        let out = directory.join("out");
        let output =
            subsume(&["study", path_str(&study), "--seeds", "1", "--quiet", "--out", path_str(&out), "--force"]);
        assert_eq!(output.status.code(), Some(1), "{}", text(&output));
        assert!(text(&output).contains("must be letters, digits"), "{}", text(&output));
        assert!(!directory.join("escaped").exists() && !directory.parent().unwrap().join("three").exists());
    }
}

#[cfg(unix)]
#[test]
fn bad_destinations_are_refused_before_the_run_starts() {
    let directory = scratch("destinations", true);
    let dangling = directory.join("dangling.json");
    std::os::unix::fs::symlink(directory.join("nowhere/at/all"), &dangling).unwrap();
    let same = directory.join("same.out");
    let run = |extra: &[&str]| {
        let mut arguments =
            vec!["run", "architectures/obelix3.arch", "--world", "worlds/original.toml", "--steps", "20"];
        arguments.extend_from_slice(extra);
        subsume(&arguments)
    };
    for (extra, expected) in [
        (vec!["--json", path_str(&dangling)], "dangling symbolic link"),
        (vec!["--json", path_str(&same), "--csv", path_str(&same), "--force"], "both name"),
        (vec!["--json", path_str(&directory)], "is a folder"),
    ] {
        let output = run(&extra);
        assert_eq!(output.status.code(), Some(1), "{extra:?}: {}", text(&output));
        assert!(text(&output).contains(expected), "{}", text(&output));
        // Refused before the run: nothing printed of it.
        assert!(!text(&output).contains("distance travelled"), "{}", text(&output));
    }
}

#[test]
fn merge_knows_how_many_shards_and_seeds_it_expects() {
    let directory = scratch("merge-checks", true);
    let study = directory.join("study.toml");
    std::fs::write(&study, small_study()).unwrap();
    let shard = |k: &str, seeds: &str, out: &std::path::Path| {
        let output =
            subsume(&["study", path_str(&study), "--seeds", seeds, "--shard", k, "--quiet", "--out", path_str(out)]);
        assert!(output.status.success(), "{}", text(&output));
    };
    let (one, two, other) = (directory.join("one"), directory.join("two"), directory.join("other"));
    shard("1/2", "3", &one);
    shard("2/2", "3", &two);
    shard("2/2", "4", &other);
    let merged = directory.join("merged");
    let merge = |parts: &[&std::path::Path]| {
        let mut arguments = vec!["merge"];
        arguments.extend(parts.iter().map(|part| path_str(part)));
        arguments.extend(["--study", path_str(&study), "--out", path_str(&merged), "--force"]);
        subsume(&arguments)
    };
    let junk = directory.join("junk.jsonl");
    std::fs::write(&junk, "not a record\n").unwrap();
    for (parts, expected) in [
        (vec![one.join("runs.jsonl")], "missing"),
        (vec![one.join("runs.jsonl"), other.join("runs.jsonl")], "of another run"),
        (vec![one.join("runs.jsonl"), one.join("runs.jsonl")], "given twice"),
        (vec![junk.clone()], "not the journal of a `--shard` run"),
    ] {
        let parts: Vec<&std::path::Path> = parts.iter().map(|part| part.as_path()).collect();
        let output = merge(&parts);
        assert_eq!(output.status.code(), Some(1), "{}", text(&output));
        assert!(text(&output).contains(expected), "{expected}: {}", text(&output));
    }
    let output = merge(&[&one.join("runs.jsonl"), &two.join("runs.jsonl")]);
    assert!(output.status.success(), "{}", text(&output));
}

#[test]
fn a_given_path_is_read_from_disk_or_is_an_error_and_bare_names_are_built_in() {
    let elsewhere = scratch("paths", true);
    let run_in = |arguments: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_subsume")).current_dir(&elsewhere).args(arguments).output().unwrap()
    };
    // A path that does not exist is an error, even when its tail names a shipped file.
    let output = run_in(&["ab", "/no/such/architectures/obelix3.arch", "obelix6", "--world", "sparse", "--seeds", "1"]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("/no/such/architectures/obelix3.arch"), "{}", text(&output));
    let output = run_in(&["study", "studies/m97.toml", "--seeds", "1"]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    // Bare names reach the shipped files from any folder.
    let output = run_in(&["run", "obelix3", "--world", "original", "--trials", "1", "--steps", "10"]);
    assert!(output.status.success(), "{}", text(&output));
    let output = run_in(&["run", "obelix9", "--world", "original"]);
    assert!(text(&output).contains("built in: obelix3"), "{}", text(&output));
    // A study file on disk names files on disk: a missing one is an error, not a built-in copy.
    let study = elsewhere.join("copy.toml");
    std::fs::write(&study, std::fs::read_to_string(workspace().join("studies/mc91.toml")).unwrap()).unwrap();
    let output = run_in(&["study", path_str(&study), "--seeds", "1", "--out", path_str(&elsewhere.join("out"))]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("cannot read"), "{}", text(&output));
}

/// A world file with several faults: every one is shown at once, each under its line and
/// column, as the language's diagnostics are; a third coordinate is an error, not dropped.
#[test]
fn every_problem_of_a_world_file_is_shown_at_its_line_and_column() {
    let directory = scratch("world-problems", true);
    let original = std::fs::read_to_string(workspace().join("worlds/original.toml")).unwrap();
    let broken = original
        .replacen("box_size = ", "box_size = -", 1)
        .replacen("coverage_cell = ", "coverage_cell = 1e40 # ", 1)
        .replacen("[arena]\nwidth = ", "[arena]\nwidth = 1e-50 # ", 1);
    let world = directory.join("broken.toml");
    std::fs::write(&world, &broken).unwrap();
    let output = subsume(&["run", "obelix3", "--world", path_str(&world)]);
    assert_eq!(output.status.code(), Some(1));
    let shown = text(&output);
    let line_of = |key: &str| broken.lines().position(|line| line.starts_with(key)).unwrap() + 1;
    for (key, column) in [("box_size", 12), ("coverage_cell", 17), ("width", 9)] {
        let place = format!("broken.toml:{}:{column}", line_of(key));
        assert!(shown.contains(&place), "{place} missing from:\n{shown}");
    }
    assert!(shown.contains("found 1e40"), "{shown}");
    assert!(shown.contains("in `arena.width`"), "{shown}");

    let three = original.replacen("position = [", "position = [1.0, ", 1);
    std::fs::write(&world, three).unwrap();
    let output = subsume(&["run", "obelix3", "--world", path_str(&world)]);
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output).contains("expected two numbers, [x, y]; found 3 numbers"), "{}", text(&output));
    assert!(text(&output).contains("in `start.position`"), "{}", text(&output));
}

/// A robot profile with several faults reports each, naming its field and line.
#[test]
fn every_problem_of_a_robot_profile_is_reported() {
    let directory = scratch("profile-problems", true);
    std::fs::create_dir_all(directory.join("robots")).unwrap();
    let profile = std::fs::read_to_string(workspace().join("robots/obelix.toml")).unwrap();
    let broken = profile.replacen("radius_in = ", "radius_in = -", 1).replacen("cone_deg = ", "cone_deg = 1e39 # ", 1);
    std::fs::write(directory.join("robots/obelix.toml"), &broken).unwrap();
    let architecture = directory.join("a.arch");
    std::fs::copy(workspace().join("architectures/obelix3.arch"), &architecture).unwrap();
    let output = subsume(&["check", path_str(&architecture)]);
    assert_eq!(output.status.code(), Some(1));
    let shown = text(&output);
    assert!(shown.contains("field `body.radius_in`"), "{shown}");
    assert!(shown.contains("field `sonar.cone_deg`: expected a number from 0.001 to 179, found 1e39"), "{shown}");
    let line = broken.lines().position(|line| line.starts_with("cone_deg")).unwrap() + 1;
    assert!(shown.contains(&format!("obelix.toml:{line}:")), "{shown}");
}
