//! [`Assembler`]: one [`Frame`] per world tick, from messages that arrive
//! one by one and in any order.
//!
//! Rerun shows a layer (all robots, all links, every agent's σ) best as
//! one entity with N instances (the batching rule), so what N
//! agents publish separately about tick t must be gathered first: the
//! world's `WorldTick` t, every agent's `AgentState` with seq t and its
//! `Telemetry` of tick t. A frame is handed out, in tick order, as soon as
//! it is complete; a frame still incomplete when a tick [`LATE_TICKS`]
//! later has been heard is handed out with what it has (real-time runs,
//! lost agents) and counted as partial. Messages about a tick already
//! handed out are counted as late and not shown.

use mission_kit::AgentId;
use std::collections::{BTreeMap, BTreeSet};
use wire::{AgentState, Telemetry, WorldTick};

/// How many ticks the assembler waits for a frame's missing messages.
pub const LATE_TICKS: u64 = 30;

/// Everything heard about one tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    pub tick: u64,
    pub world: Option<WorldTick>,
    pub states: BTreeMap<AgentId, AgentState>,
    pub telemetry: BTreeMap<AgentId, Telemetry>,
}

impl Frame {
    /// The frame's sim time: the world's, else any agent's.
    pub fn time(&self) -> Option<f64> {
        self.world
            .as_ref()
            .map(|w| w.time)
            .or_else(|| self.states.values().next().map(|s| s.time))
    }

    fn complete(&self, robots: &BTreeSet<AgentId>) -> bool {
        self.world.is_some()
            && robots
                .iter()
                .all(|id| self.states.contains_key(id) && self.telemetry.contains_key(id))
    }
}

/// Counters of the assembler, for the bridge's report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AssemblyCounters {
    /// Frames handed out complete / with something missing.
    pub complete: u64,
    pub partial: u64,
    /// Messages about a tick already handed out.
    pub late: u64,
    /// Messages from agents the scene does not have.
    pub foreign: u64,
}

/// Gathers messages into frames; see the module docs.
#[derive(Debug)]
pub struct Assembler {
    robots: BTreeSet<AgentId>,
    pending: BTreeMap<u64, Frame>,
    /// Ticks below this were handed out.
    next: u64,
    newest: u64,
    pub counters: AssemblyCounters,
}

impl Assembler {
    pub fn new(robots: impl IntoIterator<Item = AgentId>) -> Self {
        Assembler {
            robots: robots.into_iter().collect(),
            pending: BTreeMap::new(),
            next: 0,
            newest: 0,
            counters: AssemblyCounters::default(),
        }
    }

    /// The frame of `tick` to add to, or `None` if it was handed out.
    fn slot(&mut self, tick: u64) -> Option<&mut Frame> {
        if tick < self.next {
            self.counters.late += 1;
            return None;
        }
        self.newest = self.newest.max(tick);
        Some(self.pending.entry(tick).or_insert_with(|| Frame {
            tick,
            ..Frame::default()
        }))
    }

    pub fn world(&mut self, w: WorldTick) {
        if let Some(f) = self.slot(w.tick) {
            f.world = Some(w);
        }
    }

    pub fn state(&mut self, s: AgentState) {
        if !self.robots.contains(&s.id) {
            self.counters.foreign += 1;
        } else if let Some(f) = self.slot(s.seq) {
            f.states.insert(s.id, s);
        }
    }

    pub fn telemetry(&mut self, t: Telemetry) {
        if !self.robots.contains(&t.id) {
            self.counters.foreign += 1;
        } else if let Some(f) = self.slot(t.tick) {
            f.telemetry.insert(t.id, t);
        }
    }

    /// The frames ready now, in tick order: the next tick once complete,
    /// and any frame [`LATE_TICKS`] behind the newest tick.
    pub fn ready(&mut self) -> Vec<Frame> {
        let mut out = Vec::new();
        while let Some(entry) = self.pending.first_entry() {
            let tick = *entry.key();
            let complete = entry.get().complete(&self.robots);
            // The next tick in line goes once complete; any frame goes
            // once it is far behind (its missing messages, or the ticks
            // before it, are not coming: a lost agent, a bridge that
            // joined mid-run).
            let next_in_line = complete && tick == self.next;
            if !next_in_line && tick + LATE_TICKS > self.newest {
                break;
            }
            let frame = entry.remove();
            self.hand_out(frame, complete, &mut out);
        }
        out
    }

    /// Every frame still pending, in tick order (at the end of a run).
    pub fn drain(&mut self) -> Vec<Frame> {
        let mut out = Vec::new();
        while let Some((_, frame)) = self.pending.pop_first() {
            let complete = frame.complete(&self.robots);
            self.hand_out(frame, complete, &mut out);
        }
        out
    }

    fn hand_out(&mut self, frame: Frame, complete: bool, out: &mut Vec<Frame>) {
        if complete {
            self.counters.complete += 1;
        } else {
            self.counters.partial += 1;
        }
        self.next = frame.tick + 1;
        out.push(frame);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(tick: u64) -> WorldTick {
        WorldTick {
            tick,
            time: tick as f64 * 0.1,
            ..WorldTick::default()
        }
    }

    fn state(id: u32, seq: u64) -> AgentState {
        AgentState {
            id: AgentId(id),
            seq,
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
    fn frames_come_out_in_order_once_complete() {
        let mut a = Assembler::new([AgentId(1), AgentId(2)]);
        // Tick 1 is complete before tick 0: it waits for tick 0.
        a.world(world(1));
        for id in [1, 2] {
            a.state(state(id, 1));
            a.telemetry(telemetry(id, 1));
        }
        assert!(a.ready().is_empty());
        a.world(world(0));
        a.state(state(1, 0));
        a.telemetry(telemetry(1, 0));
        a.state(state(2, 0));
        assert!(
            a.ready().is_empty(),
            "agent 2's telemetry of tick 0 missing"
        );
        a.telemetry(telemetry(2, 0));
        let ticks: Vec<u64> = a.ready().iter().map(|f| f.tick).collect();
        assert_eq!(ticks, [0, 1]);
        assert_eq!(a.counters.complete, 2);
        // Late and foreign messages are counted, not shown.
        a.state(state(1, 0));
        a.telemetry(telemetry(9, 3));
        assert_eq!((a.counters.late, a.counters.foreign), (1, 1));
    }

    #[test]
    fn an_incomplete_frame_goes_out_when_far_behind() {
        let mut a = Assembler::new([AgentId(1)]);
        a.world(world(0));
        a.world(world(LATE_TICKS - 1));
        assert!(a.ready().is_empty());
        a.world(world(LATE_TICKS));
        let out = a.ready();
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].tick, 0);
        assert_eq!(a.counters.partial, 1);
        let rest = a.drain();
        assert_eq!(rest.len(), 2);
        assert_eq!(a.counters.partial, 3);
    }
}
