//! Rooms of boxes generated for the benchmarks, shared by the simulator's and the agent's.

/// The sparse map's floor (40 x 30 ft) with `boxes` boxes on a grid of places 36 in apart and
/// nothing else, so that two rows differ only in the number of boxes; `scale` times as wide and
/// as tall, with as many more places (a larger room at the same density of places).
pub fn room_of_boxes(boxes: usize, scale: f32) -> String {
    let (width, height) = (480.0 * scale, 360.0 * scale);
    let (middle_x, middle_y) = (width / 2.0, height / 2.0);
    // The coverage grid is limited to a million cells; the largest room needs larger ones.
    let coverage_cell = (width / 990.0).max(3.0);
    let mut text = format!(
        "name = \"boxes-{boxes}\"\nunits = \"in\"\ncoverage_cell = {coverage_cell}\nbox_size = 12.0\n[arena]\n\
         width = {width}\nheight = {height}\n[start]\nposition = [{middle_x}, {middle_y}]\nheading = \"random\"\n"
    );
    // Twelve columns by ten rows of places a scale, the middle one kept for the robot.
    let (columns, rows) = ((12.0 * scale).round() as usize, (10.0 * scale).round() as usize);
    let places = (0..columns * rows)
        .map(|index| (42.0 + (index % columns) as f32 * 36.0, 18.0 + (index / columns) as f32 * 36.0));
    let free = |(x, y): &(f32, f32)| (x - middle_x).abs() > 30.0 || (y - middle_y).abs() > 30.0;
    for (x, y) in places.filter(free).take(boxes) {
        text.push_str(&format!("[[boxes]]\ncenter = [{x}, {y}]\n"));
    }
    text
}
