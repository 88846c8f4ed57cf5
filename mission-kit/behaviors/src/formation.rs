//! Distance-based formation control with a leader: the formation law of
//! the paper, on a rigid graph, with one robot pulled to a goal.
//!
//! # The law
//! Every agent i runs the gradient (edge-tension) law
//!
//! ```text
//! ûᵢ = k Σ_{j∈𝒩ᵢ} (‖xᵢ − xⱼ‖² − dᵢⱼ²)(xⱼ − xᵢ)
//! ```
//!
//! which is −∇ᵢV for V = (k/4) Σ_{(i,j)∈ℰ} (‖xᵢ − xⱼ‖² − dᵢⱼ²)² (Mesbahi &
//! Egerstedt, "Graph Theoretic Methods in Multiagent Networks", §6; the
//! formation behavior of Pierpaoli et al.). On an infinitesimally rigid
//! graph the desired shape (up to rotation, translation and reflection) is
//! locally asymptotically stable (Krick, Broucke & Francis, "Stabilisation
//! of infinitesimally rigid formations of multi-robot networks", IJC 2009).
//!
//! The leader ℓ adds a saturated pull to its goal g:
//! û_ℓ += sat_v(k_g (g − x_ℓ)), where sat_v scales a vector down to length
//! v. This is the gradient of a Huber-type potential of ‖x_ℓ − g‖, so the
//! whole team still descends one potential, whose minimum 0 is reached
//! exactly when every distance is right and the leader sits on its goal.
//! The leader keeps its own edge terms so it does not outrun the team; the
//! followers never know the goal.
//!
//! # Required graph and completion
//! The formation graph. Agent i is done when it hears every graph
//! neighbour j and |‖xᵢ − xⱼ‖ − dᵢⱼ| ≤ `distance_tolerance` for each; the
//! leader also needs ‖x_ℓ − g‖ ≤ `goal_tolerance`.

use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::Vec2;
use mission_kit::graph::{Edge, Graph};
use mission_kit::ids::AgentId;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use thiserror::Error;

/// Why a formation was refused.
#[derive(Debug, Error, PartialEq)]
pub enum FormationError {
    #[error("edge {0} of the formation graph has no desired distance")]
    MissingDistance(Edge),
    #[error("a distance is given for {0}, which is not an edge of the formation graph")]
    NotAnEdge(Edge),
    #[error("the desired distance of edge {edge} must be a positive number, got {distance}")]
    BadDistance { edge: Edge, distance: f64 },
    #[error("the leader {0} is not a node of the formation graph")]
    LeaderNotInGraph(AgentId),
    #[error("the shape gives no position for {0}")]
    MissingPosition(AgentId),
    #[error("the formation graph is not infinitesimally rigid for the given shape")]
    NotRigid,
}

/// Formation with leader (see the module docs for the law). Gains and
/// tolerances are public fields with working defaults.
#[derive(Clone, Debug)]
pub struct FormationWithLeader {
    graph: Graph,
    distances: BTreeMap<Edge, f64>,
    /// ℓ: the agent pulled to the goal.
    pub leader: AgentId,
    /// g: the leader's goal (m).
    pub goal: Vec2,
    /// k: formation gain (1/(m²·s)).
    pub gain: f64,
    /// k_g: leader's goal gain (1/s).
    pub goal_gain: f64,
    /// v: the largest speed the goal term asks of the leader (m/s).
    pub goal_speed: f64,
    /// Allowed |‖xᵢ − xⱼ‖ − dᵢⱼ| for completion (m).
    pub distance_tolerance: f64,
    /// Allowed ‖x_ℓ − g‖ for the leader's completion (m).
    pub goal_tolerance: f64,
}

impl FormationWithLeader {
    /// A formation over `graph` with one desired distance per edge.
    /// Defaults: k = 2, k_g = 1, v = 0.1 m/s, tolerances 0.02 m and 0.03 m.
    pub fn new(
        graph: Graph,
        distances: impl IntoIterator<Item = (Edge, f64)>,
        leader: AgentId,
        goal: Vec2,
    ) -> Result<Self, FormationError> {
        let distances: BTreeMap<Edge, f64> = distances.into_iter().collect();
        for (&edge, &distance) in &distances {
            if !graph.contains_edge(&edge) {
                return Err(FormationError::NotAnEdge(edge));
            }
            if !(distance.is_finite() && distance > 0.0) {
                return Err(FormationError::BadDistance { edge, distance });
            }
        }
        if let Some(e) = graph.edges().find(|e| !distances.contains_key(e)) {
            return Err(FormationError::MissingDistance(e));
        }
        if !graph.contains_node(leader) {
            return Err(FormationError::LeaderNotInGraph(leader));
        }
        Ok(FormationWithLeader {
            graph,
            distances,
            leader,
            goal,
            gain: 2.0,
            goal_gain: 1.0,
            goal_speed: 0.1,
            distance_tolerance: 0.02,
            goal_tolerance: 0.03,
        })
    }

    /// A formation whose distances are those of `shape` (a position per
    /// node, any placement), refused unless the graph is infinitesimally
    /// rigid there, so the distances pin the shape down.
    pub fn from_shape(
        graph: Graph,
        shape: &BTreeMap<AgentId, Vec2>,
        leader: AgentId,
        goal: Vec2,
    ) -> Result<Self, FormationError> {
        if let Some(n) = graph.nodes().find(|n| !shape.contains_key(n)) {
            return Err(FormationError::MissingPosition(n));
        }
        if !graph.is_infinitesimally_rigid(shape) {
            return Err(FormationError::NotRigid);
        }
        let distances: Vec<(Edge, f64)> = graph
            .edges()
            .map(|e| {
                let (a, b) = e.ends();
                (e, (shape[&a] - shape[&b]).norm())
            })
            .collect();
        Self::new(graph, distances, leader, goal)
    }

    /// dᵢⱼ, if (i, j) is an edge.
    pub fn distance(&self, i: AgentId, j: AgentId) -> Option<f64> {
        Edge::new(i, j).and_then(|e| self.distances.get(&e).copied())
    }

    /// The desired distances, edge by edge.
    pub fn distances(&self) -> &BTreeMap<Edge, f64> {
        &self.distances
    }

    /// V = (k/4) Σ (‖xᵢ − xⱼ‖² − dᵢⱼ²)² over edges with both ends in
    /// `positions` (the formation part of the potential the law descends).
    pub fn potential(&self, positions: &BTreeMap<AgentId, Vec2>) -> f64 {
        let mut v = 0.0;
        for (e, d) in &self.distances {
            let (a, b) = e.ends();
            if let (Some(xa), Some(xb)) = (positions.get(&a), positions.get(&b)) {
                let err = (xa - xb).norm_squared() - d * d;
                v += err * err;
            }
        }
        self.gain * v / 4.0
    }
}

impl Behavior for FormationWithLeader {
    fn name(&self) -> &str {
        "formation-with-leader"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    /// Unheard neighbours contribute nothing; agents off the graph hold.
    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let mut u = Vec2::zeros();
        for j in self.graph.neighbors(ctx.me) {
            if let (Some(n), Some(d)) = (ctx.neighbor(j), self.distance(ctx.me, j)) {
                let e = n.position - ctx.position;
                u += (e.norm_squared() - d * d) * e;
            }
        }
        u *= self.gain;
        if ctx.me == self.leader {
            let pull = self.goal_gain * (self.goal - ctx.position);
            let norm = pull.norm();
            u += if norm > self.goal_speed {
                pull * (self.goal_speed / norm)
            } else {
                pull
            };
        }
        u
    }

    /// The same distances on the edges left (the shape may no longer be
    /// rigid: the robots left still keep every distance they share). A
    /// lost leader's goal goes to the robot left with the lowest id, so
    /// the formation settles with that robot on the goal (shifted by the
    /// two robots' offset in the shape); with no robot left it cannot go
    /// on.
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        if !lost.iter().any(|&a| self.graph.contains_node(a)) {
            return Without::SameLaw;
        }
        let graph = self.graph.without(lost);
        let leader = if lost.contains(&self.leader) {
            match graph.nodes().next() {
                Some(next) => next,
                None => return Without::Cannot("every robot of the formation was lost".into()),
            }
        } else {
            self.leader
        };
        Without::Replaced(Arc::new(FormationWithLeader {
            leader,
            distances: (self.distances.iter())
                .filter(|(e, _)| graph.contains_edge(e))
                .map(|(e, d)| (*e, *d))
                .collect(),
            graph,
            ..self.clone()
        }))
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        let distances_ok = self.graph.neighbors(ctx.me).all(|j| {
            match (ctx.neighbor(j), self.distance(ctx.me, j)) {
                (Some(n), Some(d)) => {
                    ((n.position - ctx.position).norm() - d).abs() <= self.distance_tolerance
                }
                _ => false,
            }
        });
        let goal_ok =
            ctx.me != self.leader || (ctx.position - self.goal).norm() <= self.goal_tolerance;
        distances_ok && goal_ok
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = Parameter::new;
        vec![
            p(
                "leader",
                self.leader.0 as f64,
                "id",
                "the agent pulled to the goal",
            ),
            p("goal_x", self.goal.x, "m", "x of the leader's goal"),
            p("goal_y", self.goal.y, "m", "y of the leader's goal"),
            p(
                "gain",
                self.gain,
                "1/(m^2 s)",
                "k, formation (edge-tension) gain",
            ),
            p(
                "goal_gain",
                self.goal_gain,
                "1/s",
                "k_g, leader's pull to its goal",
            ),
            p(
                "goal_speed",
                self.goal_speed,
                "m/s",
                "saturation of the leader's pull",
            ),
            p(
                "distance_tolerance",
                self.distance_tolerance,
                "m",
                "allowed distance error when done",
            ),
            p(
                "goal_tolerance",
                self.goal_tolerance,
                "m",
                "allowed leader-goal distance when done",
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::{TestRng, all_complete, euler};
    use mission_kit::behavior::NeighborState;

    fn ids(n: u32) -> Vec<AgentId> {
        (1..=n).map(AgentId).collect()
    }

    /// A fan around agent 5: the triangles (1,2,5), (2,3,5), (3,4,5).
    fn fan() -> Graph {
        Graph::from_pairs([(1, 2), (2, 3), (3, 4), (4, 5), (1, 5), (2, 5), (3, 5)])
    }

    /// Agents 1..4 at 60° steps on a circle of radius 0.4 about agent 5.
    fn half_hexagon() -> BTreeMap<AgentId, Vec2> {
        let mut s: BTreeMap<AgentId, Vec2> = (0..4)
            .map(|k| {
                let t = std::f64::consts::FRAC_PI_3 * k as f64;
                (AgentId(k + 1), 0.4 * Vec2::new(t.cos(), t.sin()))
            })
            .collect();
        s.insert(AgentId(5), Vec2::zeros());
        s
    }

    #[test]
    fn refuses_inconsistent_formations() {
        let g = Graph::from_pairs([(1, 2), (2, 3), (1, 3)]);
        let e12 = Edge::new(1, 2).unwrap();
        let e13 = Edge::new(1, 3).unwrap();
        let e23 = Edge::new(2, 3).unwrap();
        let goal = Vec2::zeros();
        assert_eq!(
            FormationWithLeader::new(g.clone(), [(e12, 1.0), (e23, 1.0)], AgentId(1), goal)
                .unwrap_err(),
            FormationError::MissingDistance(e13)
        );
        let e14 = Edge::new(1, 4).unwrap();
        assert_eq!(
            FormationWithLeader::new(g.clone(), [(e14, 1.0)], AgentId(1), goal).unwrap_err(),
            FormationError::NotAnEdge(e14)
        );
        let all = [(e12, 1.0), (e13, -1.0), (e23, 1.0)];
        assert!(matches!(
            FormationWithLeader::new(g.clone(), all, AgentId(1), goal),
            Err(FormationError::BadDistance { .. })
        ));
        let all = [(e12, 1.0), (e13, 1.0), (e23, 1.0)];
        assert_eq!(
            FormationWithLeader::new(g, all, AgentId(7), goal).unwrap_err(),
            FormationError::LeaderNotInGraph(AgentId(7))
        );
        // The cycle alone does not pin the half hexagon down.
        assert_eq!(
            FormationWithLeader::from_shape(
                Graph::cycle(&ids(5)),
                &half_hexagon(),
                AgentId(1),
                goal
            )
            .unwrap_err(),
            FormationError::NotRigid
        );
    }

    #[test]
    fn the_law_is_the_gradient_of_the_potential() {
        let f = FormationWithLeader::from_shape(fan(), &half_hexagon(), AgentId(1), Vec2::zeros())
            .unwrap();
        let x: BTreeMap<AgentId, Vec2> = ids(5)
            .into_iter()
            .zip(TestRng::new(3).spread(5, 0.6, 0.05))
            .collect();
        let all: Vec<NeighborState> = x
            .iter()
            .map(|(&id, &position)| NeighborState { id, position })
            .collect();
        let h = 1e-6;
        for &me in [AgentId(2), AgentId(5)].iter() {
            let ctx = BehaviorContext {
                me,
                position: x[&me],
                heading: 0.0,
                elapsed: 0.0,
                neighbors: &all,
                facts: mission_kit::facts::Facts::none(),
            };
            let u = f.nominal_control(&ctx);
            for axis in 0..2 {
                let (mut plus, mut minus) = (x.clone(), x.clone());
                plus.get_mut(&me).unwrap()[axis] += h;
                minus.get_mut(&me).unwrap()[axis] -= h;
                let grad = (f.potential(&plus) - f.potential(&minus)) / (2.0 * h);
                assert!(
                    (u[axis] + grad).abs() < 1e-6,
                    "{me} axis {axis}: {} vs {}",
                    u[axis],
                    -grad
                );
            }
        }
    }

    #[test]
    fn five_integrators_reach_their_distances_from_spread_starts() {
        let team = ids(5);
        let goal = Vec2::new(1.0, 0.5);
        let f = FormationWithLeader::from_shape(fan(), &half_hexagon(), AgentId(1), goal).unwrap();
        for seed in 0..20 {
            let mut x = TestRng::new(100 + seed).spread(5, 1.0, 0.1);
            // The leader walks to its goal at ≤ 0.1 m/s and drags the team.
            let t = euler(&f, &team, &mut x, 0.0, 0.01, 12_000);
            assert!(
                all_complete(&f, &team, &x, t),
                "seed {seed}: not done at {x:?}"
            );
            for (e, d) in f.distances() {
                let (a, b) = e.ends();
                let got = (x[a.index() - 1] - x[b.index() - 1]).norm();
                assert!(
                    (got - d).abs() <= f.distance_tolerance,
                    "seed {seed} edge {e}: {got} vs {d}"
                );
            }
            assert!(
                (x[0] - goal).norm() <= f.goal_tolerance,
                "seed {seed}: leader at {:?}",
                x[0]
            );
            // And the team keeps descending towards the exact shape.
            let before: BTreeMap<AgentId, Vec2> = team.iter().copied().zip(x.clone()).collect();
            euler(&f, &team, &mut x, t, 0.01, 2000);
            let after: BTreeMap<AgentId, Vec2> = team.iter().copied().zip(x.clone()).collect();
            assert!(f.potential(&after) < f.potential(&before), "seed {seed}");
        }
    }

    #[test]
    fn leader_alone_is_pulled_at_the_capped_speed() {
        let f = FormationWithLeader::from_shape(
            fan(),
            &half_hexagon(),
            AgentId(1),
            Vec2::new(5.0, 0.0),
        )
        .unwrap();
        let ctx = BehaviorContext {
            me: AgentId(1),
            position: Vec2::zeros(),
            heading: 0.0,
            elapsed: 0.0,
            neighbors: &[],
            facts: mission_kit::facts::Facts::none(),
        };
        assert!((f.nominal_control(&ctx) - Vec2::new(0.1, 0.0)).norm() < 1e-12);
        assert!(!f.is_complete(&ctx));
    }
}
