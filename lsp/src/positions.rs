//! Byte offsets in a document and LSP positions (line, UTF-16 column), both ways.

use lsp_types::{Position, Range};
use subsume_dsl::source::Span;

/// Where each line of a text starts. The text is the compiler's (`normalise_text`: no
/// byte-order mark, CR-only line ends made newlines, which the editor counts as line ends
/// too); `first_line_shift` is the UTF-16 units the editor's first line holds before it (1 for
/// a byte-order mark the editor kept, else 0).
pub struct LineIndex {
    starts: Vec<usize>,
    first_line_shift: u32,
}

impl LineIndex {
    pub fn new(text: &str, first_line_shift: u32) -> LineIndex {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(index, _)| index + 1));
        LineIndex { starts, first_line_shift }
    }

    /// The position of a byte offset; an offset inside a character counts from its start.
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let offset = subsume_dsl::source::floor_char_boundary(text, offset.min(text.len()));
        let line = self.starts.partition_point(|&start| start <= offset) - 1;
        let column = text[self.starts[line]..offset].encode_utf16().count() as u32;
        Position::new(line as u32, if line == 0 { column + self.first_line_shift } else { column })
    }

    pub fn range(&self, text: &str, span: Span) -> Range {
        Range::new(self.position(text, span.start), self.position(text, span.end))
    }

    /// The byte offset of a position; past the end of a line is its end, past the last line the
    /// end of the text.
    pub fn offset(&self, text: &str, position: Position) -> usize {
        let Some(&start) = self.starts.get(position.line as usize) else { return text.len() };
        let wanted = if position.line == 0 {
            position.character.saturating_sub(self.first_line_shift)
        } else {
            position.character
        };
        let mut units = 0;
        for (index, character) in text[start..].char_indices() {
            if units >= wanted as usize || character == '\n' {
                return start + index;
            }
            units += character.len_utf16();
        }
        text.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_utf16_units_both_ways() {
        let text = "ab\n# é𝄞x\nlast";
        let index = LineIndex::new(text, 0);
        let x = text.find('x').unwrap();
        assert_eq!(index.position(text, x), Position::new(1, 5), "é is one unit, 𝄞 two");
        assert_eq!(index.offset(text, Position::new(1, 5)), x);
        assert_eq!(index.offset(text, Position::new(0, 99)), 2, "past the end of a line");
        assert_eq!(index.offset(text, Position::new(9, 0)), text.len());
        assert_eq!(index.position(text, text.len()), Position::new(2, 4));
        // A byte-order mark the editor kept is one unit before the first line's text.
        let marked = LineIndex::new(text, 1);
        assert_eq!(marked.position(text, 1), Position::new(0, 2));
        assert_eq!(marked.offset(text, Position::new(0, 2)), 1);
        assert_eq!(marked.position(text, x), Position::new(1, 5));
    }
}
