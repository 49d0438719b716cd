//! Arbitration against the spec: the six-behavior FSM step by step against the pseudo-code of
//! [M97] (spec section 3.3), and subsumption priority with histories.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use subsume_dsl::plan::Plan;
use subsume_dsl::robot::ProfileLibrary;
use subsume_dsl::source::SourceFile;
use subsume_runtime::run::arbitration::Arbiter;
use subsume_runtime::run::predicate::Moment3;

fn plan(name: &str) -> Plan {
    let path = format!("{}/../architectures/{name}.arch", env!("CARGO_MANIFEST_DIR"));
    let source = SourceFile::new(&path, std::fs::read_to_string(&path).unwrap());
    subsume_dsl::compile(&source, &ProfileLibrary::default()).plan.expect("the shipped file compiles")
}

const STUCK: u32 = 1 << 17;
const BUMP: u32 = 1 << 16;
/// Unit 3's far bit: a front sonar bit.
const FRONT_FAR: u32 = 1 << 7;

/// The spec's table, written out as [M97]'s pseudo-code: (state, counter) -> (state, counter).
fn reference(names: &[&str], state: &str, counter: u32, percept: u32) -> (String, u32) {
    let history = |name: &str| match name {
        "unwedge" => 5,
        "push" => 0,
        "align" => 5,
        "pursue" => 10,
        "find" => 5,
        "wander" => 30,
        other => panic!("{other}"),
    };
    let (stuck, bump, front) = (percept & STUCK != 0, percept & BUMP != 0, percept & 0xFFFF & 0b1111_1111_0000 != 0);
    let enter = |name: &str| (name.to_string(), history(name));
    let stay = || (state.to_string(), counter - 1);
    assert!(names.contains(&state));
    match state {
        "unwedge" if stuck => enter("unwedge"),
        "unwedge" if counter > 0 => stay(),
        "unwedge" => enter("wander"),
        _ if stuck => enter("unwedge"),
        "push" if bump => enter("push"),
        "push" => enter("align"),
        _ if bump => enter("push"),
        "find" if front => enter("pursue"),
        _ if counter > 0 => stay(),
        "wander" => enter("find"),
        _ => enter("wander"),
    }
}

#[test]
fn the_six_behavior_fsm_follows_the_spec_table_step_by_step() {
    let plan = plan("obelix6");
    let names: Vec<&str> = plan.behaviors.iter().map(|behavior| behavior.name.as_str()).collect();
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    for _ in 0..20 {
        let mut arbiter = Arbiter::from_plan(&plan);
        let mut moment = Moment3::default();
        let mut expected = ("find".to_string(), 5u32);
        assert_eq!(names[arbiter.choose(&moment, true).unwrap()], "find");
        for _ in 0..400 {
            // Percepts biased so that every rule gets its turn: rare STUCK, some BUMP, some front.
            let mut percept = 0;
            if rng.random::<f32>() < 0.08 {
                percept |= STUCK;
            }
            if rng.random::<f32>() < 0.25 {
                percept |= BUMP;
            }
            if rng.random::<f32>() < 0.3 {
                percept |= FRONT_FAR;
            }
            moment = Moment3 { before: moment.now, action: Some(0), now: percept };
            let chosen = arbiter.choose(&moment, false).unwrap();
            expected = reference(&names, &expected.0, expected.1, percept);
            assert_eq!(names[chosen], expected.0, "percept {percept:#x}");
            assert_eq!(arbiter.counter(), Some(expected.1), "counter in {}", expected.0);
        }
    }
}

#[test]
fn a_scripted_sequence_of_percepts_walks_the_fsm() {
    let plan = plan("obelix6");
    let names: Vec<&str> = plan.behaviors.iter().map(|behavior| behavior.name.as_str()).collect();
    let mut arbiter = Arbiter::from_plan(&plan);
    let mut moment = Moment3::default();
    assert_eq!(names[arbiter.choose(&moment, true).unwrap()], "find");
    let script: &[(u32, &str)] = &[
        (FRONT_FAR, "pursue"), // FIND sees something ahead
        (0, "pursue"),         // history 10 keeps it
        (BUMP, "push"),        // touching a box
        (BUMP, "push"),        // still touching: re-enter PUSH
        (0, "align"),          // lost the box: PUSH has no history left
        (0, "align"),
        (STUCK, "unwedge"), // from any
        (0, "unwedge"),
        (0, "unwedge"),
        (0, "unwedge"),
        (0, "unwedge"),
        (0, "unwedge"), // the fifth step of history
        (0, "wander"),  // expired
    ];
    for (percept, state) in script {
        moment = Moment3 { before: moment.now, action: Some(0), now: *percept };
        assert_eq!(names[arbiter.choose(&moment, false).unwrap()], *state, "after {percept:#x}");
    }
}

#[test]
fn subsumption_gives_control_by_priority_and_keeps_it_for_the_history() {
    let plan = plan("obelix3");
    let names: Vec<&str> = plan.behaviors.iter().map(|behavior| behavior.name.as_str()).collect();
    let mut arbiter = Arbiter::from_plan(&plan);
    let script: &[(u32, &str)] = &[
        (0, "finder"),
        (BUMP, "pusher"),
        (BUMP | STUCK, "unwedger"), // the higher priority suppresses the pusher
        (BUMP, "unwedger"),         // five more steps of unwedger history ...
        (0, "unwedger"),
        (0, "unwedger"),
        (0, "unwedger"),
        (0, "unwedger"),
        (0, "pusher"), // ... then the pusher's own history (5 since BUMP) has one step left
        (0, "finder"),
    ];
    let mut moment = Moment3::default();
    for (index, (percept, behavior)) in script.iter().enumerate() {
        moment = Moment3 { before: moment.now, action: Some(0), now: *percept };
        let chosen = arbiter.choose(&moment, index == 0).map(|chosen| names[chosen]);
        assert_eq!(chosen, Some(*behavior), "step {index}");
    }
}
