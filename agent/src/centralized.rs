//! The centralized team QP (paper, Section IV): one QP over all N robots'
//! velocities v = (v₀ₓ, v₀ᵧ, v₁ₓ, …) ∈ ℝ²ᴺ,
//! min ‖v − v̂‖² s.t. one row per pair or edge, each taking the full
//! class-𝒦 term (no halving: one solver sees both ends).
//!
//! It also expresses the Robotarium's single-integrator barrier certificate
//! (`create_single_integrator_barrier_certificate`, rps 1.x):
//! e = xᵢ − xⱼ, h = ‖e‖² − r², row −2eᵀvᵢ + 2eᵀvⱼ ≤ γh³, with v̂ columns
//! above the magnitude limit rescaled first, and its `_with_boundary`
//! variant's box rows ±vᵧ ≤ 0.4γ(…)³, ±vₓ ≤ 0.4γ(…)³. The fixtures in
//! `tests/fixtures/` check this assembly and the solve.

use crate::class_k::{ClassK, FiniteTimeAlpha};
use crate::qp::{QpError, SparseQp, polish_sparse, solve_sparse_qp_robust};
use mission_kit::Vec2;

/// A team QP under construction. Robots are indexed 0..N.
#[derive(Clone, Debug)]
pub struct TeamQp {
    positions: Vec<Vec2>,
    qp: SparseQp,
}

impl TeamQp {
    /// The objective ‖v − v̂‖²: P = 2I, q = −2v̂.
    pub fn new(positions: &[Vec2], nominal: &[Vec2]) -> Result<Self, QpError> {
        if positions.len() != nominal.len() {
            return Err(QpError::Numerical(format!(
                "{} positions but {} nominal velocities",
                positions.len(),
                nominal.len()
            )));
        }
        let q = nominal
            .iter()
            .flat_map(|v| [-2.0 * v.x, -2.0 * v.y])
            .collect();
        Ok(TeamQp {
            positions: positions.to_vec(),
            qp: SparseQp::new(vec![2.0; 2 * positions.len()], q),
        })
    }

    pub fn robots(&self) -> usize {
        self.positions.len()
    }

    /// The problem as built so far (for inspection and comparison).
    pub fn problem(&self) -> &SparseQp {
        &self.qp
    }

    /// Collision rows for every pair i < j:
    /// −2eᵀvᵢ + 2eᵀvⱼ ≤ α(‖e‖² − D²), e = xᵢ − xⱼ.
    pub fn add_collision_pairs(&mut self, d_a: f64, alpha: &ClassK) -> &mut Self {
        self.add_collision_pairs_within(d_a, alpha, f64::INFINITY)
    }

    /// Collision rows for the pairs closer than `radius` only, as a robot's
    /// sensing would give them. At scale this is the difference between a
    /// solvable QP and a badly scaled one: with γh³ the rows of far pairs
    /// have right-hand sides of 1e8 and more, and Clarabel stops making
    /// progress on them (measured at N = 200 over a 17 m square).
    pub fn add_collision_pairs_within(
        &mut self,
        d_a: f64,
        alpha: &ClassK,
        radius: f64,
    ) -> &mut Self {
        let n = self.robots();
        for i in 0..n {
            for j in (i + 1)..n {
                let e = self.positions[i] - self.positions[j];
                if e.norm() > radius {
                    continue;
                }
                let h = e.norm_squared() - d_a * d_a;
                self.qp.push_row(
                    &[
                        (2 * i, -2.0 * e.x),
                        (2 * i + 1, -2.0 * e.y),
                        (2 * j, 2.0 * e.x),
                        (2 * j + 1, 2.0 * e.y),
                    ],
                    alpha.eval(h),
                );
            }
        }
        self
    }

    /// Connectivity rows for required edges (i, j), indices into the team:
    /// 2eᵀvᵢ − 2eᵀvⱼ ≤ ᾱ(Δ² − ‖e‖²).
    pub fn add_connectivity_edges(
        &mut self,
        edges: &[(usize, usize)],
        delta: f64,
        alpha: &FiniteTimeAlpha,
    ) -> &mut Self {
        for &(i, j) in edges {
            let e = self.positions[i] - self.positions[j];
            let h = delta * delta - e.norm_squared();
            self.qp.push_row(
                &[
                    (2 * i, 2.0 * e.x),
                    (2 * i + 1, 2.0 * e.y),
                    (2 * j, -2.0 * e.x),
                    (2 * j + 1, -2.0 * e.y),
                ],
                alpha.eval(h),
            );
        }
        self
    }

    /// The Robotarium's arena rows (`..._with_boundary`): for each robot,
    /// in this order, +vᵧ ≤ 0.4γ(y_max − r/2 − y)³, −vᵧ ≤ 0.4γ(−y_min − r/2 + y)³,
    /// +vₓ ≤ 0.4γ(x_max − r/2 − x)³, −vₓ ≤ 0.4γ(−x_min − r/2 + x)³, with
    /// `bounds` = [x_min, x_max, y_min, y_max].
    pub fn add_robotarium_boundary(
        &mut self,
        bounds: [f64; 4],
        safety_radius: f64,
        gamma: f64,
    ) -> &mut Self {
        let [x_min, x_max, y_min, y_max] = bounds;
        let g = 0.4 * gamma;
        let half = safety_radius / 2.0;
        for k in 0..self.robots() {
            let p = self.positions[k];
            let (cx, cy) = (2 * k, 2 * k + 1);
            self.qp
                .push_row(&[(cy, 1.0)], g * (y_max - half - p.y).powi(3));
            self.qp
                .push_row(&[(cy, -1.0)], g * (-y_min - half + p.y).powi(3));
            self.qp
                .push_row(&[(cx, 1.0)], g * (x_max - half - p.x).powi(3));
            self.qp
                .push_row(&[(cx, -1.0)], g * (-x_min - half + p.x).powi(3));
        }
        self
    }

    /// ‖vᵢ‖ ≤ u_max for every robot, as the inscribed `sides`-gon of
    /// [`crate::constraints::input_bound_rows`].
    pub fn add_input_bounds(&mut self, u_max: f64, sides: usize) -> &mut Self {
        for k in 0..self.robots() {
            for row in crate::constraints::input_bound_rows(u_max, sides) {
                let a = row.plane.a;
                self.qp
                    .push_row(&[(2 * k, a.x), (2 * k + 1, a.y)], row.plane.b);
            }
        }
        self
    }

    /// Solves with Clarabel at oracle tolerances (falling back to its
    /// defaults on badly scaled problems), then polishes on the active set
    /// as the per-robot path does ([`polish_sparse`]): a vertex optimum
    /// comes back exact, not ~1e-6 inside it. One velocity per robot.
    pub fn solve(&self) -> Result<Vec<Vec2>, QpError> {
        let x = polish_sparse(&self.qp, &solve_sparse_qp_robust(&self.qp)?);
        Ok(x.chunks(2).map(|c| Vec2::new(c[0], c[1])).collect())
    }
}

/// The Robotarium's v̂ preprocessing: every column of norm above
/// `magnitude_limit` is rescaled to that norm.
pub fn robotarium_limit_nominal(nominal: &[Vec2], magnitude_limit: f64) -> Vec<Vec2> {
    nominal
        .iter()
        .map(|&v| {
            let n = v.norm();
            if n > magnitude_limit {
                v * (magnitude_limit / n)
            } else {
                v
            }
        })
        .collect()
}

/// `create_single_integrator_barrier_certificate` as a [`TeamQp`]:
/// pair rows with α(h) = γh³ and the rescaled nominal.
pub fn robotarium_si_barrier(
    positions: &[Vec2],
    nominal: &[Vec2],
    barrier_gain: f64,
    safety_radius: f64,
    magnitude_limit: f64,
) -> Result<TeamQp, QpError> {
    let limited = robotarium_limit_nominal(nominal, magnitude_limit);
    let mut qp = TeamQp::new(positions, &limited)?;
    qp.add_collision_pairs(
        safety_radius,
        &ClassK::Cubic {
            gamma: barrier_gain,
        },
    );
    Ok(qp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_pair_is_slowed_symmetrically() {
        // Close and closing: the single pair row binds and splits the
        // correction equally between the two robots.
        let x = [Vec2::new(-0.1, 0.0), Vec2::new(0.1, 0.0)];
        let v = [Vec2::new(0.2, 0.0), Vec2::new(-0.2, 0.0)];
        let qp = robotarium_si_barrier(&x, &v, 100.0, 0.17, 0.2).unwrap();
        let out = qp.solve().unwrap();
        assert!((out[0].x + out[1].x).abs() < 1e-8);
        assert!(out[0].x < 0.2 - 1e-3);
    }

    #[test]
    fn an_input_bound_vertex_comes_back_exact() {
        // Far apart (no pair row binds), nominal 0.5 m/s head-on, under the
        // octagon bound of 0.2 m/s: the optimum is the octagon's vertex on
        // the x axis, exactly ±0.2. Clarabel alone gives 0.19999837.
        let x = [Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0)];
        let v = [Vec2::new(0.5, 0.0), Vec2::new(-0.5, 0.0)];
        let mut qp = TeamQp::new(&x, &v).unwrap();
        qp.add_collision_pairs(0.17, &ClassK::Linear { gamma: 1.0 })
            .add_input_bounds(0.2, 8);
        let out = qp.solve().unwrap();
        assert!((out[0] - Vec2::new(0.2, 0.0)).amax() < 1e-9, "{:?}", out[0]);
        assert!(
            (out[1] - Vec2::new(-0.2, 0.0)).amax() < 1e-9,
            "{:?}",
            out[1]
        );
    }

    #[test]
    fn a_bound_side_and_a_pair_row_active_together_come_back_exact() {
        // Close and closing, nominal off the axis and above the bound: a
        // bound side and the pair row are active at once. The exact answer
        // is the projection computed by hand on that active set; the
        // polished team QP must reach it to 1e-9.
        let x = [Vec2::new(-0.1, 0.0), Vec2::new(0.1, 0.0)];
        let v = [Vec2::new(0.4, 0.3), Vec2::new(-0.4, 0.3)];
        let alpha = ClassK::Linear { gamma: 1.0 };
        let mut qp = TeamQp::new(&x, &v).unwrap();
        qp.add_collision_pairs(0.17, &alpha)
            .add_input_bounds(0.2, 8);
        let out = qp.solve().unwrap();
        // KKT by hand: every row satisfied, and the answer is stationary
        // for some λ ≥ 0 on the rows tight at it.
        let p = qp.problem();
        let mut lhs = vec![0.0; p.b.len()];
        for &(r, c, a) in &p.a_entries {
            lhs[r] += a * [out[0].x, out[0].y, out[1].x, out[1].y][c];
        }
        let tight: Vec<usize> = (0..p.b.len())
            .filter(|&r| (lhs[r] - p.b[r]).abs() < 1e-9)
            .collect();
        assert!(tight.len() >= 2, "a vertex: {tight:?}");
        for (r, (l, b)) in lhs.iter().zip(&p.b).enumerate() {
            assert!(l - b <= 1e-12, "row {r} violated by {:e}", l - b);
        }
        // Stationarity: 2(v − v̂) + A_Tᵀλ = 0 with λ ≥ 0 on the tight rows,
        // to 1e-9 (Clarabel's own answer misses it by ~1e-6).
        let flat_out: Vec<f64> = out.iter().flat_map(|u| [u.x, u.y]).collect();
        let flat_nom: Vec<f64> = v.iter().flat_map(|u| [u.x, u.y]).collect();
        let mut a_t = nalgebra::DMatrix::<f64>::zeros(4, tight.len());
        for &(r, c, a) in &p.a_entries {
            if let Some(k) = tight.iter().position(|&t| t == r) {
                a_t[(c, k)] += a;
            }
        }
        let g =
            nalgebra::DVector::from_iterator(4, (0..4).map(|c| -2.0 * (flat_out[c] - flat_nom[c])));
        let lambda = a_t.clone().svd(true, true).solve(&g, 1e-14).unwrap();
        let residual = (&a_t * &lambda - &g).amax();
        assert!(residual < 1e-9, "stationarity residual {residual:e}");
        assert!(lambda.iter().all(|&l| l >= -1e-9), "multipliers {lambda:?}");
    }
}
