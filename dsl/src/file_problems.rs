//! Problems of a settings file (a world, a robot profile, a study): TOML checked field by
//! field, and shown the way the language's diagnostics are, every problem of the file at once,
//! each under the line and column of the field it names, with its hints.

use crate::diagnostic::Colour;
use crate::source::{floor_char_boundary, SourceFile, Span};
use annotate_snippets::{Level, Renderer, Snippet};

/// One problem of one field.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldProblem {
    /// The field as a path (`arena.width`, `obstacles[2].center`); empty for the whole file.
    pub field: String,
    pub message: String,
    /// Where the field is written; found from `field` when the problem is gathered.
    pub span: Option<Span>,
    pub hints: Vec<String>,
}

impl FieldProblem {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> FieldProblem {
        FieldProblem { field: field.into(), message: message.into(), span: None, hints: Vec::new() }
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> FieldProblem {
        self.hints.push(hint.into());
        self
    }
}

/// Every problem found in one settings file, with the text they point into. The text is
/// empty when the file was edited in memory (by `--set`), and then problems name fields only.
#[derive(Debug, Clone)]
pub struct FileProblems {
    pub source: SourceFile,
    pub problems: Vec<FieldProblem>,
}

impl FileProblems {
    /// Gathers problems of `source`, placing each at the field it names.
    pub fn new(source: SourceFile, mut problems: Vec<FieldProblem>) -> FileProblems {
        let document = toml_edit::ImDocument::parse(source.text.as_str()).ok();
        for problem in &mut problems {
            if problem.span.is_none() {
                problem.span = document.as_ref().and_then(|document| field_span(document, &problem.field));
            }
        }
        FileProblems { source, problems }
    }

    /// One problem that concerns the whole file (it cannot be read, say).
    pub fn whole_file(name: &str, message: impl Into<String>) -> FileProblems {
        FileProblems::new(SourceFile::new(name, ""), vec![FieldProblem::new("", message)])
    }

    /// The problem a TOML parser or serde reported: a syntax error, a wrong type, an unknown
    /// or missing field. `words` rewords serde's messages in the file author's terms.
    pub fn from_toml_error(
        source: SourceFile,
        error: &toml::de::Error,
        words: &dyn Fn(&str) -> String,
    ) -> FileProblems {
        let message = words(error.message().trim());
        // A missing field is reported at its table, named as the field that is missing.
        let missing = message.strip_prefix("missing field `").and_then(|rest| rest.split('`').next());
        let span = error.span().map(|span| Span::new(span.start, span.end));
        let place = span.and_then(|span| {
            let document = toml_edit::ImDocument::parse(source.text.as_str()).ok()?;
            field_containing(document.as_table(), span.start, "")
        });
        let field = match (place, missing) {
            (Some(table), Some(name)) => format!("{table}.{name}"),
            (None, Some(name)) => name.to_string(),
            (Some(place), None) => place,
            (None, None) => String::new(),
        };
        let problem = FieldProblem { field, message, span, hints: Vec::new() };
        FileProblems { source, problems: vec![problem] }
    }

    /// Renders every problem as the language's diagnostics are rendered: the message, then
    /// `--> file:line:col`, the line with a caret under the field, and `help:` lines.
    pub fn render(&self, colour: Colour) -> String {
        let renderer = match colour {
            Colour::Plain => Renderer::plain(),
            Colour::Terminal => Renderer::styled(),
        };
        let text = &*crate::source::printable(&self.source.text);
        let mut rendered = Vec::new();
        for problem in &self.problems {
            let label = if problem.field.is_empty() { String::new() } else { format!("in `{}`", problem.field) };
            let title = crate::source::printable(&problem.message);
            let mut message = Level::Error.title(&title);
            let span = problem.span.filter(|_| !text.is_empty());
            if let Some(span) = span {
                let start = floor_char_boundary(text, span.start.min(text.len()));
                let end = floor_char_boundary(text, span.end.min(text.len())).max(start);
                // A caret is placed on the first line of a long value (a whole table, say).
                let end = text[start..end].find('\n').map_or(end, |newline| start + newline.max(1));
                message = message.snippet(
                    Snippet::source(text)
                        .origin(&self.source.name)
                        .line_start(1)
                        .fold(true)
                        .annotation(Level::Error.span(start..end).label(&label)),
                );
            }
            for hint in &problem.hints {
                message = message.footer(Level::Help.title(hint));
            }
            let mut one = renderer.render(message).to_string().trim_end().to_string();
            if span.is_none() {
                one.push_str(&format!("\n --> {}", self.source.name));
                if !label.is_empty() {
                    one.push_str(&format!(" ({label})"));
                }
            }
            rendered.push(one);
        }
        rendered.join("\n\n")
    }

    /// Whether any problem concerns `field` or a field inside it.
    pub fn concerns(&self, field: &str) -> bool {
        self.problems.iter().any(|problem| problem.field == field || problem.field.starts_with(&format!("{field}.")))
    }
}

/// One line per problem: `file:line:col: field `x`: message`.
impl std::fmt::Display for FileProblems {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (index, problem) in self.problems.iter().enumerate() {
            if index > 0 {
                writeln!(formatter)?;
            }
            write!(formatter, "{}", self.source.name)?;
            if let Some(span) = problem.span.filter(|_| !self.source.text.is_empty()) {
                let (line, column) = self.source.line_column(span.start);
                write!(formatter, ":{line}:{column}")?;
            }
            if problem.field.is_empty() {
                write!(formatter, ": {}", problem.message)?;
            } else {
                write!(formatter, ": field `{}`: {}", problem.field, problem.message)?;
            }
            for hint in &problem.hints {
                write!(formatter, " ({hint})")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for FileProblems {}

/// A place in a TOML document while a field path is followed.
#[derive(Clone, Copy)]
enum Node<'a> {
    Item(&'a toml_edit::Item),
    Table(&'a toml_edit::Table),
    Value(&'a toml_edit::Value),
}

impl<'a> Node<'a> {
    fn table(self) -> Option<&'a dyn toml_edit::TableLike> {
        match self {
            Node::Item(item) => item.as_table_like(),
            Node::Table(table) => Some(table),
            Node::Value(value) => value.as_inline_table().map(|table| table as &dyn toml_edit::TableLike),
        }
    }

    fn element(self, index: usize) -> Option<Node<'a>> {
        match self {
            Node::Item(toml_edit::Item::ArrayOfTables(tables)) => tables.get(index).map(Node::Table),
            Node::Item(item) => item.as_array().and_then(|array| array.get(index)).map(Node::Value),
            Node::Value(value) => value.as_array().and_then(|array| array.get(index)).map(Node::Value),
            Node::Table(_) => None,
        }
    }

    fn span(self) -> Option<std::ops::Range<usize>> {
        match self {
            Node::Item(item) => item.span(),
            Node::Table(table) => table.span(),
            Node::Value(value) => value.span(),
        }
    }
}

/// Where a field (`arena.width`, `obstacles[2].center`, `sonar.units[3].facing_deg`) is
/// written: its value, or as far along the path as the document goes (the table that lacks a
/// missing field).
fn field_span(document: &toml_edit::ImDocument<&str>, field: &str) -> Option<Span> {
    if field.is_empty() {
        return None;
    }
    let mut node = Node::Table(document.as_table());
    let mut found = None;
    for segment in field.split('.') {
        let (name, indices) = match segment.split_once('[') {
            Some((name, rest)) => (name, Some(rest)),
            None => (segment, None),
        };
        let Some((key, item)) = node.table().and_then(|table| table.get_key_value(name)) else { break };
        found = item.span().or(key.span()).or(found);
        node = Node::Item(item);
        let mut lost = false;
        for index in indices.into_iter().flat_map(|rest| rest.split('[')) {
            match index.trim_end_matches(']').parse::<usize>().ok().and_then(|index| node.element(index)) {
                Some(element) => {
                    found = element.span().or(found);
                    node = element;
                }
                None => lost = true,
            }
        }
        if lost {
            break;
        }
    }
    found.map(|range| Span::new(range.start, range.end))
}

/// The field whose value holds a byte offset (`obstacles[2].center`), found by walking the
/// document's tables.
fn field_containing(table: &dyn toml_edit::TableLike, offset: usize, prefix: &str) -> Option<String> {
    let holds = |span: Option<std::ops::Range<usize>>| span.is_some_and(|span| span.contains(&offset));
    for (key, item) in table.iter() {
        let path = if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") };
        match item {
            toml_edit::Item::ArrayOfTables(tables) => {
                for (index, element) in tables.iter().enumerate() {
                    let path = format!("{path}[{index}]");
                    if let Some(inner) = field_containing(element, offset, &path) {
                        return Some(inner);
                    }
                    if holds(element.span()) {
                        return Some(path);
                    }
                }
            }
            toml_edit::Item::Table(inner) => {
                if let Some(found) = field_containing(inner, offset, &path) {
                    return Some(found);
                }
                if holds(inner.span()) {
                    return Some(path);
                }
            }
            toml_edit::Item::Value(value) if holds(value.span()) => {
                return match value.as_inline_table() {
                    Some(inline) => field_containing(inline, offset, &path).or(Some(path)),
                    None => Some(path),
                }
            }
            _ => {}
        }
    }
    None
}

/// A number as a file's author would write it: `-3`, `0.25`, `1e40`, `1e-46`.
pub fn written_number(value: f64) -> String {
    if value == 0.0 || !value.is_finite() || (1e-4..1e15).contains(&value.abs()) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WORLD: &str = "name = \"w\"\nbox_size = -3\n[arena]\nwidth = 10\n\n[[obstacles]]\ncenter = [1, 2]\n\n[[obstacles]]\ncenter = [3, 4]\nsize = [5, 6]\n";

    fn placed(field: &str) -> String {
        let problems = FileProblems::new(SourceFile::new("w.toml", WORLD), vec![FieldProblem::new(field, "bad")]);
        problems.to_string()
    }

    #[test]
    fn fields_are_placed_at_their_values() {
        assert_eq!(placed("box_size"), "w.toml:2:12: field `box_size`: bad");
        assert_eq!(placed("arena.width"), "w.toml:4:9: field `arena.width`: bad");
        assert_eq!(placed("obstacles[1].size"), "w.toml:11:8: field `obstacles[1].size`: bad");
        assert_eq!(placed("obstacles[1].center[1]"), "w.toml:10:14: field `obstacles[1].center[1]`: bad");
        // A missing field is placed at the table that lacks it.
        assert_eq!(placed("arena.height"), "w.toml:3:1: field `arena.height`: bad");
        assert_eq!(placed(""), "w.toml: bad");
    }

    #[test]
    fn a_parse_error_names_the_field_it_is_in() {
        let text = WORLD.replace("center = [3, 4]", "center = [3, \"x\"]");
        let error = toml::from_str::<toml::Table>(&text).map(|_| ()).and_then(|()| {
            #[derive(serde::Deserialize, Debug)]
            #[allow(dead_code)]
            struct Obstacle {
                center: Vec<f64>,
            }
            #[derive(serde::Deserialize, Debug)]
            #[allow(dead_code)]
            struct File {
                obstacles: Vec<Obstacle>,
            }
            toml::from_str::<File>(&text).map(|_| ())
        });
        let problems =
            FileProblems::from_toml_error(SourceFile::new("w.toml", text), &error.unwrap_err(), &str::to_string);
        assert_eq!(problems.problems[0].field, "obstacles[1].center", "{problems}");
    }

    #[test]
    fn numbers_are_written_as_an_author_would() {
        assert_eq!(written_number(-3.0), "-3");
        assert_eq!(written_number(0.25), "0.25");
        assert_eq!(written_number(1e40), "1e40");
        assert_eq!(written_number(1e-46), "1e-46");
    }

    #[test]
    fn every_problem_is_rendered_with_its_snippet() {
        let problems = FileProblems::new(
            SourceFile::new("w.toml", WORLD),
            vec![
                FieldProblem::new("box_size", "too small").with_hint("use 18"),
                FieldProblem::new("arena.width", "odd"),
            ],
        );
        let text = problems.render(Colour::Plain);
        assert!(text.contains("error: too small"), "{text}");
        assert!(text.contains("--> w.toml:2:12"), "{text}");
        assert!(text.contains("help: use 18"), "{text}");
        assert!(text.contains("--> w.toml:4:9"), "{text}");
        assert!(text.contains("in `arena.width`"), "{text}");
    }
}
