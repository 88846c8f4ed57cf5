//! The link graph: range, occlusion, and the rapier ray cast against the
//! pure-geometry reference on random scenes.

use mission_kit::{AgentId, Polygon, Pose, Segment, Vec2, geometry::cross};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::collections::BTreeMap;
use world::{Arena, StaticGeometry, World, WorldConfig, geometric_link_graph};

const R: f64 = 0.055;

fn two_robots_across(config: WorldConfig) -> World {
    let robots = [
        (AgentId(1), Pose::new(-0.2, 0.0, 0.0)),
        (AgentId(2), Pose::new(0.2, 0.0, 0.0)),
    ];
    World::new(config, &robots).unwrap()
}

#[test]
fn a_wall_between_robots_in_range_cuts_the_link_unless_occlusion_is_off() {
    let wall = Segment::new(Vec2::new(0.0, -0.5), Vec2::new(0.0, 0.5));
    let base = WorldConfig::single_integrator(Arena::centered(4.0, 4.0), 0.2)
        .with_radio_range(0.5)
        .with_walls(vec![wall]);

    let occluded = two_robots_across(base.clone().with_occlusion(true));
    let links = occluded.snapshot().links;
    assert_eq!(links.node_count(), 2);
    assert!(
        !links.has_pair(AgentId(1), AgentId(2)),
        "wall must cut the link"
    );
    assert!(!occluded.line_of_sight(Vec2::new(-0.2, 0.0), Vec2::new(0.2, 0.0)));
    assert!(occluded.line_of_sight(Vec2::new(-0.2, 0.6), Vec2::new(0.2, 0.6)));

    let open = two_robots_across(base.clone().with_occlusion(false));
    assert!(open.snapshot().links.has_pair(AgentId(1), AgentId(2)));

    // Out of range, no link either way.
    let far = two_robots_across(base.with_occlusion(false).with_radio_range(0.3));
    assert_eq!(far.snapshot().links.edge_count(), 0);
}

#[test]
fn a_building_between_robots_cuts_the_link() {
    let config = WorldConfig::single_integrator(Arena::centered(4.0, 4.0), 0.2)
        .with_radio_range(1.0)
        .with_buildings(vec![Polygon::rectangle(
            Vec2::new(-0.1, -0.1),
            Vec2::new(0.1, 0.1),
        )]);
    let world = two_robots_across(config);
    assert_eq!(world.snapshot().links.edge_count(), 0);
}

/// A random scene: walls, rotated rectangular buildings, robot candidates.
#[derive(Clone, Debug)]
struct Scene {
    walls: Vec<Segment>,
    buildings: Vec<Polygon>,
    candidates: Vec<Vec2>,
    range: f64,
}

fn point() -> impl Strategy<Value = Vec2> {
    (-1.9..1.9f64, -1.9..1.9f64).prop_map(|(x, y)| Vec2::new(x, y))
}

fn building() -> impl Strategy<Value = Polygon> {
    (
        point(),
        0.05..0.4f64,
        0.05..0.4f64,
        0.0..std::f64::consts::PI,
    )
        .prop_map(|(c, w, h, a)| {
            let (s, co) = a.sin_cos();
            let corners = [(-w, -h), (w, -h), (w, h), (-w, h)];
            Polygon::new(
                corners
                    .iter()
                    .map(|&(x, y)| c + Vec2::new(co * x - s * y, s * x + co * y))
                    .collect(),
            )
        })
}

fn scene() -> impl Strategy<Value = Scene> {
    (
        prop::collection::vec((point(), point()), 0..6),
        prop::collection::vec(building(), 0..3),
        prop::collection::vec(point(), 2..12),
        0.3..3.0f64,
    )
        .prop_map(|(walls, buildings, candidates, range)| Scene {
            walls: walls.into_iter().map(|(a, b)| Segment::new(a, b)).collect(),
            buildings,
            candidates,
            range,
        })
}

/// Whether the segment pq meets occluder s so nearly at an end or so
/// nearly parallel that f32 and f64 may disagree: such pairs are skipped.
fn degenerate(p: Vec2, q: Vec2, s: &Segment) -> bool {
    const EPS: f64 = 1e-4;
    let pq = Segment::new(p, q);
    if s.distance(p) < EPS || s.distance(q) < EPS {
        return true;
    }
    if pq.distance(s.a) < EPS || pq.distance(s.b) < EPS {
        return true;
    }
    let (d1, d2) = (q - p, s.b - s.a);
    pq.intersects(s) && cross(d1, d2).abs() < 1e-3 * d1.norm() * d2.norm()
}

#[derive(Default)]
struct Tally {
    linked: usize,
    occluded: usize,
    skipped: usize,
}

fn check_scene(scene: &Scene, tally: &mut Tally) -> Result<(), TestCaseError> {
    let config = WorldConfig::single_integrator(Arena::centered(4.0, 4.0), 0.2)
        .with_walls(scene.walls.iter().copied().filter(|w| w.a != w.b).collect())
        .with_buildings(scene.buildings.clone())
        .with_radio_range(scene.range)
        .with_occlusion(true);
    let geometry = StaticGeometry::from_config(&config);
    // Keep the candidates a world accepts: clear of walls, buildings and
    // each other.
    let mut robots: Vec<(AgentId, Pose)> = Vec::new();
    for &c in &scene.candidates {
        let clear = geometry.building_containing(c).is_none()
            && geometry.nearest_obstacle(c).is_none_or(|(_, d)| d >= R)
            && robots
                .iter()
                .all(|(_, p)| (p.position - c).norm() >= 2.0 * R);
        if clear {
            robots.push((AgentId(robots.len() as u32), Pose::new(c.x, c.y, 0.0)));
        }
    }
    let world = World::new(config.clone(), &robots)
        .map_err(|e| TestCaseError::fail(format!("world rejected a filtered scene: {e}")))?;
    let report = world.snapshot();
    let positions: BTreeMap<AgentId, Vec2> = report
        .poses
        .iter()
        .map(|(&id, p)| (id, p.position))
        .collect();
    let reference = geometric_link_graph(&positions, config.radio_range, Some(&geometry));
    let in_range_only = geometric_link_graph(&positions, config.radio_range, None);
    prop_assert_eq!(report.links.node_count(), positions.len());
    let ids: Vec<AgentId> = positions.keys().copied().collect();
    for (i, &a) in ids.iter().enumerate() {
        for &b in &ids[i + 1..] {
            let (p, q) = (positions[&a], positions[&b]);
            if !in_range_only.has_pair(a, b) {
                prop_assert!(!report.links.has_pair(a, b));
                continue;
            }
            if geometry.occluders().any(|s| degenerate(p, q, &s)) {
                tally.skipped += 1;
                continue;
            }
            let expect = reference.has_pair(a, b);
            prop_assert_eq!(
                report.links.has_pair(a, b),
                expect,
                "pair {} {} at {:?} {:?}",
                a,
                b,
                p,
                q
            );
            if expect {
                tally.linked += 1;
            } else {
                tally.occluded += 1;
            }
        }
    }
    Ok(())
}

#[test]
fn ray_cast_link_graph_matches_pure_geometry_on_random_scenes() {
    let mut runner = TestRunner::new(Config {
        cases: 400,
        ..Config::default()
    });
    let tally = std::cell::RefCell::new(Tally::default());
    runner
        .run(&scene(), |s| check_scene(&s, &mut tally.borrow_mut()))
        .unwrap();
    let tally = tally.into_inner();
    // The comparison must not be vacuous: both outcomes occur often.
    assert!(
        tally.linked > 200 && tally.occluded > 200,
        "linked {}, occluded {}, skipped {}",
        tally.linked,
        tally.occluded,
        tally.skipped
    );
    assert!(tally.skipped * 100 < tally.linked + tally.occluded);
}
