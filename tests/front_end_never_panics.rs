//! The front end must answer every input with a plan or diagnostics, never a panic:
//! arbitrary text and bytes, and valid architectures mutated at random.

use proptest::prelude::*;
use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::SourceFile;

const SHIPPED: &[&str] = &[
    include_str!("../architectures/obelix3.arch"),
    include_str!("../architectures/obelix6.arch"),
    include_str!("../architectures/monolithic.arch"),
    include_str!("../architectures/handcoded.arch"),
];

/// Pieces of the language that mutations insert, so that mutants stay close to valid text.
const TOKENS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    ",",
    ";",
    ">",
    "->",
    "=",
    "==",
    ".",
    "and",
    "or",
    "not",
    "if",
    "otherwise",
    "any",
    "all",
    "prev.",
    "sonar.front.near",
    "sonar.x.y",
    "bump",
    "stuck",
    "forward",
    "expired",
    "always",
    "action",
    "in",
    "behavior",
    "let",
    "learner",
    "history",
    "stall_limit",
    "policy",
    "random",
    "reward",
    "fsm",
    "from",
    "start",
    "subsumption",
    "hamming(",
    "clustering(",
    "-3",
    "1e309",
    "0.5",
    "99999999999",
    "é",
    "\u{0}",
    "\n",
    "#",
];

fn compile_never_panics(text: &str) {
    let source = SourceFile::new("mutant.arch", text);
    let compiled = subsume_dsl::compile(&source, &ProfileLibrary::default());
    for diagnostic in &compiled.diagnostics {
        let rendered = subsume_dsl::diagnostic::render(diagnostic, &source, subsume_dsl::diagnostic::Colour::Plain);
        assert!(rendered.contains(diagnostic.code.as_str()));
    }
    if let Some(plan) = compiled.plan {
        let _ = subsume_dsl::emit::plan_text(&plan);
        let _ = subsume_dsl::emit::dot(&plan);
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete { at: usize, length: usize },
    Insert { at: usize, token: usize },
    Duplicate { at: usize, length: usize },
    Truncate { at: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(at, length)| Mutation::Delete { at, length }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, token)| Mutation::Insert { at, token }),
        (any::<usize>(), 1usize..80).prop_map(|(at, length)| Mutation::Duplicate { at, length }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

fn boundary(text: &str, at: usize) -> usize {
    let mut at = at % (text.len() + 1);
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn apply(text: &str, mutation: &Mutation) -> String {
    match *mutation {
        Mutation::Delete { at, length } => {
            let start = boundary(text, at);
            let end = boundary(text, (start + length).min(text.len()));
            format!("{}{}", &text[..start], &text[end.max(start)..])
        }
        Mutation::Insert { at, token } => {
            let at = boundary(text, at);
            format!("{} {} {}", &text[..at], TOKENS[token], &text[at..])
        }
        Mutation::Duplicate { at, length } => {
            let start = boundary(text, at);
            let end = boundary(text, (start + length).min(text.len())).max(start);
            format!("{}{}", &text[..end], &text[start..])
        }
        Mutation::Truncate { at } => text[..boundary(text, at)].to_string(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        compile_never_panics(&text);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let _ = subsume_dsl::compile_bytes("bytes.arch", &bytes, &ProfileLibrary::default());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_architectures_never_panic(which in 0..SHIPPED.len(), mutations in proptest::collection::vec(mutation(), 1..6)) {
        let mut text = SHIPPED[which].to_string();
        for mutation in &mutations {
            text = apply(&text, mutation);
        }
        compile_never_panics(&text);
    }
}
