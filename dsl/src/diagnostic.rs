//! Errors as data: every problem the front end finds is a `Diagnostic`, gathered, never thrown.

use crate::source::{floor_char_boundary, SourceFile, Span};
use annotate_snippets::{Level, Renderer, Snippet};
use serde::Serialize;

/// How bad a diagnostic is. Errors stop compilation; warnings do not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Severity {
    Warning,
    Error,
}

/// Stable diagnostic codes. The number never changes meaning once published; the language
/// reference (`docs/language.md`) lists each with an example, and `tests/diagnostics/` holds
/// one failing file per code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum Code {
    /// The text does not match the grammar.
    SyntaxError,
    /// The file holds nothing but whitespace and comments.
    EmptyFile,
    /// The file is not valid UTF-8.
    NotUtf8,
    /// Parentheses nest deeper than the front end allows.
    NestingTooDeep,
    /// A condition expands (through its `let`s) to more tests than the front end allows.
    ExpressionTooLarge,
    /// A name in an expression is not a percept, a `let`, or a keyword.
    UnknownName,
    /// `robot X` names no known robot profile.
    UnknownRobot,
    /// `sonar.X` names no sonar group of the robot.
    UnknownSonarGroup,
    /// `sonar.group.X` names no range bin of the robot.
    UnknownSonarBin,
    /// An action name that the robot does not have.
    UnknownAction,
    /// A learner setting or argument that does not exist.
    UnknownSetting,
    /// A setting value of the wrong kind (`method = hamming(1)`).
    BadSettingValue,
    /// `expired` used anywhere but as a whole FSM guard.
    MisplacedExpired,
    /// `prev.` applied to something that has no previous value, or twice.
    BadPrev,
    /// A list of sonar bits used where a truth value is needed.
    UnreducedSonar,
    /// Two behaviors of one name.
    DuplicateBehavior,
    /// Two `let`s of one name, or a `let` that hides a built-in name.
    DuplicateLet,
    /// `let`s that refer to each other in a cycle.
    LetCycle,
    /// A setting, block or clause given twice where one is allowed.
    DuplicateItem,
    /// No `robot` line.
    MissingRobot,
    /// No `subsumption` or `fsm` block, or more than one.
    BadWiringCount,
    /// A behavior that is declared but takes no part in the wiring.
    UnwiredBehavior,
    /// The wiring names a behavior that is not declared.
    UndeclaredBehavior,
    /// A subsumption chain that names a behavior twice.
    RepeatedInChain,
    /// A subsumption network in which no behavior is always applicable.
    NoDefaultBehavior,
    /// An FSM without `start`.
    MissingStart,
    /// An FSM rule enters a state that does not exist.
    UnknownState,
    /// A state that no sequence of rules reaches from `start`.
    UnreachableState,
    /// A state that can never give up control: no `expired` rule and no way out.
    NoExpiredRule,
    /// A reward list without `otherwise`.
    MissingOtherwise,
    /// Cases written after `otherwise`, which can never be chosen.
    UnreachableCase,
    /// `action in { }`: a test of no action, which never holds.
    EmptyActionSet,
    /// A learned behavior without a reward list.
    MissingReward,
    /// A parameter outside its range.
    OutOfRange,
    /// `generalize` together with `method = clustering(..)`.
    GeneralizeWithClustering,
    /// A setting that only means something in the other kind of wiring.
    IgnoredSetting,
    /// More than one subsumption chain.
    MultipleChains,
    /// An FSM rule that an earlier rule with the same condition, tried in the same state, shadows.
    ShadowedRule,
}

impl Code {
    /// Every code, in the order of the reference.
    pub const ALL: &'static [Code] = &[
        Code::SyntaxError,
        Code::EmptyFile,
        Code::NotUtf8,
        Code::NestingTooDeep,
        Code::ExpressionTooLarge,
        Code::UnknownName,
        Code::UnknownRobot,
        Code::UnknownSonarGroup,
        Code::UnknownSonarBin,
        Code::UnknownAction,
        Code::UnknownSetting,
        Code::BadSettingValue,
        Code::MisplacedExpired,
        Code::BadPrev,
        Code::UnreducedSonar,
        Code::EmptyActionSet,
        Code::DuplicateBehavior,
        Code::DuplicateLet,
        Code::LetCycle,
        Code::DuplicateItem,
        Code::MissingRobot,
        Code::BadWiringCount,
        Code::UnwiredBehavior,
        Code::UndeclaredBehavior,
        Code::RepeatedInChain,
        Code::NoDefaultBehavior,
        Code::MissingStart,
        Code::UnknownState,
        Code::UnreachableState,
        Code::NoExpiredRule,
        Code::MissingOtherwise,
        Code::UnreachableCase,
        Code::MissingReward,
        Code::OutOfRange,
        Code::GeneralizeWithClustering,
        Code::IgnoredSetting,
        Code::MultipleChains,
        Code::ShadowedRule,
    ];

    /// The stable code string, `E` for errors and `W` for warnings.
    pub fn as_str(self) -> &'static str {
        match self {
            Code::SyntaxError => "E0001",
            Code::EmptyFile => "E0002",
            Code::NotUtf8 => "E0003",
            Code::NestingTooDeep => "E0004",
            Code::ExpressionTooLarge => "E0005",
            Code::UnknownName => "E0101",
            Code::UnknownRobot => "E0102",
            Code::UnknownSonarGroup => "E0103",
            Code::UnknownSonarBin => "E0104",
            Code::UnknownAction => "E0105",
            Code::UnknownSetting => "E0106",
            Code::BadSettingValue => "E0107",
            Code::MisplacedExpired => "E0108",
            Code::BadPrev => "E0109",
            Code::UnreducedSonar => "E0110",
            Code::EmptyActionSet => "W0111",
            Code::DuplicateBehavior => "E0201",
            Code::DuplicateLet => "E0202",
            Code::LetCycle => "E0203",
            Code::DuplicateItem => "E0204",
            Code::MissingRobot => "E0205",
            Code::BadWiringCount => "E0206",
            Code::UnwiredBehavior => "E0301",
            Code::UndeclaredBehavior => "E0302",
            Code::RepeatedInChain => "E0303",
            Code::NoDefaultBehavior => "W0304",
            Code::MissingStart => "E0305",
            Code::UnknownState => "E0306",
            Code::UnreachableState => "E0307",
            Code::NoExpiredRule => "E0308",
            Code::MissingOtherwise => "E0401",
            Code::UnreachableCase => "W0402",
            Code::MissingReward => "E0403",
            Code::OutOfRange => "E0501",
            Code::GeneralizeWithClustering => "E0502",
            Code::IgnoredSetting => "W0503",
            Code::MultipleChains => "E0309",
            Code::ShadowedRule => "W0310",
        }
    }

    /// The severity a code always has.
    pub fn severity(self) -> Severity {
        if self.as_str().starts_with('W') {
            Severity::Warning
        } else {
            Severity::Error
        }
    }

    /// Looks a code up by its string, for `subsume explain`-style tooling and tests.
    pub fn from_code_str(text: &str) -> Option<Code> {
        Code::ALL.iter().copied().find(|code| code.as_str().eq_ignore_ascii_case(text))
    }
}

/// One problem found in one file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    pub message: String,
    pub span: Span,
    /// A short note printed under the caret.
    pub label: String,
    /// Advice printed as `help:` lines, such as "did you mean `front`?".
    pub hints: Vec<String>,
    /// Other places the problem involves, each with its label ("first definition here").
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub related: Vec<(Span, String)>,
}

impl Diagnostic {
    pub fn new(code: Code, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            code,
            severity: code.severity(),
            message: message.into(),
            span,
            label: String::new(),
            hints: Vec::new(),
            related: Vec::new(),
        }
    }

    /// Adds another place the problem involves, labelled at its own line and column.
    pub fn with_related(mut self, span: Span, label: impl Into<String>) -> Diagnostic {
        self.related.push((span, label.into()));
        self
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = label.into();
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hints.push(hint.into());
        self
    }

    /// Adds a hint only when there is one, so callers can pass a suggestion that may be absent.
    pub fn with_optional_hint(mut self, hint: Option<String>) -> Diagnostic {
        if let Some(hint) = hint {
            self.hints.push(hint);
        }
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Whether rendered diagnostics carry terminal colour codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colour {
    Plain,
    Terminal,
}

/// Renders one diagnostic the way rustc does: `error[E0101]: ...`, then `--> path:line:col`,
/// the source line and a caret under the span, then the hints.
pub fn render(diagnostic: &Diagnostic, source: &SourceFile, colour: Colour) -> String {
    let renderer = match colour {
        Colour::Plain => Renderer::plain(),
        Colour::Terminal => Renderer::styled(),
    };
    let level = match diagnostic.severity {
        Severity::Error => Level::Error,
        Severity::Warning => Level::Warning,
    };
    let clamp = |span: Span| {
        let start = floor_char_boundary(&source.text, span.start.min(source.text.len()));
        (start, floor_char_boundary(&source.text, span.end.min(source.text.len())).max(start))
    };
    // The main span first, then the related ones; a secondary label is drawn with `-` and no
    // level prefix (annotate-snippets gives only error and warning annotations no prefix; a
    // warning one is drawn with `-`).
    let mut marks: Vec<(usize, usize, Level, &str)> = Vec::new();
    let (start, end) = clamp(diagnostic.span);
    marks.push((start, end, level, &diagnostic.label));
    for (span, label) in &diagnostic.related {
        let (start, end) = clamp(*span);
        marks.push((start, end, Level::Warning, label));
    }
    let shown_text = crate::source::printable(&source.text);
    let title = crate::source::printable(&diagnostic.message);
    let mut message = level.title(&title).id(diagnostic.code.as_str());
    // annotate-snippets needs a non-empty text to place a caret; an empty file has only the title.
    if !source.text.is_empty() {
        for window in snippet_windows(source, &marks) {
            let mut snippet = Snippet::source(&shown_text[window.start..window.end])
                .origin(&source.name)
                .line_start(window.line)
                .fold(true);
            for (start, end, level, label) in &marks[..] {
                if *start >= window.start && *end <= window.end {
                    snippet = snippet.annotation(level.span(start - window.start..end - window.start).label(label));
                }
            }
            message = message.snippet(snippet);
        }
    }
    for hint in &diagnostic.hints {
        message = message.footer(Level::Help.title(hint));
    }
    let mut text = renderer.render(message).to_string();
    if source.text.is_empty() {
        text.push_str(&format!("\n --> {}", source.name));
    }
    text
}

/// A stretch of whole lines of a source shown as one snippet: bytes `start..end`, the first
/// of them on line `line`.
struct SnippetWindow {
    start: usize,
    end: usize,
    line: usize,
}

/// chosen: marks more than this many lines apart are shown as separate snippets of the file,
/// as rustc shows far-apart labels.
const LINES_BETWEEN_SNIPPETS: usize = 12;

/// The windows of whole lines that show `marks`: only the lines around them, so that drawing a
/// diagnostic costs its lines, not the file's (50,000 diagnostics of a 750 KB file took minutes
/// when each was drawn over the whole text). Marks close together share a window.
fn snippet_windows(source: &SourceFile, marks: &[(usize, usize, Level, &str)]) -> Vec<SnippetWindow> {
    let text = &source.text;
    let line_start = |offset: usize| text[..offset].rfind('\n').map_or(0, |at| at + 1);
    let line_end = |offset: usize| text[offset..].find('\n').map_or(text.len(), |at| offset + at);
    let mut ranges: Vec<(usize, usize)> = marks.iter().map(|(start, end, _, _)| (*start, *end)).collect();
    ranges.sort_unstable();
    let mut windows: Vec<SnippetWindow> = Vec::new();
    for (start, end) in ranges {
        let (first, _) = source.line_column(start);
        match windows.last_mut() {
            Some(window)
                if window.end >= start || first <= source.line_column(window.end).0 + LINES_BETWEEN_SNIPPETS =>
            {
                window.end = window.end.max(line_end(end));
            }
            _ => windows.push(SnippetWindow { start: line_start(start), end: line_end(end), line: first }),
        }
    }
    // The window of the main mark (the first) leads, so that `-->` names where the problem is.
    if let Some(main) = windows.iter().position(|window| window.start <= marks[0].0 && marks[0].1 <= window.end) {
        let first = windows.remove(main);
        windows.insert(0, first);
    }
    windows
}

/// The `path:line:col` of a diagnostic, for one-line summaries and machine consumers.
pub fn location(diagnostic: &Diagnostic, source: &SourceFile) -> String {
    let (line, column) = source.line_column(diagnostic.span.start);
    format!("{}:{}:{}", source.name, line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagnostic is drawn from the lines around its marks: far-apart marks get a snippet
    /// each (the main one first), marks close together share one, and the lines between far
    /// marks are not part of the drawing.
    #[test]
    fn far_apart_marks_are_drawn_as_separate_snippets_of_their_own_lines() {
        let mut text = String::from("first line\n");
        for index in 0..1000 {
            text.push_str(&format!("filler {index}\n"));
        }
        text.push_str("last line\n");
        let source = SourceFile::new("f.arch", text.clone());
        let first = text.find("first").unwrap();
        let last = text.find("last").unwrap();
        let diagnostic = Diagnostic::new(Code::DuplicateBehavior, Span::new(last, last + 4), "twice")
            .with_label("second")
            .with_related(Span::new(first, first + 5), "first here");
        let drawn = render(&diagnostic, &source, Colour::Plain);
        let main = drawn.find("--> f.arch:1002:1").expect(&drawn);
        let related = drawn.find("::: f.arch:1:1").expect(&drawn);
        assert!(main < related, "{drawn}");
        assert!(!drawn.contains("filler"), "{drawn}");
        let near = text.find("filler 3").unwrap();
        let diagnostic = Diagnostic::new(Code::DuplicateBehavior, Span::new(near, near + 6), "twice")
            .with_related(Span::new(first, first + 5), "first here");
        let drawn = render(&diagnostic, &source, Colour::Plain);
        assert!(!drawn.contains(":::"), "{drawn}");
        assert!(drawn.contains("filler 3") && !drawn.contains("filler 4"), "{drawn}");
    }
}
