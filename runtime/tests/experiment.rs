//! Setting up experiments: overrides of the plan, the world and the robot, checked together.

mod common;

use common::{fixed_policy, room, setup};
use subsume_runtime::run::experiment::SetupProblem;
use subsume_runtime::sim::world::BoxContact;

fn problems(overrides: &[&str]) -> Vec<String> {
    match setup(&fixed_policy("forward otherwise"), &room(""), overrides, 1, 1) {
        Ok(_) => Vec::new(),
        Err(problems) => problems.iter().map(SetupProblem::to_string).collect(),
    }
}

#[test]
fn world_overrides_edit_the_world_file_before_it_is_checked() {
    let slip = setup(&fixed_policy("forward otherwise"), &room(""), &[], 1, 1).unwrap();
    assert_eq!(slip.world().contact, BoxContact::Slip { friction: 0.4 }, "the default reading");
    let carried = setup(&fixed_policy("forward otherwise"), &room(""), &["world.contact.model=carried"], 1, 1).unwrap();
    assert_eq!(carried.world().contact, BoxContact::Carried);
    let rough = setup(
        &fixed_policy("forward otherwise"),
        &room(""),
        &["world.contact.model=slip", "world.contact.friction=0.8", "world.arena.width=240"],
        1,
        1,
    )
    .unwrap();
    assert_eq!(rough.world().contact, BoxContact::Slip { friction: 0.8 });
    assert_eq!(rough.world().width, 240.0);
}

#[test]
fn bad_world_and_robot_overrides_are_named_and_reported_together() {
    let found = problems(&["world.contact.model=sideways", "robot.stuck.rule=sometimes", "learner.beta=2"]);
    // Both at once, the robot's and the world's; the plan override only draws a warning (this
    // architecture does not learn), which does not stop a run.
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(
        found[0].contains("after --set robot.stuck.rule=sometimes") && found[0].contains("until_forward"),
        "{found:?}"
    );
    assert!(found[1].contains("world.toml after --set world.contact.model=sideways"), "{found:?}");
    let warned = setup(&fixed_policy("forward otherwise"), &room(""), &["learner.beta=0.3"], 1, 1).unwrap();
    assert_eq!(warned.warnings().len(), 1);
    let found = problems(&["world.contact.model=carried", "world.contact.model=slip"]);
    assert!(found.iter().any(|problem| problem.contains("set twice")), "{found:?}");
    let found = problems(&["world.arena=5"]);
    assert!(found[0].contains("arena"), "{found:?}");
    let found = problems(&["world.name.first=x"]);
    assert!(found[0].contains("not a table"), "{found:?}");
    let found = problems(&["world.contact.model=carried", "world.contact.friction=0.3"]);
    assert!(found[0].contains("contact.friction"), "{found:?}");
}

#[test]
fn robot_overrides_may_change_sensing_but_not_the_state_encoding() {
    let held = setup(&fixed_policy("forward otherwise"), &room(""), &["robot.stuck.rule=until_forward"], 1, 1);
    assert!(held.is_ok());
    let wider = setup(&fixed_policy("forward otherwise"), &room(""), &["robot.sonar.cone_deg=30"], 1, 1).unwrap();
    assert!((wider.body().cone_half - 15f32.to_radians()).abs() < 1e-6);
    let found = problems(&["robot.sonar.bins=[]"]);
    assert!(found.iter().any(|problem| problem.contains("state bits") || problem.contains("bins")), "{found:?}");
}
