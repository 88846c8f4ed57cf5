//! Connectivity while behaviors run (the report's
//! `connectivity_violations`): a required edge of a running behavior's
//! graph is broken when it is longer than Δ + [`CONNECTIVITY_TOLERANCE`],
//! or when it is within Δ but not in the world's link graph, i.e. a wall
//! cuts it. Either way its two agents cannot hear each other; the second
//! case is also counted on its own (`occluded_required_edges`), and the
//! first such edge is kept so a plan's author can find the corner.

use super::tracker::CONNECTIVITY_TOLERANCE;
use crate::report::OccludedEdge;
use mission_kit::{AgentId, Graph, Plan};

/// One required edge of a running behavior at one tick: agent, neighbour,
/// the behavior's index and the distance between them (m).
pub(crate) type RunningEdge = (AgentId, AgentId, u32, f64);

/// The connectivity books of a run.
#[derive(Clone, Debug, Default)]
pub(crate) struct Connectivity {
    /// Ticks with a broken required edge (too long, or cut by a wall).
    pub violations: u64,
    /// Ticks with a required edge within Δ cut by a wall.
    pub occluded: u64,
    pub first_occluded: Option<OccludedEdge>,
    /// The longest required edge seen (m).
    pub max_edge: f64,
}

impl Connectivity {
    /// Books one tick at `time`: `edges` are the running behaviors'
    /// required edges, `links` the world's link graph (`None` without a
    /// world: distance only).
    pub fn observe(
        &mut self,
        time: f64,
        delta: f64,
        edges: &[RunningEdge],
        links: Option<&Graph>,
        plan: &Plan,
    ) {
        let (mut violated, mut occluded) = (false, false);
        for &(a, b, k, d) in edges {
            self.max_edge = self.max_edge.max(d);
            let cut = d <= delta && links.is_some_and(|g| !g.has_pair(a, b));
            if cut && self.first_occluded.is_none() {
                self.first_occluded = Some(OccludedEdge {
                    a: a.0.min(b.0),
                    b: a.0.max(b.0),
                    time,
                    behavior: (plan.behavior(k as usize))
                        .map_or_else(String::new, |b| format!("{k} ({})", b.name())),
                    distance: d,
                });
            }
            violated |= d > delta + CONNECTIVITY_TOLERANCE || cut;
            occluded |= cut;
        }
        self.violations += u64::from(violated);
        self.occluded += u64::from(occluded);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::AgentId;

    fn plan() -> Plan {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        (*s.plan).clone()
    }

    #[test]
    fn a_tick_with_a_too_long_or_cut_edge_is_one_violation() {
        let (a, b, c) = (AgentId(1), AgentId(2), AgentId(3));
        let plan = plan();
        let links = Graph::from_pairs([(1, 2)]);
        let mut books = Connectivity::default();
        // Tick 1: both edges fine (within Δ and linked, or beyond Δ by less
        // than the tolerance with no world to say).
        books.observe(0.1, 0.6, &[(a, b, 0, 0.5)], Some(&links), &plan);
        books.observe(0.2, 0.6, &[(a, b, 0, 0.6 + 0.5e-3)], None, &plan);
        assert_eq!((books.violations, books.occluded), (0, 0));
        // Tick 3: one edge too long, one cut: one tick, one occluded.
        let two = [(a, b, 0, 0.61), (b, c, 1, 0.3)];
        books.observe(0.3, 0.6, &two, Some(&links), &plan);
        assert_eq!((books.violations, books.occluded), (1, 1));
        let cut = books.first_occluded.clone().unwrap();
        assert_eq!((cut.a, cut.b, cut.time), (2, 3, 0.3));
        assert!(cut.behavior.starts_with("1 ("), "{}", cut.behavior);
        assert_eq!(books.max_edge, 0.61);
    }

    #[test]
    fn an_edge_exactly_at_the_tolerance_is_kept_and_just_past_it_broken() {
        let (a, b) = (AgentId(1), AgentId(2));
        let plan = plan();
        let mut books = Connectivity::default();
        let at = 0.6 + CONNECTIVITY_TOLERANCE;
        books.observe(0.1, 0.6, &[(a, b, 0, at)], None, &plan);
        assert_eq!(books.violations, 0, "Δ + tolerance itself is within it");
        books.observe(0.2, 0.6, &[(a, b, 0, at + 1e-12)], None, &plan);
        assert_eq!(books.violations, 1);
    }
}
