//! Numbers past what they are used at, and inputs that would blow up memory or time: each is
//! refused with the file and field named, instead of becoming inf, NaN or an abort.

use subsume_dsl::robot::{ProfileLibrary, RobotProfile, BUILTIN_PROFILES};
use subsume_dsl::source::SourceFile;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::world::World;

fn body() -> RobotBody {
    RobotBody::from_profile(&ProfileLibrary::default().find("obelix").unwrap().unwrap())
}

fn original() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../worlds/original.toml")).unwrap()
}

#[test]
fn world_numbers_are_checked_at_the_precision_they_are_used_at() {
    let good = original();
    for (broken, field) in [
        (good.replace("heading = \"random\"", "heading = 1e39"), "start.heading"),
        (good.replace("box_size = 12.0", "box_size = 1e-50"), "box_size"),
        (good.replace("size = [36.0, 24.0]", "size = [1e-50, 24.0]"), "obstacles[0].size"),
        (good.replace("coverage_cell = 3.0", "coverage_cell = 0.02"), "coverage_cell"),
        (good.replace("width = 144.0", "width = 1e39"), "arena.width"),
    ] {
        let message = World::from_toml("broken.toml", &broken, &body()).unwrap_err().to_string();
        assert!(message.contains("broken.toml") && message.contains(field), "{message} should name {field}");
    }
}

#[test]
fn profile_numbers_and_sizes_are_bounded() {
    let good = BUILTIN_PROFILES[0].1;
    let many_units: String = (0..28).map(|_| "[[sonar.units]]\nmount_deg = 0.0\nfacing_deg = 0.0\n").collect();
    let one_bin = good.replace("[[sonar.bins]]\nname = \"far\"\nmin_in = 18.0\nmax_in = 30.0\n", &many_units);
    let sixteen_reduced: String = (0..16)
        .map(|index| format!("[[reduced_bits]]\nname = \"extra{index}\"\nclass = \"other\"\nbits = [\"bump\"]\n"))
        .collect();
    for (broken, field) in [
        (good.replace("turn_deg = 45.0", "turn_deg = 1e39"), "turn_deg"),
        (good.replace("radius_in = 6.0", "radius_in = 1e-50"), "body.radius_in"),
        (good.replace("cone_deg = 20.0", "cone_deg = nan"), "sonar.cone_deg"),
        (good.replace("mount_deg = -112.0", "mount_deg = nan"), "mount_deg"),
        (good.replace("name = \"right45\"", "name = \"left45\""), "already names actions[3]"),
        (one_bin, "reachable states"),
        (format!("{good}\n{sixteen_reduced}"), "reduced_bits"),
    ] {
        let started = std::time::Instant::now();
        let message = RobotProfile::from_toml("broken.toml", &broken).unwrap_err().to_string();
        assert!(message.contains(field), "{message} should name {field}");
        assert!(started.elapsed().as_secs() < 5, "checking took {:?}", started.elapsed());
    }
}

#[test]
fn plan_numbers_past_f32_are_refused() {
    let architecture = |learner: &str, reward: &str| {
        format!(
            "architecture a {{\n robot obelix\n learner {{ {learner} }}\n behavior b {{\n reward {{ {reward} otherwise }}\n }}\n \
             subsumption {{ b }}\n}}\n"
        )
    };
    for (text, expected) in
        [(architecture("beta = 0.5", "1e39"), "too large"), (architecture("beta = 1e-46", "1"), "beta")]
    {
        let compiled = subsume_dsl::compile(&SourceFile::new("a.arch", text), &ProfileLibrary::default());
        assert!(compiled.plan.is_none());
        let messages: Vec<&str> = compiled.diagnostics.iter().map(|diagnostic| diagnostic.message.as_str()).collect();
        assert!(messages.iter().any(|message| message.contains(expected)), "{messages:?}");
    }
}

#[test]
fn loading_a_world_costs_what_it_stores_not_the_arena_s_area() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
    let mut text = String::from(
        "name = \"big\"\nunits = \"in\"\ncoverage_cell = 100.0\nbox_size = 12.0\n[arena]\nwidth = 100000.0\n\
         height = 100000.0\n[start]\nposition = [50.0, 50.0]\nheading = 0.0\n",
    );
    for _ in 0..10_000 {
        let (x, y): (f32, f32) = (rng.random_range(200.0..99_800.0), rng.random_range(200.0..99_800.0));
        text.push_str(&format!("[[obstacles]]\ncenter = [{x}, {y}]\nsize = [20.0, 20.0]\n"));
    }
    let empty =
        "name = \"empty\"\nunits = \"in\"\ncoverage_cell = 1000.0\nbox_size = 12.0\n[arena]\nwidth = 999999.0\n\
                 height = 999999.0\n[start]\nposition = [50.0, 50.0]\nheading = 0.0\n";
    for (name, world) in [("10,000 obstacles", text.as_str()), ("an empty 999,999 in arena", empty)] {
        let started = std::time::Instant::now();
        World::from_toml("big.toml", world, &body()).unwrap();
        // Generous for a debug build: the old broad phase took minutes (cells x obstacles).
        assert!(started.elapsed().as_secs() < 10, "{name} took {:?} to load", started.elapsed());
    }
}

#[test]
fn small_acceptances_found_in_the_attack_are_fixed() {
    let compile = |text: &str| subsume_dsl::compile(&SourceFile::new("a.arch", text), &ProfileLibrary::default());
    // `generalize = none` beside clustering says what clustering does anyway: accepted.
    let clustering =
        "architecture a {\n robot obelix\n learner { method = clustering(epsilon = 0.01, delta = 0.5, rho = 0.5)\n \
                      generalize = none }\n behavior b {\n reward { 1 otherwise }\n }\n subsumption { b }\n}\n";
    assert!(compile(clustering).plan.is_some(), "{:?}", compile(clustering).diagnostics);
    // An unknown action after `otherwise` is reported, not only the rule's being unreachable.
    let after = "architecture a {\n robot obelix\n behavior b {\n policy { forward otherwise\n left90 otherwise }\n \
                 reward { 1 otherwise }\n }\n subsumption { b }\n}\n";
    let codes: Vec<&str> = compile(after).diagnostics.iter().map(|diagnostic| diagnostic.code.as_str()).collect();
    assert!(codes.contains(&"E0105"), "{codes:?}");
}

#[test]
fn world_errors_name_line_column_and_the_right_field_in_plain_words() {
    let good = original();
    for (broken, expected) in [
        (good.replace("height = 120.0\n", ""), "broken.toml:24:1: field `arena.height`: missing field `height`"),
        (
            good.replace("heading = \"random\"", "heading = \"north\""),
            "field `start.heading`: expected degrees from -360 to 360, or \"random\"",
        ),
        (good.replace("center = [72.0, 48.0]", "center = [300.0, 48.0]"), "field `boxes[0].center`"),
        (good.replace("width = 144.0", "width = -1.0"), "broken.toml:25:9: field `arena.width`"),
    ] {
        let message = World::from_toml("broken.toml", &broken, &body()).unwrap_err().to_string();
        assert!(message.contains(expected), "{message}\nshould contain\n{expected}");
        assert!(!message.contains("untagged"), "{message}");
    }
    // A validation error is placed on the line of its key.
    let message =
        World::from_toml("broken.toml", &good.replace("center = [72.0, 48.0]", "center = [300.0, 48.0]"), &body())
            .unwrap_err()
            .to_string();
    let line: usize = message.split(':').nth(1).unwrap().parse().unwrap();
    assert!(good.lines().nth(line - 1).unwrap().contains("center = [72.0, 48.0]"), "{message}");
}

#[test]
fn a_byte_order_mark_or_old_mac_line_endings_compile_like_the_plain_file() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../architectures/obelix3.arch")).unwrap();
    let plain = subsume_dsl::compile_bytes("a.arch", text.as_bytes(), &ProfileLibrary::default()).1.plan.unwrap();
    for variant in [format!("\u{feff}{text}"), text.replace('\n', "\r"), text.replace('\n', "\r\n")] {
        let (_, compiled) = subsume_dsl::compile_bytes("a.arch", variant.as_bytes(), &ProfileLibrary::default());
        assert_eq!(compiled.plan.as_ref(), Some(&plain), "{:?}", compiled.diagnostics);
    }
}

#[test]
fn table_files_out_of_bounds_are_refused() {
    use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, TablesText, UnsignedTables};
    use subsume_runtime::run::Experiment;
    let architecture =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../architectures/obelix3_clustering.arch"))
            .unwrap();
    let world = original();
    let compiled = subsume_dsl::compile(&SourceFile::new("c.arch", architecture.as_str()), &ProfileLibrary::default());
    let (plan, profile) = (compiled.plan.unwrap(), compiled.profile.unwrap());
    let setup_with = |tables: &str, unsigned: UnsignedTables| {
        Experiment::new(ExperimentSetup {
            plan: plan.clone(),
            profile: profile.clone(),
            world: NamedText { origin: "w.toml", text: &world },
            overrides: &[],
            tables: Some(TablesText { file: NamedText { origin: "t.json", text: tables }, unsigned }),
            trials: 1,
            steps: 5,
        })
        .err()
        .map(|problems| problems.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))
        .unwrap_or_default()
    };
    // The files below are written by hand, without a checksum: loaded as the user asks.
    let setup = |tables: &str| setup_with(tables, UnsignedTables::Load);
    let fresh = setup("");
    assert!(fresh.contains("t.json"), "{fresh}");
    let bits = serde_json::to_string(&plan.state_bits).unwrap();
    let cluster =
        format!("{{\"probabilities\": {:?}, \"value\": 1.0, \"count\": 1.0}}", vec![0.5f32; plan.state_bits.len()]);
    let many = vec![cluster.as_str(); 300].join(", ");
    let behaviors = |clusters: &str| {
        ["finder", "pusher", "unwedger"]
            .iter()
            .map(|name| {
                format!(
                    "{{\"name\": \"{name}\", \"encoding\": \"clusters\", \"actions\": 5, \"clusters\": [{clusters}]}}"
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let file = |version: u32, clusters: &str| {
        format!(
            "{{\"format\": \"subsume-tables\", \"version\": {version}, \"architecture\": \"obelix3_clustering\", \
             \"robot\": \"obelix\", \"state_bits\": {bits}, \"behaviors\": [{}]}}",
            behaviors(clusters)
        )
    };
    assert!(setup(&file(0, "[]")).contains("version 0"), "{}", setup(&file(0, "[]")));
    let refused = setup(&file(1, &format!("[{many}]")));
    assert!(refused.contains("300 clusters"), "{refused}");
    assert_eq!(setup(&file(1, &format!("[{cluster}]"))), "", "a well-formed file loads");
    // Unless asked, a file without a checksum is refused: an edit to it would load unnoticed.
    let unsigned = setup_with(&file(1, &format!("[{cluster}]")), UnsignedTables::Refuse);
    assert!(unsigned.contains("carries no checksum") && unsigned.contains("--allow-unsigned"), "{unsigned}");
}
