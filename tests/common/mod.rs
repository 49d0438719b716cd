//! Helpers shared by the end-to-end tests of the `subsume` binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the binary from the workspace root.
pub fn subsume(arguments: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_subsume"))
        .args(arguments)
        .current_dir(workspace())
        .output()
        .expect("the binary runs")
}

/// A fresh, empty folder for one test (`create` makes it; otherwise it does not exist yet).
pub fn scratch(name: &str, create: bool) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("subsume-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    if create {
        std::fs::create_dir_all(&directory).unwrap();
    }
    directory
}

/// Standard output and standard error together.
pub fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

pub fn path_str(path: &Path) -> &str {
    path.to_str().unwrap()
}
