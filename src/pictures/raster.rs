//! SVG to PNG with resvg, and to PDF with svg2pdf. Text is drawn with DejaVu Sans, built into
//! the binary (the `dejavu` crate), never with the machine's fonts: every machine draws the
//! same labelled picture, with or without fonts installed.

/// Pixels per inch of a picture's own size: SVG sizes are CSS pixels, 96 to the inch.
pub const SVG_DPI: f32 = 96.0;

fn tree_of(svg: &str) -> Result<resvg::usvg::Tree, String> {
    let mut options = resvg::usvg::Options { font_family: "DejaVu Sans".into(), ..resvg::usvg::Options::default() };
    let fonts = options.fontdb_mut();
    fonts.load_font_data(dejavu::sans::regular().to_vec());
    fonts.load_font_data(dejavu::sans::bold().to_vec());
    fonts.load_font_data(dejavu::sans_mono::regular().to_vec());
    // The drawings ask for `sans-serif`; fontdb maps it to Arial unless told otherwise.
    fonts.set_sans_serif_family("DejaVu Sans");
    resvg::usvg::Tree::from_str(svg, &options)
        .map_err(|error| format!("internal error: the drawing is not valid SVG: {error}"))
}

/// The picture as PNG at `dpi` pixels per inch of its own size (96 keeps its pixel size).
pub fn png_from_svg(svg: &str, dpi: f32) -> Result<Vec<u8>, String> {
    let pixmap =
        rgba_from_svg(svg, dpi / SVG_DPI).map_err(|error| error.replace("draw it smaller", "lower --png-dpi"))?;
    pixmap.encode_png().map_err(|error| format!("cannot encode PNG: {error}"))
}

/// The picture as RGBA pixels at `scale` times its own size.
pub fn rgba_from_svg(svg: &str, scale: f32) -> Result<resvg::tiny_skia::Pixmap, String> {
    let tree = tree_of(svg)?;
    let size = tree.size().to_int_size().scale_by(scale).ok_or_else(|| "the picture has no area".to_string())?;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("the picture would be {} x {} pixels; draw it smaller", size.width(), size.height()))?;
    resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(scale, scale), &mut pixmap.as_mut());
    Ok(pixmap)
}

/// The picture as a one-page PDF of its own size, text as text.
pub fn pdf_from_svg(svg: &str) -> Result<Vec<u8>, String> {
    let tree = tree_of(svg)?;
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), svg2pdf::PageOptions { dpi: SVG_DPI })
        .map_err(|error| format!("cannot convert the picture to PDF: {error}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture(text: &str) -> String {
        format!(
            r##"<svg xmlns="http://www.w3.org/2000/svg" width="120" height="40"><rect width="120" height="40" fill="#fff"/><text x="4" y="28" font-family="sans-serif" font-size="20" fill="#000">{text}</text></svg>"##
        )
    }

    /// The label is drawn from the built-in font: a picture with text has dark pixels that the
    /// same picture without it lacks, whatever fonts the machine has.
    #[test]
    fn text_is_drawn_with_the_built_in_font() {
        let dark = |png: &[u8]| {
            let pixmap = resvg::tiny_skia::Pixmap::decode_png(png).unwrap();
            pixmap.pixels().iter().filter(|pixel| pixel.red() < 128).count()
        };
        let with_text = dark(&png_from_svg(&picture("Label"), SVG_DPI).unwrap());
        let without = dark(&png_from_svg(&picture(""), SVG_DPI).unwrap());
        assert_eq!(without, 0);
        assert!(with_text > 50, "only {with_text} dark pixels: the label was not drawn");
    }

    #[test]
    fn dpi_scales_the_png_and_pdf_keeps_the_text() {
        let png = png_from_svg(&picture("Label"), 2.0 * SVG_DPI).unwrap();
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((pixmap.width(), pixmap.height()), (240, 80));
        let pdf = pdf_from_svg(&picture("Label")).unwrap();
        assert!(pdf.starts_with(b"%PDF-"));
        // 120 x 40 CSS pixels are 90 x 30 points.
        let text = String::from_utf8_lossy(&pdf);
        assert!(text.contains("/MediaBox [0 0 90 30]"), "{}", &text[..text.len().min(600)]);
        assert!(text.contains("/FontFile2"), "the font is embedded");
    }
}
