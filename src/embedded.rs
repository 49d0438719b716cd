//! The shipped studies, architectures, worlds and robot profile, compiled into the binary so
//! that `subsume reproduce` runs from any directory. A path the user gives is always read from
//! disk; built-in files are reached by bare name (`obelix3`) or from a built-in study.

use std::path::{Component, Path, PathBuf};

/// Every shipped file by its path from the project root.
pub const FILES: &[(&str, &str)] = &[
    ("studies/mc91.toml", include_str!("../studies/mc91.toml")),
    ("studies/m97.toml", include_str!("../studies/m97.toml")),
    ("studies/readings.toml", include_str!("../studies/readings.toml")),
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
    ("worlds/original-calibrated.toml", include_str!("../worlds/original-calibrated.toml")),
    ("worlds/cluttered-generated.toml", include_str!("../worlds/cluttered-generated.toml")),
    ("worlds/sparse-generated.toml", include_str!("../worlds/sparse-generated.toml")),
    ("worlds/cluttered.toml", include_str!("../worlds/cluttered.toml")),
    ("worlds/sparse.toml", include_str!("../worlds/sparse.toml")),
];

/// The studies `subsume reproduce` runs, in order.
pub const REPRODUCED_STUDIES: &[&str] = &["studies/mc91.toml", "studies/m97.toml"];

/// The readings `subsume reproduce` runs them under.
pub const READINGS: &str = "studies/readings.toml";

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

/// Reads `path` as a file on disk (relative to `base` unless absolute): a path that is given is
/// read from disk or is an error, never silently replaced by a built-in copy.
pub fn read_disk(base: &Path, path: &str) -> Result<(Origin, String), String> {
    let joined = base.join(path);
    subsume_dsl::user_file::read_text(&joined)
        .map(|text| (Origin::Disk(joined.clone()), text))
        .map_err(|error| format!("cannot read {}: {error}", joined.display()))
}

/// Reads a shipped file by its path from the project root (`studies/m97.toml`), or by a path
/// relative to another built-in file's folder (`../worlds/original.toml` from `studies/`).
pub fn read_builtin(base: &Path, path: &str) -> Result<(Origin, String), String> {
    let key = normal(&base.join(path));
    FILES
        .iter()
        .find(|(name, _)| key == *name)
        .map(|(name, text)| (Origin::Builtin(name.to_string()), text.to_string()))
        .ok_or_else(|| format!("no built-in file {key}"))
}

/// Reads a file named relative to the folder of a file of `origin`: a file on disk names files
/// on disk, a built-in file names built-in files.
pub fn read_beside(origin: &Origin, base: &Path, path: &str) -> Result<(Origin, String), String> {
    match origin {
        Origin::Disk(_) => read_disk(base, path),
        Origin::Builtin(_) => read_builtin(base, path),
    }
}

/// A file a study names: a bare name (`obelix3`, `original`) is the shipped file of that name
/// in `folder`, as on the command line; a path is read beside the study (see [`read_beside`]).
pub fn read_beside_named(
    origin: &Origin,
    base: &Path,
    (folder, extension): (&str, &str),
    path: &str,
) -> Result<(Origin, String), String> {
    if crate::inputs::is_bare_name(Path::new(path)) {
        read_named(folder, extension, Path::new(path))
    } else {
        read_beside(origin, base, path)
    }
}

/// A file the user named: a path (with a `/` or an extension) is read from disk; a bare name
/// (`obelix3`, `original`, `m97`) is the shipped file of that name in `folder`.
pub fn read_named(folder: &str, extension: &str, given: &Path) -> Result<(Origin, String), String> {
    let text = given.to_string_lossy();
    let bare = !text.contains('/') && !text.contains('\\') && given.extension().is_none();
    if bare {
        let name = format!("{folder}/{text}.{extension}");
        return read_builtin(Path::new(""), &name).map_err(|_| {
            let known: Vec<&str> = FILES
                .iter()
                .filter_map(|(path, _)| {
                    path.strip_prefix(&format!("{folder}/"))?.strip_suffix(&format!(".{extension}"))
                })
                .collect();
            format!(
                "`{text}` is no built-in {folder} file (built in: {}); give a path to read a file",
                known.join(", ")
            )
        });
    }
    read_disk(Path::new(""), &text)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every shipped file of these folders is built in, with the text on disk, and nothing is
    /// built in that is not shipped: a file added to a folder cannot be forgotten here.
    #[test]
    fn every_shipped_file_is_built_in_as_it_is_on_disk() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut shipped = Vec::new();
        for folder in ["studies", "architectures", "worlds"] {
            for entry in std::fs::read_dir(root.join(folder)).unwrap() {
                let path = entry.unwrap().path();
                let name = format!("{folder}/{}", path.file_name().unwrap().to_string_lossy());
                let built_in = FILES.iter().find(|(built, _)| *built == name);
                let text = std::fs::read_to_string(&path).unwrap();
                assert_eq!(built_in.map(|(_, built)| *built), Some(text.as_str()), "{name} is not built in as shipped");
                shipped.push(name);
            }
        }
        for (name, _) in FILES {
            assert!(shipped.iter().any(|shipped| shipped == name), "{name} is built in but not shipped");
        }
        for entry in std::fs::read_dir(root.join("robots")).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_stem().unwrap().to_string_lossy().to_string();
            let built_in = subsume_dsl::robot::BUILTIN_PROFILES.iter().find(|(built, _)| *built == name);
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(
                built_in.map(|(_, built)| *built),
                Some(text.as_str()),
                "robot {name} is not built in as shipped"
            );
        }
        for study in REPRODUCED_STUDIES {
            assert!(FILES.iter().any(|(name, _)| name == study), "{study} is reproduced but not built in");
        }
    }
}
