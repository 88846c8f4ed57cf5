//! Cyclic pursuit around a building: [`CyclicPursuit`] on a circle that
//! clears the building's outline.
//!
//! This composes the existing point pursuit rather than circulating the
//! offset path (for that, see [`super::PerimeterPatrol`]): the centre is
//! the outline's area centroid c and the radius
//!
//! ```text
//! R = max over vertices v of ‖v − c‖ + clearance
//! ```
//!
//! Every point of the outline lies in the convex hull of its vertices, so
//! within max‖v − c‖ of c, and the circle is at least `clearance` from
//! every wall. The law, graph and completion are those of
//! [`CyclicPursuit`] (robots end evenly spaced on the circle, turning at
//! ω). Adjacent robots on the cycle end 2R·sin(π/n) apart; the constructor
//! refuses a circle on which that exceeds the radio range it is given, so
//! the cycle graph can be kept. The pursuit law knows nothing of walls:
//! on the way to the circle the framework's wall barriers keep robots off
//! the building. Under a speed bound the pursuit can lock into a rotating
//! pentagram when the ids do not start in circular order (measured in
//! `saturated_runs.rs`), so give `order` counter-clockwise about the
//! centre: [`ring_order`] sorts robots so from positions every agent
//! agrees on.

use super::control::{NotPositive, positive};
use super::cyclic_pursuit::{CyclicPursuit, CyclicPursuitError};
use mission_kit::geometry::{Polygon, Vec2};
use mission_kit::ids::AgentId;
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};
use thiserror::Error;

/// Why a pursuit around a building was refused.
#[derive(Debug, Error, PartialEq)]
pub enum AroundBuildingError {
    #[error("the building outline is not a simple polygon")]
    NotSimple,
    #[error("neighbours on the circle would be {chord} m apart, beyond the range {max_link} m")]
    LinkTooLong { chord: f64, max_link: f64 },
    #[error(transparent)]
    Pursuit(#[from] CyclicPursuitError),
    #[error(transparent)]
    Parameter(#[from] NotPositive),
}

/// A circle that clears a building (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClearingCircle {
    pub center: Vec2,
    pub radius: f64,
}

impl ClearingCircle {
    /// The circle about `building`'s centroid at least `clearance` from its
    /// walls.
    pub fn around(building: &Polygon, clearance: f64) -> Result<Self, AroundBuildingError> {
        if !building.is_simple() {
            return Err(AroundBuildingError::NotSimple);
        }
        let clearance = positive("clearance", clearance)?;
        let center = building.centroid();
        let reach = building
            .vertices
            .iter()
            .map(|v| (v - center).norm())
            .fold(0.0, f64::max);
        Ok(ClearingCircle {
            center,
            radius: reach + clearance,
        })
    }
}

/// Cyclic pursuit of `order` around `building`, `clearance` off its walls,
/// refused if neighbours on the circle would be farther apart than
/// `max_link` (the radio range Δ).
pub fn cyclic_pursuit_around(
    order: &[AgentId],
    building: &Polygon,
    clearance: f64,
    max_link: f64,
) -> Result<CyclicPursuit, AroundBuildingError> {
    let max_link = positive("max_link", max_link)?;
    let circle = ClearingCircle::around(building, clearance)?;
    let pursuit = CyclicPursuit::new(order, circle.center, circle.radius)?;
    let chord = 2.0 * circle.radius * (PI / order.len() as f64).sin();
    if chord > max_link {
        return Err(AroundBuildingError::LinkTooLong { chord, max_link });
    }
    Ok(pursuit)
}

/// The ids of `positions` counter-clockwise about `center`, starting from
/// the smallest angle in [0, 2π) from the +x axis; equal angles (and a
/// robot on the centre, taken at angle 0) in ascending id. The order to
/// give [`CyclicPursuit`] or [`super::Containment`] so that nobody has to
/// cross the ring.
pub fn ring_order(positions: &BTreeMap<AgentId, Vec2>, center: Vec2) -> Vec<AgentId> {
    let angle = |p: Vec2| {
        let d = p - center;
        if d.norm() > 1e-12 {
            d.y.atan2(d.x).rem_euclid(TAU)
        } else {
            0.0
        }
    };
    let mut ids: Vec<(f64, AgentId)> = positions.iter().map(|(&id, &p)| (angle(p), id)).collect();
    ids.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    ids.into_iter().map(|(_, id)| id).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids};
    use mission_kit::behavior::Behavior;

    fn wall_distance(poly: &Polygon, p: Vec2) -> f64 {
        poly.edges()
            .map(|e| e.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    fn target() -> Polygon {
        Polygon::rectangle(Vec2::new(1.0, 0.5), Vec2::new(1.4, 0.8))
    }

    #[test]
    fn refuses_circles_the_radio_cannot_span() {
        assert!(matches!(
            cyclic_pursuit_around(&ids(3), &target(), 0.15, 0.5),
            Err(AroundBuildingError::LinkTooLong { .. })
        ));
        assert!(matches!(
            cyclic_pursuit_around(&ids(2), &target(), 0.15, 0.5),
            Err(AroundBuildingError::Pursuit(
                CyclicPursuitError::TooFewAgents(2)
            ))
        ));
        assert!(cyclic_pursuit_around(&ids(5), &target(), 0.0, 0.5).is_err());
        let c = ClearingCircle::around(&target(), 0.15).unwrap();
        assert!((c.center - Vec2::new(1.2, 0.65)).norm() < 1e-12);
        assert!((c.radius - (0.25 + 0.15)).abs() < 1e-12);
    }

    #[test]
    fn five_robots_settle_on_a_circle_clear_of_the_building() {
        let team = ids(5);
        let building = target();
        let cp = cyclic_pursuit_around(&team, &building, 0.15, 0.5).unwrap();
        let circle = ClearingCircle::around(&building, 0.15).unwrap();
        for seed in 0..20 {
            let mut rng = TestRng::new(200 + seed);
            // Around the building, outside the circle, ids counter-
            // clockwise: in an arbitrary order the speed bound can lock the
            // pursuit into a rotating pentagram (see saturated_runs.rs).
            let mut angles: Vec<f64> = (0..5)
                .map(|_| rng.uniform(0.0, std::f64::consts::TAU))
                .collect();
            angles.sort_by(f64::total_cmp);
            let x: Vec<Vec2> = angles
                .iter()
                .map(|a| {
                    let r = rng.uniform(circle.radius, circle.radius + 0.4);
                    circle.center + r * Vec2::new(a.cos(), a.sin())
                })
                .collect();
            let mut sim = Sim::new(&team, x, 0.01, 0.2);
            sim.nominal_bound = None; // the pursuit law is not saturated itself
            assert!(
                sim.run_until_complete(&cp, 6000),
                "seed {seed}: {:?}",
                sim.x
            );
            // Done means within the radius tolerance of the circle, so
            // within that of the clearance; settled, the full clearance,
            // all the way round (a lap at ω = 0.2 rad/s takes 31.4 s).
            let mut closest = f64::INFINITY;
            sim.run_watched(&cp, 3000, |s| {
                for p in &s.x {
                    closest = closest.min(wall_distance(&building, *p));
                }
            });
            assert!(
                closest >= 0.15 - cp.radius_tolerance,
                "seed {seed}: {closest}"
            );
            let mut closest = f64::INFINITY;
            sim.run_watched(&cp, 3200, |s| {
                for p in &s.x {
                    closest = closest.min(wall_distance(&building, *p));
                }
            });
            assert!(closest >= 0.15 - 1e-3, "seed {seed}: {closest}");
            assert!(cp.is_complete(&crate::testsim::lone_context(
                team[0],
                sim.x[0],
                sim.t,
                &[mission_kit::behavior::NeighborState {
                    id: team[1],
                    position: sim.x[1]
                }],
                mission_kit::facts::Facts::none(),
            )));
        }
    }

    #[test]
    fn ring_order_goes_counter_clockwise_with_ties_by_id() {
        let c = Vec2::new(1.0, 1.0);
        let positions = BTreeMap::from([
            (AgentId(4), c + Vec2::new(0.0, -1.0)),
            (AgentId(1), c + Vec2::new(-1.0, 0.0)),
            (AgentId(9), c + Vec2::new(0.0, 1.0)),
            (AgentId(2), c + Vec2::new(1.0, 0.0)),
            (AgentId(7), c + Vec2::new(2.0, 0.0)),
            (AgentId(5), c),
        ]);
        let ids: Vec<u32> = ring_order(&positions, c).iter().map(|a| a.0).collect();
        assert_eq!(ids, vec![2, 5, 7, 9, 1, 4]);
    }
}
