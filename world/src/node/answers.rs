//! Who answered each step: per agent, the steps its robot took on a fresh
//! command, on an older one, or held still with none, and the longest
//! silence; a warning when a live agent has said nothing for a while.
//!
//! A real-time world steps whether or not an agent answered (it drives
//! each robot with that agent's latest command while it is younger than
//! the clock's maximum age, and holds the robot still after that); a
//! lockstep world steps at its deadline without the agents that did not
//! answer. Either way the run goes on, so without these counts a silent
//! agent would only show as a robot that stopped. [`Answers`] is kept by
//! the world node's loop and touches no Zenoh: every rule is testable
//! with instants.

use crate::command::Command;
use mission_kit::AgentId;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};

/// A live agent silent this long is named in a warning (then again when
/// it speaks): shorter than Zenoh's lease (3 s), so a cut-off host is
/// heard of before its agents are reported lost.
pub const SILENCE_WARNING: Duration = Duration::from_secs(1);

/// One agent's answers over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AgentAnswers {
    /// Commands from it the world used (lockstep: for the tick published;
    /// real time: newer than the one held).
    pub accepted: u64,
    /// Steps its robot took on a command received since the step before.
    pub fresh_steps: u64,
    /// Real time: steps its robot took on a command already used in an
    /// earlier step (it was late, but younger than the maximum age).
    pub reused_steps: u64,
    /// Steps its robot was held still while the agent was alive, after
    /// its first command: no answer by the lockstep deadline, or in real
    /// time no command younger than the maximum age.
    pub held_steps: u64,
    /// Steps before its first command arrived (its robot waits for the
    /// agent to start; a lockstep world waits for it up to its deadline).
    #[serde(default)]
    pub waiting_steps: u64,
    /// The longest wall time it was alive without a command accepted
    /// (from tick 0's publication, or its previous command, to the next
    /// one, to its loss, or to the end), in seconds.
    pub longest_silence: f64,
}

/// The per-agent books of answers; see the module docs.
#[derive(Clone, Debug)]
pub struct Answers {
    agents: BTreeMap<AgentId, AgentAnswers>,
    /// Since when each live agent has been silent (its last accepted
    /// command, or the start).
    silent_since: BTreeMap<AgentId, Instant>,
    /// Accepted since the last step.
    fresh: BTreeSet<AgentId>,
    /// Named in a silence warning and not heard since.
    warned: BTreeSet<AgentId>,
}

/// What [`Answers`] has to say about an agent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Notice {
    /// Alive and silent for this long.
    Silent(AgentId, Duration),
    /// Heard again after a warned silence of this long.
    Resumed(AgentId, Duration),
}

impl Notice {
    /// The warning's text, for a world that steps in real time or in
    /// lockstep (which says what becomes of the silent agent's robot).
    pub fn text(&self, tick: u64, realtime: bool) -> String {
        match *self {
            Notice::Silent(id, d) => format!(
                "no command from agent {} for {:.1} s (tick {tick}): {}",
                id.0,
                d.as_secs_f64(),
                if realtime {
                    "its robot is held still once its last command is too old"
                } else {
                    "the world waits for it up to its deadline, then steps without it"
                }
            ),
            Notice::Resumed(id, d) => format!(
                "agent {} answers again after {:.1} s without a command (tick {tick})",
                id.0,
                d.as_secs_f64()
            ),
        }
    }
}

impl Answers {
    /// Books for `robots`, every one silent since `start` (tick 0 published).
    pub fn new(robots: impl IntoIterator<Item = AgentId>, start: Instant) -> Self {
        let agents: BTreeMap<AgentId, AgentAnswers> = (robots.into_iter())
            .map(|id| (id, AgentAnswers::default()))
            .collect();
        Answers {
            silent_since: agents.keys().map(|&id| (id, start)).collect(),
            agents,
            fresh: BTreeSet::new(),
            warned: BTreeSet::new(),
        }
    }

    /// Restarts every live agent's silence at `start` (the startup wait is
    /// not silence).
    pub fn restart(&mut self, start: Instant) {
        for since in self.silent_since.values_mut() {
            *since = start;
        }
    }

    /// A command of `id` was accepted at `now`; a notice if it ends a
    /// warned silence.
    pub fn accepted(&mut self, id: AgentId, now: Instant) -> Option<Notice> {
        let (Some(a), Some(since)) = (self.agents.get_mut(&id), self.silent_since.get_mut(&id))
        else {
            return None;
        };
        a.accepted += 1;
        self.fresh.insert(id);
        let silence = now.saturating_duration_since(std::mem::replace(since, now));
        a.longest_silence = a.longest_silence.max(silence.as_secs_f64());
        self.warned
            .remove(&id)
            .then_some(Notice::Resumed(id, silence))
    }

    /// The world stepped with `used` (the commands it drove the robots
    /// with); every live agent's robot is counted fresh, reused or held.
    pub fn stepped(&mut self, used: &BTreeMap<AgentId, Command>) {
        for (id, a) in self.agents.iter_mut() {
            if !self.silent_since.contains_key(id) {
                continue;
            }
            if self.fresh.contains(id) {
                a.fresh_steps += 1;
            } else if used.contains_key(id) {
                a.reused_steps += 1;
            } else if a.accepted == 0 {
                a.waiting_steps += 1;
            } else {
                a.held_steps += 1;
            }
        }
        self.fresh.clear();
    }

    /// `id` is lost (or never came): its silence ends at `now`, it is
    /// counted no further.
    pub fn gone(&mut self, id: AgentId, now: Instant) {
        if let (Some(since), Some(a)) = (self.silent_since.remove(&id), self.agents.get_mut(&id)) {
            let silence = now.saturating_duration_since(since).as_secs_f64();
            a.longest_silence = a.longest_silence.max(silence);
        }
        self.warned.remove(&id);
        self.fresh.remove(&id);
    }

    /// `id` is alive again: silent from `now`.
    pub fn back(&mut self, id: AgentId, now: Instant) {
        if self.agents.contains_key(&id) {
            self.silent_since.entry(id).or_insert(now);
        }
    }

    /// The live agents silent for [`SILENCE_WARNING`] at `now` and not yet
    /// named; each is named once per silence.
    pub fn silences(&mut self, now: Instant) -> Vec<Notice> {
        let due: Vec<Notice> = (self.silent_since.iter())
            .filter(|(id, _)| !self.warned.contains(id))
            .map(|(&id, &since)| (id, now.saturating_duration_since(since)))
            .filter(|(_, d)| *d >= SILENCE_WARNING)
            .map(|(id, d)| Notice::Silent(id, d))
            .collect();
        for n in &due {
            if let Notice::Silent(id, _) = n {
                self.warned.insert(*id);
            }
        }
        due
    }

    /// When the next silence warning may fall due (to wake for it).
    pub fn next_warning_at(&self) -> Option<Instant> {
        (self.silent_since.iter())
            .filter(|(id, _)| !self.warned.contains(id))
            .map(|(_, &since)| since + SILENCE_WARNING)
            .min()
    }

    /// The books at the end of the run (`now`): open silences closed.
    pub fn finish(mut self, now: Instant) -> BTreeMap<AgentId, AgentAnswers> {
        let live: Vec<AgentId> = self.silent_since.keys().copied().collect();
        for id in live {
            self.gone(id, now);
        }
        self.agents
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::Vec2;

    fn ids(n: u32) -> Vec<AgentId> {
        (1..=n).map(AgentId).collect()
    }

    fn used(ids: &[u32]) -> BTreeMap<AgentId, Command> {
        (ids.iter())
            .map(|&i| (AgentId(i), Command::Velocity(Vec2::new(0.1, 0.0))))
            .collect()
    }

    #[test]
    fn each_step_is_fresh_reused_or_held_per_agent() {
        let t0 = Instant::now();
        let mut a = Answers::new(ids(3), t0);
        a.accepted(AgentId(1), t0);
        a.accepted(AgentId(2), t0);
        // 1 and 2 fresh, 3 waits for its first command.
        a.stepped(&used(&[1, 2]));
        // 1 fresh again, 2's command reused, 3 fresh.
        a.accepted(AgentId(1), t0);
        a.accepted(AgentId(3), t0);
        a.stepped(&used(&[1, 2, 3]));
        // 2's command too old: held; 1 and 3 reused.
        a.stepped(&used(&[1, 3]));
        let books = a.finish(t0);
        let counts = |i| {
            let b = books[&AgentId(i)];
            let steps = (b.fresh_steps, b.reused_steps, b.held_steps, b.waiting_steps);
            (b.accepted, steps)
        };
        assert_eq!(counts(1), (2, (2, 1, 0, 0)));
        assert_eq!(counts(2), (1, (1, 1, 1, 0)));
        assert_eq!(counts(3), (1, (1, 1, 0, 1)));
    }

    #[test]
    fn a_silence_is_named_once_and_its_end_too() {
        let t0 = Instant::now();
        let mut a = Answers::new(ids(2), t0);
        a.accepted(AgentId(1), t0);
        assert_eq!(a.next_warning_at(), Some(t0 + SILENCE_WARNING));
        let late = t0 + Duration::from_millis(1500);
        a.accepted(AgentId(2), t0 + Duration::from_millis(1400));
        // Agent 1 silent 1.5 s; agent 2 spoke 0.1 s ago.
        assert_eq!(
            a.silences(late),
            vec![Notice::Silent(AgentId(1), Duration::from_millis(1500))]
        );
        assert_eq!(a.silences(late + Duration::from_millis(500)), vec![]);
        let back = t0 + Duration::from_secs(4);
        assert_eq!(
            a.accepted(AgentId(1), back),
            Some(Notice::Resumed(AgentId(1), Duration::from_secs(4)))
        );
        // Agent 2 was never warned: its next command is no notice.
        assert_eq!(a.accepted(AgentId(2), back), None);
        let books = a.finish(back);
        assert_eq!(books[&AgentId(1)].longest_silence, 4.0);
        assert!((books[&AgentId(2)].longest_silence - 2.6).abs() < 1e-9);
    }

    #[test]
    fn a_lost_agent_is_counted_no_further_and_its_silence_ends_there() {
        let t0 = Instant::now();
        let mut a = Answers::new(ids(2), t0);
        a.gone(AgentId(2), t0 + Duration::from_secs(2));
        a.stepped(&used(&[]));
        assert_eq!(a.silences(t0 + Duration::from_secs(10)).len(), 1);
        let books = a.finish(t0 + Duration::from_secs(10));
        assert_eq!(books[&AgentId(2)].held_steps, 0);
        assert_eq!(books[&AgentId(2)].longest_silence, 2.0);
        assert_eq!(books[&AgentId(1)].waiting_steps, 1);
        assert_eq!(books[&AgentId(1)].longest_silence, 10.0);
    }
}
