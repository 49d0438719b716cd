//! The editor packages stay true to the language: the TextMate grammar is valid JSON, the VS
//! Code folder carries the same grammar, and every keyword the parser knows is highlighted.

mod common;

use common::workspace;

fn read(path: &str) -> String {
    std::fs::read_to_string(workspace().join(path)).unwrap_or_else(|error| panic!("{path}: {error}"))
}

#[test]
fn the_textmate_grammar_highlights_every_keyword_of_the_language() {
    let grammar_text = read("editors/textmate/subsume.tmLanguage.json");
    let grammar: serde_json::Value = serde_json::from_str(&grammar_text).expect("valid JSON");
    assert_eq!(grammar["scopeName"], "source.subsume");
    assert_eq!(grammar["fileTypes"], serde_json::json!(["arch"]));
    assert_eq!(read("editors/vscode/syntaxes/subsume.tmLanguage.json"), grammar_text, "the VS Code copy differs");
    let package: serde_json::Value = serde_json::from_str(&read("editors/vscode/package.json")).unwrap();
    assert_eq!(package["contributes"]["grammars"][0]["scopeName"], "source.subsume");
    // The extension starts the language server this binary serves.
    let main = package["main"].as_str().expect("the extension has an entry point");
    let extension = read(&format!("editors/vscode/{}", main.trim_start_matches("./")));
    assert!(extension.contains(r#"args: ["lsp"]"#), "the extension starts `subsume lsp`");
    assert_eq!(package["activationEvents"], serde_json::json!(["onLanguage:subsume"]));
    serde_json::from_str::<serde_json::Value>(&read("editors/vscode/language-configuration.json")).unwrap();
    // Every quoted word of the parser's grammar is a keyword some pattern names.
    let keywords = subsume_dsl::parse::grammar_words();
    assert!(keywords.len() > 20, "{keywords:?}");
    for keyword in keywords {
        let named = grammar_text.contains(&format!("|{keyword}|"))
            || grammar_text.contains(&format!("({keyword}|"))
            || grammar_text.contains(&format!("|{keyword})"));
        assert!(named, "keyword `{keyword}` is not highlighted by editors/textmate/subsume.tmLanguage.json");
    }
}
