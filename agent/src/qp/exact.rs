//! The exact 2-D solver: projection of û onto {u : aₖᵀu ≤ bₖ}.
//!
//! A dual active-set method (Goldfarb & Idnani, 1983) specialised to the
//! plane. It starts from the unconstrained optimum û with no active rows
//! and repeats: take the most violated row k; solve the QP restricted to
//! the active rows W plus k (at most three rows, by enumerating the
//! candidates {k} and {k, w}, w ∈ W — k is always active there); make the
//! rows tight at that optimum the new W. Each step strictly raises the
//! restricted optimum, so no active set repeats and the loop ends; when no
//! row is violated the restricted optimum is feasible, hence optimal. If the
//! restricted problem has no feasible candidate it is infeasible, and so is
//! the full problem (it has more rows). A step costs O(m); the loop usually
//! ends in one to three steps.

use super::{ActiveRows, Qp2Solution, Qp2Solver, QpError};
use crate::constraints::HalfPlane;
use mission_kit::Vec2;

/// Exact projection solver; holds no state between calls.
#[derive(Clone, Copy, Debug)]
pub struct ExactSolver {
    /// Relative feasibility tolerance: a row counts as satisfied when
    /// aᵀu − b ≤ tol·(1 + |b| + ‖a‖‖u‖).
    pub tolerance: f64,
}

impl Default for ExactSolver {
    fn default() -> Self {
        ExactSolver { tolerance: 1e-10 }
    }
}

impl ExactSolver {
    fn slack_allowed(&self, row: &HalfPlane, u: Vec2) -> f64 {
        self.tolerance * (1.0 + row.b.abs() + row.a.norm() * u.norm())
    }

    fn satisfies(&self, row: &HalfPlane, u: Vec2) -> bool {
        row.violation(u) <= self.slack_allowed(row, u)
    }

    /// The row most violated by `u`, by violation per unit normal.
    fn most_violated(&self, rows: &[HalfPlane], u: Vec2) -> Option<usize> {
        let mut worst = None;
        let mut worst_v = 0.0;
        for (k, row) in rows.iter().enumerate() {
            let v = row.violation(u);
            if v > self.slack_allowed(row, u) {
                let n = row.a.norm();
                let scaled = if n > 0.0 { v / n } else { f64::INFINITY };
                if worst.is_none() || scaled > worst_v {
                    worst = Some(k);
                    worst_v = scaled;
                }
            }
        }
        worst
    }
}

/// Projection of `p` onto the line aᵀu = b (`a` ≠ 0).
fn project_on_line(p: Vec2, row: &HalfPlane) -> Vec2 {
    p - row.a * (row.violation(p) / row.a.norm_squared())
}

/// The point where the lines of `r` and `s` cross, if they are not parallel.
fn intersect_lines(r: &HalfPlane, s: &HalfPlane) -> Option<Vec2> {
    let det = r.a.x * s.a.y - r.a.y * s.a.x;
    let scale = r.a.norm() * s.a.norm();
    if det.abs() <= 1e-12 * scale {
        return None;
    }
    Some(Vec2::new(
        (r.b * s.a.y - r.a.y * s.b) / det,
        (r.a.x * s.b - r.b * s.a.x) / det,
    ))
}

impl Qp2Solver for ExactSolver {
    fn solve(&mut self, nominal: Vec2, rows: &[HalfPlane]) -> Result<Qp2Solution, QpError> {
        if !(nominal.x.is_finite() && nominal.y.is_finite()) {
            return Err(QpError::Numerical("nominal velocity is not finite".into()));
        }
        if let Some(k) = rows
            .iter()
            .position(|r| !(r.a.x.is_finite() && r.a.y.is_finite() && r.b.is_finite()))
        {
            return Err(QpError::Numerical(format!("row {k} is not finite")));
        }
        let mut u = nominal;
        let mut active = ActiveRows::default();
        // Each iteration visits a new active set of size ≤ 2.
        let max_iterations = 2 * rows.len() * rows.len() + 8;
        for _ in 0..max_iterations {
            let Some(k) = self.most_violated(rows, u) else {
                return Ok(Qp2Solution { u, active });
            };
            let rk = &rows[k];
            if rk.a.norm_squared() == 0.0 {
                // 0ᵀu ≤ b with b < 0.
                return Err(QpError::Infeasible);
            }
            // Candidates of the restricted QP over W ∪ {k}, k active.
            let mut best: Option<(f64, Vec2, ActiveRows)> = None;
            let mut consider = |point: Vec2, set: ActiveRows| {
                let in_w = active
                    .as_slice()
                    .iter()
                    .all(|&w| self.satisfies(&rows[w], point));
                if in_w && self.satisfies(rk, point) {
                    let d = (point - nominal).norm_squared();
                    if best.is_none_or(|(bd, _, _)| d < bd) {
                        best = Some((d, point, set));
                    }
                }
            };
            let mut just_k = ActiveRows::default();
            just_k.push(k);
            consider(project_on_line(nominal, rk), just_k);
            for &w in active.as_slice() {
                if let Some(p) = intersect_lines(rk, &rows[w]) {
                    let mut pair = ActiveRows::default();
                    pair.push(k);
                    pair.push(w);
                    consider(p, pair);
                }
            }
            match best {
                Some((_, point, set)) => {
                    u = point;
                    active = set;
                }
                None => return Err(QpError::Infeasible),
            }
        }
        Err(QpError::Numerical(format!(
            "active-set loop did not settle in {max_iterations} steps"
        )))
    }
}
