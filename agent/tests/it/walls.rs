//! Wall rows on a non-convex building: a robot driven straight at the
//! concave corner of an L-shaped building (and along many other headings)
//! never comes closer than the clearance to any wall, up to the Euler
//! discretisation, and never enters the building.

use agent::class_k::ClassK;
use agent::constraints::{Row, input_bound_rows, wall_row};
use agent::safety::SafetyFilter;
use mission_kit::{Polygon, Vec2};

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
    println!("closest approach to the L-shaped building: {worst:.6} m (clearance {clearance} m)");
}
