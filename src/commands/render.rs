//! `subsume render WORLD.toml -o FILE.svg|png [--trace FILE.json]`

use crate::inputs::{load_body, load_world};
use crate::output::write_file;
use crate::pictures::encode_at;
use crate::pictures::map::{map_svg, PathColour, TrialView};
use std::path::PathBuf;
use std::process::ExitCode;
use subsume_runtime::run::trace::Trace;

#[derive(clap::Args)]
pub struct RenderArguments {
    /// A world file (`.toml`).
    pub world: PathBuf,
    /// The picture to write: `.svg`, `.png` or `.pdf`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// A trace written by `subsume run --trace`: adds the paths and the coverage grid.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Which trial of the trace to draw (from 1); the last one by default.
    #[arg(long)]
    pub trial: Option<usize>,
    /// For a world that draws its layout per run (`[generate] layout = "per_run"`), draw the
    /// layout of the run with this seed: 1 by default, and the trace's own seed with `--trace`
    /// (another seed's layout is refused there: the path would run through its obstacles).
    #[arg(long)]
    pub seed: Option<u64>,
    /// How the path of a trace is coloured: by the behavior in control, or by time.
    /// Spelled as the global `--color` is (`--colour-by` is kept as an alias).
    #[arg(long = "color-by", visible_alias = "colour-by", value_enum, default_value_t = PathColour::Behavior)]
    pub colour_by: PathColour,
    /// The robot profile whose body and sonars are drawn.
    #[arg(long, default_value = "obelix")]
    pub robot: String,
    /// Pixels per inch of a PNG (the map is about 12 in wide at its own size).
    #[arg(long, default_value_t = crate::pictures::DEFAULT_PNG_DPI, value_parser = crate::commands::studies::parse_dpi)]
    pub dpi: f32,
    /// Overwrite the picture if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(arguments: &RenderArguments) -> Result<ExitCode, String> {
    let body = load_body(&arguments.robot, &arguments.world)?;
    let world = load_world(&arguments.world, &body)?;
    let trace = match &arguments.trace {
        Some(path) => {
            let origin = path.display().to_string();
            let text =
                subsume_dsl::user_file::read_text(path).map_err(|error| format!("cannot read {origin}: {error}"))?;
            let trace = Trace::from_json(&origin, &text)?;
            if let Some(seed) = arguments.seed.filter(|seed| *seed != trace.seed) {
                return Err(format!(
                    "{origin} was recorded with seed {}; --seed {seed} would draw another run's layout under its \
                     path: leave --seed out to draw the layout it was recorded in",
                    trace.seed
                ));
            }
            Some((origin, trace))
        }
        None => None,
    };
    // A trace is drawn on the layout of its own run, and only if that is the layout it records.
    let seed = trace.as_ref().map_or(arguments.seed.unwrap_or(1), |(_, trace)| trace.seed);
    let world = world.for_run(seed);
    if let Some((origin, trace)) = &trace {
        trace.check_world(origin, &world)?;
    }
    let trace = trace.map(|(_, trace)| trace);
    let svg = match &trace {
        Some(trace) => {
            let number = arguments.trial.unwrap_or(trace.trials.len());
            let Some(trial) = number.checked_sub(1).and_then(|index| trace.trials.get(index)) else {
                return Err(format!("--trial {number}: the trace has trials 1 to {}", trace.trials.len()));
            };
            let title = format!(
                "{} on {}: trial {number} of {}, seed {}",
                trace.architecture,
                world.name,
                trace.trials.len(),
                trace.seed
            );
            map_svg(&world, &body, Some(&TrialView { trace, trial, colour: arguments.colour_by }), &title)
        }
        None => map_svg(&world, &body, None, &world.name),
    };
    write_file(&arguments.output, &encode_at(&svg, &arguments.output, arguments.dpi)?, arguments.force)?;
    crate::say!("wrote {}", arguments.output.display());
    Ok(ExitCode::SUCCESS)
}
