//! The safety filter's promises over random inputs, each checked against
//! an oracle that does not share the filter's code:
//!
//! - the command is always finite and within u_max, whatever the rows
//!   (feasible, infeasible, none, one, zero normals from coincident
//!   robots, nearly infeasible, NaN) and whatever the nominal (NaN, ±∞);
//! - exact path: every row holds at the command, and the command is the
//!   projection of the nominal onto the rows (the KKT conditions: a
//!   non-negative combination of at most two tight rows' normals cancels
//!   ∇‖u − û‖², Carathéodory in the plane);
//! - relaxed path: every hard row holds, and the rows without slack had no
//!   common point (a brute-force search over every pair of rows' corner);
//! - braked path: the hard rows alone had no common point;
//! - each step is counted once under its path.

use agent::class_k::{ClassK, FiniteTimeAlpha};
use agent::constraints::{
    HalfPlane, Row, RowKind, collision_row, connectivity_row, input_bound_rows, wall_row,
};
use agent::safety::{FilterStatus, SafetyFilter};
use mission_kit::{AgentId, Segment, Vec2};
use proptest::prelude::*;

/// Rows tighter than this at u count as holding (solver round-off).
const HOLDS: f64 = 1e-7;

fn nominal() -> impl Strategy<Value = Vec2> {
    prop_oneof![
        8 => (-3.0f64..3.0, -3.0f64..3.0).prop_map(|(x, y)| Vec2::new(x, y)),
        1 => Just(Vec2::new(f64::NAN, 0.0)),
        1 => Just(Vec2::new(f64::INFINITY, -1.0)),
    ]
}

/// Neighbours: anywhere near, some on top of the robot (a zero normal),
/// some required (a connectivity row).
fn neighbours() -> impl Strategy<Value = Vec<(Vec2, bool)>> {
    let at = prop_oneof![
        9 => (-2.0f64..2.0, -2.0f64..2.0).prop_map(|(x, y)| Vec2::new(x, y)),
        1 => Just(Vec2::zeros()),
    ];
    prop::collection::vec((at, any::<bool>()), 0..10)
}

/// The rows of one random problem; `bound` adds the input-bound octagon.
fn rows_of(others: &[(Vec2, bool)], wall_y: Option<f64>, bound: bool) -> Vec<Row> {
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
    if let Some(y) = wall_y {
        let wall = Segment::new(Vec2::new(-1.0, y), Vec2::new(1.0, y));
        rows.push(wall_row(x, &wall, 0, 0.1, &k));
    }
    if bound {
        rows.extend(input_bound_rows(0.2, 8));
    }
    rows
}

/// Whether some u satisfies every plane with `margin` to spare
/// (aᵀu ≤ b − margin): brute force over every pair of planes' corner, and
/// the origin and each plane's closest point to it (for sets without a
/// corner). A non-empty intersection of half-planes bounded by the
/// octagon has a corner, so this finds one when there is one.
fn feasible(planes: &[HalfPlane], margin: f64) -> bool {
    let ok = |u: Vec2| planes.iter().all(|p| p.violation(u) <= -margin + 1e-12);
    let mut candidates = vec![Vec2::zeros()];
    for p in planes {
        let n = p.a.norm_squared();
        if n > 0.0 {
            candidates.push(p.a * ((p.b - margin) / n));
        }
    }
    for (i, p) in planes.iter().enumerate() {
        for q in &planes[i + 1..] {
            let det = p.a.x * q.a.y - p.a.y * q.a.x;
            if det.abs() < 1e-14 {
                continue;
            }
            let (bp, bq) = (p.b - margin, q.b - margin);
            candidates.push(Vec2::new(
                (bp * q.a.y - bq * p.a.y) / det,
                (p.a.x * bq - q.a.x * bp) / det,
            ));
        }
    }
    candidates.into_iter().any(ok)
}

/// The KKT conditions of min ‖u − û‖² s.t. rows at `u`: some non-negative
/// λ over at most two rows tight at u gives 2(u − û) + Σ λₖ aₖ = 0.
fn is_projection(u: Vec2, nominal: Vec2, planes: &[HalfPlane]) -> bool {
    let g = 2.0 * (u - nominal);
    let scale = 1.0 + g.norm();
    if g.norm() <= 1e-6 * scale {
        return true;
    }
    let tight: Vec<Vec2> = (planes.iter())
        .filter(|p| p.violation(u).abs() <= 1e-6 && p.a.norm() > 0.0)
        .map(|p| p.a)
        .collect();
    let single = tight.iter().any(|a| {
        // g = −λ a with λ ≥ 0.
        let l = -g.dot(a) / a.norm_squared();
        l >= -1e-9 && (g + l * a).norm() <= 1e-6 * scale
    });
    let pair = || {
        tight.iter().enumerate().any(|(i, a)| {
            tight[i + 1..].iter().any(|b| {
                let det = a.x * b.y - a.y * b.x;
                if det.abs() < 1e-12 {
                    return false;
                }
                // λa·a + λb·b = −g.
                let la = (-g.x * b.y + g.y * b.x) / det;
                let lb = (-a.x * g.y + a.y * g.x) / det;
                la >= -1e-9 && lb >= -1e-9
            })
        })
    };
    single || pair()
}

fn hard(rows: &[Row]) -> Vec<HalfPlane> {
    (rows.iter())
        .filter(|r| !r.kind.is_soft())
        .map(|r| r.plane)
        .collect()
}

fn all(rows: &[Row]) -> Vec<HalfPlane> {
    rows.iter().map(|r| r.plane).collect()
}

/// Checks one filter step against the oracles above.
fn check(u_hat: Vec2, rows: &[Row], u_max: Option<f64>) -> Result<(), TestCaseError> {
    let mut f = SafetyFilter::new(u_max);
    let out = f.filter(u_hat, rows);
    prop_assert!(out.u.x.is_finite() && out.u.y.is_finite());
    if let Some(m) = u_max {
        prop_assert!(out.u.norm() <= m + 1e-9, "‖u‖ = {}", out.u.norm());
    }
    let nominal = if u_hat.x.is_finite() && u_hat.y.is_finite() {
        u_hat
    } else {
        prop_assert_eq!(f.counters.nonfinite_nominal, 1);
        Vec2::zeros()
    };
    let c = f.counters;
    prop_assert_eq!(c.steps, 1);
    match out.status {
        FilterStatus::Exact => {
            prop_assert_eq!((c.relaxed, c.braked), (0, 0));
            for r in rows {
                prop_assert!(
                    r.plane.violation(out.u) <= HOLDS,
                    "row {:?} violated by {} at the exact command",
                    r.kind,
                    r.plane.violation(out.u)
                );
            }
            prop_assert!(
                is_projection(out.u, nominal, &all(rows)),
                "u = {:?} is not the projection of {:?}",
                out.u,
                nominal
            );
        }
        FilterStatus::Relaxed { max_slack } => {
            prop_assert_eq!((c.relaxed, c.braked), (1, 0));
            prop_assert!(max_slack >= 0.0);
            for r in rows.iter().filter(|r| !r.kind.is_soft()) {
                prop_assert!(
                    r.plane.violation(out.u) <= 1e-6,
                    "hard row {:?} violated",
                    r.kind
                );
            }
            prop_assert!(
                !feasible(&all(rows), 1e-6),
                "relaxed, but every row holds with room at some u"
            );
        }
        FilterStatus::Braked => {
            prop_assert_eq!(c.braked, 1);
            prop_assert_eq!(out.u, Vec2::zeros());
            prop_assert!(
                !feasible(&hard(rows), 1e-6),
                "braked, but every hard row holds with room at some u"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3_000, ..ProptestConfig::default() })]

    #[test]
    fn every_path_is_checked_against_its_oracle(
        u_hat in nominal(),
        others in neighbours(),
        wall_y in prop::option::of(-1.0f64..1.0),
    ) {
        check(u_hat, &rows_of(&others, wall_y, true), Some(0.2))?;
    }

    /// Without the input bound, and with zero or one row.
    #[test]
    fn few_rows_without_a_bound(
        u_hat in nominal(),
        others in prop::collection::vec(
            ((-2.0f64..2.0, -2.0f64..2.0).prop_map(|(x, y)| Vec2::new(x, y)), Just(false)),
            0..2,
        ),
    ) {
        check(u_hat, &rows_of(&others, None, false), None)?;
    }

    /// Two opposite rows a hair apart, on either side of feasible.
    #[test]
    fn nearly_infeasible_pairs(
        u_hat in nominal(),
        angle in 0.0f64..std::f64::consts::TAU,
        gap in -1e-6f64..1e-6,
        soft in any::<bool>(),
    ) {
        let n = Vec2::new(angle.cos(), angle.sin());
        let kind = if soft {
            RowKind::Connectivity { peer: AgentId(1) }
        } else {
            RowKind::Collision { peer: AgentId(1) }
        };
        let row = |a: Vec2, b: f64, kind: RowKind| Row { plane: HalfPlane::new(a, b), kind, h: 0.0 };
        let mut rows = vec![
            row(n, 0.05, kind),
            row(-n, -0.05 + gap, RowKind::Collision { peer: AgentId(2) }),
        ];
        rows.extend(input_bound_rows(0.2, 8));
        check(u_hat, &rows, Some(0.2))?;
    }

    /// A row with a NaN in it never puts a NaN out.
    #[test]
    fn nan_rows_never_reach_the_command(
        u_hat in nominal(),
        others in neighbours(),
        which in 0usize..3,
    ) {
        let mut rows = rows_of(&others, Some(0.5), true);
        let bad = HalfPlane::new(
            if which == 0 { Vec2::new(f64::NAN, 1.0) } else { Vec2::new(1.0, 0.0) },
            if which == 1 { f64::NAN } else if which == 2 { f64::INFINITY } else { 0.0 },
        );
        rows.insert(0, Row { plane: bad, kind: RowKind::Collision { peer: AgentId(99) }, h: 0.0 });
        let mut f = SafetyFilter::new(Some(0.2));
        let out = f.filter(u_hat, &rows);
        prop_assert!(out.u.x.is_finite() && out.u.y.is_finite());
        prop_assert!(out.u.norm() <= 0.2 + 1e-9);
    }
}

/// The exact path's answer is the projection, not the nominal: a
/// nominal that breaks a row comes back on the row, at the point closest
/// to it (by hand: û = (0.3, 0) against u_x ≤ 0.1 gives (0.1, 0)).
#[test]
fn the_exact_path_projects_a_nominal_that_breaks_a_row() {
    let row = Row {
        plane: HalfPlane::new(Vec2::new(1.0, 0.0), 0.1),
        kind: RowKind::Collision { peer: AgentId(1) },
        h: 0.0,
    };
    let mut f = SafetyFilter::new(None);
    let out = f.filter(Vec2::new(0.3, 0.05), &[row]);
    assert_eq!(out.status, FilterStatus::Exact);
    assert!((out.u - Vec2::new(0.1, 0.05)).norm() < 1e-12, "{:?}", out.u);
    assert_eq!(out.active, vec![0]);
}

/// The oracles themselves, on cases solved by hand.
#[test]
fn the_oracles_answer_cases_solved_by_hand() {
    let x_le = |b: f64| HalfPlane::new(Vec2::new(1.0, 0.0), b);
    let x_ge = |b: f64| HalfPlane::new(Vec2::new(-1.0, 0.0), -b);
    // 0.1 ≤ x ≤ 0.2: feasible, with room 0.05 but not 0.06.
    assert!(feasible(&[x_le(0.2), x_ge(0.1)], 0.0));
    assert!(feasible(&[x_le(0.2), x_ge(0.1)], 0.05 - 1e-9));
    assert!(!feasible(&[x_le(0.2), x_ge(0.1)], 0.06));
    // x ≤ 0.1 and x ≥ 0.2: empty.
    assert!(!feasible(&[x_le(0.1), x_ge(0.2)], 0.0));
    // A zero normal: 0 ≤ b holds for b ≥ 0 only.
    assert!(feasible(&[HalfPlane::new(Vec2::zeros(), 0.0)], 0.0));
    assert!(!feasible(&[HalfPlane::new(Vec2::zeros(), -1.0)], 0.0));
    // Projection of (0.3, 0) onto x ≤ 0.1 is (0.1, 0); (0, 0) is not.
    let rows = [x_le(0.1)];
    assert!(is_projection(
        Vec2::new(0.1, 0.0),
        Vec2::new(0.3, 0.0),
        &rows
    ));
    assert!(!is_projection(
        Vec2::new(0.1, 0.1),
        Vec2::new(0.3, 0.0),
        &rows
    ));
    assert!(!is_projection(
        Vec2::new(0.0, 0.0),
        Vec2::new(0.3, 0.0),
        &rows
    ));
    // A corner: x ≤ 0.1, y ≤ 0.1, from (1, 1).
    let corner = [x_le(0.1), HalfPlane::new(Vec2::new(0.0, 1.0), 0.1)];
    assert!(is_projection(
        Vec2::new(0.1, 0.1),
        Vec2::new(1.0, 1.0),
        &corner
    ));
}
