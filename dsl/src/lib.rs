//! The subsume architecture language.
//!
//! # Snapshot-testing your own architectures
//!
//! [`compile_path`] and [`compile_str`] are the stable entry points: they give the checked
//! plan or every diagnostic, and both have a text form made for golden files and snapshot
//! tools such as insta ([`Checked::plan_text`], [`Failed::rendered`]).
//!
//! ```
//! let text = "architecture mine {
//!     robot obelix
//!     behavior wander {
//!         applicable always
//!         reward { +1 if action == forward
//!                   0 otherwise }
//!     }
//!     subsumption { wander }
//! }";
//! let checked = subsume_dsl::compile_str("mine.arch", text).expect("it compiles");
//! assert_eq!(checked.plan.architecture, "mine");
//! assert!(checked.plan_text().contains("behavior wander"));
//!
//! let failed = subsume_dsl::compile_str("bad.arch", &text.replace("forward", "forwards")).unwrap_err();
//! assert_eq!(failed.diagnostics[0].code.as_str(), "E0105");
//! assert!(failed.rendered().contains("--> bad.arch:5:"));
//! ```
//!
//! The pipeline, one module per stage: [`parse`] (text to syntax tree, the only user of pest),
//! [`lower`] (syntax tree to [`plan::Plan`], resolving names against a [`robot::RobotProfile`]),
//! [`validate`] (graph checks on the plan). [`emit`] renders a plan; [`diagnostic`] renders
//! problems. [`compile`] runs the whole pipeline. [`format`] lays a file out canonically;
//! [`outline`] lists what a file defines and uses, for editors.

pub mod ast;
pub mod diagnostic;
pub mod emit;
pub mod file_problems;
pub mod format;
pub mod lower;
pub mod outline;
pub mod overrides;
pub mod parse;
pub mod plan;
pub mod robot;
pub mod source;
pub mod suggest;
pub mod user_file;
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
    // The graph checks run beside every other error, unless an error broke the graph itself
    // (a behavior declared twice, wiring missing or naming what does not exist): then they
    // would only repeat it.
    if !diagnostics.iter().any(|diagnostic| diagnostic.is_error() && breaks_the_graph(diagnostic.code)) {
        // Beside other errors only the graph's own errors are kept: a warning such as W0304
        // reads conditions, and a condition that failed to lower would mislead it.
        let clean = !diagnostics.iter().any(Diagnostic::is_error);
        diagnostics
            .extend(validate::validate(&plan, &provenance).into_iter().filter(|found| clean || found.is_error()));
    }
    diagnostics.sort_by_key(|diagnostic| (diagnostic.span.start, diagnostic.code));
    let ok = !diagnostics.iter().any(Diagnostic::is_error);
    Compiled { plan: ok.then_some(plan), profile: profile.filter(|_| ok), diagnostics }
}

/// Errors after which the plan's graph is not the one written, so graph checks are skipped.
fn breaks_the_graph(code: Code) -> bool {
    matches!(
        code,
        Code::DuplicateBehavior
            | Code::BadWiringCount
            | Code::UnwiredBehavior
            | Code::UndeclaredBehavior
            | Code::RepeatedInChain
            | Code::MissingStart
            | Code::UnknownState
            | Code::MultipleChains
            | Code::DuplicateItem
            | Code::UnknownRobot
            | Code::MissingRobot
    )
}

/// A file that compiled: its plan, the robot profile it was resolved against, and any warnings.
#[derive(Debug, Clone)]
pub struct Checked {
    pub source: SourceFile,
    pub plan: Plan,
    pub profile: RobotProfile,
    pub warnings: Vec<Diagnostic>,
}

impl Checked {
    /// The plan's stable text, the form to snapshot: it changes only when the plan does.
    pub fn plan_text(&self) -> String {
        emit::plan_text(&self.plan)
    }
}

/// A file that did not compile: every diagnostic, errors and warnings, in file order.
#[derive(Debug, Clone)]
pub struct Failed {
    pub source: SourceFile,
    pub diagnostics: Vec<Diagnostic>,
}

impl Failed {
    /// Every diagnostic rendered as `subsume check` shows it (without colour), to snapshot.
    pub fn rendered(&self) -> String {
        self.diagnostics
            .iter()
            .map(|diagnostic| diagnostic::render(diagnostic, &self.source, diagnostic::Colour::Plain))
            .collect::<Vec<_>>()
            .join("\n\n")
    }
}

impl std::fmt::Display for Failed {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(&self.rendered())
    }
}

impl std::error::Error for Failed {}

fn checked_or_failed(source: SourceFile, compiled: Compiled) -> Result<Checked, Failed> {
    match (compiled.plan, compiled.profile) {
        (Some(plan), Some(profile)) => Ok(Checked { source, plan, profile, warnings: compiled.diagnostics }),
        _ => Err(Failed { source, diagnostics: compiled.diagnostics }),
    }
}

/// Compiles architecture text against the built-in robot profiles and those in a `robots/`
/// folder of the working directory. `name` names the text in diagnostics.
pub fn compile_str(name: &str, text: &str) -> Result<Checked, Failed> {
    let (source, compiled) =
        compile_bytes(name, text.as_bytes(), &ProfileLibrary::for_architecture(std::path::Path::new(name)));
    checked_or_failed(source, compiled)
}

/// Reads and compiles an architecture file, finding robot profiles as `subsume` does (see
/// [`ProfileLibrary::for_architecture`]). A file that cannot be read is one diagnostic.
pub fn compile_path(path: impl AsRef<std::path::Path>) -> Result<Checked, Failed> {
    let path = path.as_ref();
    let name = path.display().to_string();
    match user_file::read_bytes(path) {
        Ok(bytes) => {
            let (source, compiled) = compile_bytes(&name, &bytes, &ProfileLibrary::for_architecture(path));
            checked_or_failed(source, compiled)
        }
        Err(error) => Err(Failed {
            source: SourceFile::new(&name, ""),
            diagnostics: vec![Diagnostic::new(
                Code::EmptyFile,
                Span::new(0, 0),
                format!("cannot read {name}: {error}"),
            )
            .with_label("unreadable")],
        }),
    }
}

/// Formats raw bytes, as read from a file, in the canonical layout ([`format`]): the formatted
/// text, or the diagnostic that stops the file from being read (not UTF-8, a syntax error).
pub fn format_bytes(name: &str, bytes: &[u8]) -> Result<String, Failed> {
    let text = match std::str::from_utf8(bytes) {
        Ok(text) => source::normalise_text(text),
        Err(_) => {
            let (source, compiled) = compile_bytes(name, bytes, &ProfileLibrary::default());
            return Err(Failed { source, diagnostics: compiled.diagnostics });
        }
    };
    format::format_text(&text)
        .map_err(|diagnostic| Failed { source: SourceFile::new(name, text), diagnostics: vec![diagnostic] })
}

/// Compiles raw bytes, as read from a file: text that is not UTF-8 is one diagnostic. Returns
/// the source as it should be shown in diagnostics.
pub fn compile_bytes(name: &str, bytes: &[u8], profiles: &ProfileLibrary) -> (SourceFile, Compiled) {
    match std::str::from_utf8(bytes) {
        Ok(text) => {
            let source = SourceFile::new(name, source::normalise_text(text));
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
