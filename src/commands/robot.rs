//! `subsume robot NAME [--markdown]`: what an architecture can name for a robot, read off its
//! profile: actions, sonar groups and bins, the state bits, BUMP and STUCK.

use std::process::ExitCode;
use subsume_dsl::robot::{ProfileLibrary, StuckRule};

#[derive(clap::Args)]
pub struct RobotArguments {
    /// A robot profile: a built-in one (`obelix`) or one in a `robots/` folder here.
    #[arg(default_value = "obelix")]
    pub name: String,
    /// Print Markdown (for docs) instead of plain text.
    #[arg(long)]
    pub markdown: bool,
}

fn number(value: f64) -> String {
    subsume_dsl::file_problems::written_number(value)
}

pub fn run(arguments: &RobotArguments) -> Result<ExitCode, String> {
    let library = ProfileLibrary::with_directories([std::path::PathBuf::from("robots")]);
    let profile = library
        .find(&arguments.name)
        .map_err(|problems| problems.to_string())?
        .ok_or_else(|| format!("no robot profile `{}` (built in: obelix)", arguments.name))?;
    let mut rows: Vec<(String, Vec<(String, String)>)> = Vec::new();
    let actions = profile
        .actions
        .iter()
        .map(|action| {
            let motion = action.motion();
            let note = if action.name == profile.forward_action { " (the language's `forward`)" } else { "" };
            (format!("`{}`", action.name), format!("{motion}{note}"))
        })
        .collect();
    rows.push(("Actions (`action == NAME`, policy rules)".into(), actions));
    let bins: Vec<(String, String)> =
        profile.sonar.bins.iter().map(|bin| (format!("`{}`", bin.name), bin.range())).collect();
    rows.push((format!("Sonar bins (each unit reads at most one; cone {} deg)", number(profile.sonar.cone_deg)), bins));
    let groups: Vec<(String, String)> = profile
        .sonar
        .groups
        .iter()
        .map(|(group, units)| {
            let listed: Vec<String> = units.iter().map(|unit| format!("s{unit}")).collect();
            (format!("`sonar.{group}.BIN`"), format!("units {}; reduce with `any(..)` or `all(..)`", listed.join(", ")))
        })
        .collect();
    rows.push(("Sonar groups".into(), groups));
    let units: Vec<(String, String)> = profile
        .sonar
        .units
        .iter()
        .enumerate()
        .map(|(index, unit)| (format!("`s{index}.BIN`"), unit.placement()))
        .collect();
    rows.push(("Sonar units (state bits `sN.BIN`)".into(), units));
    let stuck = match profile.stuck.rule {
        StuckRule::LastMove => "the latest move was a forward move that was blocked (a turn clears it)",
        StuckRule::UntilForward => "a forward move was blocked and no forward move has succeeded since",
    };
    rows.push((
        "Touch and motor".into(),
        vec![
            (
                "`bump`".into(),
                format!(
                    "something within {} in of the front, {} deg either side",
                    number(profile.bump.range_in),
                    number(profile.bump.half_angle_deg)
                ),
            ),
            ("`stuck`".into(), stuck.to_string()),
            ("`prev.NAME`".into(), "any of these one move earlier".into()),
        ],
    ));
    let mut out = String::new();
    let state_count = profile.dense_state_count();
    if arguments.markdown {
        out.push_str(&format!(
            "\n## `{}`\n\n{} state bits, {state_count} reachable states; body radius {} in.\n",
            profile.name,
            profile.state_bit_count(),
            number(profile.body.radius_in)
        ));
        for (title, entries) in &rows {
            out.push_str(&format!("\n### {title}\n\n| name | meaning |\n|---|---|\n"));
            for (name, meaning) in entries {
                out.push_str(&format!("| {name} | {meaning} |\n"));
            }
        }
    } else {
        out.push_str(&format!(
            "robot {}: {} state bits, {state_count} reachable states; body radius {} in\n",
            profile.name,
            profile.state_bit_count(),
            number(profile.body.radius_in)
        ));
        for (title, entries) in &rows {
            out.push_str(&format!("\n{}\n", title.replace('`', "")));
            for (name, meaning) in entries {
                out.push_str(&format!("  {:<22} {}\n", name.replace('`', ""), meaning.replace('`', "")));
            }
        }
    }
    crate::output::print_stdout(&out)?;
    Ok(ExitCode::SUCCESS)
}
