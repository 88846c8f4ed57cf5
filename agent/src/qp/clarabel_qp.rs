//! Clarabel (interior point) as the general QP path.
//!
//! Form: min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ ℝ₊ᵐ (NonnegativeCone), i.e.
//! Ax ≤ b. For the per-robot QP, P = 2I and q = −2û, which is
//! min ‖u − û‖² up to a constant (docs/design.md §3). Clarabel's default
//! tolerances (1e-8) leave u up to ~1e-5 off the exact optimum; the
//! [`tight_settings`] (gap and feasibility at 1e-11) bring it within ~1e-8,
//! which the 1e-6 agreement tests need.

use super::{ActiveRows, Qp2Solution, Qp2Solver, QpError};
use crate::constraints::HalfPlane;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use mission_kit::Vec2;

/// Clarabel settings with tolerances tight enough to act as an oracle.
pub fn tight_settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        tol_feas: 1e-11,
        max_iter: 200,
        ..DefaultSettings::default()
    }
}

/// A QP with diagonal P and sparse inequality rows:
/// min ½xᵀdiag(p)x + qᵀx s.t. Σⱼ A[r][j]·xⱼ ≤ b[r].
#[derive(Clone, Debug, Default)]
pub struct SparseQp {
    pub p_diag: Vec<f64>,
    pub q: Vec<f64>,
    /// (row, column, value) entries of A; repeated entries add up.
    pub a_entries: Vec<(usize, usize, f64)>,
    pub b: Vec<f64>,
}

impl SparseQp {
    /// An empty problem in `n` variables with P = diag(p_diag), q given.
    pub fn new(p_diag: Vec<f64>, q: Vec<f64>) -> Self {
        SparseQp {
            p_diag,
            q,
            a_entries: Vec::new(),
            b: Vec::new(),
        }
    }

    pub fn variables(&self) -> usize {
        self.q.len()
    }

    /// Appends the row Σ coefᵢ·x[colᵢ] ≤ bound; returns its index.
    pub fn push_row(&mut self, coefficients: &[(usize, f64)], bound: f64) -> usize {
        let r = self.b.len();
        self.a_entries
            .extend(coefficients.iter().map(|&(c, v)| (r, c, v)));
        self.b.push(bound);
        r
    }
}

/// Solves a [`SparseQp`] with Clarabel; returns x.
pub fn solve_sparse_qp(qp: &SparseQp, settings: DefaultSettings<f64>) -> Result<Vec<f64>, QpError> {
    solve_with_accuracy(qp, settings).map(|(x, _)| x)
}

/// As [`solve_sparse_qp`], also telling whether Clarabel met its
/// tolerances in full (`Solved`) or only its reduced ones (`AlmostSolved`).
fn solve_with_accuracy(
    qp: &SparseQp,
    settings: DefaultSettings<f64>,
) -> Result<(Vec<f64>, bool), QpError> {
    let n = qp.variables();
    if qp.p_diag.len() != n {
        return Err(QpError::Numerical(format!(
            "P has {} diagonal entries for {n} variables",
            qp.p_diag.len()
        )));
    }
    let m = qp.b.len();
    let idx: Vec<usize> = (0..n).collect();
    let p = CscMatrix::new_from_triplets(n, n, idx.clone(), idx, qp.p_diag.clone());
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    for &(r, c, v) in &qp.a_entries {
        if r >= m || c >= n {
            return Err(QpError::Numerical(format!(
                "entry ({r}, {c}) outside {m}x{n}"
            )));
        }
        ri.push(r);
        ci.push(c);
        vi.push(v);
    }
    let a = CscMatrix::new_from_triplets(m, n, ri, ci, vi);
    let cones: Vec<SupportedConeT<f64>> = if m > 0 {
        vec![NonnegativeConeT(m)]
    } else {
        vec![]
    };
    let mut solver = DefaultSolver::new(&p, &qp.q, &a, &qp.b, &cones, settings)
        .map_err(|e| QpError::Numerical(format!("clarabel setup: {e}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = solver.solution.x.clone();
            if !x.iter().all(|v| v.is_finite()) {
                return Err(QpError::Numerical(
                    "clarabel returned a non-finite x".into(),
                ));
            }
            // Trust, but verify: a "solved" status has been seen with an x
            // far outside the rows (an infeasible problem, after a fallback).
            let mut lhs = vec![0.0; m];
            for &(r, c, v) in &qp.a_entries {
                lhs[r] += v * x[c];
            }
            for (r, (l, b)) in lhs.iter().zip(&qp.b).enumerate() {
                if l - b > 1e-6 * (1.0 + b.abs()) {
                    return Err(QpError::Numerical(format!(
                        "clarabel's {:?} x violates row {r} by {:e}",
                        solver.solution.status,
                        l - b
                    )));
                }
            }
            Ok((x, solver.solution.status == SolverStatus::Solved))
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Err(QpError::Infeasible)
        }
        other => Err(QpError::Numerical(format!("clarabel status {other:?}"))),
    }
}

/// [`solve_sparse_qp`] with fallbacks for Clarabel's numerical failures:
/// 1. [`tight_settings`];
/// 2. the same with equilibration off: clarabel 0.11.1 cycles until
///    `MaxIterations` on some small, well-posed QPs when equilibration is on
///    (a 2-variable, 6-row case whose unconstrained optimum is feasible;
///    found by the solver-agreement property test and kept as the test
///    `clarabel_equilibration_cycles` in `agent/tests/clarabel_quirks.rs`);
/// 3. the same with a shorter step (0.9 of the way to the cone boundary
///    instead of 0.99), which gets through some `InsufficientProgress` stalls;
/// 4. Clarabel's default tolerances (1e-8), for badly scaled problems such
///    as the Robotarium's γh³ rows of far-apart robots (right-hand sides of
///    1e5 and more), where the tight tolerances cannot be met.
///
/// Infeasibility is an answer, not a failure, and is not retried. An
/// `AlmostSolved` answer (reduced accuracy) is kept only if no attempt
/// reaches `Solved`.
pub fn solve_sparse_qp_robust(qp: &SparseQp) -> Result<Vec<f64>, QpError> {
    let attempts = [
        tight_settings(),
        DefaultSettings {
            equilibrate_enable: false,
            ..tight_settings()
        },
        DefaultSettings {
            max_step_fraction: 0.9,
            ..tight_settings()
        },
        quiet_default_settings(),
    ];
    let mut failure = QpError::Numerical("no attempt".into());
    let mut reduced = None;
    for settings in attempts {
        match solve_with_accuracy(qp, settings) {
            Ok((x, true)) => return Ok(x),
            Ok((x, false)) => reduced = reduced.or(Some(x)),
            Err(QpError::Infeasible) => return Err(QpError::Infeasible),
            Err(e) => failure = e,
        }
    }
    reduced.ok_or(failure)
}

/// Clarabel's default tolerances, without its console output.
pub fn quiet_default_settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    }
}

/// The per-robot QP through Clarabel: the general path and the test oracle.
#[derive(Clone, Debug)]
pub struct ClarabelSolver {
    pub settings: DefaultSettings<f64>,
    /// A row counts as active when |aᵀu − b| ≤ this (unit normals).
    pub active_tolerance: f64,
    /// Rows this close to Clarabel's point are polished against.
    pub polish_radius: f64,
}

impl Default for ClarabelSolver {
    fn default() -> Self {
        ClarabelSolver {
            settings: tight_settings(),
            active_tolerance: 1e-7,
            polish_radius: 1e-4,
        }
    }
}

impl Qp2Solver for ClarabelSolver {
    /// Rows are scaled to unit normals first (the same feasible set): rows
    /// whose normals differ 400× in length stall Clarabel at the tight
    /// tolerances (found by the solver-agreement property test). A row with
    /// a zero normal is kept as 0ᵀu ≤ b. The answer is then polished.
    fn solve(&mut self, nominal: Vec2, rows: &[HalfPlane]) -> Result<Qp2Solution, QpError> {
        let unit: Vec<HalfPlane> = rows
            .iter()
            .map(|r| {
                let n = r.a.norm();
                let s = if n > 0.0 { 1.0 / n } else { 1.0 };
                HalfPlane::new(r.a * s, r.b * s)
            })
            .collect();
        let mut qp = SparseQp::new(vec![2.0, 2.0], vec![-2.0 * nominal.x, -2.0 * nominal.y]);
        for r in &unit {
            qp.push_row(&[(0, r.a.x), (1, r.a.y)], r.b);
        }
        let x = match solve_with_accuracy(&qp, self.settings.clone()) {
            Ok((x, true)) => x,
            Err(QpError::Infeasible) => return Err(QpError::Infeasible),
            _ => solve_sparse_qp_robust(&qp)?,
        };
        let u = polish(nominal, &unit, Vec2::new(x[0], x[1]), self.polish_radius);
        let mut active = ActiveRows::default();
        for (k, r) in unit.iter().enumerate() {
            if r.violation(u).abs() <= self.active_tolerance {
                active.push(k);
            }
        }
        Ok(Qp2Solution { u, active })
    }
}

/// Active-set polishing (as OSQP does): the rows within `radius` of
/// Clarabel's point are the candidate active set; the exact projection of
/// û onto each of them alone and onto each pair's vertex is computed, and
/// the feasible one nearest û replaces the interior-point answer. It turns
/// an answer accurate to ~1e-5 (Clarabel's default tolerances, used when
/// the tight ones fail) into one accurate to rounding, whenever Clarabel
/// found the right neighbourhood; otherwise the answer is kept. `unit`
/// rows have unit (or zero) normals.
fn polish(nominal: Vec2, unit: &[HalfPlane], x: Vec2, radius: f64) -> Vec2 {
    let near: Vec<&HalfPlane> = unit
        .iter()
        .filter(|r| r.a.norm_squared() > 0.0 && r.violation(x).abs() <= radius)
        .collect();
    if near.len() > 8 {
        return x;
    }
    let feasible = |u: Vec2| {
        unit.iter()
            .all(|r| r.violation(u) <= 1e-12 * (1.0 + r.b.abs()))
    };
    // The nearest feasible candidate within `radius` of Clarabel's point:
    // polishing refines the answer, it never jumps elsewhere.
    let mut best = f64::INFINITY;
    let mut out = x;
    let mut consider = |u: Vec2| {
        let d = (u - nominal).norm_squared();
        if d < best && (u - x).norm() <= radius && feasible(u) {
            best = d;
            out = u;
        }
    };
    consider(nominal);
    for r in &near {
        consider(nominal - r.a * r.violation(nominal));
    }
    for (i, r) in near.iter().enumerate() {
        for s in &near[i + 1..] {
            let det = r.a.x * s.a.y - r.a.y * s.a.x;
            if det.abs() > 1e-9 {
                consider(Vec2::new(
                    (r.b * s.a.y - r.a.y * s.b) / det,
                    (r.a.x * s.b - r.b * s.a.x) / det,
                ));
            }
        }
    }
    out
}
