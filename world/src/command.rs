//! Commands and the limits the world enforces on them.
//!
//! An agent sends a [`Command`]; the world never trusts it. [`limit`] turns
//! any command into one the robot can execute and says what was wrong
//! ([`CommandIssue`]), so the world can count it:
//! - a NaN or infinite component makes the whole command zero;
//! - a command of the wrong kind for the robot's [`Dynamics`] (a velocity
//!   for a unicycle, or (v, ω) for a single integrator) is zero too: the
//!   world does not guess a mapping (the agent owns the near-identity
//!   projection distance);
//! - an over-limit command is scaled down (single integrator: onto the
//!   ‖u‖ = u_max circle, keeping its direction; unicycle: see
//!   [`crate::config`]).
//!
//! A command within a relative 1e-9 of its limit is scaled but not counted
//! as clipped, so a QP that lands exactly on the bound is not flagged.
//!
//! [`unicycle_motion`] gives the exact displacement of a unicycle holding
//! (v, ω) for dt (an arc, not an Euler step).

use crate::config::{Dynamics, UnicycleLimits};
use mission_kit::Vec2;
use serde::{Deserialize, Serialize};

/// Relative slack before a command counts as clipped.
const CLIP_TOLERANCE: f64 = 1e-9;

/// What an agent asks its robot to do for the next tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Command {
    /// Single integrator: the velocity of the robot's centre (m/s).
    Velocity(Vec2),
    /// Unicycle: forward speed (m/s) and turn rate (rad/s, counter-clockwise).
    Unicycle { v: f64, omega: f64 },
}

impl Command {
    /// The zero command of the right kind for `dynamics`.
    pub fn stop(dynamics: &Dynamics) -> Command {
        match dynamics {
            Dynamics::SingleIntegrator { .. } => Command::Velocity(Vec2::zeros()),
            Dynamics::Unicycle(_) => Command::Unicycle { v: 0.0, omega: 0.0 },
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            Command::Velocity(u) => u.x.is_finite() && u.y.is_finite(),
            Command::Unicycle { v, omega } => v.is_finite() && omega.is_finite(),
        }
    }
}

/// What [`limit`] had to change, at most one per command (the first that
/// applies, in this order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CommandIssue {
    /// A NaN or infinite component: replaced by zero.
    NonFinite,
    /// Wrong kind for the robot's dynamics: replaced by zero.
    Mismatched,
    /// Beyond a limit: scaled down.
    Clipped,
}

/// The executable command for `dynamics` and what was wrong with the input.
pub fn limit(command: &Command, dynamics: &Dynamics) -> (Command, Option<CommandIssue>) {
    if !command.is_finite() {
        return (Command::stop(dynamics), Some(CommandIssue::NonFinite));
    }
    match (command, dynamics) {
        (Command::Velocity(u), Dynamics::SingleIntegrator { max_speed }) => {
            let n = u.norm();
            if n > *max_speed {
                let clipped = n > max_speed * (1.0 + CLIP_TOLERANCE);
                let u = u * (max_speed / n);
                (
                    Command::Velocity(u),
                    clipped.then_some(CommandIssue::Clipped),
                )
            } else {
                (*command, None)
            }
        }
        (Command::Unicycle { v, omega }, Dynamics::Unicycle(limits)) => {
            let (lv, lw, clipped) = limit_unicycle(*v, *omega, limits);
            (
                Command::Unicycle { v: lv, omega: lw },
                clipped.then_some(CommandIssue::Clipped),
            )
        }
        _ => (Command::stop(dynamics), Some(CommandIssue::Mismatched)),
    }
}

/// Clamps |v| and |ω|, then scales both so no wheel exceeds its speed
/// limit. Returns the limited pair and whether it counts as clipped.
fn limit_unicycle(v: f64, omega: f64, limits: &UnicycleLimits) -> (f64, f64, bool) {
    let over = |x: f64, max: f64| x.abs() > max * (1.0 + CLIP_TOLERANCE);
    let mut clipped = over(v, limits.max_linear) || over(omega, limits.max_angular);
    let mut v = v.clamp(-limits.max_linear, limits.max_linear);
    let mut omega = omega.clamp(-limits.max_angular, limits.max_angular);
    if let Some(w) = limits.wheels {
        // Fastest wheel: (|v| + |ω|·L/2) / r.
        let fastest = (v.abs() + omega.abs() * w.axle_length / 2.0) / w.wheel_radius;
        if fastest > w.max_wheel_speed {
            clipped |= over(fastest, w.max_wheel_speed);
            let s = w.max_wheel_speed / fastest;
            v *= s;
            omega *= s;
        }
    }
    (v, omega, clipped)
}

/// Displacement and heading change of a unicycle at heading `theta` that
/// holds (v, ω) for `dt`: the chord of the arc, v·dt·sinc(ω·dt/2) along
/// θ + ω·dt/2. Exact for any ω, including zero.
pub fn unicycle_motion(theta: f64, v: f64, omega: f64, dt: f64) -> (Vec2, f64) {
    let half = omega * dt / 2.0;
    let sinc = if half.abs() < 1e-4 {
        1.0 - half * half / 6.0
    } else {
        half.sin() / half
    };
    let (s, c) = (theta + half).sin_cos();
    (Vec2::new(c, s) * (v * dt * sinc), omega * dt)
}

/// `theta` wrapped into [−π, π).
pub fn wrap_angle(theta: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (theta + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_chord_matches_small_step_integration() {
        let (theta, v, omega, dt) = (0.3, 0.2, 2.0, 0.5);
        let (d, dtheta) = unicycle_motion(theta, v, omega, dt);
        let n = 100_000;
        let h = dt / n as f64;
        let (mut p, mut th) = (Vec2::zeros(), theta);
        for _ in 0..n {
            p += Vec2::new((th + omega * h / 2.0).cos(), (th + omega * h / 2.0).sin()) * v * h;
            th += omega * h;
        }
        assert!((p - d).norm() < 1e-9, "{p:?} vs {d:?}");
        assert!((th - theta - dtheta).abs() < 1e-12);
    }

    #[test]
    fn wheel_limit_keeps_curvature() {
        let limits = UnicycleLimits::robotarium();
        let (v, omega, clipped) = limit_unicycle(0.2, 2.0, &limits);
        assert!(clipped);
        assert!((omega / v - 10.0).abs() < 1e-12, "turning radius changed");
        let w = limits.wheels.unwrap();
        let fastest = (v.abs() + omega.abs() * w.axle_length / 2.0) / w.wheel_radius;
        assert!(fastest <= w.max_wheel_speed * (1.0 + 1e-12));
    }

    #[test]
    fn wrap_angle_range() {
        for k in -5..5 {
            let t = wrap_angle(0.5 + k as f64 * std::f64::consts::TAU);
            assert!((t - 0.5).abs() < 1e-12);
        }
        assert!(wrap_angle(std::f64::consts::PI) < std::f64::consts::PI);
    }
}
