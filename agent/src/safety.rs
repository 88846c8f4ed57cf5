//! The safety filter: what turns the behavior's û into a command that is
//! safe to send to an actuator.
//!
//! 1. Solve the QP exactly (paper, Section III; hot path).
//! 2. If infeasible, relax the connectivity rows only: aₖᵀu − sₖ ≤ bₖ,
//!    sₖ ≥ 0, cost ‖u − û‖² + M·Σsₖ² (Clarabel). Collision, obstacle and
//!    input-bound rows stay hard: losing an edge for a moment is
//!    recoverable, a collision is not.
//! 3. If even that is infeasible (the hard rows conflict, e.g. two robots
//!    already closer than Dₐ), brake: u = 0.
//!
//! Every relaxation and brake is counted and reported in the outcome. The
//! command is always finite and, with an input bound, never beyond u_max.

use crate::constraints::{HalfPlane, Row};
use crate::qp::{ExactSolver, Qp2Solver, QpError, SparseQp, solve_sparse_qp_robust};
use mission_kit::Vec2;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How the command of one step was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum FilterStatus {
    /// The full QP was feasible and solved.
    Exact,
    /// Connectivity rows needed slack; `max_slack` is the largest sₖ.
    Relaxed { max_slack: f64 },
    /// No command satisfied the hard rows: u = 0.
    Braked,
}

/// The result of filtering one nominal command.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterOutcome {
    pub u: Vec2,
    pub status: FilterStatus,
    /// Indices (into the rows given) of the rows tight at u.
    pub active: Vec<usize>,
    /// Wall-clock time spent in solvers, nanoseconds.
    pub solve_ns: u64,
}

/// Running totals over the filter's life, for telemetry and reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FilterCounters {
    pub steps: u64,
    pub relaxed: u64,
    pub braked: u64,
    /// Solver faults (not infeasibility), each followed by the next path.
    pub solver_faults: u64,
    /// Nominal commands that were NaN or infinite, replaced by 0.
    pub nonfinite_nominal: u64,
}

/// The three-stage filter over a 2-D solver `S` (exact by default).
#[derive(Clone, Debug)]
pub struct SafetyFilter<S: Qp2Solver = ExactSolver> {
    pub solver: S,
    /// M: the weight of each squared slack.
    pub slack_penalty: f64,
    /// The actuator bound the output is checked against.
    pub u_max: Option<f64>,
    pub counters: FilterCounters,
    planes: Vec<HalfPlane>,
}

impl SafetyFilter<ExactSolver> {
    pub fn new(u_max: Option<f64>) -> Self {
        SafetyFilter::with_solver(ExactSolver::default(), u_max)
    }
}

impl<S: Qp2Solver> SafetyFilter<S> {
    pub fn with_solver(solver: S, u_max: Option<f64>) -> Self {
        SafetyFilter {
            solver,
            slack_penalty: 1e4,
            u_max,
            counters: FilterCounters::default(),
            planes: Vec::new(),
        }
    }

    /// Filters `nominal` through `rows`.
    pub fn filter(&mut self, nominal: Vec2, rows: &[Row]) -> FilterOutcome {
        self.counters.steps += 1;
        let nominal = if nominal.x.is_finite() && nominal.y.is_finite() {
            nominal
        } else {
            self.counters.nonfinite_nominal += 1;
            Vec2::zeros()
        };
        let start = Instant::now();
        self.planes.clear();
        self.planes.extend(rows.iter().map(|r| r.plane));
        let exact = self.solver.solve(nominal, &self.planes);
        let mut outcome = match exact {
            Ok(sol) => FilterOutcome {
                u: sol.u,
                status: FilterStatus::Exact,
                active: sol.active.as_slice().to_vec(),
                solve_ns: 0,
            },
            Err(e) => {
                if matches!(e, QpError::Numerical(_)) {
                    self.counters.solver_faults += 1;
                }
                self.relax_or_brake(nominal, rows)
            }
        };
        outcome.solve_ns = start.elapsed().as_nanos() as u64;
        outcome.u = self.guard(outcome.u);
        outcome
    }

    /// Stage 2 and 3: slack on soft rows, else brake.
    fn relax_or_brake(&mut self, nominal: Vec2, rows: &[Row]) -> FilterOutcome {
        let soft: Vec<usize> = (0..rows.len())
            .filter(|&k| rows[k].kind.is_soft())
            .collect();
        if !soft.is_empty() {
            let n = 2 + soft.len();
            let mut p = vec![2.0; 2];
            p.extend(std::iter::repeat_n(2.0 * self.slack_penalty, soft.len()));
            let mut q = vec![-2.0 * nominal.x, -2.0 * nominal.y];
            q.extend(std::iter::repeat_n(0.0, soft.len()));
            let mut qp = SparseQp::new(p, q);
            let mut slack_of = vec![usize::MAX; rows.len()];
            for (s, &k) in soft.iter().enumerate() {
                slack_of[k] = 2 + s;
            }
            for (k, r) in rows.iter().enumerate() {
                let (a, b) = (r.plane.a, r.plane.b);
                if slack_of[k] != usize::MAX {
                    qp.push_row(&[(0, a.x), (1, a.y), (slack_of[k], -1.0)], b);
                } else {
                    qp.push_row(&[(0, a.x), (1, a.y)], b);
                }
            }
            for s in 2..n {
                qp.push_row(&[(s, -1.0)], 0.0);
            }
            match solve_sparse_qp_robust(&qp) {
                Ok(x) => {
                    self.counters.relaxed += 1;
                    let u = Vec2::new(x[0], x[1]);
                    let max_slack = x[2..].iter().fold(0.0f64, |m, &s| m.max(s));
                    let active = (0..rows.len())
                        .filter(|&k| {
                            !rows[k].kind.is_soft() && rows[k].plane.violation(u).abs() <= 1e-7
                        })
                        .collect();
                    return FilterOutcome {
                        u,
                        status: FilterStatus::Relaxed { max_slack },
                        active,
                        solve_ns: 0,
                    };
                }
                Err(QpError::Numerical(_)) => self.counters.solver_faults += 1,
                Err(QpError::Infeasible) => {}
            }
        }
        self.counters.braked += 1;
        FilterOutcome {
            u: Vec2::zeros(),
            status: FilterStatus::Braked,
            active: Vec::new(),
            solve_ns: 0,
        }
    }

    /// The last line of defence: finite, and within u_max.
    fn guard(&mut self, u: Vec2) -> Vec2 {
        if !(u.x.is_finite() && u.y.is_finite()) {
            self.counters.braked += 1;
            return Vec2::zeros();
        }
        match self.u_max {
            Some(m) if u.norm() > m => u * (m / u.norm()),
            _ => u,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::class_k::{ClassK, FiniteTimeAlpha};
    use crate::constraints::{collision_row, connectivity_row, input_bound_rows};
    use mission_kit::AgentId;

    #[test]
    fn conflicting_edges_are_relaxed_not_braked() {
        // Agent at the origin with required neighbours far away on both
        // sides: no velocity closes both edges, so slack is needed.
        let alpha = FiniteTimeAlpha::new(1.0, 0.5).unwrap();
        let x = Vec2::zeros();
        let mut rows: Vec<Row> = vec![
            connectivity_row(x, Vec2::new(2.0, 0.0), AgentId(1), 0.5, &alpha),
            connectivity_row(x, Vec2::new(-2.0, 0.0), AgentId(2), 0.5, &alpha),
        ];
        rows.extend(input_bound_rows(0.2, 8));
        let mut f = SafetyFilter::new(Some(0.2));
        let out = f.filter(Vec2::new(0.0, 0.1), &rows);
        assert!(matches!(out.status, FilterStatus::Relaxed { max_slack } if max_slack > 0.0));
        assert_eq!(f.counters.relaxed, 1);
        assert!(out.u.norm() <= 0.2 + 1e-9);
    }

    /// A solver that always fails (not infeasibility): a fault.
    struct Faulty;
    impl Qp2Solver for Faulty {
        fn solve(&mut self, _: Vec2, _: &[HalfPlane]) -> Result<crate::qp::Qp2Solution, QpError> {
            Err(QpError::Numerical("injected".into()))
        }
    }

    #[test]
    fn a_solver_fault_is_counted_and_the_next_path_taken() {
        let alpha = FiniteTimeAlpha::new(1.0, 0.5).unwrap();
        let x = Vec2::zeros();
        // With a soft row, the relaxed QP (Clarabel) answers.
        let mut rows = vec![connectivity_row(
            x,
            Vec2::new(0.3, 0.0),
            AgentId(1),
            0.5,
            &alpha,
        )];
        rows.extend(input_bound_rows(0.2, 8));
        let mut f = SafetyFilter::with_solver(Faulty, Some(0.2));
        let out = f.filter(Vec2::new(0.1, 0.0), &rows);
        assert!(matches!(out.status, FilterStatus::Relaxed { .. }));
        assert_eq!((f.counters.solver_faults, f.counters.relaxed), (1, 1));
        assert!((out.u - Vec2::new(0.1, 0.0)).norm() < 1e-6, "{:?}", out.u);
        // With hard rows only, nothing is left to relax: brake.
        let hard: Vec<Row> = input_bound_rows(0.2, 8).collect();
        let out = f.filter(Vec2::new(0.1, 0.0), &hard);
        assert_eq!(out.status, FilterStatus::Braked);
        let c = f.counters;
        assert_eq!(
            (c.steps, c.solver_faults, c.relaxed, c.braked),
            (2, 2, 1, 1)
        );
    }

    #[test]
    fn interpenetrating_robots_brake_and_nan_is_never_emitted() {
        let k = ClassK::Linear { gamma: 1.0 };
        let x = Vec2::zeros();
        // Two neighbours overlapping from opposite sides, h < 0 for both:
        // the hard rows demand moving away from both at once.
        let mut rows = vec![
            collision_row(x, Vec2::new(0.1, 0.0), AgentId(1), 0.17, &k),
            collision_row(x, Vec2::new(-0.1, 0.0), AgentId(2), 0.17, &k),
        ];
        rows.extend(input_bound_rows(0.2, 8));
        let mut f = SafetyFilter::new(Some(0.2));
        let out = f.filter(Vec2::new(f64::NAN, 0.0), &rows);
        assert_eq!(out.status, FilterStatus::Braked);
        assert_eq!(out.u, Vec2::zeros());
        assert_eq!(f.counters.braked, 1);
        assert_eq!(f.counters.nonfinite_nominal, 1);
    }
}
