//! Plots as SVG, fit for a paper: learning curves with their 95% bands, and bar charts grouped
//! by world with 95% whiskers. Every axis has numbered ticks and a label with its unit; series
//! take Okabe and Ito's colour-blind-safe palette and, past its eight colours, a dash pattern
//! (curves) or hatching (bars), so no two look alike; a caption line says what bands and
//! whiskers are. Text is 13 to 17 pixels of a 720-pixel-wide figure: 8 to 10 points when the
//! figure is printed 6.5 inches wide.

use crate::pictures::palette::{colour, dash, escape, OKABE_ITO};
use crate::study::stats::Estimate;
use crate::study::write::format_number;
use std::fmt::Write;

const WIDTH: f64 = 720.0;
const LEFT: f64 = 78.0;
const TOP: f64 = 44.0;
const FONT: &str = r#"font-family="DejaVu Sans, sans-serif""#;

/// How one curve is drawn.
#[derive(Debug, Clone)]
pub struct LineStyle {
    pub colour: &'static str,
    /// An SVG dash pattern; empty for solid.
    pub dash: &'static str,
}

impl LineStyle {
    /// The style of series `index` of a figure: its own colour, then dashes past the palette.
    pub fn nth(index: usize) -> LineStyle {
        LineStyle { colour: colour(index), dash: dash(index) }
    }
}

/// One learning curve: its label, its points (mean and 95% interval, `None` where undefined)
/// and its style.
pub struct CurveSeries {
    pub label: String,
    pub points: Vec<Option<Estimate>>,
    pub style: LineStyle,
}

/// One bar: the group it belongs to (a world), its series (what it shows in that group) and
/// its estimate.
pub struct Bar {
    pub group: String,
    pub series: String,
    pub estimate: Estimate,
}

struct Frame {
    height: f64,
    right: f64,
    bottom: f64,
}

impl Frame {
    fn plot_right(&self) -> f64 {
        WIDTH - self.right
    }
    fn plot_bottom(&self) -> f64 {
        self.height - self.bottom
    }
}

fn header(out: &mut String, frame: &Frame, title: &str) {
    let height = frame.height;
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" class="figure">"#
    );
    let _ = writeln!(out, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(
        out,
        r##"<text x="12" y="24" {FONT} font-size="17" fill="#111" class="title">{}</text>"##,
        escape(title)
    );
}

fn caption(out: &mut String, frame: &Frame, text: &str) {
    let _ = writeln!(
        out,
        r##"<text x="12" y="{:.1}" {FONT} font-size="12" fill="#444" class="caption">{}</text>"##,
        frame.height - 8.0,
        escape(text)
    );
}

/// The spacing of about five round ticks over `[low, high]`.
fn tick_step(low: f64, high: f64) -> f64 {
    let raw = (high - low).max(1e-9) / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * magnitude).find(|step| *step >= raw).unwrap_or(raw)
}

/// `[low, high]` widened to whole ticks, so that the axis ends on a numbered tick.
fn nice_range(low: f64, high: f64) -> (f64, f64) {
    let step = tick_step(low, high);
    ((low / step + 1e-9).floor() * step, (high / step - 1e-9).ceil() * step)
}

/// A tick's number with as many decimals as its spacing needs (`0`, `2.5`, `0.25`).
fn tick_text(value: f64, step: f64) -> String {
    let decimals = (0..=6)
        .find(|decimals| {
            let scaled = step * 10f64.powi(*decimals);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(6) as usize;
    let text = format!("{value:.decimals$}");
    if text.starts_with('-') && text.trim_start_matches(['-', '0', '.']).is_empty() {
        text[1..].to_string()
    } else {
        text
    }
}

/// Round tick values covering `[low, high]`, about five of them.
pub fn ticks(low: f64, high: f64) -> Vec<f64> {
    let step = tick_step(low, high);
    let mut tick = (low / step).ceil() * step;
    let mut ticks = Vec::new();
    while tick <= high + step * 1e-9 {
        ticks.push(if tick.abs() < step * 1e-9 { 0.0 } else { tick });
        tick += step;
    }
    ticks
}

/// The frame, the y axis with its ticks and label, and the x axis label.
fn y_axis(out: &mut String, frame: &Frame, y_label: &str, (low, high): (f64, f64), y: &dyn Fn(f64) -> f64) {
    let (right, bottom) = (frame.plot_right(), frame.plot_bottom());
    let _ = writeln!(
        out,
        r##"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="none" stroke="#444" class="frame"/>"##,
        right - LEFT,
        bottom - TOP
    );
    let _ = writeln!(out, r#"<g class="y-ticks">"#);
    let step = tick_step(low, high);
    for tick in ticks(low, high) {
        let _ =
            writeln!(out, r##"<line x1="{LEFT}" x2="{right}" y1="{0:.1}" y2="{0:.1}" stroke="#e6e6e6"/>"##, y(tick));
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{:.1}" {FONT} font-size="13" text-anchor="end" fill="#222">{}</text>"##,
            LEFT - 6.0,
            y(tick) + 4.5,
            tick_text(tick, step)
        );
    }
    let _ = writeln!(out, "</g>");
    let middle = (TOP + bottom) / 2.0;
    let _ = writeln!(
        out,
        r##"<text x="18" y="{middle:.1}" {FONT} font-size="14" text-anchor="middle" fill="#222" transform="rotate(-90 18 {middle:.1})" class="y-label">{}</text>"##,
        escape(y_label)
    );
}

/// A label broken at spaces into lines of at most `width` characters.
fn wrapped(label: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in label.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// Legend entries down the right of the plot, long labels on several lines.
fn legend(out: &mut String, x: f64, entries: &[(String, String)]) {
    let mut y = TOP + 10.0;
    for (swatch, label) in entries {
        let lines = wrapped(label, 22);
        let spans: String = lines
            .iter()
            .enumerate()
            .map(|(index, line)| {
                format!(r#"<tspan x="30" dy="{}">{}</tspan>"#, if index == 0 { 4.5 } else { 15.0 }, escape(line))
            })
            .collect();
        let _ = writeln!(
            out,
            r##"<g class="legend-entry" transform="translate({x:.1},{y:.1})">{swatch}<text {FONT} font-size="13" fill="#222">{spans}</text></g>"##
        );
        y += 8.0 + 15.0 * lines.len().max(1) as f64;
    }
}

/// The value range of every finite number, widened when flat; `fallback` when there is none.
fn range_of(values: impl Iterator<Item = f64>, fallback: (f64, f64)) -> (f64, f64) {
    let (low, high) = values
        .filter(|value| value.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), value| (low.min(value), high.max(value)));
    match (low.is_finite(), high - low < 1e-9) {
        (false, _) => fallback,
        (true, true) => (low - 0.5, high + 0.5),
        (true, false) => (low, high),
    }
}

/// One line per series with its 95% band; `every` moves between points.
pub fn learning_curves(title: &str, y_label: &str, series: &[CurveSeries], every: f64) -> String {
    let frame = Frame { height: 420.0, right: 210.0, bottom: 78.0 };
    let mut out = String::new();
    header(&mut out, &frame, title);
    let values = series.iter().flat_map(|one| one.points.iter().flatten().flat_map(|e| [e.ci95[0], e.ci95[1], e.mean]));
    let (low, high) = range_of(values, (0.0, 1.0));
    let (low, high) = nice_range(low, high);
    let points = series.iter().map(|one| one.points.len()).max().unwrap_or(1).max(1);
    let (right, bottom) = (frame.plot_right(), frame.plot_bottom());
    let last_move = points as f64 * every;
    let x = |moves: f64| LEFT + moves / last_move * (right - LEFT);
    let y = |value: f64| bottom - (value - low) / (high - low) * (bottom - TOP);
    y_axis(&mut out, &frame, y_label, (low, high), &y);
    let _ = writeln!(out, r#"<g class="x-ticks">"#);
    let x_step = tick_step(0.0, last_move);
    for tick in ticks(0.0, last_move) {
        let _ = writeln!(
            out,
            r##"<line x1="{0:.1}" x2="{0:.1}" y1="{bottom}" y2="{1:.1}" stroke="#444"/>"##,
            x(tick),
            bottom + 5.0
        );
        let _ = writeln!(
            out,
            r##"<text x="{:.1}" y="{:.1}" {FONT} font-size="13" text-anchor="middle" fill="#222">{}</text>"##,
            x(tick),
            bottom + 20.0,
            tick_text(tick, x_step)
        );
    }
    let _ = writeln!(out, "</g>");
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="{:.1}" {FONT} font-size="14" text-anchor="middle" fill="#222" class="x-label">moves (all trials, in order)</text>"##,
        (LEFT + right) / 2.0,
        bottom + 42.0
    );
    for one in series {
        // Point i covers the moves up to (i + 1) x every.
        let defined: Vec<(f64, &Estimate)> = one
            .points
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.as_ref().filter(|e| e.mean.is_finite()).map(|e| ((i as f64 + 1.0) * every, e)))
            .collect();
        let banded: Vec<&(f64, &Estimate)> =
            defined.iter().filter(|(_, e)| e.ci95[0].is_finite() && e.ci95[1].is_finite()).collect();
        if banded.len() > 1 {
            let upper: Vec<String> = banded.iter().map(|(m, e)| format!("{:.1},{:.1}", x(*m), y(e.ci95[1]))).collect();
            let lower: Vec<String> =
                banded.iter().rev().map(|(m, e)| format!("{:.1},{:.1}", x(*m), y(e.ci95[0]))).collect();
            let _ = writeln!(
                out,
                r#"<polygon class="band" points="{} {}" fill="{}" fill-opacity="0.13" stroke="none"/>"#,
                upper.join(" "),
                lower.join(" "),
                one.style.colour
            );
        }
        if defined.is_empty() {
            continue;
        }
        let line: Vec<String> = defined.iter().map(|(m, e)| format!("{:.1},{:.1}", x(*m), y(e.mean))).collect();
        let _ = writeln!(
            out,
            r#"<polyline class="series" points="{}" fill="none" stroke="{}" stroke-width="2.2" stroke-dasharray="{}"/>"#,
            line.join(" "),
            one.style.colour,
            one.style.dash
        );
    }
    let entries: Vec<(String, String)> = series
        .iter()
        .map(|one| {
            let swatch = format!(
                r#"<line x1="0" y1="0" x2="24" y2="0" stroke="{}" stroke-width="3" stroke-dasharray="{}"/>"#,
                one.style.colour, one.style.dash
            );
            (swatch, one.label.clone())
        })
        .collect();
    legend(&mut out, right + 14.0, &entries);
    caption(&mut out, &frame, "Lines: mean over seeds. Bands: 95% confidence interval of the mean.");
    out.push_str("</svg>\n");
    out
}

/// The fill of bar series `index`: a colour, hatched once the palette is used up.
fn bar_fill(index: usize) -> String {
    if index < OKABE_ITO.len() {
        colour(index).to_string()
    } else {
        format!("url(#hatch-{index})")
    }
}

fn hatch_pattern(index: usize) -> String {
    let angle = [45, -45, 0, 90][(index / OKABE_ITO.len()) % 4];
    format!(
        r##"<pattern id="hatch-{index}" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate({angle})"><rect width="6" height="6" fill="#ffffff"/><rect width="3" height="6" fill="{}"/></pattern>"##,
        colour(index)
    )
}

/// Bars grouped by world: one slot per series in each group, the same series in the same
/// colour in every group, with 95% whiskers.
pub fn bar_chart(title: &str, y_label: &str, bars: &[Bar]) -> String {
    let mut groups: Vec<&str> = Vec::new();
    let mut series: Vec<&str> = Vec::new();
    for bar in bars {
        if !groups.contains(&bar.group.as_str()) {
            groups.push(&bar.group);
        }
        if !series.contains(&bar.series.as_str()) {
            series.push(&bar.series);
        }
    }
    let frame = Frame { height: 420.0 + 0.0f64.max(series.len() as f64 - 12.0) * 22.0, right: 230.0, bottom: 70.0 };
    let mut out = String::new();
    header(&mut out, &frame, title);
    let patterns: Vec<String> = (OKABE_ITO.len()..series.len()).map(hatch_pattern).collect();
    if !patterns.is_empty() {
        let _ = writeln!(out, "<defs>{}</defs>", patterns.join(""));
    }
    let values = bars.iter().flat_map(|bar| [bar.estimate.ci95[0], bar.estimate.ci95[1], bar.estimate.mean, 0.0]);
    let (low, high) = range_of(values, (0.0, 1.0));
    let (low, high) = nice_range(low, high);
    let (right, bottom) = (frame.plot_right(), frame.plot_bottom());
    let y = |value: f64| bottom - (value - low) / (high - low) * (bottom - TOP);
    y_axis(&mut out, &frame, y_label, (low, high), &y);
    let group_width = (right - LEFT) / groups.len().max(1) as f64;
    for (group_index, group) in groups.iter().enumerate() {
        let in_group: Vec<&Bar> = bars.iter().filter(|bar| bar.group == *group).collect();
        let slot = group_width * 0.8 / in_group.len().max(1) as f64;
        let start = LEFT + group_width * group_index as f64 + group_width * 0.1;
        for (slot_index, bar) in in_group.iter().enumerate() {
            let series_index = series.iter().position(|name| *name == bar.series).unwrap_or(0);
            let (left, width) = (start + slot * slot_index as f64 + slot * 0.08, slot * 0.84);
            let mean = if bar.estimate.mean.is_finite() { bar.estimate.mean } else { 0.0 };
            let (top, base) = (y(mean.max(0.0)), y(mean.min(0.0)));
            let _ = writeln!(
                out,
                r##"<rect class="bar" x="{left:.1}" y="{top:.1}" width="{width:.1}" height="{:.1}" fill="{}" stroke="#222" stroke-width="0.6"><title>{}, {}: {}</title></rect>"##,
                (base - top).max(0.5),
                bar_fill(series_index),
                escape(&bar.series),
                escape(group),
                format_number(bar.estimate.mean)
            );
            if bar.estimate.ci95.iter().all(|value| value.is_finite()) {
                let middle = left + width / 2.0;
                let (whisker_low, whisker_high) = (y(bar.estimate.ci95[0]), y(bar.estimate.ci95[1]));
                let _ = writeln!(
                    out,
                    r##"<g class="whisker" stroke="#111" stroke-width="1.5"><line x1="{middle:.1}" x2="{middle:.1}" y1="{whisker_low:.1}" y2="{whisker_high:.1}"/><line x1="{:.1}" x2="{:.1}" y1="{whisker_low:.1}" y2="{whisker_low:.1}"/><line x1="{:.1}" x2="{:.1}" y1="{whisker_high:.1}" y2="{whisker_high:.1}"/></g>"##,
                    middle - 4.0,
                    middle + 4.0,
                    middle - 4.0,
                    middle + 4.0
                );
            }
        }
        let _ = writeln!(
            out,
            r##"<text class="group" x="{:.1}" y="{:.1}" {FONT} font-size="14" text-anchor="middle" fill="#222">{}</text>"##,
            start + group_width * 0.4,
            bottom + 20.0,
            escape(group)
        );
    }
    let entries: Vec<(String, String)> = series
        .iter()
        .enumerate()
        .map(|(index, name)| {
            let swatch = format!(
                r##"<rect x="2" y="-7" width="20" height="14" fill="{}" stroke="#222" stroke-width="0.6"/>"##,
                bar_fill(index)
            );
            (swatch, name.to_string())
        })
        .collect();
    legend(&mut out, right + 14.0, &entries);
    caption(&mut out, &frame, "Bars: mean over seeds. Whiskers: 95% CI of the mean (t; bootstrap if bounded).");
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::stats::IntervalMethod;

    fn estimate(mean: f64) -> Estimate {
        Estimate { mean, ci95: [mean - 1.0, mean + 1.0], n: 10, method: IntervalMethod::StudentT }
    }

    #[test]
    fn ticks_are_round_cover_the_range_and_read_plainly() {
        assert_eq!(ticks(0.0, 2000.0), vec![0.0, 500.0, 1000.0, 1500.0, 2000.0]);
        assert_eq!(ticks(-0.3, 0.9), vec![-0.25, 0.0, 0.25, 0.5, 0.75]);
        assert_eq!(nice_range(0.0, 5800.0), (0.0, 6000.0));
        assert_eq!(tick_text(0.0, 1000.0), "0");
        assert_eq!(tick_text(2.5, 2.5), "2.5");
        assert_eq!(tick_text(0.25, 0.25), "0.25");
        assert_eq!(tick_text(-0.0, 0.2), "0.0");
        assert_eq!(tick_text(0.4, 0.2), "0.4");
    }

    #[test]
    fn a_curve_figure_has_numbered_axes_a_legend_and_a_caption_and_no_nan() {
        let mut points: Vec<Option<Estimate>> = (0..10).map(|i| Some(estimate(f64::from(i)))).collect();
        // A point from one seed has no interval: its line is drawn, its band is not.
        points[3] = Some(Estimate { mean: 3.0, ci95: [f64::NAN, f64::NAN], n: 1, method: IntervalMethod::StudentT });
        points[4] = None;
        let series: Vec<CurveSeries> = (0..10)
            .map(|index| CurveSeries {
                label: format!("s{index}"),
                points: points.clone(),
                style: LineStyle::nth(index),
            })
            .collect();
        let svg = learning_curves("t", "reward", &series, 100.0);
        assert!(!svg.contains("NaN"), "NaN in the drawing");
        assert!(svg.contains(">1000</text>"), "the x axis is numbered to the last move");
        assert!(svg.contains("moves (all trials, in order)"));
        assert_eq!(svg.matches("class=\"legend-entry\"").count(), 10);
        assert!(svg.contains("Bands: 95% confidence interval of the mean"));
        // Past eight colours, lines are dashed: series 8 and 9 differ from 0 and 1.
        assert!(svg.contains(r##"stroke="#0072B2" stroke-width="2.2" stroke-dasharray="""##));
        assert!(svg.contains(r##"stroke="#0072B2" stroke-width="2.2" stroke-dasharray="6 3""##));
    }

    #[test]
    fn bars_are_grouped_by_world_and_hatched_past_the_palette() {
        let mut bars = Vec::new();
        for world in ["original", "cluttered", "sparse"] {
            for series in ["3 behaviors", "6 behaviors"] {
                bars.push(Bar { group: world.into(), series: series.into(), estimate: estimate(5.0) });
            }
        }
        let svg = bar_chart("t", "distance (ft)", &bars);
        assert_eq!(svg.matches("class=\"group\"").count(), 3);
        assert_eq!(svg.matches("class=\"legend-entry\"").count(), 2, "one legend entry per series, not per bar");
        assert_eq!(svg.matches("class=\"whisker\"").count(), 6);
        assert!(svg.contains("Whiskers: 95% CI of the mean"));
        let many: Vec<Bar> = (0..10)
            .map(|index| Bar { group: "w".into(), series: format!("s{index}"), estimate: estimate(1.0) })
            .collect();
        let svg = bar_chart("t", "y", &many);
        assert!(svg.contains("url(#hatch-8)") && svg.contains("<pattern id=\"hatch-9\""));
    }
}
