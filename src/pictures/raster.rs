//! SVG to PNG with resvg. Text is drawn with the machine's fonts (sans-serif, falling back to
//! DejaVu Sans); on a machine without fonts the PNG is drawn without its labels.

pub fn png_from_svg(svg: &str) -> Result<Vec<u8>, String> {
    let mut options = resvg::usvg::Options { font_family: "DejaVu Sans".into(), ..resvg::usvg::Options::default() };
    let fonts = options.fontdb_mut();
    fonts.load_system_fonts();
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
