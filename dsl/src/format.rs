//! The formatter: one canonical layout of an architecture file, every comment kept.
//!
//! It lays out the parser's concrete tree (not the syntax tree, which groups items by kind and
//! forgets parentheses), so a formatted file reads back to the same syntax tree and hence the
//! same plan. The layout:
//! - four spaces per level; one item per line; `;` and `,` between items dropped;
//! - `reward`, `policy`, `learner`, `subsumption` and `fsm` blocks always one item per line;
//!   a `from` block on one line (`from push { bump -> push, expired -> align }`) when it holds
//!   no comment and fits in [`LINE_WIDTH`] columns, else one rule per line;
//! - alignment within a block: learner settings' `=`, reward values right-aligned (`+1`,
//!   ` 0`), policy actions, and the braces of one-line `from` blocks;
//! - expressions spaced as `a and not (b or c)`, parentheses kept as written; numbers kept as
//!   written; a blank line between items kept (several become one), none after `{` or before
//!   `}`; lines are not wrapped;
//! - comments stay where they stand: on their own line, indented with what follows them, or at
//!   the end of the line they end (two spaces after the code, lined up over consecutive lines).
//!   An item with a comment inside it (an expression spread over lines with a comment between)
//!   is kept as written, only moved to its indentation.

use crate::diagnostic::Diagnostic;
use crate::parse::{concrete_tree, Rule};
use pest::iterators::Pair;

/// The widest line a one-line `from` block may make.
pub const LINE_WIDTH: usize = 100;

const INDENT: &str = "    ";

/// Formats a file's text, or gives the syntax error that stops it from being read (the file is
/// then not formatted at all). `text` is read as the compiler reads it.
pub fn format_text(text: &str) -> Result<String, Diagnostic> {
    let tree = concrete_tree(text)?;
    let mut layout = Layout::new(text);
    layout.architecture(tree);
    Ok(layout.finish())
}

/// A comment, `#` or `//` to the end of its line (trailing whitespace not included).
#[derive(Debug, Clone, Copy)]
struct Comment {
    start: usize,
    end: usize,
}

/// Every comment of a text. The language has no strings, so every `#` or `//` outside a
/// comment starts one.
fn comments_of(text: &str) -> Vec<Comment> {
    let mut comments = Vec::new();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        if let Some(start) = crate::source::comment_start(line) {
            let comment = line[start..].trim_end();
            comments.push(Comment { start: line_start + start, end: line_start + start + comment.len() });
        }
        line_start += line.len();
    }
    comments
}

/// Whether the text between two places holds an empty line.
fn holds_blank_line(between: &str) -> bool {
    let pieces: Vec<&str> = between.split('\n').collect();
    pieces.len() >= 3 && pieces[1..pieces.len() - 1].iter().any(|piece| piece.trim().is_empty())
}

/// The output being built, and which comments of the source it has placed.
struct Layout<'t> {
    text: &'t str,
    comments: Vec<Comment>,
    /// The first comment not yet placed.
    next_comment: usize,
    lines: Vec<OutputLine>,
    /// Where in the source the last placed line (or comment) ended.
    last_end: usize,
    /// No blank line goes right after an opening brace (or at the top of the file).
    at_block_start: bool,
}

/// One line of output, and where its code ends if a comment ends it.
struct OutputLine {
    text: String,
    code_end: Option<usize>,
}

impl OutputLine {
    fn new(text: String) -> OutputLine {
        OutputLine { text, code_end: None }
    }
}

/// The spaces before a comment that ends a line, at least.
const COMMENT_GAP: usize = 2;

/// The output's text. The comments that end consecutive lines line up, two spaces after the
/// longest of those lines.
fn joined_lines(lines: &[OutputLine]) -> String {
    let mut text = String::new();
    let mut index = 0;
    while index < lines.len() {
        let run = lines[index..].iter().take_while(|line| line.code_end.is_some()).count().max(1);
        let column = lines[index..index + run]
            .iter()
            .filter_map(|line| line.code_end.map(|end| line.text[..end].chars().count()))
            .max()
            .map(|widest| widest + COMMENT_GAP);
        for line in &lines[index..index + run] {
            match (line.code_end, column) {
                (Some(end), Some(column)) => {
                    let code = &line.text[..end];
                    text.push_str(&format!("{code:<column$}{}", &line.text[end..]));
                }
                _ => text.push_str(&line.text),
            }
            text.push('\n');
        }
        index += run;
    }
    text
}

/// What one line of output says, before comments and blank lines are placed around it.
struct Line {
    indent: usize,
    start: usize,
    end: usize,
    content: String,
}

impl<'t> Layout<'t> {
    fn new(text: &'t str) -> Layout<'t> {
        Layout {
            text,
            comments: comments_of(text),
            next_comment: 0,
            lines: Vec::new(),
            last_end: 0,
            at_block_start: true,
        }
    }

    fn finish(mut self) -> String {
        // Comments after the architecture's closing brace.
        self.comments_before(self.text.len(), 0);
        joined_lines(&self.lines)
    }

    /// Places a blank line before what starts at `start` if the source had one there.
    fn blank_line_before(&mut self, start: usize) {
        if !self.at_block_start && holds_blank_line(&self.text[self.last_end.min(start)..start]) {
            self.lines.push(OutputLine::new(String::new()));
        }
        self.at_block_start = false;
    }

    /// Places, each on its own line at `indent`, every comment not yet placed that starts before
    /// `limit`.
    fn comments_before(&mut self, limit: usize, indent: usize) {
        while let Some(comment) = self.comments.get(self.next_comment).copied() {
            if comment.start >= limit {
                break;
            }
            self.blank_line_before(comment.start);
            let text = format!("{}{}", INDENT.repeat(indent), &self.text[comment.start..comment.end]);
            self.lines.push(OutputLine::new(text));
            self.last_end = comment.end;
            self.next_comment += 1;
        }
    }

    /// Adds a comment that ends the source line `end` is on, with nothing but separators
    /// between, to the last line of output.
    fn trailing_comment(&mut self, end: usize) {
        if let Some(comment) = self.comments.get(self.next_comment).copied() {
            let between = &self.text[end.min(comment.start)..comment.start];
            let only_separators = between.chars().all(|character| matches!(character, ' ' | '\t' | ';' | ','));
            if comment.start >= end && only_separators {
                let last = self.lines.last_mut().expect("a trailing comment follows a line");
                let code = last.text.trim_end().len();
                last.text.truncate(code);
                last.code_end = Some(code);
                last.text.push_str(&self.text[comment.start..comment.end]);
                self.last_end = comment.end;
                self.next_comment += 1;
            }
        }
    }

    /// Where a pair's last token ends. pest's span of a rule that ends in a repetition takes in
    /// the whitespace and comments after it, which belong to what follows.
    fn end_of(&self, pair: &Pair<'_, Rule>) -> usize {
        let mut end = pair.as_span().end();
        loop {
            end = pair.as_span().start() + self.text[pair.as_span().start()..end].trim_end().len();
            // The comments are in file order: the last one before `end` is found by bisection.
            let before = self.comments.partition_point(|comment| comment.start < end);
            match before.checked_sub(1).map(|index| self.comments[index]) {
                Some(comment) if comment.end >= end && comment.start > pair.as_span().start() => end = comment.start,
                _ => return end,
            }
        }
    }

    /// Whether a comment starts inside `start..end`.
    fn has_comment_inside(&self, start: usize, end: usize) -> bool {
        self.comments[self.next_comment..]
            .iter()
            .take_while(|comment| comment.start < end)
            .any(|comment| comment.start > start)
    }

    /// Places one line: the comments before it, a blank line if the source had one, the line,
    /// and the comment that ends it.
    fn line(&mut self, line: Line) {
        self.comments_before(line.end, line.indent);
        self.blank_line_before(line.start);
        self.lines.push(OutputLine::new(format!("{}{}", INDENT.repeat(line.indent), line.content)));
        self.last_end = line.end;
        self.trailing_comment(line.end);
    }

    /// Places one item that fits on a line, given its canonical text; kept as written when a
    /// comment stands inside it.
    fn item(&mut self, pair: &Pair<'_, Rule>, indent: usize, content: String) {
        let (start, end) = (pair.as_span().start(), self.end_of(pair));
        if self.has_comment_inside(start, end) {
            self.as_written(start, end, indent);
        } else {
            self.line(Line { indent, start, end, content });
        }
    }

    /// Places an item as the source writes it, comments inside and all, moved as a whole to
    /// `indent` (its later lines keep their place relative to its first).
    fn as_written(&mut self, start: usize, end: usize, indent: usize) {
        self.comments_before(start, indent);
        self.blank_line_before(start);
        let line_start = self.text[..start].rfind('\n').map_or(0, |index| index + 1);
        let column = self.text[line_start..start].chars().count() as isize;
        let shift = (indent * INDENT.len()) as isize - column;
        let mut lines = self.text[start..end].split('\n');
        let first = lines.next().unwrap_or_default();
        self.lines.push(OutputLine::new(format!("{}{}", INDENT.repeat(indent), first.trim_end())));
        for line in lines {
            let moved = if shift >= 0 {
                format!("{}{line}", " ".repeat(shift as usize))
            } else {
                let leading = line.len() - line.trim_start().len();
                line[leading.min((-shift) as usize)..].to_string()
            };
            self.lines.push(OutputLine::new(moved.trim_end().to_string()));
        }
        // The comments inside are now placed.
        while self.comments.get(self.next_comment).is_some_and(|comment| comment.start < end) {
            self.next_comment += 1;
        }
        self.last_end = end;
        self.trailing_comment(end);
    }

    /// A block: its header line (`header {`), its items through `body`, and its closing brace.
    /// An empty block with no comment in it is one line, `header {}`.
    fn block(&mut self, pair: &Pair<'_, Rule>, indent: usize, header: String, body: impl FnOnce(&mut Self)) {
        let span = pair.as_span();
        let open = span.start() + span.as_str().find('{').expect("a block has an opening brace");
        let close = span.end() - 1;
        let empty = self.text[open + 1..close].trim().is_empty();
        if empty {
            self.line(Line { indent, start: span.start(), end: span.end(), content: format!("{header} {{}}") });
            return;
        }
        // A comment between the header's words and its brace goes above the header.
        self.line(Line { indent, start: span.start(), end: open + 1, content: format!("{header} {{") });
        self.at_block_start = true;
        body(self);
        self.comments_before(close, indent + 1);
        self.lines.push(OutputLine::new(format!("{}}}", INDENT.repeat(indent))));
        self.at_block_start = false;
        self.last_end = span.end();
        self.trailing_comment(span.end());
    }

    fn architecture(&mut self, pair: Pair<'_, Rule>) {
        let mut inner = pair.clone().into_inner();
        let name = inner.next().expect("an architecture has a name").as_str().to_string();
        self.block(&pair, 0, format!("architecture {name}"), |layout| {
            for item in inner {
                layout.architecture_item(item, 1);
            }
        });
    }

    fn architecture_item(&mut self, item: Pair<'_, Rule>, indent: usize) {
        match item.as_rule() {
            Rule::robot_decl => {
                let name = first_inner(&item).as_str();
                self.item(&item, indent, format!("robot {name}"));
            }
            Rule::let_decl => {
                let mut inner = item.clone().into_inner();
                let name = inner.next().expect("a let has a name").as_str();
                let value = expression(inner.next().expect("a let has a value"));
                self.item(&item, indent, format!("let {name} = {value}"));
            }
            Rule::learner_block => self.learner(item, indent),
            Rule::behavior => {
                let mut inner = item.clone().into_inner();
                let name = inner.next().expect("a behavior has a name").as_str().to_string();
                self.block(&item, indent, format!("behavior {name}"), |layout| {
                    for behavior_item in inner {
                        layout.behavior_item(behavior_item, indent + 1);
                    }
                });
            }
            Rule::subsumption => {
                self.block(&item, indent, "subsumption".to_string(), |layout| {
                    for chain in item.clone().into_inner() {
                        let names: Vec<&str> = chain.clone().into_inner().map(|name| name.as_str()).collect();
                        layout.item(&chain, indent + 1, names.join(" > "));
                    }
                });
            }
            Rule::fsm => self.fsm(item, indent),
            rule => unreachable!("the grammar allows no {rule:?} in an architecture"),
        }
    }

    fn learner(&mut self, item: Pair<'_, Rule>, indent: usize) {
        let settings: Vec<Pair<'_, Rule>> = item.clone().into_inner().collect();
        let width = settings.iter().map(|setting| first_inner(setting).as_str().chars().count()).max().unwrap_or(0);
        self.block(&item, indent, "learner".to_string(), |layout| {
            for setting in settings {
                let mut inner = setting.clone().into_inner();
                let name = inner.next().expect("a setting has a name").as_str();
                let value = value(inner.next().expect("a setting has a value"));
                layout.item(&setting, indent + 1, format!("{name:<width$} = {value}"));
            }
        });
    }

    fn behavior_item(&mut self, item: Pair<'_, Rule>, indent: usize) {
        match item.as_rule() {
            Rule::applicable => {
                let condition = expression(first_inner(&item));
                self.item(&item, indent, format!("applicable {condition}"));
            }
            Rule::history => {
                let number = first_inner(&item).as_str();
                self.item(&item, indent, format!("history {number}"));
            }
            Rule::stall_limit => {
                let number = first_inner(&item).as_str();
                self.item(&item, indent, format!("stall_limit {number}"));
            }
            Rule::reward_block => {
                let cases: Vec<Pair<'_, Rule>> = item.clone().into_inner().collect();
                let width = cases.iter().map(|case| first_inner(case).as_str().chars().count()).max().unwrap_or(0);
                self.block(&item, indent, "reward".to_string(), |layout| {
                    for case in cases {
                        let mut inner = case.clone().into_inner();
                        let number = inner.next().expect("a reward case has a value").as_str();
                        let condition = condition(inner.next().expect("a reward case has a condition"));
                        layout.item(&case, indent + 1, format!("{number:>width$} {condition}"));
                    }
                });
            }
            Rule::policy_random => self.item(&item, indent, "policy random".to_string()),
            Rule::policy_block => {
                let rules: Vec<Pair<'_, Rule>> = item.clone().into_inner().collect();
                let width = rules.iter().map(|rule| first_inner(rule).as_str().chars().count()).max().unwrap_or(0);
                self.block(&item, indent, "policy".to_string(), |layout| {
                    for rule in rules {
                        let mut inner = rule.clone().into_inner();
                        let action = inner.next().expect("a policy rule has an action").as_str();
                        let condition = condition(inner.next().expect("a policy rule has a condition"));
                        layout.item(&rule, indent + 1, format!("{action:<width$} {condition}"));
                    }
                });
            }
            Rule::learner_block => self.learner(item, indent),
            rule => unreachable!("the grammar allows no {rule:?} in a behavior"),
        }
    }

    fn fsm(&mut self, item: Pair<'_, Rule>, indent: usize) {
        let items: Vec<Pair<'_, Rule>> = item.clone().into_inner().collect();
        // The `from` blocks that go on one line, and the width their state names are padded to
        // so that their braces line up. A block with a comment inside never does; the others do
        // when they fit beside the widest name of the blocks that may.
        let candidates: Vec<(usize, usize, String)> = items
            .iter()
            .filter(|block| block.as_rule() == Rule::from_block)
            // (A comment before the brace goes above the block either way.)
            .filter(|block| {
                let open = block.as_span().start() + block.as_str().find('{').expect("a block has a brace");
                !self.has_comment_inside(open, block.as_span().end())
            })
            .map(|block| (block.as_span().start(), first_inner(block).as_str().chars().count(), one_line_rules(block)))
            .collect();
        let fits = |width: usize, rules: &str| {
            INDENT.len() * (indent + 1) + "from ".len() + width + 1 + rules.len() <= LINE_WIDTH
        };
        let widest = candidates.iter().map(|(_, name, _)| *name).max().unwrap_or(0);
        let one_line: Vec<(usize, usize, String)> =
            candidates.into_iter().filter(|(_, _, rules)| fits(widest, rules)).collect();
        let width = one_line.iter().map(|(_, name, _)| *name).max().unwrap_or(0);
        self.block(&item, indent, "fsm".to_string(), |layout| {
            for fsm_item in items {
                if fsm_item.as_rule() == Rule::start_decl {
                    let state = first_inner(&fsm_item).as_str();
                    layout.item(&fsm_item, indent + 1, format!("start {state}"));
                    continue;
                }
                let start = fsm_item.as_span().start();
                let state = first_inner(&fsm_item).as_str().to_string();
                match one_line.iter().find(|(candidate, _, _)| *candidate == start) {
                    Some((_, _, rules)) => {
                        let (start, end) = (start, fsm_item.as_span().end());
                        layout.line(Line {
                            indent: indent + 1,
                            start,
                            end,
                            content: format!("from {state:<width$} {rules}"),
                        });
                    }
                    _ => {
                        let rules: Vec<Pair<'_, Rule>> = fsm_item.clone().into_inner().skip(1).collect();
                        layout.block(&fsm_item, indent + 1, format!("from {state}"), |layout| {
                            for rule in rules {
                                let text = fsm_rule(&rule);
                                layout.item(&rule, indent + 2, text);
                            }
                        });
                    }
                }
            }
        });
    }
}

/// A `from` block's rules as one line: `{ bump -> push, expired -> align }`, or `{}`.
fn one_line_rules(block: &Pair<'_, Rule>) -> String {
    let rules: Vec<String> = block.clone().into_inner().skip(1).map(|rule| fsm_rule(&rule)).collect();
    if rules.is_empty() {
        "{}".to_string()
    } else {
        format!("{{ {} }}", rules.join(", "))
    }
}

fn fsm_rule(rule: &Pair<'_, Rule>) -> String {
    let mut inner = rule.clone().into_inner();
    let guard = expression(inner.next().expect("a rule has a guard"));
    let target = inner.next().expect("a rule has a target").as_str();
    format!("{guard} -> {target}")
}

fn first_inner<'i>(pair: &Pair<'i, Rule>) -> Pair<'i, Rule> {
    pair.clone().into_inner().next().expect("the grammar gives this rule a first part")
}

fn condition(pair: Pair<'_, Rule>) -> String {
    let inner = first_inner(&pair);
    match inner.as_rule() {
        Rule::otherwise_kw => "otherwise".to_string(),
        _ => format!("if {}", expression(inner)),
    }
}

/// An expression in canonical spacing, its parentheses as written.
fn expression(pair: Pair<'_, Rule>) -> String {
    match pair.as_rule() {
        Rule::expr => joined(pair, Rule::and_expr, " or "),
        Rule::and_expr => joined(pair, Rule::not_expr, " and "),
        Rule::not_expr => {
            let mut text = String::new();
            for part in pair.into_inner() {
                match part.as_rule() {
                    Rule::not_kw => text.push_str("not "),
                    // A whole expression here was written in parentheses.
                    Rule::expr => text.push_str(&format!("({})", expression(part))),
                    _ => text.push_str(&expression(part)),
                }
            }
            text
        }
        Rule::reduce => {
            let mut inner = pair.into_inner();
            let reducer = inner.next().expect("a reduction has a reducer").as_str();
            let path = inner.next().expect("a reduction has a path").as_str();
            format!("{reducer}({path})")
        }
        Rule::action_test => {
            let test = first_inner(&pair);
            match test.as_rule() {
                Rule::action_eq => format!("action == {}", first_inner(&test).as_str()),
                _ => {
                    let actions: Vec<&str> = test.into_inner().map(|action| action.as_str()).collect();
                    if actions.is_empty() {
                        "action in {}".to_string()
                    } else {
                        format!("action in {{ {} }}", actions.join(", "))
                    }
                }
            }
        }
        Rule::path => pair.as_str().to_string(),
        rule => unreachable!("the grammar allows no {rule:?} in an expression"),
    }
}

fn joined(pair: Pair<'_, Rule>, part: Rule, separator: &str) -> String {
    pair.into_inner().filter(|inner| inner.as_rule() == part).map(expression).collect::<Vec<_>>().join(separator)
}

/// A learner setting's value: a number as written, a word, or a call `f(a, name = b)`.
fn value(pair: Pair<'_, Rule>) -> String {
    let inner = first_inner(&pair);
    match inner.as_rule() {
        Rule::call => {
            let mut parts = inner.into_inner();
            let function = parts.next().expect("a call has a function").as_str();
            let arguments: Vec<String> = parts
                .map(|argument| {
                    let pieces: Vec<Pair<'_, Rule>> = argument.into_inner().collect();
                    match pieces.as_slice() {
                        [name, given] => format!("{} = {}", name.as_str(), value(given.clone())),
                        [given] => value(given.clone()),
                        _ => unreachable!("an argument is a value, named or not"),
                    }
                })
                .collect();
            format!("{function}({})", arguments.join(", "))
        }
        _ => inner.as_str().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::format_text;

    #[test]
    fn the_canonical_layout_of_a_scrambled_file() {
        let scrambled = "# top\n\n\narchitecture  a{robot obelix;let f=any( sonar.front.near )or\tbump\n\
            learner{method=q\n backup=5}\n\
            behavior w{applicable not(f and stuck)  # why\n\
            reward{+1 if action in{forward,left45};-10 otherwise}}\n\
            fsm{start w\nfrom w{bump->w,expired->w}}}\n# end\n";
        let expected = "\
# top

architecture a {
    robot obelix
    let f = any(sonar.front.near) or bump
    learner {
        method = q
        backup = 5
    }
    behavior w {
        applicable not (f and stuck)  # why
        reward {
             +1 if action in { forward, left45 }
            -10 otherwise
        }
    }
    fsm {
        start w
        from w { bump -> w, expired -> w }
    }
}
# end
";
        assert_eq!(format_text(scrambled).unwrap(), expected);
        assert_eq!(format_text(expected).unwrap(), expected);
    }

    #[test]
    fn an_item_with_a_comment_inside_is_kept_as_written_at_its_indentation() {
        let text = "architecture a {\n  robot obelix\n      let f = bump # first\n          or stuck\n}\n";
        let formatted = format_text(text).unwrap();
        assert_eq!(formatted, "architecture a {\n    robot obelix\n    let f = bump # first\n        or stuck\n}\n");
        assert_eq!(format_text(&formatted).unwrap(), formatted);
    }

    #[test]
    fn comments_before_a_closing_brace_stay_inside_the_block() {
        let text = "architecture a {\n    robot obelix\n\n    # last words\n}\n";
        assert_eq!(format_text(text).unwrap(), text);
    }

    #[test]
    fn a_from_block_with_a_comment_or_too_long_for_a_line_takes_one_rule_per_line() {
        let long = (0..12).map(|index| format!("bump -> state_{index}")).collect::<Vec<_>>().join(", ");
        let text = format!(
            "architecture a {{ fsm {{ start x\nfrom x {{ bump -> y # to y\n }}\nfrom yy {{ {long} }} from z {{ stuck -> x }} }} }}"
        );
        let formatted = format_text(&text).unwrap();
        assert!(formatted.contains("        from x {\n            bump -> y  # to y\n        }\n"), "{formatted}");
        assert!(formatted.contains("        from yy {\n            bump -> state_0\n"), "{formatted}");
        assert!(formatted.contains("        from z { stuck -> x }\n"), "{formatted}");
        assert_eq!(format_text(&formatted).unwrap(), formatted);
    }

    #[test]
    fn a_file_that_does_not_parse_is_not_formatted() {
        let error = format_text("architecture a { robot obelix").unwrap_err();
        assert_eq!(error.code.as_str(), "E0001");
    }
}
