//! The books of a run with the world, kept in tick order whatever order
//! the messages arrive in.
//!
//! A [`Collector`] is fed the world's [`TickReport`]s (from the world
//! node's `on_tick` hook, or the world itself in the local transport) and
//! the agents' decoded [`AgentState`]s and [`Telemetry`] (heard on the
//! swarm's keys, or handed over in the local transport). It runs the same
//! [`Tracker`] as the kinematic transport, in the same order:
//!
//! 1. tick t's phases: every agent's `AgentState` of seq t carries the
//!    phase it switched to while stepping tick t, and the tick's positions
//!    are the world's `TickReport` t (the poses that state was computed
//!    from), so phase and position belong to the same tick;
//! 2. then the positions after the step, `TickReport` t + 1.
//!
//! Tick t is handled once reports t and t + 1 are in and every agent has
//! been heard at seq t (state and telemetry) or later (an agent that
//! skipped t keeps its phase), or is lost ([`Collector::lost`]). The run is over at the first tick after
//! which every agent is past its plan; what the world does after that
//! (it runs on until it is stopped) is not counted, so a lockstep run's
//! books do not depend on when the stop arrived.

use super::outcome;
use super::tracker::Tracker;
use crate::report::{AgentCounters, RunReport, Series, TeamEvent, TickClock, WorldContacts};
use crate::scenario::Scenario;
use mission_kit::{AgentId, Phase, Vec2};
use std::collections::{BTreeMap, BTreeSet};
use wire::{AgentState, Telemetry};
use world::{Contact, TickReport};

/// What one agent said about one tick.
#[derive(Clone, Copy, Debug, Default)]
struct Heard {
    phase: Option<Phase>,
    /// Its consensus value after the tick (σ or η, by the phase's mode).
    consensus: Option<f64>,
    /// The filter's running (relaxed, braked) counters.
    filter: Option<(u64, u64)>,
}

/// The books of a Zenoh run; see the module docs.
pub struct Collector {
    scenario: Scenario,
    ids: Vec<AgentId>,
    /// The same ids, for look-ups (a state per agent per tick).
    team: BTreeSet<AgentId>,
    tracker: Option<Tracker>,
    reports: BTreeMap<u64, TickReport>,
    heard: BTreeMap<u64, BTreeMap<AgentId, Heard>>,
    latest_seq: BTreeMap<AgentId, u64>,
    /// Agents gone (liveliness lost): not waited for any more.
    lost: BTreeSet<AgentId>,
    /// Whether a lost agent leaves the plan (`on_agent_lost = "drop"`).
    drops: bool,
    /// The next tick whose phases are to be observed.
    next: u64,
    end: Option<u64>,
    contacts: WorldContacts,
    touching: BTreeSet<Contact>,
    filter: BTreeMap<AgentId, (u64, u64)>,
    /// First sighting of each kind of detection (s), for the mission outcome.
    first_sighting: BTreeMap<String, f64>,
    /// And the robot that made it (the lowest id among a tick's sightings).
    first_sighted_by: BTreeMap<String, u32>,
    /// Tick by tick, if asked for ([`Collector::keep_series`]).
    series: Option<Series>,
    /// When each tick report arrived (the report's `tick_wall`).
    clock: TickClock,
}

impl Collector {
    pub fn new(scenario: &Scenario) -> Self {
        Collector {
            ids: scenario.start.iter().map(|(id, _)| *id).collect(),
            team: scenario.start.iter().map(|(id, _)| *id).collect(),
            scenario: scenario.clone(),
            tracker: None,
            reports: BTreeMap::new(),
            heard: BTreeMap::new(),
            latest_seq: BTreeMap::new(),
            lost: BTreeSet::new(),
            drops: scenario.config.on_agent_lost == mission_kit::OnAgentLost::Drop,
            next: 0,
            end: None,
            contacts: WorldContacts::default(),
            touching: BTreeSet::new(),
            filter: BTreeMap::new(),
            first_sighting: BTreeMap::new(),
            first_sighted_by: BTreeMap::new(),
            series: None,
            clock: TickClock::default(),
        }
    }

    /// Keeps the run's [`Series`] (the report's `series`).
    pub fn keep_series(mut self, keep: bool) -> Self {
        self.series = keep.then(|| Series::new(self.ids.iter().map(|id| id.0).collect()));
        self
    }

    /// The ticks counted once every agent finished, if they have.
    pub fn end(&self) -> Option<u64> {
        self.end
    }

    /// Ticks fully counted so far.
    pub fn ticks(&self) -> u64 {
        self.next
    }

    /// Every agent's phase as last counted.
    pub fn phases(&self) -> Vec<(AgentId, Phase)> {
        self.tracker.as_ref().map_or_else(
            || self.ids.iter().map(|&id| (id, Phase::START)).collect(),
            Tracker::phases,
        )
    }

    /// Counts tick `report` now (`tick_wall` measured as it is counted).
    pub fn tick(&mut self, report: TickReport) {
        self.tick_at(report, std::time::Instant::now());
    }

    /// Counts tick `report`, which the world published at `at`.
    pub fn tick_at(&mut self, report: TickReport, at: std::time::Instant) {
        self.clock.tick_at(at);
        if self.end.is_none() {
            outcome::note_sightings(&mut self.first_sighting, &report);
            for d in &report.detections {
                let by = self
                    .first_sighted_by
                    .entry(d.kind.clone())
                    .or_insert(d.agent.0);
                if self.first_sighting.get(&d.kind) == Some(&report.time) {
                    *by = (*by).min(d.agent.0);
                }
            }
        }
        if report.tick >= self.next {
            self.reports.insert(report.tick, report);
        }
    }

    /// An agent's state (its phase after stepping tick `seq`).
    pub fn state(&mut self, s: &AgentState) {
        if let Some(h) = self.heard_at(s.id, s.seq) {
            h.phase = Some(s.phase);
            h.consensus = Some(s.consensus);
        }
    }

    /// An agent's telemetry (its filter counters after tick `tick`).
    pub fn telemetry(&mut self, t: &Telemetry) {
        if let Some(h) = self.heard_at(t.id, t.tick) {
            h.filter = Some((t.relaxed, t.braked));
        }
    }

    /// Where to note what `id` said about tick `seq`; `None` for a tick
    /// already counted (a late message) or an agent not in the team.
    fn heard_at(&mut self, id: AgentId, seq: u64) -> Option<&mut Heard> {
        if !self.team.contains(&id) {
            return None;
        }
        let latest = self.latest_seq.entry(id).or_insert(seq);
        *latest = (*latest).max(seq);
        (seq >= self.next).then(|| self.heard.entry(seq).or_default().entry(id).or_default())
    }

    fn positions(&self, report: &TickReport) -> Vec<Vec2> {
        (self.ids.iter())
            .map(|id| {
                report
                    .poses
                    .get(id)
                    .map_or_else(Vec2::zeros, |p| p.position)
            })
            .collect()
    }

    /// The robots `report`'s hand-overs moved, as (index into the books'
    /// ids, id).
    fn carried(&self, report: &TickReport) -> Vec<(usize, AgentId)> {
        (report.hand_overs.iter())
            .flat_map(|h| h.agents.iter())
            .filter_map(|id| self.ids.iter().position(|a| a == id).map(|i| (i, *id)))
            .collect()
    }

    fn count_contacts(&mut self, report: &TickReport) {
        let c = &mut self.contacts;
        for contact in &report.contacts {
            let started = !self.touching.contains(contact);
            if contact.is_robot_robot() {
                c.robot_robot += started as u64;
                c.robot_robot_ticks += 1;
            } else {
                c.robot_wall += started as u64;
                c.robot_wall_ticks += 1;
            }
        }
        c.clipped_commands += report.commands.clipped;
        c.hand_overs += report.hand_overs.len() as u64;
        self.touching = report.contacts.iter().copied().collect();
    }

    /// Agent `id` is gone (its liveliness token went): ticks are counted
    /// without it from now on, its phase stays the last one heard (so the
    /// plan cannot count as finished), unless the plan drops lost agents:
    /// then the books follow the plan without it ([`Tracker::drop_agent`])
    /// and the run is over when every agent left is past its plan.
    pub fn lost(&mut self, id: AgentId) {
        self.lost.insert(id);
        if self.drops
            && let Some(t) = &mut self.tracker
        {
            t.drop_agent(id);
        }
    }

    /// Agent `id` is back (a restarted process): waited for again, unless
    /// the plan dropped it.
    pub fn alive(&mut self, id: AgentId) {
        if !self.drops {
            self.lost.remove(&id);
        }
    }

    fn complete(&self, t: u64) -> bool {
        let heard = self.heard.get(&t);
        self.ids.iter().all(|id| {
            self.lost.contains(id) || {
                let h = heard.and_then(|h| h.get(id));
                h.is_some_and(|h| h.phase.is_some() && h.filter.is_some())
                    || self.latest_seq.get(id).is_some_and(|&s| s > t)
            }
        })
    }

    /// Counts every tick that can be counted; returns the team events made.
    pub fn advance(&mut self) -> Vec<TeamEvent> {
        let mut events = Vec::new();
        if self.tracker.is_none() {
            let Some(r0) = self.reports.get(&0) else {
                return events;
            };
            let r0 = r0.clone();
            let tracker = Tracker::new(
                self.scenario.plan.clone(),
                self.ids.clone(),
                self.scenario.config.barrier,
                &self.positions(&r0),
            );
            events.extend(tracker.events().iter().cloned());
            self.tracker = Some(tracker);
            if self.drops {
                for id in self.lost.clone() {
                    self.tracker.as_mut().expect("set above").drop_agent(id);
                }
            }
            self.count_contacts(&r0);
        }
        while self.end.is_none() {
            let t = self.next;
            let (Some(now), Some(after)) = (self.reports.get(&t), self.reports.get(&(t + 1)))
            else {
                break;
            };
            if !self.complete(t) {
                break;
            }
            let (now, after) = (now.clone(), after.clone());
            let heard = self.heard.remove(&t).unwrap_or_default();
            let phases: Vec<(AgentId, Phase)> = (heard.iter())
                .filter_map(|(&id, h)| h.phase.map(|p| (id, p)))
                .collect();
            for (&id, h) in &heard {
                if let Some(f) = h.filter {
                    self.filter.insert(id, f);
                }
            }
            let (x_now, x_after) = (self.positions(&now), self.positions(&after));
            // A hand-over's jump is not motion a robot drove: its tick's
            // speed and effort count from where it landed (it holds).
            let carried = self.carried(&after);
            let mut x_from = x_now.clone();
            for &(i, _) in &carried {
                x_from[i] = x_after[i];
            }
            if let Some(series) = &mut self.series {
                let values: Vec<_> = (self.ids.iter())
                    .map(|id| heard.get(id).and_then(|h| h.phase.zip(h.consensus)))
                    .collect();
                let dt = after.time - now.time;
                let at = (t, now.time, dt);
                series.push(at, &x_from, &x_after, &values, self.scenario.plan.len());
            }
            let tracker = self.tracker.as_mut().expect("made above");
            tracker.learn(outcome::sensed_facts(&now));
            events.extend(tracker.observe_phases(t, now.time, &x_now, &phases));
            let (relaxed, braked) = self
                .filter
                .values()
                .fold((0, 0), |(r, b), &(fr, fb)| (r + fr, b + fb));
            tracker.observe_filter(relaxed, braked);
            for &(i, id) in &carried {
                tracker.carried(id, x_after[i]);
            }
            tracker.observe_positions(after.time, &x_after, Some(&after.links));
            let done = tracker.all_finished();
            self.count_contacts(&after);
            self.reports.remove(&t);
            self.next = t + 1;
            if done {
                self.end = Some(self.next);
            }
        }
        events
    }

    /// The report, the one end-of-run path of every transport with a
    /// world: `solver_faults` per agent come from the hosts, `transport`
    /// names what carried the run (see `docs/report.md`).
    pub fn finish(
        self,
        dt: f64,
        wall_time: f64,
        solver_faults: &BTreeMap<AgentId, u64>,
        transport: &str,
    ) -> RunReport {
        let ticks = self.next;
        let agents = (self.ids.iter())
            .map(|id| {
                let (relaxed, braked) = self.filter.get(id).copied().unwrap_or_default();
                AgentCounters {
                    id: id.0,
                    steps: ticks,
                    relaxed,
                    braked,
                    solver_faults: solver_faults.get(id).copied().unwrap_or_default(),
                }
            })
            .collect();
        let tracker = self.tracker.unwrap_or_else(|| {
            let x: Vec<Vec2> = self
                .scenario
                .start
                .iter()
                .map(|(_, p)| p.position)
                .collect();
            Tracker::new(
                self.scenario.plan.clone(),
                self.ids.clone(),
                self.scenario.config.barrier,
                &x,
            )
        });
        let decided: BTreeMap<String, String> = (tracker.derived().iter())
            .filter_map(|(name, f)| match &f.value {
                mission_kit::FactValue::Name(v) => Some((name.to_string(), v.clone())),
                _ => None,
            })
            .collect();
        let mut report = tracker.finish(
            &self.scenario,
            (dt, ticks),
            wall_time,
            self.end.is_some(),
            agents,
        );
        report.transport = transport.to_string();
        report.world = Some(self.contacts);
        report.series = self.series;
        report.tick_wall = self.clock.times();
        report.mission = outcome::outcome(
            &self.scenario,
            self.reports.get(&ticks),
            &report.events,
            self.first_sighting,
        );
        if let Some(m) = &mut report.mission {
            m.first_sighted_by = self.first_sighted_by;
            m.decided = decided;
        }
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::Mode;
    use wire::{DecodeCounters, WireMessage};

    fn report(s: &Scenario, tick: u64) -> TickReport {
        TickReport {
            tick,
            time: tick as f64 * 0.1,
            poses: s.start.iter().copied().collect(),
            links: Default::default(),
            contacts: Vec::new(),
            detections: Vec::new(),
            commands: Default::default(),
            subject: None,
            hand_overs: Vec::new(),
        }
    }

    fn state(id: u32, seq: u64, phase: Phase) -> AgentState {
        AgentState {
            id: AgentId(id),
            seq,
            time: seq as f64 * 0.1,
            phase,
            ..AgentState::default()
        }
    }

    fn telemetry(id: u32, tick: u64) -> Telemetry {
        Telemetry {
            id: AgentId(id),
            tick,
            ..Telemetry::default()
        }
    }

    #[test]
    fn ticks_are_counted_in_order_once_everyone_was_heard() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let mut c = Collector::new(&s);
        let start = Phase::new(0, Mode::Assemble);
        let exec = Phase::new(0, Mode::Execute);
        // Tick 1's messages arrive before tick 0's report.
        for id in 1..=5 {
            c.state(&state(id, 1, exec));
            c.telemetry(&telemetry(id, 1));
        }
        c.tick(report(&s, 1));
        assert!(c.advance().is_empty(), "no tick 0 report yet");
        c.tick(report(&s, 0));
        c.tick(report(&s, 2));
        let first = c.advance();
        // Tick 0 counts as heard (later seqs came from everyone), tick 1
        // too: everyone entered execute 0 at tick 1, one event.
        assert_eq!(c.ticks(), 2);
        assert_eq!(first.len(), 2, "{first:?}");
        assert_eq!((first[1].tick, first[1].mode.as_str()), (1, "execute"));
        // Tick 2 waits for agent 5's telemetry.
        for id in 1..=5 {
            c.state(&state(id, 2, exec));
            if id < 5 {
                c.telemetry(&telemetry(id, 2));
            }
        }
        c.tick(report(&s, 3));
        assert!(c.advance().is_empty());
        assert_eq!(c.ticks(), 2);
        c.telemetry(&telemetry(5, 2));
        c.advance();
        assert_eq!(c.ticks(), 3);
        // Late and foreign messages are ignored; garbage is counted (by
        // the monitor that decodes what the books are fed).
        let mut monitor = DecodeCounters::default();
        for bytes in [
            state(1, 0, start).encode(),
            state(42, 3, start).encode(),
            vec![0xff, 0x00],
        ] {
            if let Some(s) = monitor.decode::<AgentState>(&bytes) {
                c.state(&s);
            }
        }
        assert_eq!(monitor.dropped(), 1);
        assert!(c.end().is_none());
        let r = c.finish(0.1, 0.0, &BTreeMap::new(), "test");
        assert_eq!((r.ticks, r.finished), (3, false));
        assert_eq!(r.world, Some(WorldContacts::default()));
    }

    /// The books end (`Collector::end`) once every agent says it finished
    /// the plan, at the tick counted last, and not before.
    #[test]
    fn the_books_end_once_every_agent_finished() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let mut c = Collector::new(&s);
        let exec = Phase::new(0, Mode::Execute);
        feed(&mut c, &s, (0..3).map(|t| report(&s, t)).collect(), exec);
        assert_eq!(c.end(), None);
        let done = Phase::new(s.plan.len() as u32, Mode::Execute);
        feed(&mut c, &s, (3..6).map(|t| report(&s, t)).collect(), done);
        assert!(c.end().is_some());
        assert_eq!(c.end(), Some(c.ticks()));
    }

    /// Feeds ticks `0..=last` with every agent heard in `phase`.
    fn feed(c: &mut Collector, s: &Scenario, reports: Vec<TickReport>, phase: Phase) {
        for r in reports {
            if r.tick > 0 {
                for (id, _) in &s.start {
                    c.state(&state(id.0, r.tick - 1, phase));
                    c.telemetry(&telemetry(id.0, r.tick - 1));
                }
            }
            c.tick(r);
        }
        c.advance();
    }

    #[test]
    fn a_contact_is_counted_once_when_it_starts_and_every_tick_it_lasts() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let mut c = Collector::new(&s);
        let robots = Contact::robots(AgentId(2), AgentId(1));
        let wall = Contact::Obstacle(AgentId(3), world::Obstacle::ArenaBoundary);
        // Touching at ticks: robots 1, 2, 4 (two contacts: it ended at 3),
        // the wall 2 and 3 (one contact); 2 clipped commands at tick 1, 3 at 4.
        let touching: [&[Contact]; 6] = [&[], &[robots], &[robots, wall], &[wall], &[robots], &[]];
        let clipped = [0, 2, 0, 0, 3, 0];
        let reports = (0..6)
            .map(|t| {
                let mut r = report(&s, t as u64);
                r.contacts = touching[t].to_vec();
                r.commands.clipped = clipped[t];
                r
            })
            .collect();
        feed(&mut c, &s, reports, Phase::new(0, Mode::Assemble));
        assert_eq!(c.ticks(), 5);
        let r = c.finish(0.1, 0.0, &BTreeMap::new(), "test");
        let expected = WorldContacts {
            robot_robot: 2,
            robot_wall: 1,
            robot_robot_ticks: 3,
            robot_wall_ticks: 2,
            clipped_commands: 5,
            hand_overs: 0,
        };
        assert_eq!(r.world, Some(expected));
    }

    #[test]
    fn phases_are_the_start_then_the_last_counted() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let mut c = Collector::new(&s);
        let start: Vec<_> = s.start.iter().map(|(id, _)| (*id, Phase::START)).collect();
        assert_eq!(c.phases(), start);
        let exec = Phase::new(0, Mode::Execute);
        feed(&mut c, &s, (0..3).map(|t| report(&s, t)).collect(), exec);
        assert_eq!(c.ticks(), 2);
        let now: Vec<_> = s.start.iter().map(|(id, _)| (*id, exec)).collect();
        assert_eq!(c.phases(), now);
    }

    /// Whether tick 0 is counted with agent 5 lost and back, and 1–4 heard.
    fn counts_after_lost_and_back(on_lost: mission_kit::OnAgentLost) -> u64 {
        let mut s = crate::scenario::build("robotarium-5", 0).unwrap();
        s.config.on_agent_lost = on_lost;
        let mut c = Collector::new(&s);
        c.lost(AgentId(5));
        c.alive(AgentId(5));
        let phase = Phase::new(0, Mode::Assemble);
        for id in 1..=4 {
            c.state(&state(id, 0, phase));
            c.telemetry(&telemetry(id, 0));
        }
        c.tick(report(&s, 0));
        c.tick(report(&s, 1));
        c.advance();
        c.ticks()
    }

    #[test]
    fn a_kept_series_has_each_robots_speed_over_its_tick() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let mut c = Collector::new(&s).keep_series(true);
        // Robot 1 moves 0.05 m along x every 0.1 s tick (0.5 m/s); the
        // others stand still.
        let reports = (0..5)
            .map(|t| {
                let mut r = report(&s, t);
                let p = r.poses.get_mut(&AgentId(1)).unwrap();
                p.position.x += 0.05 * t as f64;
                r
            })
            .collect();
        feed(&mut c, &s, reports, Phase::new(0, Mode::Assemble));
        assert_eq!(c.ticks(), 4);
        let series = c.finish(0.1, 0.0, &BTreeMap::new(), "test").series.unwrap();
        assert_eq!(series.rows.len(), 4);
        for row in &series.rows {
            assert!(
                (row.speed[0] - 0.5).abs() < 1e-9,
                "tick {}: {:?}",
                row.tick,
                row.speed
            );
            assert!(row.speed[1..].iter().all(|&v| v == 0.0), "{:?}", row.speed);
        }
    }

    #[test]
    fn a_hand_over_s_jump_is_not_driven_speed_or_effort() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let mut c = Collector::new(&s).keep_series(true);
        // Robot 2 drives 0.02 m along y a tick (0.2 m/s) and is carried
        // 3 m along x by a hand-over reported at tick 2; robot 3 jumps as
        // far at tick 3 with no hand-over reported (counted as driven).
        let reports = (0..5)
            .map(|t| {
                let mut r = report(&s, t);
                let p = r.poses.get_mut(&AgentId(2)).unwrap();
                p.position.y += 0.02 * t as f64;
                if t >= 2 {
                    p.position.x += 3.0;
                }
                if t >= 3 {
                    r.poses.get_mut(&AgentId(3)).unwrap().position.x += 3.0;
                }
                if t == 2 {
                    r.hand_overs = vec![world::hand_over::HandedOver {
                        building: 0,
                        inward: true,
                        agents: vec![AgentId(2)],
                    }];
                }
                r
            })
            .collect();
        feed(&mut c, &s, reports, Phase::new(0, Mode::Assemble));
        let r = c.finish(0.1, 0.0, &BTreeMap::new(), "test");
        let series = r.series.as_ref().unwrap();
        let speeds: Vec<(f64, f64)> = (series.rows.iter())
            .map(|row| (row.speed[1], row.speed[2]))
            .collect();
        // Tick 1 → 2 carried robot 2: its speed that tick is what it drove
        // from where it landed (0 here: it landed at its tick-2 pose).
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(
            close(speeds[0].0, 0.2) && close(speeds[1].0, 0.0),
            "{speeds:?}"
        );
        assert!(
            close(speeds[2].0, 0.2) && close(speeds[2].1, 30.0),
            "{speeds:?}"
        );
        // Effort: robot 2's three driven ticks at 0.2 m/s; robot 3's jump in full.
        let effort = |id: u32| {
            (r.timelines.iter())
                .find(|t| t.id == id)
                .unwrap()
                .control_effort
        };
        assert!(close(effort(2), 3.0 * 0.2 * 0.2 * 0.1), "{}", effort(2));
        assert!(close(effort(3), 30.0 * 30.0 * 0.1), "{}", effort(3));
        assert_eq!(r.world.unwrap().hand_overs, 1);
    }

    #[test]
    fn a_transition_counts_the_filter_steps_of_every_agent_summed() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let mut c = Collector::new(&s);
        let (assemble, execute) = (Phase::new(0, Mode::Assemble), Phase::new(0, Mode::Execute));
        // Everyone assembles stage 0 at ticks 0–2 and executes it from
        // tick 3. Agent 1's filter relaxes one step a tick, agent 2's
        // relaxes two and brakes one (the telemetry's running counters).
        for t in 0..5u64 {
            for id in 1..=5 {
                c.state(&state(id, t, if t < 3 { assemble } else { execute }));
                let mut tm = telemetry(id, t);
                (tm.relaxed, tm.braked) = match id {
                    1 => (t + 1, 0),
                    2 => (2 * (t + 1), t + 1),
                    _ => (0, 0),
                };
                c.telemetry(&tm);
            }
            c.tick(report(&s, t));
        }
        c.tick(report(&s, 5));
        c.advance();
        assert_eq!(c.ticks(), 5);
        let r = c.finish(0.1, 0.0, &BTreeMap::new(), "test");
        // Transition 0 ended as tick 3's phases were counted: the team's
        // totals after tick 2 are 3 + 6 relaxed and 3 braked steps.
        let t0 = r.transitions.iter().find(|t| t.k == 0).unwrap();
        assert!(t0.end.is_some());
        assert_eq!((t0.relaxed_steps, t0.braked_steps), (9, 3));
        assert!(t0.needed_slack);
        // Each agent's own counters are its last telemetry's (tick 4).
        let counters: Vec<_> = r
            .agents
            .iter()
            .map(|a| (a.id, a.relaxed, a.braked))
            .collect();
        assert_eq!(
            counters,
            [(1, 5, 0), (2, 10, 5), (3, 0, 0), (4, 0, 0), (5, 0, 0)]
        );
    }

    #[test]
    fn an_agent_back_is_waited_for_again_unless_the_plan_dropped_it() {
        use mission_kit::OnAgentLost;
        assert_eq!(counts_after_lost_and_back(OnAgentLost::Continue), 0);
        assert_eq!(counts_after_lost_and_back(OnAgentLost::Drop), 1);
    }
}
