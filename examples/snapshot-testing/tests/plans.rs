//! One snapshot per architecture file: the plan's stable text when it compiles, the rendered
//! diagnostics when it does not. `cargo insta review` accepts a change; CI fails on one.

#[test]
fn every_architecture_has_its_snapshot() {
    insta::glob!("../architectures", "*.arch", |path| {
        // Named relative to the crate, so that the snapshot is the same on every machine.
        let name = path.strip_prefix(env!("CARGO_MANIFEST_DIR")).unwrap_or(path).display().to_string();
        let text = std::fs::read_to_string(path).expect("a readable file");
        let shown = match subsume_dsl::compile_str(&name, &text) {
            Ok(checked) => checked.plan_text(),
            Err(failed) => failed.rendered(),
        };
        insta::assert_snapshot!(shown);
    });
}
