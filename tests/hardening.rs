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
