//! Traces: where the robot and the boxes went, and what the robot covered, for pictures.
//! Written by `subsume run --trace`, read by `subsume render --trace`.

use serde::{Deserialize, Serialize};

pub(crate) const TRACE_FORMAT: &str = "subsume-trace";
pub(crate) const TRACE_VERSION: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trace {
    pub format: String,
    pub version: u32,
    pub world: String,
    pub architecture: String,
    /// Side of a coverage cell, inches, and the grid's width in cells (cells are row-major).
    pub coverage_cell_in: f32,
    pub coverage_columns: usize,
    pub trials: Vec<TrialTrace>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialTrace {
    /// The robot's pose before the first move and after every move: x, y (inches), heading (rad).
    pub robot: Vec<[f32; 3]>,
    /// Per box, its start and every position it was pushed to.
    pub boxes: Vec<Vec<[f32; 2]>>,
    /// Every coverage cell the robot swept in this trial.
    pub covered_cells: Vec<u32>,
    /// The behavior in control for each move, as an index into `behaviors`.
    pub active: Vec<u16>,
    pub behaviors: Vec<String>,
}

impl Trace {
    pub fn new(world: &str, architecture: &str, coverage_cell_in: f32, coverage_columns: usize) -> Trace {
        Trace {
            format: TRACE_FORMAT.into(),
            version: TRACE_VERSION,
            world: world.into(),
            architecture: architecture.into(),
            coverage_cell_in,
            coverage_columns,
            trials: Vec::new(),
        }
    }

    /// Reads a trace, refusing another format or a newer version with a clear message.
    pub fn from_json(origin: &str, text: &str) -> Result<Trace, String> {
        let trace: Trace =
            serde_json::from_str(text).map_err(|error| format!("{origin}: not a subsume trace: {error}"))?;
        if trace.format != TRACE_FORMAT {
            return Err(format!("{origin}: field `format` is `{}`, expected `{TRACE_FORMAT}`", trace.format));
        }
        if trace.version > TRACE_VERSION {
            return Err(format!(
                "{origin}: trace version {} is newer than this subsume reads ({TRACE_VERSION})",
                trace.version
            ));
        }
        Ok(trace)
    }
}
