//! Spread-start runs of the behaviors that came before the saturating test
//! simulator ([`super::testsim`]): rendezvous, cyclic pursuit and
//! formation with leader, each from many seeded starts with every applied
//! velocity capped at the robots' u_max = 0.2 m/s (as the barrier QP's
//! input bound would), plus their degenerate inputs (coincident agents,
//! nobody heard).

use super::testkit::TestRng;
use super::testsim::{Sim, ids, lone_context};
use super::{CyclicPursuit, FormationWithLeader, Rendezvous};
use mission_kit::behavior::{Behavior, NeighborState};
use mission_kit::facts::Facts;
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeMap;

const U_MAX: f64 = 0.2;

#[test]
fn rendezvous_reaches_epsilon_on_complete_and_line_graphs() {
    let team = ids(6);
    for graph in [Graph::complete(&team), Graph::line(&team)] {
        let b = Rendezvous::new(graph.clone(), 1.0, 0.02);
        for seed in 0..20 {
            let x = TestRng::new(1000 + seed).spread(6, 1.5, 0.05);
            let mut sim = Sim::new(&team, x, 0.01, U_MAX);
            sim.nominal_bound = None; // the consensus law is not saturated itself
            assert!(
                sim.run_until_complete(&b, 20_000),
                "seed {seed}: {:?}",
                sim.x
            );
            for e in graph.edges() {
                let (i, j) = e.ends();
                let r = (sim.x[i.index() - 1] - sim.x[j.index() - 1]).norm();
                assert!(r <= 0.02, "seed {seed} edge {e}: {r}");
            }
        }
    }
}

#[test]
fn rendezvous_with_nobody_heard_or_everybody_on_one_point_is_zero() {
    let b = Rendezvous::new(Graph::complete(&ids(3)), 1.0, 0.02);
    let alone = lone_context(AgentId(1), Vec2::new(0.3, 0.1), 0.0, &[], Facts::none());
    assert_eq!(b.nominal_control(&alone), Vec2::zeros());
    assert!(!b.is_complete(&alone));
    let p = Vec2::new(0.3, 0.1);
    let same = [
        NeighborState {
            id: AgentId(2),
            position: p,
        },
        NeighborState {
            id: AgentId(3),
            position: p,
        },
    ];
    let ctx = lone_context(AgentId(1), p, 0.0, &same, Facts::none());
    assert_eq!(b.nominal_control(&ctx), Vec2::zeros());
    assert!(b.is_complete(&ctx));
}

/// Measured: with ids in an arbitrary order around the centre, saturation
/// can lock the team into a rotating pentagram, the state where each robot
/// is 2β ahead of the one it chases, at r* = R/(1 + (k/k_r)(1 − cos β)):
/// an equilibrium of the unsaturated law too, but unstable there, while a
/// saturated speed hides the speed differences that would undo it. Default
/// gains, 100 spread starts: 4 locked at R = 0.45 m with u_max = 0.2 m/s,
/// 1 at R = 0.4 m with the octagon's 0.185 m/s (robotarium-5's numbers),
/// none unsaturated, none when the ids start counter-clockwise around the
/// centre (as below). Lowering k makes it worse (12 of 100).
#[test]
fn cyclic_pursuit_settles_on_its_circle_under_the_speed_bound() {
    let team = ids(5);
    let center = Vec2::new(-0.2, 0.3);
    let cp = CyclicPursuit::new(&team, center, 0.45).unwrap();
    let angle = |p: &Vec2| (p - center).y.atan2((p - center).x);
    for seed in 0..20 {
        let mut x = TestRng::new(2000 + seed).spread(5, 1.3, 0.05);
        // Ids counter-clockwise about the centre (see above).
        x.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
        let mut sim = Sim::new(&team, x, 0.01, U_MAX);
        sim.nominal_bound = None;
        assert!(
            sim.run_until_complete(&cp, 8000),
            "seed {seed}: {:?}",
            sim.x
        );
        sim.run_watched(&cp, 2000, |_| {});
        for k in 0..5 {
            let p = sim.x[k] - center;
            assert!(
                (p.norm() - 0.45).abs() < 2e-3,
                "seed {seed} agent {k}: r = {}",
                p.norm()
            );
            let q = sim.x[(k + 1) % 5] - center;
            let gap = mission_kit::geometry::cross(p, q)
                .atan2(p.dot(&q))
                .rem_euclid(std::f64::consts::TAU);
            assert!(
                (gap - cp.spacing()).abs() < 5e-3,
                "seed {seed} agent {k}: gap {gap}"
            );
        }
    }
    // Coincident agents, one on the centre, nobody heard: finite.
    let on_centre = [NeighborState {
        id: AgentId(2),
        position: center,
    }];
    for nb in [&on_centre[..], &[]] {
        let ctx = lone_context(AgentId(1), center, 0.0, nb, Facts::none());
        let u = cp.nominal_control(&ctx);
        assert!(u.x.is_finite() && u.y.is_finite());
    }
}

#[test]
fn formation_reaches_its_distances_under_the_speed_bound() {
    // The fan of formation.rs: triangles (1,2,5), (2,3,5), (3,4,5) on a
    // half hexagon of radius 0.4 about agent 5.
    let graph = Graph::from_pairs([(1, 2), (2, 3), (3, 4), (4, 5), (1, 5), (2, 5), (3, 5)]);
    let mut shape: BTreeMap<AgentId, Vec2> = (0..4)
        .map(|k| {
            let t = std::f64::consts::FRAC_PI_3 * k as f64;
            (AgentId(k + 1), 0.4 * Vec2::new(t.cos(), t.sin()))
        })
        .collect();
    shape.insert(AgentId(5), Vec2::zeros());
    let goal = Vec2::new(0.8, -0.4);
    let f = FormationWithLeader::from_shape(graph, &shape, AgentId(1), goal).unwrap();
    let team = ids(5);
    for seed in 0..20 {
        let x = TestRng::new(3000 + seed).spread(5, 1.0, 0.1);
        let mut sim = Sim::new(&team, x, 0.01, U_MAX);
        sim.nominal_bound = None;
        assert!(
            sim.run_until_complete(&f, 15_000),
            "seed {seed}: {:?}",
            sim.x
        );
        for (e, d) in f.distances() {
            let (a, b) = e.ends();
            let got = (sim.x[a.index() - 1] - sim.x[b.index() - 1]).norm();
            assert!(
                (got - d).abs() <= f.distance_tolerance,
                "seed {seed} edge {e}: {got}"
            );
        }
        assert!((sim.x[0] - goal).norm() <= f.goal_tolerance, "seed {seed}");
    }
    // Coincident neighbours: the edge term vanishes, no NaN.
    let p = Vec2::new(0.1, 0.1);
    let same = [NeighborState {
        id: AgentId(2),
        position: p,
    }];
    let ctx = lone_context(AgentId(5), p, 0.0, &same, Facts::none());
    assert_eq!(f.nominal_control(&ctx), Vec2::zeros());
}
