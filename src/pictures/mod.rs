//! Pictures: maps with trajectories, and plots of results. Everything is drawn as SVG text;
//! PNG is the same SVG rasterised, so both formats always show the same thing.

pub mod map;
pub mod palette;
pub mod raster;
pub mod wiring;

use std::path::Path;

/// SVG text, or PNG bytes when the path's extension asks for it.
pub fn encode_for_path(svg: &str, path: &Path) -> Result<Vec<u8>, String> {
    match path.extension().and_then(|extension| extension.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => raster::png_from_svg(svg),
        Some("svg") => Ok(svg.as_bytes().to_vec()),
        _ => Err(format!("{}: the picture's extension must be .svg or .png", path.display())),
    }
}
