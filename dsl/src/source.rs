//! Source files and byte spans: the one place that knows where text came from.

use serde::{Deserialize, Serialize};

/// A half-open byte range into one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    /// The smallest span that covers both.
    pub fn join(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

/// A named piece of text: a file on disk, an embedded file or a string given on the command line.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// The name shown in diagnostics, usually the path as the user typed it.
    pub name: String,
    pub text: String,
    /// Where each line starts, made on the first position asked for: a file with 50,000
    /// diagnostics is then indexed once, not once per diagnostic.
    line_starts: std::sync::OnceLock<Vec<usize>>,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> SourceFile {
        SourceFile { name: name.into(), text: text.into(), line_starts: std::sync::OnceLock::new() }
    }

    /// One-based line and column (in characters) of a byte offset, clamped to the text.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = floor_char_boundary(&self.text, offset.min(self.text.len()));
        let starts = self.line_starts.get_or_init(|| {
            std::iter::once(0).chain(self.text.match_indices('\n').map(|(index, _)| index + 1)).collect()
        });
        let line = starts.partition_point(|&start| start <= offset);
        let line_start = starts[line - 1];
        let column = self.text[line_start..offset].chars().count() + 1;
        (line, column)
    }
}

/// A file's text as the grammar reads it: without a leading byte-order mark, and with old Mac
/// (CR-only) line endings made newlines, so that positions in diagnostics match what an
/// editor shows. CRLF is left as it is (the grammar reads it). Every byte keeps its offset but
/// the mark's three, so that an editor holding the text as it was maps positions by that alone.
pub fn normalise_text(text: &str) -> String {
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

/// `text` as it may be shown on a terminal: a control character (an escape sequence could
/// recolour, move or retitle the user's terminal; a NUL ends a C string) or a bidirectional
/// override (which can make shown text read otherwise than it parses) becomes a visible
/// stand-in of the same length in bytes, so that every span into the text still fits.
/// Tabs and line ends are kept.
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    let hidden = |character: char| {
        (character.is_control() && !matches!(character, '\t' | '\n' | '\r'))
            || matches!(character, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
    };
    if !text.chars().any(hidden) {
        return std::borrow::Cow::Borrowed(text);
    }
    let shown: String = text
        .chars()
        .map(|character| match character {
            character if !hidden(character) => character,
            // One, two or three bytes, as the character replaced.
            character if character.len_utf8() == 1 => '?',
            character if character.len_utf8() == 2 => '\u{bf}',
            _ => '\u{fffd}',
        })
        .collect();
    std::borrow::Cow::Owned(shown)
}

/// The largest char boundary at or below `offset`, so that slicing never panics.
pub fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    while offset > 0 && !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// Where the comment of a line starts (`#` or `//` to the end of the line), if it has one. The
/// language has no strings, so the first `#` or `//` always starts one.
pub fn comment_start(line: &str) -> Option<usize> {
    [line.find('#'), line.find("//")].into_iter().flatten().min()
}
