//! SVG to PNG with resvg. Text is drawn with DejaVu Sans, built into the binary (the `dejavu`
//! crate), never with the machine's fonts: every machine draws the same labelled PNG, with or
//! without fonts installed.

pub fn png_from_svg(svg: &str) -> Result<Vec<u8>, String> {
    let mut options = resvg::usvg::Options { font_family: "DejaVu Sans".into(), ..resvg::usvg::Options::default() };
    let fonts = options.fontdb_mut();
    fonts.load_font_data(dejavu::sans::regular().to_vec());
    fonts.load_font_data(dejavu::sans::bold().to_vec());
    // The drawings ask for `sans-serif`; fontdb maps it to Arial unless told otherwise.
    fonts.set_sans_serif_family("DejaVu Sans");
    let tree = resvg::usvg::Tree::from_str(svg, &options)
        .map_err(|error| format!("internal error: the drawing is not valid SVG: {error}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| "the picture has no area".to_string())?;
    resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|error| format!("cannot encode PNG: {error}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The label is drawn from the built-in font: a picture with text has dark pixels that the
    /// same picture without it lacks, whatever fonts the machine has.
    #[test]
    fn text_is_drawn_with_the_built_in_font() {
        let picture = |text: &str| {
            format!(
                r##"<svg xmlns="http://www.w3.org/2000/svg" width="120" height="40"><rect width="120" height="40" fill="#fff"/><text x="4" y="28" font-family="sans-serif" font-size="20" fill="#000">{text}</text></svg>"##
            )
        };
        let dark = |png: &[u8]| {
            let pixmap = resvg::tiny_skia::Pixmap::decode_png(png).unwrap();
            pixmap.pixels().iter().filter(|pixel| pixel.red() < 128).count()
        };
        let with_text = dark(&png_from_svg(&picture("Label")).unwrap());
        let without = dark(&png_from_svg(&picture("")).unwrap());
        assert_eq!(without, 0);
        assert!(with_text > 50, "only {with_text} dark pixels: the label was not drawn");
    }
}
