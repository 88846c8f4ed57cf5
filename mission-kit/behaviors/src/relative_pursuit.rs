//! The paper's cyclic pursuit: relative positions only, no shared centre.
//!
//! # The law
//! Robots on a cycle in `order`, each chasing the one after it (`next`):
//!
//! ```text
//! ûᵢ = k·R(φ)·(x_next − xᵢ),   φ = −π/n by default
//! ```
//!
//! (paper, Section V: ûᵢ = Σⱼ R(φ)(xⱼ − xᵢ) over the cycle's out-neighbour;
//! Marshall, Broucke & Francis, "Formations of vehicles in cyclic pursuit",
//! IEEE TAC 49(11), 2004). Nothing but what a robot measures of its leader
//! enters the law: no centre, no radius, no clock.
//!
//! Why it circles, in complex notation: ż = k·e^(iφ)(S − I)z with S the
//! cyclic shift, whose eigenvalues are k·e^(iφ)(e^(i2πj/n) − 1) =
//! 2k·sin(πj/n)·e^(i(φ + πj/n + π/2)), j = 0…n−1. For φ = −π/n the real
//! part is −2k·sin(πj/n)·sin(π(j − 1)/n): negative for j = 2…n−1, zero for
//! j = 0 (the centroid, which stays put) and for j = 1, the regular polygon
//! with the ids counter-clockwise, which turns counter-clockwise at
//! ω = 2k·sin(π/n) with its size unchanged. So every start (but a
//! measure-zero set) ends on a regular polygon about the start's centroid,
//! of a size the start sets, turning. |φ| < π/n shrinks it to rendezvous,
//! |φ| > π/n grows it; φ = +π/n is the mirror image (ids clockwise). The
//! paper writes R(π/n) with its own orientation; Baton orders cycles
//! counter-clockwise everywhere (as [`crate::CyclicPursuit`]), hence the
//! sign. The collision and connectivity rows keep the edges within
//! [Dₐ, Δ] if the start's size would leave them.
//!
//! # Required graph and completion
//! The cycle over `order`. Agent i is done, from what it hears, when it has
//! run at least `min_time`, hears both its `next` and the agent before it
//! (`prev`), its two edges are of equal length within `shape_tolerance`
//! (relative) and the turn between them is the regular polygon's exterior
//! angle 2π/n within `angle_tolerance`: the local picture of a regular
//! polygon.

use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::{Vec2, cross};
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeSet;
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

pub use crate::cyclic_pursuit::CyclicPursuitError;
use crate::cyclic_pursuit::{cycle_without, rotate};

/// Cyclic pursuit by relative positions (module docs). Gains and
/// tolerances are public fields with working defaults.
#[derive(Clone, Debug)]
pub struct RelativeCyclicPursuit {
    order: Vec<AgentId>,
    graph: Graph,
    /// k: pursuit gain (1/s).
    pub gain: f64,
    /// φ: the rotation of the pursuit direction (rad); −π/n circles
    /// counter-clockwise.
    pub phi: f64,
    /// Allowed relative difference of an agent's two edge lengths.
    pub shape_tolerance: f64,
    /// Allowed error of the turn between its edges against 2π/n (rad).
    pub angle_tolerance: f64,
    /// Seconds an agent must have run the behavior before it is done.
    pub min_time: f64,
}

impl RelativeCyclicPursuit {
    /// Pursuit on the cycle `order` (each agent chases the one after it, the
    /// last the first). Defaults: k = 1, φ = −π/n, tolerances 5 % and
    /// 0.1 rad, min_time 10 s.
    pub fn new(order: &[AgentId]) -> Result<Self, CyclicPursuitError> {
        if order.len() < 3 {
            return Err(CyclicPursuitError::TooFewAgents(order.len()));
        }
        for (i, id) in order.iter().enumerate() {
            if order[..i].contains(id) {
                return Err(CyclicPursuitError::Repeated(*id));
            }
        }
        Ok(RelativeCyclicPursuit {
            order: order.to_vec(),
            graph: Graph::cycle(order),
            gain: 1.0,
            phi: -PI / order.len() as f64,
            shape_tolerance: 0.05,
            angle_tolerance: 0.1,
            min_time: 10.0,
        })
    }

    /// The cycle order.
    pub fn order(&self) -> &[AgentId] {
        &self.order
    }

    /// The agents before and after `me` on the cycle, if `me` is on it.
    fn prev_next(&self, me: AgentId) -> Option<(AgentId, AgentId)> {
        let n = self.order.len();
        let i = self.order.iter().position(|&a| a == me)?;
        Some((self.order[(i + n - 1) % n], self.order[(i + 1) % n]))
    }
}

impl Behavior for RelativeCyclicPursuit {
    fn name(&self) -> &str {
        "relative-cyclic-pursuit"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    /// Agents off the cycle, and an agent that does not hear `next`, hold
    /// still (û = 0).
    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let Some((_, next)) = self.prev_next(ctx.me) else {
            return Vec2::zeros();
        };
        match ctx.neighbor(next) {
            Some(n) => rotate(n.position - ctx.position, self.phi) * self.gain,
            None => Vec2::zeros(),
        }
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        let Some((prev, next)) = self.prev_next(ctx.me) else {
            return true;
        };
        let (Some(p), Some(n)) = (ctx.neighbor(prev), ctx.neighbor(next)) else {
            return false;
        };
        let back = ctx.position - p.position;
        let ahead = n.position - ctx.position;
        let (lb, la) = (back.norm(), ahead.norm());
        if !(lb > 0.0 && la > 0.0) {
            return false;
        }
        // The turn from the incoming edge to the outgoing one, |·| ≤ π; a
        // regular polygon turns 2π/n at every vertex (either way round).
        let turn = cross(back, ahead).atan2(back.dot(&ahead)).abs();
        ctx.elapsed >= self.min_time
            && (la - lb).abs() <= self.shape_tolerance * la.max(lb)
            && (turn - TAU / self.order.len() as f64).abs() <= self.angle_tolerance
    }

    /// The cycle closed over the robots left (φ = ∓π/(n − k) if φ was
    /// ∓π/n). Needs three.
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        let left = match cycle_without(&self.order, lost) {
            Ok(Some(left)) => left,
            Ok(None) => return Without::SameLaw,
            Err(why) => return Without::Cannot(why),
        };
        let circling = (self.phi.abs() - PI / self.order.len() as f64).abs() < 1e-12;
        let phi = if circling {
            self.phi.signum() * PI / left.len() as f64
        } else {
            self.phi
        };
        Without::Replaced(Arc::new(RelativeCyclicPursuit {
            graph: Graph::cycle(&left),
            phi,
            order: left,
            ..self.clone()
        }))
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = Parameter::new;
        vec![
            p(
                "gain",
                self.gain,
                "1/s",
                "k, gain towards R(phi)(x_next - x_i)",
            ),
            p(
                "phi",
                self.phi,
                "rad",
                "rotation of the pursuit direction (-pi/n circles ccw)",
            ),
            p(
                "shape_tolerance",
                self.shape_tolerance,
                "1",
                "allowed relative difference of an agent's two edges when done",
            ),
            p(
                "angle_tolerance",
                self.angle_tolerance,
                "rad",
                "allowed error of the turn at an agent against 2pi/n when done",
            ),
            p("min_time", self.min_time, "s", "least time run before done"),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use mission_kit::NeighborState;
    use mission_kit::facts::Facts;

    fn ids(n: u32) -> Vec<AgentId> {
        (1..=n).map(AgentId).collect()
    }

    /// Classical Runge–Kutta steps of the law for every agent (each hears
    /// everyone): the pure rotation of the regular polygon is kept to
    /// rounding, where Euler steps would grow it by (1 + (ω·dt)²)^(1/2) per
    /// step.
    fn simulate(b: &RelativeCyclicPursuit, x: &mut [Vec2], dt: f64, steps: usize) {
        let facts = Facts::default();
        let order = b.order().to_vec();
        let law = |x: &[Vec2]| -> Vec<Vec2> {
            let states: Vec<NeighborState> = (order.iter().zip(x.iter()))
                .map(|(&id, &position)| NeighborState { id, position })
                .collect();
            (0..order.len())
                .map(|i| {
                    b.nominal_control(&BehaviorContext {
                        me: order[i],
                        position: x[i],
                        heading: 0.0,
                        elapsed: 0.0,
                        neighbors: &states,
                        facts: &facts,
                    })
                })
                .collect()
        };
        let along = |x: &[Vec2], k: &[Vec2], h: f64| -> Vec<Vec2> {
            x.iter().zip(k).map(|(xi, ki)| xi + ki * h).collect()
        };
        for _ in 0..steps {
            let k1 = law(x);
            let k2 = law(&along(x, &k1, dt / 2.0));
            let k3 = law(&along(x, &k2, dt / 2.0));
            let k4 = law(&along(x, &k3, dt));
            for i in 0..x.len() {
                x[i] += (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (dt / 6.0);
            }
        }
    }

    #[test]
    fn random_starts_end_on_a_regular_polygon_about_their_centroid() {
        let mut rng = TestRng::new(11);
        for n in [3u32, 5, 8] {
            for _ in 0..5 {
                let b = RelativeCyclicPursuit::new(&ids(n)).unwrap();
                let mut x: Vec<Vec2> = (0..n)
                    .map(|_| Vec2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)))
                    .collect();
                let centroid = |x: &[Vec2]| x.iter().sum::<Vec2>() / x.len() as f64;
                let c0 = centroid(&x);
                simulate(&b, &mut x, 0.01, 20_000);
                // The centroid never moves (the j = 0 mode).
                assert!((centroid(&x) - c0).norm() < 1e-9);
                // Equal radii about it and equal edges: a regular polygon.
                let radii: Vec<f64> = x.iter().map(|p| (p - c0).norm()).collect();
                let r = radii[0];
                assert!(r > 1e-3, "n = {n}: collapsed to {r}");
                for (i, ri) in radii.iter().enumerate() {
                    assert!((ri - r).abs() < 1e-3 * r, "n = {n}: radius {i} {ri} vs {r}");
                    let e = (x[(i + 1) % n as usize] - x[i]).norm();
                    let regular = 2.0 * r * (PI / n as f64).sin();
                    assert!(
                        (e - regular).abs() < 1e-3 * r,
                        "n = {n}: edge {i} {e} vs {regular}"
                    );
                }
            }
        }
    }

    #[test]
    fn it_is_done_on_a_regular_polygon_only_and_after_min_time() {
        let order = ids(5);
        let b = RelativeCyclicPursuit::new(&order).unwrap();
        let polygon: Vec<Vec2> = (0..5)
            .map(|i| rotate(Vec2::new(0.4, 0.0), TAU * i as f64 / 5.0))
            .collect();
        let facts = Facts::default();
        let states = |x: &[Vec2]| -> Vec<NeighborState> {
            (order.iter().zip(x))
                .map(|(&id, &position)| NeighborState { id, position })
                .collect()
        };
        let done = |x: &[Vec2], elapsed: f64| {
            let s = states(x);
            (0..5).all(|i| {
                b.is_complete(&BehaviorContext {
                    me: order[i],
                    position: x[i],
                    heading: 0.0,
                    elapsed,
                    neighbors: &s,
                    facts: &facts,
                })
            })
        };
        assert!(done(&polygon, 10.0));
        assert!(!done(&polygon, 9.0), "min_time");
        let mut bent = polygon.clone();
        bent[2] += Vec2::new(0.1, 0.0);
        assert!(!done(&bent, 10.0));
        // The law keeps a regular polygon's size, turning it.
        let mut x = polygon.clone();
        simulate(&b, &mut x, 0.01, 1000);
        assert!((x[0].norm() - 0.4).abs() < 1e-6, "{}", x[0].norm());
        assert!((x[0] - polygon[0]).norm() > 0.1, "it turns");
    }

    #[test]
    fn dropping_an_agent_closes_the_cycle_and_keeps_it_circling() {
        let b = RelativeCyclicPursuit::new(&ids(5)).unwrap();
        let Without::Replaced(r) = b.without(&BTreeSet::from([AgentId(3)])) else {
            panic!("replaced");
        };
        let p = r.parameters();
        let phi = p.iter().find(|p| p.name == "phi").unwrap().value;
        assert!((phi + PI / 4.0).abs() < 1e-15);
        assert!(r.required_graph().has_pair(AgentId(2), AgentId(4)));
        assert!(matches!(
            b.without(&BTreeSet::from([AgentId(1), AgentId(2), AgentId(3)])),
            Without::Cannot(_)
        ));
    }
}
