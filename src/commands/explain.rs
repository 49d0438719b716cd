//! `subsume explain CODE`: what a diagnostic code means and an example that produces it, read
//! from the language reference's table of codes (built in), so the two always agree.

use std::process::ExitCode;
use subsume_dsl::diagnostic::Code;

#[derive(clap::Args)]
pub struct ExplainArguments {
    /// A diagnostic code, such as `E0308` or `w0310`.
    pub code: String,
}

const LANGUAGE_REFERENCE: &str = include_str!("../../docs/language.md");

/// The reference's row for `code`: what it means, and its example.
pub fn explanation(code: Code) -> Option<(String, String)> {
    let prefix = format!("| {} |", code.as_str());
    let row = LANGUAGE_REFERENCE.lines().find(|line| line.starts_with(&prefix))?;
    let cells: Vec<&str> = row.trim_matches('|').split(" | ").map(str::trim).collect();
    Some((cells.get(1)?.to_string(), cells.get(2)?.to_string()))
}

pub fn run(arguments: &ExplainArguments) -> Result<ExitCode, String> {
    let Some(code) = Code::from_code_str(arguments.code.trim()) else {
        let codes: Vec<&str> = Code::ALL.iter().map(|code| code.as_str()).collect();
        let hint = subsume_dsl::suggest::did_you_mean(&arguments.code.to_ascii_uppercase(), codes.iter().copied())
            .map_or(String::new(), |hint| format!("; {hint}"));
        return Err(format!("`{}` is no diagnostic code{hint} (codes: {})", arguments.code, codes.join(", ")));
    };
    let (meaning, example) = explanation(code)
        .ok_or_else(|| format!("internal error: docs/language.md has no row for {}", code.as_str()))?;
    let kind = if code.as_str().starts_with('W') { "warning" } else { "error" };
    let example = example.replace('`', "");
    let text = format!(
        "{} ({kind}): {}\n\nExample ({}):\n  {}\n\nEvery code, with the language around it: docs/language.md (section \"Diagnostics\").\n",
        code.as_str(),
        meaning.replace('`', ""),
        example.split(':').next().unwrap_or_default().trim(),
        example.split_once(": ").map_or(example.as_str(), |(_, rest)| rest).trim()
    );
    crate::output::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_has_an_explanation() {
        for code in Code::ALL {
            let (meaning, example) = explanation(*code).unwrap_or_else(|| panic!("no row for {}", code.as_str()));
            assert!(!meaning.is_empty() && example.contains(code.as_str()), "{}: {meaning} / {example}", code.as_str());
        }
    }
}
