//! A floor map as SVG: walls, obstacles, boxes, the start pose with its sonar cones, and, from
//! a trace, the coverage grid, the robot's path coloured by the behavior in control (or by
//! time), the boxes' paths, start and end markers, a legend and a scale bar.

use crate::pictures::palette::{colour, dash, escape};
use std::fmt::Write;
use subsume_runtime::run::trace::{Trace, TrialTrace, NO_BEHAVIOR};
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::world::{StartHeading, World};

/// How a path is coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PathColour {
    /// By the behavior in control of each move.
    Behavior,
    /// From early (dark) to late (light) in the trial.
    Time,
}

/// One trial of a trace, to draw on its world.
pub struct TrialView<'a> {
    pub trace: &'a Trace,
    pub trial: &'a TrialTrace,
    pub colour: PathColour,
}

/// Eight steps of the viridis scale, early to late: perceptually even and colour-blind safe.
const VIRIDIS: [&str; 8] = ["#440154", "#46327e", "#365c8d", "#277f8e", "#1fa187", "#4ac16d", "#a0da39", "#fde725"];

const LEGEND_WIDTH: f32 = 230.0;

/// Pixels per inch are chosen so that the longer side of the arena is about 900 pixels.
pub fn map_svg(world: &World, body: &RobotBody, view: Option<&TrialView>, title: &str) -> String {
    let margin = 14.0f32;
    let top = 30.0f32;
    let scale = 900.0 / world.width.max(world.height);
    let (width, height) =
        (world.width * scale + 2.0 * margin + LEGEND_WIDTH, world.height * scale + 2.0 * margin + top + 34.0);
    // World y points up; SVG y points down.
    let x = |value: f32| margin + value * scale;
    let y = |value: f32| margin + top + (world.height - value) * scale;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.1} {height:.1}" font-family="DejaVu Sans, sans-serif">"#
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(svg, r##"<text x="{margin}" y="22" font-size="16" fill="#222">{}</text>"##, escape(title));
    let _ = writeln!(
        svg,
        r##"<defs><clipPath id="arena"><rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"/></clipPath></defs>"##,
        x(0.0),
        y(world.height),
        world.width * scale,
        world.height * scale
    );
    let _ = writeln!(
        svg,
        r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#f7f5ef" stroke="#333" stroke-width="4"/>"##,
        x(0.0),
        y(world.height),
        world.width * scale,
        world.height * scale
    );
    let _ = writeln!(svg, r#"<g clip-path="url(#arena)">"#);
    if let Some(view) = view {
        let (cell, columns) = (view.trace.coverage_cell_in, view.trace.coverage_columns.max(1));
        let _ = writeln!(svg, r##"<g fill="#cfe8d0" stroke="none">"##);
        // Cells side by side in a row are one rectangle: a tenth of the text of one each.
        let mut cells: Vec<u32> = view.trial.covered_cells.clone();
        cells.sort_unstable();
        cells.dedup();
        let mut index = 0;
        while index < cells.len() {
            let first = cells[index] as usize;
            let (column, row) = (first % columns, first / columns);
            let mut run = 1;
            while index + run < cells.len() && cells[index + run] as usize == first + run && column + run < columns {
                run += 1;
            }
            let (left, bottom) = (column as f32 * cell, row as f32 * cell);
            let _ = writeln!(
                svg,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"/>"#,
                x(left),
                y((bottom + cell).min(world.height)),
                (cell * run as f32).min(world.width - left) * scale,
                cell.min(world.height - bottom) * scale
            );
            index += run;
        }
        let _ = writeln!(svg, "</g>");
    }
    for obstacle in world.obstacles() {
        let _ = writeln!(
            svg,
            r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#8a8f98" stroke="#555" stroke-width="1"/>"##,
            x(obstacle.mins.x),
            y(obstacle.maxs.y),
            (obstacle.maxs.x - obstacle.mins.x) * scale,
            (obstacle.maxs.y - obstacle.mins.y) * scale
        );
    }
    let half = world.box_size / 2.0;
    let draw_box = |svg: &mut String, cx: f32, cy: f32, style: &str| {
        let _ = writeln!(
            svg,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" {style}/>"#,
            x(cx - half),
            y(cy + half),
            world.box_size * scale,
            world.box_size * scale
        );
    };
    let box_start_style = r##"fill="none" stroke="#9a6a2a" stroke-width="1.2" stroke-dasharray="4 2""##;
    let box_end_style = r##"fill="#d9a05b" stroke="#7a4a10" stroke-width="1""##;
    let mut legend: Vec<(String, String)> = Vec::new();
    match view {
        Some(view) => {
            for path in view.trial.box_paths() {
                draw_box(&mut svg, path[0][0], path[0][1], box_start_style);
                if path.len() > 1 {
                    let points: Vec<String> = path.iter().map(|p| format!("{:.2},{:.2}", x(p[0]), y(p[1]))).collect();
                    let _ = writeln!(
                        svg,
                        r##"<polyline points="{}" fill="none" stroke="#7a4a10" stroke-width="2"/>"##,
                        points.join(" ")
                    );
                }
                let last = path[path.len() - 1];
                draw_box(&mut svg, last[0], last[1], box_end_style);
            }
            legend = draw_path(&mut svg, view, &x, &y);
            if let (Some(first), Some(last)) = (view.trial.robot.first(), view.trial.robot.last()) {
                robot_marker(&mut svg, body.radius, (first[0], first[1], Some(first[2])), &x, &y, scale, "#222", false);
                robot_marker(&mut svg, body.radius, (last[0], last[1], Some(last[2])), &x, &y, scale, "#222", true);
            }
        }
        None => {
            for center in &world.box_starts {
                draw_box(&mut svg, center.x, center.y, box_end_style);
            }
            // The start pose with its sonar cones, drawn at the fixed heading or, for a heading
            // drawn per trial, with no heading at all.
            let heading = match world.start_heading {
                StartHeading::Fixed(angle) => Some(angle),
                StartHeading::Random => None,
            };
            let (sx, sy) = (world.start_position.x, world.start_position.y);
            if let Some(start_heading) = heading {
                let range = body.sonar_range();
                for sonar in &body.sonars {
                    let mount = start_heading + sonar.mount;
                    let (ax, ay) = (sx + body.radius * mount.cos(), sy + body.radius * mount.sin());
                    let facing = start_heading + sonar.facing;
                    let mut points = vec![format!("{:.2},{:.2}", x(ax), y(ay))];
                    for step in 0..=8 {
                        let angle = facing - body.cone_half + body.cone_half * 2.0 * step as f32 / 8.0;
                        points.push(format!("{:.2},{:.2}", x(ax + range * angle.cos()), y(ay + range * angle.sin())));
                    }
                    let _ = writeln!(
                        svg,
                        r##"<polygon points="{}" fill="#e0b020" fill-opacity="0.18" stroke="#c09010" stroke-width="0.6"/>"##,
                        points.join(" ")
                    );
                }
            }
            robot_marker(&mut svg, body.radius, (sx, sy, heading), &x, &y, scale, "#222", false);
        }
    }
    let _ = writeln!(svg, "</g>");
    scale_bar(&mut svg, world, scale, margin, height - 14.0);
    // The legend, right of the map.
    let legend_x = world.width * scale + 2.0 * margin + 8.0;
    let mut row = margin + top + 10.0;
    let mut entry = |svg: &mut String, swatch: &str, label: &str| {
        let _ = writeln!(
            svg,
            r##"<g transform="translate({legend_x:.1},{row:.1})">{swatch}<text x="30" y="5" font-size="13" fill="#222">{}</text></g>"##,
            escape(label)
        );
        row += 22.0;
    };
    let start_label = match (view, world.start_heading) {
        (Some(_), _) | (None, StartHeading::Fixed(_)) => "start (heading)",
        (None, StartHeading::Random) => "start (heading drawn per trial)",
    };
    entry(&mut svg, r##"<circle cx="10" cy="0" r="7" fill="#fff" stroke="#222" stroke-width="2"/>"##, start_label);
    if view.is_some() {
        entry(&mut svg, r##"<circle cx="10" cy="0" r="7" fill="#222" stroke="#222" stroke-width="2"/>"##, "end");
        for (colour_and_dash, label) in &legend {
            entry(
                &mut svg,
                &format!(r##"<line x1="0" y1="0" x2="22" y2="0" stroke-width="3" {colour_and_dash}/>"##),
                label,
            );
        }
        entry(
            &mut svg,
            r##"<rect x="2" y="-7" width="14" height="14" fill="none" stroke="#9a6a2a" stroke-dasharray="4 2"/>"##,
            "box at start",
        );
        entry(
            &mut svg,
            r##"<rect x="2" y="-7" width="14" height="14" fill="#d9a05b" stroke="#7a4a10"/>"##,
            "box at end",
        );
        entry(&mut svg, r##"<rect x="2" y="-7" width="14" height="14" fill="#cfe8d0"/>"##, "area covered");
    } else {
        entry(&mut svg, r##"<rect x="2" y="-7" width="14" height="14" fill="#d9a05b" stroke="#7a4a10"/>"##, "box");
    }
    entry(&mut svg, r##"<rect x="2" y="-7" width="14" height="14" fill="#8a8f98" stroke="#555"/>"##, "obstacle");
    svg.push_str("</svg>\n");
    svg
}

/// The robot's path, coloured; returns the legend entries (stroke attributes, label).
fn draw_path(
    svg: &mut String,
    view: &TrialView,
    x: &dyn Fn(f32) -> f32,
    y: &dyn Fn(f32) -> f32,
) -> Vec<(String, String)> {
    let trial = view.trial;
    let moves = trial.moves();
    if moves == 0 {
        return Vec::new();
    }
    let key_of = |index: usize| -> usize {
        match view.colour {
            PathColour::Behavior => {
                let active = trial.active[index];
                if active == NO_BEHAVIOR {
                    view.trace.behaviors.len()
                } else {
                    usize::from(active)
                }
            }
            PathColour::Time => index * VIRIDIS.len() / moves,
        }
    };
    let stroke = |key: usize| -> String {
        match view.colour {
            PathColour::Behavior if key == view.trace.behaviors.len() => r##"stroke="#999999""##.to_string(),
            PathColour::Behavior => {
                let dashes = dash(key);
                let pattern =
                    if dashes.is_empty() { String::new() } else { format!(r#" stroke-dasharray="{dashes}""#) };
                format!(r#"stroke="{}"{pattern}"#, colour(key))
            }
            PathColour::Time => format!(r#"stroke="{}""#, VIRIDIS[key.min(VIRIDIS.len() - 1)]),
        }
    };
    // Consecutive moves with one colour are one polyline; a robot that turns in place for many
    // moves adds no length, so the dwell is marked by a dot sized by its count.
    let mut used: Vec<usize> = Vec::new();
    let mut start = 0;
    while start < moves {
        let key = key_of(start);
        let mut end = start + 1;
        while end < moves && key_of(end) == key {
            end += 1;
        }
        let points: Vec<String> =
            trial.robot[start..=end].iter().map(|pose| format!("{:.2},{:.2}", x(pose[0]), y(pose[1]))).collect();
        let _ = writeln!(
            svg,
            r#"<polyline points="{}" fill="none" {} stroke-width="2" stroke-opacity="0.85" stroke-linejoin="round"/>"#,
            points.join(" "),
            stroke(key)
        );
        if !used.contains(&key) {
            used.push(key);
        }
        start = end;
    }
    let mut dwell_start = 0;
    for index in 1..=trial.robot.len() {
        let same = index < trial.robot.len() && {
            let (a, b) = (trial.robot[dwell_start], trial.robot[index]);
            (a[0] - b[0]).hypot(a[1] - b[1]) < 0.5
        };
        if !same {
            let count = index - dwell_start;
            if count >= 20 {
                let pose = trial.robot[dwell_start];
                let _ = writeln!(
                    svg,
                    r##"<circle cx="{:.2}" cy="{:.2}" r="{:.1}" fill="#D55E00" fill-opacity="0.35" stroke="#D55E00"><title>{count} moves in place</title></circle>"##,
                    x(pose[0]),
                    y(pose[1]),
                    (3.0 + (count as f32).log2()).min(14.0)
                );
            }
            dwell_start = index;
        }
    }
    used.sort_unstable();
    used.into_iter()
        .map(|key| {
            let label = match view.colour {
                PathColour::Behavior => view
                    .trace
                    .behaviors
                    .get(key)
                    .map_or("no behavior (forward)".to_string(), |name| format!("path: {name}")),
                PathColour::Time => {
                    let from = key * moves / VIRIDIS.len();
                    let to = ((key + 1) * moves / VIRIDIS.len()).min(moves);
                    format!("moves {}-{to}", from + 1)
                }
            };
            (stroke(key), label)
        })
        .collect()
}

/// A scale bar of a round length in the world's unit, below the map's left corner.
fn scale_bar(svg: &mut String, world: &World, scale: f32, left: f32, baseline: f32) {
    let unit = world.unit_inches.max(1e-6);
    let target = world.width / unit / 5.0;
    let magnitude = 10f32.powf(target.log10().floor());
    let length =
        [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * magnitude).rfind(|length| *length <= target).unwrap_or(magnitude);
    let pixels = length * unit * scale;
    let _ = writeln!(
        svg,
        r##"<g><line x1="{left:.1}" y1="{baseline:.1}" x2="{:.1}" y2="{baseline:.1}" stroke="#222" stroke-width="3"/><line x1="{left:.1}" y1="{:.1}" x2="{left:.1}" y2="{:.1}" stroke="#222" stroke-width="2"/><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#222" stroke-width="2"/><text x="{:.1}" y="{:.1}" font-size="13" fill="#222">{} {} (arena {} x {} {})</text></g>"##,
        left + pixels,
        baseline - 5.0,
        baseline + 5.0,
        left + pixels,
        baseline - 5.0,
        left + pixels,
        baseline + 5.0,
        left + pixels + 8.0,
        baseline + 4.5,
        number(length),
        world.unit_word,
        number(world.width / unit),
        number(world.height / unit),
        world.unit_word
    );
}

fn number(value: f32) -> String {
    let rounded = (value * 100.0).round() / 100.0;
    if rounded.fract() == 0.0 {
        format!("{rounded:.0}")
    } else {
        format!("{rounded}")
    }
}

/// The robot as a ring with a heading line (none for an unknown heading); `filled` for the end.
#[allow(clippy::too_many_arguments)]
fn robot_marker(
    svg: &mut String,
    radius: f32,
    (cx, cy, heading): (f32, f32, Option<f32>),
    x: &dyn Fn(f32) -> f32,
    y: &dyn Fn(f32) -> f32,
    scale: f32,
    colour: &str,
    filled: bool,
) {
    let fill = if filled { colour } else { "#ffffff" };
    let _ = writeln!(
        svg,
        r##"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{fill}" fill-opacity="0.8" stroke="{colour}" stroke-width="2"/>"##,
        x(cx),
        y(cy),
        radius * scale
    );
    if let Some(heading) = heading {
        let (hx, hy) = (cx + radius * 1.5 * heading.cos(), cy + radius * 1.5 * heading.sin());
        let line = if filled { "#E69F00" } else { colour };
        let _ = writeln!(
            svg,
            r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{line}" stroke-width="2.5"/>"##,
            x(cx),
            y(cy),
            x(hx),
            y(hy)
        );
    }
}
