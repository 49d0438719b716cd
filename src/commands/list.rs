//! `subsume list`: the built-in files a bare name reaches, and the measures.

use std::process::ExitCode;
use subsume_runtime::run::measure_info::{BEHAVIOR_MEASURES, ROBOT_MEASURES};

#[derive(clap::Args)]
pub struct ListArguments {}

pub fn run(_: &ListArguments) -> Result<ExitCode, String> {
    let mut text = String::new();
    for (folder, extension, what) in [
        ("architectures", "arch", "architectures (`subsume run NAME --world WORLD`)"),
        ("worlds", "toml", "worlds (`--world NAME`, `subsume render NAME`)"),
        ("studies", "toml", "studies (`subsume study NAME`)"),
    ] {
        let names: Vec<&str> = crate::embedded::FILES
            .iter()
            .filter_map(|(path, _)| path.strip_prefix(&format!("{folder}/"))?.strip_suffix(&format!(".{extension}")))
            .filter(|name| !name.contains('/'))
            .collect();
        text.push_str(&format!("{what}:\n  {}\n\n", names.join("  ")));
    }
    let robots: Vec<&str> = subsume_dsl::robot::BUILTIN_PROFILES.iter().map(|(name, _)| *name).collect();
    text.push_str(&format!("robot profiles (`robot NAME` in an architecture):\n  {}\n\n", robots.join("  ")));
    let robot: Vec<&str> = ROBOT_MEASURES.iter().map(|info| info.name).collect();
    let behavior: Vec<&str> = BEHAVIOR_MEASURES.iter().map(|info| info.name).collect();
    text.push_str(&format!(
        "measures (`subsume measures` for units and directions):\n  measures.{}\n  behaviors.NAME.{}\n",
        robot.join("  measures."),
        behavior.join("  behaviors.NAME.")
    ));
    crate::output::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
