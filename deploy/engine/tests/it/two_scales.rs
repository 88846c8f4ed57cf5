//! A team crosses between the two scales of missions/maps/securing-a-building.toml
//! (docs/design.md §6): four robots at the `north` building's small door
//! are handed over into its inset, walk into the hall and back to the
//! door, and are handed over out again, landing where they started; on
//! the local transport and over Zenoh in lockstep, which must agree, and
//! on the kinematic one.

use engine::scenario::{self, PlanSource, Scenario};
use engine::{RunOptions, RunReport, Transport};
use plan_file::Compiler;
use wire::PlanMap;

/// The small door is at (0, 0.6) facing −y, the inset's at (0, 2.3) facing
/// −y: the hand-over shifts by (0, 1.7). The start is a 2 × 2 block 0.3
/// and 0.6 m out from the small door.
const PLAN: &str = r#"[mission]
name = "through-the-door"
agents = [1, 2, 3, 4]
map = "two-scales.toml"
dt = 0.02
max_time = 120.0
[framework]
delta = 0.5
safety_distance = 0.17
u_max = 0.2
[start]
positions = { 1 = [-0.15, 0.3], 2 = [0.15, 0.3], 3 = [-0.15, 0.0], 4 = [0.15, 0.0] }

[[stage]]
name = "in"
teams.all = { behavior = "hand-over", building = "north", direction = "in" }

[[stage]]
name = "into the hall"
teams.all = { behavior = "go-to-goal", goals = { 1 = [-0.15, 2.65], 2 = [0.15, 2.65], 3 = [-0.15, 2.4], 4 = [0.15, 2.4] } }

[[stage]]
name = "back to the door"
teams.all = { behavior = "go-to-goal", goals = { 1 = [-0.15, 2.0], 2 = [0.15, 2.0], 3 = [-0.15, 1.7], 4 = [0.15, 1.7] } }

[[stage]]
name = "out"
teams.all = { behavior = "hand-over", building = "north", direction = "out" }
"#;

const START: [(u32, [f64; 2]); 4] = [
    (1, [-0.15, 0.3]),
    (2, [0.15, 0.3]),
    (3, [-0.15, 0.0]),
    (4, [0.15, 0.0]),
];

fn scenario() -> Scenario {
    let map = std::fs::read_to_string(test_support::repo::path(
        "missions/maps/securing-a-building.toml",
    ))
    .unwrap();
    let source = PlanSource {
        file: "through-the-door.toml".into(),
        text: PLAN.into(),
        maps: vec![PlanMap {
            name: "two-scales.toml".into(),
            text: map,
        }],
    };
    scenario::from_source(source, 0, &Compiler::new()).unwrap_or_else(|e| panic!("{e}"))
}

fn run(transport: Transport) -> RunReport {
    let scenario = scenario();
    let options = RunOptions::for_scenario(&scenario).with_transport(transport);
    engine::run(&scenario, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_crossed_and_back(r: &RunReport) {
    assert!(r.finished, "{}", r.summary());
    assert_eq!(
        (r.collision_ticks, r.connectivity_violations),
        (0, 0),
        "{}",
        r.summary()
    );
    // The hall's goals are inside the inset's walled yard, which no robot
    // reaches on the ground: the second stage finishing means the team
    // was moved in; ending where it started, that it was moved out.
    let mission = r.mission.as_ref().unwrap();
    for (id, [x, y]) in START {
        let [fx, fy] = mission.final_positions[&id];
        assert!((fx - x).hypot(fy - y) < 0.05, "{id}: ({fx}, {fy})");
    }
    for t in &r.timelines {
        let names: Vec<&str> = t.behaviors.iter().map(|b| b.behavior.as_str()).collect();
        assert_eq!(
            names,
            ["in", "into the hall", "back to the door", "out"],
            "{t:?}"
        );
        // The jumps are not driven motion: each robot drove about 0.7 m
        // in and 0.7 m back at up to 0.2 m/s, ∫‖u‖² dt well under 1.
        assert!(t.control_effort < 1.0, "{t:?}");
    }
}

#[test]
fn a_team_is_handed_over_into_an_inset_and_out_again() {
    let local = run(Transport::Local);
    assert_crossed_and_back(&local);
    let zenoh = run(Transport::Zenoh);
    assert_crossed_and_back(&zenoh);
    for r in [&local, &zenoh] {
        let world = r.world.as_ref().unwrap();
        assert_eq!(
            (world.robot_robot, world.robot_wall, world.hand_overs),
            (0, 0, 2),
            "{world:?}"
        );
    }
    assert_eq!(local.sim_time, zenoh.sim_time);
    assert_eq!(local.mission, zenoh.mission);
}

#[test]
fn the_kinematic_transport_hands_over_by_the_same_rule() {
    let r = run(Transport::Kinematic);
    assert!(r.finished, "{}", r.summary());
    for t in &r.timelines {
        assert!(t.control_effort < 1.0, "{t:?}");
    }
    assert_eq!(r.collision_ticks, 0, "{}", r.summary());
}
