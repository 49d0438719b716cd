//! HTML pages: the report of a study, `reproduce` or `ab` (`report.html`), and replays of
//! runs. Every page is one self-contained file: styles, scripts, figures and data inline, no
//! network and no build step, so that it opens from disk anywhere.

pub mod replay;
pub mod report;

use crate::pictures::palette::escape;

const STYLE: &str = include_str!("style.css");
const REPLAY_SCRIPT: &str = include_str!("replay.js");

/// A whole page around `body` (HTML), with the styles and, when asked, the replay viewer.
///
/// The Content-Security-Policy lets no script run but the viewer's own, named by its SHA-256
/// (no `'unsafe-inline'`): whatever a study, world or trace file puts into the page, and
/// whatever escaping might one day miss, a browser runs nothing else. Styles may be inline
/// (the figures' SVG carries them), but with nothing loadable (`default-src 'none'`, images
/// only as `data:`) a style cannot send anything anywhere.
pub fn page(title: &str, body: &str, with_replays: bool) -> String {
    let script = if with_replays { format!("<script>{REPLAY_SCRIPT}</script>\n") } else { String::new() };
    let script_source =
        if with_replays { format!("'sha256-{}'", script_hash(REPLAY_SCRIPT)) } else { "'none'".to_string() };
    let head = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; script-src {script_source}; img-src data:; base-uri 'none'; form-action 'none'\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n",
        escape(title)
    );
    let end = "</body>\n</html>\n";
    // Made at its length: a report that lists every seed of a large study is tens of megabytes,
    // which growing by doubling would hold twice over.
    let mut page = String::with_capacity(head.len() + body.len() + script.len() + end.len());
    for part in [head.as_str(), body, script.as_str(), end] {
        page.push_str(part);
    }
    page
}

/// The base64 SHA-256 of a script's text, as a CSP `'sha256-...'` source names it.
fn script_hash(script: &str) -> String {
    use base64::Engine;
    use sha2::Digest;
    base64::engine::general_purpose::STANDARD.encode(sha2::Sha256::digest(script.as_bytes()))
}

/// JSON made safe to sit inside a `<script>` element: `<` (so neither `</script>` nor `<!--`
/// can appear), `>` and `&` written as JSON's own `\u` escapes, which `JSON.parse` reads back
/// as the same characters, and U+2028 and U+2029 too (line breaks to older JavaScript). These
/// characters can only occur inside JSON strings, so the replacement never touches syntax.
pub(crate) fn script_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for character in json.chars() {
        match character {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            character => out.push(character),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The escaped JSON holds no `<`, reads back as the same value, and the page's policy names
    /// the hash of exactly the script it carries.
    #[test]
    fn script_json_round_trips_and_the_policy_names_the_script() {
        let value = serde_json::json!({"name": "</script><!-- a & b > c \u{2028}\u{2029}"});
        let text = script_json(&serde_json::to_string(&value).unwrap());
        assert!(!text.contains('<') && !text.contains('>') && !text.contains('&'), "{text}");
        assert!(!text.contains('\u{2028}') && !text.contains('\u{2029}'));
        assert_eq!(serde_json::from_str::<serde_json::Value>(&text).unwrap(), value);
        let with = page("t", "", true);
        assert!(with.contains(&format!("script-src 'sha256-{}'", script_hash(REPLAY_SCRIPT))));
        assert!(with.contains(&format!("<script>{REPLAY_SCRIPT}</script>")));
        assert!(!with.contains("script-src 'unsafe-inline'"));
        assert!(page("t", "", false).contains("script-src 'none'"));
        // The hash is SHA-256 in base64, as browsers compute it (FIPS 180-2's "abc").
        assert_eq!(script_hash("abc"), "ungWv48Bz+pBQUDeXa4iI7ADYaOWF3qctBD/YfIAFa0=");
    }
}
