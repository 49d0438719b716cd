//! The compiler's diagnostics as LSP diagnostics: the same values `subsume check` prints.

use super::positions::LineIndex;
use lsp_types::{DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Uri};
use subsume_dsl::diagnostic::Diagnostic;

/// One diagnostic for the editor: its code, its range, the message with the hints under it,
/// and the other places it involves.
pub fn to_lsp(diagnostic: &Diagnostic, uri: &Uri, text: &str, lines: &LineIndex) -> lsp_types::Diagnostic {
    let mut message = diagnostic.message.clone();
    if !diagnostic.label.is_empty() {
        message.push_str(&format!(" ({})", diagnostic.label));
    }
    for hint in &diagnostic.hints {
        message.push_str(&format!("\nhelp: {hint}"));
    }
    message.push_str(&format!("\n`subsume explain {}` says more", diagnostic.code.as_str()));
    let related: Vec<DiagnosticRelatedInformation> = diagnostic
        .related
        .iter()
        .map(|(span, label)| DiagnosticRelatedInformation {
            location: Location::new(uri.clone(), lines.range(text, *span)),
            message: label.clone(),
        })
        .collect();
    lsp_types::Diagnostic {
        range: lines.range(text, diagnostic.span),
        severity: Some(if diagnostic.is_error() { DiagnosticSeverity::ERROR } else { DiagnosticSeverity::WARNING }),
        code: Some(NumberOrString::String(diagnostic.code.as_str().to_string())),
        source: Some("subsume".to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..lsp_types::Diagnostic::default()
    }
}
