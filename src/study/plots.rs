//! Plots as SVG: learning curves with their 95% bands, and bar charts with interval whiskers.

use crate::study::stats::Estimate;
use std::fmt::Write;

const PALETTE: &[&str] = &["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf", "#7f7f7f"];
const WIDTH: f64 = 820.0;
const HEIGHT: f64 = 420.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 250.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 50.0;

fn header(out: &mut String, title: &str) {
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}">"#
    );
    let _ = writeln!(out, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(
        out,
        r##"<text x="{LEFT}" y="24" font-family="sans-serif" font-size="15" fill="#222">{}</text>"##,
        escape(title)
    );
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Round tick values covering `[low, high]`.
fn ticks(low: f64, high: f64) -> Vec<f64> {
    let span = (high - low).max(1e-9);
    let raw = span / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * magnitude).find(|step| *step >= raw).unwrap_or(raw);
    let mut tick = (low / step).ceil() * step;
    let mut ticks = Vec::new();
    while tick <= high + 1e-9 {
        ticks.push(if tick.abs() < 1e-12 { 0.0 } else { tick });
        tick += step;
    }
    ticks
}

fn axes(out: &mut String, x_label: &str, y_label: &str, y_low: f64, y_high: f64, y: &dyn Fn(f64) -> f64) {
    let (plot_right, plot_bottom) = (WIDTH - RIGHT, HEIGHT - BOTTOM);
    let _ = writeln!(
        out,
        r##"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="none" stroke="#444"/>"##,
        plot_right - LEFT,
        plot_bottom - TOP
    );
    for tick in ticks(y_low, y_high) {
        let _ = writeln!(
            out,
            r##"<line x1="{LEFT}" x2="{plot_right}" y1="{0:.1}" y2="{0:.1}" stroke="#e5e5e5"/>"##,
            y(tick)
        );
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{:.1}" font-family="sans-serif" font-size="11" text-anchor="end" fill="#333">{}</text>"##,
            LEFT - 6.0,
            y(tick) + 4.0,
            crate::study::write::format_number(tick)
        );
    }
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="12" text-anchor="middle" fill="#333">{}</text>"##,
        (LEFT + plot_right) / 2.0,
        HEIGHT - 12.0,
        escape(x_label)
    );
    let _ = writeln!(
        out,
        r##"<text x="16" y="{:.1}" font-family="sans-serif" font-size="12" text-anchor="middle" fill="#333" transform="rotate(-90 16 {:.1})">{}</text>"##,
        (TOP + plot_bottom) / 2.0,
        (TOP + plot_bottom) / 2.0,
        escape(y_label)
    );
}

fn legend(out: &mut String, labels: &[String]) {
    for (index, label) in labels.iter().enumerate() {
        let y = TOP + 10.0 + index as f64 * 20.0;
        let colour = PALETTE[index % PALETTE.len()];
        let x = WIDTH - RIGHT + 12.0;
        let _ = writeln!(out, r#"<rect x="{x}" y="{}" width="14" height="10" fill="{colour}"/>"#, y - 9.0);
        let _ = writeln!(
            out,
            r##"<text x="{}" y="{y}" font-family="sans-serif" font-size="11" fill="#222">{}</text>"##,
            x + 20.0,
            escape(label)
        );
    }
}

/// One line per series, with its 95% band; `every` moves between points.
pub fn learning_curves(title: &str, y_label: &str, series: &[(String, Vec<Option<Estimate>>)], every: f64) -> String {
    let mut out = String::new();
    header(&mut out, title);
    let values = series.iter().flat_map(|(_, points)| points.iter().flatten().flat_map(|e| [e.ci95[0], e.ci95[1]]));
    let (mut low, mut high) =
        values.fold(
            (f64::INFINITY, f64::NEG_INFINITY),
            |(l, h), v| if v.is_finite() { (l.min(v), h.max(v)) } else { (l, h) },
        );
    if !low.is_finite() {
        (low, high) = (0.0, 1.0);
    }
    if high - low < 1e-9 {
        (low, high) = (low - 0.5, high + 0.5);
    }
    let points = series.iter().map(|(_, points)| points.len()).max().unwrap_or(1).max(2);
    let (plot_right, plot_bottom) = (WIDTH - RIGHT, HEIGHT - BOTTOM);
    let x = |index: usize| LEFT + (index as f64 + 1.0) / points as f64 * (plot_right - LEFT);
    let y = |value: f64| plot_bottom - (value - low) / (high - low) * (plot_bottom - TOP);
    axes(&mut out, &format!("moves (a point every {every:.0})"), y_label, low, high, &y);
    for (index, (_, points)) in series.iter().enumerate() {
        let colour = PALETTE[index % PALETTE.len()];
        let defined: Vec<(usize, &Estimate)> =
            points.iter().enumerate().filter_map(|(i, e)| e.as_ref().map(|e| (i, e))).collect();
        if defined.is_empty() {
            continue;
        }
        let upper: Vec<String> = defined.iter().map(|(i, e)| format!("{:.1},{:.1}", x(*i), y(e.ci95[1]))).collect();
        let lower: Vec<String> =
            defined.iter().rev().map(|(i, e)| format!("{:.1},{:.1}", x(*i), y(e.ci95[0]))).collect();
        let _ = writeln!(
            out,
            r#"<polygon points="{} {}" fill="{colour}" fill-opacity="0.15" stroke="none"/>"#,
            upper.join(" "),
            lower.join(" ")
        );
        let line: Vec<String> = defined.iter().map(|(i, e)| format!("{:.1},{:.1}", x(*i), y(e.mean))).collect();
        let _ =
            writeln!(out, r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#, line.join(" "));
    }
    legend(&mut out, &series.iter().map(|(label, _)| label.clone()).collect::<Vec<_>>());
    out.push_str("</svg>\n");
    out
}

/// One bar per entry with a 95% whisker.
pub fn bar_chart(title: &str, y_label: &str, bars: &[(String, Estimate)]) -> String {
    let mut out = String::new();
    header(&mut out, title);
    let high =
        bars.iter().map(|(_, e)| e.ci95[1].max(e.mean)).filter(|v| v.is_finite()).fold(0.0f64, f64::max).max(1e-9);
    let low = bars.iter().map(|(_, e)| e.ci95[0].min(e.mean)).filter(|v| v.is_finite()).fold(0.0f64, f64::min);
    let (plot_right, plot_bottom) = (WIDTH - RIGHT, HEIGHT - BOTTOM);
    let y = |value: f64| plot_bottom - (value - low) / (high - low) * (plot_bottom - TOP);
    axes(&mut out, "", y_label, low, high, &y);
    let slot = (plot_right - LEFT) / bars.len().max(1) as f64;
    for (index, (_, estimate)) in bars.iter().enumerate() {
        let colour = PALETTE[index % PALETTE.len()];
        let (left, width) = (LEFT + slot * index as f64 + slot * 0.15, slot * 0.7);
        let (top, base) = (y(estimate.mean.max(0.0)), y(estimate.mean.min(0.0)));
        let _ = writeln!(
            out,
            r#"<rect x="{left:.1}" y="{top:.1}" width="{width:.1}" height="{:.1}" fill="{colour}"/>"#,
            (base - top).max(0.5)
        );
        let middle = left + width / 2.0;
        let _ = writeln!(
            out,
            r##"<line x1="{middle:.1}" x2="{middle:.1}" y1="{:.1}" y2="{:.1}" stroke="#111" stroke-width="1.5"/>"##,
            y(estimate.ci95[0]),
            y(estimate.ci95[1])
        );
    }
    legend(&mut out, &bars.iter().map(|(label, _)| label.clone()).collect::<Vec<_>>());
    out.push_str("</svg>\n");
    out
}
