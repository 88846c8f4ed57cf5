//! Clarabel (interior point) as the general QP path.
//!
//! Form: min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ ℝ₊ᵐ (NonnegativeCone), i.e.
//! Ax ≤ b. For the per-robot QP, P = 2I and q = −2û, which is
//! min ‖u − û‖² up to a constant (DESIGN §2). Clarabel's default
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
            if x.iter().all(|v| v.is_finite()) {
                Ok(x)
            } else {
                Err(QpError::Numerical(
                    "clarabel returned a non-finite x".into(),
                ))
            }
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Err(QpError::Infeasible)
        }
        other => Err(QpError::Numerical(format!("clarabel status {other:?}"))),
    }
}

/// The per-robot QP through Clarabel: the general path and the test oracle.
#[derive(Clone, Debug)]
pub struct ClarabelSolver {
    pub settings: DefaultSettings<f64>,
    /// A row counts as active when |aᵀu − b| ≤ this.
    pub active_tolerance: f64,
}

impl Default for ClarabelSolver {
    fn default() -> Self {
        ClarabelSolver {
            settings: tight_settings(),
            active_tolerance: 1e-7,
        }
    }
}

impl Qp2Solver for ClarabelSolver {
    fn solve(&mut self, nominal: Vec2, rows: &[HalfPlane]) -> Result<Qp2Solution, QpError> {
        let mut qp = SparseQp::new(vec![2.0, 2.0], vec![-2.0 * nominal.x, -2.0 * nominal.y]);
        for r in rows {
            qp.push_row(&[(0, r.a.x), (1, r.a.y)], r.b);
        }
        let x = solve_sparse_qp(&qp, self.settings.clone())?;
        let u = Vec2::new(x[0], x[1]);
        let mut active = ActiveRows::default();
        for (k, r) in rows.iter().enumerate() {
            if r.violation(u).abs() <= self.active_tolerance {
                active.push(k);
            }
        }
        Ok(Qp2Solution { u, active })
    }
}
