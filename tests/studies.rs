//! Studies end to end: reproduce, thread counts, shards and merge, resume, bad study files, ab.

mod common;

use common::*;
use std::path::Path;
use std::process::Command;

fn results(directory: &Path) -> String {
    std::fs::read_to_string(directory.join("results.json")).expect("results.json written")
}

#[test]
fn reproduce_writes_the_report_and_the_same_numbers_whatever_the_thread_count() {
    let (one, two) = (scratch("jobs1", false), scratch("jobs2", false));
    let output = subsume(&["reproduce", "--seeds", "2", "--jobs", "1", "--quiet", "--out", path_str(&one)]);
    assert!(output.status.success(), "{}", text(&output));
    // The first screen is the headline and where the report is; the report is in its files.
    let shown = String::from_utf8_lossy(&output.stdout).to_string();
    assert!(shown.lines().count() < 10, "{shown}");
    for line in ["mc91: ", "m97: ", "published comparisons hold", "under every reading", "report.html"] {
        assert!(shown.contains(line), "the headline lacks `{line}`: {shown}");
    }
    let report = std::fs::read_to_string(one.join("report.md")).unwrap();
    let opening = &report[..report.find("How to read").unwrap()];
    assert!(opening.starts_with("# subsume reproduction report\n\n- "), "{opening}");
    assert!(
        opening.contains("- mc91: ") && opening.contains("- m97: ") && opening.contains("under every reading"),
        "{opening}"
    );
    for table in
        ["[MC91] Table 2", "[M97] Table 1", "[M97] Table 3", "[M97] Table 4", "[M97] Table 5", "Published comparisons"]
    {
        assert!(report.contains(table), "the report lacks {table}");
    }
    for file in [
        "report.md",
        "results.json",
        "results.csv",
        "report.html",
        "pictures/mc91-curve-finder.svg",
        "pictures/m97-bars-3-against-6-behaviors-per-map-distance-travelled-ft.svg",
        "pictures/m97-trajectory-sparse-6.svg",
    ] {
        assert!(one.join(file).is_file(), "{file} missing");
    }
    let output = subsume(&["reproduce", "--seeds", "2", "--jobs", "2", "--quiet", "--out", path_str(&two)]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(results(&one) == results(&two), "the thread count changed a number");
    let refused = subsume(&["reproduce", "--seeds", "2", "--quiet", "--out", path_str(&one)]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused).contains("--force"), "{}", text(&refused));
}

#[test]
fn shards_merge_into_the_unsharded_report_and_a_resumed_run_completes() {
    let study = "tests/studies/small.toml";
    let (whole, first, second, merged, resumed) = (
        scratch("whole", false),
        scratch("shard1", false),
        scratch("shard2", false),
        scratch("merged", false),
        scratch("resumed", false),
    );
    let output = subsume(&["study", study, "--seeds", "5", "--quiet", "--out", path_str(&whole)]);
    assert!(output.status.success(), "{}", text(&output));
    for (shard, directory) in [("1/2", &first), ("2/2", &second)] {
        let output =
            subsume(&["study", study, "--seeds", "5", "--quiet", "--shard", shard, "--out", path_str(directory)]);
        assert!(output.status.success(), "{}", text(&output));
        assert!(!directory.join("results.json").exists(), "a shard writes only its partial runs");
    }
    let output = subsume(&[
        "merge",
        path_str(&first.join("runs.jsonl")),
        path_str(&second.join("runs.jsonl")),
        "--study",
        study,
        "--out",
        path_str(&merged),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(results(&whole) == results(&merged), "sharded and unsharded runs differ");
    let output = subsume(&[
        "merge",
        path_str(&first.join("runs.jsonl")),
        "--study",
        study,
        "--out",
        path_str(&scratch("half", false)),
    ]);
    assert_eq!(output.status.code(), Some(1), "a missing shard must be refused");
    assert!(text(&output).contains("missing"), "{}", text(&output));
    // An interrupted run leaves a journal; here shard 1's stands in for it.
    std::fs::create_dir_all(&resumed).unwrap();
    std::fs::copy(first.join("runs.jsonl"), resumed.join("runs.jsonl")).unwrap();
    let output = subsume(&["study", study, "--seeds", "5", "--quiet", "--resume", "--out", path_str(&resumed)]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("resuming"), "{}", text(&output));
    assert!(results(&whole) == results(&resumed), "a resumed run differs");
}

#[test]
fn a_bad_study_is_rejected_before_any_run_with_file_and_line() {
    let directory = scratch("bad", false);
    std::fs::create_dir_all(&directory).unwrap();
    let good = small_study();
    for (broken, expected) in [
        (good.replace("obelix3.arch", "obelix9.arch"), "obelix9.arch"),
        (
            good.replace(
                "measure = \"measures.distance_ft\"\npublished",
                "measure = \"measures.distanse_ft\"\npublished",
            ),
            "did you mean `measures.distance_ft`",
        ),
        (good.replace("learner.beta=0.3", "learner.beta=7"), "E0501"),
        (good.replace("load_tables_from = \"six\"", "load_tables_from = \"three\""), "hold behaviors [finder"),
        (good.replace("trials = 1", "trails = 1"), "trails"),
    ] {
        let file = directory.join("broken.toml");
        std::fs::write(&file, broken).unwrap();
        let out = directory.join("out");
        let output = subsume(&["study", path_str(&file), "--seeds", "2", "--quiet", "--out", path_str(&out)]);
        assert_eq!(output.status.code(), Some(1));
        let shown = text(&output);
        assert!(
            shown.contains("broken.toml:") && shown.contains(expected),
            "expected `{expected}` with a line:\n{shown}"
        );
        assert!(!out.join("runs.jsonl").exists(), "nothing may run for a bad study");
    }
}

#[test]
fn ab_prints_direction_aware_verdicts_and_writes_per_seed_json_with_provenance() {
    let directory = scratch("ab", false);
    std::fs::create_dir_all(&directory).unwrap();
    let (json, csv, html) = (directory.join("ab.json"), directory.join("ab.csv"), directory.join("ab.html"));
    let ab = |seeds: &str, extra: &[&str]| {
        let mut arguments = vec![
            "ab",
            "architectures/obelix6.arch",
            "architectures/obelix3.arch",
            "--world",
            "worlds/sparse.toml",
            "--seeds",
            seeds,
            "--trials",
            "2",
            "--steps",
            "300",
            "--quiet",
            "--force",
        ];
        arguments.extend_from_slice(extra);
        subsume(&arguments)
    };
    let output = ab("12", &["--json", path_str(&json), "--csv", path_str(&csv), "--html", path_str(&html)]);
    assert!(output.status.success(), "{}", text(&output));
    let shown = text(&output);
    // Stall moves are fewer-is-better: marked v, and judged better or worse, never "ahead".
    let stall = shown.lines().find(|line| line.contains("random moves at a stall limit")).expect("a stall-moves row");
    assert!(stall.trim_start().starts_with('v'), "{stall}");
    assert!(!shown.contains("ahead"), "{shown}");
    assert!(shown.contains("protocol custom, 2 trials x 300 moves"), "{shown}");
    let document: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(document["format"], "subsume-ab");
    assert_eq!(document["version"], 2);
    assert!(document["tool_version"].is_string());
    assert_eq!(document["seeds"].as_array().map(Vec::len), Some(12));
    assert!(document["arms"][0]["architecture_fingerprint"].is_string());
    assert!(document["worlds"][0]["fingerprint"].is_string());
    assert_eq!(document["worlds"][0]["trials"], 2);
    let comparisons = document["comparisons"].as_array().unwrap();
    let distance = comparisons.iter().find(|row| row["measure"] == "measures.distance_ft").unwrap();
    assert_eq!(distance["direction"], "higher_is_better");
    assert_eq!(distance["a_values"].as_array().map(Vec::len), Some(12));
    assert_eq!(distance["difference"]["ci95"].as_array().map(Vec::len), Some(2));
    assert!(distance["p_improvement_paired"].is_number() && distance["p_improvement_unpaired"].is_number());
    // No printed interval leaves its measure's range.
    for row in comparisons {
        let bounded = row["measure"].as_str().is_some_and(|measure| {
            measure.ends_with("_pct")
                || measure.contains("rating")
                || measure.contains("steps")
                || measure.contains("touches")
        });
        for arm in ["a_estimate", "b_estimate"] {
            let low = row[arm]["ci95"][0].as_f64();
            if bounded {
                assert!(low.is_none_or(|low| low >= 0.0), "{} {arm} interval below 0: {low:?}", row["measure"]);
            }
        }
    }
    let lines = std::fs::read_to_string(&csv).unwrap();
    assert!(lines.starts_with("world,a,b,measure,seed,a_value,b_value\n"));
    assert!(lines.lines().count() > 12 * 10);
    // The page: every comparison links to its paired runs, and both arms replay side by side.
    let page = std::fs::read_to_string(&html).unwrap();
    let rows = comparisons.len();
    assert_eq!(page.matches("seeds</a></td>").count(), rows, "a runs link per comparison row");
    assert_eq!(page.matches("<details id=\"ab-1-comparison-").count(), rows);
    assert_eq!(page.matches("class=\"replay\"").count(), 1);
    assert!(page.contains("\"title\":\"A: architectures/obelix6.arch, seed 1\""), "arm A in the replay");
    assert!(page.contains("\"title\":\"B: architectures/obelix3.arch, seed 1\""), "arm B in the replay");
    // Curves only of behaviors both arms have, and a refusal before running when there are none.
    let plot = directory.join("ab.svg");
    let refused = ab("2", &["--plot", path_str(&plot)]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused).contains("share no behavior"), "{}", text(&refused));
    let shared = subsume(&[
        "ab",
        "obelix3",
        "obelix3_weighted",
        "--world",
        "original",
        "--seeds",
        "3",
        "--quiet",
        "--plot",
        path_str(&plot),
    ]);
    assert!(shared.status.success(), "{}", text(&shared));
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("obelix3 vs obelix3_weighted on original") || svg.contains("A vs B on original"), "{svg}");
    assert!(svg.contains(r#"stroke-dasharray="7 4""#), "B is dashed");
    // Two seeds: numbers, but no verdict.
    let output = ab("2", &[]);
    assert!(output.status.success(), "{}", text(&output));
    let shown = text(&output);
    assert!(shown.contains("too few seeds") && !shown.contains("A better") && !shown.contains("A worse"), "{shown}");
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_the_finished_runs_and_says_how_to_resume() {
    let out = scratch("interrupted", false);
    let child = Command::new(env!("CARGO_BIN_EXE_subsume"))
        .args([
            "study",
            "tests/studies/small.toml",
            "--seeds",
            "2000",
            "--jobs",
            "1",
            "--quiet",
            "--out",
            path_str(&out),
        ])
        .current_dir(workspace())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until some seeds are journaled, then interrupt as a terminal's Ctrl-C would.
    let journal = out.join("runs.jsonl");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |text| text.lines().count()) < 3 {
        assert!(started.elapsed().as_secs() < 60, "no seed finished in a minute");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130), "{}", text(&output));
    assert!(text(&output).contains("--resume"), "{}", text(&output));
    let kept = std::fs::read_to_string(&journal).unwrap().lines().count();
    assert!((3..2000).contains(&kept), "{kept} runs kept");
}

#[test]
fn ab_with_three_architectures_and_two_worlds_compares_every_pair_on_every_world() {
    let directory = scratch("ab-matrix", false);
    std::fs::create_dir_all(&directory).unwrap();
    let json = directory.join("matrix.json");
    let output = subsume(&[
        "ab",
        "architectures/obelix6.arch",
        "architectures/obelix3.arch",
        "architectures/random.arch",
        "--world",
        "worlds/original.toml",
        "--world",
        "worlds/sparse.toml",
        "--seeds",
        "2",
        "--steps",
        "50",
        "--quiet",
        "--json",
        path_str(&json),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let document: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let comparisons = document["comparisons"].as_array().unwrap();
    for world in ["worlds/original.toml", "worlds/sparse.toml"] {
        for (a, b) in [("A", "B"), ("A", "C"), ("B", "C")] {
            assert!(
                comparisons.iter().any(|row| row["world"] == world
                    && row["a"] == a
                    && row["b"] == b
                    && row["measure"] == "measures.distance_ft"),
                "{world}: {a} against {b} is missing"
            );
        }
    }
    // The original map takes [M97]'s original protocol by default, the others the large one.
    assert_eq!(document["worlds"][0]["protocol"], "custom");
    assert_eq!(document["worlds"][0]["trials"], 20);
    assert_eq!(document["worlds"][1]["trials"], 10);
    let refused = subsume(&[
        "ab",
        "architectures/obelix6.arch",
        "architectures/obelix3.arch",
        "architectures/random.arch",
        "--world",
        "worlds/sparse.toml",
        "--set-a",
        "learner.beta=0.2",
        "--quiet",
    ]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused).contains("exactly two architectures"), "{}", text(&refused));
}

#[test]
fn a_large_study_s_page_lists_the_first_thousand_seeds_and_its_data_files_every_seed() {
    let out = scratch("many-seeds", false);
    let output =
        subsume(&["study", "tests/studies/many_seeds.toml", "--seeds", "1003", "--quiet", "--out", path_str(&out)]);
    assert!(output.status.success(), "{}", text(&output));
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(page.matches("<tr><td class=\"number\">").count(), 1000, "one row a listed seed");
    assert!(
        page.contains("<tr><td class=\"number\">1000</td>") && !page.contains("<tr><td class=\"number\">1001</td>")
    );
    assert!(page.contains("The first 1000 of 1003 paired seeds; every seed is in <code>comparisons.csv</code>"));
    let table = std::fs::read_to_string(out.join("comparisons.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + 1003, "a header and a line a seed");
    let document: serde_json::Value = serde_json::from_str(&results(&out)).unwrap();
    let seeds = &document["studies"]["many_seeds"]["comparisons"][0]["seeds"];
    assert_eq!(seeds.as_array().map(Vec::len), Some(1003));
}

/// Seeds on which a behavior never took control have no per-behavior measure: the report says
/// how many, and past a tenth of the seeds no verdict is given (the seeds left are a selected
/// sample).
#[test]
fn seeds_without_a_value_are_counted_and_too_many_refuse_a_verdict() {
    let directory = scratch("missing-values", true);
    let study = small_study()
        + "\n[[comparisons]]\nclaim = \"align earns more than the pusher\"\nmeasure = \"behaviors.align.average_reward\"\n\
           b_measure = \"behaviors.pusher.average_reward\"\na = \"six\"\nb = \"three\"\nexpect = \"a_better\"\n";
    let path = directory.join("missing.toml");
    std::fs::write(&path, study).unwrap();
    let out = directory.join("out");
    let output = subsume(&["study", path_str(&path), "--seeds", "12", "--quiet", "--out", path_str(&out)]);
    assert!(output.status.success(), "{}", text(&output));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let comparison = results["studies"]["small"]["comparisons"]
        .as_array()
        .unwrap()
        .iter()
        .find(|comparison| comparison["claim"] == "align earns more than the pusher")
        .unwrap()
        .clone();
    let missing = comparison["missing"][0].as_u64().unwrap();
    let paired = comparison["seeds"].as_array().unwrap().len() as u64;
    assert_eq!(missing + paired, 12, "every seed is paired or counted as missing: {comparison}");
    assert!(missing > 1, "the test needs a behavior that misses control on some seeds: {comparison}");
    assert_eq!(comparison["verdict"], "too_many_missing", "{comparison}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains(&format!("no verdict: {missing} seeds have no value in A and 0 in B")), "{report}");
}
