//! Leader-follower: a leader drives to a goal; the followers trail it on a
//! spanning tree, each keeping a distance d from its parent.
//!
//! # The law
//! The leader ℓ runs go-to-goal at a walking speed v_ℓ:
//! û_ℓ = sat_{v_ℓ}(k_g (g − x_ℓ)). Follower i with parent p(i) (its
//! neighbour one hop closer to ℓ on the tree) runs the distance-keeping law
//!
//! ```text
//! eᵢ = x_p − xᵢ,   rᵢⱼ = ‖xᵢ − xⱼ‖
//! ûᵢ = sat_v( k (‖eᵢ‖ − d) eᵢ/‖eᵢ‖  +  k_s Σ_{j ∈ Sᵢ, rᵢⱼ < d_s} (d_s − rᵢⱼ)(xᵢ − xⱼ)/rᵢⱼ )
//! ```
//!
//! with Sᵢ the robots i hears other than its parent and its children.
//!
//! The first term is the edge law of distance-based formation control for
//! a single edge (the gradient of ½k(‖eᵢ‖ − d)², Mesbahi & Egerstedt,
//! "Graph Theoretic Methods in Multiagent Networks", §6; leader-follower
//! chains as in Desai, Ostrowski & Kumar, "Modeling and control of
//! formations of nonholonomic mobile robots", IEEE TRA 17(6), 2001, l-ψ
//! control with ψ free). It pulls i onto the circle of radius d about its
//! parent. The second term keeps i at least d_s (default d/2) from the
//! robots it hears other than its parent and its children (siblings, the
//! grand-parent, cousins), so a chain unfolds behind the leader instead of
//! folding onto itself; it vanishes once those are d_s apart. A longer
//! separation range makes local minima (measured: with d_s = d a tree of
//! five stalls with two grandchildren held off their parents by the root
//! and each other in 1 of 20 starts); collisions proper are the barrier
//! QP's job.
//!
//! While the leader walks at v_ℓ a follower settles at distance
//! d + v_ℓ/k from its parent (the error that drives it at v_ℓ), so choose
//! d + v_ℓ/k < Δ; the constructor requires v_ℓ < v so followers can catch
//! up.
//!
//! # Required graph and completion
//! The tree. The leader is done within `goal_tolerance` of g; a follower is
//! done when it hears its parent, |‖eᵢ‖ − d| ≤ `spacing_tolerance`, and no
//! heard robot but its parent and children is closer than
//! d_s − `spacing_tolerance`. Agents not on the tree hold and are done.

use super::control::{NotPositive, finite, go_to_point, positive, saturate, tie_break_direction};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use thiserror::Error;

/// Why a leader-follower was refused.
#[derive(Debug, Error, PartialEq)]
pub enum LeaderFollowerError {
    #[error("the leader {0} is not a node of the tree")]
    LeaderNotInTree(AgentId),
    #[error("the graph is not a tree (connected, one edge fewer than nodes)")]
    NotATree,
    #[error("the leader's goal is not a finite point")]
    BadGoal,
    #[error("the leader's speed {leader_speed} must be below the followers' {max_speed}")]
    LeaderTooFast { leader_speed: f64, max_speed: f64 },
    #[error(transparent)]
    Parameter(#[from] NotPositive),
}

/// Leader to a goal, followers on a tree behind it (module docs).
#[derive(Clone, Debug)]
pub struct LeaderFollower {
    tree: Graph,
    leader: AgentId,
    goal: Vec2,
    parent: BTreeMap<AgentId, AgentId>,
    spacing: f64,
    max_speed: f64,
    leader_speed: f64,
    /// k: followers' distance gain (1/s).
    pub gain: f64,
    /// k_s: followers' separation gain (1/s).
    pub separation_gain: f64,
    /// d_s: followers' separation range (m).
    pub separation_range: f64,
    /// k_g: the leader's goal gain (1/s).
    pub goal_gain: f64,
    /// Allowed ‖x_ℓ − g‖ for the leader's completion (m).
    pub goal_tolerance: f64,
    /// Allowed |‖eᵢ‖ − d| for a follower's completion (m).
    pub spacing_tolerance: f64,
}

impl LeaderFollower {
    /// `leader` walks to `goal` at `leader_speed`; the other nodes of
    /// `tree` follow their parents at `spacing` d, at up to `max_speed`.
    /// Defaults: k = 1, k_s = 1, d_s = d/2, k_g = 1, tolerances 0.02 m.
    pub fn new(
        tree: Graph,
        leader: AgentId,
        goal: Vec2,
        spacing: f64,
        leader_speed: f64,
        max_speed: f64,
    ) -> Result<Self, LeaderFollowerError> {
        if !tree.contains_node(leader) {
            return Err(LeaderFollowerError::LeaderNotInTree(leader));
        }
        if !tree.is_connected() || tree.edge_count() + 1 != tree.node_count() {
            return Err(LeaderFollowerError::NotATree);
        }
        if !finite(goal) {
            return Err(LeaderFollowerError::BadGoal);
        }
        let spacing = positive("spacing", spacing)?;
        let leader_speed = positive("leader_speed", leader_speed)?;
        let max_speed = positive("max_speed", max_speed)?;
        if leader_speed >= max_speed {
            return Err(LeaderFollowerError::LeaderTooFast {
                leader_speed,
                max_speed,
            });
        }
        // Parent = the neighbour one hop closer to the leader (unique on a
        // tree).
        let hops = tree.hop_distances(leader);
        let parent = tree
            .nodes()
            .filter(|&n| n != leader)
            .filter_map(|n| {
                let h = hops[&n];
                tree.neighbors(n).find(|m| hops[m] + 1 == h).map(|p| (n, p))
            })
            .collect();
        Ok(LeaderFollower {
            tree,
            leader,
            goal,
            parent,
            spacing,
            max_speed,
            leader_speed,
            gain: 1.0,
            separation_gain: 1.0,
            separation_range: spacing / 2.0,
            goal_gain: 1.0,
            goal_tolerance: 0.02,
            spacing_tolerance: 0.02,
        })
    }

    /// A chain: `order[0]` leads, each next one follows the one before.
    pub fn chain(
        order: &[AgentId],
        goal: Vec2,
        spacing: f64,
        leader_speed: f64,
        max_speed: f64,
    ) -> Result<Self, LeaderFollowerError> {
        let leader = *order.first().ok_or(LeaderFollowerError::NotATree)?;
        Self::new(
            Graph::line(order),
            leader,
            goal,
            spacing,
            leader_speed,
            max_speed,
        )
    }

    pub fn leader(&self) -> AgentId {
        self.leader
    }

    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// d, the distance each follower keeps from its parent (m).
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The agent `id` follows, if it is a follower.
    pub fn parent_of(&self, id: AgentId) -> Option<AgentId> {
        self.parent.get(&id).copied()
    }

    /// The separation push on agent `ctx.me` from heard robots closer than
    /// d_s, other than its parent and its children (which keep their own
    /// distance to it).
    fn separation(&self, ctx: &BehaviorContext<'_>, parent: AgentId) -> Vec2 {
        let mut push = Vec2::zeros();
        for n in ctx.neighbors {
            if n.id == ctx.me || n.id == parent || self.parent_of(n.id) == Some(ctx.me) {
                continue;
            }
            let away = ctx.position - n.position;
            let r = away.norm();
            if r < self.separation_range {
                let dir = if r > 1e-9 {
                    away / r
                } else {
                    tie_break_direction(ctx.me.0, n.id.0)
                };
                push += (self.separation_range - r) * dir;
            }
        }
        self.separation_gain * push
    }
}

impl Behavior for LeaderFollower {
    fn name(&self) -> &str {
        "leader-follower"
    }

    fn required_graph(&self) -> &Graph {
        &self.tree
    }

    /// A follower that does not hear its parent keeps only the separation
    /// term; one on top of its parent backs off along a fixed direction.
    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        if ctx.me == self.leader {
            return go_to_point(ctx.position, self.goal, self.goal_gain, self.leader_speed);
        }
        let Some(parent) = self.parent_of(ctx.me) else {
            return Vec2::zeros();
        };
        let mut u = self.separation(ctx, parent);
        if let Some(p) = ctx.neighbor(parent) {
            let e = p.position - ctx.position;
            let r = e.norm();
            let dir = if r > 1e-9 {
                e / r
            } else {
                -tie_break_direction(ctx.me.0, parent.0)
            };
            u += self.gain * (r - self.spacing) * dir;
        }
        saturate(u, self.max_speed)
    }

    /// The tree re-joined around each lost robot: its children follow its
    /// parent instead (a lost leader's first child, by id, leads and its
    /// other children follow that one), at the same spacing and speeds.
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        if !lost.iter().any(|&a| self.tree.contains_node(a)) {
            return Without::SameLaw;
        }
        // Parents after the losses: follow each chain up past lost robots.
        let mut leader = self.leader;
        let mut parent = self.parent.clone();
        for &gone in lost.iter().filter(|&&a| self.tree.contains_node(a)) {
            let children: Vec<AgentId> = (parent.iter())
                .filter(|(_, p)| **p == gone)
                .map(|(c, _)| *c)
                .collect();
            let up = if gone == leader {
                let Some(&first) = children.first() else {
                    return Without::Cannot("every robot of the tree was lost".into());
                };
                parent.remove(&first);
                leader = first;
                first
            } else {
                match parent.get(&gone) {
                    Some(&p) => p,
                    None => return Without::Cannot(format!("{gone} has no place in the tree")),
                }
            };
            for c in children.into_iter().filter(|&c| c != up) {
                parent.insert(c, up);
            }
            parent.remove(&gone);
        }
        let mut tree = Graph::empty([leader]);
        for (&c, &p) in &parent {
            tree.add_pair(c, p);
        }
        match LeaderFollower::new(
            tree,
            leader,
            self.goal,
            self.spacing,
            self.leader_speed,
            self.max_speed,
        ) {
            Ok(rebuilt) => Without::Replaced(Arc::new(LeaderFollower {
                tree: rebuilt.tree,
                leader,
                parent: rebuilt.parent,
                ..self.clone()
            })),
            Err(e) => Without::Cannot(e.to_string()),
        }
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        if ctx.me == self.leader {
            return (ctx.position - self.goal).norm() <= self.goal_tolerance;
        }
        let Some(parent) = self.parent_of(ctx.me) else {
            return true;
        };
        let Some(p) = ctx.neighbor(parent) else {
            return false;
        };
        let spaced =
            ((p.position - ctx.position).norm() - self.spacing).abs() <= self.spacing_tolerance;
        let clear = ctx
            .neighbors
            .iter()
            .filter(|n| n.id != ctx.me && n.id != parent && self.parent_of(n.id) != Some(ctx.me))
            .all(|n| {
                (n.position - ctx.position).norm() >= self.separation_range - self.spacing_tolerance
            });
        spaced && clear
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = Parameter::new;
        vec![
            p(
                "leader",
                self.leader.0 as f64,
                "id",
                "the agent that walks to the goal",
            ),
            p("goal_x", self.goal.x, "m", "x of the leader's goal"),
            p("goal_y", self.goal.y, "m", "y of the leader's goal"),
            p(
                "spacing",
                self.spacing,
                "m",
                "d, follower-to-parent distance",
            ),
            p(
                "leader_speed",
                self.leader_speed,
                "m/s",
                "v_l, the leader's top speed",
            ),
            p(
                "max_speed",
                self.max_speed,
                "m/s",
                "v, the followers' top speed",
            ),
            p("gain", self.gain, "1/s", "k, follower distance gain"),
            p(
                "separation_gain",
                self.separation_gain,
                "1/s",
                "k_s, follower separation gain",
            ),
            p(
                "goal_gain",
                self.goal_gain,
                "1/s",
                "k_g, leader's goal gain",
            ),
            p(
                "goal_tolerance",
                self.goal_tolerance,
                "m",
                "leader's arrival distance",
            ),
            p(
                "spacing_tolerance",
                self.spacing_tolerance,
                "m",
                "allowed |distance - d| when done",
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids, lone_context};
    use mission_kit::behavior::NeighborState;
    use mission_kit::facts::Facts;

    #[test]
    fn refuses_what_is_not_a_tree() {
        let g = Vec2::zeros();
        assert_eq!(
            LeaderFollower::new(Graph::cycle(&ids(4)), AgentId(1), g, 0.3, 0.1, 0.2).unwrap_err(),
            LeaderFollowerError::NotATree
        );
        assert_eq!(
            LeaderFollower::new(Graph::line(&ids(4)), AgentId(9), g, 0.3, 0.1, 0.2).unwrap_err(),
            LeaderFollowerError::LeaderNotInTree(AgentId(9))
        );
        assert!(matches!(
            LeaderFollower::chain(&ids(4), g, 0.3, 0.2, 0.2),
            Err(LeaderFollowerError::LeaderTooFast { .. })
        ));
        assert!(LeaderFollower::chain(&ids(4), g, 0.0, 0.1, 0.2).is_err());
        assert!(LeaderFollower::chain(&[], g, 0.3, 0.1, 0.2).is_err());
    }

    #[test]
    fn parents_point_towards_the_leader() {
        // Star-ish tree rooted at 3: 3-1, 3-2, 2-4.
        let tree = Graph::from_pairs([(3, 1), (3, 2), (2, 4)]);
        let lf = LeaderFollower::new(tree, AgentId(3), Vec2::zeros(), 0.3, 0.1, 0.2).unwrap();
        assert_eq!(lf.parent_of(AgentId(1)), Some(AgentId(3)));
        assert_eq!(lf.parent_of(AgentId(4)), Some(AgentId(2)));
        assert_eq!(lf.parent_of(AgentId(3)), None);
    }

    #[test]
    fn coincident_and_lonely_followers_stay_finite() {
        let lf = LeaderFollower::chain(&ids(3), Vec2::new(1.0, 0.0), 0.3, 0.1, 0.2).unwrap();
        let here = Vec2::new(0.5, 0.5);
        let on_top = [
            NeighborState {
                id: AgentId(1),
                position: here,
            },
            NeighborState {
                id: AgentId(3),
                position: here,
            },
        ];
        let ctx = lone_context(AgentId(2), here, 0.0, &on_top, Facts::none());
        let u = lf.nominal_control(&ctx);
        assert!(u.norm() > 0.0 && u.norm() <= 0.2 + 1e-12, "{u:?}");
        let alone = lone_context(AgentId(2), here, 0.0, &[], Facts::none());
        assert_eq!(lf.nominal_control(&alone), Vec2::zeros());
        assert!(!lf.is_complete(&alone));
    }

    /// Starts as the framework leaves them after assembling the tree: each
    /// follower within Δ of its parent, in a random direction.
    fn assembled_chain(rng: &mut TestRng, n: usize, delta: f64) -> Vec<Vec2> {
        let mut x = vec![Vec2::new(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))];
        while x.len() < n {
            let a = rng.uniform(0.0, std::f64::consts::TAU);
            let r = rng.uniform(0.1, 0.9 * delta);
            let p = x[x.len() - 1] + r * Vec2::new(a.cos(), a.sin());
            if x.iter().all(|q| (q - p).norm() >= 0.05) {
                x.push(p);
            }
        }
        x
    }

    #[test]
    fn a_chain_of_five_trails_its_leader_to_the_goal_from_spread_starts() {
        let team = ids(5);
        let delta = 0.5;
        let goal = Vec2::new(2.0, 1.0);
        let lf = LeaderFollower::chain(&team, goal, 0.3, 0.1, 0.2).unwrap();
        for seed in 0..30 {
            let mut rng = TestRng::new(500 + seed);
            let start = assembled_chain(&mut rng, 5, delta);
            let mut sim = Sim::new(&team, start, 0.01, 0.2);
            // Tree edges never stretch beyond Δ (d + v_l/k = 0.4 < 0.5).
            let mut longest: f64 = 0.0;
            let mut done = false;
            for _ in 0..8000 {
                sim.step(&lf);
                for k in 1..5 {
                    longest = longest.max((sim.x[k] - sim.x[k - 1]).norm());
                }
                if sim.all_complete(&lf) {
                    done = true;
                    break;
                }
            }
            assert!(done, "seed {seed}: not done at {:?}", sim.x);
            assert!(longest < delta, "seed {seed}: an edge reached {longest}");
            assert!((sim.x[0] - goal).norm() <= 0.02, "seed {seed}");
            for k in 1..5 {
                let r = (sim.x[k] - sim.x[k - 1]).norm();
                assert!((r - 0.3).abs() <= 0.02, "seed {seed} follower {k}: {r}");
            }
        }
    }

    #[test]
    fn a_tree_with_siblings_settles_behind_its_leader_hearing_only_within_range() {
        // 1 leads; 2 and 3 follow 1; 4 follows 2; 5 follows 3.
        let tree = Graph::from_pairs([(1, 2), (1, 3), (2, 4), (3, 5)]);
        let goal = Vec2::new(-1.5, 1.0);
        let lf = LeaderFollower::new(tree, AgentId(1), goal, 0.3, 0.1, 0.2).unwrap();
        let team = ids(5);
        for seed in 0..20 {
            let mut rng = TestRng::new(600 + seed);
            let root = Vec2::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
            let near = |rng: &mut TestRng, p: Vec2| {
                let a = rng.uniform(0.0, std::f64::consts::TAU);
                p + rng.uniform(0.15, 0.4) * Vec2::new(a.cos(), a.sin())
            };
            let x2 = near(&mut rng, root);
            let x3 = near(&mut rng, root);
            let x4 = near(&mut rng, x2);
            let x5 = near(&mut rng, x3);
            let mut sim = Sim::new(&team, vec![root, x2, x3, x4, x5], 0.01, 0.2);
            sim.range = Some(0.5);
            assert!(
                sim.run_until_complete(&lf, 10_000),
                "seed {seed}: {:?}",
                sim.x
            );
            for (child, parent) in [(1, 0), (2, 0), (3, 1), (4, 2)] {
                let r = (sim.x[child] - sim.x[parent]).norm();
                assert!(
                    (r - 0.3).abs() <= 0.02,
                    "seed {seed}: {child}->{parent} {r}"
                );
            }
            // Siblings 2 and 3 did not settle on top of each other.
            assert!(
                (sim.x[1] - sim.x[2]).norm() >= lf.separation_range - 0.02,
                "seed {seed}"
            );
        }
    }
}
