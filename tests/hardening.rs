//! Regression tests of the hardening work: each fails without its fix.

mod common;

use common::{path_str, scratch, small_study, subsume, text, workspace};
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

/// The small test study written into a fresh scratch folder, and the `--out` it runs into.
struct SmallStudy {
    directory: common::Scratch,
    study: std::path::PathBuf,
    out: std::path::PathBuf,
}

impl SmallStudy {
    fn new(name: &str) -> SmallStudy {
        let directory = scratch(name, true);
        let study = directory.join("study.toml");
        std::fs::write(&study, small_study()).unwrap();
        let out = directory.join("out");
        SmallStudy { directory, study, out }
    }

    /// `subsume study` of it with `--seeds seeds --quiet --out OUT` and `extra`.
    fn run(&self, seeds: &str, extra: &[&str]) -> std::process::Output {
        let mut arguments =
            vec!["study", path_str(&self.study), "--seeds", seeds, "--quiet", "--out", path_str(&self.out)];
        arguments.extend_from_slice(extra);
        subsume(&arguments)
    }
}

#[test]
fn a_torn_journal_line_is_dropped_and_reported_on_resume() {
    let small = SmallStudy::new("torn");
    let (study, out) = (&small.study, &small.out);
    let run = |seeds: &str, resume: bool| small.run(seeds, if resume { &["--resume"] } else { &[] });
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
    std::fs::write(study, small_study().replacen("steps = ", "steps = 1", 1)).unwrap();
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

/// `subsume ARGS` under a file-size limit of `blocks` 512-byte blocks (`ulimit -f`), as a
/// full disk looks to a writer.
#[cfg(unix)]
fn subsume_with_file_limit(blocks: u32, arguments: &[&str]) -> std::process::Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -f {blocks} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_subsume"))
        .args(arguments)
        .current_dir(workspace())
        .output()
        .unwrap()
}

/// Every line of a journal is a whole record, and which seeds it holds.
fn journal_seeds(journal: &std::path::Path) -> Vec<u64> {
    let text = std::fs::read_to_string(journal).unwrap();
    assert!(text.is_empty() || text.ends_with('\n'), "a torn last record was left");
    let mut seeds: Vec<u64> = text
        .lines()
        .flat_map(|line| {
            let record: serde_json::Value = serde_json::from_str(line).expect("every line is a record");
            record["seeds"].as_array().unwrap().iter().map(|seed| seed.as_u64().unwrap()).collect::<Vec<_>>()
        })
        .collect();
    seeds.sort_unstable();
    seeds
}

/// A whole journal line that no longer parses (one byte changed) is an error that names the
/// line and how to keep what is before it, not a record skipped in silence and appended after.
#[test]
fn a_changed_journal_record_is_named_not_skipped() {
    let small = SmallStudy::new("changed-record");
    let out = &small.out;
    let run = |extra: &[&str]| small.run("3", extra);
    assert!(run(&[]).status.success());
    let journal = out.join("runs.jsonl");
    let mut changed = std::fs::read_to_string(&journal).unwrap();
    let lines = changed.lines().count();
    let last_brace = changed.rfind('}').unwrap();
    changed.replace_range(last_brace..=last_brace, "]");
    std::fs::write(&journal, &changed).unwrap();
    let output = run(&["--resume"]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    let shown = text(&output);
    assert!(shown.contains(&format!("runs.jsonl:{lines}: not a record")), "{shown}");
    assert!(shown.contains(&format!("head -n {}", lines - 1)), "{shown}");
    assert_eq!(std::fs::read_to_string(&journal).unwrap(), changed, "the journal is left as it was");
}

/// A journal that is a symbolic link is refused, and the file it names is not touched.
#[cfg(unix)]
#[test]
fn a_journal_that_is_a_link_is_refused() {
    let small = SmallStudy::new("linked-journal");
    let (directory, out) = (&small.directory, &small.out);
    assert!(small.run("1", &[]).status.success());
    let victim = directory.join("victim.txt");
    std::fs::write(&victim, "first line\nsecond line without end").unwrap();
    std::fs::remove_file(out.join("runs.jsonl")).unwrap();
    std::os::unix::fs::symlink(&victim, out.join("runs.jsonl")).unwrap();
    let output = small.run("2", &["--resume"]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("not a regular file (a symbolic link)"), "{}", text(&output));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "first line\nsecond line without end");
}

/// A full disk part way through a study stops it cleanly: the journal keeps only whole records
/// (it is cut back to the last one, never appended to after a torn one), the process exits with
/// an error that says how to go on rather than being killed by SIGXFSZ, and `--resume` then
/// finishes with every seed once.
#[cfg(unix)]
#[test]
fn a_full_disk_stops_a_study_with_a_whole_journal_and_a_way_to_resume() {
    let small = SmallStudy::new("full-disk");
    let out = &small.out;
    let arguments = ["study", path_str(&small.study), "--seeds", "40", "--quiet", "--out", path_str(out)];
    let output = subsume_with_file_limit(64, &arguments);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    let shown = text(&output);
    assert!(shown.contains("--resume") && !shown.contains("panicked"), "{shown}");
    let kept = journal_seeds(&out.join("runs.jsonl"));
    assert!(kept.len() < 40, "the limit did not bite: {kept:?}");
    let leftovers: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .flatten()
        .map(|entry| entry.file_name().to_string_lossy().to_string())
        .filter(|name| name.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let output = small.run("40", &["--resume"]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(journal_seeds(&out.join("runs.jsonl")), (1..=40).collect::<Vec<u64>>());
}

/// SIGTERM (what `timeout`, `docker stop` and a batch system's time limit send) is Ctrl-C: the
/// finished seeds are kept, the resume command is printed, and the exit code is 130.
#[cfg(unix)]
#[test]
fn sigterm_keeps_the_finished_seeds_and_says_how_to_resume() {
    let directory = scratch("sigterm", true);
    let study = directory.join("study.toml");
    std::fs::write(&study, small_study().replace("steps = 100", "steps = 3000")).unwrap();
    let out = directory.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_subsume"))
        .args(["study", path_str(&study), "--seeds", "2000", "--quiet", "--jobs", "1", "--out", path_str(&out)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Once some seeds are done (the journal is written a batch at a time, or on the signal).
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let output = child.wait_with_output().unwrap();
    let shown = text(&output);
    assert_eq!(output.status.code(), Some(130), "{shown}");
    assert!(shown.contains("interrupted:") && shown.contains("--resume"), "{shown}");
    let kept = journal_seeds(&out.join("runs.jsonl"));
    assert!(!kept.is_empty() && kept.len() < 2000, "{} seeds kept", kept.len());
}

/// `--resume` on a folder of finished results without a journal would overwrite them: refused.
#[test]
fn resume_without_a_journal_does_not_overwrite_results() {
    let small = SmallStudy::new("resume-no-journal");
    let out = &small.out;
    let run = |resume: bool| small.run("1", if resume { &["--resume"] } else { &[] });
    assert!(run(false).status.success());
    std::fs::remove_file(out.join("runs.jsonl")).unwrap();
    let before = std::fs::read(out.join("results.json")).unwrap();
    let output = run(true);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("no journal of an interrupted run"), "{}", text(&output));
    assert_eq!(std::fs::read(out.join("results.json")).unwrap(), before);
}

/// `merge` takes the output folder's lock, as `study` does.
#[test]
fn merge_takes_the_output_lock() {
    let directory = scratch("merge-lock", true);
    let study = directory.join("study.toml");
    std::fs::write(&study, small_study()).unwrap();
    let one = directory.join("one");
    let output =
        subsume(&["study", path_str(&study), "--seeds", "1", "--shard", "1/1", "--quiet", "--out", path_str(&one)]);
    assert!(output.status.success(), "{}", text(&output));
    let merged = directory.join("merged");
    std::fs::create_dir_all(&merged).unwrap();
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(merged.join(".subsume.lock"))
        .unwrap();
    lock.try_lock().unwrap();
    let journal = one.join("runs.jsonl");
    let merge = || subsume(&["merge", path_str(&journal), "--study", path_str(&study), "--out", path_str(&merged)]);
    let output = merge();
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("in use by another subsume run"), "{}", text(&output));
    drop(lock);
    let output = merge();
    assert!(output.status.success(), "{}", text(&output));
    // Without --study, merge takes `reproduce`'s studies, and says so when the shards are not.
    let output = subsume(&["merge", path_str(&journal), "--out", path_str(&directory.join("elsewhere"))]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(
        text(&output).contains("not of the studies of `reproduce`") && text(&output).contains("--study FILE"),
        "{}",
        text(&output)
    );
}

/// With the trace too large for the disk, `run` still writes the tables and the JSON, and
/// reports the one failure.
#[cfg(unix)]
#[test]
fn every_output_of_a_run_is_tried_and_every_failure_reported() {
    let directory = scratch("outputs", true);
    let (trace, tables, json) = (directory.join("t.json"), directory.join("q.json"), directory.join("r.json"));
    let output = subsume_with_file_limit(
        200,
        &[
            "run",
            "obelix3",
            "--world",
            "original",
            "--trials",
            "20",
            "--trace",
            path_str(&trace),
            "--save-tables",
            path_str(&tables),
            "--json",
            path_str(&json),
        ],
    );
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    let shown = text(&output);
    assert!(shown.contains(&format!("cannot write {}", trace.display())), "{shown}");
    assert!(shown.contains("2 of 3 outputs were written"), "{shown}");
    assert!(tables.exists() && json.exists() && !trace.exists());
    let leftovers = std::fs::read_dir(&directory)
        .unwrap()
        .flatten()
        .filter(|entry| entry.file_name().to_string_lossy().ends_with(".tmp"))
        .count();
    assert_eq!(leftovers, 0);
}

/// `fmt` rewrites a file in place: hard links see the new text, the mode stays, and a file the
/// user may not write is left as it is (with an error) even when its folder is writable.
#[cfg(unix)]
#[test]
fn fmt_rewrites_in_place_and_respects_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let directory = scratch("fmt-in-place", true);
    let messy = std::fs::read_to_string(workspace().join("architectures/obelix3.arch")).unwrap().replace("    ", "  ");
    let file = directory.join("a.arch");
    std::fs::write(&file, &messy).unwrap();
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o640)).unwrap();
    let link = directory.join("linked.arch.txt");
    std::fs::hard_link(&file, &link).unwrap();
    let output = subsume(&["fmt", path_str(&file)]);
    assert!(output.status.success(), "{}", text(&output));
    let formatted = std::fs::read_to_string(&file).unwrap();
    assert_ne!(formatted, messy);
    assert_eq!(std::fs::read_to_string(&link).unwrap(), formatted, "the hard link sees the new text");
    assert_eq!(std::fs::metadata(&file).unwrap().permissions().mode() & 0o777, 0o640);
    let read_only = directory.join("b.arch");
    std::fs::write(&read_only, &messy).unwrap();
    std::fs::set_permissions(&read_only, std::fs::Permissions::from_mode(0o444)).unwrap();
    let output = subsume(&["fmt", path_str(&read_only)]);
    // Root may write any file; the refusal is only seen as another user.
    let root = std::fs::OpenOptions::new().write(true).open(&read_only).is_ok();
    if !root {
        assert_eq!(output.status.code(), Some(1), "{}", text(&output));
        assert!(text(&output).contains("cannot write"), "{}", text(&output));
        assert_eq!(std::fs::read_to_string(&read_only).unwrap(), messy);
    }
}

/// A named pipe called `*.arch` (named, or met walking a folder) is refused at once, not read
/// for ever, and a link that loops back up a folder ends the walk.
#[cfg(unix)]
#[test]
fn pipes_are_refused_and_folder_loops_end() {
    let directory = scratch("pipes-and-loops", true);
    let fifo = directory.join("pipe.arch");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    std::fs::copy(workspace().join("architectures/obelix3.arch"), directory.join("a.arch")).unwrap();
    std::os::unix::fs::symlink(&*directory, directory.join("loop")).unwrap();
    for arguments in
        [vec!["check", path_str(&fifo)], vec!["fmt", "--check", path_str(&fifo)], vec!["check", path_str(&directory)]]
    {
        let output = subsume(&arguments);
        assert_eq!(output.status.code(), Some(1), "{arguments:?}: {}", text(&output));
        assert!(text(&output).contains("a named pipe"), "{arguments:?}: {}", text(&output));
    }
    let output = subsume(&["check", path_str(&directory)]);
    assert!(text(&output).contains("checked 2 files"), "{}", text(&output));
    let output = subsume(&["run", path_str(&fifo), "--world", "original", "--steps", "10"]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("a named pipe"), "{}", text(&output));
}

/// Study values no study means are refused with the field at fault, before anything runs.
#[test]
fn nonsense_in_a_study_is_refused_at_its_field() {
    let directory = scratch("study-nonsense", true);
    let study = directory.join("study.toml");
    let small = small_study();
    let first_comparison = small.find("[[comparisons]]").unwrap();
    let experiments_start = small.find("[[experiments]]").unwrap();
    let no_experiments = format!("{}experiments = []\n", &small[..experiments_start]);
    let cases: Vec<(String, &str, Option<&str>)> = vec![
        (small.replace("published = 100.0", "published = nan"), "must be a finite number", Some("published = nan")),
        (
            small.replacen("title = ", "min_seeds = 0\ntitle = ", 1),
            "`min_seeds` must be at least 6",
            Some("min_seeds = 0"),
        ),
        (no_experiments, "a study needs at least one experiment", None),
        (
            format!(
                "{}{}",
                &small[..first_comparison],
                &small[first_comparison..].replacen("b = \"three\"", "b = \"six\"", 1)
            ),
            "compared with itself",
            None,
        ),
        (small.replacen("steps = 100", "steps = 1000000000", 1), "steps from 1 to", Some("steps = 1000000000")),
    ];
    for (study_text, expected, at_line) in cases {
        std::fs::write(&study, &study_text).unwrap();
        let output =
            subsume(&["study", path_str(&study), "--seeds", "1", "--quiet", "--out", path_str(&directory.join("out"))]);
        let shown = text(&output);
        assert_eq!(output.status.code(), Some(1), "{expected}: {shown}");
        assert!(shown.contains(expected), "{expected}: {shown}");
        if let Some(at_line) = at_line {
            let line = study_text.lines().position(|line| line.starts_with(at_line)).unwrap() + 1;
            assert!(
                shown.contains(&format!("study.toml:{line}:")),
                "{expected}: the caret is not on line {line}: {shown}"
            );
        }
    }
    std::fs::write(&study, &small).unwrap();
    for (seeds, expected) in
        [("9", "seed 9 is not among the 2 seeds"), ("1,1", "seed 1 is given twice"), ("0", "numbered from 1")]
    {
        let output = subsume(&[
            "study",
            path_str(&study),
            "--seeds",
            "2",
            "--quiet",
            "--replay-seeds",
            seeds,
            "--out",
            path_str(&directory.join("out")),
        ]);
        // A list that is not one is clap's usage error (2); a seed outside the run, the run's (1).
        assert!(matches!(output.status.code(), Some(1 | 2)), "{seeds}: {}", text(&output));
        assert!(text(&output).contains(expected), "{seeds}: {}", text(&output));
    }
    let output = subsume(&["ab", "obelix3", "obelix6", "--world", "original", "--seeds", "3", "--min-seeds", "2"]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("--min-seeds must be at least 6"), "{}", text(&output));
}

/// A resume asked for fewer seeds than the journal holds names the seeds it cannot use.
#[test]
fn resuming_with_fewer_seeds_names_the_extra_ones() {
    let small = SmallStudy::new("fewer-seeds");
    let run = |seeds: &str, resume: bool| small.run(seeds, if resume { &["--resume"] } else { &[] });
    assert!(run("4", false).status.success());
    let output = run("2", true);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("also hold seeds 3, 4") && text(&output).contains("--seeds 4"), "{}", text(&output));
}

/// Names, values and files that are not what they claim: a world named with a NUL, a robot
/// whose forward action turns, a table file without a checksum (loaded only when asked), an
/// override with two values, and a clustering conflict said once, without "error: error".
#[test]
fn small_nonsense_is_refused_with_plain_words() {
    let directory = scratch("small-nonsense", true);
    let world = directory.join("w.toml");
    std::fs::write(
        &world,
        std::fs::read_to_string(workspace().join("worlds/original.toml"))
            .unwrap()
            .replace("name = \"original\"", "name = \"a\\u0000b\""),
    )
    .unwrap();
    let output = subsume(&["run", "obelix3", "--world", path_str(&world), "--steps", "10"]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("one line of 1 to 200 printable characters"), "{}", text(&output));

    std::fs::create_dir_all(directory.join("robots")).unwrap();
    let profile = std::fs::read_to_string(workspace().join("robots/obelix.toml")).unwrap();
    std::fs::write(
        directory.join("robots/obelix.toml"),
        profile.replace("forward_action = \"forward\"", "forward_action = \"left22\""),
    )
    .unwrap();
    let architecture = directory.join("a.arch");
    std::fs::copy(workspace().join("architectures/obelix3.arch"), &architecture).unwrap();
    let output = subsume(&["check", path_str(&architecture)]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("the forward action must move straight ahead"), "{}", text(&output));

    let tables = directory.join("q.json");
    let output =
        subsume(&["run", "obelix3", "--world", "original", "--steps", "10", "--save-tables", path_str(&tables)]);
    assert!(output.status.success(), "{}", text(&output));
    let mut file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&tables).unwrap()).unwrap();
    file["version"] = serde_json::json!(1);
    file.as_object_mut().unwrap().remove("checksum");
    std::fs::write(&tables, serde_json::to_string(&file).unwrap()).unwrap();
    let load = |extra: &[&str]| {
        let mut arguments =
            vec!["run", "obelix3", "--world", "original", "--steps", "10", "--load-tables", path_str(&tables)];
        arguments.extend_from_slice(extra);
        subsume(&arguments)
    };
    let output = load(&[]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("carries no checksum"), "{}", text(&output));
    assert!(load(&["--allow-unsigned"]).status.success());

    let output = subsume(&["run", "obelix3", "--world", "original", "--steps", "10", "--set", "learner.beta=0.5 0.3"]);
    assert!(
        text(&output).contains("a setting takes one value") && !text(&output).contains("end of the file"),
        "{}",
        text(&output)
    );
    let output = subsume(&[
        "run",
        "obelix3_clustering",
        "--world",
        "original",
        "--steps",
        "10",
        "--set",
        "learner.generalize=hamming(1)",
    ]);
    assert!(text(&output).contains("(E0502)") && !text(&output).contains("error: error"), "{}", text(&output));
}

/// A character the language has no use for gets the caret, and no control character of a
/// file reaches the terminal.
#[test]
fn a_foreign_character_gets_the_caret_and_control_characters_stay_off_the_terminal() {
    let directory = scratch("foreign-characters", true);
    let file = directory.join("a.arch");
    let text_with = |name: &str| {
        std::fs::read_to_string(workspace().join("architectures/obelix3.arch"))
            .unwrap()
            .replace("behavior finder", &format!("behavior {name}"))
    };
    for (name, column_of) in [("fïnder", "ï"), ("fi\u{0}nder", "\u{0}"), ("fi\u{1b}[31mnder", "\u{1b}")] {
        let source = text_with(name);
        std::fs::write(&file, &source).unwrap();
        let output = subsume(&["check", path_str(&file)]);
        let shown = text(&output);
        assert_eq!(output.status.code(), Some(1), "{shown}");
        assert!(!shown.contains('\u{0}') && !shown.contains('\u{1b}'), "{shown:?}");
        let line_text = source.lines().find(|line| line.contains(name)).unwrap();
        let line = source.lines().position(|line| line.contains(name)).unwrap() + 1;
        let column = line_text[..line_text.find(column_of).unwrap()].chars().count() + 1;
        assert!(shown.contains(&format!("a.arch:{line}:{column}")), "{name:?}: {shown}");
    }
}
