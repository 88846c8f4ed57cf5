//! Test helpers for behaviors: a seeded random source and an Euler
//! simulation of single integrators ẋᵢ = ûᵢ driven by a behavior's nominal
//! controller alone (no barrier QP), with every agent hearing every other.

use mission_kit::behavior::{Behavior, BehaviorContext, NeighborState};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::rng::SplitMix64;

/// The vocabulary's SplitMix64 with the helpers behavior tests use.
pub(crate) struct TestRng(SplitMix64);

impl TestRng {
    pub(crate) fn new(seed: u64) -> Self {
        TestRng(SplitMix64::new(seed))
    }

    /// Uniform in [lo, hi).
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform(lo, hi)
    }

    /// `n` points uniform in the box [−half, half]², at least `min_gap` apart.
    pub(crate) fn spread(&mut self, n: usize, half: f64, min_gap: f64) -> Vec<Vec2> {
        let mut pts: Vec<Vec2> = Vec::with_capacity(n);
        while pts.len() < n {
            let p = Vec2::new(self.uniform(-half, half), self.uniform(-half, half));
            if pts.iter().all(|q| (q - p).norm() >= min_gap) {
                pts.push(p);
            }
        }
        pts
    }
}

fn states(ids: &[AgentId], x: &[Vec2]) -> Vec<NeighborState> {
    ids.iter()
        .zip(x)
        .map(|(&id, &position)| NeighborState { id, position })
        .collect()
}

fn context<'a>(
    me: usize,
    ids: &[AgentId],
    x: &[Vec2],
    t: f64,
    all: &'a [NeighborState],
) -> BehaviorContext<'a> {
    BehaviorContext {
        me: ids[me],
        position: x[me],
        heading: 0.0,
        elapsed: t,
        neighbors: all,
        facts: mission_kit::facts::Facts::none(),
    }
}

/// Runs `steps` Euler steps of length `dt` from time `t0`; returns the time
/// reached.
pub(crate) fn euler(
    behavior: &dyn Behavior,
    ids: &[AgentId],
    x: &mut [Vec2],
    t0: f64,
    dt: f64,
    steps: usize,
) -> f64 {
    let mut t = t0;
    for _ in 0..steps {
        let all = states(ids, x);
        let u: Vec<Vec2> = (0..ids.len())
            .map(|i| behavior.nominal_control(&context(i, ids, x, t, &all)))
            .collect();
        for (xi, ui) in x.iter_mut().zip(&u) {
            *xi += dt * ui;
        }
        t += dt;
    }
    t
}

/// Whether every agent's completion test holds at time `t`.
pub(crate) fn all_complete(behavior: &dyn Behavior, ids: &[AgentId], x: &[Vec2], t: f64) -> bool {
    let all = states(ids, x);
    (0..ids.len()).all(|i| behavior.is_complete(&context(i, ids, x, t, &all)))
}
