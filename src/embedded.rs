//! The shipped studies, architectures, worlds and robot profile, compiled into the binary so
//! that `subsume reproduce` runs from any directory. Files on disk take precedence.

use std::path::{Component, Path, PathBuf};

/// Every shipped file by its path from the project root.
pub const FILES: &[(&str, &str)] = &[
    ("studies/mc91.toml", include_str!("../studies/mc91.toml")),
    ("studies/m97.toml", include_str!("../studies/m97.toml")),
    ("architectures/obelix3.arch", include_str!("../architectures/obelix3.arch")),
    ("architectures/obelix6.arch", include_str!("../architectures/obelix6.arch")),
    ("architectures/monolithic.arch", include_str!("../architectures/monolithic.arch")),
    ("architectures/obelix3_weighted.arch", include_str!("../architectures/obelix3_weighted.arch")),
    ("architectures/obelix3_clustering.arch", include_str!("../architectures/obelix3_clustering.arch")),
    ("architectures/monolithic_weighted.arch", include_str!("../architectures/monolithic_weighted.arch")),
    ("architectures/monolithic_clustering.arch", include_str!("../architectures/monolithic_clustering.arch")),
    ("architectures/handcoded.arch", include_str!("../architectures/handcoded.arch")),
    ("architectures/random.arch", include_str!("../architectures/random.arch")),
    ("worlds/original.toml", include_str!("../worlds/original.toml")),
    ("worlds/cluttered.toml", include_str!("../worlds/cluttered.toml")),
    ("worlds/sparse.toml", include_str!("../worlds/sparse.toml")),
];

/// The studies `subsume reproduce` runs, in order.
pub const REPRODUCED_STUDIES: &[&str] = &["studies/mc91.toml", "studies/m97.toml"];

/// Where a file's text came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    Disk(PathBuf),
    Builtin(String),
}

impl Origin {
    pub fn describe(&self) -> String {
        match self {
            Origin::Disk(path) => path.display().to_string(),
            Origin::Builtin(path) => format!("<built-in {path}>"),
        }
    }
}

/// Reads `path` (relative to `base` unless absolute) from disk, or else the built-in copy of
/// the shipped file it names.
pub fn read(base: &Path, path: &str) -> Result<(Origin, String), String> {
    let joined = base.join(path);
    if joined.is_file() {
        return std::fs::read_to_string(&joined)
            .map(|text| (Origin::Disk(joined.clone()), text))
            .map_err(|error| format!("cannot read {}: {error}", joined.display()));
    }
    let key = normal(&joined);
    FILES
        .iter()
        .find(|(name, _)| key == *name || key.ends_with(&format!("/{name}")))
        .map(|(name, text)| (Origin::Builtin(name.to_string()), text.to_string()))
        .ok_or_else(|| format!("no file {} (neither on disk nor built in)", joined.display()))
}

/// A path with `.` and `..` folded, as a `/`-separated string.
fn normal(path: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for component in path.components() {
        match component {
            Component::ParentDir => {
                parts.pop();
            }
            Component::Normal(part) => parts.push(part.to_string_lossy().to_string()),
            _ => {}
        }
    }
    parts.join("/")
}
