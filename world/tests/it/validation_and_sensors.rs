//! World::new rejects bad input with errors that name the agent, and the
//! marker sensor sees within range and line of sight only.

use mission_kit::{AgentId, Polygon, Pose, Segment, Vec2};
use std::collections::BTreeMap;
use world::{
    Arena, Detection, Marker, MarkerSensor, Obstacle, Sensor, StaticGeometry, World, WorldConfig,
    WorldError, WorldView,
};

fn config() -> WorldConfig {
    WorldConfig::single_integrator(Arena::centered(4.0, 4.0), 0.2)
        .with_walls(vec![Segment::new(
            Vec2::new(0.0, -1.0),
            Vec2::new(0.0, 1.0),
        )])
        .with_buildings(vec![Polygon::rectangle(
            Vec2::new(1.0, 1.0),
            Vec2::new(1.5, 1.5),
        )])
}

fn err(robots: &[(AgentId, Pose)]) -> WorldError {
    match World::new(config(), robots) {
        Ok(_) => panic!("world accepted {robots:?}"),
        Err(e) => e,
    }
}

#[test]
fn bad_starting_poses_are_rejected_naming_the_agent() {
    let ok = (AgentId(1), Pose::new(-1.0, 0.0, 0.0));
    let cases: Vec<((AgentId, Pose), &str)> = vec![
        ((AgentId(5), Pose::new(f64::NAN, 0.0, 0.0)), "not finite"),
        (
            (AgentId(5), Pose::new(0.5, 0.5, f64::INFINITY)),
            "not finite",
        ),
        ((AgentId(5), Pose::new(2.5, 0.0, 0.0)), "outside the arena"),
        ((AgentId(5), Pose::new(1.97, 0.0, 0.0)), "outside the arena"),
        (
            (AgentId(5), Pose::new(1.25, 1.25, 0.0)),
            "inside building 0",
        ),
        (
            (AgentId(5), Pose::new(1.25, 0.97, 0.0)),
            "overlaps building 0",
        ),
        ((AgentId(5), Pose::new(0.03, 0.0, 0.0)), "overlaps wall 0"),
        ((AgentId(5), Pose::new(-0.95, 0.0, 0.0)), "overlap"),
    ];
    for (bad, words) in cases {
        let e = err(&[ok, bad]);
        let text = e.to_string();
        assert!(text.contains("agent 5"), "{text}");
        assert!(text.contains(words), "{text} should say {words}");
        assert!(e.agent().is_some());
    }
    let e = err(&[ok, (AgentId(1), Pose::new(0.5, 0.0, 0.0))]);
    assert_eq!(e, WorldError::DuplicateAgent { agent: AgentId(1) });
    assert!(e.to_string().contains("agent 1 appears more than once"));
    assert!(matches!(
        err(&[(AgentId(3), Pose::new(1.25, 0.97, 0.0))]),
        WorldError::OverlapsObstacle {
            obstacle: Obstacle::Building(0),
            ..
        }
    ));
}

#[test]
fn a_world_without_robots_still_steps() {
    let mut world = World::new(config(), &[]).unwrap();
    let r = world.step(&BTreeMap::new());
    assert_eq!((r.tick, r.poses.len(), r.links.node_count()), (1, 0, 0));
    assert_eq!(world.counters().contacts.min_robot_distance, None);
}

#[test]
fn bad_configs_are_rejected_naming_the_field() {
    let robots = [(AgentId(1), Pose::new(-1.0, 0.0, 0.0))];
    let mut c = config();
    c.dt = 0.0;
    assert!(
        World::new(c, &robots)
            .unwrap_err()
            .to_string()
            .contains("dt")
    );
    let mut c = config();
    c.radio_range = f64::NAN;
    assert!(
        World::new(c, &robots)
            .unwrap_err()
            .to_string()
            .contains("radio_range")
    );
    let c = config().with_walls(vec![Segment::new(Vec2::zeros(), Vec2::zeros())]);
    assert!(
        World::new(c, &robots)
            .unwrap_err()
            .to_string()
            .contains("walls[0]")
    );
    let bow = Polygon::new(vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 1.0),
    ]);
    let c = config().with_buildings(vec![bow]);
    assert!(
        World::new(c, &robots)
            .unwrap_err()
            .to_string()
            .contains("buildings[0]")
    );
    let c = config().with_dynamics_for(
        AgentId(8),
        world::Dynamics::SingleIntegrator { max_speed: 0.1 },
    );
    assert_eq!(
        World::new(c, &robots).unwrap_err(),
        WorldError::UnknownOverride { agent: AgentId(8) }
    );
}

#[test]
fn marker_sensor_needs_range_and_line_of_sight() {
    let markers = vec![
        Marker::new("target", Vec2::new(0.3, 0.0)),
        // On the building's left edge: seen from outside.
        Marker::new("entrance", Vec2::new(1.0, 1.25)),
        Marker::new("beacon", Vec2::new(0.1, 1.3)),
    ];
    let robots = [
        // In range of the target, but the wall at x = 0 is between.
        (AgentId(1), Pose::new(-0.1, 0.0, 0.0)),
        // Same side as the target, in range.
        (AgentId(2), Pose::new(0.6, 0.0, 0.0)),
        // Near the entrance, outside the building.
        (AgentId(3), Pose::new(0.7, 1.25, 0.0)),
        // Past the wall's end: sees the beacon over it.
        (AgentId(4), Pose::new(-0.3, 1.3, 0.0)),
    ];
    let mut world = World::new(config(), &robots).unwrap();
    world.add_sensor(MarkerSensor::new(markers.clone(), 0.5));
    let r = world.step(&BTreeMap::new());
    let seen: Vec<(u32, &str)> = r
        .detections
        .iter()
        .map(|d| (d.agent.0, d.kind.as_str()))
        .collect();
    assert_eq!(seen, vec![(2, "target"), (3, "entrance"), (4, "beacon")]);

    let mut only_one = MarkerSensor::new(markers, 0.5).carried_by([AgentId(3)]);
    let geometry = StaticGeometry::from_config(&config());
    let los = |a, b| geometry.geometric_line_of_sight(a, b);
    let poses: BTreeMap<AgentId, Pose> = robots.iter().copied().collect();
    let view = WorldView::new(0, 0.0, &poses, &geometry, &los);
    assert_eq!(
        only_one.sense(&view),
        vec![Detection::new(AgentId(3), "entrance", Vec2::new(1.0, 1.25))]
    );
}
