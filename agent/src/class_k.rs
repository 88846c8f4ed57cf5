//! Class-𝒦 functions of the barrier conditions ḣ ≥ −α(h).
//!
//! Connectivity uses the finite-time function of the paper,
//! ᾱ(h) = γ·sign(h)·|h|^ρ with ρ ∈ [0, 1), γ > 0 (finite-time convergence
//! control barrier functions, FCBF). From h₀ < 0 the condition
//! ḣ ≥ −ᾱ(h) drives h to 0 no later than T = |h₀|^(1−ρ) / (γ(1−ρ))
//! (the paper's theorem on Tₖ) and keeps h ≥ 0 afterwards. Collisions and
//! obstacles use an ordinary extended class-𝒦 function, linear γh or
//! cubic γh³ (the Robotarium's choice).

use serde::{Deserialize, Serialize};

/// ᾱ(h) = γ·sign(h)·|h|^ρ: the finite-time class-𝒦 function (paper, eq. of
/// the FCBF condition).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FiniteTimeAlpha {
    pub gamma: f64,
    pub rho: f64,
}

impl FiniteTimeAlpha {
    /// γ > 0 and ρ ∈ [0, 1), else an error naming the bad field.
    pub fn new(gamma: f64, rho: f64) -> Result<Self, String> {
        if !(gamma.is_finite() && gamma > 0.0) {
            return Err(format!("gamma must be a positive number, got {gamma}"));
        }
        if !(0.0..1.0).contains(&rho) {
            return Err(format!("rho must lie in [0, 1), got {rho}"));
        }
        Ok(FiniteTimeAlpha { gamma, rho })
    }

    /// ᾱ(h). At h = 0 it is 0 (sign(0) = 0).
    pub fn eval(&self, h: f64) -> f64 {
        if h == 0.0 {
            0.0
        } else {
            self.gamma * h.signum() * h.abs().powf(self.rho)
        }
    }

    /// The theorem's bound on the time for h to climb from `h0` to 0:
    /// T = |h₀|^(1−ρ) / (γ(1−ρ)); zero when `h0 ≥ 0`.
    pub fn time_bound(&self, h0: f64) -> f64 {
        if h0 >= 0.0 {
            0.0
        } else {
            (-h0).powf(1.0 - self.rho) / (self.gamma * (1.0 - self.rho))
        }
    }
}

/// An extended class-𝒦 function for the collision and obstacle barriers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ClassK {
    /// α(h) = γh.
    Linear { gamma: f64 },
    /// α(h) = γh³ (the Robotarium's barrier certificate).
    Cubic { gamma: f64 },
}

impl ClassK {
    pub fn eval(&self, h: f64) -> f64 {
        match *self {
            ClassK::Linear { gamma } => gamma * h,
            ClassK::Cubic { gamma } => gamma * h * h * h,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_time_alpha_is_odd_and_zero_at_zero() {
        let a = FiniteTimeAlpha::new(2.0, 0.5).unwrap();
        assert_eq!(a.eval(0.0), 0.0);
        assert!((a.eval(4.0) - 4.0).abs() < 1e-12);
        assert!((a.eval(-4.0) + 4.0).abs() < 1e-12);
        // ρ = 0 is a constant-rate push: γ·sign(h).
        let a0 = FiniteTimeAlpha::new(3.0, 0.0).unwrap();
        assert_eq!(a0.eval(-1e-9), -3.0);
    }

    #[test]
    fn time_bound_matches_closed_form_solution() {
        // ḣ = γ|h|^ρ from h0 < 0 reaches 0 at exactly |h0|^(1−ρ)/(γ(1−ρ)).
        let a = FiniteTimeAlpha::new(1.5, 0.25).unwrap();
        let (h0, dt) = (-0.8f64, 1e-6);
        let (mut h, mut t) = (h0, 0.0);
        while h < 0.0 {
            h += dt * (-a.eval(h));
            t += dt;
        }
        assert!(
            (t - a.time_bound(h0)).abs() < 1e-4,
            "{t} vs {}",
            a.time_bound(h0)
        );
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(FiniteTimeAlpha::new(0.0, 0.5).is_err());
        assert!(FiniteTimeAlpha::new(1.0, 1.0).is_err());
        assert!(FiniteTimeAlpha::new(f64::NAN, 0.5).is_err());
    }
}
