//! The world built from the one-scale map (tests/fixtures/maps): walls with
//! a door, occlusion, the mission sensor and the subject's walk.

use mission_kit::map::{FACT_SUBJECT_POSITION, FACT_TARGET, FACT_TARGET_ENTRANCE};
use mission_kit::{AgentId, FactValue, Map, Pose, TargetChoice, Vec2};
use std::collections::BTreeMap;
use world::node::publish::world_tick;
use world::{
    Arena, Command, Contact, Detection, MissionSensor, Obstacle, Sensor, World, WorldConfig,
    WorldView, map_load,
};

const ROBOT_RADIUS: f64 = 0.08;

fn map() -> Map {
    Map::load(test_support::fixtures::path("maps/one-scale.toml")).unwrap()
}

fn template() -> WorldConfig {
    WorldConfig {
        robot_radius: ROBOT_RADIUS,
        ..WorldConfig::single_integrator(Arena::centered(1.0, 1.0), 0.2)
            .with_radio_range(0.5)
            .with_dt(0.033)
            .with_occlusion(false)
    }
}

/// The target in the north building, the subject in its west room.
fn north_choice(map: &Map) -> TargetChoice {
    let building = map.building_index("north").unwrap();
    let spot = map.spots_in(building)[0];
    let choice = TargetChoice {
        seed: 0,
        building,
        name: "north".into(),
        spot,
        subject: map.subject_spots[spot].position,
    };
    assert_eq!(choice.subject, Vec2::new(-0.15, 1.2));
    choice
}

fn pose(x: f64, y: f64) -> Pose {
    Pose::new(x, y, 0.0)
}

fn velocities(us: &[(u32, Vec2)]) -> BTreeMap<AgentId, Command> {
    us.iter()
        .map(|&(id, u)| (AgentId(id), Command::Velocity(u)))
        .collect()
}

#[test]
fn the_map_becomes_walls_with_a_door() {
    let map = map();
    let config = map_load::world_config(&map, template());
    assert!(config.occlusion);
    assert_eq!(config.buildings.len(), 6);
    assert_eq!(config.openings.len(), 3);
    assert_eq!(config.walls.len(), 3);
    let north = map.building_index("north").unwrap();
    assert_eq!(map_load::interior_wall_owners(&map)[0], north);

    // Robot 1 drives north into the south wall of the north building,
    // robot 2 through its door.
    let robots = [(AgentId(1), pose(0.7, 0.15)), (AgentId(2), pose(0.2, 0.15))];
    let mut world = World::new(config, &robots).unwrap();
    let up = Vec2::new(0.0, 0.2);
    for _ in 0..61 {
        world.step(&velocities(&[(1, up), (2, up)]));
    }
    let poses = world.poses();
    let (p1, p2) = (poses[&AgentId(1)].position, poses[&AgentId(2)].position);
    assert!((p1.y - (0.4 - ROBOT_RADIUS)).abs() < 1e-3, "{p1:?}");
    let report = world.step(&velocities(&[(1, up)]));
    assert!(
        report
            .contacts
            .contains(&Contact::Obstacle(AgentId(1), Obstacle::Building(north)))
    );
    assert!(world.counters().contacts.robot_wall_contacts >= 1);
    assert!(p2.y > 0.5, "robot 2 went in: {p2:?}");
    assert_eq!(world.geometry().building_containing(p2), Some(north));

    // Inside, robot 2 drives up into the end of the interior wall.
    for _ in 0..60 {
        world.step(&velocities(&[(2, up)]));
    }
    let p2 = world.poses()[&AgentId(2)].position;
    assert!((p2.y - (0.85 - ROBOT_RADIUS)).abs() < 1e-3, "{p2:?}");
    let report = world.step(&velocities(&[(2, up)]));
    assert!(
        report
            .contacts
            .contains(&Contact::Obstacle(AgentId(2), Obstacle::Wall(0)))
    );
}

#[test]
fn walls_block_links_and_the_door_does_not() {
    let map = map();
    let robots = [(AgentId(1), pose(-2.9, 0.0))];
    let world = World::new(map_load::world_config(&map, template()), &robots).unwrap();
    let links = |a: Vec2, b: Vec2| {
        let poses = BTreeMap::from([(AgentId(1), pose(a.x, a.y)), (AgentId(2), pose(b.x, b.y))]);
        world.link_graph(&poses).has_pair(AgentId(1), AgentId(2))
    };
    // 0.3 m apart, either side of the north building's south wall.
    assert!(!links(Vec2::new(0.7, 0.25), Vec2::new(0.7, 0.55)));
    // The same distance through the door.
    assert!(links(Vec2::new(0.2, 0.25), Vec2::new(0.2, 0.55)));
    // Across the interior wall, inside.
    assert!(!links(Vec2::new(0.0, 1.2), Vec2::new(0.4, 1.2)));
    // Out of range in the open.
    assert!(!links(Vec2::new(-2.9, 0.0), Vec2::new(-2.3, 0.0)));
    assert!(links(Vec2::new(-2.9, 0.0), Vec2::new(-2.45, 0.0)));
}

/// What `sensor` reports for robots at `at` (ids 1, 2, …) in `world`.
fn sense(world: &World, sensor: &mut MissionSensor, at: &[Vec2]) -> Vec<Detection> {
    let poses: BTreeMap<AgentId, Pose> = at
        .iter()
        .enumerate()
        .map(|(i, p)| (AgentId(i as u32 + 1), pose(p.x, p.y)))
        .collect();
    let los = |a: Vec2, b: Vec2| world.line_of_sight(a, b);
    let view = WorldView::new(1, 0.033, &poses, world.geometry(), &los);
    sensor.sense(&view)
}

fn seen(detections: &[Detection]) -> Vec<(u32, &str)> {
    detections
        .iter()
        .map(|d| (d.agent.0, d.kind.as_str()))
        .collect()
}

#[test]
fn the_sensor_needs_range_and_sight() {
    let map = map();
    let choice = north_choice(&map);
    let robots = [(AgentId(1), pose(-2.9, 0.0))];
    let config = map_load::world_config(&map, template());
    let mut sensor = map_load::mission_sensor(&map, &choice, &config);
    let world = World::new(config, &robots).unwrap();
    // On the south wall, facing the corridor (−y).
    assert_eq!(
        sensor.markers,
        vec![(Vec2::new(0.7, 0.4), Vec2::new(0.0, -1.0))]
    );
    assert_eq!(sensor.entrance, Some(Vec2::new(0.2, 0.4)));

    // Marker (0.36 m) and entrance (0.42 m) in the open yes; the marker
    // from 0.6 m no; from 0.46 m behind the building's east wall no.
    let d = sense(&world, &mut sensor, &[Vec2::new(0.5, 0.1)]);
    assert_eq!(seen(&d), vec![(1, "target"), (1, "entrance")]);
    let fact = d[0].fact.as_ref().unwrap();
    assert_eq!(
        (fact.name.as_str(), &fact.value, fact.tracking),
        (FACT_TARGET, &FactValue::Name("north".into()), false)
    );
    let entrance = d[1].fact.as_ref().unwrap();
    assert_eq!(entrance.name, FACT_TARGET_ENTRANCE);
    assert_eq!(entrance.value, FactValue::Point([0.2, 0.4]));
    assert!(seen(&sense(&world, &mut sensor, &[Vec2::new(0.7, -0.2)])).is_empty());
    assert!(seen(&sense(&world, &mut sensor, &[Vec2::new(1.0, 0.75)])).is_empty());
    // Other candidates' markers are not signs of anything this run.
    assert!(seen(&sense(&world, &mut sensor, &[Vec2::new(-2.3, -0.1)])).is_empty());

    // The subject in the west room: seen from the hall below it (0.45 m);
    // not across the interior wall (0.45 m) nor through the north wall
    // (0.4 m); not from 0.55 m.
    assert!(!sensor.subject.found);
    let blocked = [
        Vec2::new(0.3, 1.2),
        Vec2::new(-0.15, 1.6),
        Vec2::new(-0.15, 0.65),
    ];
    assert!(
        sense(&world, &mut sensor, &blocked)
            .iter()
            .all(|d| d.kind != "subject")
    );
    assert!(!sensor.subject.found);
    let d = sense(&world, &mut sensor, &[Vec2::new(-0.15, 0.75)]);
    let subject: Vec<&Detection> = d.iter().filter(|d| d.kind == "subject").collect();
    assert_eq!(subject.len(), 1);
    let fact = subject[0].fact.as_ref().unwrap();
    assert_eq!(fact.name, FACT_SUBJECT_POSITION);
    assert_eq!(fact.value, FactValue::Point([-0.15, 1.2]));
    assert!(fact.tracking);
    assert!(sensor.subject.found);
}

#[test]
fn detections_in_the_world_reach_the_agent_in_its_tick() {
    let map = map();
    let choice = north_choice(&map);
    let robots = [(AgentId(3), pose(0.5, 0.1)), (AgentId(4), pose(-2.9, 0.0))];
    let mut world = map_load::world(&map, &choice, template(), &robots).unwrap();
    let report = world.step(&BTreeMap::new());
    let tick = world_tick(&report, &world.counters().contacts);
    let mut facts = mission_kit::Facts::new();
    for (name, fact) in tick.facts_for(AgentId(3)) {
        facts.learn(name, fact);
    }
    assert_eq!(facts.name(FACT_TARGET), Some("north"));
    assert_eq!(facts.point(FACT_TARGET_ENTRANCE), Some(Vec2::new(0.2, 0.4)));
    assert_eq!(facts.get(FACT_TARGET).unwrap().learned_at, report.time);
    assert_eq!(tick.facts_for(AgentId(4)).count(), 0);
}

/// Drives robot 1 through `waypoints` at `speed`, one tick at a time,
/// calling `each` with the world after every tick.
fn drive(world: &mut World, waypoints: &[Vec2], speed: f64, mut each: impl FnMut(&World)) {
    for &goal in waypoints {
        for _ in 0..20_000 {
            let x = world.poses()[&AgentId(1)].position;
            let to = goal - x;
            if to.norm() < 0.005 {
                break;
            }
            let u = to * (speed / to.norm()).min(1.0 / world.config().dt);
            world.step(&velocities(&[(1, u)]));
            each(world);
        }
    }
}

#[test]
fn the_subject_follows_its_escort_out_and_never_through_a_wall() {
    let map = map();
    let choice = north_choice(&map);
    let config = map_load::world_config(&map, template());
    let mut sensor = map_load::mission_sensor(&map, &choice, &config);
    let radius = sensor.subject.params.radius;
    let robots = [(AgentId(1), pose(0.2, 0.15))];
    let mut world = World::new(config, &robots).unwrap();
    let walls: Vec<mission_kit::Segment> = world.geometry().segments().map(|(_, s)| s).collect();
    let trail = std::cell::RefCell::new(vec![sensor.subject_position()]);
    let mut run_sensor = |world: &World| {
        let poses = world.poses();
        let los = |a: Vec2, b: Vec2| world.line_of_sight(a, b);
        let view = WorldView::new(world.tick(), world.time(), &poses, world.geometry(), &los);
        sensor.sense(&view);
        trail.borrow_mut().push(sensor.subject_position());
        sensor.subject.found
    };
    // In through the door to the hall below the west room: the robot
    // finds the subject, which walks to it and stops at its disc.
    let mut found_at = None;
    drive(
        &mut world,
        &[Vec2::new(0.2, 0.65), Vec2::new(-0.15, 0.75)],
        0.15,
        |w| {
            if run_sensor(w) && found_at.is_none() {
                found_at = Some(w.tick());
            }
        },
    );
    assert!(found_at.is_some());
    for _ in 0..100 {
        world.step(&BTreeMap::new());
        run_sensor(&world);
    }
    let robot = world.poses()[&AgentId(1)].position;
    let gap = (*trail.borrow().last().unwrap() - robot).norm();
    assert!(
        gap < radius + ROBOT_RADIUS + 0.01,
        "it came to the robot: gap {gap}"
    );

    // Out through the door and east along the corridor, slower than the
    // subject walks.
    let out = [
        Vec2::new(0.2, 0.6),
        Vec2::new(0.2, 0.1),
        Vec2::new(1.3, 0.1),
    ];
    drive(&mut world, &out, 0.08, |w| {
        run_sensor(w);
    });
    for _ in 0..60 {
        world.step(&BTreeMap::new());
        run_sensor(&world);
    }
    let end = *trail.borrow().last().unwrap();
    assert_eq!(world.geometry().building_containing(end), None, "{end:?}");
    assert!(end.x > 0.9 && end.y < 0.4 - radius, "{end:?}");
    let robot = world.poses()[&AgentId(1)].position;
    assert!((end - robot).norm() < radius + ROBOT_RADIUS + 0.01);
    // Every tick: clear of every wall, and no step crossed one.
    for w in trail.borrow().windows(2) {
        let step = mission_kit::Segment::new(w[0], w[1]);
        for s in &walls {
            assert!(
                s.distance(w[1]) >= radius - 1e-9,
                "{:?} too close to {s:?}",
                w[1]
            );
            assert!(
                w[0] == w[1] || !s.intersects(&step),
                "{step:?} crosses {s:?}"
            );
        }
        assert!((w[1] - w[0]).norm() <= 0.1 * 0.033 + 1e-12);
    }
}

/// The north target's subject, already found, and a world with robot 1
/// far off at the base.
fn found_subject() -> (TargetChoice, MissionSensor, World) {
    let map = map();
    let choice = north_choice(&map);
    let config = map_load::world_config(&map, template());
    let mut sensor = map_load::mission_sensor(&map, &choice, &config);
    let world = World::new(config, &[(AgentId(1), pose(-2.9, 0.0))]).unwrap();
    sensor.subject.found = true;
    (choice, sensor, world)
}

#[test]
fn a_subject_without_an_escort_stays() {
    let (choice, mut sensor, world) = found_subject();
    for _ in 0..100 {
        sense(&world, &mut sensor, &[Vec2::new(-2.9, 0.0)]);
    }
    assert_eq!(sensor.subject_position(), choice.subject);
    // An escort behind a wall (in the east room, 0.5 m away) is no escort.
    for _ in 0..100 {
        sense(&world, &mut sensor, &[Vec2::new(0.35, 1.2)]);
    }
    assert_eq!(sensor.subject_position(), choice.subject);
}

/// A robot whose agent was lost (`World::mark_lost`) is a body, not an
/// escort: the subject beside it stays; the same robot driven is one.
#[test]
fn a_lost_agents_robot_is_no_escort() {
    let (choice, mut sensor, world) = found_subject();
    // 0.2 m west of the subject, in its room and in sight.
    let beside = choice.subject + Vec2::new(-0.2, 0.0);
    let poses = BTreeMap::from([(AgentId(1), pose(beside.x, beside.y))]);
    let los = |a: Vec2, b: Vec2| world.line_of_sight(a, b);
    let lost = std::collections::BTreeSet::from([AgentId(1)]);
    for _ in 0..100 {
        let view = WorldView::new(1, 0.033, &poses, world.geometry(), &los).with_lost(&lost);
        sensor.sense(&view);
    }
    assert_eq!(sensor.subject_position(), choice.subject);
    for _ in 0..100 {
        sense(&world, &mut sensor, &[beside]);
    }
    assert_ne!(
        sensor.subject_position(),
        choice.subject,
        "it follows a driven robot"
    );
}

#[test]
fn an_opening_off_its_building_is_a_config_error() {
    let map = map();
    let mut config = map_load::world_config(&map, template());
    config.openings[1].a.y += 0.05;
    let err = World::new(config, &[(AgentId(1), pose(-2.9, 0.0))]).unwrap_err();
    assert!(err.to_string().contains("openings[1]"), "{err}");
}
