//! The per-robot QP of the paper (Section III):
//! min ‖u − û‖² s.t. aₖᵀu ≤ bₖ, in the robot's 2-D velocity.
//!
//! Two solvers sit behind [`Qp2Solver`]:
//! - [`ExactSolver`]: the hot path. The problem is the Euclidean projection
//!   of û onto a convex polygon, solved exactly by a dual active-set method
//!   (Goldfarb–Idnani, specialised to the plane: at most two rows active).
//! - [`ClarabelSolver`]: the general path (interior point, `clarabel`),
//!   the oracle in tests, and the engine under [`solve_sparse_qp`], which
//!   also serves the relaxed problem and the centralized team QP.

mod clarabel_qp;
mod exact;
mod polish;

pub use clarabel_qp::{
    ClarabelSolver, SparseQp, quiet_default_settings, solve_sparse_qp, solve_sparse_qp_robust,
    tight_settings,
};
pub use exact::ExactSolver;
pub use polish::polish_sparse;

use crate::constraints::HalfPlane;
use mission_kit::Vec2;
use thiserror::Error;

/// Why a QP has no answer. Infeasibility is an expected outcome (the caller
/// relaxes or brakes); a numerical failure is a solver fault to report.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum QpError {
    #[error("the constraints admit no velocity")]
    Infeasible,
    #[error("the solver failed: {0}")]
    Numerical(String),
}

/// Up to two rows active at a 2-D optimum (more only in degenerate cases,
/// which are reported by any two of them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ActiveRows {
    len: u8,
    rows: [usize; 2],
}

impl ActiveRows {
    pub fn push(&mut self, row: usize) {
        if (self.len as usize) < 2 {
            self.rows[self.len as usize] = row;
            self.len += 1;
        }
    }

    pub fn len(&self) -> usize {
        self.len as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn as_slice(&self) -> &[usize] {
        &self.rows[..self.len as usize]
    }
}

/// The optimum of a 2-D QP and which rows hold it there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Qp2Solution {
    pub u: Vec2,
    pub active: ActiveRows,
}

/// A solver of min ‖u − û‖² s.t. aₖᵀu ≤ bₖ over u ∈ ℝ².
pub trait Qp2Solver {
    fn solve(&mut self, nominal: Vec2, rows: &[HalfPlane]) -> Result<Qp2Solution, QpError>;
}
