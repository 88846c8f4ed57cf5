//! Containment control: escort a subject inside the team's convex hull to
//! a goal (the safe zone).
//!
//! # The law
//! The subject's position s is the fact `subject_fact` (gossiped, tracked;
//! the world or a sensor updates it). The ring's centre leads the subject
//! towards the goal g by at most ℓ:
//!
//! ```text
//! c = s + sat_ℓ(g − s)
//! ```
//!
//! and the ring members (a cycle, in the given order) hold slots on the
//! circle of radius r about c, evenly spaced. With pᵢ = xᵢ − c, ρᵢ = ‖pᵢ‖,
//! radial and tangential unit vectors ê_ρ, ê_θ = J ê_ρ, and γ⁺ᵢ, γ⁻ᵢ the
//! counter-clockwise angles about c from i to its next and from its
//! previous member to i:
//!
//! ```text
//! ûᵢ = sat_{v_e}( k_r (r − ρᵢ) ê_ρ  +  k_θ r (γ⁺ᵢ − γ⁻ᵢ)/2 ê_θ )
//! ```
//!
//! The radial term is the radius term of the cyclic pursuit
//! ([`super::CyclicPursuit`]); the tangential term is a consensus on the
//! angular gaps (θ̇ᵢ ∝ γ⁺ᵢ − γ⁻ᵢ, a Laplacian on the cycle, whose sum of
//! gaps is fixed: they converge to 2π/n each, the ring's order is kept and
//! no member crosses the middle). This is containment in the sense of Ji,
//! Ferrari-Trecate, Egerstedt & Buffa, "Containment control in mobile
//! networks", IEEE TAC 53(8), 2008, with the roles turned round: the
//! robots are the leaders whose hull must hold the subject. The robots
//! never move faster than the escort speed v_e, so the subject, which the
//! world moves towards the team's centroid, is pulled along at most that
//! fast; c follows s, so the team waits for a slow subject. On a settled
//! ring s sits ℓ from the centre, inside the ring's polygon when
//! ℓ < r·cos(π/n) (the constructor checks it).
//!
//! If the fact is unknown every member holds (û = 0).
//!
//! # Required graph and completion
//! The cycle over the ring. Member i is done when the subject is known,
//! ‖c − g‖ ≤ ε, |ρᵢ − r| ≤ `radius_tolerance`, and it hears its next and
//! s lies strictly on the same side of the edge xᵢ → x_next as c. All
//! members done means s is inside the ring's polygon, hence inside the
//! team's hull ([`inside_convex_hull`](super::inside_convex_hull)).

use super::control::{NotPositive, finite, positive, saturate};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::{Vec2, cross};
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeSet;
use std::f64::consts::{PI, TAU};
use std::sync::Arc;
use thiserror::Error;

/// Why a containment escort was refused.
#[derive(Debug, Error, PartialEq)]
pub enum ContainmentError {
    #[error("containment needs at least 3 agents around the subject, got {0}")]
    TooFewAgents(usize),
    #[error("{0} appears twice in the ring order")]
    Repeated(AgentId),
    #[error("the goal is not a finite point")]
    BadGoal,
    #[error("the lead {lead} must be below r·cos(π/n) = {limit} to keep the subject inside")]
    LeadTooLong { lead: f64, limit: f64 },
    #[error(transparent)]
    Parameter(#[from] NotPositive),
}

/// Escort the subject at fact `subject_fact` to a goal (module docs).
#[derive(Clone, Debug)]
pub struct Containment {
    ring: Vec<AgentId>,
    graph: Graph,
    subject_fact: String,
    goal: Vec2,
    radius: f64,
    lead: f64,
    escort_speed: f64,
    /// k_r: radial gain (1/s).
    pub radial_gain: f64,
    /// k_θ: gap consensus gain (1/s).
    pub spacing_gain: f64,
    /// ε: the centre's distance to the goal that counts as arrived (m).
    pub epsilon: f64,
    /// Allowed |ρᵢ − r| when done (m).
    pub radius_tolerance: f64,
}

impl Containment {
    /// `ring` (a cycle, in order) escorts the subject whose position is the
    /// fact `subject_fact` to `goal`, on a circle of `radius` r whose centre
    /// leads the subject by up to r/2, at up to `escort_speed` v_e.
    /// Defaults: k_r = 1, k_θ = 1, ε = 0.05 m, radius tolerance 0.03 m.
    pub fn new(
        ring: &[AgentId],
        subject_fact: impl Into<String>,
        goal: Vec2,
        radius: f64,
        escort_speed: f64,
    ) -> Result<Self, ContainmentError> {
        if ring.len() < 3 {
            return Err(ContainmentError::TooFewAgents(ring.len()));
        }
        for (i, id) in ring.iter().enumerate() {
            if ring[..i].contains(id) {
                return Err(ContainmentError::Repeated(*id));
            }
        }
        if !finite(goal) {
            return Err(ContainmentError::BadGoal);
        }
        let radius = positive("radius", radius)?;
        Ok(Containment {
            ring: ring.to_vec(),
            graph: Graph::cycle(ring),
            subject_fact: subject_fact.into(),
            goal,
            radius,
            lead: radius / 2.0,
            escort_speed: positive("escort_speed", escort_speed)?,
            radial_gain: 1.0,
            spacing_gain: 1.0,
            epsilon: 0.05,
            radius_tolerance: 0.03,
        })
    }

    /// The same escort with lead ℓ (m), 0 < ℓ < r·cos(π/n).
    pub fn with_lead(mut self, lead: f64) -> Result<Self, ContainmentError> {
        let lead = positive("lead", lead)?;
        let limit = self.radius * (PI / self.ring.len() as f64).cos();
        if lead >= limit {
            return Err(ContainmentError::LeadTooLong { lead, limit });
        }
        self.lead = lead;
        Ok(self)
    }

    pub fn subject_fact(&self) -> &str {
        &self.subject_fact
    }

    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// c = s + sat_ℓ(g − s) for subject position `s`.
    pub fn center_for(&self, subject: Vec2) -> Vec2 {
        subject + saturate(self.goal - subject, self.lead)
    }

    fn rank(&self, id: AgentId) -> Option<usize> {
        self.ring.iter().position(|&a| a == id)
    }

    /// The previous and next members of `id` on the ring.
    fn ring_neighbours(&self, k: usize) -> (AgentId, AgentId) {
        let n = self.ring.len();
        (self.ring[(k + n - 1) % n], self.ring[(k + 1) % n])
    }

    /// The subject's position and the centre, if the fact is known and
    /// finite.
    fn subject_and_center(&self, ctx: &BehaviorContext<'_>) -> Option<(Vec2, Vec2)> {
        let s = ctx.facts.point(&self.subject_fact).filter(|s| finite(*s))?;
        Some((s, self.center_for(s)))
    }
}

/// The counter-clockwise angle from `p` to `q` about the origin, in [0, 2π).
fn ccw_angle(p: Vec2, q: Vec2) -> f64 {
    cross(p, q).atan2(p.dot(&q)).rem_euclid(TAU)
}

impl Behavior for Containment {
    fn name(&self) -> &str {
        "containment"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    /// A member that hears neither ring neighbour keeps only the radial
    /// term; one exactly on the centre leaves it along its slot's nominal
    /// direction 2πk/n.
    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let (Some(k), Some((_, c))) = (self.rank(ctx.me), self.subject_and_center(ctx)) else {
            return Vec2::zeros();
        };
        let p = ctx.position - c;
        let rho = p.norm();
        let radial = if rho > 1e-9 {
            p / rho
        } else {
            let a = TAU * k as f64 / self.ring.len() as f64;
            Vec2::new(a.cos(), a.sin())
        };
        let tangential = Vec2::new(-radial.y, radial.x);
        let mut u = self.radial_gain * (self.radius - rho) * radial;
        let (prev, next) = self.ring_neighbours(k);
        let me = rho.max(1e-9) * radial;
        let gap_next = ctx.neighbor(next).map(|n| ccw_angle(me, n.position - c));
        let gap_prev = ctx.neighbor(prev).map(|n| ccw_angle(n.position - c, me));
        let even = TAU / self.ring.len() as f64;
        // An unheard neighbour counts as evenly spaced.
        if gap_next.is_some() || gap_prev.is_some() {
            let diff = gap_next.unwrap_or(even) - gap_prev.unwrap_or(even);
            u += self.spacing_gain * self.radius * diff / 2.0 * tangential;
        }
        saturate(u, self.escort_speed)
    }

    /// The ring closed over the robots left (three at least), slots
    /// 2π/(n − k) apart; the lead shortened to 0.9·r·cos(π/(n − k)) if it
    /// is longer (the subject kept inside the smaller polygon with a
    /// margin: the default r/2 is exactly on a triangle's edge).
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        if !self.ring.iter().any(|a| lost.contains(a)) {
            return Without::SameLaw;
        }
        let left: Vec<AgentId> = (self.ring.iter())
            .filter(|a| !lost.contains(a))
            .copied()
            .collect();
        if left.len() < 3 {
            return Without::Cannot(format!(
                "a containment ring needs 3 robots, {} are left",
                left.len()
            ));
        }
        let limit = self.radius * (PI / left.len() as f64).cos();
        Without::Replaced(Arc::new(Containment {
            graph: Graph::cycle(&left),
            ring: left,
            lead: self.lead.min(0.9 * limit),
            ..self.clone()
        }))
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        let Some(k) = self.rank(ctx.me) else {
            return true;
        };
        let Some((s, c)) = self.subject_and_center(ctx) else {
            return false;
        };
        let (_, next) = self.ring_neighbours(k);
        let Some(n) = ctx.neighbor(next) else {
            return false;
        };
        let edge = n.position - ctx.position;
        let side_s = cross(edge, s - ctx.position);
        let side_c = cross(edge, c - ctx.position);
        (c - self.goal).norm() <= self.epsilon
            && ((ctx.position - c).norm() - self.radius).abs() <= self.radius_tolerance
            && side_s * side_c > 0.0
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = Parameter::new;
        vec![
            p("goal_x", self.goal.x, "m", "x of the safe zone"),
            p("goal_y", self.goal.y, "m", "y of the safe zone"),
            p(
                "radius",
                self.radius,
                "m",
                "r, radius of the ring about the centre",
            ),
            p(
                "lead",
                self.lead,
                "m",
                "l, how far the centre leads the subject",
            ),
            p(
                "escort_speed",
                self.escort_speed,
                "m/s",
                "v_e, saturation of the nominal control",
            ),
            p(
                "radial_gain",
                self.radial_gain,
                "1/s",
                "k_r, gain holding the radius",
            ),
            p(
                "spacing_gain",
                self.spacing_gain,
                "1/s",
                "k_theta, gain evening the gaps",
            ),
            p(
                "epsilon",
                self.epsilon,
                "m",
                "centre-to-goal distance when done",
            ),
            p(
                "radius_tolerance",
                self.radius_tolerance,
                "m",
                "allowed radius error when done",
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hull::inside_convex_hull;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids, lone_context};
    use mission_kit::behavior::NeighborState;
    use mission_kit::facts::Facts;

    const FACT: &str = "subject.position";

    #[test]
    fn refuses_bad_escorts() {
        let g = Vec2::new(1.0, 1.0);
        assert_eq!(
            Containment::new(&ids(2), FACT, g, 0.3, 0.1).unwrap_err(),
            ContainmentError::TooFewAgents(2)
        );
        assert_eq!(
            Containment::new(&[AgentId(1), AgentId(2), AgentId(1)], FACT, g, 0.3, 0.1).unwrap_err(),
            ContainmentError::Repeated(AgentId(1))
        );
        assert!(Containment::new(&ids(4), FACT, Vec2::new(f64::NAN, 0.0), 0.3, 0.1).is_err());
        assert!(Containment::new(&ids(4), FACT, g, 0.3, 0.0).is_err());
        let ok = Containment::new(&ids(4), FACT, g, 0.3, 0.1).unwrap();
        // r·cos(π/4) ≈ 0.212.
        assert!(matches!(
            ok.clone().with_lead(0.22),
            Err(ContainmentError::LeadTooLong { .. })
        ));
        assert!(ok.with_lead(0.2).is_ok());
    }

    #[test]
    fn unknown_subject_means_hold_and_not_done() {
        let b = Containment::new(&ids(4), FACT, Vec2::new(1.0, 1.0), 0.3, 0.1).unwrap();
        let heard = [NeighborState {
            id: AgentId(2),
            position: Vec2::new(0.3, 0.0),
        }];
        let ctx = lone_context(AgentId(1), Vec2::zeros(), 3.0, &heard, Facts::none());
        assert_eq!(b.nominal_control(&ctx), Vec2::zeros());
        assert!(!b.is_complete(&ctx));
    }

    #[test]
    fn members_on_the_centre_or_on_each_other_stay_finite() {
        let goal = Vec2::new(1.0, 1.0);
        let b = Containment::new(&ids(4), FACT, goal, 0.3, 0.1).unwrap();
        // Subject on the goal, so the centre is the goal; all four on it:
        // each leaves along its own slot direction and the ring forms.
        let mut sim = Sim::new(&ids(4), vec![goal; 4], 0.01, 0.2);
        sim.track_point(FACT, goal);
        let u = sim.controls(&b);
        for i in 0..4 {
            for j in 0..i {
                assert!((u[i] - u[j]).norm() > 0.05, "{u:?}");
            }
        }
        assert!(sim.run_until_complete(&b, 3000), "{:?}", sim.x);
        assert!(inside_convex_hull(&sim.x, goal));
        // Two members on one point off the centre: finite (checked by the
        // sim), and they split along the ring.
        let mut sim = Sim::new(
            &ids(4),
            vec![
                Vec2::new(1.3, 1.0),
                Vec2::new(1.3, 1.0),
                Vec2::new(0.7, 1.0),
                Vec2::new(1.0, 0.7),
            ],
            0.01,
            0.2,
        );
        sim.track_point(FACT, goal);
        assert!(sim.run_until_complete(&b, 3000), "{:?}", sim.x);
        // A member that hears nobody: only the radial term, towards r.
        let mut facts = Facts::new();
        facts.merge(&sim.facts);
        let ctx = lone_context(AgentId(1), goal + Vec2::new(0.1, 0.0), 0.0, &[], &facts);
        let u = b.nominal_control(&ctx);
        // k_r (r − ρ) = 1·(0.3 − 0.1) = 0.2 m/s outward, capped at v_e = 0.1.
        assert!((u - Vec2::new(0.1, 0.0)).norm() < 1e-12, "{u:?}");
        assert!(!b.is_complete(&ctx));
    }

    /// The subject the world simulates: towards the robots' centroid at a
    /// limited speed.
    fn subject_step(s: Vec2, robots: &[Vec2], dt: f64, speed: f64) -> Vec2 {
        let centroid = robots.iter().sum::<Vec2>() / robots.len() as f64;
        s + dt * saturate(0.5 * (centroid - s), speed)
    }

    #[test]
    fn the_subject_stays_inside_the_hull_all_the_way_to_the_safe_zone() {
        let team = ids(4);
        let goal = Vec2::new(1.5, 0.8);
        let ccw = Containment::new(&team, FACT, goal, 0.3, 0.1).unwrap();
        let reversed: Vec<AgentId> = team.iter().rev().copied().collect();
        let cw = Containment::new(&reversed, FACT, goal, 0.3, 0.1).unwrap();
        for seed in 0..25 {
            // Odd seeds give the ring clockwise: the law and the completion
            // test work either way round.
            let b = if seed % 2 == 0 { &ccw } else { &cw };
            let mut rng = TestRng::new(700 + seed);
            let mut s = Vec2::new(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
            // As cyclic pursuit around the subject leaves them: on a ring,
            // in order, with phase, spacing and radius errors.
            let phase = rng.uniform(0.0, TAU);
            let x: Vec<Vec2> = (0..4)
                .map(|k| {
                    let a = phase + TAU * k as f64 / 4.0 + rng.uniform(-0.3, 0.3);
                    s + rng.uniform(0.22, 0.4) * Vec2::new(a.cos(), a.sin())
                })
                .collect();
            assert!(inside_convex_hull(&x, s), "seed {seed}: bad start");
            let mut sim = Sim::new(&team, x, 0.01, 0.2);
            let mut done = false;
            for step in 0..6000 {
                sim.track_point(FACT, s);
                if sim.all_complete(b) {
                    done = true;
                    break;
                }
                sim.step(b);
                s = subject_step(s, &sim.x, sim.dt, 0.05);
                assert!(
                    inside_convex_hull(&sim.x, s),
                    "seed {seed} step {step}: subject {s:?} left the hull of {:?}",
                    sim.x
                );
            }
            assert!(done, "seed {seed}: not done, subject at {s:?}");
            assert!(
                (s - goal).norm() <= 0.15 + 0.05,
                "seed {seed}: subject at {s:?}"
            );
        }
    }
}
