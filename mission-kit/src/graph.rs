//! Communication graphs: what a behavior needs to be connected.
//!
//! Each behavior of the paper requires a graph 𝒢ₖ = (𝒱, ℰₖ) (Section II);
//! during a transition the robots keep ℰₖ and assemble ℰₖ₊₁, so the
//! framework needs unions, subset tests and neighbourhoods. Edges are
//! undirected and stored with the smaller id first.

use crate::geometry::Vec2;
use crate::ids::AgentId;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::fmt;

/// An undirected edge {a, b}, a ≠ b, stored with `a < b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Edge {
    a: AgentId,
    b: AgentId,
}

impl Edge {
    /// The edge between `x` and `y`, or `None` for a self-loop.
    pub fn new(x: impl Into<AgentId>, y: impl Into<AgentId>) -> Option<Edge> {
        let (x, y) = (x.into(), y.into());
        match x.cmp(&y) {
            std::cmp::Ordering::Less => Some(Edge { a: x, b: y }),
            std::cmp::Ordering::Greater => Some(Edge { a: y, b: x }),
            std::cmp::Ordering::Equal => None,
        }
    }

    /// The two ends, smaller id first.
    pub fn ends(&self) -> (AgentId, AgentId) {
        (self.a, self.b)
    }

    /// The end that is not `me`, if `me` is an end.
    pub fn other(&self, me: AgentId) -> Option<AgentId> {
        if me == self.a {
            Some(self.b)
        } else if me == self.b {
            Some(self.a)
        } else {
            None
        }
    }

    pub fn touches(&self, id: AgentId) -> bool {
        self.a == id || self.b == id
    }
}

impl fmt::Display for Edge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.a.0, self.b.0)
    }
}

/// An undirected graph over a set of agents. Nodes without edges are kept:
/// a behavior may need a robot that talks to nobody.
///
/// Besides its edges {a, b} (a < b) it keeps each edge reversed, (b, a), so
/// that [`Graph::neighbors`] is two range look-ups, O(log E + degree),
/// not a scan of every edge: the link graph of a thousand robots has
/// thousands of edges and every agent asks for its neighbours every tick.
/// Serialized as nodes and edges only.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(from = "GraphRepr", into = "GraphRepr")]
pub struct Graph {
    nodes: BTreeSet<AgentId>,
    edges: BTreeSet<Edge>,
    /// (b, a) for every edge {a, b}, a < b.
    reversed: BTreeSet<(AgentId, AgentId)>,
}

/// A [`Graph`] as it is written: its nodes and edges.
#[derive(Clone, Serialize, Deserialize)]
struct GraphRepr {
    nodes: BTreeSet<AgentId>,
    edges: BTreeSet<Edge>,
}

impl From<GraphRepr> for Graph {
    fn from(r: GraphRepr) -> Graph {
        Graph::from_parts(r.nodes, r.edges)
    }
}

impl From<Graph> for GraphRepr {
    fn from(g: Graph) -> GraphRepr {
        GraphRepr {
            nodes: g.nodes,
            edges: g.edges,
        }
    }
}

impl Graph {
    /// A graph with the given nodes and no edges.
    pub fn empty(nodes: impl IntoIterator<Item = AgentId>) -> Self {
        Graph {
            nodes: nodes.into_iter().collect(),
            ..Graph::default()
        }
    }

    /// A graph of `nodes` and `edges` (whose ends are among the nodes).
    fn from_parts(mut nodes: BTreeSet<AgentId>, edges: BTreeSet<Edge>) -> Self {
        let reversed = edges.iter().map(|e| (e.b, e.a)).collect();
        nodes.extend(edges.iter().flat_map(|e| [e.a, e.b]));
        Graph {
            nodes,
            edges,
            reversed,
        }
    }

    /// A graph from edges; the nodes are the edges' ends.
    pub fn from_edges(edges: impl IntoIterator<Item = Edge>) -> Self {
        let mut g = Graph::default();
        for e in edges {
            g.add_edge(e);
        }
        g
    }

    /// A graph from id pairs, e.g. `Graph::from_pairs([(1, 2), (2, 3)])`.
    /// Self-loops are ignored.
    pub fn from_pairs(pairs: impl IntoIterator<Item = (u32, u32)>) -> Self {
        Graph::from_edges(pairs.into_iter().filter_map(|(a, b)| Edge::new(a, b)))
    }

    /// The path (line) graph visiting `ids` in order.
    pub fn line(ids: &[AgentId]) -> Self {
        let mut g = Graph::empty(ids.iter().copied());
        for w in ids.windows(2) {
            g.add_pair(w[0], w[1]);
        }
        g
    }

    /// The cycle visiting `ids` in order and closing back to the first
    /// (the cyclic-pursuit graph). Fewer than three ids give a line.
    pub fn cycle(ids: &[AgentId]) -> Self {
        let mut g = Graph::line(ids);
        if ids.len() >= 3 {
            g.add_pair(ids[ids.len() - 1], ids[0]);
        }
        g
    }

    /// The complete graph on `ids`.
    pub fn complete(ids: &[AgentId]) -> Self {
        let mut g = Graph::empty(ids.iter().copied());
        for (i, &a) in ids.iter().enumerate() {
            for &b in &ids[i + 1..] {
                g.add_pair(a, b);
            }
        }
        g
    }

    /// The star with `center` joined to every other id.
    pub fn star(center: AgentId, others: &[AgentId]) -> Self {
        let mut g = Graph::empty(std::iter::once(center).chain(others.iter().copied()));
        for &o in others {
            g.add_pair(center, o);
        }
        g
    }

    /// A minimally rigid graph in the plane (2n − 3 edges, a Henneberg
    /// construction): every id after the first two joins the two before it
    /// — a strip of triangles. Formation control with distance constraints
    /// needs a rigid graph to pin down the shape.
    pub fn minimally_rigid(ids: &[AgentId]) -> Self {
        let mut g = Graph::line(ids);
        for w in ids.windows(3) {
            g.add_pair(w[0], w[2]);
        }
        g
    }

    pub fn add_node(&mut self, id: AgentId) {
        self.nodes.insert(id);
    }

    pub fn add_edge(&mut self, e: Edge) {
        let (a, b) = e.ends();
        self.nodes.insert(a);
        self.nodes.insert(b);
        self.edges.insert(e);
        self.reversed.insert((b, a));
    }

    /// Adds {a, b}; a self-loop is ignored.
    pub fn add_pair(&mut self, a: AgentId, b: AgentId) {
        if let Some(e) = Edge::new(a, b) {
            self.add_edge(e);
        }
    }

    pub fn nodes(&self) -> impl Iterator<Item = AgentId> + '_ {
        self.nodes.iter().copied()
    }

    pub fn edges(&self) -> impl Iterator<Item = Edge> + '_ {
        self.edges.iter().copied()
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    pub fn contains_node(&self, id: AgentId) -> bool {
        self.nodes.contains(&id)
    }

    pub fn contains_edge(&self, e: &Edge) -> bool {
        self.edges.contains(e)
    }

    /// Whether `a` and `b` are joined.
    pub fn has_pair(&self, a: AgentId, b: AgentId) -> bool {
        Edge::new(a, b).is_some_and(|e| self.edges.contains(&e))
    }

    /// 𝒩ᵢ: the agents joined to `id`, in id order.
    pub fn neighbors(&self, id: AgentId) -> impl Iterator<Item = AgentId> + '_ {
        let (low, high) = (AgentId(u32::MIN), AgentId(u32::MAX));
        let below = (self.reversed.range((id, low)..=(id, high))).map(|&(_, a)| a);
        let above = (self
            .edges
            .range(Edge { a: id, b: low }..=Edge { a: id, b: high }))
        .map(|e| e.b);
        below.chain(above)
    }

    pub fn degree(&self, id: AgentId) -> usize {
        self.neighbors(id).count()
    }

    /// 𝒢 ∪ 𝒢′: nodes and edges of both (the assembly graph ℰₖ ∪ ℰₖ₊₁).
    pub fn union(&self, other: &Graph) -> Graph {
        Graph::from_parts(
            self.nodes.union(&other.nodes).copied().collect(),
            self.edges.union(&other.edges).copied().collect(),
        )
    }

    /// The graph without the nodes in `gone` and every edge touching them
    /// (a team that lost agents, `on_agent_lost = "drop"`).
    pub fn without(&self, gone: &BTreeSet<AgentId>) -> Graph {
        Graph::from_parts(
            self.nodes.difference(gone).copied().collect(),
            (self.edges.iter())
                .filter(|e| !gone.contains(&e.a) && !gone.contains(&e.b))
                .copied()
                .collect(),
        )
    }

    /// Edges of `self` that `other` lacks (what a transition must build).
    pub fn edges_missing_from(&self, other: &Graph) -> Vec<Edge> {
        self.edges.difference(&other.edges).copied().collect()
    }

    /// Whether every edge of `self` is an edge of `other` (ℰ ⊆ ℰ′).
    pub fn is_subgraph_of(&self, other: &Graph) -> bool {
        self.edges.is_subset(&other.edges)
    }

    /// Adjacency lists, for the searches below.
    fn adjacency(&self) -> BTreeMap<AgentId, Vec<AgentId>> {
        let mut adj: BTreeMap<AgentId, Vec<AgentId>> =
            self.nodes.iter().map(|&n| (n, Vec::new())).collect();
        for e in &self.edges {
            let (a, b) = e.ends();
            adj.entry(a).or_default().push(b);
            adj.entry(b).or_default().push(a);
        }
        adj
    }

    /// Hop distances from `source` to every node it reaches (BFS).
    pub fn hop_distances(&self, source: AgentId) -> BTreeMap<AgentId, usize> {
        Graph::hops_over(&self.adjacency(), source)
    }

    /// Hop distances from `source` over adjacency lists `adj`.
    fn hops_over(
        adj: &BTreeMap<AgentId, Vec<AgentId>>,
        source: AgentId,
    ) -> BTreeMap<AgentId, usize> {
        let mut dist = BTreeMap::new();
        if !adj.contains_key(&source) {
            return dist;
        }
        dist.insert(source, 0);
        let mut queue = VecDeque::from([source]);
        while let Some(n) = queue.pop_front() {
            let d = dist[&n];
            for &m in &adj[&n] {
                if let std::collections::btree_map::Entry::Vacant(slot) = dist.entry(m) {
                    slot.insert(d + 1);
                    queue.push_back(m);
                }
            }
        }
        dist
    }

    /// The connected components, each sorted, in order of their smallest id.
    pub fn components(&self) -> Vec<Vec<AgentId>> {
        let adj = self.adjacency();
        let mut seen = BTreeSet::new();
        let mut out = Vec::new();
        for &n in &self.nodes {
            if seen.contains(&n) {
                continue;
            }
            let comp: Vec<AgentId> = Graph::hops_over(&adj, n).into_keys().collect();
            seen.extend(comp.iter().copied());
            out.push(comp);
        }
        out
    }

    /// Whether every node reaches every other (an empty graph is connected).
    pub fn is_connected(&self) -> bool {
        self.components().len() <= 1
    }

    /// The largest hop distance between two nodes, or `None` if the graph
    /// is disconnected. The consensus thresholds depend on it (docs/design.md §3).
    pub fn diameter(&self) -> Option<usize> {
        let (n, adj) = (self.nodes.len(), self.adjacency());
        let mut best = 0;
        for &s in &self.nodes {
            let d = Graph::hops_over(&adj, s);
            if d.len() != n {
                return None;
            }
            best = best.max(d.values().copied().max().unwrap_or(0));
        }
        Some(best)
    }

    /// Whether the framework `positions` (one per node, looked up by id) is
    /// infinitesimally rigid in the plane: the rigidity matrix has rank
    /// 2n − 3. With generic positions this is the graph's rigidity.
    /// Returns `false` if a node has no position.
    pub fn is_infinitesimally_rigid(&self, positions: &BTreeMap<AgentId, Vec2>) -> bool {
        let ids: Vec<AgentId> = self.nodes.iter().copied().collect();
        let n = ids.len();
        if n <= 1 {
            return true;
        }
        if ids.iter().any(|id| !positions.contains_key(id)) {
            return false;
        }
        let col = |id: AgentId| 2 * ids.binary_search(&id).expect("node listed");
        let mut r = nalgebra::DMatrix::<f64>::zeros(self.edges.len().max(1), 2 * n);
        for (row, e) in self.edges.iter().enumerate() {
            let (a, b) = e.ends();
            let d = positions[&a] - positions[&b];
            r[(row, col(a))] = d.x;
            r[(row, col(a) + 1)] = d.y;
            r[(row, col(b))] = -d.x;
            r[(row, col(b) + 1)] = -d.y;
        }
        let scale = r.amax().max(1e-300);
        r.rank(1e-9 * scale) == 2 * n - 3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(n: u32) -> Vec<AgentId> {
        (1..=n).map(AgentId).collect()
    }

    #[test]
    fn helpers_have_the_textbook_edge_counts_and_diameters() {
        let v = ids(8);
        assert_eq!(Graph::line(&v).edge_count(), 7);
        assert_eq!(Graph::line(&v).diameter(), Some(7));
        assert_eq!(Graph::cycle(&v).edge_count(), 8);
        assert_eq!(Graph::cycle(&v).diameter(), Some(4));
        assert_eq!(Graph::complete(&v).edge_count(), 28);
        assert_eq!(Graph::complete(&v).diameter(), Some(1));
        assert_eq!(Graph::star(v[0], &v[1..]).diameter(), Some(2));
        assert_eq!(Graph::minimally_rigid(&v).edge_count(), 2 * 8 - 3);
    }

    #[test]
    fn union_subset_and_missing_edges() {
        let a = Graph::from_pairs([(1, 2), (2, 3)]);
        let b = Graph::from_pairs([(2, 3), (3, 5)]);
        let u = a.union(&b);
        assert_eq!(u.edge_count(), 3);
        assert!(a.is_subgraph_of(&u) && b.is_subgraph_of(&u));
        assert!(!a.is_subgraph_of(&b));
        assert_eq!(b.edges_missing_from(&a), vec![Edge::new(3, 5).unwrap()]);
        assert_eq!(Edge::new(5, 3), Edge::new(3, 5));
        assert_eq!(Edge::new(4, 4), None);
    }

    #[test]
    fn connectivity_and_components() {
        let mut g = Graph::from_pairs([(1, 2), (3, 4)]);
        assert!(!g.is_connected());
        assert_eq!(g.diameter(), None);
        assert_eq!(g.components().len(), 2);
        g.add_pair(AgentId(2), AgentId(3));
        assert!(g.is_connected());
        assert_eq!(
            g.neighbors(AgentId(2)).collect::<Vec<_>>(),
            vec![AgentId(1), AgentId(3)]
        );
    }

    #[test]
    fn rigidity_of_triangle_strip_and_not_of_a_cycle() {
        let v = ids(5);
        let pos: BTreeMap<AgentId, Vec2> = v
            .iter()
            .enumerate()
            .map(|(k, &id)| {
                let t = k as f64 * 1.3 + 0.2;
                (id, Vec2::new(t.cos() * (1.0 + 0.1 * k as f64), t.sin()))
            })
            .collect();
        assert!(Graph::minimally_rigid(&v).is_infinitesimally_rigid(&pos));
        assert!(Graph::complete(&v).is_infinitesimally_rigid(&pos));
        assert!(!Graph::cycle(&v).is_infinitesimally_rigid(&pos));
    }
}
