//! Colours and text shared by every picture.

/// Okabe and Ito's palette, safe for the common colour-vision deficiencies, in the order
/// series take it. Past its size, series also differ by dash pattern or hatching.
pub const OKABE_ITO: [&str; 8] =
    ["#0072B2", "#E69F00", "#009E73", "#D55E00", "#56B4E9", "#CC79A7", "#F0E442", "#000000"];

/// The dash patterns that tell series apart once the palette is used up.
pub const DASHES: [&str; 4] = ["", "6 3", "2 2", "8 3 2 3"];

/// The colour of series `index`.
pub fn colour(index: usize) -> &'static str {
    OKABE_ITO[index % OKABE_ITO.len()]
}

/// The dash pattern of series `index`: solid for the first round of colours, then the next.
pub fn dash(index: usize) -> &'static str {
    DASHES[(index / OKABE_ITO.len()) % DASHES.len()]
}

/// Text made safe for SVG and HTML, as element text or a quoted attribute: markup characters
/// as entities, and control characters (which XML forbids, a NUL among them, and which would
/// make an SVG unreadable) as U+FFFD, the replacement character.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for character in text.chars() {
        match character {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            '\t' | '\n' | '\r' => out.push(character),
            character if character.is_control() => out.push('\u{fffd}'),
            character => out.push(character),
        }
    }
    out
}
