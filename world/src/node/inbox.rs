//! What arrives at the world node: commands and liveliness changes.
//!
//! [`Inbox`] turns a received key and payload into something the run loop
//! can act on, and counts everything it drops: payloads that do not decode
//! ([`DecodeCounters`]), keys that are not an agent's `cmd` key, commands
//! whose `id` is not the agent of the key they came on, and (counted by
//! the run loop through [`CommandCounters::count`]) commands for the wrong
//! tick, duplicates, and commands from dead or unknown agents. Nothing here
//! touches zenoh, so every rule is testable with plain bytes.

use crate::clock::Answer;
use crate::command::Command;
use mission_kit::AgentId;
use mission_kit::map::HandOverAsk;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use wire::{self, Control, DecodeCounters, Keys, Role, Topic, WireMessage};

/// What became of the commands that decoded, by outcome.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommandCounters {
    /// Used for a step (lockstep: for the current tick; real time: latest).
    pub accepted: u64,
    /// For a tick already stepped (arrived late).
    pub stale: u64,
    /// For a tick not yet published.
    pub future: u64,
    /// A second command for the same tick from the same agent.
    pub duplicate: u64,
    /// From an agent marked dead.
    pub from_dead: u64,
    /// From an id that is not a robot of this world.
    pub unknown_agent: u64,
    /// On a key that is not `baton/S/agent/<id>/cmd`.
    pub wrong_key: u64,
    /// The payload's `id` is not the agent named by its key.
    pub id_mismatch: u64,
}

impl CommandCounters {
    /// Counts what the lockstep clock made of an answer; true if accepted.
    pub fn count(&mut self, answer: Answer) -> bool {
        match answer {
            Answer::Accepted => self.accepted += 1,
            Answer::Duplicate => self.duplicate += 1,
            Answer::Stale => self.stale += 1,
            Answer::Future => self.future += 1,
            Answer::Dead => self.from_dead += 1,
            Answer::Unknown => self.unknown_agent += 1,
        }
        answer == Answer::Accepted
    }

    /// Commands that decoded but were not used.
    pub fn ignored(&self) -> u64 {
        self.stale
            + self.future
            + self.duplicate
            + self.from_dead
            + self.unknown_agent
            + self.wrong_key
            + self.id_mismatch
    }
}

/// A command that decoded and belongs to the agent whose key it came on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Received {
    pub agent: AgentId,
    /// The tick it answers.
    pub tick: u64,
    pub command: Command,
    /// Its hand-over ask, if it waits to be handed over.
    pub hand_over: Option<HandOverAsk>,
}

/// A change of an agent's liveliness token.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Liveness {
    Appeared(AgentId),
    Vanished(AgentId),
}

/// Decodes and checks what arrives; holds the counters.
#[derive(Clone, Debug)]
pub struct Inbox {
    keys: Keys,
    pub decode: DecodeCounters,
    pub commands: CommandCounters,
    /// Liveliness samples on keys that are not `alive/agent/<id>`.
    pub foreign_tokens: u64,
    seen: BTreeSet<AgentId>,
}

/// The world's command for a wire control.
pub fn world_command(control: &Control) -> Command {
    match *control {
        Control::Velocity { u } => Command::Velocity(u),
        Control::Unicycle { v, omega } => Command::Unicycle { v, omega },
    }
}

impl Inbox {
    pub fn new(keys: Keys) -> Self {
        Inbox {
            keys,
            decode: DecodeCounters::default(),
            commands: CommandCounters::default(),
            foreign_tokens: 0,
            seen: BTreeSet::new(),
        }
    }

    /// A payload received on `key`, tagged with the zenoh encoding
    /// `encoding` (e.g. `application/cbor;baton.Command/v1`). A schema that
    /// names another message is dropped as `wrong_schema`; an encoding
    /// without a schema is decoded anyway (e.g. a hand-written client).
    pub fn command(&mut self, key: &str, encoding: &str, payload: &[u8]) -> Option<Received> {
        let Some(Topic::AgentCmd(agent)) = self.keys.parse(key) else {
            self.commands.wrong_key += 1;
            return None;
        };
        let result = match encoding.split_once(';') {
            Some((_, schema)) if !schema.is_empty() => {
                wire::Command::check_schema(schema).and_then(|()| wire::Command::decode(payload))
            }
            _ => wire::Command::decode(payload),
        };
        self.decode.record(&result);
        let cmd = result.ok()?;
        if cmd.id != agent {
            self.commands.id_mismatch += 1;
            return None;
        }
        Some(Received {
            agent,
            tick: cmd.tick,
            command: world_command(&cmd.control),
            hand_over: cmd.hand_over,
        })
    }

    /// A liveliness sample on `key`; `appeared` is true for a token that
    /// is (still) there, false for one that went away.
    pub fn liveliness(&mut self, key: &str, appeared: bool) -> Option<Liveness> {
        let Some(Topic::Alive(Role::Agent, id)) = self.keys.parse(key) else {
            self.foreign_tokens += 1;
            return None;
        };
        let id = AgentId(id);
        if appeared {
            self.seen.insert(id);
            Some(Liveness::Appeared(id))
        } else {
            Some(Liveness::Vanished(id))
        }
    }

    /// Whether `agent`'s token has ever been seen.
    pub fn has_seen(&self, agent: AgentId) -> bool {
        self.seen.contains(&agent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::Vec2;

    fn inbox() -> Inbox {
        Inbox::new(Keys::new("t").unwrap())
    }

    fn cmd(id: u32, tick: u64) -> Vec<u8> {
        wire::Command {
            id: AgentId(id),
            tick,
            control: Control::Velocity {
                u: Vec2::new(0.1, 0.0),
            },
            ..wire::Command::default()
        }
        .encode()
    }

    #[test]
    fn good_command_is_received() {
        let mut i = inbox();
        let r = i
            .command(
                "baton/t/agent/2/cmd",
                "application/cbor;baton.Command/v1",
                &cmd(2, 7),
            )
            .unwrap();
        assert_eq!(r.agent, AgentId(2));
        assert_eq!(r.tick, 7);
        assert_eq!(r.command, Command::Velocity(Vec2::new(0.1, 0.0)));
        assert_eq!(i.decode.accepted(), 1);
    }

    #[test]
    fn garbage_wrong_schema_wrong_key_and_wrong_id_are_counted() {
        let mut i = inbox();
        assert!(
            i.command("baton/t/agent/2/cmd", "", b"\xff\x00garbage")
                .is_none()
        );
        assert_eq!(i.decode.malformed, 1);
        let tagged = "application/cbor;baton.Event/v1";
        assert!(
            i.command("baton/t/agent/2/cmd", tagged, &cmd(2, 0))
                .is_none()
        );
        assert_eq!(i.decode.wrong_schema, 1);
        assert!(i.command("baton/t/agent/2/state", "", &cmd(2, 0)).is_none());
        assert_eq!(i.commands.wrong_key, 1);
        assert!(i.command("baton/t/agent/3/cmd", "", &cmd(2, 0)).is_none());
        assert_eq!(i.commands.id_mismatch, 1);
        assert_eq!(i.decode.dropped(), 2);
    }

    #[test]
    fn liveliness_of_agents_only() {
        let mut i = inbox();
        assert_eq!(
            i.liveliness("baton/t/alive/agent/4", true),
            Some(Liveness::Appeared(AgentId(4)))
        );
        assert!(i.has_seen(AgentId(4)));
        assert_eq!(
            i.liveliness("baton/t/alive/agent/4", false),
            Some(Liveness::Vanished(AgentId(4)))
        );
        assert_eq!(i.liveliness("baton/t/alive/world/0", true), None);
        assert_eq!(i.foreign_tokens, 1);
    }

    #[test]
    fn answers_are_counted_by_outcome() {
        let mut c = CommandCounters::default();
        assert!(c.count(Answer::Accepted));
        for a in [
            Answer::Duplicate,
            Answer::Stale,
            Answer::Future,
            Answer::Dead,
            Answer::Unknown,
        ] {
            assert!(!c.count(a));
        }
        assert_eq!(c.accepted, 1);
        assert_eq!(c.ignored(), 5);
    }
}
