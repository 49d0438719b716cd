//! The report of one or more studies as Markdown (and the same tables on the terminal), JSON
//! and CSV.

use crate::markdown;
use crate::study::file::Expectation;
use crate::study::robustness::Robustness;
use crate::study::stats::Estimate;
use crate::study::stats::Verdict;
use crate::study::summary::{ComparisonResult, StudySummary};
use std::fmt::Write;
use subsume_runtime::run::measure_info::{measure_info, measure_label};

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

/// The title of a report of `summaries`: the reproduction's, or a user's study's own.
pub fn report_title(summaries: &[StudySummary]) -> String {
    match summaries {
        [one] if one.name != "m97" && one.name != "mc91" => format!("{}: {}", one.name, one.title),
        _ => "subsume reproduction report".to_string(),
    }
}

/// The report's first lines: for each study, how many published comparisons hold (or what
/// it ran, without any), and how many survive every reading.
pub fn headline(summaries: &[StudySummary], robustness: Option<&Robustness>) -> Vec<String> {
    let mut lines = Vec::new();
    for summary in summaries {
        let countable: Vec<_> =
            summary.comparisons.iter().filter(|comparison| comparison.comparison.unreproducible.is_none()).collect();
        if countable.is_empty() {
            lines.push(format!(
                "{}: {} experiments, {} seeds each",
                summary.name,
                summary.experiment_order.len(),
                summary.seeds
            ));
        } else {
            let held = countable.iter().filter(|comparison| comparison.holds).count();
            lines.push(format!(
                "{}: {held} of {} published comparisons hold{}",
                summary.name,
                countable.len(),
                if summary.correction.is_some() { " (Holm-corrected)" } else { " (uncorrected)" }
            ));
        }
    }
    if let Some(robustness) = robustness {
        let (every, plausible, counted) = robustness.survival();
        lines.push(format!("{every} of {counted} hold under every reading, {plausible} under every plausible one"));
    }
    lines
}

/// The report's title, its headline, and how to read it.
pub fn markdown_preamble(title: &str, headline: &[String]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# {}\n", markdown::text(title));
    for line in headline {
        let _ = writeln!(out, "- {}", markdown::text(line));
    }
    if !headline.is_empty() {
        let _ = writeln!(out);
    }
    let _ = writeln!(
        out,
        "How to read the tables. Ours: the mean over seeds with its 95% confidence interval (Student t for \
         unbounded measures, a seeded percentile bootstrap for bounded ones, so no interval leaves its \
         measure's range). 95% of single runs: the prediction interval for one more run; a published figure \
         is one run, so it is compared with this, not with the interval of our mean. Comparisons are paired \
         by seed: A - B with its Student-t 95% interval; P(pair) is the share of seeds on which A is \
         better than B (lower where lower is better; higher for a measure without a better direction), \
         P(all) rliable's probability of improvement over every pair of runs, the same way round. A verdict \
         knows the measure's direction: better or worse when the 95% interval excludes zero, equivalent \
         when the 90% interval lies within the margin (two one-sided tests; a tenth of B's mean unless the \
         claim states one), inconclusive otherwise, and no verdict below the study's least number of seeds. \
         A claim holds only on its own verdict: \"does not help\" only on equivalence.\n"
    );
    out
}

/// One study's part of the report. Each comparison links to the paired runs behind it, which
/// `report.html` lists.
pub fn study_markdown(summary: &StudySummary) -> String {
    let mut out = String::new();
    {
        let _ = writeln!(out, "## {}: {}\n", markdown::text(&summary.name), markdown::text(&summary.title));
        if !summary.description.is_empty() {
            let _ = writeln!(out, "{}\n", markdown::paragraphs(summary.description.trim()));
        }
        let _ = writeln!(out, "{} seeds per experiment.\n", summary.seeds);
        let _ = writeln!(out, "| experiment | architecture | world | protocol |\n|---|---|---|---|");
        for id in &summary.experiment_order {
            let experiment = &summary.experiments[id];
            let tables = experiment.tables_from.as_ref().map_or(String::new(), |source| {
                format!(", tables of {} reloaded every trial", markdown::code_cell(source))
            });
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} x {} moves{tables} |",
                markdown::code_cell(id),
                markdown::text(&experiment.architecture),
                markdown::text(&experiment.world),
                experiment.trials,
                experiment.steps
            );
        }
        let mut table = "";
        for figure in &summary.figures {
            if figure.figure.table != table {
                table = &figure.figure.table;
                let _ = writeln!(
                    out,
                    "\n### {}\n\n| figure | published | ours (95% CI) | 95% of single runs | published inside |\n|---|---|---|---|---|",
                    markdown::text(table)
                );
            }
            let ours = figure.ours.as_ref().map_or("-".to_string(), format_estimate);
            let note_title = |id: &str| {
                markdown::text(
                    &summary.notes.iter().find(|note| note.id == id).map_or(id.to_string(), |note| note.title.clone()),
                )
            };
            let inside = match figure.published_within_prediction {
                _ if figure.figure.unreproducible.is_some() => format!(
                    "not reproducible as published (see *{}*)",
                    note_title(figure.figure.unreproducible.as_deref().unwrap_or_default())
                ),
                _ if !figure.figure.reproducible => "not reproducible from the published definitions".into(),
                Some(true) => "yes".into(),
                Some(false) => "no".into(),
                None => "-".into(),
            };
            let source = if figure.figure.source.is_empty() {
                String::new()
            } else {
                format!(" ({})", markdown::text(&figure.figure.source))
            };
            let prediction = figure
                .prediction95
                .map_or("-".to_string(), |[low, high]| format!("[{}, {}]", format_number(low), format_number(high)));
            let _ = writeln!(
                out,
                "| {}{source} | {} | {ours} | {prediction} | {inside} |",
                markdown::text(&figure.figure.row),
                format_number(figure.figure.published)
            );
        }
        if !summary.figures.is_empty() {
            let _ = writeln!(
                out,
                "\nOurs: mean over seeds, 95% interval (Student t, or percentile bootstrap for a bounded measure). \
                 95% of single runs: the prediction interval of one run, which a published figure (one run) is \
                 checked against."
            );
        }
        if !summary.comparisons.is_empty() {
            let _ = writeln!(
                out,
                "\n### Published comparisons\n\n| claim | measure | A | B | A - B (95% CI) | P(pair) | P(all) | verdict | holds | runs |\n|---|---|---|---|---|---|---|---|---|---|"
            );
            for (index, comparison) in summary.comparisons.iter().enumerate() {
                let measure = comparison.comparison.compared_quantity();
                let _ = writeln!(
                    out,
                    "| {} | {} | {}: {} | {}: {} | {} | {:.2} | {:.2} | {} | {} | [{} seeds](report.html#{}) |",
                    markdown::text(&crate::study::file::cited(
                        &comparison.comparison.claim,
                        &comparison.comparison.source
                    )),
                    markdown::code_cell(&measure),
                    markdown::code_cell(&comparison.comparison.a),
                    format_estimate(&comparison.a_estimate),
                    markdown::code_cell(&comparison.comparison.b),
                    format_estimate(&comparison.b_estimate),
                    format_estimate(&comparison.paired.difference),
                    comparison.paired.p_improvement_paired,
                    comparison.paired.p_improvement_unpaired,
                    describe_verdict(comparison),
                    match (&comparison.comparison.unreproducible, comparison.holds) {
                        (Some(_), true) => "unreproducible as published (yes)",
                        (Some(_), false) => "unreproducible as published (no)",
                        (None, true) => "**yes**",
                        (None, false) => "**no**",
                    },
                    comparison.seeds.len(),
                    comparison_anchor(&summary.name, index)
                );
            }
            let _ = writeln!(
                out,
                "\nA - B: mean of the per-seed differences, Student-t 95% interval. P(pair): share of seeds on \
                 which A is better than B (lower where lower is better); P(all): rliable's probability of \
                 improvement over every pair of runs, the same way round. \
                 Verdict: better or worse when the interval excludes zero, equivalent when the 90% interval lies \
                 within the margin, no verdict below {} paired seeds.",
                summary.min_seeds
            );
            let countable =
                summary.comparisons.iter().filter(|comparison| comparison.comparison.unreproducible.is_none());
            let held = countable.clone().filter(|comparison| comparison.holds).count();
            let unreproducible = summary.comparisons.len() - countable.count();
            let _ = writeln!(
                out,
                "\n{held} of {} published comparisons hold ({} comparisons in this study{}; {}).",
                summary.comparisons.len() - unreproducible,
                summary.comparisons.len(),
                if unreproducible > 0 {
                    format!(", {unreproducible} of them unreproducible as published, shown but not counted")
                } else {
                    String::new()
                },
                correction_words(summary)
            );
        }
        if !summary.notes.is_empty() {
            let _ = writeln!(out, "\n### Unreproducible as published\n");
            for note in &summary.notes {
                let _ = writeln!(out, "**{}**. {}\n", markdown::text(&note.title), markdown::paragraphs(&note.text));
            }
        }
        let _ = writeln!(out);
    }
    out
}

/// How a summary's verdicts were corrected for multiplicity, in words, with what a family too
/// large for its seeds cannot give.
pub fn correction_words(summary: &StudySummary) -> String {
    match summary.correction {
        None => "no multiplicity correction (--no-correction)".to_string(),
        Some(correction) => {
            let mut words = format!(
                "firm verdicts confirmed by Holm-corrected sign-flip tests over the {} comparisons that can get a \
                 verdict (--no-correction reports them uncorrected)",
                correction.family
            );
            if summary.seeds < correction.seeds_needed {
                words.push_str(&format!(
                    "; at {} seeds no verdict of a family of {} can be firm (the smallest sign-flip p-value, 2 / 2^{}, \
                     is above 0.05 / {}): give at least {} seeds",
                    summary.seeds,
                    correction.family,
                    summary.seeds,
                    correction.family,
                    correction.seeds_needed
                ));
            }
            words
        }
    }
}

/// The id of the element of `report.html` that lists a comparison's paired runs.
pub fn comparison_anchor(study: &str, index: usize) -> String {
    format!("{}-comparison-{}", crate::html::report::anchor_safe(study), index + 1)
}

/// A verdict with the margin it was judged by, for equivalence.
fn describe_verdict(comparison: &ComparisonResult) -> String {
    match comparison.paired.verdict {
        Verdict::Equivalent | Verdict::Inconclusive if comparison.comparison.expect == Expectation::Equivalent => {
            format!("{} (margin +-{})", comparison.paired.verdict.describe(), format_number(comparison.paired.margin))
        }
        Verdict::TooManyMissing => {
            let [a, b] = comparison.missing;
            format!("no verdict: {a} seeds have no value in A and {b} in B")
        }
        verdict if comparison.missing != [0, 0] => {
            let [a, b] = comparison.missing;
            format!("{} ({a} and {b} seeds without a value)", verdict.describe())
        }
        verdict => verdict.describe().to_string(),
    }
}

/// Long CSV: one row per study, experiment and measure.
pub fn csv(summaries: &[StudySummary]) -> String {
    let mut out = String::from("study,experiment,measure,label,unit,direction,mean,ci95_low,ci95_high,n\n");
    for summary in summaries {
        for id in &summary.experiment_order {
            for (measure, estimate) in &summary.experiments[id].measures {
                let info = measure_info(measure).map(|(info, _)| info);
                let direction = info
                    .and_then(|info| serde_json::to_value(info.direction).ok())
                    .and_then(|value| value.as_str().map(str::to_string))
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "{},{id},{measure},{},{},{direction},{},{},{},{}",
                    summary.name,
                    measure_label(measure).replace(',', ";"),
                    info.map_or("", |info| info.unit),
                    estimate.mean,
                    estimate.ci95[0],
                    estimate.ci95[1],
                    estimate.n
                );
            }
        }
    }
    out
}

/// A CSV field, quoted when it holds a comma, a quote or a newline.
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Long CSV of the comparisons: one row per study, comparison and paired seed, with the
/// comparison's verdict repeated, so that a reader can recompute every statistic. Written as it
/// is made: at 10,000 seeds it is tens of megabytes.
pub fn write_comparisons_csv(summaries: &[StudySummary], out: &mut dyn std::io::Write) -> std::io::Result<()> {
    out.write_all(
        b"study,claim,measure,relative_to,relation,b_measure,a,b,expect,verdict,holds,seed,a_value,b_value\n",
    )?;
    let field = csv_field;
    for summary in summaries {
        for result in &summary.comparisons {
            let comparison = &result.comparison;
            let expect =
                serde_json::to_value(comparison.expect).ok().and_then(|value| value.as_str().map(str::to_string));
            let verdict =
                serde_json::to_value(result.paired.verdict).ok().and_then(|value| value.as_str().map(str::to_string));
            // The columns every row of this comparison repeats, made once.
            let repeated = format!(
                "{},{},{},{},{},{},{},{},{},{},{}",
                field(&summary.name),
                field(&comparison.claim),
                comparison.measure,
                comparison.relative_to.as_deref().unwrap_or(""),
                if comparison.relative_to.is_some() { comparison.relative.name() } else { "" },
                comparison.b_measure.as_deref().unwrap_or(""),
                field(&comparison.a),
                field(&comparison.b),
                expect.as_deref().unwrap_or(""),
                verdict.as_deref().unwrap_or(""),
                result.holds
            );
            for ((seed, a), b) in result.seeds.iter().zip(&result.a_values).zip(&result.b_values) {
                writeln!(out, "{repeated},{seed},{a},{b}")?;
            }
        }
    }
    Ok(())
}

/// The results document: every study's summary, keyed by study name, written as it is made.
/// `results.json`, written as it is made: every object's keys in sorted order (as a
/// `serde_json::Value` orders them, which is how the file was made before), the small parts
/// made into a `Value` one study and one comparison at a time, and each comparison's per-seed
/// values streamed from the summary rather than copied into a `Value` first (4 times their size:
/// 19 MB of the 28 MB the 10,000-seed M97 summary peaked at).
pub fn write_json(
    summaries: &[StudySummary],
    robustness: Option<&Robustness>,
    out: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    let mut studies: Vec<(String, Json)> = summaries
        .iter()
        .map(|summary| Ok((summary.name.clone(), study_json(summary)?)))
        .collect::<serde_json::Result<_>>()?;
    // As a `Value`'s object: sorted by key, the last of two alike kept.
    studies.reverse();
    studies.sort_by(|first, second| first.0.cmp(&second.0));
    studies.dedup_by(|later, earlier| later.0 == earlier.0);
    let mut results = vec![("format".to_string(), Json::Value("subsume-results".into()))];
    if let Some(table) = robustness {
        results.push(("robustness".into(), Json::Value(serde_json::to_value(table)?)));
    }
    results.push(("studies".into(), Json::Object(studies)));
    results.push(("version".into(), Json::Value(1.into())));
    serde_json::to_writer_pretty(&mut *out, &Json::Object(results))?;
    out.write_all(b"\n")
}

/// A JSON document made of small `Value`s and large sequences borrowed from a summary.
enum Json<'a> {
    Value(serde_json::Value),
    /// Keys in the order written (sorted).
    Object(Vec<(String, Json<'a>)>),
    Sequence(Vec<Json<'a>>),
    Numbers(&'a [f64]),
    Seeds(&'a [u64]),
}

impl serde::Serialize for Json<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Json::Value(value) => value.serialize(serializer),
            Json::Object(entries) => {
                let mut map = serializer.serialize_map(Some(entries.len()))?;
                for (key, value) in entries {
                    map.serialize_entry(key, value)?;
                }
                map.end()
            }
            Json::Sequence(items) => serializer.collect_seq(items),
            // Written as a `Value` writes them (a number that is not finite as `null`).
            Json::Numbers(numbers) => serializer.collect_seq(numbers.iter()),
            Json::Seeds(seeds) => serializer.collect_seq(seeds.iter()),
        }
    }
}

/// A `Value`'s object entries as `Json`, with some of them replaced.
fn object_with<'a>(value: serde_json::Value, replace: &mut dyn FnMut(&str) -> Option<Json<'a>>) -> Json<'a> {
    match value {
        serde_json::Value::Object(map) => Json::Object(
            map.into_iter()
                .map(|(key, value)| {
                    let json = replace(&key).unwrap_or(Json::Value(value));
                    (key, json)
                })
                .collect(),
        ),
        other => Json::Value(other),
    }
}

fn study_json(summary: &StudySummary) -> serde_json::Result<Json<'_>> {
    // Every field but the comparisons (a clone of the whole would copy their per-seed values).
    let light = StudySummary {
        name: summary.name.clone(),
        title: summary.title.clone(),
        description: summary.description.clone(),
        fingerprint: summary.fingerprint.clone(),
        seeds: summary.seeds,
        min_seeds: summary.min_seeds,
        experiment_order: summary.experiment_order.clone(),
        experiments: summary.experiments.clone(),
        figures: summary.figures.clone(),
        comparisons: Vec::new(),
        notes: summary.notes.clone(),
        correction: summary.correction,
    };
    let mut comparisons =
        Some(summary.comparisons.iter().map(comparison_json).collect::<serde_json::Result<Vec<_>>>()?);
    Ok(object_with(serde_json::to_value(&light)?, &mut |key| {
        (key == "comparisons").then(|| Json::Sequence(comparisons.take().unwrap_or_default()))
    }))
}

fn comparison_json(result: &ComparisonResult) -> serde_json::Result<Json<'_>> {
    let light = ComparisonResult {
        comparison: result.comparison.clone(),
        a_estimate: result.a_estimate,
        b_estimate: result.b_estimate,
        paired: result.paired.clone(),
        holds: result.holds,
        missing: result.missing,
        seeds: Vec::new(),
        a_values: Vec::new(),
        b_values: Vec::new(),
    };
    Ok(object_with(serde_json::to_value(&light)?, &mut |key| match key {
        "seeds" => Some(Json::Seeds(&result.seeds)),
        "a_values" => Some(Json::Numbers(&result.a_values)),
        "b_values" => Some(Json::Numbers(&result.b_values)),
        _ => None,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::file::Expectation;
    use crate::study::stats::estimate;
    use crate::study::summary::{comparison_for_tests, ExperimentSummary};

    fn summary(name: &str, a: &[f64], b: &[f64]) -> StudySummary {
        let comparison = comparison_for_tests(Expectation::ABetter, a, b);
        let experiment = ExperimentSummary {
            label: "A".into(),
            architecture: "obelix3".into(),
            world: "original".into(),
            trials: 2,
            steps: 100,
            tables_from: None,
            measures: [("measures.distance_ft".to_string(), estimate(a))].into_iter().collect(),
            curves: [("push".to_string(), vec![Some(estimate(b)), None])].into_iter().collect(),
        };
        StudySummary {
            name: name.into(),
            title: "t".into(),
            description: "d".into(),
            fingerprint: "f".into(),
            seeds: a.len(),
            min_seeds: 3,
            experiment_order: vec!["a".into(), "b".into()],
            experiments: [("a".to_string(), experiment)].into_iter().collect(),
            figures: Vec::new(),
            comparisons: vec![comparison.clone(), comparison],
            notes: Vec::new(),
            correction: None,
        }
    }

    /// A family too large for its seeds says so, with the seeds it would need.
    #[test]
    fn a_family_too_large_for_its_seeds_is_said_with_the_seeds_it_needs() {
        let mut study = summary("s", &[1.0; 10], &[2.0; 10]);
        assert!(correction_words(&study).contains("no multiplicity correction"));
        study.correction = Some(crate::study::summary::FamilyCorrection { family: 34, seeds_needed: 11 });
        let words = correction_words(&study);
        assert!(words.contains("over the 34 comparisons") && words.contains("give at least 11 seeds"), "{words}");
        study.seeds = 11;
        assert!(!correction_words(&study).contains("give at least"));
    }

    /// The file streamed is the bytes of the whole document made into one `Value` and written,
    /// as it was made before: keys sorted at every level, studies by name, odd numbers alike.
    #[test]
    fn results_json_is_the_bytes_of_its_value() {
        let summaries = [
            summary("zeta", &[1.5, 2.25, -0.0, 1e300, 3.0], &[1.0, 2.0, 0.5, 7.0, 3.0]),
            summary("alpha", &[4.0, f64::NAN, 5e-324], &[1.0, 2.0, 3.0]),
            summary("mu", &[4.0, 1.0, 2.0], &[1.0, f64::INFINITY, 3.0]),
        ];
        let streamed = |robustness: Option<&Robustness>| {
            let mut bytes = Vec::new();
            write_json(&summaries, robustness, &mut bytes).unwrap();
            String::from_utf8(bytes).unwrap()
        };
        let as_value = |robustness: Option<&Robustness>| {
            let document: std::collections::BTreeMap<&str, &StudySummary> =
                summaries.iter().map(|summary| (summary.name.as_str(), summary)).collect();
            let mut results = serde_json::json!({ "format": "subsume-results", "version": 1, "studies": document });
            if let Some(table) = robustness {
                results["robustness"] = serde_json::to_value(table).unwrap();
            }
            serde_json::to_string_pretty(&results).unwrap() + "\n"
        };
        assert_eq!(streamed(None), as_value(None));
        let table = Robustness { readings: Vec::new(), rows: Vec::new(), fits: Vec::new() };
        assert_eq!(streamed(Some(&table)), as_value(Some(&table)));
        assert!(streamed(None).find("\"alpha\"") < streamed(None).find("\"zeta\""));
    }
}
