//! Decisions written in a plan file: FIND's rounds and ISOLATE's roles on
//! the two-scale map, decided as an agent's brain decides them
//! (`Plan::as_run`), and the mistakes a plan can make with them.

use super::*;
use mission_kit::{Fact, FactValue, Facts, Graph};
use std::collections::BTreeSet;

/// Two teams of four in the base; three rounds, then a stage by role.
fn plan_text(extra: &str) -> String {
    format!(
        r#"[mission]
name = "decided"
agents = [1, 2, 3, 4, 5, 6, 7, 8]
map = "maps/securing-a-building.toml"

[framework]
delta = 0.5

[teams]
team-1 = [1, 2, 3, 4]
team-2 = [5, 6, 7, 8]
all = [1, 2, 3, 4, 5, 6, 7, 8]

[roles]
teams = ["team-1", "team-2"]
first = "maneuvering"
others = ["security"]

[start]
base_spacing = 0.2

[[stage]]
name = "round 1"
teams.all = {{ behavior = "task-allocation", fact = "search-1", among = ["team-1", "team-2"] }}

[[stage]]
name = "go 1"
teams.team-1 = {{ behavior = "leader-follower", goal = {{ at = "$search-1.team-1.entrance", offset = [0.0, 0.3] }}, spacing = 0.3, leader_speed = 0.15 }}
teams.team-2 = {{ behavior = "leader-follower", goal = {{ at = "$search-1.team-2.entrance", offset = [0.0, 0.3] }}, spacing = 0.3, leader_speed = 0.15 }}

[[stage]]
name = "round 2"
teams.all = {{ behavior = "task-allocation", fact = "search-2", among = ["team-1", "team-2"] }}

[[stage]]
name = "round 3"
teams.all = {{ behavior = "task-allocation", fact = "search-3", among = ["team-1", "team-2"] }}

[[stage]]
name = "isolate"
teams.security = {{ behavior = "pursuit-around-building", building = "$target", clearance = 0.2 }}
teams.maneuvering = {{ behavior = "rendezvous", graph = "line" }}
{extra}"#
    )
}

fn compile(text: &str) -> Result<MissionPlan, SourceError> {
    let file = test_support::repo::path("missions/decided.toml");
    MissionPlan::from_toml_str(&file.to_string_lossy(), text)
}

fn seen_by(id: u32, building: &str) -> Facts {
    let mut f = Facts::new();
    f.learn(
        "target",
        Fact {
            value: FactValue::Name(building.into()),
            learned_at: 12.0,
            by: AgentId(id),
            tracking: false,
        },
    );
    f
}

fn ids(v: &[u32]) -> BTreeSet<AgentId> {
    v.iter().map(|&i| AgentId(i)).collect()
}

#[test]
fn rounds_give_out_the_six_buildings_nearest_first() {
    let m = compile(&plan_text("")).unwrap();
    assert_eq!(m.plan.decisions().len(), 4, "roles and three rounds");
    let (_, d) = m
        .plan
        .as_run(AgentId(1), &Facts::new(), &BTreeSet::new())
        .unwrap();
    let round = |r: u32| -> BTreeSet<String> {
        ["team-1", "team-2"]
            .iter()
            .map(|t| d.name(&format!("search-{r}.{t}")).unwrap().to_string())
            .collect()
    };
    let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
    assert_eq!(round(1), set(&["north-west", "south-west"]));
    assert_eq!(round(2), set(&["north", "south"]));
    assert_eq!(round(3), set(&["north-east", "south-east"]));
    assert!(!d.is_known("roles"), "no roles before the target is seen");
    // The leader of team 1 heads for 0.3 m out of its round-1 door.
    let go = m
        .plan
        .as_run(AgentId(1), &Facts::new(), &BTreeSet::new())
        .unwrap()
        .0;
    let building = d.name("search-1.team-1").unwrap();
    let map = m.map.as_ref().unwrap();
    let b = &map.buildings[map.building_index(building).unwrap()];
    assert!(
        go.behavior(1)
            .unwrap()
            .required_graph()
            .contains_node(AgentId(1))
    );
    assert!(b.entrance.is_some());
}

#[test]
fn a_lost_team_leaves_its_buildings_to_the_other() {
    let m = compile(&plan_text("")).unwrap();
    let lost = ids(&[5, 6, 7, 8]);
    let (plan, d) = m.plan.as_run(AgentId(1), &Facts::new(), &lost).unwrap();
    assert!(!d.is_known("search-1.team-2"));
    let searched: BTreeSet<&str> = (1..=3)
        .filter_map(|r| d.name(&format!("search-{r}.team-1")))
        .collect();
    assert_eq!(searched.len(), 3, "{searched:?}");
    // Team 2's leg of round 1 has nobody left; the plan is one robot team.
    assert!(
        !plan
            .behavior(1)
            .unwrap()
            .required_graph()
            .contains_node(AgentId(5))
    );
}

#[test]
fn the_finders_team_maneuvers_and_the_other_secures() {
    let m = compile(&plan_text("")).unwrap();
    let k = m.plan.len() - 1;
    let unresolved = m.plan.behavior(k).unwrap().required_graph().clone();
    let none = BTreeSet::new();
    let (by_6, d) = m
        .plan
        .as_run(AgentId(1), &seen_by(6, "north"), &none)
        .unwrap();
    assert_eq!(d.name("roles"), Some("team-2 team-1"));
    assert_eq!(d.name("roles.security"), Some("team-1"));
    // Security (team 1) rings the building: a cycle; team 2 a line.
    let g = by_6.behavior(k).unwrap().required_graph();
    let cycle_1 = Graph::cycle(&[AgentId(1), AgentId(2), AgentId(3), AgentId(4)]);
    assert!(cycle_1.edges().all(|e| g.contains_edge(&e)), "{g:?}");
    assert!(!g.has_pair(AgentId(5), AgentId(8)), "{g:?}");
    let (by_2, _) = m
        .plan
        .as_run(AgentId(1), &seen_by(2, "north"), &none)
        .unwrap();
    let g2 = by_2.behavior(k).unwrap().required_graph();
    assert!(g2.has_pair(AgentId(5), AgentId(8)), "{g2:?}");
    assert_ne!(g, g2);
    // Until decided the stage needs both bindings' edges.
    assert!(
        g.edges()
            .chain(g2.edges())
            .all(|e| unresolved.contains_edge(&e))
    );
    // The finder lost: his team still maneuvers while it has robots.
    let (_, d) = m
        .plan
        .as_run(AgentId(1), &seen_by(6, "north"), &ids(&[6]))
        .unwrap();
    assert_eq!(d.name("roles"), Some("team-2 team-1"));
}

#[test]
fn mistakes_with_decisions_name_their_place() {
    let cases = [
        (
            plan_text("").replace(
                "\"$search-1.team-2.entrance\"",
                "\"$search-9.team-2.entrance\"",
            ),
            "$search-9.team-2",
            "which is not a fact of the plan naming a building",
        ),
        (
            plan_text("").replace("first = \"maneuvering\"", "first = \"team-1\""),
            "first = \"team-1\"",
            "has a team's name",
        ),
        (
            plan_text("").replace("fact = \"search-3\"", "fact = \"search-2\""),
            "fact = \"search-2\", among",
            "is decided already",
        ),
        (
            plan_text(
                "\n[[stage]]\nname = \"bad\"\nteams.maneuvering = { behavior = \"task-allocation\", fact = \"search-4\", among = [\"team-1\"] }\n",
            ),
            "name = \"bad\"",
            "cannot run in a stage that names roles",
        ),
        (
            plan_text("").replace(
                "among = [\"team-1\", \"team-2\"] }\n\n[[stage]]\nname = \"go 1\"",
                "among = [\"team-1\", \"red\"] }\n\n[[stage]]\nname = \"go 1\"",
            ),
            "fact = \"search-1\"",
            "names team `red`, which is not defined",
        ),
    ];
    for (text, at, message) in cases {
        let e = compile(&text).unwrap_err();
        let s = e.to_string();
        assert!(s.contains(message), "{s}");
        let lines: Vec<&str> = text.lines().collect();
        let line = lines.iter().rposition(|l| l.contains(at)).unwrap() + 1;
        // A stage-level error points at the stage table, an entry's at its entry.
        assert!(
            e.location.line == line || e.location.line + 1 == line,
            "{s} (expected line {line})"
        );
    }
}

/// The same plan with a FOLLOW-THROUGH-like tail naming groups of the
/// roles' robots, lists of points in team order and a team's own `until`.
fn with_groups(tail: &str) -> String {
    plan_text(tail).replace(
        "others = [\"security\"]\n",
        "others = [\"security\"]\n\n[roles.groups]\nbeacons = { of = [\"maneuvering\"], last = 2 }\nreturners = { of = [\"maneuvering\"], first = 2 }\nhomeward = { of = [\"returners\", \"security\"] }\n",
    )
}

const TAIL: &str = r#"
[[stage]]
name = "ring until the news"
teams.security = { behavior = "pursuit-around-building", ring = "open", building = "$target", clearance = 0.15, until = "subject.position" }
teams.maneuvering = { behavior = "persistent-coverage", beacons = [{ at = "$target.inset-front", offset = [-0.45, -0.95] }, { at = "$target.inset-front", offset = [0.45, -0.95] }], others = { behavior = "go-to-goal", graph = "complete", goals = [{ at = "$target.inset-front", offset = [-0.15, 0.45] }, { at = "$target.inset-front", offset = [0.15, 0.45] }] } }

[[stage]]
name = "home"
teams.beacons = { behavior = "hold" }
teams.homeward = { behavior = "formation-with-leader", goal = "base", edges = "complete", shape = [[0.0, 0.0], [0.3, 0.0], [0.6, 0.0], [0.0, 0.3], [0.3, 0.3], [0.6, 0.3]] }
"#;

fn facts_after(m: &MissionPlan, finder: u32, target: &str) -> (mission_kit::Plan, Facts) {
    m.plan
        .as_run(AgentId(1), &seen_by(finder, target), &BTreeSet::new())
        .unwrap()
}

#[test]
fn groups_lists_and_a_teams_own_until_follow_the_roles() {
    let m = compile(&with_groups(TAIL)).unwrap();
    let k = m.plan.len() - 1;
    // Team 2 found the south building: it maneuvers; its last two are the
    // beacons, its first two go home with team 1.
    let (plan, _) = facts_after(&m, 7, "south");
    let home = plan.behavior(k).unwrap().required_graph();
    let homeward = [5, 6, 1, 2, 3, 4].map(AgentId);
    assert_eq!(
        home,
        &Graph::complete(&homeward).union(&Graph::empty([AgentId(7), AgentId(8)]))
    );
    let (plan, _) = facts_after(&m, 2, "south");
    let home = plan.behavior(k).unwrap().required_graph();
    assert!(
        home.has_pair(AgentId(1), AgentId(5))
            && !home.contains_edge(&mission_kit::Edge::new(AgentId(3), AgentId(4)).unwrap())
    );
    // The ring is open (a line) and done only once the news comes.
    let ring = plan.behavior(k - 1).unwrap();
    let g = ring.required_graph();
    assert!(
        g.has_pair(AgentId(5), AgentId(6)) && !g.has_pair(AgentId(5), AgentId(8)),
        "{g:?}"
    );
    let map = m.map.as_ref().unwrap();
    fn me(id: u32, at: mission_kit::Vec2, facts: &Facts) -> mission_kit::BehaviorContext<'_> {
        mission_kit::BehaviorContext {
            me: AgentId(id),
            position: at,
            heading: 0.0,
            elapsed: 100.0,
            neighbors: &[],
            facts,
        }
    }
    let at = map.base.center();
    let mut news = seen_by(2, "south");
    // Resolved, the branch no longer waits for `roles`; the security ring
    // is still not done without the subject.
    news.set(
        "roles",
        Fact {
            value: FactValue::Name("team-1 team-2".into()),
            learned_at: 0.0,
            by: AgentId(1),
            tracking: false,
        },
    );
    assert!(!ring.is_complete(&me(6, at, &news)));
    news.learn(
        "subject.position",
        Fact {
            value: FactValue::Point([0.0, -3.2]),
            learned_at: 90.0,
            by: AgentId(1),
            tracking: true,
        },
    );
    assert!(ring.is_complete(&me(6, at, &news)));
}

#[test]
fn mission_target_names_a_candidate() {
    let text = plan_text("").replace(
        "map = \"maps/securing-a-building.toml\"",
        "map = \"maps/securing-a-building.toml\"\ntarget = \"south\"",
    );
    let m = compile(&text).unwrap();
    let map = m.map.as_ref().unwrap();
    assert_eq!(m.target, map.building_index("south"));
    let choice = map.choose_target_in(3, m.target);
    assert_eq!(choice.name, "south");
    assert_eq!(map.choose_target_in(3, None), map.choose_target(3));
    let e = compile(&text.replace("target = \"south\"", "target = \"town-hall\"")).unwrap_err();
    assert!(
        e.to_string()
            .contains("`town-hall` is not a target candidate"),
        "{e}"
    );
    assert_eq!(
        e.location.line,
        text.lines()
            .position(|l| l.starts_with("target ="))
            .unwrap()
            + 1
    );
}

#[test]
fn group_mistakes_are_named() {
    let bad = [
        (
            "returners = { of = [\"maneuvering\"], first = 2 }",
            "returners = { of = [\"nobody\"] }",
            "not a role or a group",
        ),
        (
            "returners = { of = [\"maneuvering\"], first = 2 }",
            "returners = { of = [\"returners\"] }",
            "is of itself",
        ),
        (
            "returners = { of = [\"maneuvering\"], first = 2 }",
            "returners = { of = [\"maneuvering\"], first = 1, last = 1 }",
            "not both",
        ),
        (
            "returners = { of = [\"maneuvering\"], first = 2 }",
            "returners = { of = [\"maneuvering\"], first = 2 }\nteam-1 = { of = [\"maneuvering\"] }",
            "a team's or a role's name",
        ),
    ];
    for (from, to, message) in bad {
        let text = with_groups(TAIL).replace(from, to);
        let e = compile(&text).unwrap_err();
        assert!(e.to_string().contains(message), "{e}");
    }
}

#[test]
fn front_frames_mean_the_same_side_in_both_rows() {
    let text = plan_text(
        r#"
[[stage]]
name = "sides"
teams.team-1 = { behavior = "go-to-goal", goals = [{ at = "north.front", offset = [0.5, 0.3] }, { at = "south.front", offset = [0.5, 0.3] }, { at = "north.inset-front", offset = [0.5, 0.3] }, "south.inset"] }
teams.team-2 = { behavior = "scatter", yard = "north", distance = 0.3 }
"#,
    );
    let m = compile(&text).unwrap();
    let stage = m.plan.behavior(m.plan.len() - 1).unwrap();
    let goal = |id: u32| {
        let ctx = mission_kit::BehaviorContext {
            me: AgentId(id),
            position: mission_kit::Vec2::new(0.0, 0.0),
            heading: 0.0,
            elapsed: 0.0,
            neighbors: &[],
            facts: Facts::none(),
        };
        stage.nominal_control(&ctx).normalize()
    };
    // 0.5 m east of each door and 0.3 m out into the street: (0.5, 0.3)
    // north and (0.5, -0.3) south; the inset door's at (0.5, 2.0).
    let dir = |x: f64, y: f64| mission_kit::Vec2::new(x, y).normalize();
    assert!((goal(1) - dir(0.5, 0.3)).norm() < 1e-9, "{:?}", goal(1));
    assert!((goal(2) - dir(0.5, -0.3)).norm() < 1e-9, "{:?}", goal(2));
    assert!((goal(3) - dir(0.5, 2.0)).norm() < 1e-9, "{:?}", goal(3));
    assert!((goal(4) - dir(0.0, -3.0)).norm() < 1e-9, "{:?}", goal(4));
    let e = compile(&text.replace("\"south.inset\"", "\"south.inset\", \"base\"")).unwrap_err();
    assert!(
        e.to_string().contains("lists 5 points for a team of 4"),
        "{e}"
    );
}

#[test]
fn an_order_may_be_the_teams_reversed() {
    let stage = |order: &str| {
        plan_text(&format!(
            "\n[[stage]]\nname = \"ring\"\nteams.security = {{ behavior = \"pursuit-around-building\", order = {order}, building = \"$target\", clearance = 0.15 }}\nteams.maneuvering = {{ behavior = \"hold\" }}\n"
        ))
    };
    let m = compile(&stage("\"reverse\"")).unwrap();
    let (plan, _) = facts_after(&m, 2, "north");
    // Team 2 secures: a ring 8 → 7 → 6 → 5 → 8 (a cycle has the same
    // edges either way; the order shows in who chases whom).
    assert!(
        plan.behavior(plan.len() - 1)
            .unwrap()
            .required_graph()
            .has_pair(AgentId(8), AgentId(5))
    );
    let e = compile(&stage("\"sideways\"")).unwrap_err();
    assert!(
        e.to_string()
            .contains("`order = \"sideways\"` is not known"),
        "{e}"
    );
}

#[test]
fn rings_and_laps_read_in_a_front_frame_run_the_mirror_way_across_the_street() {
    let text = plan_text(
        r#"
[[stage]]
name = "mirrored"
teams.security = { behavior = "pursuit-around-building", building = "$target", clearance = 0.15, clockwise = true, frame = "$target.front" }
teams.maneuvering = { behavior = "perimeter-patrol", building = "$target", offset = 0.25, start = { at = "$target.front", offset = [0.0, 0.25] }, clockwise = true, frame = "$target.front", spacing = 0.3, speed = 0.15 }
"#,
    );
    let m = compile(&text).unwrap();
    let nominal = |target: &str, finder: u32, me: u32, at: mission_kit::Vec2| {
        let (plan, mut facts) = facts_after(&m, finder, target);
        facts.merge(&seen_by(finder, target));
        let ctx = mission_kit::BehaviorContext {
            me: AgentId(me),
            position: at,
            heading: 0.0,
            elapsed: 0.0,
            neighbors: &[],
            facts: &facts,
        };
        plan.behavior(plan.len() - 1).unwrap().nominal_control(&ctx)
    };
    // The ring, 0.3 m east of each small building's centre (0, ±0.705):
    // clockwise in the north's front frame (x east, y south) is
    // counter-clockwise in the world, so north, and the mirror image
    // across the street, south.
    let v = mission_kit::Vec2::new;
    let north = nominal("north", 1, 5, v(0.3, 0.705));
    let south = nominal("south", 5, 1, v(0.3, -0.705));
    assert!(north.y > 0.0 && south.y < 0.0, "{north:?} {south:?}");
    assert!((north.x - south.x).abs() < 1e-12 && (north.y + south.y).abs() < 1e-12);
    // The lap from 0.25 m out of each door heads the same way along the
    // street: east, round the north building counter-clockwise and the
    // south one clockwise.
    let north = nominal("north", 1, 1, v(0.0, 0.35));
    let south = nominal("south", 5, 5, v(0.0, -0.35));
    assert!(north.x > 0.0 && south.x > 0.0, "{north:?} {south:?}");
    assert!((north.x - south.x).abs() < 1e-12 && (north.y + south.y).abs() < 1e-12);
    let e = compile(&text.replace(
        "\"$target.front\" }\nteams.maneuvering",
        "\"nowhere\" }\nteams.maneuvering",
    ))
    .unwrap_err();
    assert!(e.to_string().contains("`frame`"), "{e}");
}

#[test]
fn a_chain_beyond_the_base_links_reach_leaves_its_last_robot_as_a_relay() {
    // Team 1's chain of four, 0.3 m apart, with a link of 0.5 m to the
    // base at (-3.6, 0): it reaches 1.4 m. The north-west door's front
    // is 1.31 m away, the north one's 3.6 m.
    let text = |building: &str, within: &str| {
        plan_text(&format!(
            r#"
[[stage]]
name = "out"
teams.team-1 = {{ behavior = "leader-follower", goal = {{ at = "{building}.entrance", offset = [0.0, 0.45] }}, spacing = 0.3, leader_speed = 0.15, relay = {{ within = {within}, of = "base", at = [-3.45, 0.12] }} }}
teams.team-2 = {{ behavior = "hold" }}
"#
        ))
    };
    let ran = |building: &str| {
        let m = compile(&text(building, "0.5")).unwrap();
        let stage = m.plan.behavior(m.plan.len() - 1).unwrap();
        (1..=4)
            .map(|i| stage.name_for(AgentId(i)).to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(ran("north-west"), ["leader-follower"; 4]);
    assert_eq!(
        ran("north"),
        [
            "leader-follower",
            "leader-follower",
            "leader-follower",
            "persistent-coverage"
        ]
    );
    // The relay heads for its spot; its required graph leaves it out of
    // the chain.
    let m = compile(&text("north", "0.5")).unwrap();
    let stage = m.plan.behavior(m.plan.len() - 1).unwrap();
    assert!(!stage.required_graph().has_pair(AgentId(3), AgentId(4)));
    assert!(stage.required_graph().has_pair(AgentId(2), AgentId(3)));
    let e = compile(&text("north", "-1.0")).unwrap_err();
    assert!(
        e.to_string()
            .contains("`relay.within` must be a positive distance"),
        "{e}"
    );
}
