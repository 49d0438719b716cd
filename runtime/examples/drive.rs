//! Drive the simulator from your own code: load a world, reset with a seed, step with actions.
//!
//!     cargo run -p subsume-runtime --example drive -- worlds/original.toml

use std::sync::Arc;
use subsume_dsl::robot::ProfileLibrary;
use subsume_runtime::sim::body::RobotBody;
use subsume_runtime::sim::environment::Environment;
use subsume_runtime::sim::world::World;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| "worlds/original.toml".into());
    let profile = ProfileLibrary::default().find("obelix")?.ok_or("no obelix profile")?;
    let body = RobotBody::from_profile(&profile);
    let world = Arc::new(World::load(path.as_ref(), &body)?);
    let mut environment = Environment::new(world, body);

    let mut percept = environment.reset(42);
    let (forward, left45) = (profile.forward_action_index(), profile.action_index("left45").unwrap_or(1));
    let (mut travelled, mut pushes) = (0.0, 0);
    for _ in 0..200 {
        // A tiny hand-written policy: go forward, turn left when stuck or when a wall is near.
        let stuck = percept.is_on(profile.stuck_bit() as u32);
        let action = if stuck { left45 } else { forward };
        let outcome = environment.step(action);
        travelled += outcome.distance;
        pushes += usize::from(outcome.pushed_box.is_some());
        percept = outcome.percept;
    }
    let state = environment.state().expect("reset above");
    println!(
        "200 moves: {:.1} ft travelled, {} box-pushing steps, {:.1} sq ft covered, final pose ({:.1}, {:.1}) in",
        travelled / 12.0,
        pushes,
        state.coverage.covered_area() / 144.0,
        state.position.x,
        state.position.y
    );
    Ok(())
}
