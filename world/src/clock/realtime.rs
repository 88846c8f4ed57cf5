//! The real-time clock: step every dt of wall time with the latest commands.
//!
//! Step k is due at `start + k·dt`. [`RealtimeClock::poll`] says how many
//! steps to take now; if the caller fell behind by more than
//! `max_catch_up` steps (a long pause, an overloaded host), the excess is
//! skipped and counted rather than run in a burst, so simulated time slips
//! behind wall time instead of robots jumping. Agents' commands are not
//! waited for: [`LatestCommands`] keeps the newest per agent, optionally
//! dropping those older than a maximum age (the world then stops that robot
//! and counts it as missing).

use crate::command::Command;
use mission_kit::AgentId;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Decides when a real-time world steps.
#[derive(Clone, Debug)]
pub struct RealtimeClock {
    dt: Duration,
    start: Instant,
    /// Steps taken or skipped: the next due step is `accounted + 1`.
    accounted: u64,
    taken: u64,
    skipped: u64,
    max_catch_up: u64,
}

fn mul(dt: Duration, k: u64) -> Duration {
    let nanos = dt.as_nanos() * k as u128;
    Duration::new(
        (nanos / 1_000_000_000) as u64,
        (nanos % 1_000_000_000) as u32,
    )
}

impl RealtimeClock {
    /// A clock with step `dt` whose first step is due at `start + dt`.
    /// By default up to 5 late steps are caught up at once.
    ///
    /// # Panics
    /// If `dt` is zero.
    pub fn new(dt: Duration, start: Instant) -> Self {
        assert!(!dt.is_zero(), "RealtimeClock needs a positive dt");
        RealtimeClock {
            dt,
            start,
            accounted: 0,
            taken: 0,
            skipped: 0,
            max_catch_up: 5,
        }
    }

    /// At most `n` (≥ 1) steps per poll; later ones are skipped.
    pub fn with_max_catch_up(mut self, n: u64) -> Self {
        self.max_catch_up = n.max(1);
        self
    }

    /// When the next step is due.
    pub fn next_step_at(&self) -> Instant {
        self.start + mul(self.dt, self.accounted + 1)
    }

    /// Steps due at `now` and not yet taken or skipped.
    pub fn steps_due(&self, now: Instant) -> u64 {
        let elapsed = now.saturating_duration_since(self.start).as_nanos();
        let total = (elapsed / self.dt.as_nanos()) as u64;
        total.saturating_sub(self.accounted)
    }

    /// How many steps to take now (0 if none is due); marks them taken and
    /// skips any beyond `max_catch_up`.
    pub fn poll(&mut self, now: Instant) -> u64 {
        let due = self.steps_due(now);
        let take = due.min(self.max_catch_up);
        self.skipped += due - take;
        self.taken += take;
        self.accounted += due;
        take
    }

    pub fn dt(&self) -> Duration {
        self.dt
    }

    /// Steps handed out by [`Self::poll`].
    pub fn steps_taken(&self) -> u64 {
        self.taken
    }

    /// Steps skipped because the caller was too far behind.
    pub fn steps_skipped(&self) -> u64 {
        self.skipped
    }
}

/// The newest command of each agent, for a world that does not wait.
#[derive(Clone, Debug, Default)]
pub struct LatestCommands {
    max_age: Option<Duration>,
    latest: BTreeMap<AgentId, (Command, Instant)>,
}

impl LatestCommands {
    /// Commands older than `max_age` (if given) are no longer used.
    pub fn new(max_age: Option<Duration>) -> Self {
        LatestCommands {
            max_age,
            latest: BTreeMap::new(),
        }
    }

    /// `agent` sent `command`, received at `now`. A command received
    /// earlier than the one held (reordered delivery) is ignored.
    pub fn update(&mut self, agent: AgentId, command: Command, now: Instant) {
        match self.latest.get(&agent) {
            Some((_, t)) if *t > now => {}
            _ => {
                self.latest.insert(agent, (command, now));
            }
        }
    }

    /// Drops `agent`'s command (e.g. it went away).
    pub fn forget(&mut self, agent: AgentId) {
        self.latest.remove(&agent);
    }

    /// The commands to step with at `now`: the newest of each agent that is
    /// not too old.
    pub fn current(&self, now: Instant) -> BTreeMap<AgentId, Command> {
        self.latest
            .iter()
            .filter(|(_, (_, t))| {
                self.max_age
                    .is_none_or(|age| now.saturating_duration_since(*t) <= age)
            })
            .map(|(&id, (c, _))| (id, *c))
            .collect()
    }
}
