//! The word under or before the cursor, read lexically so that it works on text that does not
//! parse yet.

use subsume_dsl::source::comment_start;

/// A dotted word (`sonar.front.near`) around `offset`: its start, its text, and which of its
/// dot-separated segments the offset is in.
pub struct WordAt<'t> {
    pub start: usize,
    pub segments: Vec<&'t str>,
    pub segment: usize,
}

fn is_word_byte(byte: u8) -> bool {
    byte.is_ascii_alphanumeric() || byte == b'_' || byte == b'.'
}

pub fn word_at(text: &str, offset: usize) -> Option<WordAt<'_>> {
    let bytes = text.as_bytes();
    let offset = offset.min(bytes.len());
    let mut start = offset;
    while start > 0 && is_word_byte(bytes[start - 1]) {
        start -= 1;
    }
    let mut end = offset;
    while end < bytes.len() && is_word_byte(bytes[end]) {
        end += 1;
    }
    if start == end {
        return None;
    }
    let word = &text[start..end];
    let segment = text[start..offset].matches('.').count();
    Some(WordAt { start, segments: word.split('.').collect(), segment })
}

/// Whether `offset` is inside a comment.
pub fn in_comment(text: &str, offset: usize) -> bool {
    let line_start = text[..offset].rfind('\n').map_or(0, |index| index + 1);
    comment_start(&text[line_start..offset]).is_some()
}

/// The text before `offset` without comments, for reading the blocks that enclose it.
fn code_before(text: &str, offset: usize) -> String {
    text[..offset]
        .split_inclusive('\n')
        .map(|line| match comment_start(line) {
            Some(cut) => format!("{}\n", &line[..cut]),
            None => line.to_string(),
        })
        .collect()
}

/// The blocks that enclose `offset`, outermost first, each named by its keyword:
/// `architecture`, `behavior`, `reward`, `policy`, `learner`, `subsumption`, `fsm`, `from`,
/// `in` (an `action in { .. }` list).
pub fn enclosing_blocks(text: &str, offset: usize) -> Vec<String> {
    let code = code_before(text, offset);
    let mut stack: Vec<String> = Vec::new();
    for (index, character) in code.char_indices() {
        match character {
            '{' => {
                let words: Vec<&str> = code[..index]
                    .rsplit(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .filter(|word| !word.is_empty())
                    .take(2)
                    .collect();
                let keyword = match words.as_slice() {
                    [last, ..] if ["reward", "policy", "learner", "subsumption", "fsm", "in"].contains(last) => last,
                    [_, before, ..] => before,
                    [only] => only,
                    [] => "",
                };
                stack.push(keyword.to_string());
            }
            '}' => {
                stack.pop();
            }
            _ => {}
        }
    }
    stack
}

/// The code on the cursor's line before it, comments removed.
pub fn line_before(text: &str, offset: usize) -> &str {
    let line_start = text[..offset].rfind('\n').map_or(0, |index| index + 1);
    let before = &text[line_start..offset];
    comment_start(before).map_or(before, |cut| &before[..cut])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_and_words_are_read_from_text_that_does_not_parse() {
        let text = "architecture a { # {\n behavior w { reward { +1 if action in { forw";
        assert_eq!(enclosing_blocks(text, text.len()), ["architecture", "behavior", "reward", "in"]);
        let word = word_at("any(sonar.front.ne)", 17).unwrap();
        assert_eq!((word.segments.as_slice(), word.segment), (["sonar", "front", "ne"].as_slice(), 2));
        assert!(in_comment("a # b", 4) && !in_comment("a # b", 1));
    }
}
