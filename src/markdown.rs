//! Text from the user's files (study titles, claims, world names, ...) as Markdown that reads
//! back as exactly that text: `report.md` is Markdown, and `report.html` is that Markdown
//! rendered, so a study's text must never become markup, a table cell or a link there.
//! The renderer in `html::report` drops raw HTML and unsafe links as well; escaping here is
//! what makes the text come out as written rather than merely harmless.

/// `text` as Markdown inline text: every character Markdown could read as markup there is
/// backslash-escaped (CommonMark lets any ASCII punctuation be escaped), and line breaks become
/// spaces so that the text stays in its table cell, heading or paragraph.
///
/// Brackets are escaped only where they could make a link or an image (`](`, `][`, `]:`,
/// `![`, or `[` opening a line, where a link definition would start), so that the papers'
/// `[M97] Table 1` reads as itself in `report.md` and on the terminal too; with no definition
/// anywhere in the document, a lone `[M97]` is text.
pub fn text(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    // At the start of a line a few more characters are markup: a list item (`-`, `+`, `1.`,
    // `1)`), a heading (`#`, or a `=` or `-` underline) and, after four spaces, a code block.
    let text = text.trim_start();
    let digits = text.chars().take_while(char::is_ascii_digit).count();
    let marker = match text.as_bytes().get(digits) {
        Some(b'.' | b')') if digits > 0 => Some(digits),
        Some(b'-' | b'+' | b'=' | b'#' | b'[') if digits == 0 => Some(0),
        _ => None,
    };
    let characters: Vec<char> = text.chars().collect();
    for (at, character) in characters.iter().copied().enumerate() {
        let next = characters.get(at + 1).copied();
        let escaped = Some(at) == marker
            || match character {
                '\\' | '`' | '*' | '_' | '<' | '>' | '|' | '&' => true,
                ']' => matches!(next, Some('(' | '[' | ':')),
                '!' => next == Some('['),
                _ => false,
            };
        match character {
            _ if escaped => {
                out.push('\\');
                out.push(character);
            }
            '\n' | '\r' | '\u{2028}' | '\u{2029}' => out.push(' '),
            // Other control characters (a NUL among them) are not text anyone meant to show.
            character if character.is_control() && character != '\t' => out.push('\u{fffd}'),
            character => out.push(character),
        }
    }
    out
}

/// `text` as a paragraph or more: as [`text`], but line breaks are kept, so a description
/// keeps its paragraphs.
pub fn paragraphs(text: &str) -> String {
    text.lines().map(self::text).collect::<Vec<_>>().join("\n")
}

/// `text` as a Markdown code span that shows it whatever it holds: fenced by one backtick more
/// than its longest run of backticks.
pub fn code(text: &str) -> String {
    let text: String = text
        .chars()
        .map(|character| {
            if character.is_control() {
                if character == '\t' {
                    ' '
                } else {
                    '\u{fffd}'
                }
            } else {
                character
            }
        })
        .collect();
    let mut longest = 0;
    let mut run = 0;
    for character in text.chars() {
        run = if character == '`' { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    let fence = "`".repeat(longest + 1);
    let padded = if text.starts_with('`') || text.ends_with('`') { format!(" {text} ") } else { text };
    format!("{fence}{padded}{fence}")
}

/// [`code`] for a table cell: `|` escaped as well, so that the cell is not split (GFM reads
/// `\|` inside a code span in a table as `|`).
pub fn code_cell(text: &str) -> String {
    code(&text.replace('|', "\\|"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rendered(markdown: &str) -> String {
        let mut html = String::new();
        let parser = pulldown_cmark::Parser::new_ext(markdown, pulldown_cmark::Options::ENABLE_TABLES);
        pulldown_cmark::html::push_html(&mut html, parser);
        html
    }

    /// Hostile text renders as the same text, escaped for HTML, and never as an element, a
    /// link or an extra table cell.
    #[test]
    fn escaped_text_renders_as_itself() {
        let hostile = "<script>x()</script> <img src=x onerror=y> [a](javascript:z) *b* | c `d` &lt; \\e <!-- f";
        let html = rendered(&format!("| one | two |\n|---|---|\n| {} | {} |\n", text(hostile), code_cell(hostile)));
        assert!(!html.contains("<script"), "{html}");
        assert!(!html.contains("<img"), "{html}");
        assert!(!html.contains("<a "), "{html}");
        assert!(!html.contains("<em>"), "{html}");
        assert!(!html.contains("<!--"), "{html}");
        assert_eq!(html.matches("<td>").count(), 2, "{html}");
        assert!(html.contains("&lt;script&gt;x()&lt;/script&gt;"), "{html}");
        assert!(html.contains("&amp;lt;"), "{html}");
        let paragraph = rendered(&paragraphs("first <b>\n\nsecond"));
        assert_eq!(paragraph, "<p>first &lt;b&gt;</p>\n<p>second</p>\n");
    }
}
