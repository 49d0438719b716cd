//! Pictures: maps with trajectories, and plots of results. Everything is drawn as SVG text;
//! PNG is the same SVG rasterised, so both formats always show the same thing.

pub mod map;
pub mod palette;
pub mod raster;
pub mod wiring;

use std::path::Path;

/// SVG text, or PNG or PDF bytes when the path's extension asks for them. PNGs are drawn at
/// twice the picture's own pixel size (192 pixels to its inch) unless [`encode_at`] says.
pub fn encode_for_path(svg: &str, path: &Path) -> Result<Vec<u8>, String> {
    encode_at(svg, path, DEFAULT_PNG_DPI)
}

/// The PNG resolution unless asked: sharp on a high-density screen and in print at the
/// picture's own size.
pub const DEFAULT_PNG_DPI: f32 = 192.0;

/// Like [`encode_for_path`], with PNGs drawn at `png_dpi` pixels per inch of the picture.
pub fn encode_at(svg: &str, path: &Path, png_dpi: f32) -> Result<Vec<u8>, String> {
    match path.extension().and_then(|extension| extension.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => raster::png_from_svg(svg, png_dpi),
        Some("pdf") => raster::pdf_from_svg(svg),
        Some("svg") => Ok(svg.as_bytes().to_vec()),
        _ => Err(format!("{}: the picture's extension must be .svg, .png or .pdf", path.display())),
    }
}
