//! [`HostedAgent`]: one agent of a host, transport-free.
//!
//! It holds the agent's [`AgentBrain`], its [`Radio`] and its
//! [`EstimateTable`], takes in the shared states the host hears, and turns
//! one [`WorldTick`] into the messages the agent publishes ([`Outbox`]).
//! The host does the waiting and the I/O; everything here is synchronous
//! and deterministic, so it is tested without a network.
//!
//! States are fed to the radio only once the tick after theirs is stepped:
//! a state with `seq ≥ t` (a neighbour that already stepped tick t) waits,
//! so the agent at tick t hears exactly the team's states of tick t − 1, as
//! in the lockstep simulation (and sees them moved to tick t, below). The
//! radio receives a state at the sender's sim time and delivers at the
//! tick's time against the tick's link graph, so range, delay and loss act
//! in sim time.
//!
//! Every delivered state is moved along the sender's velocity (the command
//! it executes over the tick after its state) up to this tick's time (at
//! most [`NEIGHBOR_HOLD`]), so the collision rows see where the neighbour
//! is now, not where it was: with the state of tick t − 1 as it came, the
//! sampled pair rows let securing-a-building robots dip 0.65 mm below Dₐ
//! on a perfect radio (min 0.16935 m, Dₐ = 0.17 m, seeds 0..10), and with
//! U[0, 100 ms] delays and 20 % loss further (deploy/engine/tests/it/
//! radio_faults.rs). Moved to tick t the minimum is 0.17000 m (seeds
//! 0..10): the discrete-time margin of the pair
//! rows is then the ZOH step's own, h(t + dt) ≥ (1 − γ·dt)·h(t) for the
//! linear α = γh (γ·dt = 0.2 here).
//!
//! A neighbour that is still linked but whose state was lost or is late
//! this tick is taken from its last delivered state, extrapolated along its
//! velocity, for up to [`NEIGHBOR_HOLD`] seconds: one lost packet must not
//! read as "neighbour gone" (that would reset the consensus of Algorithm 1
//! and, with the paper's 10 % losses, stall every switch). With a perfect
//! radio every linked neighbour's state of t − 1 arrives, so the hold never
//! acts and lockstep runs stay exactly as before.

use crate::brain::{AgentBrain, NeighborReport, Percept, PositionEstimate};
use crate::convert::{consensus_of, telemetry_of};
use crate::radio::{EstimateTable, Radio, RadioConfig, RadioCounters, Sighting};
use mission_kit::behavior::NeighborState;
use mission_kit::{AgentId, Graph};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use wire::{AgentState, Command, Control, Event, EventKind, Telemetry, WorldTick};

/// Relayed estimates are forgotten after this long by default (s, sim time).
pub const ESTIMATE_MAX_AGE: f64 = 5.0;
/// Estimates are extrapolated at most this long by default (s).
pub const ESTIMATE_MAX_EXTRAPOLATION: f64 = 1.0;

/// How long (s of sim time) a linked neighbour's last state stands in for
/// a lost or late one.
pub const NEIGHBOR_HOLD: f64 = 0.3;

/// What one agent publishes after one tick, in publishing order.
#[derive(Clone, Debug, PartialEq)]
pub struct Outbox {
    pub state: AgentState,
    pub telemetry: Telemetry,
    /// A phase switch, if this tick made one.
    pub event: Option<Event>,
    pub command: Command,
    pub finished: bool,
}

/// One agent of a host: brain, radio, estimate table and held states.
#[derive(Debug)]
pub struct HostedAgent {
    brain: AgentBrain,
    /// States heard are shared, not copied, between the agents of a host
    /// and along the way through the radio (`Arc`).
    radio: Radio<Arc<AgentState>>,
    table: EstimateTable,
    held: Vec<Arc<AgentState>>,
    /// The last state delivered from each neighbour.
    recent: BTreeMap<AgentId, Arc<AgentState>>,
    /// Agents whose liveliness was lost: their robots are obstacles.
    lost: BTreeSet<AgentId>,
    /// Lost agents whose token is back: obstacles still until a state of
    /// theirs is heard (a collision row needs one or the other).
    returning: BTreeSet<AgentId>,
    finished: bool,
    /// Whether this agent is still to take up its team's phase: decided on
    /// its first tick (`Some(true)` when that tick is not the run's first).
    joining: Option<bool>,
    /// The phase it joined its team in, until [`HostedAgent::take_joined`].
    joined: Option<mission_kit::Phase>,
    last_tick: Option<u64>,
    /// How long the brain's step of the last tick took (wall clock).
    brain_time: std::time::Duration,
}

impl HostedAgent {
    /// An agent around `brain`; estimates are kept `max_age` seconds and
    /// extrapolated at most `max_extrapolation` seconds.
    pub fn new(
        brain: AgentBrain,
        radio: RadioConfig,
        max_age: f64,
        max_extrapolation: f64,
    ) -> Result<Self, String> {
        let id = brain.id();
        Ok(HostedAgent {
            radio: Radio::new(id, radio)?,
            table: EstimateTable::new(id, max_age, max_extrapolation),
            brain,
            held: Vec::new(),
            recent: BTreeMap::new(),
            lost: BTreeSet::new(),
            returning: BTreeSet::new(),
            finished: false,
            joining: None,
            joined: None,
            last_tick: None,
            brain_time: std::time::Duration::ZERO,
        })
    }

    pub fn id(&self) -> AgentId {
        self.brain.id()
    }

    pub fn brain(&self) -> &AgentBrain {
        &self.brain
    }

    pub fn radio_counters(&self) -> RadioCounters {
        self.radio.counters
    }

    /// The phase this agent joined a running team in (a restarted agent,
    /// once, on the step it heard its first neighbour), for the log.
    pub fn take_joined(&mut self) -> Option<mission_kit::Phase> {
        self.joined.take()
    }

    /// Whether the last step reported the plan done.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The last tick stepped.
    pub fn last_tick(&self) -> Option<u64> {
        self.last_tick
    }

    /// How long the brain's part of the last step took on the wall clock
    /// (behavior, consensus, rows and QP; not the radio or the messages):
    /// for benchmarks, never part of a result.
    pub fn brain_time(&self) -> std::time::Duration {
        self.brain_time
    }

    /// Agent `id`'s liveliness was lost (its process or host is gone): from
    /// now on its robot, which the world holds still, is an obstacle taken
    /// from the tick's poses ([`Percept::silent`]). Under `on_agent_lost =
    /// "drop"` the brain also runs the plan without it
    /// ([`AgentBrain::drop_agent`]); the error says why it cannot.
    pub fn mark_lost(&mut self, id: AgentId) -> Result<bool, mission_kit::PlanError> {
        if id == self.id() {
            return Ok(false);
        }
        self.lost.insert(id);
        self.returning.remove(&id);
        self.brain.drop_agent(id)
    }

    /// Agent `id` is alive again: a neighbour once more from the first
    /// state of its heard (until then its robot stays an obstacle taken
    /// from the tick, so it is never without a collision row), unless it
    /// was dropped from the plan (then it stays an obstacle).
    pub fn mark_alive(&mut self, id: AgentId) {
        if self.lost.contains(&id) && !self.brain.has_dropped(id) {
            self.returning.insert(id);
        }
    }

    /// `n` states heard that this step's radio would drop for range,
    /// counted as sent and out of range without queuing them (a host hands
    /// a perfect radio only its neighbours' states: `node::mail`).
    pub fn heard_out_of_range(&mut self, n: u64) {
        self.radio.dropped_for_range(n);
    }

    /// A shared state heard on the network (one's own is ignored).
    pub fn hear(&mut self, state: impl Into<Arc<AgentState>>) {
        let state = state.into();
        if state.id != self.id() {
            self.held.push(state);
        }
    }

    /// Steps tick `tick` with `links` (its link graph); `None` if this
    /// agent is not in the tick.
    pub fn step(&mut self, tick: &WorldTick, links: &Graph) -> Option<Outbox> {
        let me = self.id();
        self.brain_time = std::time::Duration::ZERO;
        let pose = tick.pose_of(me)?;
        let (t, now) = (tick.tick, tick.time);
        for s in std::mem::take(&mut self.held) {
            match s.seq < t {
                true => self.radio.receive(s.time, s.id, s),
                false => self.held.push(s),
            }
        }
        // Facts: what this agent's sensors saw this tick, then what the
        // neighbours it hears know (mission_kit::facts merges
        // deterministically, so the order does not matter).
        let mut sensed = mission_kit::Facts::new();
        for (name, fact) in tick.facts_for(me) {
            sensed.learn(name, fact);
        }
        self.brain.learn(&sensed);
        let mut latest: BTreeMap<AgentId, Arc<AgentState>> = BTreeMap::new();
        for (from, state) in self.radio.deliver(now, links) {
            self.brain.learn(&state.facts);
            for r in &state.relayed {
                self.table.merge(&Sighting::from(*r));
            }
            if latest.get(&from).is_none_or(|s| s.seq <= state.seq) {
                latest.insert(from, state);
            }
        }
        self.table.expire(now);
        for (id, s) in &latest {
            self.recent.insert(*id, s.clone());
            if self.returning.remove(id) {
                self.lost.remove(id);
            }
        }
        // Every state is brought up to this tick along the sender's
        // velocity (its command, executed since): the agent sees every
        // neighbour as of tick t (module docs). For unicycles the position
        // is the neighbour's controlled point, which its command moves.
        let unicycle = self.brain.config().unicycle;
        let point = |s: &AgentState| unicycle.map_or(s.pose.position, |m| m.point(&s.pose));
        let mut neighbors: Vec<NeighborReport> = latest
            .values()
            .map(|s| {
                let late = (now - s.time).clamp(0.0, NEIGHBOR_HOLD);
                NeighborReport {
                    id: s.id,
                    position: point(s) + late * s.velocity,
                    consensus: consensus_of(s),
                }
            })
            .collect();
        for (id, s) in &self.recent {
            let age = now - s.time;
            if !latest.contains_key(id)
                && age <= NEIGHBOR_HOLD
                && links.neighbors(me).any(|j| j == *id)
            {
                neighbors.push(NeighborReport {
                    id: *id,
                    position: point(s) + age.max(0.0) * s.velocity,
                    consensus: consensus_of(s),
                });
            }
        }
        self.recent.retain(|_, s| now - s.time <= NEIGHBOR_HOLD);
        // A dropped agent's process that came back is not in the plan any
        // more: its robot is an obstacle (below), its states count for nothing.
        neighbors.retain(|n| !self.brain.has_dropped(n.id));
        // A brain that starts on a tick after the first joins a running
        // team (a restarted agent): it takes up the earliest phase its
        // neighbours are in, once it hears one.
        if self.joining.is_none() {
            self.joining = Some(t > 0);
        }
        if self.joining == Some(true)
            && let Some(phase) = neighbors.iter().map(|n| n.consensus.phase).min()
        {
            self.brain.join_at(phase, now);
            self.joining = Some(false);
            self.joined = Some(self.brain.phase());
        }
        let estimates: Vec<PositionEstimate> = self
            .table
            .estimates(now)
            .into_iter()
            .filter(|e| e.id != me && neighbors.iter().all(|n| n.id != e.id))
            .collect();
        // Lost agents' robots stand where the world holds them (its tick
        // has every body's pose): obstacles, once their states stop.
        let silent: Vec<NeighborState> = (self.lost.iter())
            .filter(|id| neighbors.iter().all(|n| n.id != **id))
            .filter_map(|&id| {
                tick.pose_of(id).map(|p| NeighborState {
                    id,
                    position: p.position,
                })
            })
            .collect();
        let began = std::time::Instant::now();
        let out = self.brain.step(&Percept {
            time: now,
            pose,
            neighbors: &neighbors,
            estimates: &estimates,
            silent: &silent,
        });
        self.brain_time = began.elapsed();
        self.finished = out.finished;
        self.last_tick = Some(t);

        let own = Sighting {
            id: me,
            position: unicycle.map_or(pose.position, |m| m.point(&pose)),
            velocity: out.command,
            measured_at: now,
            hops: 0,
        };
        let state = AgentState {
            id: me,
            seq: t,
            time: now,
            pose,
            velocity: out.command,
            phase: out.phase,
            consensus: out.shared.value,
            facts: self.brain.facts().clone(),
            relayed: self
                .table
                .to_share(own)
                .into_iter()
                .map(Into::into)
                .collect(),
            ..AgentState::default()
        };
        let telemetry = telemetry_of(me, t, &out.telemetry, &self.brain.counters());
        let event = out.switched.map(|sw| Event {
            time: now,
            agent: me,
            kind: EventKind::PhaseEntered {
                k: sw.to.k,
                mode: sw.to.mode,
                behavior: self
                    .brain
                    .plan()
                    .behavior(sw.to.k as usize)
                    .map_or_else(|| "done".to_owned(), |b| b.name().to_owned()),
            },
            ..Event::default()
        });
        let command = Command {
            id: me,
            tick: t,
            seq: t,
            // The brain's command moves the controlled point; a unicycle
            // gets it as (v, ω) through the near-identity map.
            control: match unicycle {
                None => Control::Velocity { u: out.command },
                Some(m) => {
                    let c = m.to_unicycle(&pose, out.command);
                    Control::Unicycle {
                        v: c.v,
                        omega: c.omega,
                    }
                }
            },
            hand_over: out.hand_over,
            ..Command::default()
        };
        Some(Outbox {
            state,
            telemetry,
            event,
            command,
            finished: out.finished,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::BrainConfig;
    use crate::consensus::ConsensusRule;
    use crate::constraints::BarrierParams;
    use behaviors::Hold;
    use mission_kit::{Plan, Pose};
    use std::sync::Arc;
    use wire::AgentPose;

    fn agent(id: u32) -> HostedAgent {
        let team = [AgentId(1), AgentId(2), AgentId(3)];
        let hold = Arc::new(Hold::new(Graph::from_pairs([(1, 2), (2, 3)]), 0.1));
        let plan = Arc::new(Plan::new(team, vec![hold]).unwrap());
        let config = BrainConfig::new(BarrierParams::default(), ConsensusRule::MinPlus { n: 3 });
        let brain = AgentBrain::new(AgentId(id), plan, config);
        HostedAgent::new(brain, RadioConfig::default(), 5.0, 1.0).unwrap()
    }

    fn tick(t: u64, xs: [f64; 3], links: &[(u32, u32)]) -> WorldTick {
        WorldTick {
            tick: t,
            time: t as f64 * 0.1,
            poses: (1..=3)
                .map(|i| AgentPose {
                    id: AgentId(i),
                    pose: Pose::new(xs[i as usize - 1], 0.0, 0.0),
                })
                .collect(),
            links: links
                .iter()
                .map(|&(a, b)| (AgentId(a), AgentId(b)))
                .collect(),
            ..WorldTick::default()
        }
    }

    #[test]
    fn out_of_range_states_are_dropped_and_relays_fill_in() {
        let links = [(1, 2), (2, 3)];
        let mut a: Vec<HostedAgent> = (1..=3).map(agent).collect();
        let mut last = Vec::new();
        for t in 0..3 {
            let tick = tick(t, [0.0, 0.4, 0.8], &links);
            last = a
                .iter_mut()
                .map(|h| h.step(&tick, &tick.link_graph()).unwrap())
                .collect();
            assert!(last.iter().all(|o| o.state.seq == t && o.command.tick == t));
            for o in &last {
                for h in a.iter_mut() {
                    h.hear(o.state.clone());
                }
            }
        }
        // Over ticks 1 and 2, 1 hears 2 directly, never 3 (out of range)…
        let c = a[0].radio_counters();
        assert_eq!((c.sent, c.delivered, c.out_of_range), (4, 2, 2));
        // …but 3 reaches it through 2: 3 → 2 at tick 1, 2 → 1 at tick 2.
        let relayed3 = last[0].state.relayed.iter().find(|r| r.id == AgentId(3));
        assert_eq!(relayed3.map(|r| (r.hops, r.time_measured)), Some((2, 0.0)));
    }

    #[test]
    fn states_of_the_current_tick_wait_for_the_next() {
        let mut a = agent(1);
        let mut b = agent(2);
        let t0 = tick(0, [0.0, 0.4, 0.8], &[(1, 2)]);
        let ob = b.step(&t0, &t0.link_graph()).unwrap();
        a.hear(ob.state);
        a.step(&t0, &t0.link_graph()).unwrap();
        assert_eq!(a.radio_counters().sent, 0, "seq 0 is not fed at tick 0");
        let t1 = tick(1, [0.0, 0.4, 0.8], &[(1, 2)]);
        a.step(&t1, &t1.link_graph()).unwrap();
        assert_eq!(a.radio_counters().delivered, 1);
        assert!(a.step(&WorldTick::default(), &Graph::default()).is_none());
    }

    #[test]
    fn a_lost_agents_robot_is_an_obstacle_from_the_ticks_poses() {
        // Agent 1 moving towards where agent 3's robot stands, 0.3 m away,
        // unlinked (its states stopped): no row for it until it is lost.
        let mut a = agent(1);
        let t0 = tick(0, [0.0, -0.4, 0.3], &[(1, 2)]);
        let rows = |o: &Outbox| o.telemetry.rows;
        let before = rows(&a.step(&t0, &t0.link_graph()).unwrap());
        assert_eq!(a.mark_lost(AgentId(3)), Ok(false), "no drop under continue");
        let t1 = tick(1, [0.0, -0.4, 0.3], &[(1, 2)]);
        let lost = rows(&a.step(&t1, &t1.link_graph()).unwrap());
        assert_eq!(lost, before + 1, "one collision row for the lost robot");
        // Its token back (a restarted process), nothing heard from it yet:
        // still an obstacle, never a tick without a row for it.
        a.mark_alive(AgentId(3));
        let t2 = tick(2, [0.0, -0.4, 0.3], &[(1, 2), (1, 3)]);
        assert_eq!(rows(&a.step(&t2, &t2.link_graph()).unwrap()), before + 1);
        // Its first state heard: a neighbour again, its row from its
        // state; once out of range it is nobody's obstacle any more.
        let mut c = agent(3);
        a.hear(c.step(&t2, &t2.link_graph()).unwrap().state);
        let t3 = tick(3, [0.0, -0.4, 0.3], &[(1, 2), (1, 3)]);
        assert_eq!(rows(&a.step(&t3, &t3.link_graph()).unwrap()), before + 1);
        let t9 = tick(9, [0.0, -0.4, 0.3], &[(1, 2)]);
        assert_eq!(rows(&a.step(&t9, &t9.link_graph()).unwrap()), before);
    }
}
