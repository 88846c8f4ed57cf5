//! The host's task: one loop over network inputs and deadlines.
//!
//! Zenoh callbacks check who sent each payload (`net::Gate`: refused ones
//! are counted there) and forward the rest into a bounded channel
//! ([`Input`]), liveliness changes into their own ([`Token`]); this loop
//! decodes (dropping and counting bad payloads), keeps who is
//! alive and the latest `seq` heard from each agent, and steps each hosted
//! agent of the pending tick t as soon as every agent linked to it in t's
//! graph and alive has been heard at seq t − 1, or at the wait deadline.
//! Timers are deadlines on the loop's `select!`, never sleeps.

use super::HostConfig;
use super::mail::Mailbox;
use super::report::{AgentReport, HostReport};
use crate::hosted::{HostedAgent, Outbox};
use mission_kit::{AgentId, Graph};
use net::{Delivery, Gate};
use std::collections::{BTreeMap, BTreeSet};
use tokio::sync::{mpsc, oneshot, watch};
use tokio::time::Instant;
use wire::{AgentState, Event, EventKind, Role, Topic, WorldTick};

/// What the subscriptions forward to the loop, once the gate has checked
/// who sent it (`net::trust`).
#[derive(Debug)]
pub(crate) enum Input {
    Tick(Vec<u8>),
    State { key: String, bytes: Vec<u8> },
}

/// A liveliness change the gate let through (bound or unbound).
#[derive(Debug)]
pub(crate) struct Token {
    pub role: Role,
    pub id: u32,
    pub alive: bool,
}

/// A hosted agent's keys, parsed once (and declared to Zenoh with
/// [`HostConfig::declare_keys`]).
pub(crate) struct AgentKeys {
    pub state: zenoh::key_expr::KeyExpr<'static>,
    pub telemetry: zenoh::key_expr::KeyExpr<'static>,
    pub command: zenoh::key_expr::KeyExpr<'static>,
}

struct Pending {
    tick: WorldTick,
    links: Graph,
    deadline: Instant,
    waiting: BTreeSet<AgentId>,
}

pub(crate) struct Engine {
    config: HostConfig,
    session: zenoh::Session,
    /// Who speaks for which key; tags what this host puts.
    gate: Gate,
    agents: BTreeMap<AgentId, HostedAgent>,
    /// Each hosted agent's keys, and the swarm's events key.
    keys: BTreeMap<AgentId, AgentKeys>,
    events: zenoh::key_expr::KeyExpr<'static>,
    /// The states heard, kept once for every hosted agent.
    mail: Mailbox,
    latest_seq: BTreeMap<AgentId, u64>,
    alive: BTreeSet<AgentId>,
    pending: Option<Pending>,
    last_tick_at: Option<Instant>,
    /// The link graph and sim time of the newest tick: who counts as a
    /// hosted agent's neighbour when a liveliness token goes away.
    last_links: Graph,
    last_time: f64,
    report: HostReport,
    publish: watch::Sender<HostReport>,
}

impl Engine {
    pub(crate) fn new(
        config: HostConfig,
        session: zenoh::Session,
        gate: Gate,
        agents: BTreeMap<AgentId, HostedAgent>,
        (keys, events): (
            BTreeMap<AgentId, AgentKeys>,
            zenoh::key_expr::KeyExpr<'static>,
        ),
        publish: watch::Sender<HostReport>,
    ) -> Self {
        let alive: BTreeSet<AgentId> = agents.keys().copied().collect();
        let mut engine = Engine {
            mail: Mailbox::new(config.radio.is_perfect()),
            keys,
            events,
            config,
            session,
            gate,
            agents,
            latest_seq: BTreeMap::new(),
            alive,
            pending: None,
            last_tick_at: None,
            last_links: Graph::default(),
            last_time: 0.0,
            report: HostReport::default(),
            publish,
        };
        engine.refresh();
        engine
    }

    /// Runs until `shutdown` fires or every input sender is gone.
    pub(crate) async fn run(
        mut self,
        mut inputs: mpsc::Receiver<Input>,
        mut tokens: mpsc::UnboundedReceiver<Token>,
        mut shutdown: oneshot::Receiver<()>,
    ) -> HostReport {
        loop {
            let wake = self.next_wake();
            tokio::select! {
                biased;
                _ = &mut shutdown => break,
                token = tokens.recv() => match token {
                    Some(token) => self.on_token(token).await,
                    None => break,
                },
                input = inputs.recv() => match input {
                    Some(input) => self.handle(input).await,
                    None => break,
                },
                _ = sleep_until_opt(wake) => self.on_timer().await,
            }
        }
        self.refresh();
        self.report
    }

    fn next_wake(&self) -> Option<Instant> {
        match (&self.pending, self.last_tick_at) {
            (Some(p), _) => Some(p.deadline),
            (None, Some(at)) if !self.report.world_stopped => Some(at + self.config.world_silence),
            _ => None,
        }
    }

    /// A tick may make any waiting agent ready, a state only its sender's
    /// neighbours; the report is refreshed when an agent stepped or a tick
    /// came (its counters catch up then, and at the end).
    async fn handle(&mut self, input: Input) {
        let stepped = match input {
            Input::Tick(bytes) => {
                if let Some(tick) = self.report.decode.decode::<WorldTick>(&bytes) {
                    self.on_tick(tick).await;
                }
                self.progress(None).await;
                true
            }
            Input::State { key, bytes } => {
                let state = self.report.decode.decode::<AgentState>(&bytes);
                let from = match state {
                    Some(state) => match self.config.keys.parse(&key) {
                        Some(Topic::AgentState(id)) if id == state.id => {
                            self.on_state(state);
                            Some(id)
                        }
                        _ => {
                            self.report.misaddressed += 1;
                            None
                        }
                    },
                    None => None,
                };
                match from {
                    Some(from) => self.progress(Some(from)).await,
                    None => false,
                }
            }
        };
        if stepped {
            self.refresh();
        }
    }

    async fn on_token(&mut self, Token { role, id, alive }: Token) {
        match role {
            Role::Agent => {
                let id = AgentId(id);
                if alive || self.agents.contains_key(&id) {
                    self.alive.insert(id);
                    for a in self.agents.values_mut() {
                        a.mark_alive(id);
                    }
                } else if self.alive.remove(&id) {
                    let over = self.report.world_stopped;
                    for (me, a) in self.agents.iter_mut() {
                        match a.mark_lost(id) {
                            // Once the world has stopped, parts leaving is
                            // the run's end, not a loss to act on.
                            _ if over => {}
                            Ok(true) => tracing::warn!(
                                target: "baton::agent",
                                agent = me.0,
                                "agent {}: runs the plan without agent {} (on_agent_lost = \"drop\")",
                                me.0,
                                id.0
                            ),
                            Ok(false) => {}
                            Err(e) => tracing::warn!(
                                target: "baton::agent",
                                agent = me.0,
                                "agent {}: cannot drop agent {}: {e}; the world ends the run",
                                me.0,
                                id.0
                            ),
                        }
                    }
                    self.on_agent_lost(id).await;
                }
            }
            Role::World if alive => self.report.world_seen = true,
            Role::World => self.report.world_stopped = true,
            Role::Viz => {}
        }
        self.progress(None).await;
        self.refresh();
    }

    /// Agent `lost`'s liveliness token went away: every hosted agent that
    /// had it as a neighbour in the newest link graph says so, in the
    /// report and as an `AgentLost` event under its own id. The lockstep
    /// wait stops waiting for `lost` at once (it is no longer alive).
    ///
    /// Once the world has stopped, or for an agent past the end of its
    /// plan, a neighbour leaving is the normal end of a run and is not
    /// reported.
    async fn on_agent_lost(&mut self, lost: AgentId) {
        if self.report.world_stopped {
            return;
        }
        let noticed_by: Vec<AgentId> = self
            .agents
            .iter()
            .filter(|(_, a)| !a.is_finished())
            .map(|(&me, _)| me)
            .filter(|&me| self.last_links.neighbors(me).any(|j| j == lost))
            .collect();
        for by in noticed_by {
            self.report.lost_neighbors.push((by, lost));
            let event = Event {
                time: self.last_time,
                agent: by,
                kind: EventKind::AgentLost { id: lost },
                ..Event::default()
            };
            let r = (self.gate)
                .publish(&self.session, &self.events, &event, Delivery::Event)
                .await;
            self.report.publish_errors += u64::from(r.is_err());
        }
    }

    fn on_state(&mut self, state: AgentState) {
        let seq = self.latest_seq.entry(state.id).or_insert(state.seq);
        *seq = (*seq).max(state.seq);
        self.mail.put(state);
    }

    async fn on_tick(&mut self, tick: WorldTick) {
        let newest = self
            .pending
            .as_ref()
            .map(|p| p.tick.tick)
            .or(self.report.last_tick);
        if newest.is_some_and(|n| tick.tick <= n) {
            self.report.stale_ticks += 1;
            return;
        }
        if self.pending.is_some() {
            self.report.superseded_ticks += 1;
            self.flush(false).await;
        }
        let now = Instant::now();
        self.last_tick_at = Some(now);
        let links = tick.link_graph();
        self.last_links = links.clone();
        self.last_time = tick.time;
        self.report.world_stopped = false;
        let waiting = self
            .agents
            .keys()
            .copied()
            .filter(|&id| tick.pose_of(id).is_some())
            .collect();
        self.pending = Some(Pending {
            links,
            tick,
            deadline: now + self.config.wait_deadline,
            waiting,
        });
    }

    async fn on_timer(&mut self) {
        if self
            .pending
            .as_ref()
            .is_some_and(|p| Instant::now() >= p.deadline)
        {
            self.flush(true).await;
        } else if self.pending.is_none()
            && self
                .last_tick_at
                .is_some_and(|at| at.elapsed() >= self.config.world_silence)
        {
            self.report.world_stopped = true;
        }
        self.refresh();
    }

    /// Whether agent `id` has heard, at seq t − 1, every agent linked to
    /// it in tick t and alive.
    fn ready(&self, id: AgentId, t: u64, links: &Graph) -> bool {
        t == 0
            || links.neighbors(id).all(|j| {
                !self.alive.contains(&j) || self.latest_seq.get(&j).is_some_and(|&s| s + 1 >= t)
            })
    }

    /// Steps every waiting agent that is ready: of all (`heard: None`), or
    /// of the neighbours of the agent just heard (no one else's wait
    /// changed). Whether any stepped.
    async fn progress(&mut self, heard: Option<AgentId>) -> bool {
        let Some(p) = &self.pending else {
            return false;
        };
        let t = p.tick.tick;
        let ready: Vec<AgentId> = match heard {
            None => (p.waiting.iter().copied())
                .filter(|&id| self.ready(id, t, &p.links))
                .collect(),
            Some(from) => (p.links.neighbors(from))
                .filter(|id| p.waiting.contains(id))
                .filter(|&id| self.ready(id, t, &p.links))
                .collect(),
        };
        let stepped = !ready.is_empty();
        for id in ready {
            self.step_one(id, false).await;
        }
        self.close_if_done();
        stepped
    }

    /// Steps every agent still waiting (`at_deadline`: counted as waits
    /// that hit the deadline).
    async fn flush(&mut self, at_deadline: bool) {
        let waiting: Vec<AgentId> = self
            .pending
            .as_ref()
            .map(|p| p.waiting.iter().copied().collect())
            .unwrap_or_default();
        for id in waiting {
            self.step_one(id, at_deadline).await;
        }
        self.close_if_done();
    }

    async fn step_one(&mut self, id: AgentId, at_deadline: bool) {
        let Some(p) = self.pending.as_mut() else {
            return;
        };
        p.waiting.remove(&id);
        let Some(agent) = self.agents.get_mut(&id) else {
            return;
        };
        let out_of_range = (self.mail).offer(id, p.tick.tick, &p.links, |s| agent.hear(s.clone()));
        agent.heard_out_of_range(out_of_range);
        let outbox = agent.step(&p.tick, &p.links);
        let realtime = p.tick.realtime;
        if let Some(phase) = agent.take_joined() {
            tracing::warn!(
                target: "baton::agent",
                agent = id.0,
                tick = p.tick.tick,
                "agent {}: joins its running team in {} (its neighbours' phase), at tick {}",
                id.0,
                agent.brain().plan().phase_label(phase).1,
                p.tick.tick
            );
        }
        if at_deadline {
            self.report.deadline_waits += 1;
            self.report
                .agents
                .entry(id)
                .and_modify(|a| a.deadline_waits += 1);
        }
        if let Some(outbox) = outbox {
            self.publish_outbox(id, &outbox, Delivery::periodic(realtime))
                .await;
        }
    }

    fn close_if_done(&mut self) {
        if self.pending.as_ref().is_some_and(|p| p.waiting.is_empty()) {
            let p = self.pending.take().expect("checked");
            self.mail.prune();
            self.report.ticks += 1;
            self.report.last_tick = Some(p.tick.tick);
        }
    }

    /// Puts one agent's step: its state, telemetry and command as
    /// `periodic` (each used in lockstep, the latest in real time), an
    /// event as [`Delivery::Event`].
    async fn publish_outbox(&mut self, id: AgentId, out: &Outbox, periodic: Delivery) {
        let Some(p) = self.keys.get(&id) else {
            return;
        };
        let (g, s) = (&self.gate, &self.session);
        let mut results = vec![
            g.publish(s, &p.state, &out.state, periodic).await,
            g.publish(s, &p.telemetry, &out.telemetry, periodic).await,
        ];
        if let Some(event) = &out.event {
            results.push(g.publish(s, &self.events, event, Delivery::Event).await);
        }
        results.push(g.publish(s, &p.command, &out.command, periodic).await);
        self.report.publish_errors += results.iter().filter(|r| r.is_err()).count() as u64;
    }

    /// Copies the agents' counters into the report and publishes it.
    fn refresh(&mut self) {
        // Refused in the callbacks: counted as received and dropped too.
        let trust = self.gate.counters();
        let new = trust.messages_refused() - self.report.trust.messages_refused();
        self.report.decode.received += new;
        self.report.decode.refused_source += new;
        self.report.trust = trust;
        for (&id, agent) in &self.agents {
            let entry = self.report.agents.entry(id).or_insert(AgentReport {
                phase: agent.brain().phase(),
                finished: false,
                steps: 0,
                last_tick: None,
                deadline_waits: 0,
                radio: Default::default(),
                filter: Default::default(),
            });
            entry.phase = agent.brain().phase();
            entry.finished = agent.is_finished();
            entry.last_tick = agent.last_tick();
            entry.steps = agent.brain().counters().steps;
            entry.radio = agent.radio_counters();
            entry.filter = agent.brain().counters();
        }
        self.report.alive = self.alive.clone();
        let report = &self.report;
        self.publish.send_if_modified(|r| {
            if r == report {
                false
            } else {
                r.clone_from(report);
                true
            }
        });
    }
}

async fn sleep_until_opt(at: Option<Instant>) {
    match at {
        Some(at) => tokio::time::sleep_until(at).await,
        None => std::future::pending().await,
    }
}
