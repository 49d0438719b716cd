//! Replays: a trace as the data of the page's replay viewer (`replay.js`). Positions are kept
//! to a hundredth of an inch and headings to a thousandth of a radian, which a screen cannot
//! tell from the trace's own numbers, so that a study's replays stay small.

use crate::html::{page, script_json};
use crate::pictures::palette::escape;
use crate::pictures::wiring::wiring_svg;
use serde::Serialize;
use subsume_runtime::run::trace::{Trace, NO_BEHAVIOR};

/// One side of a replay: a title and the trace it shows.
pub struct ReplayArm<'a> {
    pub title: String,
    pub trace: &'a Trace,
}

#[derive(Serialize)]
struct ArmData<'a> {
    title: &'a str,
    world: &'a str,
    arena: [f32; 2],
    unit_label: &'static str,
    obstacles: &'a [[f32; 4]],
    box_size: f32,
    behaviors: &'a [String],
    actions: &'a [String],
    reasons: &'a [String],
    sensors: SensorData<'a>,
    wiring_svg: String,
    trials: Vec<TrialData>,
}

#[derive(Serialize)]
struct SensorData<'a> {
    radius: f32,
    cone: f32,
    units: &'a [[f32; 2]],
    bins: &'a [(String, f32, f32)],
    unit_bits: &'a [Vec<usize>],
    bump: usize,
    stuck: usize,
}

#[derive(Serialize)]
struct TrialData {
    x: Vec<f64>,
    y: Vec<f64>,
    h: Vec<f64>,
    p: Vec<u32>,
    active: Vec<i32>,
    act: Vec<u8>,
    r: Vec<Option<f64>>,
    why: Vec<i32>,
    stall: Vec<u8>,
    box_starts: Vec<[f64; 2]>,
    pushes: Vec<(u32, u16, f64, f64)>,
}

fn hundredth(value: f32) -> f64 {
    (f64::from(value) * 100.0).round() / 100.0
}

fn arm_data<'a>(arm: &'a ReplayArm) -> ArmData<'a> {
    let trace = arm.trace;
    let index = |value: u16| if value == NO_BEHAVIOR { -1 } else { i32::from(value) };
    ArmData {
        title: &arm.title,
        world: &trace.world,
        arena: trace.arena_in,
        unit_label: "in",
        obstacles: &trace.obstacles,
        box_size: trace.box_size_in,
        behaviors: &trace.behaviors,
        actions: &trace.actions,
        reasons: &trace.reasons,
        sensors: SensorData {
            radius: trace.sensors.radius_in,
            cone: trace.sensors.cone_deg,
            units: &trace.sensors.units,
            bins: &trace.sensors.bins,
            unit_bits: &trace.sensors.unit_bits,
            bump: trace.sensors.bump_bit,
            stuck: trace.sensors.stuck_bit,
        },
        wiring_svg: wiring_svg(&trace.wiring, &trace.behaviors, &trace.architecture),
        trials: trace
            .trials
            .iter()
            .map(|trial| TrialData {
                x: trial.robot.iter().map(|pose| hundredth(pose[0])).collect(),
                y: trial.robot.iter().map(|pose| hundredth(pose[1])).collect(),
                h: trial.robot.iter().map(|pose| (f64::from(pose[2]) * 1000.0).round() / 1000.0).collect(),
                p: trial.percepts.clone(),
                active: trial.active.iter().copied().map(index).collect(),
                act: trial.actions.clone(),
                r: trial
                    .rewards
                    .iter()
                    .map(|reward| reward.map(|value| (f64::from(value) * 1e4).round() / 1e4))
                    .collect(),
                why: trial.reasons.iter().copied().map(index).collect(),
                stall: trial.stalled.iter().map(|stalled| u8::from(*stalled)).collect(),
                box_starts: trial.box_starts.iter().map(|b| [hundredth(b[0]), hundredth(b[1])]).collect(),
                pushes: trial
                    .pushes
                    .iter()
                    .map(|(at, pushed, to)| (*at, *pushed, hundredth(to[0]), hundredth(to[1])))
                    .collect(),
            })
            .collect(),
    }
}

/// The replay viewer of one or more arms side by side (on one timeline), as an HTML fragment.
pub fn replay_section(id: &str, arms: &[ReplayArm]) -> Result<String, String> {
    let data: Vec<ArmData> = arms.iter().map(arm_data).collect();
    let json = serde_json::to_string(&data).map_err(|error| format!("internal error: replay data: {error}"))?;
    Ok(format!(
        "<div class=\"replay\" id=\"{}\">\n<script type=\"application/json\">{}</script>\n</div>\n",
        escape(id),
        script_json(&json)
    ))
}

/// A whole page with the replay of `arms`.
pub fn replay_page(title: &str, arms: &[ReplayArm]) -> Result<String, String> {
    let mut body = format!("<h1>{}</h1>\n", escape(title));
    body.push_str(
        "<p class=\"note\">Play, pause or drag the slider; click a row of the transitions table to jump to it. \
         The path is coloured by the behavior in control; sonar cones are filled by the bin they read.</p>\n",
    );
    body.push_str(&replay_section("replay", arms)?);
    Ok(page(title, &body, true))
}
