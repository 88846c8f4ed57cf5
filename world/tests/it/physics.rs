//! World stepping: walls stop robots, robots stop each other, dynamics
//! follow their commands, limits are enforced and counted, runs repeat bit
//! for bit.

use mission_kit::{AgentId, Polygon, Pose, Segment, Vec2};
use std::collections::BTreeMap;
use world::{
    Arena, Command, Contact, Dynamics, Obstacle, TickReport, UnicycleLimits, World, WorldConfig,
};

const R: f64 = 0.055;

fn si_config(max_speed: f64) -> WorldConfig {
    WorldConfig::single_integrator(Arena::centered(4.0, 4.0), max_speed)
}

fn vertical_wall() -> Segment {
    Segment::new(Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0))
}

fn drive(world: &mut World, commands: &BTreeMap<AgentId, Command>, ticks: usize) -> TickReport {
    let mut last = world.snapshot();
    for _ in 0..ticks {
        last = world.step(commands);
    }
    last
}

#[test]
fn robot_driven_into_a_wall_stops_at_it_and_the_contact_is_counted() {
    // 0.2 m/s for 5 s would carry the robot 1 m; the wall is 0.5 m away.
    let config = si_config(0.2).with_walls(vec![vertical_wall()]);
    let mut world = World::new(config, &[(AgentId(1), Pose::new(-0.5, 0.0, 0.0))]).unwrap();
    let push = BTreeMap::from([(AgentId(1), Command::Velocity(Vec2::new(0.2, 0.0)))]);
    let mut touched_at = None;
    for _ in 0..150 {
        let r = world.step(&push);
        let x = r.poses[&AgentId(1)].position.x;
        assert!(
            x + R <= 1e-3,
            "tick {}: robot edge at {} crossed the wall",
            r.tick,
            x + R
        );
        if touched_at.is_none() && !r.contacts.is_empty() {
            assert_eq!(
                r.contacts,
                vec![Contact::Obstacle(AgentId(1), Obstacle::Wall(0))]
            );
            touched_at = Some(r.tick);
        }
    }
    let x = world.poses()[&AgentId(1)].position.x;
    assert!(
        (x + R).abs() < 1e-3,
        "robot should rest against the wall, edge at {}",
        x + R
    );
    // It reaches the wall after (0.5 − R)/0.2 s ≈ 67.4 ticks.
    let t = touched_at.expect("a robot-wall contact was reported");
    assert!((66..=70).contains(&t), "contact at tick {t}");
    let c = &world.counters().contacts;
    assert_eq!(c.robot_wall_contacts, 1, "one collision, held");
    assert!(c.robot_wall_contact_ticks >= 150 - 70);
    assert_eq!(c.robot_robot_contacts, 0);
}

#[test]
fn a_fast_robot_does_not_tunnel_through_a_thin_wall() {
    // 3 m/s × 0.033 s ≈ 0.1 m per step, nearly the robot's diameter.
    let config = si_config(3.0).with_walls(vec![vertical_wall()]);
    let mut world = World::new(config, &[(AgentId(7), Pose::new(-0.8, 0.0, 0.0))]).unwrap();
    let push = BTreeMap::from([(AgentId(7), Command::Velocity(Vec2::new(3.0, 0.0)))]);
    let r = drive(&mut world, &push, 60);
    let x = r.poses[&AgentId(7)].position.x;
    assert!(x < 0.0 && (x + R).abs() < 2e-3, "robot at {x}");
    assert_eq!(world.counters().contacts.robot_wall_contacts, 1);
}

#[test]
fn buildings_and_the_arena_boundary_stop_robots_too() {
    let building = Polygon::rectangle(Vec2::new(0.5, -0.5), Vec2::new(1.0, 0.5));
    let config = si_config(0.5).with_buildings(vec![building]);
    let robots = [
        (AgentId(1), Pose::new(0.0, 0.0, 0.0)),
        (AgentId(2), Pose::new(0.0, 1.5, 0.0)),
    ];
    let mut world = World::new(config, &robots).unwrap();
    let cmds = BTreeMap::from([
        (AgentId(1), Command::Velocity(Vec2::new(0.5, 0.0))),
        (AgentId(2), Command::Velocity(Vec2::new(0.0, 0.5))),
    ]);
    let r = drive(&mut world, &cmds, 100);
    assert!((r.poses[&AgentId(1)].position.x - (0.5 - R)).abs() < 1e-3);
    assert!((r.poses[&AgentId(2)].position.y - (2.0 - R)).abs() < 1e-3);
    assert_eq!(
        r.contacts,
        vec![
            Contact::Obstacle(AgentId(1), Obstacle::Building(0)),
            Contact::Obstacle(AgentId(2), Obstacle::ArenaBoundary),
        ]
    );
}

#[test]
fn robots_driven_head_on_make_a_robot_robot_contact_and_stop() {
    let config = si_config(0.2);
    let robots = [
        (AgentId(1), Pose::new(-0.5, 0.0, 0.0)),
        (AgentId(2), Pose::new(0.5, 0.0, 0.0)),
    ];
    let mut world = World::new(config, &robots).unwrap();
    let cmds = BTreeMap::from([
        (AgentId(1), Command::Velocity(Vec2::new(0.2, 0.0))),
        (AgentId(2), Command::Velocity(Vec2::new(-0.2, 0.0))),
    ]);
    let r = drive(&mut world, &cmds, 150);
    assert_eq!(r.contacts, vec![Contact::Robots(AgentId(1), AgentId(2))]);
    let (x1, x2) = (
        r.poses[&AgentId(1)].position.x,
        r.poses[&AgentId(2)].position.x,
    );
    assert!(
        (x2 - x1 - 2.0 * R).abs() < 1e-3,
        "gap {}",
        x2 - x1 - 2.0 * R
    );
    assert!((x1 + x2).abs() < 1e-4, "symmetric stop, got {x1} and {x2}");
    let c = &world.counters().contacts;
    assert_eq!(c.robot_robot_contacts, 1);
    assert_eq!(c.robot_wall_contacts, 0);
    let min = c.min_robot_distance.unwrap();
    assert!(
        min > 2.0 * R - 2e-3 && min < 2.0 * R + 1e-3,
        "min distance {min}"
    );
}

#[test]
fn unicycle_follows_v_and_omega_for_a_second() {
    let (v, omega) = (0.1, 0.5);
    let config = WorldConfig::robotarium().with_dt(0.01);
    let mut world = World::new(config, &[(AgentId(3), Pose::new(0.0, 0.0, 0.0))]).unwrap();
    let cmd = BTreeMap::from([(AgentId(3), Command::Unicycle { v, omega })]);
    let r = drive(&mut world, &cmd, 100);
    let p = r.poses[&AgentId(3)];
    let t: f64 = 1.0;
    let expect = Vec2::new(
        v / omega * (omega * t).sin(),
        v / omega * (1.0 - (omega * t).cos()),
    );
    assert!(
        (p.position - expect).norm() < 1e-5,
        "{:?} vs {expect:?}",
        p.position
    );
    assert!((p.heading - omega * t).abs() < 1e-9);
    assert_eq!(r.commands.clipped, 0);
    assert!((r.time - 1.0).abs() < 1e-12);
}

#[test]
fn over_limit_commands_are_clipped_and_counted() {
    let config = si_config(0.2)
        .with_dynamics_for(AgentId(2), Dynamics::Unicycle(UnicycleLimits::robotarium()));
    let robots = [
        (AgentId(1), Pose::new(0.0, 0.0, 0.0)),
        (AgentId(2), Pose::new(0.0, 1.0, 0.0)),
    ];
    let mut world = World::new(config, &robots).unwrap();
    let cmds = BTreeMap::from([
        (AgentId(1), Command::Velocity(Vec2::new(3.0, 4.0))),
        (AgentId(2), Command::Unicycle { v: 5.0, omega: 0.0 }),
    ]);
    let r = world.step(&cmds);
    assert_eq!(r.commands.clipped, 2);
    let dt = world.config().dt;
    let p1 = r.poses[&AgentId(1)].position;
    assert!(
        (p1 - Vec2::new(0.6, 0.8) * 0.2 * dt).norm() < 1e-6,
        "{p1:?}"
    );
    let p2 = r.poses[&AgentId(2)].position;
    assert!((p2.x - 0.2 * dt).abs() < 1e-6, "{p2:?}");
    // Exactly at the limit is not clipping.
    let at_limit = BTreeMap::from([(AgentId(1), Command::Velocity(Vec2::new(0.12, 0.16)))]);
    assert_eq!(world.step(&at_limit).commands.clipped, 0);
    assert_eq!(world.counters().commands.clipped, 2);
}

#[test]
fn nan_mismatched_missing_and_unknown_commands_are_zeroed_and_counted() {
    let config = si_config(0.2);
    let robots = [
        (AgentId(1), Pose::new(0.0, 0.0, 0.0)),
        (AgentId(2), Pose::new(0.5, 0.0, 0.0)),
        (AgentId(3), Pose::new(1.0, 0.0, 0.0)),
    ];
    let mut world = World::new(config, &robots).unwrap();
    let before = world.poses();
    let cmds = BTreeMap::from([
        (AgentId(1), Command::Velocity(Vec2::new(f64::NAN, 0.1))),
        (AgentId(2), Command::Unicycle { v: 0.1, omega: 0.0 }),
        (AgentId(9), Command::Velocity(Vec2::new(0.1, 0.0))),
    ]);
    let mut r = world.step(&cmds);
    r = {
        let again = world.step(&cmds);
        assert_eq!(again.commands, r.commands);
        again
    };
    assert_eq!(r.commands.non_finite, 1);
    assert_eq!(r.commands.mismatched, 1);
    assert_eq!(r.commands.missing, 1);
    assert_eq!(r.commands.unknown_agent, 1);
    assert_eq!(r.commands.clipped, 0);
    for (id, p) in &r.poses {
        assert!(p.position.x.is_finite() && p.position.y.is_finite());
        assert_eq!(p.position, before[id].position, "{id} should not move");
    }
    let total = world.counters().commands;
    assert_eq!(
        (total.non_finite, total.mismatched, total.missing),
        (2, 2, 2)
    );
    let inf = BTreeMap::from([(AgentId(1), Command::Velocity(Vec2::new(f64::INFINITY, 0.0)))]);
    assert_eq!(world.step(&inf).commands.non_finite, 1);
}

/// A small scene with walls, a building and crowding robots, driven by a
/// fixed pseudo-random command sequence.
fn busy_run(reverse_input: bool) -> (Vec<TickReport>, world::WorldCounters) {
    let config = si_config(0.4)
        .with_walls(vec![Segment::new(
            Vec2::new(-1.0, 0.6),
            Vec2::new(1.0, 0.6),
        )])
        .with_buildings(vec![Polygon::rectangle(
            Vec2::new(-0.2, -0.2),
            Vec2::new(0.2, 0.2),
        )])
        .with_dynamics_for(AgentId(4), Dynamics::Unicycle(UnicycleLimits::robotarium()));
    let mut robots: Vec<(AgentId, Pose)> = (0..6)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 6.0;
            (AgentId(i), Pose::new(0.45 * a.cos(), 0.45 * a.sin(), a))
        })
        .collect();
    if reverse_input {
        robots.reverse();
    }
    let mut world = World::new(config, &robots).unwrap();
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut reports = Vec::new();
    for _ in 0..300 {
        let mut cmds = BTreeMap::new();
        for i in 0..6 {
            let c = if i == 4 {
                Command::Unicycle {
                    v: 0.3 * next(),
                    omega: 4.0 * next(),
                }
            } else {
                // Pull towards the centre plus noise: crowding, contacts.
                let p = world.poses()[&AgentId(i)].position;
                Command::Velocity(-p * 0.8 + Vec2::new(next(), next()) * 0.3)
            };
            cmds.insert(AgentId(i), c);
        }
        reports.push(world.step(&cmds));
    }
    (reports, world.counters().clone())
}

fn bits(r: &TickReport) -> Vec<(u32, u64, u64, u64)> {
    r.poses
        .iter()
        .map(|(id, p)| {
            (
                id.0,
                p.position.x.to_bits(),
                p.position.y.to_bits(),
                p.heading.to_bits(),
            )
        })
        .collect()
}

#[test]
fn same_config_and_commands_give_bit_identical_reports() {
    let (a, ca) = busy_run(false);
    let (b, cb) = busy_run(true);
    assert!(
        ca.contacts.robot_robot_contacts > 0 && ca.contacts.robot_wall_contacts > 0,
        "the run must exercise the contact solver: {ca:?}"
    );
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!(bits(ra), bits(rb), "poses differ at tick {}", ra.tick);
        assert_eq!(ra.time.to_bits(), rb.time.to_bits());
        assert_eq!(ra.links, rb.links);
        assert_eq!(ra.contacts, rb.contacts);
        assert_eq!(ra.commands, rb.commands);
    }
    assert_eq!(ca, cb);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

#[test]
fn world_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<World>();
}
