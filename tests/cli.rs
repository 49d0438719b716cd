//! The `subsume` binary as a user drives it: exit codes, outputs, and refusals.

mod common;

use common::*;

#[test]
fn check_accepts_the_shipped_architectures_and_rejects_broken_ones() {
    let shipped: Vec<String> = std::fs::read_dir(workspace().join("architectures"))
        .unwrap()
        .map(|entry| format!("architectures/{}", entry.unwrap().file_name().to_string_lossy()))
        .collect();
    let arguments: Vec<&str> = std::iter::once("check").chain(shipped.iter().map(String::as_str)).collect();
    let output = subsume(&arguments);
    assert!(output.status.success(), "{}", text(&output));
    let output = subsume(&["check", "tests/diagnostics/E0101-unknown-name.arch"]);
    assert_eq!(output.status.code(), Some(1));
    let shown = text(&output);
    assert!(shown.contains("tests/diagnostics/E0101-unknown-name.arch:7:31"), "{shown}");
    assert!(shown.contains("E0101") && shown.contains("^^^^") && shown.contains("did you mean"), "{shown}");
    let output = subsume(&["check", "does/not/exist.arch"]);
    assert_eq!(output.status.code(), Some(1));
}

#[test]
fn compile_emits_dot_and_json() {
    let output = subsume(&["compile", "architectures/obelix6.arch", "--emit", "dot"]);
    assert!(output.status.success());
    let dot = String::from_utf8_lossy(&output.stdout).to_string();
    assert_eq!(dot.matches("shape=box").count(), 6, "{dot}");
    assert_eq!(dot.matches(" -> ").count(), 13, "{dot}");
    let output = subsume(&["compile", "architectures/obelix3.arch", "--emit", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("valid JSON");
    assert_eq!(json["behaviors"].as_array().unwrap().len(), 3);
    let output = subsume(&["compile", "architectures/obelix3.arch", "--emit", "dot"]);
    let dot = String::from_utf8_lossy(&output.stdout).to_string();
    assert_eq!(dot.matches("label=\"S\"").count(), 2, "two suppressors:\n{dot}");
}

#[test]
fn every_architecture_runs_on_every_world_deterministically() {
    let directory = scratch("runs", true);
    for architecture in [
        "obelix3",
        "obelix6",
        "monolithic",
        "obelix3_weighted",
        "obelix3_clustering",
        "monolithic_weighted",
        "monolithic_clustering",
        "handcoded",
        "random",
    ] {
        for world in ["original", "cluttered", "sparse"] {
            let arch = format!("architectures/{architecture}.arch");
            let world_path = format!("worlds/{world}.toml");
            let json = |seed: &str, name: &str| {
                let path = directory.join(format!("{architecture}-{world}-{name}.json"));
                let output = subsume(&[
                    "run",
                    &arch,
                    "--world",
                    &world_path,
                    "--trials",
                    "2",
                    "--steps",
                    "60",
                    "--seed",
                    seed,
                    "--json",
                    path_str(&path),
                ]);
                assert!(output.status.success(), "{architecture} on {world}: {}", text(&output));
                std::fs::read_to_string(path).unwrap()
            };
            let (first, again, other) = (json("4", "a"), json("4", "b"), json("5", "c"));
            assert_eq!(first, again, "{architecture} on {world}: the same seed must give the same bytes");
            if architecture != "handcoded" || world != "original" {
                assert_ne!(first, other, "{architecture} on {world}: another seed should differ");
            }
            let report: serde_json::Value = serde_json::from_str(&first).unwrap();
            for field in [
                "distance_ft",
                "average_move_in",
                "area_sqft",
                "entries_per_move",
                "box_touches",
                "box_distance_ft",
                "box_pushing_steps",
            ] {
                assert!(report["measures"][field].is_number(), "measures.{field} missing");
            }
        }
    }
}

#[test]
fn a_user_written_architecture_runs() {
    let directory = scratch("custom", true);
    let arch = directory.join("spinner.arch");
    std::fs::write(
        &arch,
        "architecture spinner {\n robot obelix\n let clear = not any(sonar.all.near)\n\
         behavior cruise { applicable clear; history 2; stall_limit 3; reward { +1 if forward and clear, -1 otherwise } }\n\
         behavior dodge { policy { right45 if any(sonar.left.near), left45 otherwise }; reward { +1 if not stuck, 0 otherwise } }\n\
         fsm { start cruise; from cruise { not clear -> dodge, expired -> cruise }; from dodge { clear -> cruise, expired -> dodge } }\n}\n",
    )
    .unwrap();
    let output = subsume(&[
        "run",
        path_str(&arch),
        "--world",
        "worlds/sparse.toml",
        "--trials",
        "2",
        "--steps",
        "200",
        "--set",
        "learner.beta=0.3",
        "--set",
        "behavior.cruise.history=4",
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("CRUISE"));
    let output = subsume(&["run", path_str(&arch), "--world", "worlds/sparse.toml", "--set", "learner.beta=3"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output).contains("E0501"), "{}", text(&output));
    let output =
        subsume(&["run", path_str(&arch), "--world", "worlds/sparse.toml", "--set", "behavior.crusie.history=4"]);
    assert!(text(&output).contains("did you mean `cruise`"), "{}", text(&output));
}

#[test]
fn tables_round_trip_and_refuse_the_wrong_architecture() {
    let directory = scratch("tables", true);
    let tables = directory.join("obelix3.tables.json");
    let run = |extra: &[&str]| {
        let mut arguments = vec![
            "run",
            "architectures/obelix3.arch",
            "--world",
            "worlds/original.toml",
            "--trials",
            "2",
            "--steps",
            "100",
        ];
        arguments.extend_from_slice(extra);
        subsume(&arguments)
    };
    assert!(run(&["--save-tables", path_str(&tables)]).status.success());
    let refused = run(&["--save-tables", path_str(&tables)]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused).contains("--force"), "{}", text(&refused));
    assert!(run(&["--save-tables", path_str(&tables), "--force"]).status.success());
    let loaded = run(&["--load-tables", path_str(&tables), "--set", "learner.beta=0.2"]);
    assert!(loaded.status.success(), "{}", text(&loaded));
    assert!(text(&loaded).contains("reloaded before every trial"));
    let wrong = subsume(&[
        "run",
        "architectures/obelix6.arch",
        "--world",
        "worlds/original.toml",
        "--load-tables",
        path_str(&tables),
    ]);
    assert_eq!(wrong.status.code(), Some(1));
    assert!(text(&wrong).contains("learns [wander"), "{}", text(&wrong));
    let full = std::fs::read_to_string(&tables).unwrap();
    let truncated = directory.join("truncated.json");
    std::fs::write(&truncated, &full[..full.len() / 2]).unwrap();
    let output = run(&["--load-tables", path_str(&truncated)]);
    assert!(text(&output).contains("corrupt or truncated"), "{}", text(&output));
    let newer = directory.join("newer.json");
    assert!(full.contains("\"version\": 2"), "{full}");
    std::fs::write(&newer, full.replacen("\"version\": 2", "\"version\": 99", 1)).unwrap();
    let output = run(&["--load-tables", path_str(&newer)]);
    assert!(text(&output).contains("newer than this subsume reads"), "{}", text(&output));
    // One changed digit in a learned value is refused by the checksum, not loaded.
    let at = full.find("\"rows\"").unwrap();
    let digit = at + full[at..].find(|c: char| c.is_ascii_digit() && c != '0').unwrap();
    let mut flipped = full.clone().into_bytes();
    flipped[digit] = if flipped[digit] == b'9' { b'8' } else { flipped[digit] + 1 };
    let flipped_path = directory.join("flipped.json");
    std::fs::write(&flipped_path, flipped).unwrap();
    let output = run(&["--load-tables", path_str(&flipped_path)]);
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output).contains("checksum does not match"), "{}", text(&output));
}

#[test]
fn render_draws_worlds_and_traces_and_rejects_broken_worlds() {
    let directory = scratch("render", true);
    for world in ["original", "cluttered", "sparse"] {
        let picture = directory.join(format!("{world}.svg"));
        let output = subsume(&["render", &format!("worlds/{world}.toml"), "-o", path_str(&picture)]);
        assert!(output.status.success(), "{}", text(&output));
        assert!(std::fs::read_to_string(&picture).unwrap().starts_with("<svg"));
    }
    let trace = directory.join("trace.json");
    let output = subsume(&[
        "run",
        "architectures/obelix6.arch",
        "--world",
        "worlds/original.toml",
        "--trials",
        "2",
        "--steps",
        "50",
        "--trace",
        path_str(&trace),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let png = directory.join("trace.png");
    let output = subsume(&["render", "worlds/original.toml", "--trace", path_str(&trace), "-o", path_str(&png)]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let good = std::fs::read_to_string(workspace().join("worlds/original.toml")).unwrap();
    for (broken, field) in [
        (good.replace("box_size", "box_sise"), "box_sise"),
        (good.replace("width = 144.0", "width = -1.0"), "arena.width"),
        (good.replace("position = [24.0, 24.0]", "position = [120.0, 36.0]"), "start.position"),
    ] {
        let path = directory.join("broken.toml");
        std::fs::write(&path, broken).unwrap();
        let output = subsume(&["render", path_str(&path), "-o", path_str(&directory.join("broken.svg"))]);
        assert_eq!(output.status.code(), Some(1));
        let shown = text(&output);
        assert!(shown.contains("broken.toml") && shown.contains(field), "{shown}");
    }
}

#[test]
fn dense_and_sparse_tables_give_the_same_run() {
    let directory = scratch("storage", true);
    let run = |storage: &str| {
        let path = directory.join(format!("{storage}.json"));
        let setting = format!("learner.table={storage}");
        let output = subsume(&[
            "run",
            "architectures/obelix6.arch",
            "--world",
            "worlds/original.toml",
            "--seed",
            "3",
            "--set",
            &setting,
            "--json",
            path_str(&path),
        ]);
        assert!(output.status.success(), "{}", text(&output));
        // Everything but the override that made the difference.
        let mut report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert_eq!(report["overrides"], serde_json::json!([setting]));
        report.as_object_mut().unwrap().remove("overrides");
        report
    };
    assert!(run("dense") == run("sparse"), "dense and sparse tables must learn the same values");
}

#[test]
fn the_measures_page_is_what_subsume_measures_prints() {
    let output = subsume(&["measures", "--markdown"]);
    assert!(output.status.success(), "{}", text(&output));
    let printed = String::from_utf8(output.stdout).unwrap();
    let page = std::fs::read_to_string(workspace().join("docs/measures.md")).unwrap();
    assert!(page.ends_with(&printed), "docs/measures.md is stale: run `subsume measures --markdown` into it");
    assert!(printed.contains("`measures.stall_moves` | moves | lower is better"));
}

/// The conventions of a command-line tool: folders checked recursively, diagnostics as JSON,
/// `explain`, `list`, `new`, completions, a man page and `--color`.
#[test]
fn command_line_conventions() {
    let directory = scratch("conventions", true);
    std::fs::create_dir_all(directory.join("nested")).unwrap();
    let broken = "architecture a {\n robot obelix\n behavior b {\n applicable bump && stuck\n reward { 1 otherwise }\n }\n subsumption { b }\n}\n";
    std::fs::write(directory.join("nested/broken.arch"), broken).unwrap();
    std::fs::copy(workspace().join("architectures/obelix3.arch"), directory.join("good.arch")).unwrap();
    std::fs::write(directory.join("notes.txt"), "not an architecture").unwrap();
    let output = subsume(&["check", path_str(&directory), "--message-format", "json"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output).contains("checked 2 files: 1 error"), "{}", text(&output));
    let stdout = String::from_utf8(output.stdout.clone()).unwrap();
    let objects: Vec<serde_json::Value> = stdout.lines().map(|line| serde_json::from_str(line).unwrap()).collect();
    assert_eq!(objects.len(), 1, "{stdout}");
    assert_eq!(objects[0]["code"], "E0001");
    assert_eq!(objects[0]["start"], serde_json::json!({"line": 4, "column": 18}));
    assert!(objects[0]["hints"][0].as_str().unwrap().contains("write `and`"));

    let explained = subsume(&["explain", "e0308"]);
    assert!(explained.status.success(), "{}", text(&explained));
    let shown = String::from_utf8(explained.stdout).unwrap();
    assert!(shown.starts_with("E0308 (error): ") && shown.contains("E0308-no-expired-rule.arch"), "{shown}");
    let unknown = subsume(&["explain", "E0390"]);
    assert_eq!(unknown.status.code(), Some(1));
    assert!(text(&unknown).contains("did you mean"), "{}", text(&unknown));

    let listed = String::from_utf8(subsume(&["list"]).stdout).unwrap();
    for name in ["obelix3", "obelix6", "original", "cluttered-generated", "m97", "obelix", "measures.distance_ft"] {
        assert!(listed.contains(name), "{name} missing from `subsume list`");
    }

    for (flag, file) in [("--subsumption", "mine.arch"), ("--fsm", "state.arch")] {
        let path = directory.join(file);
        let stem = file.trim_end_matches(".arch");
        assert!(subsume(&["new", stem, flag, "-o", path_str(&path)]).status.success());
        let checked = subsume(&["check", path_str(&path)]);
        assert!(checked.status.success(), "{}", text(&checked));
        assert!(text(&checked).contains("0 errors, 0 warnings"));
        let formatted = subsume(&["fmt", "--check", path_str(&path)]);
        assert!(formatted.status.success(), "the {flag} template is formatted: {}", text(&formatted));
        assert_eq!(
            subsume(&["new", stem, flag, "-o", path_str(&path)]).status.code(),
            Some(1),
            "no overwrite without --force"
        );
    }

    let completions = String::from_utf8(subsume(&["completions", "bash"]).stdout).unwrap();
    assert!(completions.contains("subsume") && completions.contains("--message-format"));
    let man = String::from_utf8(subsume(&["man"]).stdout).unwrap();
    assert!(man.contains(".TH subsume"), "{}", &man[..man.len().min(200)]);

    let coloured = subsume(&["--color", "always", "check", path_str(&directory.join("nested"))]);
    assert!(text(&coloured).contains("\u{1b}["), "--color always colours even into a pipe");
    let plain = subsume(&["check", "--color", "never", path_str(&directory.join("nested"))]);
    assert!(!text(&plain).contains("\u{1b}["));
}

/// The non-Rust snapshot route: a golden plan file, and `check --against` that fails on a
/// difference and shows it.
#[test]
fn check_against_a_golden_plan() {
    let directory = scratch("golden", true);
    let golden = directory.join("obelix3.plan");
    let compiled = subsume(&["compile", "obelix3", "--emit", "plan"]);
    std::fs::write(&golden, &compiled.stdout).unwrap();
    let same = subsume(&["check", "obelix3", "--against", path_str(&golden)]);
    assert!(same.status.success(), "{}", text(&same));
    let changed = String::from_utf8(compiled.stdout).unwrap().replacen("history: 0", "history: 9", 1);
    std::fs::write(&golden, changed).unwrap();
    let differs = subsume(&["check", "obelix3", "--against", path_str(&golden)]);
    assert_eq!(differs.status.code(), Some(1));
    assert!(
        text(&differs).contains("-   history: 9") && text(&differs).contains("+   history: 0"),
        "{}",
        text(&differs)
    );
}

#[test]
fn the_robots_page_is_what_subsume_robot_prints() {
    let output = subsume(&["robot", "obelix", "--markdown"]);
    assert!(output.status.success(), "{}", text(&output));
    let printed = String::from_utf8(output.stdout).unwrap();
    let page = std::fs::read_to_string(workspace().join("docs/robots.md")).unwrap();
    assert!(page.ends_with(&printed), "docs/robots.md is stale: run `subsume robot obelix --markdown` into it");
    for name in ["`forward`", "`left45`", "`sonar.front.BIN`", "`s7.BIN`", "`bump`", "`stuck`"] {
        assert!(printed.contains(name), "{name} missing");
    }
}

/// The annotated example of the language reference compiles without a diagnostic.
#[test]
fn the_language_reference_example_compiles() {
    let page = std::fs::read_to_string(workspace().join("docs/language.md")).unwrap();
    let section = page.split("## A complete example").nth(1).expect("the section exists");
    let block = section.split("```").nth(1).expect("its code block");
    let checked = subsume_dsl::compile_str("example.arch", block).unwrap_or_else(|failed| panic!("{failed}"));
    assert_eq!(checked.plan.architecture, "box_pusher");
    assert!(checked.warnings.is_empty(), "{:?}", checked.warnings);
    assert_eq!(
        subsume_dsl::format::format_text(block.trim_start()).unwrap(),
        block.trim_start(),
        "the example is formatted"
    );
    // "`subsume new NAME` writes this file": the template, named box_pusher, is the example.
    let directory = scratch("reference-example", true);
    let written = directory.join("box_pusher.arch");
    assert!(subsume(&["new", "box_pusher", "-o", path_str(&written)]).status.success());
    let template = std::fs::read_to_string(&written).unwrap();
    let code = |text: &str| -> Vec<String> {
        text.lines().filter(|line| !line.trim_start().starts_with('#')).map(str::to_string).collect()
    };
    assert_eq!(code(&template), code(block.trim_start()), "the reference example is `subsume new`'s template");
}

/// `subsume fmt` rewrites files in place (comments kept), `--check` shows a diff and fails,
/// standard input goes to standard output, and a file with a syntax error is left untouched.
#[test]
fn fmt_formats_in_place_checks_and_reads_standard_input() {
    let directory = scratch("fmt", true);
    let messy = "# keep me\narchitecture messy { robot obelix; behavior w { applicable always  # always on\n\
        reward { +1 if forward; 0 otherwise } } subsumption { w } }\n";
    let path = directory.join("messy.arch");
    std::fs::write(&path, messy).unwrap();
    let broken_path = directory.join("nested/broken.arch");
    std::fs::create_dir_all(broken_path.parent().unwrap()).unwrap();
    std::fs::write(&broken_path, "architecture broken { robot obelix").unwrap();

    let checked = subsume(&["fmt", "--check", path_str(&path)]);
    assert_eq!(checked.status.code(), Some(1), "{}", text(&checked));
    let diff = String::from_utf8_lossy(&checked.stdout);
    assert!(diff.contains("+    behavior w {") && diff.contains("-architecture messy {"), "{diff}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), messy, "--check changes nothing");

    let formatted = subsume(&["fmt", path_str(&directory)]);
    assert_eq!(formatted.status.code(), Some(1), "the broken file fails the run: {}", text(&formatted));
    assert!(text(&formatted).contains("1 of 2 files reformatted") && text(&formatted).contains("broken.arch:1:"));
    assert_eq!(std::fs::read_to_string(&broken_path).unwrap(), "architecture broken { robot obelix");
    let expected = "\
# keep me
architecture messy {
    robot obelix
    behavior w {
        applicable always  # always on
        reward {
            +1 if forward
             0 otherwise
        }
    }
    subsumption {
        w
    }
}
";
    assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
    #[cfg(unix)]
    {
        // A link is formatted through to its file, and stays a link.
        let linked = directory.join("linked.arch");
        std::fs::write(&path, messy).unwrap();
        std::os::unix::fs::symlink(&path, &linked).unwrap();
        assert!(subsume(&["fmt", path_str(&linked)]).status.success());
        assert!(std::fs::symlink_metadata(&linked).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
        std::fs::remove_file(&linked).unwrap();
    }
    let again = subsume(&["fmt", "--check", path_str(&path)]);
    assert!(again.status.success() && text(&again).contains("0 of 1 file would be reformatted"), "{}", text(&again));

    let mut piped = std::process::Command::new(env!("CARGO_BIN_EXE_subsume"))
        .args(["fmt", "-"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    piped.stdin.take().unwrap().write_all(messy.as_bytes()).unwrap();
    let output = piped.wait_with_output().unwrap();
    assert!(output.status.success());
    assert_eq!(String::from_utf8(output.stdout).unwrap(), expected);
}

/// A run made with `--set` says so in its JSON and on its first line, and `run` names the files
/// it wrote; a study's first screen is its headline, the whole report with `--print`.
#[test]
fn a_run_records_its_overrides_and_says_what_it_wrote() {
    let directory = scratch("run-overrides", true);
    let json = directory.join("r.json");
    let output = subsume(&[
        "run",
        "obelix3",
        "--world",
        "original",
        "--trials",
        "1",
        "--steps",
        "20",
        "--set",
        "learner.beta=0.3",
        "--json",
        path_str(&json),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let shown = text(&output);
    assert!(shown.contains(&format!("wrote {}", json.display())), "{shown}");
    assert!(shown.contains("seed 1, with --set learner.beta=0.3"), "{shown}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["overrides"], serde_json::json!(["learner.beta=0.3"]));

    // A user's own hypothesis needs no published source.
    let study = small_study().replace("source = \"test\"\n", "");
    let study_path = directory.join("small.toml");
    std::fs::write(&study_path, study).unwrap();
    let run = |out: &str, extra: &[&str]| {
        let mut arguments = vec!["study", path_str(&study_path), "--seeds", "2", "--quiet", "--out"];
        let out = directory.join(out);
        let out = path_str(&out).to_string();
        arguments.push(&out);
        arguments.extend_from_slice(extra);
        subsume(&arguments)
    };
    let output = run("headline", &[]);
    let stdout = String::from_utf8_lossy(&output.stdout).to_string();
    assert!(stdout.starts_with("small: 0 of 1 published comparisons hold"), "{stdout}");
    assert!(stdout.lines().count() <= 3, "{stdout}");
    let report = std::fs::read_to_string(directory.join("headline/report.md")).unwrap();
    assert!(report.starts_with("# small: small test study\n\n- small: "), "{report}");
    assert!(report.contains("| six travels further | `measures.distance_ft` |"), "{report}");
    let output = run("printed", &["--print"]);
    assert!(String::from_utf8_lossy(&output.stdout).contains("Published comparisons"));
}
