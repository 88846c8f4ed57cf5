//! The `Behavior` trait: what one step of a mission is.
//!
//! In the paper (Section II) a behavior is a triple: a nominal controller
//! ûᵢ = fᵢ(xᵢ, {xⱼ}ⱼ∈𝒩ᵢ), the communication graph 𝒢ₖ it needs to run, and
//! a local completion test sᵢ ∈ {0, 1} that feeds the consensus sequencer
//! (Algorithm 1). The framework (crate `agent`) makes ûᵢ safe and decides
//! when to switch; a behavior only says what it would like to do.

use crate::facts::Facts;
use crate::geometry::{Polygon, Vec2};
use crate::graph::Graph;
use crate::ids::AgentId;
use crate::map::HandOverAsk;
use std::collections::BTreeSet;
use std::fmt;
use std::sync::Arc;

/// What agent `me` knows of one neighbour when it computes its control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeighborState {
    pub id: AgentId,
    pub position: Vec2,
}

/// The local information a behavior may use: own state, neighbours' shared
/// states, and how long the behavior has been running.
#[derive(Clone, Copy, Debug)]
pub struct BehaviorContext<'a> {
    pub me: AgentId,
    pub position: Vec2,
    /// Heading (rad); single integrators report 0.
    pub heading: f64,
    /// Seconds since this agent started executing the behavior.
    pub elapsed: f64,
    /// Neighbours whose shared state reached `me` this tick (in range).
    pub neighbors: &'a [NeighborState],
    /// What `me` knows of the world so far (gossiped facts, see
    /// [`crate::facts`]).
    pub facts: &'a Facts,
}

impl BehaviorContext<'_> {
    /// The shared state of neighbour `id`, if it was heard.
    pub fn neighbor(&self, id: AgentId) -> Option<&NeighborState> {
        self.neighbors.iter().find(|n| n.id == id)
    }
}

/// A documented tunable of a behavior, for reports and `--help`-like listings.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub name: &'static str,
    pub value: f64,
    pub unit: &'static str,
    pub meaning: &'static str,
}

impl Parameter {
    /// Parameter `name` = `value` (`unit`): `meaning`.
    pub fn new(name: &'static str, value: f64, unit: &'static str, meaning: &'static str) -> Self {
        Parameter {
            name,
            value,
            unit,
            meaning,
        }
    }
}

/// An extra constraint a behavior asks the framework to keep while it runs
/// (paper, Section V-B, "initial constraints"), turned into barrier rows
/// by the agent crate like the graph's own. Both are finite-time barriers
/// with the connectivity rows' ᾱ: a robot that starts the transition out
/// of range, or inside the area, is brought to the constraint within the
/// theorem's T, and the behavior starts only once it holds (its keeps are
/// part of its assembly).
#[derive(Clone, Debug, PartialEq)]
pub enum Keep {
    /// Agent `agent` stays within `range` of `point` (e.g. the base
    /// operator's radio): h = range² − ‖xᵢ − point‖², with the full ᾱ (a
    /// point does not move: no ᾱ/2 as on an edge).
    Near {
        agent: AgentId,
        point: Vec2,
        range: f64,
    },
    /// Every agent in `agents` stays at least `distance` from the edges of
    /// `area` (an unsafe area): h = s(x) − distance on the signed distance
    /// s to its boundary (positive outside), so a robot inside is driven
    /// out.
    Away {
        agents: Vec<AgentId>,
        area: Polygon,
        distance: f64,
    },
}

impl Keep {
    /// Whether the constraint binds agent `id`.
    pub fn binds(&self, id: AgentId) -> bool {
        match self {
            Keep::Near { agent, .. } => *agent == id,
            Keep::Away { agents, .. } => agents.contains(&id),
        }
    }

    /// How far agent `id` at `x` breaks the constraint (m; ≤ 0 when kept).
    pub fn excess(&self, id: AgentId, x: Vec2) -> f64 {
        if !self.binds(id) {
            return f64::NEG_INFINITY;
        }
        match self {
            Keep::Near { point, range, .. } => (x - point).norm() - range,
            Keep::Away { area, distance, .. } => {
                let d = (area.edges())
                    .map(|e| e.distance(x))
                    .fold(f64::INFINITY, f64::min);
                if area.contains(x) {
                    distance + d
                } else {
                    distance - d
                }
            }
        }
    }
}

/// One coordinated behavior of a mission (paper, Section II).
pub trait Behavior: Send + Sync + fmt::Debug {
    /// A short name for logs and reports, e.g. `"cyclic-pursuit"`.
    fn name(&self) -> &str;

    /// The name of what agent `me` runs here: the behavior's own, or, in a
    /// stage of teams, its team's behavior's (the report's timelines say
    /// which behavior each robot ran, not only the stage).
    fn name_for(&self, me: AgentId) -> &str {
        let _ = me;
        self.name()
    }

    /// 𝒢ₖ: the communication graph this behavior needs. Its edges must be
    /// kept within range while it runs and assembled before it starts.
    fn required_graph(&self) -> &Graph;

    /// ûᵢ: the nominal single-integrator velocity (m/s) of agent `ctx.me`.
    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2;

    /// sᵢ: whether agent `ctx.me` considers the behavior's task done, from
    /// local information only.
    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool;

    /// The behavior's parameters, with units and meaning.
    fn parameters(&self) -> Vec<Parameter>;

    /// Extra constraints to keep while the behavior runs ([`Keep`]); none
    /// by default.
    fn keeps(&self) -> &[Keep] {
        &[]
    }

    /// What this behavior becomes for the team without the agents in
    /// `lost` (a plan with `on_agent_lost = "drop"`, docs/deploy.md). The
    /// default, [`Without::SameLaw`], keeps the law and the completion test
    /// and takes the lost agents' edges out of the required graph: right
    /// for behaviors where each robot's part stands on its own (go to a
    /// goal, hold, coverage). Behaviors built on an order or on roles
    /// (a cycle, a leader, a shape) rebuild themselves or say why they
    /// cannot go on.
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        let _ = lost;
        Without::SameLaw
    }

    /// The region agent `ctx.me`'s law works over, when it has one: a
    /// Voronoi behavior's cell (paper, Section V-A's coverage), as closed
    /// rings (outer boundaries of its parts and boundaries of the holes in
    /// it, each ring's last point joining its first). Agents publish it in
    /// their telemetry and the Rerun bridge draws it under `swarm/voronoi`.
    /// `None` by default.
    fn cell(&self, ctx: &BehaviorContext<'_>) -> Option<Vec<Vec<Vec2>>> {
        let _ = ctx;
        None
    }

    /// The hand-over agent `ctx.me` asks the world for this tick: a team
    /// crossing between a building's door and its inset's on a two-scale
    /// map ([`crate::map::HandOverAsk`], docs/design.md §6). The agent
    /// sends it with its command while the behavior runs. `None` by
    /// default.
    fn hand_over(&self, ctx: &BehaviorContext<'_>) -> Option<HandOverAsk> {
        let _ = ctx;
        None
    }

    /// This behavior with every branch on a decided fact taken for the
    /// values in `view` ([`crate::decision`], [`crate::Plan::resolved`]):
    /// a branch's variants may need different graphs, and once the value
    /// is decided the variant's graph is the one to assemble. `None` (the
    /// default) when nothing in it branches on a decided fact.
    fn resolve(&self, view: &Facts) -> Option<Arc<dyn Behavior>> {
        let _ = view;
        None
    }
}

/// The answer of [`Behavior::without`].
#[derive(Clone, Debug)]
pub enum Without {
    /// The same law and completion test over the required graph without
    /// the lost agents ([`without`] wraps the behavior so).
    SameLaw,
    /// A behavior of its own for the smaller team (e.g. a cycle closed
    /// over the robots left, spaced 2π/(n − 1)).
    Replaced(Arc<dyn Behavior>),
    /// The behavior cannot run without them, and why (e.g. "the leader
    /// agent 1 was lost").
    Cannot(String),
}

/// `behavior` for the team without `lost` ([`Behavior::without`]): itself
/// if none of `lost` is in its graph and it needs no rebuilding, a
/// replacement, or why it cannot go on.
pub fn without(
    behavior: &Arc<dyn Behavior>,
    lost: &BTreeSet<AgentId>,
) -> Result<Arc<dyn Behavior>, String> {
    match behavior.without(lost) {
        Without::Replaced(b) => Ok(b),
        Without::Cannot(why) => Err(why),
        Without::SameLaw
            if !lost
                .iter()
                .any(|&id| behavior.required_graph().contains_node(id)) =>
        {
            Ok(behavior.clone())
        }
        Without::SameLaw => Ok(Arc::new(SameLawWithout {
            graph: behavior.required_graph().without(lost),
            inner: behavior.clone(),
        })),
    }
}

/// A behavior's law over its graph without some agents ([`Without::SameLaw`]).
#[derive(Debug)]
struct SameLawWithout {
    inner: Arc<dyn Behavior>,
    graph: Graph,
}

impl Behavior for SameLawWithout {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn name_for(&self, me: AgentId) -> &str {
        self.inner.name_for(me)
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        self.inner.nominal_control(ctx)
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.inner.is_complete(ctx)
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.inner.parameters()
    }

    fn keeps(&self) -> &[Keep] {
        self.inner.keeps()
    }

    fn cell(&self, ctx: &BehaviorContext<'_>) -> Option<Vec<Vec<Vec2>>> {
        self.inner.cell(ctx)
    }

    fn hand_over(&self, ctx: &BehaviorContext<'_>) -> Option<HandOverAsk> {
        self.inner.hand_over(ctx)
    }

    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        match without(&self.inner, lost) {
            Ok(b) => Without::Replaced(b),
            Err(why) => Without::Cannot(why),
        }
    }
}
