//! `subsume check PATH... [--message-format human|json]`: every diagnostic of every
//! architecture file; a folder is searched for `.arch` files, recursively.

use crate::inputs::{compile_file, print_diagnostics};
use crate::output::print_stdout;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use subsume_dsl::diagnostic::Diagnostic;
use subsume_dsl::source::SourceFile;

#[derive(clap::Args)]
pub struct CheckArguments {
    /// Architecture files (`.arch`), or folders to search for them.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// `human` (rendered like rustc, on standard error) or `json` (one object per diagnostic
    /// per line on standard output, with code, severity, message, byte span, line and column,
    /// label, hints and related places).
    #[arg(long, value_enum, default_value_t = MessageFormat::Human)]
    pub message_format: MessageFormat,
    /// A golden file: the one architecture's plan text (`subsume compile --emit plan`), or its
    /// diagnostics when it does not compile, must equal this file; a difference is shown and
    /// exits 1.
    #[arg(long, value_name = "GOLDEN")]
    pub against: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MessageFormat {
    Human,
    Json,
}

/// The `.arch` files the paths name (see [`architecture_files`]); none at all is an error.
pub(crate) fn architecture_files_in(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    let mut folders_seen = std::collections::HashSet::new();
    for path in paths {
        architecture_files(path, &mut files, &mut folders_seen)?;
    }
    if files.is_empty() {
        let given: Vec<String> = paths.iter().map(|path| path.display().to_string()).collect();
        return Err(format!("no `.arch` file in {}", given.join(", ")));
    }
    Ok(files)
}

/// The `.arch` files a path names: itself, or every one under a folder, in name order. A
/// folder is walked once however many links lead to it, so a link that loops back to a folder
/// above it ends the walk there instead of going round until the path is too long. A `.arch`
/// entry that is not a regular file (a named pipe, say) is listed all the same, for the reader
/// to refuse with what it is.
fn architecture_files(
    path: &Path,
    found: &mut Vec<PathBuf>,
    folders_seen: &mut std::collections::HashSet<PathBuf>,
) -> Result<(), String> {
    if !path.is_dir() {
        found.push(path.to_path_buf());
        return Ok(());
    }
    let identity = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    if !folders_seen.insert(identity) {
        return Ok(());
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|error| format!("cannot read folder {}: {error}", path.display()))?
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .collect();
    entries.sort();
    for entry in entries {
        if entry.is_dir() {
            architecture_files(&entry, found, folders_seen)?;
        } else if entry.extension().is_some_and(|extension| extension == "arch") {
            found.push(entry);
        }
    }
    Ok(())
}

/// One diagnostic as a JSON object, positions as line and column (from 1) beside the bytes.
pub fn diagnostic_json(diagnostic: &Diagnostic, source: &SourceFile) -> serde_json::Value {
    let place = |offset: usize| {
        let (line, column) = source.line_column(offset);
        json!({"line": line, "column": column})
    };
    json!({
        "file": source.name,
        "code": diagnostic.code.as_str(),
        "severity": if diagnostic.is_error() { "error" } else { "warning" },
        "message": diagnostic.message,
        "span": {"start": diagnostic.span.start, "end": diagnostic.span.end},
        "start": place(diagnostic.span.start),
        "end": place(diagnostic.span.end),
        "label": diagnostic.label,
        "hints": diagnostic.hints,
        "related": diagnostic.related.iter().map(|(span, label)| json!({
            "label": label, "span": {"start": span.start, "end": span.end}, "start": place(span.start),
        })).collect::<Vec<_>>(),
    })
}

/// Compares one architecture's plan text (or rendered diagnostics) with a golden file.
fn check_against(path: &Path, golden: &Path) -> Result<ExitCode, String> {
    let expected =
        std::fs::read_to_string(golden).map_err(|error| format!("cannot read {}: {error}", golden.display()))?;
    let (source, compiled) = compile_file(path)?;
    let actual = match &compiled.plan {
        Some(plan) => subsume_dsl::emit::plan_text(plan),
        None => compiled
            .diagnostics
            .iter()
            .map(|diagnostic| {
                subsume_dsl::diagnostic::render(diagnostic, &source, subsume_dsl::diagnostic::Colour::Plain) + "\n\n"
            })
            .collect(),
    };
    if actual == expected {
        crate::say!("{} matches {}", path.display(), golden.display());
        return Ok(ExitCode::SUCCESS);
    }
    let (expected_lines, actual_lines): (Vec<&str>, Vec<&str>) = (expected.lines().collect(), actual.lines().collect());
    let first = expected_lines
        .iter()
        .zip(&actual_lines)
        .position(|(a, b)| a != b)
        .unwrap_or(expected_lines.len().min(actual_lines.len()));
    let mut shown = format!("{} differs from {} from line {}:\n", path.display(), golden.display(), first + 1);
    // The lines that differ from there on, up to where the two agree again (at most eight).
    let mut index = first;
    while index < expected_lines.len().max(actual_lines.len()) && index < first + 8 {
        let (golden_line, now_line) = (expected_lines.get(index), actual_lines.get(index));
        if golden_line == now_line {
            break;
        }
        if let Some(line) = golden_line {
            shown.push_str(&format!("- {line}\n"));
        }
        if let Some(line) = now_line {
            shown.push_str(&format!("+ {line}\n"));
        }
        index += 1;
    }
    shown.push_str(&format!(
        "(- golden, + now; accept the change with `subsume compile {} --emit plan > {}`)",
        path.display(),
        golden.display()
    ));
    crate::say!("{shown}");
    Ok(ExitCode::from(1))
}

pub fn run(arguments: &CheckArguments) -> Result<ExitCode, String> {
    if let Some(golden) = &arguments.against {
        let [path] = arguments.files.as_slice() else {
            return Err("--against compares one architecture file with one golden file".into());
        };
        return check_against(path, golden);
    }
    let files = architecture_files_in(&arguments.files)?;
    let (mut errors, mut warnings, mut unreadable) = (0usize, 0usize, 0usize);
    let mut lines = String::new();
    for path in &files {
        match compile_file(path) {
            Ok((source, compiled)) => {
                match arguments.message_format {
                    MessageFormat::Human => print_diagnostics(&source, &compiled),
                    MessageFormat::Json => {
                        for diagnostic in &compiled.diagnostics {
                            lines.push_str(&diagnostic_json(diagnostic, &source).to_string());
                            lines.push('\n');
                        }
                    }
                }
                let file_errors = compiled.diagnostics.iter().filter(|diagnostic| diagnostic.is_error()).count();
                errors += file_errors;
                warnings += compiled.diagnostics.len() - file_errors;
            }
            Err(message) => {
                match arguments.message_format {
                    MessageFormat::Human => crate::say!("error: {message}\n"),
                    MessageFormat::Json => {
                        let object = json!({"file": path.display().to_string(), "code": null, "severity": "error", "message": message});
                        lines.push_str(&object.to_string());
                        lines.push('\n');
                    }
                }
                unreadable += 1;
            }
        }
    }
    print_stdout(&lines)?;
    crate::say!(
        "checked {} file{}: {errors} error{}, {warnings} warning{}{}",
        files.len(),
        plural(files.len()),
        plural(errors),
        plural(warnings),
        if unreadable > 0 { format!(", {unreadable} unreadable") } else { String::new() }
    );
    Ok(if errors + unreadable > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn plural(count: usize) -> &'static str {
    if count == 1 {
        ""
    } else {
        "s"
    }
}
