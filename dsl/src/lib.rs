//! The subsume architecture language.
//!
//! The pipeline, one module per stage: [`parse`] (text to syntax tree, the only user of pest),
//! [`lower`] (syntax tree to [`plan::Plan`], resolving names against a [`robot::RobotProfile`]),
//! [`validate`] (graph checks on the plan). [`emit`] renders a plan; [`diagnostic`] renders
//! problems. [`compile`] runs the whole pipeline.

pub mod ast;
pub mod diagnostic;
pub mod emit;
pub mod file_problems;
pub mod lower;
pub mod overrides;
pub mod parse;
pub mod plan;
pub mod robot;
pub mod source;
pub mod suggest;
pub mod validate;

use diagnostic::{Code, Diagnostic};
use plan::Plan;
use robot::{ProfileLibrary, RobotProfile};
use source::{SourceFile, Span};

/// What compiling one file produced: the plan and the robot profile it was resolved against
/// when there was no error, and every diagnostic.
#[derive(Debug, Clone)]
pub struct Compiled {
    pub plan: Option<Plan>,
    pub profile: Option<RobotProfile>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Compiled {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Compiles one architecture text: parse, lower, validate. Never panics on any input.
pub fn compile(source: &SourceFile, profiles: &ProfileLibrary) -> Compiled {
    let architecture = match parse::parse(&source.text) {
        Ok(architecture) => architecture,
        Err(diagnostic) => return Compiled { plan: None, profile: None, diagnostics: vec![diagnostic] },
    };
    let lower::Lowered { plan, profile, provenance, mut diagnostics } = lower::lower(&architecture, profiles);
    if !diagnostics.iter().any(Diagnostic::is_error) {
        diagnostics.extend(validate::validate(&plan, &provenance));
    }
    diagnostics.sort_by_key(|diagnostic| (diagnostic.span.start, diagnostic.code));
    let ok = !diagnostics.iter().any(Diagnostic::is_error);
    Compiled { plan: ok.then_some(plan), profile: profile.filter(|_| ok), diagnostics }
}

/// A file's text as the grammar reads it: without a leading byte-order mark, and with old Mac
/// (CR-only) line endings made newlines, so that positions in diagnostics match what an
/// editor shows. CRLF is left as it is (the grammar reads it).
fn normalise_text(text: &str) -> String {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut normal = String::with_capacity(text.len());
    let mut characters = text.chars().peekable();
    while let Some(character) = characters.next() {
        if character == '\r' && characters.peek() != Some(&'\n') {
            normal.push('\n');
        } else {
            normal.push(character);
        }
    }
    normal
}

/// Compiles raw bytes, as read from a file: text that is not UTF-8 is one diagnostic. Returns
/// the source as it should be shown in diagnostics.
pub fn compile_bytes(name: &str, bytes: &[u8], profiles: &ProfileLibrary) -> (SourceFile, Compiled) {
    match std::str::from_utf8(bytes) {
        Ok(text) => {
            let source = SourceFile::new(name, normalise_text(text));
            let compiled = compile(&source, profiles);
            (source, compiled)
        }
        Err(error) => {
            let source = SourceFile::new(name, String::from_utf8_lossy(bytes).into_owned());
            let offset = String::from_utf8_lossy(&bytes[..error.valid_up_to()]).len();
            let diagnostic =
                Diagnostic::new(Code::NotUtf8, Span::new(offset, offset + 1), "the file is not valid UTF-8")
                    .with_label("this byte starts an invalid sequence")
                    .with_hint("save the file as UTF-8");
            (source, Compiled { plan: None, profile: None, diagnostics: vec![diagnostic] })
        }
    }
}
