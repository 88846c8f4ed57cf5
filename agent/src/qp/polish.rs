//! Active-set polishing of a [`SparseQp`] answer (as OSQP polishes): the
//! interior-point x is accurate to Clarabel's tolerances (~1e-6 on the team
//! QP), never exact, so a vertex optimum — an input-bound side and a pair
//! row both active, say — comes back a little inside it. Here the rows
//! nearly tight at x are taken as the active set S and the equality QP
//!
//! min ½xᵀPx + qᵀx  s.t.  A_S x = b_S
//!
//! is solved exactly (P diagonal: x* = x̂ − P⁻¹A_Sᵀλ with
//! (A_S P⁻¹ A_Sᵀ)λ = A_S x̂ − b_S, x̂ = −P⁻¹q). A row whose multiplier comes
//! out negative is not active at the optimum and leaves S (a primal
//! active-set step). x* replaces x only if it satisfies every row and its
//! objective is no worse than x's: polishing refines an answer, it never
//! trades it for a worse one. With λ ≥ 0 and every row satisfied x* meets
//! the KKT conditions, so it is the optimum to rounding.

use super::SparseQp;
use nalgebra::{DMatrix, DVector};

/// Rows within this (relative) slack of x are candidates for the active set.
const ACTIVE_SLACK: f64 = 1e-5;
/// Above this many candidate rows the dense solve is skipped (k³ cost).
const MAX_ACTIVE: usize = 256;

/// The polished answer, or `x` itself when polishing cannot improve it.
pub fn polish_sparse(qp: &SparseQp, x: &[f64]) -> Vec<f64> {
    let n = qp.variables();
    let m = qp.b.len();
    if x.len() != n || qp.p_diag.iter().any(|&p| p <= 0.0) {
        return x.to_vec();
    }
    // Rows as sparse lists, and their values at x.
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    for &(r, c, v) in &qp.a_entries {
        rows[r].push((c, v));
    }
    let dot = |row: &[(usize, f64)], y: &[f64]| row.iter().map(|&(c, v)| v * y[c]).sum::<f64>();
    let norm = |row: &[(usize, f64)]| row.iter().map(|&(_, v)| v * v).sum::<f64>().sqrt();
    let mut active: Vec<usize> = (0..m)
        .filter(|&r| {
            let a = norm(&rows[r]);
            a > 0.0 && (dot(&rows[r], x) - qp.b[r]).abs() <= ACTIVE_SLACK * (a + qp.b[r].abs())
        })
        .collect();
    if active.is_empty() || active.len() > MAX_ACTIVE {
        return x.to_vec();
    }
    let p_inv: Vec<f64> = qp.p_diag.iter().map(|p| 1.0 / p).collect();
    let free: Vec<f64> = (0..n).map(|i| -qp.q[i] * p_inv[i]).collect();
    let objective = |y: &[f64]| {
        (0..n)
            .map(|i| 0.5 * qp.p_diag[i] * y[i] * y[i] + qp.q[i] * y[i])
            .sum::<f64>()
    };
    let feasible =
        |y: &[f64]| (0..m).all(|r| dot(&rows[r], y) - qp.b[r] <= 1e-12 * (1.0 + qp.b[r].abs()));

    while !active.is_empty() {
        let k = active.len();
        // M = A_S P⁻¹ A_Sᵀ over the columns the rows share.
        let mut gram = DMatrix::<f64>::zeros(k, k);
        let mut dense_cols: Vec<Vec<f64>> = Vec::with_capacity(k);
        for &r in &active {
            let mut d = vec![0.0; n];
            for &(c, v) in &rows[r] {
                d[c] += v;
            }
            dense_cols.push(d);
        }
        for a in 0..k {
            for b in a..k {
                let s: f64 = rows[active[b]]
                    .iter()
                    .map(|&(c, v)| dense_cols[a][c] * v * p_inv[c])
                    .sum();
                gram[(a, b)] = s;
                gram[(b, a)] = s;
            }
        }
        let rhs = DVector::from_iterator(k, active.iter().map(|&r| dot(&rows[r], &free) - qp.b[r]));
        let Some(lambda) = gram.clone().cholesky().map(|c| c.solve(&rhs)) else {
            // Dependent rows (more active rows than the vertex needs): the
            // multipliers are not unique; keep the interior-point answer.
            return x.to_vec();
        };
        let (worst, min_lambda) = lambda.iter().enumerate().fold(
            (0, f64::INFINITY),
            |(w, m), (i, &l)| if l < m { (i, l) } else { (w, m) },
        );
        if min_lambda < -1e-12 * (1.0 + lambda.amax()) {
            active.remove(worst);
            continue;
        }
        let mut y = free.clone();
        for (a, d) in dense_cols.iter().enumerate() {
            for c in 0..n {
                y[c] -= p_inv[c] * d[c] * lambda[a];
            }
        }
        if y.iter().all(|v| v.is_finite()) && feasible(&y) && objective(&y) <= objective(x) + 1e-12
        {
            return y;
        }
        return x.to_vec();
    }
    x.to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vertex_answer_a_little_inside_comes_back_exact() {
        // min ‖x − (1, 1)‖² s.t. x₀ ≤ 0.5, x₁ ≤ 0.25: the vertex (0.5, 0.25).
        let mut qp = SparseQp::new(vec![2.0, 2.0], vec![-2.0, -2.0]);
        qp.push_row(&[(0, 1.0)], 0.5);
        qp.push_row(&[(1, 1.0)], 0.25);
        let y = polish_sparse(&qp, &[0.5 - 3e-7, 0.25 - 1e-6]);
        assert!(
            (y[0] - 0.5).abs() < 1e-15 && (y[1] - 0.25).abs() < 1e-15,
            "{y:?}"
        );
    }

    #[test]
    fn a_nearly_tight_row_that_is_not_active_leaves_the_set() {
        // Optimum (0.5, 0.2) on x₀ ≤ 0.5 only; x₁ ≤ 0.2 + 1e-7 is nearly
        // tight but its multiplier would be negative if forced.
        let mut qp = SparseQp::new(vec![2.0, 2.0], vec![-2.0, -0.4]);
        qp.push_row(&[(0, 1.0)], 0.5);
        qp.push_row(&[(1, 1.0)], 0.2 + 1e-7);
        let y = polish_sparse(&qp, &[0.5 - 1e-7, 0.2]);
        assert!(
            (y[0] - 0.5).abs() < 1e-15 && (y[1] - 0.2).abs() < 1e-15,
            "{y:?}"
        );
    }

    #[test]
    fn a_worse_or_infeasible_candidate_is_not_taken() {
        // No row near x: nothing to polish against.
        let mut qp = SparseQp::new(vec![2.0], vec![0.0]);
        qp.push_row(&[(0, 1.0)], 1.0);
        assert_eq!(polish_sparse(&qp, &[1e-9]), vec![1e-9]);
    }
}
