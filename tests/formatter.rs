//! The formatter's promises, property-tested: formatting any file that parses gives a file
//! that compiles to the identical plan (or the same diagnostics), keeps every comment, and is
//! left alone by a second formatting. Checked on every `.arch` file of the project, on those
//! files with their layout scrambled and comments added, and on architectures generated at
//! random with random layout.

use proptest::prelude::*;
use std::path::Path;
use subsume_dsl::format::format_text;
use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::SourceFile;

/// Every `.arch` file of the project that parses.
fn corpus() -> Vec<(String, String)> {
    let mut files = Vec::new();
    for folder in ["architectures", "tests/diagnostics", "examples/snapshot-testing/architectures"] {
        let mut paths: Vec<_> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(folder))
            .expect("the folder exists")
            .map(|entry| entry.expect("a folder entry").path())
            .filter(|path| path.extension().is_some_and(|extension| extension == "arch"))
            .collect();
        paths.sort();
        for path in paths {
            let Ok(text) = std::fs::read_to_string(&path) else { continue };
            if format_text(&text).is_ok() {
                files.push((path.display().to_string(), text));
            }
        }
    }
    assert!(files.len() >= 40, "the corpus holds the shipped files and the diagnostics cases");
    files
}

/// What a file means: its plan's stable text and JSON, or its diagnostics without positions.
fn meaning(text: &str) -> String {
    let compiled = subsume_dsl::compile(&SourceFile::new("a.arch", text), &ProfileLibrary::default());
    match &compiled.plan {
        Some(plan) => format!(
            "{}\n{}",
            subsume_dsl::emit::plan_text(plan),
            serde_json::to_string(plan).expect("a plan serialises")
        ),
        None => compiled
            .diagnostics
            .iter()
            .map(|diagnostic| format!("{} {}\n", diagnostic.code.as_str(), diagnostic.message))
            .collect(),
    }
}

/// Every comment's text, in order.
fn comments(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|line| {
            let start = [line.find('#'), line.find("//")].into_iter().flatten().min()?;
            Some(line[start..].trim_end().to_string())
        })
        .collect()
}

/// The three promises, for one text that parses.
fn check_promises(text: &str) -> Result<String, TestCaseError> {
    let formatted = format_text(text).map_err(|error| TestCaseError::fail(format!("not formatted: {error:?}")))?;
    prop_assert_eq!(meaning(&formatted), meaning(text), "the meaning changed:\n{}\n---\n{}", text, formatted);
    prop_assert_eq!(comments(&formatted), comments(text), "comments changed:\n{}\n---\n{}", text, formatted);
    let again = format_text(&formatted).expect("a formatted file parses");
    prop_assert_eq!(&again, &formatted, "a second formatting changed the file:\n{}", text);
    Ok(formatted)
}

#[test]
fn every_project_file_keeps_its_meaning_and_comments_and_is_a_fixed_point_once_formatted() {
    for (path, text) in corpus() {
        check_promises(&text).unwrap_or_else(|error| panic!("{path}: {error}"));
    }
}

#[test]
fn the_shipped_architectures_are_formatted() {
    for (path, text) in corpus().into_iter().filter(|(path, _)| !path.contains("tests/diagnostics")) {
        assert_eq!(format_text(&text).unwrap(), text, "{path} is not formatted; run `subsume fmt {path}`");
    }
}

/// The whitespace runs of a text outside comments, as (start, end) byte ranges. A run that
/// follows a comment starts after that comment's newline, so that changing it never moves code
/// into a comment.
fn whitespace_runs(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut runs = Vec::new();
    let mut index = 0;
    while index < bytes.len() {
        match bytes[index] {
            b'#' => index += text[index..].find('\n').map_or(text.len() - index, |offset| offset + 1),
            b'/' if text[index..].starts_with("//") => {
                index += text[index..].find('\n').map_or(text.len() - index, |offset| offset + 1)
            }
            b' ' | b'\t' | b'\n' => {
                let start = index;
                while index < bytes.len() && matches!(bytes[index], b' ' | b'\t' | b'\n') {
                    index += 1;
                }
                // A run that reaches a comment keeps its last newline, so that a comment on its
                // own line stays there, and one that ends a line stays on that line.
                runs.push((start, index));
            }
            _ => index += 1,
        }
    }
    runs
}

/// Changes the horizontal whitespace of every run (the newlines stay): spaces and tabs of any
/// length, at least one where the run had no newline.
fn scramble_horizontally(text: &str, choices: &[u8]) -> String {
    let mut scrambled = String::new();
    let mut last = 0;
    for (index, (start, end)) in whitespace_runs(text).into_iter().enumerate() {
        scrambled.push_str(&text[last..start]);
        let choice = choices[index % choices.len()];
        let newlines = text[start..end].matches('\n').count();
        let filler = ["", " ", "  ", "\t", " \t "][usize::from(choice) % 5];
        if newlines == 0 {
            scrambled.push_str(if filler.is_empty() { " " } else { filler });
        } else {
            for _ in 0..newlines {
                scrambled.push_str(filler);
                scrambled.push('\n');
            }
            scrambled.push_str(filler);
        }
        last = end;
    }
    scrambled.push_str(&text[last..]);
    scrambled
}

/// Changes the shape of the text: runs without a newline may become line breaks, runs with
/// one may lose it, and comments are added on their own lines and at the ends of lines. A run
/// next to a comment keeps its newline.
fn scramble_vertically(text: &str, choices: &[u8]) -> String {
    let mut scrambled = String::new();
    let mut last = 0;
    for (index, (start, end)) in whitespace_runs(text).into_iter().enumerate() {
        scrambled.push_str(&text[last..start]);
        let run = &text[start..end];
        let after_comment = start > 0 && text[..start].lines().last().is_some_and(|line| comments(line).len() == 1);
        let before_comment = text[end..].starts_with('#') || text[end..].starts_with("//");
        let choice = choices[index % choices.len()];
        let replacement = if after_comment || before_comment || end == text.len() {
            run.to_string()
        } else {
            match choice % 8 {
                0 => "\n".to_string(),
                1 => " ".to_string(),
                2 => "\n\n\n".to_string(),
                3 => format!("  # note {index}\n"),
                4 => format!("\n// note {index}\n"),
                _ => run.to_string(),
            }
        };
        scrambled.push_str(&replacement);
        last = end;
    }
    scrambled.push_str(&text[last..]);
    scrambled
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// The canonical layout does not depend on spaces and tabs: a scrambled file formats to what
    /// the file itself formats to.
    #[test]
    fn spaces_and_tabs_do_not_change_the_layout(choices in proptest::collection::vec(any::<u8>(), 1..64)) {
        for (path, text) in corpus() {
            let scrambled = scramble_horizontally(&text, &choices);
            let formatted = check_promises(&scrambled).map_err(|error| TestCaseError::fail(format!("{path}: {error}")))?;
            prop_assert_eq!(formatted, format_text(&text).unwrap(), "{}", path);
        }
    }

    #[test]
    fn rewrapped_and_commented_files_keep_their_promises(choices in proptest::collection::vec(any::<u8>(), 1..64)) {
        for (path, text) in corpus() {
            let scrambled = scramble_vertically(&text, &choices);
            if format_text(&scrambled).is_ok() {
                check_promises(&scrambled).map_err(|error| TestCaseError::fail(format!("{path}: {error}")))?;
            }
        }
    }

    #[test]
    fn generated_architectures_keep_their_promises(tokens in architecture(), gaps in proptest::collection::vec(0u8..12, 1..400)) {
        let text = lay_out(&tokens, &gaps);
        check_promises(&text)?;
    }
}

// A generator of architectures as token lists: every construct of the language, names from
// small sets so that many compile and the rest give diagnostics.

fn words(list: &'static [&'static str]) -> impl Strategy<Value = Vec<String>> {
    proptest::sample::select(list).prop_map(|word| word.split(' ').map(String::from).collect())
}

fn expression() -> impl Strategy<Value = Vec<String>> {
    let leaf = prop_oneof![
        words(&["bump", "stuck", "forward", "prev.bump", "expired", "always", "near_front", "sonar.front.near"]),
        words(&["any ( sonar.front.near )", "all ( sonar.left.far )", "action == left45"]),
        words(&["action in { forward , right22 }", "action in { left22 }"]),
    ];
    leaf.prop_recursive(4, 24, 3, |inner| {
        prop_oneof![
            (inner.clone(), proptest::sample::select(&["and", "or"][..]), inner.clone()).prop_map(|(a, op, b)| {
                let mut tokens = a;
                tokens.push(op.to_string());
                tokens.extend(b);
                tokens
            }),
            inner.clone().prop_map(|a| [vec!["not".to_string()], a].concat()),
            inner.prop_map(|a| [vec!["(".to_string()], a, vec![")".to_string()]].concat()),
        ]
    })
}

fn condition() -> impl Strategy<Value = Vec<String>> {
    prop_oneof![
        1 => Just(vec!["otherwise".to_string()]),
        3 => expression().prop_map(|expr| [vec!["if".to_string()], expr].concat()),
    ]
}

fn block(keyword: &[&str], items: Vec<Vec<String>>, separators: &[bool]) -> Vec<String> {
    let mut tokens: Vec<String> = keyword.iter().map(|word| word.to_string()).collect();
    tokens.push("{".into());
    for (index, item) in items.into_iter().enumerate() {
        tokens.extend(item);
        if separators.get(index).copied().unwrap_or(false) {
            tokens.push(if index % 2 == 0 { ";" } else { "," }.into());
        }
    }
    tokens.push("}".into());
    tokens
}

fn behavior() -> impl Strategy<Value = Vec<String>> {
    let reward_case = (proptest::sample::select(&["+1", "-3", "0", "0.5", "+10", "-1e1"][..]), condition())
        .prop_map(|(number, condition)| [vec![number.to_string()], condition].concat());
    let policy_rule = (proptest::sample::select(&["forward", "left22", "right45"][..]), condition())
        .prop_map(|(action, condition)| [vec![action.to_string()], condition].concat());
    let item = prop_oneof![
        expression().prop_map(|expr| [vec!["applicable".to_string()], expr].concat()),
        words(&["history 5", "history 0", "stall_limit 20", "policy random"]),
        (proptest::collection::vec(reward_case, 0..4), proptest::collection::vec(any::<bool>(), 4))
            .prop_map(|(cases, separators)| block(&["reward"], cases, &separators)),
        (proptest::collection::vec(policy_rule, 0..3), proptest::collection::vec(any::<bool>(), 3))
            .prop_map(|(rules, separators)| block(&["policy"], rules, &separators)),
        words(&["learner { explore = 0.2 }", "learner { generalize = hamming ( 1 ) , backup = 3 }"]),
    ];
    (
        proptest::sample::select(&["wander", "find", "push"][..]),
        proptest::collection::vec(item, 0..5),
        proptest::collection::vec(any::<bool>(), 5),
    )
        .prop_map(|(name, items, separators)| block(&["behavior", name], items, &separators))
}

fn wiring() -> impl Strategy<Value = Vec<String>> {
    let chain = words(&["wander", "push > wander", "find > push > wander"]);
    let rule = (expression(), proptest::sample::select(&["wander", "find", "push"][..]))
        .prop_map(|(guard, target)| [guard, vec!["->".to_string(), target.to_string()]].concat());
    let from =
        (proptest::sample::select(&["any", "wander", "find", "push"][..]), proptest::collection::vec(rule, 0..4))
            .prop_map(|(state, rules)| {
                let separators = vec![true; rules.len().saturating_sub(1)];
                block(&["from", state], rules, &separators)
            });
    prop_oneof![
        proptest::collection::vec(chain, 1..3).prop_map(|chains| block(&["subsumption"], chains, &[])),
        (words(&["start wander", "start find"]), proptest::collection::vec(from, 0..5))
            .prop_map(|(start, froms)| block(&["fsm"], [vec![start], froms].concat(), &[])),
    ]
}

fn architecture() -> impl Strategy<Value = Vec<String>> {
    let learner = words(&[
        "learner { method = q beta = 0.5 gamma = 0.9 }",
        "learner { method = clustering ( epsilon = 0.01 , delta = 0.5 , rho = 0.5 ) backup = 0 }",
        "learner { generalize = weighted_hamming ( radius = 2 , bump = 5 , stuck = 5 , near = 2 , other = 1 ) }",
    ]);
    let item = prop_oneof![
        2 => expression().prop_map(|expr| [vec!["let".to_string(), "near_front".to_string(), "=".to_string()], expr].concat()),
        1 => learner,
        4 => behavior(),
        2 => wiring(),
    ];
    proptest::collection::vec(item, 0..7).prop_map(|items| {
        let mut all = vec![vec!["robot".to_string(), "obelix".to_string()]];
        all.extend(items);
        block(&["architecture", "generated"], all, &[])
    })
}

/// Joins tokens with generated whitespace: spaces, line breaks, blank lines and comments.
fn lay_out(tokens: &[String], gaps: &[u8]) -> String {
    let mut text = String::from("# generated\n");
    for (index, token) in tokens.iter().enumerate() {
        if index > 0 {
            text.push_str(match gaps[index % gaps.len()] {
                0..=5 => " ",
                6 => "\n",
                7 => "\n\n\n",
                8 => "  # a note\n",
                9 => "\n    // own line\n",
                10 => "\t",
                _ => "\n        ",
            });
        }
        text.push_str(token);
    }
    text.push('\n');
    text
}
