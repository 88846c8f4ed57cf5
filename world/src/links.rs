//! The link graph: who can talk to whom this tick.
//!
//! (i, j) is linked iff ‖xᵢ − xⱼ‖ ≤ Δ and, with occlusion on, nothing
//! static cuts the segment between them (docs/design.md §6). The rule lives in one
//! function, [`link_graph_with`], that takes the line-of-sight test as a
//! closure: the world passes its rapier ray cast, and
//! [`geometric_link_graph`] passes the exact f64 segment test, so the two
//! differ only in how they answer "is this segment cut?".
//!
//! Every robot is a node of the graph, linked or not.

use crate::statics::StaticGeometry;
use mission_kit::{AgentId, Graph, Vec2};
use std::collections::BTreeMap;

/// What building one link graph cost: pairs measured and segments cast.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkWork {
    /// Candidate pairs whose distance was computed (the spatial grid's).
    pub pairs_examined: u64,
    /// Line-of-sight tests made (pairs within range, with occlusion on).
    pub ray_casts: u64,
}

/// The link graph over `positions` with radio range `range`, asking
/// `line_of_sight(xᵢ, xⱼ)` only for pairs within range (so pass
/// `|_, _| true` for no occlusion). The pairs within range come from a
/// uniform grid ([`mission_kit::spatial`]), so the cost grows with the
/// robots and their neighbours, not with every pair.
pub fn link_graph_with(
    positions: &BTreeMap<AgentId, Vec2>,
    range: f64,
    line_of_sight: impl FnMut(Vec2, Vec2) -> bool,
) -> Graph {
    link_graph_counted(positions, range, line_of_sight).0
}

/// [`link_graph_with`], and what it cost.
pub fn link_graph_counted(
    positions: &BTreeMap<AgentId, Vec2>,
    range: f64,
    mut line_of_sight: impl FnMut(Vec2, Vec2) -> bool,
) -> (Graph, LinkWork) {
    let mut graph = Graph::empty(positions.keys().copied());
    let (ids, points): (Vec<AgentId>, Vec<Vec2>) =
        positions.iter().map(|(&id, &p)| (id, p)).unzip();
    let near = mission_kit::spatial::pairs_within(&points, range);
    let mut work = LinkWork {
        pairs_examined: near.examined,
        ray_casts: 0,
    };
    for (i, j) in near.pairs {
        work.ray_casts += 1;
        if line_of_sight(points[i], points[j]) {
            graph.add_pair(ids[i], ids[j]);
        }
    }
    (graph, work)
}

/// The link graph by pure geometry: range check, and with `occluders`
/// given, exact segment intersection against its walls and building edges.
/// The reference the world's ray-cast graph is tested against.
pub fn geometric_link_graph(
    positions: &BTreeMap<AgentId, Vec2>,
    range: f64,
    occluders: Option<&StaticGeometry>,
) -> Graph {
    match occluders {
        Some(g) => link_graph_with(positions, range, |a, b| g.geometric_line_of_sight(a, b)),
        None => link_graph_with(positions, range, |_, _| true),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Arena;
    use mission_kit::Segment;

    #[test]
    fn range_is_inclusive_and_isolated_robots_are_nodes() {
        let positions = BTreeMap::from([
            (AgentId(1), Vec2::new(0.0, 0.0)),
            (AgentId(2), Vec2::new(0.5, 0.0)),
            (AgentId(3), Vec2::new(3.0, 0.0)),
        ]);
        let g = geometric_link_graph(&positions, 0.5, None);
        assert!(g.has_pair(AgentId(1), AgentId(2)));
        assert_eq!(g.edge_count(), 1);
        assert_eq!(g.node_count(), 3);
        let wall = StaticGeometry::new(
            Arena::centered(10.0, 10.0),
            vec![Segment::new(Vec2::new(0.25, -1.0), Vec2::new(0.25, 1.0))],
            vec![],
        );
        assert_eq!(
            geometric_link_graph(&positions, 0.5, Some(&wall)).edge_count(),
            0
        );
    }
}
