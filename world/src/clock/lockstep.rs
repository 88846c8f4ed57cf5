//! The lockstep clock: step when every live agent has answered.
//!
//! The world publishes tick t ([`LockstepClock::published`]); each agent
//! answers with its command for t ([`LockstepClock::answer`]). The world
//! steps when [`LockstepClock::should_step`] says so: every live agent has
//! answered t ([`StepReason::AllAnswered`]), or the deadline after
//! publishing has passed ([`StepReason::Deadline`]), so one slow or crashed
//! agent delays the team by at most the deadline. Agents can be marked dead
//! (e.g. when their liveliness token goes) and are then not waited for; a
//! world with no live agent is always ready.

use mission_kit::AgentId;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::time::{Duration, Instant};

/// Why the clock says to step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StepReason {
    AllAnswered,
    Deadline,
}

/// What the clock made of one answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Answer {
    /// Counted for the current tick.
    Accepted,
    /// This agent had already answered the current tick.
    Duplicate,
    /// For an earlier tick (arrived late): ignored.
    Stale,
    /// For a tick not yet published: ignored.
    Future,
    /// From an agent marked dead: ignored (mark it alive to count it).
    Dead,
    /// From an id the clock does not know: ignored.
    Unknown,
}

/// Bookkeeping since the clock started.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LockstepCounters {
    /// Steps taken because everyone answered.
    pub complete_steps: u64,
    /// Steps taken because the deadline passed.
    pub deadline_steps: u64,
    /// Answers that came too late for their tick.
    pub stale_answers: u64,
    /// Sum over deadline steps of the live agents that had not answered.
    pub missed_answers: u64,
}

/// Decides when a lockstep world steps.
#[derive(Clone, Debug)]
pub struct LockstepClock {
    deadline: Duration,
    /// The tick last published, which agents are answering.
    tick: u64,
    published_at: Option<Instant>,
    known: BTreeSet<AgentId>,
    dead: BTreeSet<AgentId>,
    /// Agents (live or not) that answered `tick`.
    answered: BTreeSet<AgentId>,
    counters: LockstepCounters,
}

impl LockstepClock {
    /// A clock waiting on `agents` (all live), stepping at the latest
    /// `deadline` after each tick is published.
    pub fn new(agents: impl IntoIterator<Item = AgentId>, deadline: Duration) -> Self {
        LockstepClock {
            deadline,
            tick: 0,
            published_at: None,
            known: agents.into_iter().collect(),
            dead: BTreeSet::new(),
            answered: BTreeSet::new(),
            counters: LockstepCounters::default(),
        }
    }

    /// The world published tick `tick` at `now`; answers for it are awaited
    /// from here on and earlier answers are cleared.
    pub fn published(&mut self, tick: u64, now: Instant) {
        if tick != self.tick {
            self.answered.clear();
        }
        self.tick = tick;
        self.published_at = Some(now);
    }

    /// Records that `agent` answered tick `tick`.
    pub fn answer(&mut self, agent: AgentId, tick: u64) -> Answer {
        if !self.known.contains(&agent) {
            return Answer::Unknown;
        }
        if self.dead.contains(&agent) {
            return Answer::Dead;
        }
        if tick < self.tick {
            self.counters.stale_answers += 1;
            return Answer::Stale;
        }
        if tick > self.tick {
            return Answer::Future;
        }
        if self.answered.insert(agent) {
            Answer::Accepted
        } else {
            Answer::Duplicate
        }
    }

    /// Whether every live agent has answered `tick` (false for any tick but
    /// the one last published).
    pub fn ready_to_step(&self, tick: u64) -> bool {
        // Asked after every answer: fewer answers than live agents (the
        // answered count bounds the live ones that answered) settles it
        // without walking every agent, which made a tick of N answers cost
        // N² look-ups.
        let live = self.known.len().saturating_sub(self.dead.len());
        tick == self.tick
            && self.answered.len() >= live
            && self.live().all(|a| self.answered.contains(&a))
    }

    /// Whether the deadline for the published tick has passed at `now`
    /// (false before anything is published).
    pub fn deadline_passed(&self, now: Instant) -> bool {
        self.published_at
            .is_some_and(|t| now.saturating_duration_since(t) >= self.deadline)
    }

    /// Whether to step the published tick now, and why. Everyone having
    /// answered wins over the deadline.
    pub fn should_step(&self, now: Instant) -> Option<StepReason> {
        if self.ready_to_step(self.tick) {
            Some(StepReason::AllAnswered)
        } else if self.deadline_passed(now) {
            Some(StepReason::Deadline)
        } else {
            None
        }
    }

    /// The world stepped for `reason`: counts it. Call [`Self::published`]
    /// with the new tick next.
    pub fn stepped(&mut self, reason: StepReason) {
        match reason {
            StepReason::AllAnswered => self.counters.complete_steps += 1,
            StepReason::Deadline => {
                self.counters.deadline_steps += 1;
                self.counters.missed_answers += self.missing().len() as u64;
            }
        }
    }

    /// Live agents that have not answered the published tick.
    pub fn missing(&self) -> Vec<AgentId> {
        self.live().filter(|a| !self.answered.contains(a)).collect()
    }

    pub fn live(&self) -> impl Iterator<Item = AgentId> + '_ {
        self.known.difference(&self.dead).copied()
    }

    pub fn is_live(&self, agent: AgentId) -> bool {
        self.known.contains(&agent) && !self.dead.contains(&agent)
    }

    /// Stops waiting for `agent`.
    pub fn mark_dead(&mut self, agent: AgentId) {
        if self.known.contains(&agent) {
            self.dead.insert(agent);
        }
    }

    /// Waits for `agent` again (adding it if new); it must answer the
    /// current tick before the next complete step.
    pub fn mark_alive(&mut self, agent: AgentId) {
        self.known.insert(agent);
        self.dead.remove(&agent);
    }

    /// The tick last published.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    pub fn deadline(&self) -> Duration {
        self.deadline
    }

    pub fn counters(&self) -> &LockstepCounters {
        &self.counters
    }
}
