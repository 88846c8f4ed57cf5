//! The world of the shipped two-scale map (missions/maps/securing-a-building.toml):
//! a team handed over at once between a small building's door and its
//! inset's, only when all of it asks and only where it lands clear; a
//! target's marker seen only from the alley behind it.

use mission_kit::map::HandOverAsk;
use mission_kit::{AgentId, Map, Pose, TargetChoice, Vec2};
use std::collections::BTreeMap;
use world::hand_over::HandedOver;
use world::{Arena, Command, World, WorldConfig, WorldError, map_load};

fn map() -> Map {
    Map::load(test_support::repo::path(
        "missions/maps/securing-a-building.toml",
    ))
    .unwrap()
}

fn template() -> WorldConfig {
    WorldConfig {
        robot_radius: 0.08,
        ..WorldConfig::single_integrator(Arena::centered(1.0, 1.0), 0.2)
            .with_radio_range(0.5)
            .with_dt(0.02)
    }
}

/// Four robots in a 2 × 2 block 0.3–0.6 m out from the `north` building's
/// small door (in the street), and robot 9 far off in the base.
fn world_at_the_north_door(map: &Map) -> (World, u16) {
    let north = map.building_index("north").unwrap();
    let door = map.hand_over_in(north).unwrap().from;
    let block = [(-0.15, 0.3), (0.15, 0.3), (-0.15, 0.6), (0.15, 0.6)];
    let mut robots: Vec<(AgentId, Pose)> = (block.iter().enumerate())
        .map(|(i, &(x, y))| {
            let p = door.global(Vec2::new(x, y));
            (AgentId(i as u32 + 1), Pose::new(p.x, p.y, 0.5))
        })
        .collect();
    let base = map.base.center();
    robots.push((AgentId(9), Pose::new(base.x, base.y, 0.0)));
    let world = World::new(map_load::world_config(map, template()), &robots).unwrap();
    (world, north as u16)
}

fn ask(building: u16, inward: bool, team_size: u16) -> HandOverAsk {
    HandOverAsk {
        building,
        inward,
        team_size,
    }
}

fn stay(world: &World) -> BTreeMap<AgentId, Command> {
    world
        .agents()
        .map(|id| (id, Command::Velocity(Vec2::zeros())))
        .collect()
}

#[test]
fn a_whole_team_asking_is_moved_into_the_inset_and_back_formation_kept() {
    let map = map();
    let (mut world, north) = world_at_the_north_door(&map);
    let team: Vec<AgentId> = (1..=4).map(AgentId).collect();
    let before = world.poses();
    // Three of four asking: nobody moves.
    for &id in &team[..3] {
        world.ask_hand_over(id, ask(north, true, 4));
    }
    let r = world.step(&stay(&world));
    assert!(r.hand_overs.is_empty());
    assert_eq!(r.poses, before);
    // All four: moved at the start of the next tick, together.
    for &id in &team {
        world.ask_hand_over(id, ask(north, true, 4));
    }
    let r = world.step(&stay(&world));
    assert_eq!(
        r.hand_overs,
        vec![HandedOver {
            building: north,
            inward: true,
            agents: team.clone(),
        }]
    );
    let h = map.hand_over_in(north as usize).unwrap();
    for id in &team {
        let (was, is) = (before[id], r.poses[id]);
        assert_eq!(
            map.yard_containing(is.position),
            Some(north as usize),
            "{id}"
        );
        // Rapier keeps positions in f32.
        assert!((is.position - h.point(was.position)).norm() < 1e-5, "{id}");
        assert!(
            (is.heading - was.heading).abs() < 1e-12,
            "the doors face the same way"
        );
    }
    assert_eq!(r.poses[&AgentId(9)], before[&AgentId(9)], "not a member");
    // The team still hears itself; nobody hears it from the neighbourhood.
    assert!(r.links.has_pair(AgentId(1), AgentId(2)));
    assert!(!r.links.has_pair(AgentId(1), AgentId(9)));
    assert_eq!(world.counters().hand_overs.done, 1);
    assert_eq!(r.contacts, Vec::new());
    // Asks last one tick: the next step moves no one.
    let r = world.step(&stay(&world));
    assert!(r.hand_overs.is_empty());
    // Out again: back where they were.
    for &id in &team {
        world.ask_hand_over(id, ask(north, false, 4));
    }
    let r = world.step(&stay(&world));
    assert_eq!(r.hand_overs.len(), 1);
    for id in &team {
        assert!(
            (r.poses[id].position - before[id].position).norm() < 1e-5,
            "{id}"
        );
    }
    assert_eq!(world.counters().hand_overs.done, 2);
}

#[test]
fn a_landing_in_someone_s_way_is_refused_whole() {
    let map = map();
    let north = map.building_index("north").unwrap();
    let h = map.hand_over_in(north).unwrap();
    // Robot 5 stands in the yard where robot 1 would land.
    let (world, north) = world_at_the_north_door(&map);
    let mut robots: Vec<(AgentId, Pose)> = world.poses().into_iter().collect();
    let landing = h.point(robots[0].1.position) + Vec2::new(0.05, 0.0);
    robots.push((AgentId(5), Pose::new(landing.x, landing.y, 0.0)));
    let mut world = World::new(map_load::world_config(&map, template()), &robots).unwrap();
    let before = world.poses();
    for i in 1..=4 {
        world.ask_hand_over(AgentId(i), ask(north, true, 4));
    }
    let r = world.step(&stay(&world));
    assert!(r.hand_overs.is_empty());
    assert_eq!(r.poses, before, "nothing moved");
    assert_eq!(world.counters().hand_overs.refused, 1);
    // The rule, asked directly: who would land how close to whom.
    let err = world
        .relocate(&[(AgentId(1), Pose::new(landing.x - 0.05, landing.y, 0.0))])
        .unwrap_err();
    assert!(
        matches!(
            err,
            WorldError::LandsTooClose {
                agent: AgentId(1),
                other: AgentId(5),
                ..
            }
        ),
        "{err}"
    );
    // Into a wall, or onto no robot at all.
    let wall = map.buildings[north as usize]
        .inset
        .as_ref()
        .unwrap()
        .entrance
        .a;
    let err = world
        .relocate(&[(AgentId(1), Pose::new(wall.x, wall.y, 0.0))])
        .unwrap_err();
    assert!(matches!(err, WorldError::OverlapsObstacle { .. }), "{err}");
    let err = world
        .relocate(&[(AgentId(7), Pose::new(0.0, 0.0, 0.0))])
        .unwrap_err();
    assert_eq!(err, WorldError::UnknownAgent { agent: AgentId(7) });
    assert_eq!(world.poses(), before);
}

#[test]
fn asks_for_a_building_without_an_inset_are_counted_and_dropped() {
    let map = map();
    let (mut world, _) = world_at_the_north_door(&map);
    world.ask_hand_over(AgentId(1), ask(42, true, 1));
    let r = world.step(&stay(&world));
    assert!(r.hand_overs.is_empty());
    assert_eq!(world.counters().hand_overs.unknown_door, 1);
}

#[test]
fn the_marker_is_seen_from_the_alley_not_through_the_door() {
    let map = map();
    let b = map.building_index("north-west").unwrap();
    let spot = map.spots_in(b)[0];
    let choice = TargetChoice {
        seed: 0,
        building: b,
        name: "north-west".into(),
        spot,
        subject: map.subject_spots[spot].position,
    };
    let marker = map.markers_of(b).next().unwrap();
    // Robot 1 in the street with the marker in sight through the small
    // door and the building's inside; robot 2 in the alley behind it.
    let street = Vec2::new(marker.x - 0.1, 0.33);
    let alley = marker + Vec2::new(0.0, 0.25);
    assert!((street - marker).norm() < map.sensing_radius);
    let robots = [
        (AgentId(1), Pose::new(street.x, street.y, 0.0)),
        (AgentId(2), Pose::new(alley.x, alley.y, 0.0)),
    ];
    let mut world = map_load::world(&map, &choice, template(), &robots).unwrap();
    assert!(world.line_of_sight(street, marker - (marker - street).normalize() * 1e-3));
    let r = world.step(&stay(&world));
    let seers: Vec<AgentId> = (r.detections.iter())
        .filter(|d| d.kind == "target")
        .map(|d| d.agent)
        .collect();
    assert_eq!(seers, vec![AgentId(2)]);
}
