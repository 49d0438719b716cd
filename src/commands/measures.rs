//! `subsume measures`: every measure a run reports, with its unit, which direction is better,
//! its range and its definition, read off the one table the verdicts and reports use.

use std::process::ExitCode;
use subsume_runtime::run::measure_info::{Direction, MeasureInfo, Range, BEHAVIOR_MEASURES, ROBOT_MEASURES};

#[derive(clap::Args)]
pub struct MeasuresArguments {
    /// Print the table as Markdown (for docs) instead of plain text.
    #[arg(long)]
    pub markdown: bool,
}

fn direction(info: &MeasureInfo) -> &'static str {
    match info.direction {
        Direction::HigherIsBetter => "higher is better",
        Direction::LowerIsBetter => "lower is better",
        Direction::Neither => "neither",
    }
}

fn range(info: &MeasureInfo) -> &'static str {
    match info.range {
        Range::Count => "count (0 or more)",
        Range::Percentage => "percentage (0 to 100)",
        Range::Ratio => "ratio (0 to 1)",
        Range::NonNegative => "0 or more",
        Range::Unbounded => "any number",
    }
}

pub fn run(arguments: &MeasuresArguments) -> Result<ExitCode, String> {
    let mut out = String::new();
    for (title, prefix, table) in
        [("The robot", "measures.", ROBOT_MEASURES), ("Each behavior", "behaviors.BEHAVIOR.", BEHAVIOR_MEASURES)]
    {
        if arguments.markdown {
            out.push_str(&format!(
                "\n### {title}\n\n| measure | unit | direction | range | definition |\n|---|---|---|---|---|\n"
            ));
            for info in table {
                out.push_str(&format!(
                    "| `{prefix}{}` | {} | {} | {} | {} |\n",
                    info.name,
                    info.unit,
                    direction(info),
                    range(info),
                    info.definition
                ));
            }
        } else {
            out.push_str(&format!("\n{title}:\n"));
            for info in table {
                out.push_str(&format!(
                    "  {prefix}{}\n      {} ({}); {}; {}\n      {}\n",
                    info.name,
                    info.label,
                    if info.unit.is_empty() { "no unit" } else { info.unit },
                    direction(info),
                    range(info),
                    info.definition
                ));
            }
        }
    }
    crate::output::print_stdout(&out)?;
    Ok(ExitCode::SUCCESS)
}
