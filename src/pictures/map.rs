//! A floor map as SVG: walls, obstacles, boxes, the start pose with its sonar cones, and, from
//! a trace, the coverage grid, the robot's path and the boxes' paths.

use std::fmt::Write;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::trace::TrialTrace;
use subsume_runtime::sim::world::{StartHeading, World};

/// Pixels per inch are chosen so that the longer side of the arena is about 900 pixels.
pub fn map_svg(world: &World, body: &RobotBody, trial: Option<(&TrialTrace, f32, usize)>, title: &str) -> String {
    let margin = 14.0f32;
    let scale = 900.0 / world.width.max(world.height);
    let (width, height) = (world.width * scale + 2.0 * margin, world.height * scale + 2.0 * margin + 24.0);
    // World y points up; SVG y points down.
    let x = |value: f32| margin + value * scale;
    let y = |value: f32| margin + 24.0 + (world.height - value) * scale;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.1} {height:.1}">"#
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(
        svg,
        r##"<text x="{margin}" y="18" font-family="sans-serif" font-size="14" fill="#222">{}</text>"##,
        escape(title)
    );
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
    if let Some((trial, cell, columns)) = trial {
        let _ = writeln!(svg, r##"<g fill="#bfe3c0" stroke="none">"##);
        for index in &trial.covered_cells {
            let (column, row) = (*index as usize % columns.max(1), *index as usize / columns.max(1));
            let (left, bottom) = (column as f32 * cell, row as f32 * cell);
            let _ = writeln!(
                svg,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"/>"#,
                x(left),
                y((bottom + cell).min(world.height)),
                cell.min(world.width - left) * scale,
                cell.min(world.height - bottom) * scale
            );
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
    match trial {
        Some((trial, _, _)) => {
            for path in &trial.boxes {
                if let Some(first) = path.first() {
                    draw_box(&mut svg, first[0], first[1], r##"fill="none" stroke="#c58a3a" stroke-dasharray="3 2""##);
                }
                if path.len() > 1 {
                    let points: Vec<String> = path.iter().map(|p| format!("{:.2},{:.2}", x(p[0]), y(p[1]))).collect();
                    let _ = writeln!(
                        svg,
                        r##"<polyline points="{}" fill="none" stroke="#c56a00" stroke-width="2"/>"##,
                        points.join(" ")
                    );
                }
                if let Some(last) = path.last() {
                    draw_box(&mut svg, last[0], last[1], r##"fill="#d9a05b" stroke="#7a4a10" stroke-width="1""##);
                }
            }
            if trial.robot.len() > 1 {
                let points: Vec<String> =
                    trial.robot.iter().map(|p| format!("{:.2},{:.2}", x(p[0]), y(p[1]))).collect();
                let _ = writeln!(
                    svg,
                    r##"<polyline points="{}" fill="none" stroke="#1f5fbf" stroke-width="1.5" stroke-opacity="0.8"/>"##,
                    points.join(" ")
                );
            }
            if let Some(last) = trial.robot.last() {
                robot_marker(&mut svg, body, last[0], last[1], last[2], &x, &y, scale, "#1f5fbf");
            }
        }
        None => {
            for center in &world.box_starts {
                draw_box(&mut svg, center.x, center.y, r##"fill="#d9a05b" stroke="#7a4a10" stroke-width="1""##);
            }
        }
    }
    // The start pose with its sonar cones; a random heading is drawn at 0 degrees, dashed.
    let (start_heading, dashed) = match world.start_heading {
        StartHeading::Fixed(angle) => (angle, false),
        StartHeading::Random => (0.0, true),
    };
    let (sx, sy) = (world.start_position.x, world.start_position.y);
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
    robot_marker(&mut svg, body, sx, sy, start_heading, &x, &y, scale, if dashed { "#aa2222" } else { "#222" });
    let _ = writeln!(svg, "</g>");
    if dashed {
        let _ = writeln!(
            svg,
            r##"<text x="{:.2}" y="{:.2}" font-family="sans-serif" font-size="11" fill="#aa2222">random heading</text>"##,
            x(sx + body.radius + 2.0),
            y(sy - body.radius - 6.0)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

#[allow(clippy::too_many_arguments)]
fn robot_marker(
    svg: &mut String,
    body: &RobotBody,
    cx: f32,
    cy: f32,
    heading: f32,
    x: &dyn Fn(f32) -> f32,
    y: &dyn Fn(f32) -> f32,
    scale: f32,
    colour: &str,
) {
    let _ = writeln!(
        svg,
        r##"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="#ffffff" fill-opacity="0.7" stroke="{colour}" stroke-width="2"/>"##,
        x(cx),
        y(cy),
        body.radius * scale
    );
    let (hx, hy) = (cx + body.radius * 1.4 * heading.cos(), cy + body.radius * 1.4 * heading.sin());
    let _ = writeln!(
        svg,
        r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{colour}" stroke-width="2.5"/>"##,
        x(cx),
        y(cy),
        x(hx),
        y(hy)
    );
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
