//! Entry points for programs that embed subsume (the Python package): the same work as the
//! command line, reading files the same way (bare names reach the shipped files), with results
//! as data. An error is the whole text the command line would show for it: the rendered
//! diagnostics or file problems, then the one-line message.

use crate::inputs::{compile_file, is_bare_name, setup_problems_text};
use clap::Parser;
use std::path::Path;
use subsume_dsl::diagnostic::{render, Colour};
use subsume_dsl::plan::Plan;
use subsume_dsl::robot::{ProfileLibrary, RobotProfile};
use subsume_dsl::source::SourceFile;
use subsume_dsl::Compiled;
use subsume_runtime::run::experiment::{ExperimentSetup, NamedText, RunOptions};
use subsume_runtime::run::Experiment;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::simulator::SimState;
use subsume_runtime::sim::world::{StartHeading, World};

/// A world given by bare name (`sparse`, `original`) or path: its name for messages and text.
pub fn world_text(world: &str) -> Result<(String, String), String> {
    crate::inputs::world_text(Path::new(world))
}

/// Whether `source` is architecture text rather than a name or a path.
fn is_text(source: &str) -> bool {
    source.contains('{')
}

/// Compiles an architecture given as its text, a path, or the bare name of a shipped one.
/// Text is compiled against the built-in robot profiles and a `robots/` folder here.
pub fn compile(source: &str) -> Result<(SourceFile, Compiled), String> {
    if is_text(source) {
        let library = ProfileLibrary::with_directories([std::path::PathBuf::from("robots")]);
        return Ok(subsume_dsl::compile_bytes("<text>", source.as_bytes(), &library));
    }
    compile_file(Path::new(source))
}

/// Every diagnostic rendered as `subsume check` prints them (without colour).
pub fn rendered_diagnostics(source: &SourceFile, compiled: &Compiled) -> String {
    compiled.diagnostics.iter().map(|diagnostic| render(diagnostic, source, Colour::Plain) + "\n\n").collect()
}

/// The checked plan and its robot profile, or the diagnostics and "nothing was run".
pub fn checked(source: &str) -> Result<(Plan, RobotProfile), String> {
    let (file, compiled) = compile(source)?;
    let shown = rendered_diagnostics(&file, &compiled);
    match (compiled.plan, compiled.profile) {
        (Some(plan), Some(profile)) => Ok((plan, profile)),
        _ => {
            let name =
                if is_text(source) || !is_bare_name(Path::new(source)) { file.name.clone() } else { source.into() };
            Err(format!("{shown}error: {name} has errors; nothing was run"))
        }
    }
}

/// An experiment set up exactly as `subsume run` sets one up.
pub fn experiment(
    architecture: &str,
    world: &str,
    overrides: &[String],
    trials: u32,
    steps: u32,
) -> Result<Experiment, String> {
    let (plan, profile) = checked(architecture)?;
    let (origin, text) = world_text(world)?;
    Experiment::new(ExperimentSetup {
        plan,
        profile,
        world: NamedText { origin: &origin, text: &text },
        overrides,
        tables: None,
        trials,
        steps,
    })
    .map_err(|problems| {
        let (shown, message) = setup_problems_text(&problems, Colour::Plain);
        format!("{shown}error: {message}")
    })
}

/// One run: the document `subsume run --json` writes and, when asked, the one `--trace` writes.
pub fn run(experiment: &Experiment, seed: u64, trace: bool) -> Result<(String, Option<String>), String> {
    let output = experiment.run(seed, RunOptions { record_trace: trace, reload_tables: None });
    let report = serde_json::to_string_pretty(&output.report).map_err(|error| error.to_string())? + "\n";
    let trace = match &output.trace {
        Some(trace) => Some(serde_json::to_string(trace).map_err(|error| error.to_string())? + "\n"),
        None => None,
    };
    Ok((report, trace))
}

/// Runs a command line (`["ab", "a.arch", "b.arch", "--world", "sparse"]`), as `subsume` would.
fn command_line(arguments: &[String]) -> Result<(), String> {
    let cli = crate::cli::Cli::try_parse_from(std::iter::once("subsume".to_string()).chain(arguments.iter().cloned()))
        .map_err(|error| error.render().to_string())?;
    let code = crate::cli::dispatch(cli.command)?;
    if code == std::process::ExitCode::SUCCESS {
        Ok(())
    } else {
        Err(format!("`subsume {}` failed", arguments.join(" ")))
    }
}

/// `subsume ab ARGUMENTS... --json FILE`: the comparison document (as `ab --json` writes it).
/// The arguments are those of the command line, without `--json`; its table is printed as
/// the command prints it.
pub fn ab(arguments: &[String]) -> Result<String, String> {
    let folder = tempfile::tempdir().map_err(|error| format!("cannot make a temporary folder: {error}"))?;
    let json = folder.path().join("ab.json");
    let mut full: Vec<String> = vec!["ab".into()];
    full.extend(arguments.iter().cloned());
    full.extend(["--json".into(), json.display().to_string(), "--quiet".into()]);
    let result = command_line(&full).and_then(|()| {
        std::fs::read_to_string(&json).map_err(|error| format!("cannot read {}: {error}", json.display()))
    });
    result
}

/// `subsume study FILE --out OUT ARGUMENTS...`: the study's `results.json`. The arguments are
/// the command line's study options (`--seeds 5`, `--jobs 2`, `--force`). Ctrl-C is left to
/// the embedding program.
pub fn study(file: &str, out: &Path, arguments: &[String]) -> Result<String, String> {
    #[derive(clap::Parser)]
    struct StudyLine {
        #[command(flatten)]
        options: crate::commands::studies::StudyOptions,
    }
    let mut full: Vec<String> = vec!["study".into(), "--out".into(), out.display().to_string(), "--quiet".into()];
    full.extend(arguments.iter().cloned());
    let mut line = StudyLine::try_parse_from(full).map_err(|error| error.render().to_string())?;
    line.options.catch_interrupts = false;
    let study = crate::study::file::load_study(Path::new(file))?;
    let code = crate::commands::studies::run_studies(vec![study], &line.options, None)?;
    if code != std::process::ExitCode::SUCCESS {
        return Err(format!("the study {file} did not finish"));
    }
    let results = out.join("results.json");
    std::fs::read_to_string(&results).map_err(|error| format!("cannot read {}: {error}", results.display()))
}

/// The world as it stands in `state` (robot and boxes where they are), drawn as `subsume
/// render` draws a world: SVG text.
pub fn state_svg(world: &World, body: &RobotBody, state: &SimState, title: &str) -> String {
    let mut now = world.clone();
    now.start_position = state.position;
    now.start_heading = StartHeading::Fixed(state.heading);
    now.box_starts = state.boxes.centers().to_vec();
    crate::pictures::map::map_svg(&now, body, None, title)
}

/// An SVG drawing as RGB pixels (`width * height * 3` bytes, rows top to bottom), at `scale`
/// times its own size.
pub fn svg_rgb(svg: &str, scale: f32) -> Result<(Vec<u8>, u32, u32), String> {
    // Bounded so that no scale asks for more memory than a picture needs (16 x a 900-pixel map).
    if !(scale > 0.0 && scale <= 16.0) {
        return Err(format!("the picture's scale is above 0 and at most 16, not {scale}"));
    }
    let rgba = crate::pictures::raster::rgba_from_svg(svg, scale)?;
    let (width, height) = (rgba.width(), rgba.height());
    let rgb = rgba.data().chunks_exact(4).flat_map(|pixel| [pixel[0], pixel[1], pixel[2]]).collect();
    Ok((rgb, width, height))
}

/// Every diagnostic as `subsume check --message-format json` gives it: code, severity,
/// message, byte span, line and column, label, hints and related places.
pub fn diagnostics_json(source: &SourceFile, compiled: &Compiled) -> Vec<serde_json::Value> {
    compiled.diagnostics.iter().map(|diagnostic| crate::commands::check::diagnostic_json(diagnostic, source)).collect()
}
