//! One open document: its text, what it defines, the robot it names, and its diagnostics.

use super::diagnostics::to_lsp;
use super::positions::LineIndex;
use lsp_types::Uri;
use std::path::PathBuf;
use subsume_dsl::outline::{outline, Outline, SymbolKind};
use subsume_dsl::robot::{ProfileLibrary, RobotProfile};
use subsume_dsl::source::SourceFile;

pub struct Document {
    pub uri: Uri,
    pub text: String,
    pub lines: LineIndex,
    /// The file on disk, when the document is one; robot profiles are found beside it.
    pub path: Option<PathBuf>,
    /// The outline of the text, when it parses.
    pub outline: Option<Outline>,
    /// The `let` and behavior names of the last text that parsed: completion goes on offering
    /// them while the file is half typed.
    pub known_lets: Vec<String>,
    pub known_behaviors: Vec<String>,
    /// The robot the file names (`obelix` until it names one that is found).
    pub profile: Option<RobotProfile>,
}

impl Document {
    pub fn new(uri: Uri, text: String) -> Document {
        let path = file_path(&uri);
        let mut document = Document {
            uri,
            lines: LineIndex::new("", 0),
            text: String::new(),
            path,
            outline: None,
            known_lets: Vec::new(),
            known_behaviors: Vec::new(),
            profile: None,
        };
        document.update(text);
        document
    }

    /// Takes the editor's text as the compiler reads a file (`subsume check` and the server
    /// must agree): without a byte-order mark, CR-only line ends made newlines. Positions stay
    /// the editor's: a kept mark is one unit on the first line (`LineIndex`).
    pub fn update(&mut self, text: String) {
        let marked = text.starts_with('\u{feff}');
        let text = subsume_dsl::source::normalise_text(&text);
        self.lines = LineIndex::new(&text, u32::from(marked));
        self.text = text;
        self.outline = outline(&self.text);
        if let Some(outline) = &self.outline {
            let names = |kind: SymbolKind| -> Vec<String> {
                outline
                    .architecture
                    .children
                    .iter()
                    .filter(|symbol| symbol.kind == kind)
                    .map(|s| s.name.clone())
                    .collect()
            };
            self.known_lets = names(SymbolKind::Let);
            self.known_behaviors = names(SymbolKind::Behavior);
        }
        let robot = robot_named(&self.text).unwrap_or_else(|| "obelix".to_string());
        self.profile = self.library().find(&robot).ok().flatten().or_else(|| self.profile.take());
    }

    /// The robot profiles this document's architecture can name: the compiler's own search
    /// (`robots/` beside the file, one level up, in the working directory, then built in).
    pub(crate) fn library(&self) -> ProfileLibrary {
        match &self.path {
            Some(path) => ProfileLibrary::for_architecture(path),
            None => ProfileLibrary::default(),
        }
    }

    fn name(&self) -> String {
        self.path.as_ref().map_or_else(|| self.uri.as_str().to_string(), |path| path.display().to_string())
    }

    /// Every diagnostic of the text, as `subsume check` finds them.
    pub fn diagnostics(&self) -> Vec<lsp_types::Diagnostic> {
        let source = SourceFile::new(self.name(), self.text.clone());
        let compiled = subsume_dsl::compile(&source, &self.library());
        compiled.diagnostics.iter().map(|diagnostic| to_lsp(diagnostic, &self.uri, &self.text, &self.lines)).collect()
    }
}

/// The robot a text names (`robot NAME`), read from the text itself so that it is known while
/// the file does not parse.
fn robot_named(text: &str) -> Option<String> {
    text.lines().find_map(|line| {
        let code = &line[..subsume_dsl::source::comment_start(line).unwrap_or(line.len())];
        let mut words = code.split_whitespace();
        while let Some(word) = words.next() {
            if word == "robot" {
                return words
                    .next()
                    .map(|name| name.trim_matches(|c: char| !c.is_alphanumeric() && c != '_').to_string());
            }
        }
        None
    })
}

/// The path of a `file:` URI, percent-decoded.
fn file_path(uri: &Uri) -> Option<PathBuf> {
    let rest = uri.as_str().strip_prefix("file://")?;
    let bytes = rest.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut index = 0;
    while index < bytes.len() {
        let hex = |offset: usize| bytes.get(index + offset).and_then(|&byte| (byte as char).to_digit(16));
        match (bytes[index], hex(1), hex(2)) {
            (b'%', Some(high), Some(low)) => {
                decoded.push((high * 16 + low) as u8);
                index += 3;
            }
            (byte, _, _) => {
                decoded.push(byte);
                index += 1;
            }
        }
    }
    String::from_utf8(decoded).ok().map(PathBuf::from)
}
