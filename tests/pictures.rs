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

/// Every rule of a state machine is drawn, a rule that stays in its state as a loop; rules are
/// numbered as the plan and dot number them (file order, from 0); and no two rule labels
/// overlap, on every shipped state machine and the `new --fsm` template.
#[test]
fn fsm_pictures_draw_every_rule_numbered_as_the_plan_with_labels_apart() {
    let directory = scratch("fsm-pictures", true);
    let template = directory.join("mine.arch");
    let output = subsume(&["new", "mine", "--fsm", "-o", path_str(&template)]);
    assert!(output.status.success(), "{}", text(&output));
    for architecture in ["obelix6", path_str(&template)] {
        let output = subsume(&["compile", architecture, "--emit", "svg"]);
        assert!(output.status.success(), "{}", text(&output));
        let svg = String::from_utf8(output.stdout).unwrap();
        let dot = String::from_utf8(subsume(&["compile", architecture, "--emit", "dot"]).stdout).unwrap();
        // dot's edges: `nA -> nB [label="N: ..."]`, the plan's numbering.
        let mut numbers: Vec<usize> = dot
            .lines()
            .filter(|line| line.contains(" -> "))
            .map(|line| line.split("label=\"").nth(1).unwrap().split(':').next().unwrap().parse().unwrap())
            .collect();
        numbers.sort_unstable();
        let mut drawn: Vec<usize> = svg
            .split(r#"<path class="rule" data-rule=""#)
            .skip(1)
            .map(|rest| rest.split('"').next().unwrap().parse().unwrap())
            .collect();
        drawn.sort_unstable();
        assert_eq!(drawn, numbers, "{architecture}: one arrow per rule, numbered as the plan");
        let loops = dot.lines().filter(|line| {
            let mut ends = line.trim().split(" -> ");
            matches!((ends.next(), ends.next().and_then(|rest| rest.split(' ').next())), (Some(a), Some(b)) if a == b)
        });
        assert!(loops.count() > 0, "{architecture}: the test needs a rule that stays in its state");
        let boxes: Vec<[f64; 4]> = svg
            .split("data-box=\"")
            .skip(1)
            .map(|rest| {
                let numbers: Vec<f64> =
                    rest.split('"').next().unwrap().split(' ').map(|number| number.parse().unwrap()).collect();
                [numbers[0], numbers[1], numbers[2], numbers[3]]
            })
            .collect();
        assert_eq!(boxes.len(), numbers.len(), "{architecture}: one label per rule");
        for (index, a) in boxes.iter().enumerate() {
            for b in &boxes[..index] {
                let meet = a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
                assert!(!meet, "{architecture}: labels {a:?} and {b:?} overlap");
            }
        }
    }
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
        subsume(&["render", "original", "--trace", path_str(&trace), "--color-by", "time", "-o", path_str(&by_time)]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(std::fs::read_to_string(&by_time).unwrap().contains(">moves 1-"));
    // The British spelling, as it was first written, still works.
    let british = directory.join("time-british.svg");
    let output =
        subsume(&["render", "original", "--trace", path_str(&trace), "--colour-by", "time", "-o", path_str(&british)]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(std::fs::read(&british).unwrap(), std::fs::read(&by_time).unwrap());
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

/// A trace of a world whose layout is drawn per run is drawn on its own run's layout, not on
/// seed 1's; another seed's layout is refused with the reason, as is a world whose obstacles
/// are not the ones the trace records.
#[test]
fn a_trace_is_drawn_on_the_layout_it_was_recorded_in() {
    let directory = scratch("trace-layout", true);
    let trace = directory.join("t.json");
    let run = ["run", "obelix3", "--world", "cluttered-generated", "--trials", "1", "--steps", "50", "--seed", "5"];
    let output = subsume(&[&run[..], &["--trace", path_str(&trace)]].concat());
    assert!(output.status.success(), "{}", text(&output));
    let (own, named) = (directory.join("own.svg"), directory.join("named.svg"));
    let output = subsume(&["render", "cluttered-generated", "--trace", path_str(&trace), "-o", path_str(&own)]);
    assert!(output.status.success(), "{}", text(&output));
    let output =
        subsume(&["render", "cluttered-generated", "--trace", path_str(&trace), "--seed", "5", "-o", path_str(&named)]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(std::fs::read(&own).unwrap(), std::fs::read(&named).unwrap(), "drawn on seed 5's layout");
    let output = subsume(&[
        "render",
        "cluttered-generated",
        "--trace",
        path_str(&trace),
        "--seed",
        "1",
        "-o",
        path_str(&directory.join("other.svg")),
    ]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("recorded with seed 5"), "{}", text(&output));
    // The same name and arena with other obstacles: the file changed since the run.
    let mut recorded: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&trace).unwrap()).unwrap();
    recorded["obstacles"][0][0] = serde_json::json!(1.5);
    std::fs::write(&trace, recorded.to_string()).unwrap();
    let output = subsume(&[
        "render",
        "cluttered-generated",
        "--trace",
        path_str(&trace),
        "-o",
        path_str(&directory.join("changed.svg")),
    ]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("obstacles that are not those of"), "{}", text(&output));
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
