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

/// A label's box on the picture: left, top, right, bottom.
type LabelBox = [f64; 4];

/// The box a label of `text` at font size `size` takes, centred on `(x, y)` (its baseline a
/// third of the size below the centre). Widths are DejaVu Sans' widest common glyphs (0.62 of
/// the size a character), so the estimate errs large.
fn label_box(x: f64, y: f64, text: &str, size: f64) -> LabelBox {
    let half = 0.31 * size * text.chars().count() as f64 + 2.0;
    [x - half, y - 0.65 * size, x + half, y + 0.45 * size]
}

fn boxes_meet(a: &LabelBox, b: &LabelBox) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

fn box_meets_circle(label: &LabelBox, (x, y): (f64, f64), radius: f64) -> bool {
    let nearest_x = x.clamp(label[0], label[2]);
    let nearest_y = y.clamp(label[1], label[3]);
    (nearest_x - x).powi(2) + (nearest_y - y).powi(2) < radius * radius
}

/// The point at `t` of a quadratic Bezier curve.
fn quadratic(start: (f64, f64), control: (f64, f64), end: (f64, f64), t: f64) -> (f64, f64) {
    let u = 1.0 - t;
    (
        u * u * start.0 + 2.0 * u * t * control.0 + t * t * end.0,
        u * u * start.1 + 2.0 * u * t * control.1 + t * t * end.1,
    )
}

/// The FSM: states around a circle, `from any` in the middle, one arrow per rule (a loop for a
/// rule that stays in its state), each labelled with the plan's rule number and its condition
/// at the first place along or beside its arrow where the label meets no other label and no
/// state. Every label's box is written as `data-box`, which the tests check.
fn fsm_svg(
    start: usize,
    rules: &[subsume_runtime::run::trace::RuleSketch],
    behaviors: &[String],
    title: &str,
) -> String {
    let count = behaviors.len().max(1);
    // Room around the circle for a loop (and its label) on any state, below the two header lines.
    let (center_x, center_y, radius) = (370.0, 380.0, 210.0);
    let (width, height) = (740.0, 710.0);
    let place = |state: usize| {
        let angle = -std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * state as f64 / count as f64;
        (center_x + radius * angle.cos(), center_y + radius * angle.sin())
    };
    let node_radius = 34.0;
    let label_size = 10.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" class="wiring">"#
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(svg, r##"<text x="16" y="20" {FONT} font-size="14" fill="#222">{}</text>"##, escape(title));
    let _ = writeln!(
        svg,
        r##"<text x="16" y="36" {FONT} font-size="11" fill="#555">finite-state machine: rules numbered as in the plan (file order, from 0); double border: start</text>"##
    );
    let _ = writeln!(
        svg,
        r##"<defs><marker id="fsm-arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#444"/></marker></defs>"##
    );
    let states: Vec<(f64, f64)> = (0..behaviors.len()).map(place).collect();
    let mut placed: Vec<LabelBox> = Vec::new();
    if rules.iter().any(|rule| rule.from.is_none()) {
        placed.push(label_box(center_x, center_y, "from any", 12.0));
    }
    for (position, rule) in rules.iter().enumerate() {
        let number = rule.number.unwrap_or(position);
        let short: String = if rule.label.chars().count() > 22 {
            format!("{}…", rule.label.chars().take(21).collect::<String>())
        } else {
            rule.label.clone()
        };
        let text = format!("{number}. {short}");
        let (tx, ty) = place(rule.to);
        let (path, candidates): (String, Vec<(f64, f64)>) = if rule.from == Some(rule.to) {
            // A loop on the outer side of the state, its label beyond it.
            let (ox, oy) = (tx - center_x, ty - center_y);
            let length = (ox * ox + oy * oy).sqrt().max(1.0);
            let (ux, uy) = (ox / length, oy / length);
            let (px, py) = (-uy, ux);
            let at = |along: f64, side: f64| (tx + ux * along + px * side, ty + uy * along + py * side);
            let (s, e) = (at(node_radius * 0.8, -node_radius * 0.6), at(node_radius * 0.8, node_radius * 0.6));
            let (c1, c2) = (at(node_radius * 2.6, -node_radius * 1.2), at(node_radius * 2.6, node_radius * 1.2));
            let path = format!(
                "M{:.1},{:.1} C{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}",
                s.0, s.1, c1.0, c1.1, c2.0, c2.1, e.0, e.1
            );
            let candidates = [2.5, 3.0, 3.5, 4.0]
                .iter()
                .flat_map(|along| [0.0, -1.5, 1.5].map(|side| at(node_radius * along, node_radius * side)))
                .collect();
            (path, candidates)
        } else {
            let (fx, fy) = rule.from.map_or((center_x, center_y), place);
            let (dx, dy) = (tx - fx, ty - fy);
            let length = (dx * dx + dy * dy).sqrt().max(1.0);
            let (ux, uy) = (dx / length, dy / length);
            // Bent to the left of its direction, so that A->B and B->A do not overlap.
            let (bend_x, bend_y) = (-uy * 28.0, ux * 28.0);
            let from_gap = if rule.from.is_some() { node_radius } else { 18.0 };
            let s = (fx + ux * from_gap + bend_x * 0.3, fy + uy * from_gap + bend_y * 0.3);
            let e = (tx - ux * node_radius + bend_x * 0.3, ty - uy * node_radius + bend_y * 0.3);
            let c = ((s.0 + e.0) / 2.0 + bend_x, (s.1 + e.1) / 2.0 + bend_y);
            let path = format!("M{:.1},{:.1} Q{:.1},{:.1} {:.1},{:.1}", s.0, s.1, c.0, c.1, e.0, e.1);
            // Along the arrow first, then beside it on its outer side, then on the inner one.
            let mut candidates = Vec::new();
            for offset in [0.0, 14.0, -14.0, 28.0, -28.0] {
                for t in [0.5, 0.4, 0.6, 0.3, 0.7, 0.2, 0.8] {
                    let (x, y) = quadratic(s, c, e, t);
                    candidates.push((x - uy * offset, y + ux * offset));
                }
            }
            (path, candidates)
        };
        let fits = |(x, y): (f64, f64)| {
            let candidate = label_box(x, y, &text, label_size);
            candidate[0] >= 0.0
                && candidate[2] <= width
                && candidate[1] >= 44.0
                && candidate[3] <= height
                && !placed.iter().any(|other| boxes_meet(&candidate, other))
                && !states.iter().any(|state| box_meets_circle(&candidate, *state, node_radius + 2.0))
        };
        let (x, y) = candidates.iter().copied().find(|candidate| fits(*candidate)).unwrap_or(candidates[0]);
        let chosen = label_box(x, y, &text, label_size);
        placed.push(chosen);
        let _ = writeln!(
            svg,
            r##"<path class="rule" data-rule="{number}" d="{path}" fill="none" stroke="#444" stroke-width="1.3" marker-end="url(#fsm-arrow)"><title>{}</title></path>"##,
            escape(&hover(rule))
        );
        let _ = writeln!(
            svg,
            r##"<text class="rule-label" data-rule="{number}" data-box="{:.1} {:.1} {:.1} {:.1}" x="{x:.1}" y="{:.1}" {FONT} font-size="{label_size}" text-anchor="middle" fill="#333"><title>{}</title>{}</text>"##,
            chosen[0],
            chosen[1],
            chosen[2],
            chosen[3],
            y + label_size / 3.0,
            escape(&hover(rule)),
            escape(&text)
        );
    }
    if rules.iter().any(|rule| rule.from.is_none()) {
        let _ = writeln!(
            svg,
            r##"<text x="{center_x}" y="{:.1}" {FONT} font-size="12" font-style="italic" text-anchor="middle" fill="#555">from any</text>"##,
            center_y + 4.0
        );
    }
    for (state, (x, y)) in states.iter().enumerate() {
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
