//! `subsume fmt PATH... [--check]`: architecture files in the one canonical layout, in place;
//! `--check` changes nothing and shows what would change; `-` formats standard input.

use crate::commands::check::architecture_files_in;
use crate::inputs::print_diagnostics_of;
use crate::output::print_stdout;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct FmtArguments {
    /// Architecture files (`.arch`), or folders to search for them; `-` formats standard input
    /// to standard output.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Change nothing: show how each file would change (a unified diff on standard output) and
    /// exit 1 if any would, for CI.
    #[arg(long)]
    pub check: bool,
}

/// What formatting one file found.
enum Outcome {
    AlreadyFormatted,
    Changed,
    /// Not read: not UTF-8 or a syntax error (shown), or unreadable.
    Refused,
}

pub fn run(arguments: &FmtArguments) -> Result<ExitCode, String> {
    if arguments.files.iter().any(|path| path.as_os_str() == "-") {
        if arguments.files.len() > 1 {
            return Err("`-` (standard input) is formatted alone; give files or `-`, not both".into());
        }
        return format_standard_input(arguments.check);
    }
    let files = architecture_files_in(&arguments.files)?;
    let (mut changed, mut refused) = (0usize, 0usize);
    for path in &files {
        match format_file(path, arguments.check)? {
            Outcome::AlreadyFormatted => {}
            Outcome::Changed => changed += 1,
            Outcome::Refused => refused += 1,
        }
    }
    let files_word = |count: usize| if count == 1 { "file" } else { "files" };
    let verb = if arguments.check { "would be reformatted" } else { "reformatted" };
    let mut summary = format!("{changed} of {} {} {verb}", files.len(), files_word(files.len()));
    if refused > 0 {
        summary.push_str(&format!(
            "; {refused} {} could not be read and {} left as {}",
            files_word(refused),
            if refused == 1 { "was" } else { "were" },
            if refused == 1 { "it is" } else { "they are" }
        ));
    }
    crate::say!("{summary}");
    let failed = refused > 0 || (arguments.check && changed > 0);
    Ok(if failed { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn format_file(path: &Path, check: bool) -> Result<Outcome, String> {
    let bytes = match subsume_dsl::user_file::read_bytes(path) {
        Ok(bytes) => bytes,
        Err(error) => {
            crate::say!("error: cannot read {}: {error}\n", path.display());
            return Ok(Outcome::Refused);
        }
    };
    let name = path.display().to_string();
    let formatted = match subsume_dsl::format_bytes(&name, &bytes) {
        Ok(formatted) => formatted,
        Err(failed) => {
            print_diagnostics_of(&failed.source, &failed.diagnostics);
            return Ok(Outcome::Refused);
        }
    };
    if formatted.as_bytes() == bytes.as_slice() {
        return Ok(Outcome::AlreadyFormatted);
    }
    if check {
        let before = String::from_utf8_lossy(&bytes);
        print_stdout(&unified_diff(&before, &formatted, &name))?;
    } else {
        // Formatting keeps every comment and the plan, so rewriting the file loses nothing. It
        // is rewritten in place, once the new text is whole: the file keeps its owner, mode and
        // hard links, a link is written through to its target, and a file the user may not
        // write stays as it is (the open fails), whatever its folder allows.
        let mut file = match std::fs::OpenOptions::new().write(true).open(path) {
            Ok(file) => file,
            Err(error) => {
                crate::say!("error: cannot write {}: {error}; it is left as it was\n", path.display());
                return Ok(Outcome::Refused);
            }
        };
        let rewrite = |file: &mut std::fs::File, text: &[u8]| -> std::io::Result<()> {
            use std::io::{Seek, Write};
            file.seek(std::io::SeekFrom::Start(0))?;
            file.write_all(text)?;
            file.set_len(text.len() as u64)?;
            file.sync_all()
        };
        if let Err(error) = rewrite(&mut file, formatted.as_bytes()) {
            // A full disk part way: the old text is put back (it was read whole), so the file
            // is never left half formatted.
            let restored = rewrite(&mut file, &bytes);
            crate::say!(
                "error: cannot rewrite {}: {error}; {}\n",
                path.display(),
                if restored.is_ok() { "its old text is back as it was" } else { "it may be cut short: restore it" }
            );
            return Ok(Outcome::Refused);
        }
    }
    Ok(Outcome::Changed)
}

fn format_standard_input(check: bool) -> Result<ExitCode, String> {
    let mut bytes = Vec::new();
    std::io::stdin().read_to_end(&mut bytes).map_err(|error| format!("cannot read standard input: {error}"))?;
    match subsume_dsl::format_bytes("<stdin>", &bytes) {
        Ok(formatted) if check => {
            let before = String::from_utf8_lossy(&bytes);
            print_stdout(&unified_diff(&before, &formatted, "<stdin>"))?;
            Ok(if formatted.as_bytes() == bytes.as_slice() { ExitCode::SUCCESS } else { ExitCode::from(1) })
        }
        Ok(formatted) => {
            print_stdout(&formatted)?;
            Ok(ExitCode::SUCCESS)
        }
        Err(failed) => {
            print_diagnostics_of(&failed.source, &failed.diagnostics);
            Err("standard input could not be read as an architecture; nothing was formatted".into())
        }
    }
}

/// A unified diff of a file before and after formatting, as `diff -u` prints it. A minimal
/// diff takes time quadratic in the changes; past two seconds (a file of tens of thousands of
/// changed lines) a correct but longer diff is printed instead. Only the diff's shape can
/// change; the exit status never does.
fn unified_diff(before: &str, after: &str, name: &str) -> String {
    similar::TextDiff::configure()
        .timeout(std::time::Duration::from_secs(2))
        .diff_lines(before, after)
        .unified_diff()
        .context_radius(2)
        .header(name, &format!("{name} (formatted)"))
        .to_string()
}
