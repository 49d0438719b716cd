//! Pictures and pages checked for their structure (not their pixels): an axis, legend, scale
//! bar or wiring node cannot silently disappear.

mod common;

use common::{path_str, scratch, subsume, text};

fn count(haystack: &str, needle: &str) -> usize {
    haystack.matches(needle).count()
}

#[test]
fn wiring_pictures_draw_every_behavior_suppressor_and_rule_without_graphviz() {
    let output = subsume(&["compile", "obelix3", "--emit", "svg"]);
    assert!(output.status.success(), "{}", text(&output));
    let svg = String::from_utf8(output.stdout).unwrap();
    assert_eq!(count(&svg, r#"class="behavior""#), 3, "{svg}");
    for name in ["finder", "pusher", "unwedger", "motor"] {
        assert!(svg.contains(&format!(">{name}</text>")), "{name} missing");
    }
    assert_eq!(count(&svg, ">S</text>"), 2, "two suppressors for three behaviors");

    let output = subsume(&["compile", "obelix6", "--emit", "svg"]);
    let svg = String::from_utf8(output.stdout).unwrap();
    assert_eq!(count(&svg, r#"class="behavior""#), 6);
    let plan = String::from_utf8(subsume(&["compile", "obelix6", "--emit", "json"]).stdout).unwrap();
    let rules = count(&plan, "\"guard\"");
    assert!(rules > 5);
    assert_eq!(count(&svg, r#"class="rule""#), rules, "one arrow per rule");
    assert!(svg.contains("from any"));
}

#[test]
fn a_trajectory_has_a_legend_scale_bar_and_start_and_end_markers_and_refuses_another_world() {
    let directory = scratch("trajectory", true);
    let trace = directory.join("t.json");
    let output = subsume(&["run", "obelix6", "--world", "original", "--trials", "2", "--trace", path_str(&trace)]);
    assert!(output.status.success(), "{}", text(&output));
    let picture = directory.join("t.svg");
    let output = subsume(&["render", "original", "--trace", path_str(&trace), "-o", path_str(&picture)]);
    assert!(output.status.success(), "{}", text(&output));
    let svg = std::fs::read_to_string(&picture).unwrap();
    for label in ["start (heading)", "end", "box at start", "box at end", "area covered", "obstacle", "path: "] {
        assert!(svg.contains(&format!(">{label}")), "legend entry `{label}` missing");
    }
    assert!(svg.contains("in (arena 144 x 120 in)"), "scale bar missing");
    assert!(svg.contains("obelix6 on original: trial 2 of 2, seed 1"));
    let by_time = directory.join("time.svg");
    let output =
        subsume(&["render", "original", "--trace", path_str(&trace), "--colour-by", "time", "-o", path_str(&by_time)]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(std::fs::read_to_string(&by_time).unwrap().contains(">moves 1-"));
    // A world without a trace says when the heading is drawn per trial instead of drawing one.
    let output = subsume(&["render", "original", "-o", path_str(&directory.join("w.svg"))]);
    assert!(output.status.success());
    assert!(std::fs::read_to_string(directory.join("w.svg")).unwrap().contains("heading drawn per trial"));

    let output =
        subsume(&["render", "cluttered", "--trace", path_str(&trace), "-o", path_str(&directory.join("x.svg"))]);
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output).contains("was recorded in world `original`"), "{}", text(&output));
    assert!(!directory.join("x.svg").exists());
}

#[test]
fn a_replay_page_is_self_contained() {
    let directory = scratch("replay-page", true);
    let page = directory.join("r.html");
    let trace = directory.join("t.json");
    let output = subsume(&[
        "run",
        "obelix3",
        "--world",
        "original",
        "--trials",
        "2",
        "--replay",
        path_str(&page),
        "--trace",
        path_str(&trace),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("class=\"replay\"") && html.contains("application/json"));
    // Nothing is fetched: no external script, style, image or link.
    for fetch in ["src=\"http", "href=\"http", "url(http", "@import", "<link"] {
        assert!(!html.contains(fetch), "the page fetches `{fetch}`");
    }
    let two = directory.join("two.html");
    let output = subsume(&["replay", path_str(&trace), path_str(&trace), "-o", path_str(&two)]);
    assert!(output.status.success(), "{}", text(&output));
    let refused = subsume(&["replay", path_str(&trace), "-o", path_str(&two)]);
    assert_eq!(refused.status.code(), Some(1), "an existing page is not overwritten without --force");
}

/// The wiring pictures of the shipped architectures, golden: a lost node, arrow or label
/// shows in review as a changed snapshot.
#[test]
fn wiring_pictures_of_the_shipped_architectures_are_golden() {
    for architecture in ["obelix3", "obelix6"] {
        let output = subsume(&["compile", architecture, "--emit", "svg"]);
        assert!(output.status.success(), "{}", text(&output));
        insta::assert_snapshot!(format!("wiring_{architecture}"), String::from_utf8(output.stdout).unwrap());
    }
}
