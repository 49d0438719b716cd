//! Helpers shared by the end-to-end tests of the `subsume` binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The small test study (`tests/studies/small.toml`) with its paths made absolute, so that a
/// copy anywhere names the shipped files.
pub fn small_study() -> String {
    std::fs::read_to_string(workspace().join("tests/studies/small.toml"))
        .unwrap()
        .replace("../../", &format!("{}/", workspace().display()))
}

/// Runs the binary from the workspace root.
pub fn subsume(arguments: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_subsume"))
        .args(arguments)
        .current_dir(workspace())
        .output()
        .expect("the binary runs")
}

/// A fresh, empty folder for one test (`create` makes it; otherwise it does not exist yet),
/// removed when the test is done with it. A test that fails keeps its folder, so that what the
/// binary wrote can be looked at, and prints where it is.
pub fn scratch(name: &str, create: bool) -> Scratch {
    let directory = std::env::temp_dir().join(format!("subsume-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    if create {
        std::fs::create_dir_all(&directory).unwrap();
    }
    Scratch(directory)
}

/// A test's folder (see [`scratch`]): a path, removed with what is in it when dropped.
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept the failed test's folder {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// Standard output and standard error together.
pub fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

pub fn path_str(path: &Path) -> &str {
    path.to_str().unwrap()
}
