//! The safety filter's promises, over random inputs: the command is always
//! finite and within u_max, whatever the rows (feasible, infeasible,
//! degenerate) and whatever the nominal (including NaN and ±∞); every
//! relaxation and brake is counted.

use agent::class_k::{ClassK, FiniteTimeAlpha};
use agent::constraints::{Row, collision_row, connectivity_row, input_bound_rows, wall_row};
use agent::safety::{FilterStatus, SafetyFilter};
use mission_kit::{AgentId, Segment, Vec2};
use proptest::prelude::*;

fn nominal() -> impl Strategy<Value = Vec2> {
    prop_oneof![
        8 => (-3.0f64..3.0, -3.0f64..3.0).prop_map(|(x, y)| Vec2::new(x, y)),
        1 => Just(Vec2::new(f64::NAN, 0.0)),
        1 => Just(Vec2::new(f64::INFINITY, -1.0)),
    ]
}

fn neighbours() -> impl Strategy<Value = Vec<(Vec2, bool)>> {
    prop::collection::vec(
        (
            (-2.0f64..2.0, -2.0f64..2.0).prop_map(|(x, y)| Vec2::new(x, y)),
            any::<bool>(),
        ),
        0..10,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3_000, ..ProptestConfig::default() })]

    #[test]
    fn command_is_finite_bounded_and_accounted(
        u_hat in nominal(),
        others in neighbours(),
        wall_y in -1.0f64..1.0,
    ) {
        let x = Vec2::zeros();
        let alpha = FiniteTimeAlpha::new(1.0, 0.5).unwrap();
        let k = ClassK::Linear { gamma: 2.0 };
        let mut rows: Vec<Row> = Vec::new();
        for (i, (p, required)) in others.iter().enumerate() {
            let id = AgentId(i as u32 + 1);
            if *required {
                rows.push(connectivity_row(x, *p, id, 0.5, &alpha));
            }
            rows.push(collision_row(x, *p, id, 0.17, &k));
        }
        let wall = Segment::new(Vec2::new(-1.0, wall_y), Vec2::new(1.0, wall_y));
        rows.push(wall_row(x, &wall, 0, 0.1, &k));
        rows.extend(input_bound_rows(0.2, 8));
        let mut f = SafetyFilter::new(Some(0.2));
        let out = f.filter(u_hat, &rows);
        prop_assert!(out.u.x.is_finite() && out.u.y.is_finite());
        prop_assert!(out.u.norm() <= 0.2 + 1e-9, "‖u‖ = {}", out.u.norm());
        let c = f.counters;
        match out.status {
            FilterStatus::Exact => prop_assert_eq!((c.relaxed, c.braked), (0, 0)),
            FilterStatus::Relaxed { max_slack } => {
                prop_assert_eq!(c.relaxed, 1);
                prop_assert!(max_slack >= 0.0);
                // Hard rows hold at a relaxed command.
                for r in rows.iter().filter(|r| !r.kind.is_soft()) {
                    prop_assert!(r.plane.violation(out.u) <= 1e-6, "hard row {:?} violated", r.kind);
                }
            }
            FilterStatus::Braked => {
                prop_assert_eq!(c.braked, 1);
                prop_assert_eq!(out.u, Vec2::zeros());
            }
        }
    }
}
