//! The world node's run: declarations, startup wait, and the two loops.
//!
//! One task does everything: it waits on the command and liveliness
//! queues, the stop signal and the next deadline (whichever comes first),
//! so the order of what happened is the order it was handled in. Only the
//! trust gate is shared with Zenoh's callbacks (they check senders and
//! bind keys before queueing).

use super::answers::{Answers, Notice};
use super::inbox::{Inbox, Liveness};
use super::publish::{Outbox, detection_event, new_sightings, world_event, world_tick};
use super::{ClockMode, LostAgent, NodeError, RunEnd, TickHook, WorldNode, WorldRunSummary};
use crate::clock::{Answer, LatestCommands, LockstepClock, RealtimeClock};
use crate::command::Command;
use crate::world::{TickReport, World};
use mission_kit::AgentId;
use net::{Gate, Trust, TrustCounters};
use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, watch};
use wire::{DecodeCounters, EventKind, Role};
use zenoh::pubsub::Subscriber;
use zenoh::sample::{Sample, SampleKind};

/// `decode` with the commands the gate refused counted as received and
/// dropped (refused by source).
fn refused_as_dropped(mut decode: DecodeCounters, trust: &TrustCounters) -> DecodeCounters {
    decode.received += trust.messages_refused();
    decode.refused_source += trust.messages_refused();
    decode
}

/// What woke the loop.
enum Input {
    Cmd(Sample),
    Alive(Sample),
    Timeout,
    Stop,
    Closed,
}

enum Mode {
    Lockstep(LockstepClock),
    Realtime(RealtimeClock, LatestCommands),
}

/// What liveliness changes act on.
enum ModeRef<'a> {
    Lockstep(&'a mut LockstepClock),
    Realtime(&'a mut LatestCommands),
}

impl Mode {
    fn targets(&mut self) -> ModeRef<'_> {
        match self {
            Mode::Lockstep(c) => ModeRef::Lockstep(c),
            Mode::Realtime(_, l) => ModeRef::Realtime(l),
        }
    }
}

struct Runner {
    world: World,
    robots: BTreeSet<AgentId>,
    inbox: Inbox,
    outbox: Outbox,
    /// Whose commands and tokens count (`net::trust`); tags ticks and events.
    gate: Gate,
    /// Commands the gate let through.
    cmds: mpsc::Receiver<Sample>,
    /// Agents' tokens the gate let through (bound or unbound).
    alive: mpsc::UnboundedReceiver<Sample>,
    _subscribers: (Subscriber<()>, Subscriber<()>),
    stop: watch::Receiver<bool>,
    hook: Option<TickHook>,
    dead: BTreeSet<AgentId>,
    lost: Vec<LostAgent>,
    /// The plan's reaction to a lost agent.
    on_agent_lost: mission_kit::OnAgentLost,
    /// The plan, to check a drop against.
    plan: Option<std::sync::Arc<mission_kit::Plan>>,
    /// Why the plan cannot go on without the agents lost (drop refused).
    drop_refused: Option<String>,
    never_seen: Vec<AgentId>,
    /// Who answered each step, and who has been silent.
    answers: Answers,
    /// The report last published.
    last: Option<TickReport>,
}

fn declare_err(what: &'static str, key: String) -> impl FnOnce(zenoh::Error) -> NodeError {
    move |e| NodeError::Declare {
        what,
        key,
        reason: e.to_string(),
    }
}

pub(super) async fn run(
    node: WorldNode,
    max_ticks: Option<u64>,
) -> Result<WorldRunSummary, NodeError> {
    let WorldNode {
        world,
        keys,
        session,
        options,
        hook,
        plan,
        stop,
    } = node;
    // Tokens bind keys and commands are checked in the callbacks, before
    // the queues (net::trust::Gate): a flood of forgeries never reaches
    // the loop, and a full command queue drops (counted) instead of
    // blocking Zenoh's receive thread.
    let gate = Gate::new(Trust::new(keys.clone()).map_err(|e| NodeError::Declare {
        what: "the world's session key",
        key: keys.alive(Role::World, 0),
        reason: e.to_string(),
    })?);
    let (alive_tx, alive) = mpsc::unbounded_channel();
    let g = gate.clone();
    let key = keys.alive_of_role(Role::Agent);
    let alive_sub = session
        .liveliness()
        .declare_subscriber(&key)
        .history(true)
        .callback(move |s: Sample| {
            if g.on_token(&s).is_some() {
                let _ = alive_tx.send(s);
            }
        })
        .await
        .map_err(declare_err("the agents' liveliness subscriber", key))?;
    let (cmd_tx, cmds) = mpsc::channel(net::trust::gate::INBOX_CAPACITY);
    let g = gate.clone();
    let key = keys.all_agent_cmds();
    let cmd_sub = session
        .declare_subscriber(&key)
        .callback(move |s: Sample| g.admit(&s, &cmd_tx, Sample::clone))
        .await
        .map_err(declare_err("the command subscriber", key))?;
    // Declared last: an agent that sees it knows the world hears it.
    let key = gate.claim(Role::World, 0);
    let _token = session
        .liveliness()
        .declare_token(&key)
        .await
        .map_err(declare_err("the world's liveliness token", key))?;

    let robots: BTreeSet<AgentId> = world.agents().collect();
    let mut runner = Runner {
        answers: Answers::new(robots.iter().copied(), Instant::now()),
        robots,
        world,
        inbox: Inbox::new(keys.clone()),
        outbox: Outbox::new(
            session,
            &keys,
            matches!(options.clock, ClockMode::Realtime { .. }),
        ),
        gate,
        cmds,
        alive,
        _subscribers: (alive_sub, cmd_sub),
        stop: stop.0.subscribe(),
        hook,
        dead: BTreeSet::new(),
        lost: Vec::new(),
        on_agent_lost: options.on_agent_lost,
        plan,
        drop_refused: None,
        never_seen: Vec::new(),
        last: None,
    };
    let mut mode = match options.clock {
        ClockMode::Lockstep { deadline } => {
            Mode::Lockstep(LockstepClock::new(runner.robots.iter().copied(), deadline))
        }
        ClockMode::Realtime {
            max_command_age,
            max_catch_up,
        } => {
            let dt = Duration::from_secs_f64(runner.world.config().dt);
            Mode::Realtime(
                RealtimeClock::new(dt, Instant::now()).with_max_catch_up(max_catch_up),
                LatestCommands::new(max_command_age),
            )
        }
    };
    let end = runner.startup(&mut mode, options.startup_timeout).await;
    runner.answers.restart(Instant::now());
    if let (Mode::Realtime(clock, _), ClockMode::Realtime { max_catch_up, .. }) =
        (&mut mode, options.clock)
    {
        // Wall time starts with tick 0, not with the startup wait.
        *clock = RealtimeClock::new(clock.dt(), Instant::now()).with_max_catch_up(max_catch_up);
    }
    let end = match end {
        Some(end) => end,
        None => match &mut mode {
            Mode::Lockstep(clock) => runner.lockstep(clock, max_ticks).await,
            Mode::Realtime(clock, latest) => runner.realtime(clock, latest, max_ticks).await,
        },
    };
    Ok(runner.summary(end, &mode))
}

impl Runner {
    /// The next input, or `Timeout` at `until` (never, if `None`).
    async fn next(&mut self, until: Option<Instant>) -> Input {
        if *self.stop.borrow() {
            return Input::Stop;
        }
        let sleep = async {
            match until {
                Some(t) => tokio::time::sleep_until(t.into()).await,
                None => std::future::pending().await,
            }
        };
        let stop = &mut self.stop;
        tokio::select! {
            biased;
            _ = stop.changed() => Input::Stop,
            s = self.alive.recv() => s.map_or(Input::Closed, Input::Alive),
            s = self.cmds.recv() => s.map_or(Input::Closed, Input::Cmd),
            () = sleep => Input::Timeout,
        }
    }

    fn done(&self, max_ticks: Option<u64>) -> Option<RunEnd> {
        if self.aborted() {
            Some(RunEnd::AgentLost)
        } else if self.everyone_left() {
            Some(RunEnd::EveryoneLeft)
        } else if *self.stop.borrow() {
            Some(RunEnd::Stopped)
        } else if max_ticks.is_some_and(|m| self.world.tick() >= m) {
            Some(RunEnd::MaxTicks)
        } else {
            None
        }
    }

    /// Whether an agent was lost and the plan says abort, or says drop and
    /// cannot go on without it: then no further step is taken (every robot
    /// stands still where it is).
    fn aborted(&self) -> bool {
        (self.on_agent_lost == mission_kit::OnAgentLost::Abort && !self.lost.is_empty())
            || self.drop_refused.is_some()
    }

    /// Every robot's agent is gone, and the last of them was lost during
    /// the run (its token went): nobody is left to drive a robot.
    fn everyone_left(&self) -> bool {
        !self.lost.is_empty() && self.robots.iter().all(|r| self.dead.contains(r))
    }

    /// Says what [`Answers`] noticed (a live agent silent for a while, or
    /// heard again), as a warning naming the agent.
    fn say(&self, notices: impl IntoIterator<Item = Notice>) {
        for n in notices {
            let (Notice::Silent(id, _) | Notice::Resumed(id, _)) = n;
            let text = n.text(self.world.tick(), self.outbox.realtime());
            tracing::warn!(target: "baton::world", agent = id.0, "{text}");
        }
    }

    /// The next wake: `at`, or a silence warning falling due first.
    fn wake(&self, at: Instant) -> Instant {
        self.answers.next_warning_at().map_or(at, |w| w.min(at))
    }

    /// Under `on_agent_lost = "drop"`: whether the plan goes on without
    /// every agent lost so far; notes why not.
    fn check_drop(&mut self) {
        if self.on_agent_lost != mission_kit::OnAgentLost::Drop {
            return;
        }
        let lost: BTreeSet<AgentId> = self.lost.iter().map(|l| l.id).collect();
        if let Some(Err(e)) = self.plan.as_ref().map(|p| p.without(&lost)) {
            tracing::warn!(target: "baton::world", "the plan cannot drop them: {e}");
            self.drop_refused = Some(e.to_string());
        }
    }

    /// Waits for every robot's token; marks the missing ones dead. Returns
    /// an end if the run is over before it began.
    async fn startup(&mut self, mode: &mut Mode, timeout: Duration) -> Option<RunEnd> {
        let until = Instant::now() + timeout;
        while !self.robots.iter().all(|&r| self.inbox.has_seen(r)) {
            match self.next(Some(until)).await {
                Input::Alive(s) => self.on_alive(&s, mode.targets()).await,
                Input::Cmd(s) => {
                    // Nothing is published yet: any command is early.
                    if self.receive(&s).is_some() {
                        self.inbox.commands.future += 1;
                    }
                }
                Input::Timeout => break,
                Input::Stop => return Some(RunEnd::Stopped),
                Input::Closed => return Some(RunEnd::SessionClosed),
            }
        }
        let missing: Vec<AgentId> = (self.robots.iter().copied())
            .filter(|&r| !self.inbox.has_seen(r))
            .collect();
        for id in missing {
            let text = format!(
                "agent {} never came alive within {:.1} s of the world starting: \
                 its robot stays still and the world does not wait for it",
                id.0,
                timeout.as_secs_f64()
            );
            tracing::warn!(target: "baton::world", agent = id.0, "{text}");
            let time = self.world.time();
            self.outbox
                .event(&world_event(time, EventKind::Note { text }), &self.gate)
                .await;
            self.mark_dead(id, mode.targets()).await;
            self.never_seen.push(id);
        }
        None
    }

    async fn lockstep(&mut self, clock: &mut LockstepClock, max_ticks: Option<u64>) -> RunEnd {
        let mut commands: BTreeMap<AgentId, Command> = BTreeMap::new();
        let report = self.world.snapshot();
        self.publish(&report).await;
        let mut published_at = Instant::now();
        clock.published(report.tick, published_at);
        loop {
            if let Some(end) = self.done(max_ticks) {
                return end;
            }
            let reason = loop {
                if let Some(reason) = clock.should_step(Instant::now()) {
                    break reason;
                }
                let wake = self.wake(published_at + clock.deadline());
                let input = self.next(Some(wake)).await;
                let notices = self.answers.silences(Instant::now());
                self.say(notices);
                match input {
                    Input::Cmd(s) => {
                        if let Some(r) = self.receive(&s)
                            && self.inbox.commands.count(clock.answer(r.agent, r.tick))
                        {
                            commands.insert(r.agent, r.command);
                            if let Some(ask) = r.hand_over {
                                self.world.ask_hand_over(r.agent, ask);
                            }
                            let notice = self.answers.accepted(r.agent, Instant::now());
                            self.say(notice);
                        }
                    }
                    Input::Alive(s) => {
                        self.on_alive(&s, ModeRef::Lockstep(clock)).await;
                        if self.aborted() {
                            return RunEnd::AgentLost;
                        }
                    }
                    Input::Timeout => {}
                    Input::Stop => return RunEnd::Stopped,
                    Input::Closed => return RunEnd::SessionClosed,
                }
            };
            clock.stepped(reason);
            self.answers.stepped(&commands);
            let report = self.world.step(&std::mem::take(&mut commands));
            self.publish(&report).await;
            published_at = Instant::now();
            clock.published(report.tick, published_at);
        }
    }

    async fn realtime(
        &mut self,
        clock: &mut RealtimeClock,
        latest: &mut LatestCommands,
        max_ticks: Option<u64>,
    ) -> RunEnd {
        let report = self.world.snapshot();
        self.publish(&report).await;
        loop {
            if let Some(end) = self.done(max_ticks) {
                return end;
            }
            let input = self.next(Some(self.wake(clock.next_step_at()))).await;
            let notices = self.answers.silences(Instant::now());
            self.say(notices);
            match input {
                Input::Cmd(s) => {
                    let Some(r) = self.receive(&s) else { continue };
                    let answer = if !self.robots.contains(&r.agent) {
                        Answer::Unknown
                    } else if self.dead.contains(&r.agent) {
                        Answer::Dead
                    } else {
                        Answer::Accepted
                    };
                    if self.inbox.commands.count(answer) {
                        latest.update(r.agent, r.command, Instant::now());
                        // Taken by the next step, like the command.
                        if let Some(ask) = r.hand_over {
                            self.world.ask_hand_over(r.agent, ask);
                        }
                        let notice = self.answers.accepted(r.agent, Instant::now());
                        self.say(notice);
                    }
                }
                Input::Alive(s) => {
                    self.on_alive(&s, ModeRef::Realtime(latest)).await;
                }
                Input::Timeout => {
                    let now = Instant::now();
                    for _ in 0..clock.poll(now) {
                        if self.done(max_ticks).is_some() {
                            break;
                        }
                        let used = latest.current(now);
                        self.answers.stepped(&used);
                        let report = self.world.step(&used);
                        self.publish(&report).await;
                    }
                }
                Input::Stop => return RunEnd::Stopped,
                Input::Closed => return RunEnd::SessionClosed,
            }
        }
    }

    /// Decodes a command sample the gate let through (counted by the inbox).
    fn receive(&mut self, s: &Sample) -> Option<super::Received> {
        let encoding = s.encoding().to_string();
        let payload = s.payload().to_bytes();
        (self.inbox).command(s.key_expr().as_str(), &encoding, &payload)
    }

    async fn on_alive(&mut self, s: &Sample, mode: ModeRef<'_>) {
        let appeared = s.kind() == SampleKind::Put;
        match self.inbox.liveliness(s.key_expr().as_str(), appeared) {
            Some(Liveness::Appeared(id))
                if self.on_agent_lost == mission_kit::OnAgentLost::Drop
                    && self.lost.iter().any(|l| l.id == id) =>
            {
                tracing::warn!(
                    target: "baton::world",
                    agent = id.0,
                    "agent {} is back, but it was dropped from the plan \
                     (on_agent_lost = \"drop\"): its robot stays still",
                    id.0
                );
            }
            Some(Liveness::Appeared(id)) if self.dead.remove(&id) => {
                self.answers.back(id, Instant::now());
                tracing::warn!(
                    target: "baton::world",
                    agent = id.0,
                    "agent {} is alive again at tick {}: the world waits for it again",
                    id.0,
                    self.world.tick()
                );
                if let ModeRef::Lockstep(clock) = mode {
                    clock.mark_alive(id);
                }
            }
            Some(Liveness::Vanished(id))
                if self.robots.contains(&id) && !self.dead.contains(&id) =>
            {
                tracing::warn!(
                    target: "baton::world",
                    agent = id.0,
                    tick = self.world.tick(),
                    "agent {} lost (liveliness token gone) at tick {}",
                    id.0,
                    self.world.tick()
                );
                self.lost.push(LostAgent {
                    id,
                    tick: self.world.tick(),
                });
                self.world.mark_lost(id);
                self.check_drop();
                self.mark_dead(id, mode).await;
            }
            _ => {}
        }
    }

    /// Stops waiting for `id` and announces it on `events`.
    async fn mark_dead(&mut self, id: AgentId, mode: ModeRef<'_>) {
        self.dead.insert(id);
        self.answers.gone(id, Instant::now());
        match mode {
            ModeRef::Lockstep(clock) => clock.mark_dead(id),
            ModeRef::Realtime(latest) => latest.forget(id),
        }
        let event = world_event(self.world.time(), EventKind::AgentLost { id });
        self.outbox.event(&event, &self.gate).await;
    }

    async fn publish(&mut self, report: &TickReport) {
        let tick = world_tick(report, &self.world.counters().contacts);
        self.outbox.tick(tick, &self.gate).await;
        let fresh: Vec<_> = new_sightings(report, self.last.as_ref())
            .map(|d| detection_event(report.time, d))
            .collect();
        for event in &fresh {
            self.outbox.event(event, &self.gate).await;
        }
        if let Some(hook) = &mut self.hook {
            hook(report);
        }
        self.last = Some(report.clone());
    }

    fn summary(self, end: RunEnd, mode: &Mode) -> WorldRunSummary {
        let (complete, deadline, missed, skipped) = match mode {
            Mode::Lockstep(c) => {
                let n = c.counters();
                (n.complete_steps, n.deadline_steps, n.missed_answers, 0)
            }
            Mode::Realtime(c, _) => (0, 0, 0, c.steps_skipped()),
        };
        let trust = self.gate.counters();
        WorldRunSummary {
            ticks: self.world.tick(),
            end,
            complete_steps: complete,
            deadline_steps: deadline,
            missed_answers: missed,
            realtime_skipped: skipped,
            dead_agents: self.dead.iter().copied().collect(),
            lost: self.lost,
            never_seen: self.never_seen,
            drop_refused: self.drop_refused,
            decode: refused_as_dropped(self.inbox.decode, &trust),
            trust,
            commands: self.inbox.commands,
            answers: self.answers.finish(Instant::now()),
            publish_failures: self.outbox.failures,
            final_report: self.last.unwrap_or_else(|| self.world.snapshot()),
            counters: self.world.counters().clone(),
        }
    }
}
