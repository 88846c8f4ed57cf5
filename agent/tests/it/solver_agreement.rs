//! The exact 2-D solver and
//! Clarabel agree to 1e-6 on u over ≥ 10,000 random feasible per-robot
//! problems of 2 to 24 rows, and both report infeasibility on problems
//! built to be infeasible (with a Farkas certificate). A further 10,000
//! degenerate problems check the exact solver against brute-force
//! enumeration.
//!
//! The cases come from a fixed seed (set `PROPTEST_RNG_SEED` for others).
//! A failure is saved, by proptest's default persistence, in
//! `solver_agreement.proptest-regressions` beside this file (the file
//! appears with the first failure: none so far) and replayed first on
//! every later run; commit it with the fix.
//!
//! Clarabel is an interior-point method, and it fails (NumericalError,
//! MaxIterations, or an `AlmostSolved` x outside the rows) on about one
//! 2-D problem in 10⁵ when two rows are nearly duplicates (normals within
//! ~1e-5 rad), found by this test. The oracle comparisons therefore draw
//! problems whose row normals are at least [`MIN_NORMAL_ANGLE`] apart; the
//! exact solver is checked on the near-duplicates too, against
//! enumeration (`exact_matches_enumeration_on_degenerate_problems`).

use agent::HalfPlane;
use agent::qp::{ClarabelSolver, ExactSolver, Qp2Solver, QpError};
use mission_kit::Vec2;
use proptest::prelude::*;

const CASES: u32 = 10_000;

/// 10,000 cases from a fixed seed, so CI sees the same problems every run;
/// `PROPTEST_RNG_SEED=<n>` draws others.
fn config() -> ProptestConfig {
    let default = ProptestConfig::default();
    let rng_seed = if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
        default.rng_seed
    } else {
        proptest::test_runner::RngSeed::Fixed(20_261_213)
    };
    ProptestConfig {
        cases: CASES,
        rng_seed,
        ..default
    }
}

/// The smallest angle between two row normals in the Clarabel comparisons.
const MIN_NORMAL_ANGLE: f64 = 1e-3;

/// Whether every two rows' normals are at least [`MIN_NORMAL_ANGLE`] apart.
fn normals_distinct(rows: &[HalfPlane]) -> bool {
    rows.iter().enumerate().all(|(i, r)| {
        rows[i + 1..].iter().all(|s| {
            let cos = r.a.dot(&s.a) / (r.a.norm() * s.a.norm());
            cos.clamp(-1.0, 1.0).acos() >= MIN_NORMAL_ANGLE
        })
    })
}

fn vec2(range: f64) -> impl Strategy<Value = Vec2> {
    (-range..range, -range..range).prop_map(|(x, y)| Vec2::new(x, y))
}

/// A row beyond a known point `u0`: aᵀu0 + s‖a‖ ≤ b. A third of the rows
/// pass within `tight` of u0 (near-degenerate vertices); the others up to
/// 1.5 further away. With `tight` > 0 the feasible set holds a disc of that
/// radius around u0 (an interior, which an interior-point method needs);
/// with `tight` = 0 several rows meet exactly at u0 and the set may be a
/// single point.
fn row_around(u0: Vec2, tight: f64) -> impl Strategy<Value = HalfPlane> {
    (
        0.0..std::f64::consts::TAU,
        0.05f64..20.0,
        0u8..3,
        0.0f64..1.5,
    )
        .prop_map(move |(theta, norm, kind, margin)| {
            let a = Vec2::new(theta.cos(), theta.sin()) * norm;
            let slack = if kind == 0 { tight } else { tight + margin };
            HalfPlane::new(a, a.dot(&u0) + slack * norm)
        })
}

fn feasible_problem(tight: f64) -> impl Strategy<Value = (Vec2, Vec<HalfPlane>)> {
    (vec2(1.0), vec2(2.0)).prop_flat_map(move |(u0, nominal)| {
        (
            Just(nominal),
            prop::collection::vec(row_around(u0, tight), 2..=24),
        )
    })
}

/// An independent reference for the exact solver: enumerate û, every
/// single-row projection and every pairwise vertex; the feasible candidate
/// nearest û is the projection (the optimum has at most two active rows
/// that determine it). O(m³), fine for a test.
fn brute_force(nominal: Vec2, rows: &[HalfPlane]) -> Option<Vec2> {
    let feasible = |u: Vec2| {
        rows.iter()
            .all(|r| r.violation(u) <= 1e-9 * (1.0 + r.b.abs() + r.a.norm() * u.norm()))
    };
    let mut candidates = vec![nominal];
    for r in rows {
        candidates.push(nominal - r.a * (r.violation(nominal) / r.a.norm_squared()));
    }
    for (i, r) in rows.iter().enumerate() {
        for s in &rows[i + 1..] {
            let det = r.a.x * s.a.y - r.a.y * s.a.x;
            if det.abs() > 1e-12 * r.a.norm() * s.a.norm() {
                candidates.push(Vec2::new(
                    (r.b * s.a.y - r.a.y * s.b) / det,
                    (r.a.x * s.b - r.b * s.a.x) / det,
                ));
            }
        }
    }
    candidates
        .into_iter()
        .filter(|&u| feasible(u))
        .min_by(|a, b| (a - nominal).norm().total_cmp(&(b - nominal).norm()))
}

/// Three rows with λ₁a₁ + λ₂a₂ + λ₃a₃ = 0, λ > 0 and Σλₖbₖ < 0: no u
/// satisfies all three (Farkas), plus random feasible-looking rows.
fn infeasible_problem() -> impl Strategy<Value = (Vec2, Vec<HalfPlane>)> {
    (
        vec2(2.0),
        vec2(1.0),
        (0.0..std::f64::consts::TAU, 0.5f64..3.0),
        (0.0..std::f64::consts::TAU, 0.5f64..3.0),
        (0.2f64..2.0, 0.2f64..2.0, 0.2f64..2.0),
        0.05f64..1.0,
        prop::collection::vec(
            (0.0..std::f64::consts::TAU, 0.1f64..5.0, -1.0f64..1.0),
            0..=21,
        ),
    )
        .prop_map(
            |(nominal, center, (t1, n1), (t2, n2), (l1, l2, l3), gap, extra)| {
                let a1 = Vec2::new(t1.cos(), t1.sin()) * n1;
                let a2 = Vec2::new(t2.cos(), t2.sin()) * n2;
                let a3 = -(a1 * l1 + a2 * l2) / l3;
                // b's such that Σλb = −gap.
                let b1 = a1.dot(&center);
                let b2 = a2.dot(&center);
                let b3 = (-gap - l1 * b1 - l2 * b2) / l3;
                let mut rows = vec![
                    HalfPlane::new(a1, b1),
                    HalfPlane::new(a2, b2),
                    HalfPlane::new(a3, b3),
                ];
                rows.extend(
                    extra
                        .into_iter()
                        .map(|(t, n, b)| HalfPlane::new(Vec2::new(t.cos(), t.sin()) * n, b)),
                );
                (nominal, rows)
            },
        )
        .prop_filter("a₃ not degenerate", |(_, rows)| rows[2].a.norm() > 1e-3)
}

fn max_violation(rows: &[HalfPlane], u: Vec2) -> f64 {
    rows.iter()
        .map(|r| r.violation(u) / r.a.norm())
        .fold(f64::NEG_INFINITY, f64::max)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn exact_and_clarabel_agree_on_feasible_problems(
        (nominal, rows) in feasible_problem(1e-3).prop_filter("near-duplicate rows", |(_, r)| normals_distinct(r))
    ) {
        let exact = ExactSolver::default().solve(nominal, &rows).expect("exact solves a feasible problem");
        let oracle = ClarabelSolver::default().solve(nominal, &rows).expect("clarabel solves a feasible problem");
        let gap = (exact.u - oracle.u).norm();
        prop_assert!(gap <= 1e-6, "‖u_exact − u_clarabel‖ = {gap:e} (exact {:?}, clarabel {:?})", exact.u, oracle.u);
        prop_assert!(max_violation(&rows, exact.u) <= 1e-9, "exact violates a row by {:e}", max_violation(&rows, exact.u));
    }

    /// Degenerate problems (rows meeting exactly at one point, feasible
    /// sets that are a point or a segment) defeat interior-point methods,
    /// so here the reference is the brute-force enumeration.
    #[test]
    fn exact_matches_enumeration_on_degenerate_problems((nominal, rows) in feasible_problem(0.0)) {
        let exact = ExactSolver::default().solve(nominal, &rows).expect("exact solves a feasible problem");
        let reference = brute_force(nominal, &rows).expect("u0 is feasible");
        let gap = (exact.u - reference).norm();
        prop_assert!(gap <= 1e-7, "‖u_exact − u_enumerated‖ = {gap:e}");
    }

    #[test]
    fn both_solvers_report_infeasible(
        (nominal, rows) in infeasible_problem().prop_filter("near-duplicate rows", |(_, r)| normals_distinct(r))
    ) {
        prop_assert_eq!(ExactSolver::default().solve(nominal, &rows).map(|s| s.u), Err(QpError::Infeasible));
        prop_assert_eq!(ClarabelSolver::default().solve(nominal, &rows).map(|s| s.u), Err(QpError::Infeasible));
    }
}

#[test]
fn feasible_nominal_is_returned_unchanged() {
    let rows = [HalfPlane::new(Vec2::new(1.0, 0.0), 1.0)];
    let u = ExactSolver::default()
        .solve(Vec2::new(0.5, 3.0), &rows)
        .unwrap();
    assert_eq!(u.u, Vec2::new(0.5, 3.0));
    assert!(u.active.is_empty());
}

#[test]
fn vertex_optimum_reports_both_active_rows() {
    // Project (1, 1) onto {x ≤ 0, y ≤ 0}: the corner, both rows active.
    let rows = [
        HalfPlane::new(Vec2::new(1.0, 0.0), 0.0),
        HalfPlane::new(Vec2::new(0.0, 1.0), 0.0),
    ];
    let s = ExactSolver::default()
        .solve(Vec2::new(1.0, 1.0), &rows)
        .unwrap();
    assert!(s.u.norm() < 1e-15);
    let mut act = s.active.as_slice().to_vec();
    act.sort();
    assert_eq!(act, vec![0, 1]);
}

#[test]
fn non_finite_rows_are_a_numerical_error_not_a_panic() {
    let rows = [HalfPlane::new(Vec2::new(f64::NAN, 0.0), 0.0)];
    assert!(matches!(
        ExactSolver::default().solve(Vec2::zeros(), &rows),
        Err(QpError::Numerical(_))
    ));
}
