//! Stage 1: text to syntax tree. With the formatter, which lays out its concrete tree, the only
//! module that touches pest.

use crate::ast::*;
use crate::diagnostic::{Code, Diagnostic};
use crate::source::Span;
use crate::suggest::did_you_mean;
use pest::error::{ErrorVariant, InputLocation};
use pest::iterators::Pair;
use pest::Parser;

// Positions leave this module as plain byte spans; nothing else sees pest.
impl From<pest::Span<'_>> for Span {
    fn from(span: pest::Span<'_>) -> Span {
        Span::new(span.start(), span.end())
    }
}

#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct ArchitectureParser;

/// The deepest parenthesis nesting accepted. Deeper input is refused before pest sees it, so
/// that no input can exhaust the stack of the recursive-descent parser or of lowering.
pub(crate) const MAX_NESTING: usize = 64;

/// Parses one architecture file. On failure the single syntax error is returned; pest stops at
/// the first one, and later stages gather every other kind of error.
/// Every word the grammar spells out (`architecture`, `behavior`, `and`, ...), sorted, once
/// each: what editors must highlight and explain, read off the grammar itself so that their
/// lists cannot drift from it.
pub fn grammar_words() -> Vec<&'static str> {
    let mut words: Vec<&'static str> = include_str!("grammar.pest")
        .split('"')
        .skip(1)
        .step_by(2)
        .filter(|literal| literal.len() > 1 && literal.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
        .collect();
    words.sort_unstable();
    words.dedup();
    words
}

pub(crate) fn parse(text: &str) -> Result<Architecture, Diagnostic> {
    concrete_tree(text).map(build_architecture)
}

/// The concrete tree of a file, every token in source order: what the formatter lays out.
/// The same checks and syntax errors as [`parse`].
pub(crate) fn concrete_tree(text: &str) -> Result<Pair<'_, Rule>, Diagnostic> {
    if let Some(diagnostic) = check_not_empty(text).or_else(|| check_nesting(text)) {
        return Err(diagnostic);
    }
    let mut pairs = ArchitectureParser::parse(Rule::file, text).map_err(|error| syntax_error(error, text))?;
    let file = pairs.next().expect("the file rule always yields one pair");
    Ok(file.into_inner().next().expect("a file holds one architecture"))
}

fn check_not_empty(text: &str) -> Option<Diagnostic> {
    let meaningful = text.lines().any(|line| {
        let line = line.trim();
        !line.is_empty() && !line.starts_with('#') && !line.starts_with("//")
    });
    (!meaningful).then(|| {
        Diagnostic::new(Code::EmptyFile, Span::new(0, text.len()), "the file holds no architecture")
            .with_label("nothing but whitespace and comments")
            .with_hint("start with `architecture NAME { robot obelix ... }`")
    })
}

fn check_nesting(text: &str) -> Option<Diagnostic> {
    let mut depth = 0usize;
    let mut in_comment = false;
    for (offset, character) in text.char_indices() {
        match character {
            '\n' => in_comment = false,
            '#' => in_comment = true,
            '/' if text[offset..].starts_with("//") => in_comment = true,
            '(' if !in_comment => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(
                        Diagnostic::new(
                            Code::NestingTooDeep,
                            Span::new(offset, offset + 1),
                            format!("parentheses nest deeper than {MAX_NESTING} levels"),
                        )
                        .with_label("too deep")
                        .with_hint("name part of the expression with `let`"),
                    );
                }
            }
            ')' if !in_comment => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

fn syntax_error(error: pest::error::Error<Rule>, text: &str) -> Diagnostic {
    let span = match error.location {
        InputLocation::Pos(position) => Span::new(position, position + 1),
        InputLocation::Span((start, end)) => Span::new(start, end.max(start + 1)),
    };
    let (message, hint, expected_words) = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut expected: Vec<&str> = positives.iter().filter_map(|rule| describe(*rule)).collect();
            expected.sort_unstable();
            expected.dedup();
            let message = match expected.as_slice() {
                [] => "unexpected text".to_string(),
                [one] => format!("expected {one}"),
                many => format!("expected one of {}", many.join(", ")),
            };
            // The keyword each description starts with, for "did you mean".
            let words: Vec<String> = expected
                .iter()
                .filter_map(|description| description.strip_prefix('`'))
                .filter_map(|rest| rest.split(|c: char| !c.is_ascii_alphabetic() && c != '_').next())
                .filter(|word| !word.is_empty())
                .map(str::to_string)
                .collect();
            (message, hint_for(positives), words)
        }
        ErrorVariant::CustomError { message } => (message.clone(), None, Vec::new()),
    };
    if let Some(diagnostic) = unclosed_brace(text, span.start) {
        return diagnostic;
    }
    if let Some(diagnostic) = foreign_character(text, span.start) {
        return diagnostic;
    }
    let found = &text[span.start.min(text.len())..];
    // Operators of other languages: say the word this one uses.
    let operator = [("&&", "and"), ("||", "or"), ("!", "not"), ("&", "and"), ("|", "or")]
        .into_iter()
        .find(|(written, _)| found.starts_with(written) && !found.starts_with("!="));
    let hint = match operator {
        Some((written, word)) => {
            Some(format!("write `{word}` instead of `{written}`: conditions combine with `and`, `or` and `not`"))
        }
        None => {
            let word: String = found.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            let suggestion =
                (!word.is_empty()).then(|| did_you_mean(&word, expected_words.iter().map(String::as_str))).flatten();
            suggestion.or(hint)
        }
    };
    Diagnostic::new(Code::SyntaxError, span, message).with_label("here").with_optional_hint(hint)
}

/// A character the language has no use for outside a comment (anything but printable ASCII
/// and whitespace: `fïnd`, a NUL) on the line where parsing stopped, at or after the place it
/// stopped: the grammar fails at the start of the item (`behavior`), but the character is
/// what to fix, so the caret goes there.
fn foreign_character(text: &str, stopped: usize) -> Option<Diagnostic> {
    let stopped = crate::source::floor_char_boundary(text, stopped.min(text.len()));
    let line_start = text[..stopped].rfind('\n').map_or(0, |at| at + 1);
    let line_end = text[stopped..].find('\n').map_or(text.len(), |at| stopped + at);
    let line = &text[line_start..line_end];
    let code_end = line_start + crate::source::comment_start(line).unwrap_or(line.len());
    if stopped >= code_end {
        return None;
    }
    let (offset, character) = text[stopped..code_end]
        .char_indices()
        .find(|(_, character)| !(character.is_ascii_graphic() || *character == ' ' || *character == '\t'))?;
    let at = stopped + offset;
    let span = Span::new(at, at + character.len_utf8());
    let shown = if character.is_control() || character.is_whitespace() {
        format!("U+{:04X}", u32::from(character))
    } else {
        format!("`{character}` (U+{:04X})", u32::from(character))
    };
    Some(
        Diagnostic::new(Code::SyntaxError, span, format!("{shown} cannot appear outside a comment"))
            .with_label("not part of the language")
            .with_hint("names are ASCII letters, digits and `_`; other text belongs in a `#` comment"),
    )
}

/// Where the file's items start again (`behavior`, `let`, ...) while a `{` before them is still
/// open, the error is the `{` that was never closed: reported there, not at the next item.
fn unclosed_brace(text: &str, position: usize) -> Option<Diagnostic> {
    let found: String = text.get(position..)?.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    if !["behavior", "let", "subsumption", "fsm", "robot"].contains(&found.as_str()) {
        return None;
    }
    let mut open: Vec<usize> = Vec::new();
    let mut in_comment = false;
    for (offset, character) in text[..position].char_indices() {
        match character {
            '\n' => in_comment = false,
            '#' => in_comment = true,
            '/' if text[offset..].starts_with("//") => in_comment = true,
            '{' if !in_comment => open.push(offset),
            '}' if !in_comment => {
                open.pop();
            }
            _ => {}
        }
    }
    // The architecture's own `{` holds the items; one more open means an item was not closed.
    if open.len() < 2 {
        return None;
    }
    let brace = *open.last()?;
    let source = crate::source::SourceFile::new("", text);
    let (line, column) = source.line_column(position);
    let opened_by = text[..brace].lines().last().unwrap_or_default().trim();
    Some(
        Diagnostic::new(Code::SyntaxError, Span::new(brace, brace + 1), format!("`{opened_by} {{` is never closed"))
            .with_label(format!("this `{{` is still open at `{found}` on line {line}"))
            .with_hint(format!("add `}}` before `{found}` at line {line}, column {column}")),
    )
}

/// A reader's name for what a grammar rule stands for; `None` for rules a reader never types.
fn describe(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::architecture => "`architecture NAME { ... }`",
        Rule::robot_decl => "`robot`",
        Rule::let_decl => "`let`",
        Rule::learner_block => "`learner { ... }`",
        Rule::setting => "a setting `name = value`",
        Rule::value | Rule::call => "a value",
        Rule::argument => "an argument",
        Rule::behavior => "`behavior NAME { ... }`",
        Rule::applicable => "`applicable`",
        Rule::history => "`history`",
        Rule::stall_limit => "`stall_limit`",
        Rule::reward_block => "`reward { ... }`",
        Rule::reward_case => "a reward case `NUMBER if CONDITION`",
        Rule::policy_random | Rule::policy_block => "`policy`",
        Rule::policy_rule => "a policy rule `ACTION if CONDITION`",
        Rule::condition => "`if CONDITION` or `otherwise`",
        Rule::subsumption => "`subsumption { ... }`",
        Rule::chain => "a priority chain `a > b > c`",
        Rule::fsm => "`fsm { ... }`",
        Rule::start_decl => "`start`",
        Rule::from_block => "`from STATE { ... }`",
        Rule::fsm_rule => "a rule `CONDITION -> STATE`",
        Rule::expr | Rule::and_expr | Rule::not_expr => "a condition",
        Rule::reduce | Rule::reducer => "`any(...)` or `all(...)`",
        Rule::action_test => "`action == NAME` or `action in { ... }`",
        Rule::action_eq => "`==`",
        Rule::action_in => "`in { ... }`",
        Rule::path => "a name",
        Rule::number => "a number",
        Rule::ident => "a name",
        Rule::and_kw => "`and`",
        Rule::or_kw => "`or`",
        Rule::not_kw => "`not`",
        Rule::otherwise_kw => "`if CONDITION` or `otherwise`",
        Rule::EOI => "the end of the file",
        _ => return None,
    })
}

fn hint_for(positives: &[Rule]) -> Option<String> {
    if positives.contains(&Rule::condition) || positives.contains(&Rule::otherwise_kw) {
        Some("each case reads `+1 if CONDITION`; the last reads `0 otherwise`".into())
    } else if positives.contains(&Rule::number) {
        Some("numbers look like `5`, `0.5` or `-3`".into())
    } else if positives.contains(&Rule::architecture) {
        Some("a file holds one `architecture NAME { ... }`".into())
    } else {
        None
    }
}

fn name(pair: Pair<Rule>) -> Name {
    Name { text: pair.as_str().to_string(), span: pair.as_span().into() }
}

fn number(pair: Pair<Rule>) -> Number {
    let text = pair.as_str().to_string();
    // The grammar admits only text that `f64::from_str` reads, so this cannot fail.
    let value = text.parse::<f64>().unwrap_or(f64::NAN);
    Number { value, text, span: pair.as_span().into() }
}

fn build_architecture(pair: Pair<Rule>) -> Architecture {
    let span = pair.as_span().into();
    let mut inner = pair.into_inner();
    let mut architecture = Architecture {
        span,
        name: name(inner.next().expect("architecture name")),
        robots: Vec::new(),
        lets: Vec::new(),
        learners: Vec::new(),
        behaviors: Vec::new(),
        wirings: Vec::new(),
    };
    for item in inner {
        match item.as_rule() {
            Rule::robot_decl => architecture.robots.push(name(item.into_inner().next().expect("robot name"))),
            Rule::let_decl => {
                let span = item.as_span().into();
                let mut parts = item.into_inner();
                let name = name(parts.next().expect("let name"));
                let value = build_expr(parts.next().expect("let value"));
                architecture.lets.push(Let { span, name, value });
            }
            Rule::learner_block => architecture.learners.push(build_learner(item)),
            Rule::behavior => architecture.behaviors.push(build_behavior(item)),
            Rule::subsumption => architecture.wirings.push(build_subsumption(item)),
            Rule::fsm => architecture.wirings.push(build_fsm(item)),
            _ => {}
        }
    }
    architecture
}

fn build_learner(pair: Pair<Rule>) -> LearnerBlock {
    let span = pair.as_span().into();
    let settings = pair
        .into_inner()
        .map(|setting| {
            let mut parts = setting.into_inner();
            let name = name(parts.next().expect("setting name"));
            let value = build_value(parts.next().expect("setting value"));
            Setting { name, value }
        })
        .collect();
    LearnerBlock { span, settings }
}

fn build_value(pair: Pair<Rule>) -> Value {
    let inner = pair.into_inner().next().expect("a value has one part");
    match inner.as_rule() {
        Rule::number => {
            let number = number(inner);
            Value::Number { value: number.value, text: number.text, span: number.span }
        }
        Rule::ident => Value::Word(name(inner)),
        _ => {
            let span = inner.as_span().into();
            let mut parts = inner.into_inner();
            let function = name(parts.next().expect("call name"));
            let arguments = parts
                .map(|argument| {
                    let mut pieces: Vec<Pair<Rule>> = argument.into_inner().collect();
                    let value = build_value(pieces.pop().expect("argument value"));
                    let name = pieces.pop().map(name);
                    Argument { name, value }
                })
                .collect();
            Value::Call { function, arguments, span }
        }
    }
}

fn build_behavior(pair: Pair<Rule>) -> Behavior {
    let span = pair.as_span().into();
    let mut inner = pair.into_inner();
    let behavior_name = name(inner.next().expect("behavior name"));
    let items = inner
        .map(|item| {
            let span: Span = item.as_span().into();
            match item.as_rule() {
                Rule::applicable => BehaviorItem::Applicable {
                    span,
                    condition: build_expr(item.into_inner().next().expect("applicable condition")),
                },
                Rule::history => {
                    BehaviorItem::History { span, value: number(item.into_inner().next().expect("history")) }
                }
                Rule::stall_limit => {
                    BehaviorItem::StallLimit { span, value: number(item.into_inner().next().expect("stall limit")) }
                }
                Rule::reward_block => BehaviorItem::Reward {
                    span,
                    cases: item
                        .into_inner()
                        .map(|case| {
                            let span = case.as_span().into();
                            let mut parts = case.into_inner();
                            let reward = number(parts.next().expect("reward value"));
                            let condition = build_condition(parts.next().expect("reward condition"));
                            RewardCase { span, reward, condition }
                        })
                        .collect(),
                },
                Rule::policy_random => BehaviorItem::PolicyRandom { span },
                Rule::policy_block => BehaviorItem::PolicyRules {
                    span,
                    rules: item
                        .into_inner()
                        .map(|rule| {
                            let span = rule.as_span().into();
                            let mut parts = rule.into_inner();
                            let action = name(parts.next().expect("policy action"));
                            let condition = build_condition(parts.next().expect("policy condition"));
                            PolicyRule { span, action, condition }
                        })
                        .collect(),
                },
                _ => BehaviorItem::Learner(build_learner(item)),
            }
        })
        .collect();
    Behavior { span, name: behavior_name, items }
}

fn build_condition(pair: Pair<Rule>) -> Condition {
    let inner = pair.into_inner().next().expect("a condition has one part");
    match inner.as_rule() {
        Rule::otherwise_kw => Condition::Otherwise(inner.as_span().into()),
        _ => Condition::If(build_expr(inner)),
    }
}

fn build_subsumption(pair: Pair<Rule>) -> Wiring {
    let span = pair.as_span().into();
    let chains = pair.into_inner().map(|chain| chain.into_inner().map(name).collect()).collect();
    Wiring::Subsumption { span, chains }
}

fn build_fsm(pair: Pair<Rule>) -> Wiring {
    let span = pair.as_span().into();
    let mut starts = Vec::new();
    let mut blocks = Vec::new();
    for item in pair.into_inner() {
        match item.as_rule() {
            Rule::start_decl => starts.push(name(item.into_inner().next().expect("start state"))),
            _ => {
                let block_span = item.as_span().into();
                let mut parts = item.into_inner();
                let state = name(parts.next().expect("from state"));
                let rules = parts
                    .map(|rule| {
                        let span = rule.as_span().into();
                        let mut pieces = rule.into_inner();
                        let guard = build_expr(pieces.next().expect("rule guard"));
                        let target = name(pieces.next().expect("rule target"));
                        crate::ast::Rule { span, guard, target }
                    })
                    .collect();
                blocks.push(FromBlock { span: block_span, state, rules });
            }
        }
    }
    Wiring::Fsm { span, starts, blocks }
}

fn build_expr(pair: Pair<Rule>) -> Expr {
    let span: Span = pair.as_span().into();
    match pair.as_rule() {
        Rule::expr => {
            let mut operands: Vec<Expr> =
                pair.into_inner().filter(|part| part.as_rule() != Rule::or_kw).map(build_expr).collect();
            if operands.len() == 1 {
                operands.pop().expect("one operand")
            } else {
                Expr::Or { operands, span }
            }
        }
        Rule::and_expr => {
            let mut operands: Vec<Expr> =
                pair.into_inner().filter(|part| part.as_rule() != Rule::and_kw).map(build_expr).collect();
            if operands.len() == 1 {
                operands.pop().expect("one operand")
            } else {
                Expr::And { operands, span }
            }
        }
        Rule::not_expr => {
            let parts: Vec<Pair<Rule>> = pair.into_inner().collect();
            let (nots, atom) = parts.split_at(parts.len() - 1);
            let expr = build_expr(atom[0].clone());
            // `not not x` is `x`: only the parity of a run of `not`s is kept, so that no run of
            // them, however long, nests the syntax tree (and everything that walks it) deeply.
            match nots.first() {
                Some(first) if nots.len() % 2 == 1 => {
                    let span = Span::new(first.as_span().start(), expr.span().end);
                    Expr::Not { operand: Box::new(expr), span }
                }
                _ => expr,
            }
        }
        Rule::reduce => {
            let mut parts = pair.into_inner();
            let reducer = match parts.next().expect("reducer").as_str() {
                "any" => Reducer::Any,
                _ => Reducer::All,
            };
            let path = parts.next().expect("reduced path").into_inner().map(name).collect();
            Expr::Reduce { reducer, path, span }
        }
        Rule::action_test => {
            let test = pair.into_inner().next().expect("action test");
            let actions = test.into_inner().map(name).collect();
            Expr::ActionIs { actions, span }
        }
        Rule::path => Expr::Path { segments: pair.into_inner().map(name).collect(), span },
        other => unreachable!("the grammar puts no {other:?} inside an expression"),
    }
}

/// Parses a lone setting value such as `0.3`, `sparse` or `hamming(2)`.
pub(crate) fn parse_value(text: &str) -> Result<Value, Diagnostic> {
    if let Some(diagnostic) = check_nesting(text) {
        return Err(diagnostic);
    }
    let mut pairs = ArchitectureParser::parse(Rule::value_only, text).map_err(|error| {
        // A value is not a file: where the grammar wanted the end of the input, the value
        // ended and something followed it.
        let mut diagnostic = syntax_error(error, text);
        if diagnostic.message.contains("the end of the file") {
            diagnostic.message = "a setting takes one value; this follows it".to_string();
            diagnostic.label = "after the value".to_string();
            diagnostic.hints = vec!["write one number, name or call, such as `0.3`, `sparse` or `hamming(2)`".into()];
        }
        diagnostic
    })?;
    let value = pairs.next().and_then(|pair| pair.into_inner().next()).expect("value_only holds one value");
    Ok(build_value(value))
}
