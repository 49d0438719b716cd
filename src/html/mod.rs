//! HTML pages: the report of a study, `reproduce` or `ab` (`report.html`), and replays of
//! runs. Every page is one self-contained file: styles, scripts, figures and data inline, no
//! network and no build step, so that it opens from disk anywhere.

pub mod replay;
pub mod report;

use crate::pictures::palette::escape;

const STYLE: &str = include_str!("style.css");
const REPLAY_SCRIPT: &str = include_str!("replay.js");

/// A whole page around `body` (HTML), with the styles and, when asked, the replay viewer.
pub fn page(title: &str, body: &str, with_replays: bool) -> String {
    let script = if with_replays { format!("<script>\n{REPLAY_SCRIPT}</script>\n") } else { String::new() };
    let head = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; script-src 'unsafe-inline'; img-src data:\">\n\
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

/// JSON made safe to sit inside a `<script>` element.
pub(crate) fn script_json(json: &str) -> String {
    json.replace("</", "<\\/").replace("<!--", "<\\!--")
}
