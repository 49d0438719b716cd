//! The report of one or more studies as Markdown (and the same tables on the terminal), JSON
//! and CSV.

use crate::study::robustness::Robustness;
use crate::study::stats::Estimate;
use crate::study::summary::StudySummary;
use std::fmt::Write;

pub fn format_number(value: f64) -> String {
    if !value.is_finite() {
        return "-".into();
    }
    let magnitude = value.abs();
    if magnitude >= 100.0 {
        format!("{value:.0}")
    } else if magnitude >= 10.0 {
        format!("{value:.1}")
    } else if magnitude >= 1.0 {
        format!("{value:.2}")
    } else {
        format!("{value:.3}")
    }
}

pub fn format_estimate(estimate: &Estimate) -> String {
    format!(
        "{} [{}, {}]",
        format_number(estimate.mean),
        format_number(estimate.ci95[0]),
        format_number(estimate.ci95[1])
    )
}

/// Markdown tables: every published figure beside ours, then every comparison.
pub fn markdown(summaries: &[StudySummary], wall_note: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# subsume reproduction report\n");
    let _ = writeln!(
        out,
        "Ours: mean over seeds with its 95% confidence interval (Student t). Comparisons: paired by seed, \
         difference A - B with a 95% bootstrap interval, P(A beats B) as rliable defines it; a direction \
         holds when the interval of the difference excludes zero on the published side.{wall_note}\n"
    );
    for summary in summaries {
        let _ = writeln!(out, "## {}: {}\n", summary.name, summary.title);
        if !summary.description.is_empty() {
            let _ = writeln!(out, "{}\n", summary.description.trim());
        }
        let _ = writeln!(out, "{} seeds per experiment.\n", summary.seeds);
        let _ = writeln!(out, "| experiment | architecture | world | protocol |\n|---|---|---|---|");
        for id in &summary.experiment_order {
            let experiment = &summary.experiments[id];
            let tables = experiment
                .tables_from
                .as_ref()
                .map_or(String::new(), |source| format!(", tables of `{source}` reloaded every trial"));
            let _ = writeln!(
                out,
                "| `{id}` | {} | {} | {} x {} moves{tables} |",
                experiment.architecture, experiment.world, experiment.trials, experiment.steps
            );
        }
        let mut table = "";
        for figure in &summary.figures {
            if figure.figure.table != table {
                table = &figure.figure.table;
                let _ = writeln!(
                    out,
                    "\n### {table}\n\n| figure | published | ours (95% CI) | published inside CI |\n|---|---|---|---|"
                );
            }
            let ours = figure.ours.as_ref().map_or("-".to_string(), format_estimate);
            let inside = match figure.published_within_ci {
                _ if !figure.figure.reproducible => "not reproducible from the published definitions",
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            };
            let source =
                if figure.figure.source.is_empty() { String::new() } else { format!(" ({})", figure.figure.source) };
            let _ = writeln!(
                out,
                "| {}{source} | {} | {ours} | {inside} |",
                figure.figure.row,
                format_number(figure.figure.published)
            );
        }
        if !summary.comparisons.is_empty() {
            let _ = writeln!(
                out,
                "\n### Published comparisons\n\n| claim | measure | A | B | A - B (95% CI) | P(A beats B) | verdict | holds |\n|---|---|---|---|---|---|---|---|"
            );
            for comparison in &summary.comparisons {
                let measure = match &comparison.comparison.relative_to {
                    None => comparison.comparison.measure.clone(),
                    Some(relative) => format!("{} - {relative}", comparison.comparison.measure),
                };
                let _ = writeln!(
                    out,
                    "| {} ({}) | `{}` | `{}`: {} | `{}`: {} | {} | {:.2} | {} | {} |",
                    comparison.comparison.claim,
                    comparison.comparison.source,
                    measure,
                    comparison.comparison.a,
                    format_estimate(&comparison.a_estimate),
                    comparison.comparison.b,
                    format_estimate(&comparison.b_estimate),
                    format_estimate(&comparison.diff),
                    comparison.p_a_beats_b,
                    comparison.verdict.describe(),
                    if comparison.holds { "**yes**" } else { "**no**" }
                );
            }
            let held = summary.comparisons.iter().filter(|comparison| comparison.holds).count();
            let _ = writeln!(out, "\n{held} of {} published comparisons hold.", summary.comparisons.len());
        }
        let _ = writeln!(out);
    }
    out
}

/// Long CSV: one row per study, experiment and measure.
pub fn csv(summaries: &[StudySummary]) -> String {
    let mut out = String::from("study,experiment,measure,mean,ci95_low,ci95_high,n\n");
    for summary in summaries {
        for id in &summary.experiment_order {
            for (measure, estimate) in &summary.experiments[id].measures {
                let _ = writeln!(
                    out,
                    "{},{id},{measure},{},{},{},{}",
                    summary.name, estimate.mean, estimate.ci95[0], estimate.ci95[1], estimate.n
                );
            }
        }
    }
    out
}

/// The results document: every study's summary, keyed by study name.
pub fn json(summaries: &[StudySummary], robustness: Option<&Robustness>) -> Result<String, String> {
    let document: std::collections::BTreeMap<&str, &StudySummary> =
        summaries.iter().map(|summary| (summary.name.as_str(), summary)).collect();
    let mut results = serde_json::json!({ "format": "subsume-results", "version": 1, "studies": document });
    if let Some(table) = robustness {
        results["robustness"] = serde_json::to_value(table).map_err(|error| error.to_string())?;
    }
    serde_json::to_string_pretty(&results).map(|text| text + "\n").map_err(|error| error.to_string())
}
