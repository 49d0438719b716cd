//! Completion: what may be written at the cursor, read from the enclosing blocks and the line
//! before it, so that it works on a half-typed file.

use super::document::Document;
use super::vocabulary::{KEYWORDS, PERCEPTS};
use super::words::{enclosing_blocks, in_comment, line_before};
use lsp_types::{CompletionItem, CompletionItemKind};
use subsume_dsl::lower::settings::LEARNER_FIELD_DOCS;

fn item(label: &str, kind: CompletionItemKind, detail: impl Into<String>) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail: Some(detail.into()),
        ..CompletionItem::default()
    }
}

fn keyword(label: &str) -> CompletionItem {
    let detail = KEYWORDS.iter().find(|(name, _)| *name == label).map_or("", |(_, meaning)| meaning);
    item(label, CompletionItemKind::KEYWORD, detail)
}

/// The completions at `offset`.
pub fn completions(document: &Document, offset: usize) -> Vec<CompletionItem> {
    let text = &document.text;
    if in_comment(text, offset) {
        return Vec::new();
    }
    let blocks = enclosing_blocks(text, offset);
    let innermost = blocks.last().map(String::as_str).unwrap_or("");
    let line = line_before(text, offset);
    let words: Vec<&str> =
        line.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '.')).filter(|w| !w.is_empty()).collect();
    // The word being typed, and what comes before it on the line.
    let typing = if line.ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == '.') {
        words.last().copied()
    } else {
        None
    };
    let before: Vec<&str> = match typing {
        Some(_) => words[..words.len() - 1].to_vec(),
        None => words.clone(),
    };
    let previous = before.last().copied().unwrap_or("");

    // Dotted names first: `sonar.`, `sonar.GROUP.`, `sN.`, `prev.`.
    if let Some(typed) = typing.filter(|typed| typed.contains('.')) {
        return dotted(document, typed);
    }
    let untyped = &line[..line.len() - typing.map_or(0, str::len)];
    if innermost == "in" || untyped.trim_end().ends_with("==") {
        return actions(document);
    }
    match innermost {
        "" => vec![keyword("architecture")],
        "architecture" if previous == "robot" => robots(document),
        "architecture" if before.is_empty() => {
            ["robot", "let", "learner", "behavior", "subsumption", "fsm"].iter().map(|word| keyword(word)).collect()
        }
        "learner" => learner(line),
        "behavior" if before.is_empty() => ["applicable", "history", "stall_limit", "reward", "policy", "learner"]
            .iter()
            .map(|word| keyword(word))
            .collect(),
        "policy" if before.is_empty() => actions(document),
        "reward"
            if before.len() == 1
                && line.trim_start().starts_with(|c: char| c.is_ascii_digit() || c == '+' || c == '-') =>
        {
            vec![keyword("if"), keyword("otherwise")]
        }
        "subsumption" => behaviors(document),
        "fsm" if previous == "start" || previous == "from" => {
            let mut states = behaviors(document);
            if previous == "from" {
                states.push(item("any", CompletionItemKind::KEYWORD, "rules tried in every state"));
            }
            states
        }
        "fsm" if before.is_empty() => vec![keyword("start"), keyword("from")],
        "from" if line.contains("->") && !line.rsplit("->").next().unwrap_or("").contains(',') => behaviors(document),
        _ => condition_words(document),
    }
}

fn actions(document: &Document) -> Vec<CompletionItem> {
    let Some(profile) = &document.profile else { return Vec::new() };
    profile.actions.iter().map(|action| item(&action.name, CompletionItemKind::ENUM_MEMBER, action.motion())).collect()
}

fn behaviors(document: &Document) -> Vec<CompletionItem> {
    document.known_behaviors.iter().map(|name| item(name, CompletionItemKind::CLASS, "behavior")).collect()
}

/// The robot profiles the compiler would find for this document, so that a completion never
/// offers a robot that then fails to compile, nor misses one it would find.
fn robots(document: &Document) -> Vec<CompletionItem> {
    let names = document.library().known_names();
    names.iter().map(|name| item(name, CompletionItemKind::MODULE, "robot profile")).collect()
}

/// In a learner block: field names at the start of a line, a field's values after `=`.
fn learner(line: &str) -> Vec<CompletionItem> {
    // The field is the last word before the `=` (the block may open on the same line).
    let field = |name: &str| {
        name.split(|c: char| !(c.is_alphanumeric() || c == '_')).rfind(|w| !w.is_empty()).unwrap_or("").to_string()
    };
    // After a complete `FIELD = VALUE` (a separator or a space after the value) a new field starts.
    let assignment = line.rsplit_once('=').filter(|(_, value)| {
        let value = value.trim_start();
        !value.contains([',', ';']) && !value.contains(char::is_whitespace)
    });
    match assignment {
        None => LEARNER_FIELD_DOCS
            .iter()
            .map(|field| CompletionItem {
                insert_text: Some(format!("{} = ", field.name)),
                ..item(field.name, CompletionItemKind::FIELD, format!("{} (default {})", field.meaning, field.default))
            })
            .collect(),
        Some((name, _)) => LEARNER_FIELD_DOCS
            .iter()
            .filter(|documented| documented.name == field(name))
            .flat_map(|documented| documented.values.iter())
            .map(|value| item(value, CompletionItemKind::VALUE, format!("a value of `{}`", field(name))))
            .collect(),
    }
}

/// `sonar.` offers groups, `sonar.GROUP.` bins, `sN.` bins, `prev.` what `prev` reads.
fn dotted(document: &Document, typed: &str) -> Vec<CompletionItem> {
    let segments: Vec<&str> = typed.split('.').collect();
    let segments = match segments.as_slice() {
        ["prev", rest @ ..] if rest.len() == 1 => {
            let mut offered: Vec<CompletionItem> = ["bump", "stuck", "sonar"]
                .iter()
                .map(|word| item(word, CompletionItemKind::VARIABLE, "before the move"))
                .collect();
            offered.extend(
                document
                    .known_lets
                    .iter()
                    .map(|name| item(name, CompletionItemKind::VARIABLE, "a let, before the move")),
            );
            return offered;
        }
        ["prev", rest @ ..] => rest.to_vec(),
        _ => segments,
    };
    let Some(profile) = &document.profile else { return Vec::new() };
    let bins = || -> Vec<CompletionItem> {
        profile.sonar.bins.iter().map(|bin| item(&bin.name, CompletionItemKind::ENUM_MEMBER, bin.range())).collect()
    };
    match segments.as_slice() {
        ["sonar", _] => profile
            .sonar
            .groups
            .iter()
            .map(|(group, units)| {
                let listed: Vec<String> = units.iter().map(|unit| format!("s{unit}")).collect();
                item(group, CompletionItemKind::MODULE, format!("units {}", listed.join(", ")))
            })
            .collect(),
        ["sonar", _, _] => bins(),
        [unit, _] if unit.strip_prefix('s').is_some_and(|index| index.parse::<usize>().is_ok()) => bins(),
        _ => Vec::new(),
    }
}

/// What a condition may use: percepts, the file's lets, reductions, action tests, operators.
fn condition_words(document: &Document) -> Vec<CompletionItem> {
    let mut offered: Vec<CompletionItem> =
        PERCEPTS.iter().map(|(name, meaning)| item(name, CompletionItemKind::VARIABLE, *meaning)).collect();
    offered.extend(document.known_lets.iter().map(|name| item(name, CompletionItemKind::VARIABLE, "a let")));
    for (label, insert, detail) in [
        ("any(sonar.GROUP.BIN)", "any(sonar.", "some unit of a sonar group reads a bin"),
        ("all(sonar.GROUP.BIN)", "all(sonar.", "every unit of a sonar group reads a bin"),
        ("action == NAME", "action == ", "the latest action"),
        ("action in { .. }", "action in { ", "the latest action was one of these"),
    ] {
        offered.push(CompletionItem {
            insert_text: Some(insert.to_string()),
            ..item(label, CompletionItemKind::SNIPPET, detail)
        });
    }
    offered.extend(["not", "and", "or", "otherwise"].iter().map(|word| keyword(word)));
    offered
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In the shipped layout (`architectures/` beside `robots/`), a profile one level up is
    /// offered, as the compiler would find it; one beside the file too.
    #[test]
    fn robot_names_come_from_where_the_compiler_looks() {
        let root = tempfile::tempdir().unwrap();
        for folder in ["architectures", "robots", "architectures/robots"] {
            std::fs::create_dir_all(root.path().join(folder)).unwrap();
        }
        std::fs::write(root.path().join("robots/rover.toml"), "").unwrap();
        std::fs::write(root.path().join("architectures/robots/crawler.toml"), "").unwrap();
        let path = root.path().join("architectures/mine.arch");
        let uri: lsp_types::Uri = format!("file://{}", path.display()).parse().unwrap();
        let text = "architecture mine {\n    robot \n}\n".to_string();
        let offset = text.find("robot ").unwrap() + "robot ".len();
        let labels: Vec<String> =
            completions(&Document::new(uri, text), offset).into_iter().map(|item| item.label).collect();
        for name in ["obelix", "rover", "crawler"] {
            assert!(labels.contains(&name.to_string()), "{name} missing from {labels:?}");
        }
    }
}
