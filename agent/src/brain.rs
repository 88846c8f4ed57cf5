//! [`AgentBrain`]: one agent's step, inputs in, command out, no I/O.
//!
//! Per tick (docs/design.md §4): update σ/η with the consensus sequencer and switch
//! phase if it says so; compute û from the behavior that runs in the phase;
//! build the rows (connectivity over ℰₖ while executing bₖ, over
//! ℰₖ₋₁ ∪ ℰₖ while assembling 𝒢ₖ; collision against every neighbour heard;
//! walls and ellipses within the horizon; the stage's extra constraints of
//! Section V-B ([`mission_kit::Keep`]: in range of a point, off an area,
//! both finite-time barriers reached within T), under the same rule as the
//! graph; the input bound); filter. A behavior's keeps are part of its
//! assembly: bₖ starts once 𝒢ₖ is assembled and its keeps hold.
//!
//! While assembling 𝒢ₖ the robots keep running bₖ₋₁ (the graph bₖ needs is
//! not there yet), so the transition bends bₖ₋₁'s motion only as much as
//! the new edges require: the paper's minimally invasive transition. The
//! first graph is assembled with û = 0.
//!
//! Near the robot of a lost agent (it stands still) û is first turned
//! round it ([`crate::detour`]).

use crate::consensus::{ConsensusRule, ConsensusValue, Mode, Phase, Sequencer, Switch};
use crate::constraints::{
    BarrierParams, Row, RowKind, away_rows, collision_row, connectivity_row, ellipse_row,
    input_bound_rows, near_row, sight_rows, wall_row,
};
use crate::detour::{Side, around_stopped};
use crate::safety::{FilterCounters, FilterStatus, SafetyFilter};
use crate::unicycle::NearIdentity;
use mission_kit::map::HandOverAsk;
use mission_kit::{
    AgentId, BehaviorContext, Ellipse, Facts, Graph, Keep, NeighborState, OnAgentLost, Plan,
    PlanError, Polygon, Pose, Segment, Vec2,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::sync::Arc;

/// Everything an agent is configured with besides its plan.
#[derive(Clone, Debug)]
pub struct BrainConfig {
    pub barrier: BarrierParams,
    pub consensus: ConsensusRule,
    /// M, the weight of squared slack on relaxed connectivity rows.
    pub slack_penalty: f64,
    /// Static walls (map segments; polygons as their edges).
    pub walls: Vec<Segment>,
    /// Static elliptical obstacles.
    pub ellipses: Vec<Ellipse>,
    /// The connectivity rows aim at Δ − this (m), while an edge counts as
    /// assembled (sᵢ = 1 for η) at Δ. The barrier drives h to exactly 0,
    /// where sampled control makes the length chatter by ~1e-5 m; aiming at
    /// Δ itself would make the link and sᵢ flicker and restart consensus.
    /// The finite-time bound computed with Δ still holds (the rows push
    /// harder than a barrier at Δ would).
    pub assembly_margin: f64,
    /// What the plan does when an agent is lost: with
    /// [`OnAgentLost::Drop`] the brain runs the plan without it
    /// ([`AgentBrain::drop_agent`]).
    pub on_agent_lost: OnAgentLost,
    /// How the robots get from one graph to the next.
    pub transition: Transition,
    /// Unicycle robots: the brain controls the point d ahead of the axle
    /// (the near-identity map, [`crate::unicycle`]); its rows use Δ − 2d
    /// and Dₐ + 2d, so the robots' centres keep Δ and Dₐ ([`Self::point_barrier`]).
    /// `None`: single integrators.
    pub unicycle: Option<NearIdentity>,
}

/// How a transition from bₖ₋₁ to bₖ moves the robots while 𝒢ₖ is
/// assembled (the first graph is always assembled the FCBF way, from û = 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Transition {
    /// The paper's minimally invasive transition: bₖ₋₁ keeps running,
    /// with FCBF rows over ℰₖ₋₁ ∪ ℰₖ bending it only as far as the new
    /// edges require.
    #[default]
    Fcbf,
    /// The baseline the paper compares with: rendezvous over 𝒢ₖ₋₁ (the
    /// graph still held), ûᵢ = k_g Σⱼ∈𝒩ᵢ(𝒢ₖ₋₁) (xⱼ − xᵢ) with k_g =
    /// [`GLUE_GAIN`], its edges kept by their rows and no rows for the new
    /// ones, until 𝒢ₖ is assembled (the contraction brings them in range
    /// when 𝒢ₖ₋₁ is connected).
    RendezvousGlue,
}

/// k_g of [`Transition::RendezvousGlue`] (1/s): the rendezvous behavior's
/// default gain.
pub const GLUE_GAIN: f64 = 1.0;

/// Ends of walls farther than this (m) from a required edge's segment
/// add no line-of-sight row ([`crate::constraints::sight_rows`]).
pub const SIGHT_HORIZON: f64 = 0.15;

impl BrainConfig {
    pub fn new(barrier: BarrierParams, consensus: ConsensusRule) -> Self {
        BrainConfig {
            barrier,
            consensus,
            slack_penalty: 1e4,
            walls: Vec::new(),
            ellipses: Vec::new(),
            assembly_margin: 2e-3,
            on_agent_lost: OnAgentLost::Continue,
            transition: Transition::Fcbf,
            unicycle: None,
        }
    }

    /// The barrier the rows use: [`Self::barrier`] as given for single
    /// integrators; for unicycles, Δ − 2d and Dₐ + 2d on the controlled
    /// points: two points within Δ − 2d have their centres within Δ, two
    /// points Dₐ + 2d apart have their centres at least Dₐ apart (each point
    /// is d from its centre), and walls kept at their clearance + d. The
    /// Robotarium's certificate adds d only to Dₐ.
    pub fn point_barrier(&self) -> BarrierParams {
        match self.unicycle {
            None => self.barrier,
            Some(m) => BarrierParams {
                delta: self.barrier.delta - 2.0 * m.projection_distance,
                safety_distance: m.inflate_safety_distance(self.barrier.safety_distance),
                wall_clearance: self.barrier.wall_clearance + m.projection_distance,
                ..self.barrier
            },
        }
    }

    /// How far the controlled point may be from the robot's centre (m): 0,
    /// or d for unicycles. Keeps are held this much inside at the point.
    pub fn point_offset(&self) -> f64 {
        self.unicycle.map_or(0.0, |m| m.projection_distance)
    }

    /// The point the brain controls on a robot at `pose`: its centre, or
    /// for unicycles the point d ahead.
    pub fn control_point(&self, pose: &Pose) -> Vec2 {
        match self.unicycle {
            None => pose.position,
            Some(m) => m.point(pose),
        }
    }

    /// Adds the edges of a polygon (a building's outline, a room) as walls:
    /// one row per edge, which stays correct at concave corners.
    pub fn add_polygon_walls(&mut self, polygon: &Polygon) -> &mut Self {
        self.walls.extend(polygon.edges());
        self
    }
}

/// What agent i hears from neighbour j this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeighborReport {
    pub id: AgentId,
    pub position: Vec2,
    pub consensus: ConsensusValue,
}

/// A position of an agent out of range, relayed over several hops
/// (docs/design.md §4): used only to build connectivity rows towards future
/// neighbours, never for consensus or collision avoidance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionEstimate {
    pub id: AgentId,
    pub position: Vec2,
    /// Seconds since the position was measured.
    pub age: f64,
}

/// The inputs of one step.
#[derive(Clone, Copy, Debug)]
pub struct Percept<'a> {
    /// Seconds since the mission started.
    pub time: f64,
    pub pose: Pose,
    /// Neighbours in range (the radio layer filters the rest).
    pub neighbors: &'a [NeighborReport],
    /// Relayed positions of agents out of range (may be empty).
    pub estimates: &'a [PositionEstimate],
    /// Robots whose agents are gone (liveliness lost) where the world holds
    /// them still: obstacles, with a collision row each and no part in the
    /// consensus or the behaviors (may be empty).
    pub silent: &'a [NeighborState],
}

/// Per-step numbers for telemetry (the `counters` idea of rapier).
#[derive(Clone, Debug, PartialEq)]
pub struct StepTelemetry {
    pub rows: usize,
    /// Kinds of the rows tight at the command.
    pub active: Vec<RowKind>,
    pub solve_ns: u64,
    pub status: FilterStatus,
    /// Required neighbours neither heard nor relayed this tick: no row
    /// could be built for them.
    pub unheard_required: Vec<AgentId>,
    pub nominal: Vec2,
    /// The running behavior's cell of this agent ([`Behavior::cell`]):
    /// a Voronoi behavior's, as closed rings.
    pub cell: Option<Vec<Vec<Vec2>>>,
}

/// The outputs of one step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepOutput {
    /// The safe velocity command (finite, within u_max).
    pub command: Vec2,
    /// What to share with neighbours.
    pub shared: ConsensusValue,
    /// The phase after this step.
    pub phase: Phase,
    pub switched: Option<Switch>,
    pub finished: bool,
    pub telemetry: StepTelemetry,
    /// The hand-over to ask the world for with this command
    /// ([`mission_kit::Behavior::hand_over`]).
    pub hand_over: Option<HandOverAsk>,
}

/// One agent of the team: plan, sequencer and safety filter.
#[derive(Debug)]
pub struct AgentBrain {
    id: AgentId,
    /// The plan run: the one written, or it without the dropped agents.
    plan: Arc<Plan>,
    /// The plan as written, which `plan` is rebuilt from.
    written: Arc<Plan>,
    /// Agents lost and dropped from the plan (`on_agent_lost = "drop"`).
    dropped: BTreeSet<AgentId>,
    config: BrainConfig,
    sequencer: Sequencer,
    filter: SafetyFilter,
    behavior_started: f64,
    rows: Vec<Row>,
    /// What this agent knows of the world (its sensors and gossip).
    facts: Facts,
    /// What its plan decided from them for the live team
    /// (mission_kit::decision; never gossiped).
    derived: Facts,
    /// `facts` with `derived` over them, what behaviors read; `None` while
    /// nothing is derived.
    view: Option<Facts>,
    /// The rows' barrier ([`BrainConfig::point_barrier`]).
    barrier: BarrierParams,
}

impl AgentBrain {
    pub fn new(id: AgentId, plan: Arc<Plan>, config: BrainConfig) -> Self {
        let sequencer = Sequencer::new(config.consensus, plan.len());
        let mut filter = SafetyFilter::new(config.barrier.u_max);
        let barrier = config.point_barrier();
        filter.slack_penalty = config.slack_penalty;
        AgentBrain {
            id,
            written: plan.clone(),
            plan,
            dropped: BTreeSet::new(),
            config,
            sequencer,
            filter,
            behavior_started: 0.0,
            rows: Vec::new(),
            facts: Facts::new(),
            derived: Facts::new(),
            view: None,
            barrier,
        }
        .decided()
    }

    /// The brain with its plan's decisions taken for what it knows now.
    fn decided(mut self) -> Self {
        let _ = self.decide(&self.dropped.clone());
        self
    }

    /// The configuration it runs with.
    pub fn config(&self) -> &BrainConfig {
        &self.config
    }

    /// What this agent knows: its own detections and what gossip brought.
    pub fn facts(&self) -> &Facts {
        &self.facts
    }

    /// Merges facts (a detection, or a neighbour's table) by the
    /// deterministic rule of `mission_kit::facts`; true if anything changed.
    /// The plan's decisions are taken again when something did.
    pub fn learn(&mut self, facts: &Facts) -> bool {
        let changed = self.facts.merge(facts);
        if changed && !self.written.decisions().is_empty() {
            // A plan that could be built without these agents before can
            // be again: a decision changes branches, never who is in them.
            let _ = self.decide(&self.dropped.clone());
        }
        changed
    }

    /// What its plan decided (mission_kit::decision): derived facts, which
    /// behaviors read beside [`AgentBrain::facts`] and nobody gossips.
    pub fn derived(&self) -> &Facts {
        &self.derived
    }

    /// Takes the plan's decisions for the team without `dropped` and what
    /// the brain knows, and rebuilds the plan run when they changed or the
    /// dropped agents did ([`Plan::derive`], [`Plan::run_with`]). On an
    /// error nothing changes.
    fn decide(&mut self, dropped: &BTreeSet<AgentId>) -> Result<(), PlanError> {
        if self.written.decisions().is_empty() && *dropped == self.dropped {
            return Ok(());
        }
        let derived = self.written.derive(self.id, &self.facts, dropped);
        if derived != self.derived || *dropped != self.dropped {
            self.plan = Arc::new(self.written.run_with(&derived, dropped)?);
            self.derived = derived;
            self.dropped = dropped.clone();
        }
        self.view = (!self.derived.is_empty()).then(|| {
            let mut view = self.facts.clone();
            for (name, fact) in self.derived.iter() {
                view.set(name, fact.clone());
            }
            view
        });
        Ok(())
    }

    pub fn id(&self) -> AgentId {
        self.id
    }

    pub fn phase(&self) -> Phase {
        self.sequencer.phase()
    }

    pub fn shared(&self) -> ConsensusValue {
        self.sequencer.shared()
    }

    pub fn counters(&self) -> FilterCounters {
        self.filter.counters
    }

    /// The plan being run (without the dropped agents, if any).
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Agent `lost` is gone. Under `on_agent_lost = "drop"` the brain runs
    /// the plan without it from now on ([`Plan::without`], built from the
    /// plan as written and every agent dropped so far) and never counts
    /// it as a neighbour again; returns whether it was dropped. Under the
    /// other choices nothing changes (`Ok(false)`). If the plan cannot go
    /// on without it, the plan is left as it was and the error says which
    /// behavior and why (the world ends such a run).
    pub fn drop_agent(&mut self, lost: AgentId) -> Result<bool, PlanError> {
        if self.config.on_agent_lost != OnAgentLost::Drop || lost == self.id {
            return Ok(false);
        }
        if self.dropped.contains(&lost) {
            return Ok(true);
        }
        let mut dropped = self.dropped.clone();
        dropped.insert(lost);
        self.decide(&dropped)?;
        Ok(true)
    }

    /// Whether agent `id` was dropped from the plan.
    pub fn has_dropped(&self, id: AgentId) -> bool {
        self.dropped.contains(&id)
    }

    /// Joins a running team in `phase` (a restarted agent taking up where
    /// its neighbours are, docs/deploy.md): the sequencer starts there with
    /// a value of 0 and the behavior's clock at `time`. Only forward: a
    /// brain already past `phase` stays where it is.
    pub fn join_at(&mut self, phase: Phase, time: f64) {
        if phase > self.sequencer.phase() {
            self.sequencer = Sequencer::starting_at(self.config.consensus, self.plan.len(), phase);
            self.behavior_started = time;
        }
    }

    /// The graph whose edges get connectivity rows in `phase`
    /// ([`Plan::constrained_graph`]).
    pub fn constrained_graph(&self, phase: Phase) -> &Graph {
        self.plan.constrained_graph(phase)
    }

    /// The extra constraints (Section V-B) in force in `phase`
    /// ([`Plan::keeps_in`]).
    pub fn keeps(&self, phase: Phase) -> Vec<&Keep> {
        self.plan.keeps_in(phase)
    }

    /// sᵢ for the phase: the behavior's test while executing; while
    /// assembling 𝒢ₖ, every required neighbour of 𝒢ₖ heard and within Δ,
    /// and every keep of bₖ that binds this agent holding (Section V-B:
    /// bₖ starts only once its initial constraints hold).
    fn local_done(&self, phase: Phase, ctx: &BehaviorContext<'_>) -> bool {
        let k = phase.k as usize;
        match phase.mode {
            Mode::Execute => self.plan.behavior(k).is_some_and(|b| b.is_complete(ctx)),
            Mode::Assemble => {
                let reach = self.barrier.delta;
                let edges = (self.plan.required_graph(k).neighbors(self.id)).all(|j| {
                    ctx.neighbor(j)
                        .is_some_and(|n| (n.position - ctx.position).norm() <= reach)
                });
                let offset = self.config.point_offset();
                let keeps = (self.plan.behavior(k).map_or(&[][..], |b| b.keeps()))
                    .iter()
                    .all(|keep| keep.excess(self.id, ctx.position) + offset <= 0.0);
                edges && keeps
            }
        }
    }

    /// One tick.
    pub fn step(&mut self, percept: &Percept<'_>) -> StepOutput {
        let me = self.id;
        // The controlled point: the centre, or ahead of a unicycle's axle
        // (neighbours' positions arrive as their points too).
        let x = self.config.control_point(&percept.pose);
        let states: Vec<NeighborState> = percept
            .neighbors
            .iter()
            .filter(|n| n.id != me && n.position.x.is_finite() && n.position.y.is_finite())
            .map(|n| NeighborState {
                id: n.id,
                position: n.position,
            })
            .collect();
        let context = |elapsed: f64| BehaviorContext {
            me,
            position: x,
            heading: percept.pose.heading,
            elapsed,
            neighbors: &states,
            facts: self.view.as_ref().unwrap_or(&self.facts),
        };

        // 1. Consensus (Algorithm 1) on this tick's local flag.
        let before = self.sequencer.phase();
        let done = self.local_done(before, &context(percept.time - self.behavior_started));
        // The same neighbours as the behavior sees: not self, finite position.
        let values: Vec<ConsensusValue> = percept
            .neighbors
            .iter()
            .filter(|n| n.id != me && n.position.x.is_finite() && n.position.y.is_finite())
            .map(|n| n.consensus)
            .collect();
        let switched = self.sequencer.step(done, &values);
        let phase = self.sequencer.phase();
        if switched.is_some() && phase.mode == Mode::Execute {
            self.behavior_started = percept.time;
        }

        // 2. Nominal control of the running behavior, turned round the
        // robots of lost agents (crate::detour: a stopped robot never
        // moves out of the way).
        let ctx = context(percept.time - self.behavior_started);
        let silent: Vec<NeighborState> = (percept.silent.iter())
            .filter(|n| n.id != me && n.position.x.is_finite() && n.position.y.is_finite())
            .filter(|n| states.iter().all(|s| s.id != n.id))
            .copied()
            .collect();
        let running = self.plan.running_behavior(phase);
        let glue = phase.mode == Mode::Assemble
            && phase.k > 0
            && self.config.transition == Transition::RendezvousGlue;
        // The rows are written beside the plan's graphs (borrowed, not
        // cloned: every agent's plan is one allocation, and a thousand
        // agents cloning its Arc on two cores fight over its counter).
        let plan = &self.plan;
        let mut rows = std::mem::take(&mut self.rows);
        let held = glue.then(|| plan.required_graph(phase.k as usize - 1));
        let nominal = match &held {
            Some(g) => (g.neighbors(me).filter_map(|j| ctx.neighbor(j)))
                .map(|n| GLUE_GAIN * (n.position - x))
                .sum(),
            None => (running.map(|b| b.nominal_control(&ctx))).unwrap_or_else(Vec2::zeros),
        };
        let cell = running.and_then(|b| b.cell(&ctx));
        // A hand-over is asked for only while its behavior runs (its graph
        // assembled), never while the next graph is being assembled.
        let hand_over = (phase.mode == Mode::Execute && !glue)
            .then(|| running.and_then(|b| b.hand_over(&ctx)))
            .flatten();

        // 3. Rows.
        let p = &self.barrier;
        rows.clear();
        let graph = held.unwrap_or_else(|| plan.constrained_graph(phase));
        let aim = p.delta - self.config.assembly_margin;
        let mut unheard_required = Vec::new();
        for j in graph.neighbors(me) {
            let heard = ctx.neighbor(j).map(|n| n.position);
            let relayed = || {
                percept
                    .estimates
                    .iter()
                    .find(|e| e.id == j && e.position.x.is_finite() && e.position.y.is_finite())
                    .map(|e| e.position)
            };
            match heard.or_else(relayed) {
                Some(xj) => {
                    rows.push(connectivity_row(x, xj, j, aim, &p.connectivity));
                    let walls = &self.config.walls;
                    rows.extend(sight_rows(x, xj, j, walls, SIGHT_HORIZON, &p.connectivity));
                }
                None => unheard_required.push(j),
            }
        }
        for n in states.iter().chain(&silent) {
            rows.push(collision_row(
                x,
                n.position,
                n.id,
                p.safety_distance,
                &p.collision,
            ));
        }
        for (index, wall) in self.config.walls.iter().enumerate() {
            if wall.distance(x) <= p.obstacle_horizon {
                rows.push(wall_row(x, wall, index, p.wall_clearance, &p.obstacle));
            }
        }
        // Aimed `margin` inside, as the edges are, so a keep counts as
        // holding (the assembly's gate, `local_done`) without chattering;
        // and a unicycle's point another d inside, so its centre keeps it.
        let margin = self.config.assembly_margin + self.config.point_offset();
        for (index, keep) in plan.keeps_in(phase).into_iter().enumerate() {
            match keep {
                Keep::Near {
                    agent,
                    point,
                    range,
                } if *agent == me => {
                    let aim = range - margin;
                    rows.push(near_row(x, *point, index, aim, &p.connectivity));
                }
                Keep::Away {
                    agents,
                    area,
                    distance,
                } if agents.contains(&me) => {
                    let (aim, horizon) = (distance + margin, p.obstacle_horizon);
                    let away = away_rows(x, area, index, aim, horizon, &p.connectivity);
                    rows.extend(away);
                }
                _ => {}
            }
        }
        for (index, e) in self.config.ellipses.iter().enumerate() {
            rows.push(ellipse_row(x, e, index, &p.obstacle));
        }
        if let Some(u_max) = p.u_max {
            rows.extend(input_bound_rows(u_max, p.input_polygon_sides));
        }

        self.rows = rows;

        // 4. Filter; near a stopped robot, both ways round it, keeping the
        // one that moves the robot more (crate::detour).
        let d_a = self.barrier.safety_distance;
        let right = around_stopped(nominal, x, &silent, d_a, Side::Right);
        let (nominal, outcome) = if right == nominal {
            (nominal, self.filter.filter(nominal, &self.rows))
        } else {
            let left = around_stopped(nominal, x, &silent, d_a, Side::Left);
            let mut other = self.filter.clone();
            let by_left = other.filter(left, &self.rows);
            let by_right = self.filter.filter(right, &self.rows);
            if by_left.u.norm() > by_right.u.norm() + 1e-9 {
                self.filter = other;
                (left, by_left)
            } else {
                (right, by_right)
            }
        };
        StepOutput {
            command: outcome.u,
            shared: self.sequencer.shared(),
            phase,
            switched,
            finished: self.sequencer.is_finished(),
            telemetry: StepTelemetry {
                rows: self.rows.len(),
                active: outcome.active.iter().map(|&k| self.rows[k].kind).collect(),
                solve_ns: outcome.solve_ns,
                status: outcome.status,
                unheard_required,
                nominal,
                cell,
            },
            hand_over,
        }
    }
}
