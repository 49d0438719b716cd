//! `report.html`: the report of `reproduce`, `study` and `ab` as one page. Its text and tables
//! are `report.md`'s own Markdown, rendered (so the two never disagree), with every figure
//! inline, the paired runs behind each comparison, and replays of the kept seeds.

use crate::html::page;
use crate::pictures::palette::escape;
use crate::study::summary::StudySummary;
use crate::study::write::{comparison_anchor, format_number};
use std::fmt::Write;

/// A figure of the report, drawn as SVG.
pub struct ReportFigure {
    pub title: String,
    pub svg: String,
    pub caption: String,
}

/// A replay kept for one seed of one experiment, or of several side by side (an HTML fragment
/// of the replay viewer).
pub struct ReportReplay {
    pub experiments: Vec<String>,
    pub seed: u64,
    pub html: String,
}

impl ReportReplay {
    fn anchor(&self, study: &str) -> String {
        replay_anchor(study, &self.experiments.join("-vs-"), self.seed)
    }
}

/// One study's part of the page.
pub struct StudySection<'a> {
    pub summary: &'a StudySummary,
    /// The study's part of `report.md`.
    pub markdown: String,
    pub figures: Vec<ReportFigure>,
    pub replays: Vec<ReportReplay>,
}

/// An id that every browser accepts in a fragment: letters, digits, `-` and `_`.
pub fn anchor_safe(text: &str) -> String {
    text.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' }).collect()
}

fn replay_anchor(study: &str, experiment: &str, seed: u64) -> String {
    format!("{}-replay-{}-seed-{seed}", anchor_safe(study), anchor_safe(experiment))
}

/// Markdown as HTML, with links into `report.html` made links within the page. The writers
/// escape the user's text (`crate::markdown`); this renderer does not rely on it: raw HTML is
/// shown as text, images as their description, and a link whose address could run script or
/// leave the page's files (anything but a fragment, a relative path or http, https and mailto)
/// as its text alone.
fn rendered(markdown: &str) -> String {
    use pulldown_cmark::{Event, Tag, TagEnd};
    let mut dropped_links = Vec::new();
    let parser = pulldown_cmark::Parser::new_ext(markdown, pulldown_cmark::Options::ENABLE_TABLES).filter_map(
        |event| match event {
            Event::Html(raw) | Event::InlineHtml(raw) => Some(Event::Text(raw)),
            Event::Start(Tag::Link { ref dest_url, .. }) => {
                let safe = link_is_safe(dest_url);
                dropped_links.push(!safe);
                safe.then_some(event)
            }
            Event::End(TagEnd::Link) => (!dropped_links.pop().unwrap_or(false)).then_some(event),
            Event::Start(Tag::Image { .. }) | Event::End(TagEnd::Image) => None,
            event => Some(event),
        },
    );
    let mut html = String::new();
    pulldown_cmark::html::push_html(&mut html, parser);
    html.replace("href=\"report.html#", "href=\"#")
}

/// Whether a link may stay a link: a fragment, a path relative to the page, or an http, https
/// or mailto address. `javascript:`, `data:`, `vbscript:`, `file:` and every other scheme are
/// refused, however written (browsers ignore case, and tabs and newlines inside a scheme).
fn link_is_safe(address: &str) -> bool {
    let compact: String =
        address.chars().filter(|character| !character.is_whitespace() && !character.is_control()).collect();
    let lower = compact.to_ascii_lowercase();
    match lower.find([':', '/', '?', '#']) {
        Some(at) if lower.as_bytes()[at] == b':' => {
            matches!(&lower[..at], "http" | "https" | "mailto")
        }
        _ => !lower.starts_with("//") && !lower.starts_with("\\\\"),
    }
}

/// chosen: a comparison's table on the page lists at most its first 1,000 paired seeds (and
/// every seed with a replay), so that a large study's page stays one a browser opens (the
/// 10,000-seed M97 study's page was 23 MB); the data files keep every seed.
pub const SEEDS_LISTED: usize = 1_000;

/// The whole page: the preamble, each study with its figures, runs and replays, then `tail`
/// (the robustness table of `reproduce`), all in Markdown but the figures and replays.
/// `every_seed_in` says (in HTML) where a comparison's seeds beyond `SEEDS_LISTED` are.
pub fn report_page(title: &str, preamble: &str, sections: &[StudySection], tail: &str, every_seed_in: &str) -> String {
    let mut body = rendered(preamble);
    let mut with_replays = false;
    if sections.len() > 1 {
        body.push_str("<nav><p>Studies: ");
        let links: Vec<String> = sections
            .iter()
            .map(|section| {
                format!("<a href=\"#{}\">{}</a>", anchor_safe(&section.summary.name), escape(&section.summary.name))
            })
            .collect();
        body.push_str(&links.join(" · "));
        body.push_str("</p></nav>\n");
    }
    for section in sections {
        let summary = section.summary;
        let _ = writeln!(body, "<section id=\"{}\">", anchor_safe(&summary.name));
        body.push_str(&rendered(&section.markdown));
        if !section.figures.is_empty() {
            let _ = writeln!(body, "<h3>Figures</h3>");
            for figure in &section.figures {
                let _ = writeln!(
                    body,
                    "<figure>\n{}<figcaption>{}: {}</figcaption>\n</figure>",
                    figure.svg,
                    escape(&figure.title),
                    escape(&figure.caption)
                );
            }
        }
        if !summary.comparisons.is_empty() {
            let _ = writeln!(body, "<h3>The runs behind each comparison</h3>");
            for (index, result) in summary.comparisons.iter().enumerate() {
                let comparison = &result.comparison;
                let _ = writeln!(
                    body,
                    "<details id=\"{}\"><summary>{}: <code>{}</code> of <code>{}</code> against <code>{}</code>, {} paired seeds</summary>",
                    comparison_anchor(&summary.name, index),
                    escape(&crate::study::file::cited(&comparison.claim, &comparison.source)),
                    escape(&comparison.measure),
                    escape(&comparison.a),
                    escape(&comparison.b),
                    result.seeds.len()
                );
                let _ =
                    writeln!(body, "<table><tr><th>seed</th><th>A</th><th>B</th><th>A - B</th><th>replays</th></tr>");
                for (index, ((seed, a), b)) in
                    result.seeds.iter().zip(&result.a_values).zip(&result.b_values).enumerate()
                {
                    let links: Vec<String> = section
                        .replays
                        .iter()
                        .filter(|replay| {
                            replay.seed == *seed
                                && (replay.experiments.contains(&comparison.a)
                                    || replay.experiments.contains(&comparison.b))
                        })
                        .map(|replay| {
                            format!(
                                "<a href=\"#{}\">{}</a>",
                                replay.anchor(&summary.name),
                                escape(&replay.experiments.join(" | "))
                            )
                        })
                        .collect();
                    if index >= SEEDS_LISTED && links.is_empty() {
                        continue;
                    }
                    let _ = writeln!(
                        body,
                        "<tr><td class=\"number\">{seed}</td><td class=\"number\">{}</td><td class=\"number\">{}</td><td class=\"number\">{}</td><td>{}</td></tr>",
                        format_number(*a),
                        format_number(*b),
                        format_number(a - b),
                        links.join(" ")
                    );
                }
                body.push_str("</table>");
                if result.seeds.len() > SEEDS_LISTED {
                    let _ = write!(
                        body,
                        "<p>The first {SEEDS_LISTED} of {} paired seeds{}; {every_seed_in}.</p>",
                        result.seeds.len(),
                        if section.replays.is_empty() { "" } else { " and those with replays" },
                    );
                }
                body.push_str("</details>\n");
            }
        }
        if !section.replays.is_empty() {
            with_replays = true;
            let _ = writeln!(body, "<h3>Replays</h3>");
            for replay in &section.replays {
                let _ = writeln!(
                    body,
                    "<h4 id=\"{}\">{}, seed {}</h4>",
                    replay.anchor(&summary.name),
                    escape(&replay.experiments.join(" | ")),
                    replay.seed
                );
                body.push_str(&replay.html);
            }
        }
        body.push_str("</section>\n");
    }
    body.push_str(&rendered(tail));
    page(title, &body, with_replays)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The elements Markdown itself makes; anything else in the output came from the input.
    const MARKDOWN_ELEMENTS: &[&str] = &[
        "p",
        "h1",
        "h2",
        "h3",
        "h4",
        "h5",
        "h6",
        "em",
        "strong",
        "code",
        "pre",
        "a",
        "ul",
        "ol",
        "li",
        "blockquote",
        "hr",
        "br",
        "table",
        "thead",
        "tbody",
        "tr",
        "th",
        "td",
    ];

    /// Every element name and every `href` of `html`.
    fn elements_and_links(html: &str) -> (Vec<String>, Vec<String>) {
        let mut names = Vec::new();
        let mut links = Vec::new();
        for piece in html.split('<').skip(1) {
            let name: String = piece
                .trim_start_matches('/')
                .chars()
                .take_while(|character| character.is_ascii_alphanumeric())
                .collect();
            names.push(name.to_ascii_lowercase());
            let tag = piece.split('>').next().unwrap_or_default();
            if let Some(at) = tag.find("href=\"") {
                links.push(tag[at + 6..].split('"').next().unwrap_or_default().to_string());
            }
        }
        (names, links)
    }

    fn hostile_text() -> impl Strategy<Value = String> {
        let pieces = prop::sample::select(vec![
            "<",
            ">",
            "&",
            "\"",
            "'",
            "`",
            "*",
            "_",
            "[",
            "]",
            "(",
            ")",
            "|",
            "!",
            "#",
            "\\",
            "\n",
            " ",
            "-",
            ":",
            "<script>",
            "</script>",
            "<!--",
            "-->",
            "<img src=x onerror=alert(1)>",
            "javascript:",
            "JaVa\tScRiPt:",
            "data:text/html,",
            "[a](",
            "](javascript:alert(1))",
            "<a href=\"javascript:x\">",
            "&#106;",
            "\u{0}",
            "\u{2028}",
            "x",
            "onload=",
            "<svg>",
            "<iframe srcdoc=\"",
            "![i](javascript:y)",
            "<https://e.x>",
            "<javascript:alert(1)>",
            "[r]: javascript:z\n[r]",
        ]);
        prop::collection::vec(pieces, 0..24).prop_map(|pieces| pieces.concat())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

        /// Whatever Markdown a study's text becomes, the renderer makes only Markdown's own
        /// elements and only safe links.
        #[test]
        fn any_markdown_renders_to_markdowns_elements_and_safe_links(markdown in hostile_text()) {
            let (names, links) = elements_and_links(&rendered(&markdown));
            for name in names {
                prop_assert!(MARKDOWN_ELEMENTS.contains(&name.as_str()), "<{}> from {:?}", name, markdown);
            }
            for link in links {
                prop_assert!(link_is_safe(&link), "{:?}", link);
            }
        }

        /// Escaped text is a paragraph of exactly that text: no element, no link, no line lost.
        #[test]
        fn escaped_text_is_one_paragraph_of_itself(text in hostile_text()) {
            let html = rendered(&crate::markdown::text(&text));
            let (names, links) = elements_and_links(&html);
            prop_assert!(names.iter().all(|name| name == "p"), "{:?} from {:?}", html, text);
            prop_assert!(links.is_empty());
        }
    }

    #[test]
    fn links_that_could_run_script_or_leave_the_files_are_refused() {
        for address in ["#a", "report.html#x", "results.csv", "https://example.org", "mailto:a@b", "a/b:c"] {
            assert!(link_is_safe(address), "{address}");
        }
        for address in [
            "javascript:x",
            "JAVASCRIPT:x",
            "java\tscript:x",
            " javascript:x",
            "data:text/html,x",
            "vbscript:x",
            "file:///etc/passwd",
            "//evil.example",
            "\\\\evil",
        ] {
            assert!(!link_is_safe(address), "{address}");
        }
    }
}
