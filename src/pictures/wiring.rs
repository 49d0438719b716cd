//! An architecture's wiring as SVG, drawn without Graphviz: the suppressor network as
//! [Brooks]'s figures draw it (behaviors stacked by priority, each higher one's output entering
//! a suppressor on the line below it), or the FSM as states around a circle with one labelled
//! arrow per rule. Every behavior is a `<g class="behavior" data-behavior="i">`, so that a
//! replay can light the one in control.

use crate::pictures::palette::escape;
use std::fmt::Write;
use subsume_runtime::run::trace::WiringSketch;

const FONT: &str = r#"font-family="DejaVu Sans, sans-serif""#;

/// The wiring of `behaviors` (their names, in plan order) as a standalone SVG picture.
pub fn wiring_svg(sketch: &WiringSketch, behaviors: &[String], title: &str) -> String {
    match sketch {
        WiringSketch::Subsumption { priority } => subsumption_svg(priority, behaviors, title),
        WiringSketch::Fsm { start, rules } => fsm_svg(*start, rules, behaviors, title),
    }
}

fn name(behaviors: &[String], index: usize) -> &str {
    behaviors.get(index).map_or("?", String::as_str)
}

fn subsumption_svg(priority: &[usize], behaviors: &[String], title: &str) -> String {
    let rows = priority.len().max(1);
    let box_width = 12.0 + 8.0 * priority.iter().map(|b| name(behaviors, *b).len()).max().unwrap_or(4).max(6) as f64;
    let (left, top, row_height) = (16.0, 44.0, 56.0);
    let bus_y = top + rows as f64 * row_height;
    let suppressor_x = |rank: usize| left + box_width + 40.0 + 56.0 * (rows - 1 - rank) as f64;
    let motor_x = suppressor_x(0) + 70.0;
    let width = motor_x + 70.0;
    let height = bus_y + 36.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" class="wiring">"#
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(svg, r##"<text x="{left}" y="20" {FONT} font-size="14" fill="#222">{}</text>"##, escape(title));
    let _ = writeln!(
        svg,
        r##"<text x="{left}" y="36" {FONT} font-size="11" fill="#555">subsumption: higher rows suppress lower ones (S)</text>"##
    );
    let _ = writeln!(
        svg,
        r##"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#333"/></marker></defs>"##
    );
    // The lowest priority drives the bus; every higher one enters a suppressor on it.
    for (rank, behavior) in priority.iter().enumerate() {
        let row_y = top + rank as f64 * row_height + 8.0;
        let middle = row_y + 16.0;
        let _ = writeln!(
            svg,
            r##"<g class="behavior" data-behavior="{behavior}"><rect x="{left}" y="{row_y}" width="{box_width:.0}" height="32" rx="4" fill="#f2f2f2" stroke="#333"/><text x="{:.1}" y="{:.1}" {FONT} font-size="13" text-anchor="middle" fill="#111">{}</text></g>"##,
            left + box_width / 2.0,
            middle + 4.5,
            escape(name(behaviors, *behavior))
        );
        let out_x = left + box_width;
        if rank + 1 == rows {
            let _ = writeln!(
                svg,
                r##"<polyline points="{out_x:.1},{middle:.1} {:.1},{middle:.1} {:.1},{bus_y:.1} {:.1},{bus_y:.1}" fill="none" stroke="#333" stroke-width="1.5" marker-end="url(#arrow)"/>"##,
                out_x + 16.0,
                out_x + 16.0,
                motor_x - 24.0
            );
        } else {
            let sx = suppressor_x(rank);
            let _ = writeln!(
                svg,
                r##"<polyline points="{out_x:.1},{middle:.1} {sx:.1},{middle:.1} {sx:.1},{:.1}" fill="none" stroke="#333" stroke-width="1.5" marker-end="url(#arrow)"/>"##,
                bus_y - 12.0
            );
            let _ = writeln!(
                svg,
                r##"<circle cx="{sx:.1}" cy="{bus_y:.1}" r="11" fill="#ffffff" stroke="#333" stroke-width="1.5"/><text x="{sx:.1}" y="{:.1}" {FONT} font-size="12" text-anchor="middle" fill="#111">S</text>"##,
                bus_y + 4.0
            );
        }
    }
    let _ = writeln!(
        svg,
        r##"<rect x="{:.1}" y="{:.1}" width="48" height="24" rx="12" fill="#e8eef8" stroke="#333"/><text x="{:.1}" y="{:.1}" {FONT} font-size="12" text-anchor="middle" fill="#111">motor</text>"##,
        motor_x - 24.0,
        bus_y - 12.0,
        motor_x,
        bus_y + 4.0
    );
    svg.push_str("</svg>\n");
    svg
}

/// What hovering over a rule shows: its condition as written and, when `let`s shorten it,
/// what it expands to.
fn hover(rule: &subsume_runtime::run::trace::RuleSketch) -> String {
    if rule.expansion.is_empty() || rule.expansion == rule.label {
        rule.label.clone()
    } else {
        format!("{} = {}", rule.label, rule.expansion)
    }
}

fn fsm_svg(
    start: usize,
    rules: &[subsume_runtime::run::trace::RuleSketch],
    behaviors: &[String],
    title: &str,
) -> String {
    let count = behaviors.len().max(1);
    let (center_x, center_y, radius) = (330.0, 300.0, 210.0);
    let (width, height) = (660.0, 560.0);
    let place = |state: usize| {
        let angle = -std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * state as f64 / count as f64;
        (center_x + radius * angle.cos(), center_y + radius * angle.sin())
    };
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" class="wiring">"#
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(svg, r##"<text x="16" y="20" {FONT} font-size="14" fill="#222">{}</text>"##, escape(title));
    let _ = writeln!(
        svg,
        r##"<text x="16" y="36" {FONT} font-size="11" fill="#555">finite-state machine: rules numbered in the order they are tried; double border: start</text>"##
    );
    let _ = writeln!(
        svg,
        r##"<defs><marker id="fsm-arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#444"/></marker></defs>"##
    );
    let node_radius = 34.0;
    for (number, rule) in rules.iter().enumerate() {
        let (tx, ty) = place(rule.to);
        let (fx, fy) = match rule.from {
            Some(from) => place(from),
            None => (center_x, center_y),
        };
        let (dx, dy) = (tx - fx, ty - fy);
        let length = (dx * dx + dy * dy).sqrt().max(1.0);
        let (ux, uy) = (dx / length, dy / length);
        // Bent to the left of its direction, so that A->B and B->A do not overlap.
        let (bend_x, bend_y) = (-uy * 28.0, ux * 28.0);
        let from_gap = if rule.from.is_some() { node_radius } else { 18.0 };
        let (sx, sy) = (fx + ux * from_gap + bend_x * 0.3, fy + uy * from_gap + bend_y * 0.3);
        let (ex, ey) = (tx - ux * node_radius + bend_x * 0.3, ty - uy * node_radius + bend_y * 0.3);
        let (cx, cy) = ((sx + ex) / 2.0 + bend_x, (sy + ey) / 2.0 + bend_y);
        let _ = writeln!(
            svg,
            r##"<path class="rule" data-rule="{number}" d="M{sx:.1},{sy:.1} Q{cx:.1},{cy:.1} {ex:.1},{ey:.1}" fill="none" stroke="#444" stroke-width="1.3" marker-end="url(#fsm-arrow)"><title>{}</title></path>"##,
            escape(&hover(rule))
        );
        let short: String = if rule.label.chars().count() > 22 {
            format!("{}…", rule.label.chars().take(21).collect::<String>())
        } else {
            rule.label.clone()
        };
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" {FONT} font-size="10" text-anchor="middle" fill="#333"><title>{}</title>{}. {}</text>"##,
            (sx + ex) / 2.0 + bend_x * 0.6,
            (sy + ey) / 2.0 + bend_y * 0.6,
            escape(&hover(rule)),
            number + 1,
            escape(&short)
        );
    }
    if rules.iter().any(|rule| rule.from.is_none()) {
        let _ = writeln!(
            svg,
            r##"<text x="{center_x}" y="{:.1}" {FONT} font-size="12" font-style="italic" text-anchor="middle" fill="#555">from any</text>"##,
            center_y + 4.0
        );
    }
    for state in 0..behaviors.len() {
        let (x, y) = place(state);
        let border = if state == start {
            format!(r##"<circle cx="{x:.1}" cy="{y:.1}" r="{:.1}" fill="none" stroke="#333"/>"##, node_radius + 4.0)
        } else {
            String::new()
        };
        let _ = writeln!(
            svg,
            r##"<g class="behavior" data-behavior="{state}">{border}<circle cx="{x:.1}" cy="{y:.1}" r="{node_radius}" fill="#f2f2f2" stroke="#333" stroke-width="1.5"/><text x="{x:.1}" y="{:.1}" {FONT} font-size="12" text-anchor="middle" fill="#111">{}</text></g>"##,
            y + 4.0,
            escape(name(behaviors, state))
        );
    }
    svg.push_str("</svg>\n");
    svg
}
