//! A richer test simulator than [`super::testkit::euler`]: single
//! integrators ẋᵢ = sat_{u_max}(ûᵢ) (the speed bound the barrier QP would
//! impose), neighbours without the agent itself (as the agent node builds
//! them), a facts table the test may update, and a check, every step, that
//! each nominal control is finite and (optionally) within the behavior's
//! own documented speed bound.

use super::control::saturate;
use mission_kit::behavior::{Behavior, BehaviorContext, NeighborState};
use mission_kit::facts::{Fact, FactValue, Facts};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;

pub(crate) struct Sim {
    pub ids: Vec<AgentId>,
    pub x: Vec<Vec2>,
    pub t: f64,
    pub dt: f64,
    /// The robots' speed bound; every applied velocity is saturated to it.
    pub u_max: f64,
    /// If set, every nominal control must have norm ≤ this (+1e-9).
    pub nominal_bound: Option<f64>,
    pub facts: Facts,
    /// If set, agent i hears j only within this distance.
    pub range: Option<f64>,
}

impl Sim {
    pub(crate) fn new(ids: &[AgentId], x: Vec<Vec2>, dt: f64, u_max: f64) -> Self {
        assert_eq!(ids.len(), x.len());
        Sim {
            ids: ids.to_vec(),
            x,
            t: 0.0,
            dt,
            u_max,
            nominal_bound: Some(u_max),
            facts: Facts::new(),
            range: None,
        }
    }

    /// The neighbour states agent `i` hears.
    fn heard(&self, i: usize) -> Vec<NeighborState> {
        (0..self.ids.len())
            .filter(|&j| j != i)
            .filter(|&j| {
                self.range
                    .is_none_or(|r| (self.x[j] - self.x[i]).norm() <= r)
            })
            .map(|j| NeighborState {
                id: self.ids[j],
                position: self.x[j],
            })
            .collect()
    }

    fn with_context<R>(&self, i: usize, f: impl FnOnce(&BehaviorContext<'_>) -> R) -> R {
        let heard = self.heard(i);
        let ctx = BehaviorContext {
            me: self.ids[i],
            position: self.x[i],
            heading: 0.0,
            elapsed: self.t,
            neighbors: &heard,
            facts: &self.facts,
        };
        f(&ctx)
    }

    /// Every agent's nominal control now, checked finite and bounded.
    pub(crate) fn controls(&self, b: &dyn Behavior) -> Vec<Vec2> {
        (0..self.ids.len())
            .map(|i| {
                let u = self.with_context(i, |ctx| b.nominal_control(ctx));
                assert!(
                    u.x.is_finite() && u.y.is_finite(),
                    "{}: non-finite control for {} at t = {}",
                    b.name(),
                    self.ids[i],
                    self.t
                );
                if let Some(v) = self.nominal_bound {
                    assert!(
                        u.norm() <= v + 1e-9,
                        "{}: ‖û‖ = {} > {v} for {}",
                        b.name(),
                        u.norm(),
                        self.ids[i]
                    );
                }
                u
            })
            .collect()
    }

    /// One Euler step with saturated velocities.
    pub(crate) fn step(&mut self, b: &dyn Behavior) {
        let u = self.controls(b);
        for (xi, ui) in self.x.iter_mut().zip(&u) {
            *xi += self.dt * saturate(*ui, self.u_max);
        }
        self.t += self.dt;
    }

    /// `steps` steps, calling `watch` after each.
    pub(crate) fn run_watched(
        &mut self,
        b: &dyn Behavior,
        steps: usize,
        mut watch: impl FnMut(&Sim),
    ) {
        for _ in 0..steps {
            self.step(b);
            watch(self);
        }
    }

    /// Steps until every agent is complete (checked each step) or
    /// `max_steps` have passed; returns whether all completed.
    pub(crate) fn run_until_complete(&mut self, b: &dyn Behavior, max_steps: usize) -> bool {
        for _ in 0..max_steps {
            if self.all_complete(b) {
                return true;
            }
            self.step(b);
        }
        self.all_complete(b)
    }

    pub(crate) fn is_complete(&self, b: &dyn Behavior, i: usize) -> bool {
        self.with_context(i, |ctx| b.is_complete(ctx))
    }

    pub(crate) fn all_complete(&self, b: &dyn Behavior) -> bool {
        (0..self.ids.len()).all(|i| self.is_complete(b, i))
    }

    /// Records a tracked point fact (a moving subject) learned now.
    pub(crate) fn track_point(&mut self, name: &str, p: Vec2) {
        self.facts.learn(
            name,
            Fact {
                value: FactValue::Point([p.x, p.y]),
                learned_at: self.t,
                by: AgentId(0),
                tracking: true,
            },
        );
    }
}

pub(crate) fn ids(n: u32) -> Vec<AgentId> {
    (1..=n).map(AgentId).collect()
}

/// A context for one-off checks of a single agent.
pub(crate) fn lone_context<'a>(
    me: AgentId,
    position: Vec2,
    elapsed: f64,
    neighbors: &'a [NeighborState],
    facts: &'a Facts,
) -> BehaviorContext<'a> {
    BehaviorContext {
        me,
        position,
        heading: 0.0,
        elapsed,
        neighbors,
        facts,
    }
}
