//! Tests of the Coverage behavior: the Euler-simulated team reaches an
//! ε-centroidal configuration on convex and non-convex domains, ûᵢ is
//! saturated, limited hearing gives a larger cell, edge cases give no NaN.

use super::*;
use crate::testkit::{TestRng, all_complete, euler};
use crate::voronoi::{GaussianMixture, coverage_cost, partition};
use mission_kit::behavior::NeighborState;
use mission_kit::facts::Facts;
use mission_kit::geometry::Polygon;
use mission_kit::ids::AgentId;

fn poly(pts: &[(f64, f64)]) -> Polygon {
    Polygon::new(pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect())
}

fn l_shape() -> Domain {
    Domain::polygon(poly(&[
        (0.0, 0.0),
        (4.0, 0.0),
        (4.0, 1.5),
        (1.5, 1.5),
        (1.5, 4.0),
        (0.0, 4.0),
    ]))
    .unwrap()
}

/// Two rooms and a corridor: outer 8 m × 5 m, a wall along y = 2.5 with a
/// doorway at 3.0 < x < 3.8 (and gaps of 0.4 m at both ends), and a room
/// wall up from it at x = 4 (the right piece is one ⊥-shaped hole).
fn rooms() -> Domain {
    let left = Polygon::rectangle(Vec2::new(0.4, 2.45), Vec2::new(3.0, 2.55));
    let right = poly(&[
        (3.8, 2.45),
        (7.6, 2.45),
        (7.6, 2.55),
        (4.05, 2.55),
        (4.05, 4.6),
        (3.95, 4.6),
        (3.95, 2.55),
        (3.8, 2.55),
    ]);
    Domain::new(
        Polygon::rectangle(Vec2::zeros(), Vec2::new(8.0, 5.0)),
        vec![left, right],
    )
    .unwrap()
}

fn ids(n: u32) -> Vec<AgentId> {
    (1..=n).map(AgentId).collect()
}

/// Starts bunched in a 0.6 m box around `corner`, at least 0.1 m apart.
fn bunched(n: usize, corner: Vec2, seed: u64) -> Vec<Vec2> {
    TestRng::new(seed)
        .spread(n, 0.3, 0.1)
        .into_iter()
        .map(|p| p + corner)
        .collect()
}

fn ctx<'a>(me: AgentId, position: Vec2, neighbors: &'a [NeighborState]) -> BehaviorContext<'a> {
    BehaviorContext {
        me,
        position,
        heading: 0.0,
        elapsed: 0.0,
        neighbors,
        facts: Facts::none(),
    }
}

fn states(ids: &[AgentId], x: &[Vec2]) -> Vec<NeighborState> {
    ids.iter()
        .zip(x)
        .map(|(&id, &position)| NeighborState { id, position })
        .collect()
}

/// Runs the team until every agent is done; returns (time, costs sampled
/// every second).
fn drive(b: &Coverage, ids: &[AgentId], x: &mut [Vec2], t_max: f64) -> (f64, Vec<f64>) {
    let dt = 0.05;
    let mut t = 0.0;
    let mut costs = vec![coverage_cost(b.domain(), x, b.density(), &b.quadrature)];
    while !all_complete(b, ids, x, t) {
        assert!(t < t_max, "not centroidal after {t_max} s: {x:?}");
        let all = states(ids, x);
        for (i, &id) in ids.iter().enumerate() {
            let u = b.nominal_control(&ctx(id, x[i], &all));
            assert!(u.x.is_finite() && u.y.is_finite());
            assert!(u.norm() <= b.max_speed + 1e-12, "{} > v", u.norm());
        }
        t = euler(b, ids, x, t, dt, 20);
        costs.push(coverage_cost(b.domain(), x, b.density(), &b.quadrature));
    }
    (t, costs)
}

fn assert_centroidal(b: &Coverage, x: &[Vec2]) {
    for (i, c) in partition(b.domain(), x).iter().enumerate() {
        let ci = c.mass_centroid(b.density(), &b.quadrature).unwrap();
        assert!(
            (ci - x[i]).norm() <= b.epsilon + 1e-12,
            "robot {i}: ‖C − x‖ = {}",
            (ci - x[i]).norm()
        );
    }
}

#[test]
fn team_reaches_a_centroidal_configuration_on_an_l_shape() {
    let team = ids(5);
    let b = Coverage::new(Graph::line(&team), l_shape());
    let mut x = bunched(5, Vec2::new(0.5, 0.5), 3);
    let (_, costs) = drive(&b, &team, &mut x, 300.0);
    assert_centroidal(&b, &x);
    assert!(
        costs.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-9)),
        "{costs:?}"
    );
}

#[test]
fn team_covers_rooms_with_a_density() {
    let team = ids(6);
    let density = GaussianMixture {
        floor: 0.2,
        bumps: vec![crate::voronoi::Bump {
            center: Vec2::new(6.5, 4.0),
            sigma: 1.0,
            weight: 1.0,
        }],
    };
    let mut b = Coverage::new(Graph::line(&team), rooms()).with_density(Arc::new(density));
    b.max_speed = 0.5;
    b.quadrature = Quadrature::new(0.2);
    let mut x = bunched(6, Vec2::new(1.0, 1.0), 8);
    let (_, costs) = drive(&b, &team, &mut x, 400.0);
    assert_centroidal(&b, &x);
    assert!(costs.last().unwrap() < &(0.5 * costs[0]));
}

#[test]
fn an_agent_that_hears_fewer_neighbours_computes_a_larger_cell() {
    let d = l_shape();
    let team = ids(4);
    let x = [
        Vec2::new(0.5, 0.5),
        Vec2::new(1.0, 2.5),
        Vec2::new(3.0, 0.7),
        Vec2::new(1.2, 1.2),
    ];
    let b = Coverage::new(Graph::line(&team), d.clone());
    let all = states(&team, &x);
    let full = b.local_cell(&ctx(team[0], x[0], &all));
    let partial = b.local_cell(&ctx(team[0], x[0], &all[..2]));
    assert!(
        partial.area() > full.area() + 0.1,
        "{} vs {}",
        partial.area(),
        full.area()
    );
    // The true cell is inside the one computed from less information.
    for p in &full.pieces {
        let c = p.centroid();
        assert!(partial.pieces.iter().any(|q| {
            q.edges()
                .all(|e| mission_kit::geometry::cross(e.b - e.a, c - e.a) >= -1e-12)
        }));
    }
    // So its target differs from the full-information centroid.
    let tf = b.target(&ctx(team[0], x[0], &all)).unwrap();
    let tp = b.target(&ctx(team[0], x[0], &all[..2])).unwrap();
    assert!((tf - tp).norm() > 0.05);
}

#[test]
fn degenerate_agents_get_finite_commands() {
    let team = ids(3);
    let b = Coverage::new(Graph::line(&team), l_shape());
    // Two agents on the same spot: opposite-ish pushes, not NaN.
    let p = Vec2::new(0.6, 0.6);
    let x = [p, p, Vec2::new(3.0, 1.0)];
    let all = states(&team, &x);
    let u1 = b.nominal_control(&ctx(team[0], p, &all));
    let u2 = b.nominal_control(&ctx(team[1], p, &all));
    assert!(u1.norm() > 0.0 && u2.norm() > 0.0 && (u1 - u2).norm() > 1e-3);
    // An agent far outside the domain with an empty cell is drawn in.
    let x = [
        Vec2::new(0.6, 0.6),
        Vec2::new(1.0, 3.0),
        Vec2::new(20.0, 20.0),
    ];
    let all = states(&team, &x);
    let u = b.nominal_control(&ctx(team[2], x[2], &all));
    assert!(u.dot(&(Vec2::new(4.0, 1.5) - x[2])) > 0.0, "{u}");
    assert!(!b.is_complete(&ctx(team[2], x[2], &all)));
    // A NaN position: zero command, not done.
    let u = b.nominal_control(&ctx(team[0], Vec2::new(f64::NAN, 0.0), &all));
    assert_eq!(u, Vec2::zeros());
    assert!(!b.is_complete(&ctx(team[0], Vec2::new(f64::NAN, 0.0), &all)));
    // A neighbour at NaN is ignored.
    let mut noisy = all.clone();
    noisy[1].position = Vec2::new(f64::NAN, f64::NAN);
    let u = b.nominal_control(&ctx(team[0], x[0], &noisy));
    assert!(u.x.is_finite() && u.y.is_finite());
}

#[test]
fn parameters_are_listed_with_units() {
    let b = Coverage::new(Graph::line(&ids(2)), l_shape());
    let names: Vec<_> = b.parameters().iter().map(|p| p.name).collect();
    assert_eq!(
        names,
        ["gain", "max_speed", "epsilon", "quadrature_max_edge"]
    );
    assert_eq!(b.name(), "voronoi-coverage");
    assert_eq!(b.required_graph().edge_count(), 1);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// Whatever the team's positions (inside, outside, on top of each
    /// other) and whoever is heard, ûᵢ is finite and within v.
    #[test]
    fn command_is_finite_and_saturated_anywhere(
        pts in proptest::collection::vec((-2.0f64..6.0, -2.0f64..6.0), 1..7),
        heard in proptest::collection::vec(proptest::bool::ANY, 7),
        dup in proptest::bool::ANY,
    ) {
        let mut x: Vec<Vec2> = pts.iter().map(|&(a, b)| Vec2::new(a, b)).collect();
        if dup {
            x.push(x[0]);
        }
        let team = ids(x.len() as u32);
        let b = Coverage::new(Graph::line(&team), l_shape());
        let all = states(&team, &x);
        for (i, &id) in team.iter().enumerate() {
            let some: Vec<NeighborState> =
                all.iter().enumerate().filter(|(j, _)| heard[*j % 7]).map(|(_, n)| *n).collect();
            for nb in [&all, &some] {
                let u = b.nominal_control(&ctx(id, x[i], nb));
                proptest::prop_assert!(u.x.is_finite() && u.y.is_finite());
                proptest::prop_assert!(u.norm() <= b.max_speed + 1e-12);
            }
        }
    }
}
