//! Reading the user's files: architectures compiled with the right robot profiles, and the
//! rendering of their diagnostics.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use subsume_dsl::diagnostic::{render, Colour};
use subsume_dsl::plan::Plan;
use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::SourceFile;
use subsume_dsl::Compiled;

/// Robot profiles are looked up in `robots/` beside the architecture, one level up from it
/// (the shipped layout: `architectures/` and `robots/` side by side), and in the working
/// directory, before the built-in ones.
pub fn profile_library_for(path: &Path) -> ProfileLibrary {
    let directory = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut directories = vec![directory.join("robots"), directory.join("..").join("robots"), PathBuf::from("robots")];
    directories.dedup();
    ProfileLibrary::with_directories(directories)
}

/// Reads and compiles one architecture file.
pub fn compile_file(path: &Path) -> Result<(SourceFile, Compiled), String> {
    let bytes = std::fs::read(path).map_err(|error| format!("cannot read {}: {error}", path.display()))?;
    Ok(subsume_dsl::compile_bytes(&path.display().to_string(), &bytes, &profile_library_for(path)))
}

/// Colour when standard error is a terminal and `NO_COLOR` is unset.
pub fn stderr_colour() -> Colour {
    if std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none() {
        Colour::Terminal
    } else {
        Colour::Plain
    }
}

/// Prints every diagnostic of a compiled file to standard error.
pub fn print_diagnostics(source: &SourceFile, compiled: &Compiled) {
    let colour = stderr_colour();
    for diagnostic in &compiled.diagnostics {
        eprintln!("{}\n", render(diagnostic, source, colour));
    }
}

/// Compiles a file and returns its plan, or prints its diagnostics and returns an error.
pub fn plan_of_file(path: &Path) -> Result<Plan, String> {
    let (source, compiled) = compile_file(path)?;
    print_diagnostics(&source, &compiled);
    compiled.plan.ok_or_else(|| format!("{} has errors; nothing was run", path.display()))
}
