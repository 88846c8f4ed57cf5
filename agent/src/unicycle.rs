//! Unicycle robots driven by single-integrator commands: the near-identity
//! diffeomorphism (docs/design.md §3; the Robotarium's `si_to_uni` mapping).
//!
//! A point at distance d ahead of the wheel axle, p = x + d·(cosθ, sinθ),
//! moves as a single integrator under v = cosθ·ṗₓ + sinθ·ṗᵧ,
//! ω = (−sinθ·ṗₓ + cosθ·ṗᵧ)/d. The barrier rows are written for p, so the
//! safety distance must grow by d to cover the body.

use mission_kit::{Pose, Vec2};
use serde::{Deserialize, Serialize};

/// Linear and angular velocity of a unicycle (m/s, rad/s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnicycleCommand {
    pub v: f64,
    pub omega: f64,
}

/// The mapping with projection distance d and an optional |ω| limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NearIdentity {
    pub projection_distance: f64,
    pub angular_limit: Option<f64>,
}

impl NearIdentity {
    /// The Robotarium's defaults: d = 0.05 m, |ω| ≤ π rad/s.
    pub fn robotarium() -> Self {
        NearIdentity {
            projection_distance: 0.05,
            angular_limit: Some(std::f64::consts::PI),
        }
    }

    /// The point p the single-integrator layer controls.
    pub fn point(&self, pose: &Pose) -> Vec2 {
        pose.position + pose.forward() * self.projection_distance
    }

    /// ṗ ↦ (v, ω), with ω clipped to the limit. Non-finite input gives a
    /// zero command.
    pub fn to_unicycle(&self, pose: &Pose, p_dot: Vec2) -> UnicycleCommand {
        if !(p_dot.x.is_finite() && p_dot.y.is_finite() && pose.heading.is_finite()) {
            return UnicycleCommand { v: 0.0, omega: 0.0 };
        }
        let (s, c) = pose.heading.sin_cos();
        let v = c * p_dot.x + s * p_dot.y;
        let mut omega = (-s * p_dot.x + c * p_dot.y) / self.projection_distance;
        if let Some(limit) = self.angular_limit {
            omega = omega.clamp(-limit, limit);
        }
        UnicycleCommand { v, omega }
    }

    /// (v, ω) ↦ ṗ, the inverse (unclipped) map.
    pub fn to_single_integrator(&self, pose: &Pose, cmd: UnicycleCommand) -> Vec2 {
        let (s, c) = pose.heading.sin_cos();
        let d = self.projection_distance;
        Vec2::new(c * cmd.v - d * s * cmd.omega, s * cmd.v + d * c * cmd.omega)
    }

    /// Dₐ for the projected points: the body's safety distance plus 2d
    /// (each of the two robots' points may be d off its centre).
    pub fn inflate_safety_distance(&self, d_a: f64) -> f64 {
        d_a + 2.0 * self.projection_distance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_without_clipping() {
        let m = NearIdentity {
            projection_distance: 0.05,
            angular_limit: None,
        };
        let pose = Pose::new(0.3, -0.2, 0.7);
        let p_dot = Vec2::new(0.1, -0.05);
        let back = m.to_single_integrator(&pose, m.to_unicycle(&pose, p_dot));
        assert!((back - p_dot).norm() < 1e-12);
    }
}
