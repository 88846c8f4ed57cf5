//! Small pieces shared by the behaviors' nominal laws: speed saturation,
//! the saturated go-to-point law, and parameter checks.

use mission_kit::geometry::Vec2;
use thiserror::Error;

/// sat_v(u): `u` scaled down to length `max_speed` if it is longer; zero if
/// any component is not finite, so a nominal control is never NaN.
pub fn saturate(u: Vec2, max_speed: f64) -> Vec2 {
    if !(u.x.is_finite() && u.y.is_finite()) {
        return Vec2::zeros();
    }
    let n = u.norm();
    if n > max_speed {
        u * (max_speed / n)
    } else {
        u
    }
}

/// The saturated proportional go-to-point law ûᵢ = sat_v(k (g − xᵢ)):
/// exponential approach within v/k of the goal, constant speed v further
/// out (the classic single-integrator go-to-goal controller, e.g. Mesbahi &
/// Egerstedt, "Graph Theoretic Methods in Multiagent Networks", §6.1, with
/// the speed bound of the robots' actuators).
pub fn go_to_point(x: Vec2, goal: Vec2, gain: f64, max_speed: f64) -> Vec2 {
    saturate(gain * (goal - x), max_speed)
}

/// A parameter that must be a positive, finite number was not.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
#[error("parameter `{name}` must be a positive finite number, got {value}")]
pub struct NotPositive {
    pub name: &'static str,
    pub value: f64,
}

/// `Ok(value)` if `value` is positive and finite.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, NotPositive> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(NotPositive { name, value })
    }
}

/// Whether both coordinates are finite.
pub(crate) fn finite(p: Vec2) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

/// A unit vector fixed by an ordered pair of ids, for splitting agents that
/// sit on the same point: every agent computes the same direction for the
/// pair, and the lower id takes it, the higher its opposite.
pub(crate) fn tie_break_direction(a: u32, b: u32) -> Vec2 {
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    // Golden-angle steps spread the directions of different pairs.
    let angle = 2.399_963_229_728_653 * (lo as f64 * 7.0 + hi as f64);
    let d = Vec2::new(angle.cos(), angle.sin());
    if a <= b { d } else { -d }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_keeps_direction_and_refuses_nan() {
        let u = saturate(Vec2::new(3.0, 4.0), 0.2);
        assert!((u.norm() - 0.2).abs() < 1e-12);
        assert!((u - Vec2::new(0.12, 0.16)).norm() < 1e-12);
        assert_eq!(saturate(Vec2::new(0.01, 0.0), 0.2), Vec2::new(0.01, 0.0));
        assert_eq!(saturate(Vec2::new(f64::NAN, 0.0), 0.2), Vec2::zeros());
        assert_eq!(saturate(Vec2::new(f64::INFINITY, 0.0), 0.2), Vec2::zeros());
    }

    #[test]
    fn tie_break_sends_a_pair_opposite_ways() {
        let d = tie_break_direction(3, 7);
        assert!((d.norm() - 1.0).abs() < 1e-12);
        assert!((d + tie_break_direction(7, 3)).norm() < 1e-12);
    }

    #[test]
    fn positive_checks() {
        assert!(positive("k", 1.0).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(positive("k", bad).unwrap_err().name, "k");
        }
    }
}
