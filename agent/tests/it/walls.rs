//! Obstacle rows in closed loop. Wall rows on a non-convex building: a
//! robot driven straight at the concave corner of an L-shaped building
//! (and along many other headings) never comes closer than the clearance
//! to any wall, up to the Euler discretisation, and never enters the
//! building. The paper's ellipse barrier: robots sent through a rotated
//! ellipse to goals behind it never enter it, and reach the goals by
//! sliding round it.

use agent::class_k::ClassK;
use agent::constraints::{Row, ellipse_row, input_bound_rows, wall_row};
use agent::safety::SafetyFilter;
use mission_kit::{Ellipse, Polygon, Vec2};

#[test]
fn a_robot_aimed_at_an_l_shaped_building_keeps_its_clearance() {
    // An L: the square [0,2]² minus [1,2]²; its concave corner is (1,1).
    let l_shape = Polygon::new(vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(2.0, 0.0),
        Vec2::new(2.0, 1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, 2.0),
        Vec2::new(0.0, 2.0),
    ]);
    assert!(l_shape.is_simple());
    let walls: Vec<_> = l_shape.edges().collect();
    let (clearance, dt) = (0.1, 0.01);
    let alpha = ClassK::Linear { gamma: 5.0 };
    let mut worst: f64 = f64::INFINITY;
    for k in 0..24 {
        // Start on a circle around the notch, aim through the corner.
        let t = std::f64::consts::FRAC_PI_2 * (k as f64 / 23.0);
        let mut x = Vec2::new(1.0, 1.0) + Vec2::new(t.cos(), t.sin()) * 1.2;
        let goal = Vec2::new(0.5, 0.5);
        let mut filter = SafetyFilter::new(Some(0.2));
        for _ in 0..2_000 {
            let mut rows: Vec<Row> = walls
                .iter()
                .enumerate()
                .map(|(i, w)| wall_row(x, w, i, clearance, &alpha))
                .collect();
            rows.extend(input_bound_rows(0.2, 8));
            let out = filter.filter((goal - x) * 2.0, &rows);
            x += out.u * dt;
            let d = walls
                .iter()
                .map(|w| w.distance(x))
                .fold(f64::INFINITY, f64::min);
            worst = worst.min(d);
            assert!(
                !l_shape.contains(x),
                "start {k}: robot entered the building at {x:?}"
            );
        }
        assert_eq!(filter.counters.braked, 0);
    }
    // Linear α: each step can lose at most dt²‖u‖²-order distance.
    assert!(
        worst >= clearance - 1e-3,
        "closest approach {worst} m < clearance {clearance} m"
    );
}

#[test]
fn robots_sent_through_an_ellipse_go_round_it() {
    // P = [[4, 1], [1, 25]]: semi-axes about 0.5 m and 0.2 m, rotated.
    let mut e = Ellipse::axis_aligned(Vec2::new(0.0, 0.0), 0.5, 0.2);
    e.shape[(0, 1)] = 1.0;
    e.shape[(1, 0)] = 1.0;
    let h = |x: Vec2| x.dot(&(e.shape * x)) - 1.0;
    let (dt, gamma) = (0.01, 5.0);
    let alpha = ClassK::Linear { gamma };
    let mut worst = f64::INFINITY;
    for k in 0..12 {
        // From a circle of 1.5 m to the point opposite, a little off the
        // line through the centre so the robot slides round, not stops.
        let t = std::f64::consts::TAU * k as f64 / 12.0;
        let dir = Vec2::new(t.cos(), t.sin());
        let side = Vec2::new(-dir.y, dir.x) * 0.05;
        let mut x = dir * 1.5 + side;
        let goal = -dir * 1.5 + side;
        let mut filter = SafetyFilter::new(Some(0.2));
        for _ in 0..6_000 {
            let mut rows = vec![ellipse_row(x, &e, 0, &alpha)];
            rows.extend(input_bound_rows(0.2, 8));
            let out = filter.filter((goal - x) * 2.0, &rows);
            x += out.u * dt;
            worst = worst.min(h(x));
        }
        assert!(
            (x - goal).norm() < 0.01,
            "start {k}: stopped at {x:?}, goal {goal:?}"
        );
        assert_eq!(filter.counters.braked, 0, "start {k}");
    }
    // h ≥ 0 outside. Each step holds u over dt: with α(h) = γh the
    // sampled barrier keeps h ≥ (1 − γ·dt)·h − O(dt²‖u‖²‖P‖), here
    // 0.01²·0.2²·25 = 1e-4.
    assert!(worst >= -1e-4, "entered the ellipse: h = {worst}");
}
