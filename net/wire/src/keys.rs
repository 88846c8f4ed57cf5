//! Zenoh key expressions of one swarm (docs/design.md §5).
//!
//! Every key lives under `baton/<swarm>/`, so several swarms can share one
//! zenoh network without hearing each other:
//!
//! | key                              | payload                    |
//! |----------------------------------|----------------------------|
//! | `baton/S/agent/<id>/state`       | [`AgentState`]             |
//! | `baton/S/agent/<id>/cmd`         | [`Command`] (to the world) |
//! | `baton/S/agent/<id>/telemetry`   | [`Telemetry`]              |
//! | `baton/S/world/tick`             | [`WorldTick`]              |
//! | `baton/S/events`                 | [`Event`]                  |
//! | `baton/S/alive/<role>/<id>[/<key>]` | liveliness token, no payload |
//! | `baton/S/ready/<role>/<id>`      | liveliness token, no payload |
//! | `baton/S/plan`                   | queryable: [`PlanOffer`] for a [`PlanAsk`] |
//!
//! `alive` says a part is there; `ready` says it is ready for the first
//! tick. A world's or agent host's `alive` token ends in its session's
//! public key (64 hex digits, see `net::trust`), which its messages are
//! tagged with (an agent sees every agent's `alive` token; a viz bridge hears the
//! world and every agent). The world waits for the `ready` tokens.
//!
//! `<id>` is the decimal agent id (`7`, never `07`). Key strings are built
//! here and only here; a key heard from the network is parsed back with
//! [`Keys::parse`], which answers `None` for anything that is not one of the
//! keys above (it never panics).
//!
//! [`AgentState`]: super::AgentState
//! [`Command`]: super::Command
//! [`Telemetry`]: super::Telemetry
//! [`WorldTick`]: super::WorldTick
//! [`Event`]: super::Event
//! [`PlanOffer`]: super::PlanOffer
//! [`PlanAsk`]: super::PlanAsk

use mission_kit::ids::AgentId;
use std::fmt;

/// The first chunk of every Baton key.
pub const ROOT: &str = "baton";

/// Characters a swarm name may not contain: `/` separates chunks, `*` and
/// `$` are zenoh wildcards, `#` and `?` are reserved by zenoh.
pub const FORBIDDEN_CHARS: [char; 5] = ['/', '*', '$', '#', '?'];

/// Why a swarm name was refused. One variant per rule, so a CLI can say
/// exactly what to change.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error("swarm name is empty")]
    EmptySwarm,
    #[error(
        "swarm name {name:?} contains {found:?}, which zenoh key expressions reserve \
         (a swarm name is one key chunk: no '/', '*', '$', '#' or '?')"
    )]
    ForbiddenChar { name: String, found: char },
}

/// What a process announces with its liveliness token.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Role {
    Agent,
    World,
    Viz,
}

impl Role {
    pub const ALL: [Role; 3] = [Role::Agent, Role::World, Role::Viz];

    /// The key chunk: `agent`, `world` or `viz`.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Agent => "agent",
            Role::World => "world",
            Role::Viz => "viz",
        }
    }

    /// The role named by a key chunk.
    pub fn from_chunk(chunk: &str) -> Option<Role> {
        Role::ALL.into_iter().find(|r| r.as_str() == chunk)
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a concrete key is, as told by [`Keys::parse`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Topic {
    AgentState(AgentId),
    AgentCmd(AgentId),
    AgentTelemetry(AgentId),
    WorldTick,
    Events,
    /// A liveliness token: the role and the process's id within the role
    /// (the agent id for agents).
    Alive(Role, u32),
    /// A ready token (see the module docs).
    Ready(Role, u32),
    /// The world's plan (a queryable).
    Plan,
}

impl Topic {
    /// The agent a per-agent key belongs to (`alive/agent/<id>` included).
    pub fn agent(&self) -> Option<AgentId> {
        match *self {
            Topic::AgentState(id) | Topic::AgentCmd(id) | Topic::AgentTelemetry(id) => Some(id),
            Topic::Alive(Role::Agent, id) => Some(AgentId(id)),
            _ => None,
        }
    }
}

/// The key expressions of one swarm, built from a validated swarm name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Keys {
    swarm: String,
    /// `baton/<swarm>`, the prefix of every key.
    prefix: String,
}

impl Keys {
    /// Keys for swarm `swarm`, which must be one non-empty key chunk.
    pub fn new(swarm: &str) -> Result<Keys, KeyError> {
        validate_swarm(swarm)?;
        Ok(Keys {
            swarm: swarm.to_owned(),
            prefix: format!("{ROOT}/{swarm}"),
        })
    }

    /// The keys of every swarm at once: each key here is a key
    /// expression with `*` for the swarm chunk (`baton/*/agent/3/cmd`),
    /// for rules that hold in any swarm (access control). Its
    /// [`Keys::parse`] answers `None` for every concrete key.
    pub fn any_swarm() -> Keys {
        Keys {
            swarm: "*".to_owned(),
            prefix: format!("{ROOT}/*"),
        }
    }

    pub fn swarm(&self) -> &str {
        &self.swarm
    }

    /// `baton/S/agent/<id>/state`
    pub fn agent_state(&self, id: AgentId) -> String {
        self.agent_key(id, "state")
    }

    /// `baton/S/agent/<id>/cmd`
    pub fn agent_cmd(&self, id: AgentId) -> String {
        self.agent_key(id, "cmd")
    }

    /// `baton/S/agent/<id>/telemetry`
    pub fn agent_telemetry(&self, id: AgentId) -> String {
        self.agent_key(id, "telemetry")
    }

    /// `baton/S/world/tick`
    pub fn world_tick(&self) -> String {
        format!("{}/world/tick", self.prefix)
    }

    /// `baton/S/world/**`: everything the world publishes.
    pub fn all_world(&self) -> String {
        format!("{}/world/**", self.prefix)
    }

    /// `baton/S/events`
    pub fn events(&self) -> String {
        format!("{}/events", self.prefix)
    }

    /// `baton/S/alive/<role>/<id>`
    pub fn alive(&self, role: Role, id: u32) -> String {
        format!("{}/alive/{role}/{id}", self.prefix)
    }

    /// `baton/S/alive/<role>/<id>/<key>`: the token of a part whose
    /// session's public key is `public_key` (written in lowercase hex).
    pub fn alive_with_key(&self, role: Role, id: u32, public_key: &[u8; 32]) -> String {
        let hex: String = public_key.iter().map(|b| format!("{b:02x}")).collect();
        format!("{}/alive/{role}/{id}/{hex}", self.prefix)
    }

    /// `baton/S/alive/<role>/<id>/**`: one part's token, with or without
    /// a key (access control grants it).
    pub fn alive_of(&self, role: Role, id: u32) -> String {
        format!("{}/alive/{role}/{id}/**", self.prefix)
    }

    /// The public key a concrete `alive` token ends in, if it has one.
    pub fn alive_public_key(&self, key: &str) -> Option<[u8; 32]> {
        let rest = key.strip_prefix(self.prefix.as_str())?.strip_prefix('/')?;
        match rest.split('/').collect::<Vec<_>>().as_slice() {
            ["alive", role, id, hex] => {
                Role::from_chunk(role)?;
                parse_id(id)?;
                parse_public_key(hex)
            }
            _ => None,
        }
    }

    /// `baton/S/agent/*/state`: every agent's shared state.
    pub fn all_agent_states(&self) -> String {
        format!("{}/agent/*/state", self.prefix)
    }

    /// `baton/S/agent/*/cmd`: every agent's command (the world listens).
    pub fn all_agent_cmds(&self) -> String {
        format!("{}/agent/*/cmd", self.prefix)
    }

    /// `baton/S/agent/*/telemetry`
    pub fn all_agent_telemetry(&self) -> String {
        format!("{}/agent/*/telemetry", self.prefix)
    }

    /// `baton/S/plan`: the world's plan, answered by its queryable.
    pub fn plan(&self) -> String {
        format!("{}/plan", self.prefix)
    }

    /// `baton/*/plan`: the plan of every swarm on the network (a part that
    /// knows no swarm name asks this; [`Keys::swarm_of_plan`] reads the
    /// answers' keys).
    pub fn any_plan() -> String {
        format!("{ROOT}/*/plan")
    }

    /// The swarm a concrete `baton/<swarm>/plan` key belongs to.
    pub fn swarm_of_plan(key: &str) -> Option<Keys> {
        let swarm = key
            .strip_prefix(ROOT)?
            .strip_prefix('/')?
            .strip_suffix("/plan")?;
        Keys::new(swarm).ok()
    }

    /// `baton/S/alive/<role>/**`: liveliness of one role (tokens with and
    /// without a key).
    pub fn alive_of_role(&self, role: Role) -> String {
        format!("{}/alive/{role}/**", self.prefix)
    }

    /// `baton/S/ready/<role>/<id>`
    pub fn ready(&self, role: Role, id: u32) -> String {
        format!("{}/ready/{role}/{id}", self.prefix)
    }

    /// `baton/S/ready/<role>/*`
    pub fn ready_of_role(&self, role: Role) -> String {
        format!("{}/ready/{role}/*", self.prefix)
    }

    /// `baton/S/alive/**`: liveliness of everyone.
    pub fn all_alive(&self) -> String {
        format!("{}/alive/**", self.prefix)
    }

    /// `baton/S/**`: everything of this swarm (recorders, bridges).
    pub fn everything(&self) -> String {
        format!("{}/**", self.prefix)
    }

    /// What a concrete key of this swarm is; `None` for keys of other
    /// swarms, wildcards, non-canonical ids (`07`, `+7`) and any garbage.
    pub fn parse(&self, key: &str) -> Option<Topic> {
        let rest = key.strip_prefix(self.prefix.as_str())?.strip_prefix('/')?;
        let chunks: Vec<&str> = rest.split('/').collect();
        match chunks.as_slice() {
            ["agent", id, topic] => {
                let id = AgentId(parse_id(id)?);
                match *topic {
                    "state" => Some(Topic::AgentState(id)),
                    "cmd" => Some(Topic::AgentCmd(id)),
                    "telemetry" => Some(Topic::AgentTelemetry(id)),
                    _ => None,
                }
            }
            ["world", "tick"] => Some(Topic::WorldTick),
            ["events"] => Some(Topic::Events),
            ["plan"] => Some(Topic::Plan),
            ["alive", role, id] => Some(Topic::Alive(Role::from_chunk(role)?, parse_id(id)?)),
            ["alive", role, id, hex] if parse_public_key(hex).is_some() => {
                Some(Topic::Alive(Role::from_chunk(role)?, parse_id(id)?))
            }
            ["ready", role, id] => Some(Topic::Ready(Role::from_chunk(role)?, parse_id(id)?)),
            _ => None,
        }
    }

    /// The agent a concrete key belongs to, if it is a per-agent key.
    pub fn agent_of(&self, key: &str) -> Option<AgentId> {
        self.parse(key)?.agent()
    }

    fn agent_key(&self, id: AgentId, topic: &str) -> String {
        format!("{}/agent/{}/{topic}", self.prefix, id.0)
    }
}

fn validate_swarm(name: &str) -> Result<(), KeyError> {
    if name.is_empty() {
        return Err(KeyError::EmptySwarm);
    }
    match name.chars().find(|c| FORBIDDEN_CHARS.contains(c)) {
        Some(found) => Err(KeyError::ForbiddenChar {
            name: name.to_owned(),
            found,
        }),
        None => Ok(()),
    }
}

/// A decimal id in canonical form: digits only, no leading zero, fits u32.
fn parse_id(chunk: &str) -> Option<u32> {
    let canonical = !chunk.is_empty()
        && chunk.bytes().all(|b| b.is_ascii_digit())
        && (chunk == "0" || !chunk.starts_with('0'));
    if canonical { chunk.parse().ok() } else { None }
}

/// 32 bytes written as 64 lowercase hex digits.
fn parse_public_key(chunk: &str) -> Option<[u8; 32]> {
    let bytes = chunk.as_bytes();
    if bytes.len() != 64 || !bytes.iter().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f')) {
        return None;
    }
    let mut key = [0u8; 32];
    for (i, pair) in bytes.chunks(2).enumerate() {
        let text = std::str::from_utf8(pair).ok()?;
        key[i] = u8::from_str_radix(text, 16).ok()?;
    }
    Some(key)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys() -> Keys {
        Keys::new("demo").unwrap()
    }

    #[test]
    fn builds_the_design_keys() {
        let k = keys();
        let id = AgentId(7);
        assert_eq!(k.agent_state(id), "baton/demo/agent/7/state");
        assert_eq!(k.agent_cmd(id), "baton/demo/agent/7/cmd");
        assert_eq!(k.agent_telemetry(id), "baton/demo/agent/7/telemetry");
        assert_eq!(k.world_tick(), "baton/demo/world/tick");
        assert_eq!(k.events(), "baton/demo/events");
        assert_eq!(k.alive(Role::Agent, 7), "baton/demo/alive/agent/7");
        assert_eq!(k.alive(Role::World, 0), "baton/demo/alive/world/0");
        assert_eq!(k.all_agent_states(), "baton/demo/agent/*/state");
        assert_eq!(k.all_agent_cmds(), "baton/demo/agent/*/cmd");
        assert_eq!(k.all_agent_telemetry(), "baton/demo/agent/*/telemetry");
        assert_eq!(k.alive_of_role(Role::Viz), "baton/demo/alive/viz/**");
        assert_eq!(k.alive_of(Role::Agent, 3), "baton/demo/alive/agent/3/**");
        assert_eq!(k.all_alive(), "baton/demo/alive/**");
        assert_eq!(k.everything(), "baton/demo/**");
        assert_eq!(k.ready(Role::Agent, 3), "baton/demo/ready/agent/3");
        assert_eq!(k.ready_of_role(Role::Viz), "baton/demo/ready/viz/*");
        assert_eq!(k.swarm(), "demo");
        assert_eq!(k.plan(), "baton/demo/plan");
        assert_eq!(k.parse(&k.plan()), Some(Topic::Plan));
        assert_eq!(Keys::any_plan(), "baton/*/plan");
        assert_eq!(Keys::swarm_of_plan("baton/demo/plan"), Some(k.clone()));
        assert_eq!(Keys::swarm_of_plan("baton/a/b/plan"), None);
        assert_eq!(Keys::swarm_of_plan("baton/demo/plans"), None);
    }

    #[test]
    fn alive_tokens_carry_a_public_key() {
        let k = keys();
        let mut public = [0u8; 32];
        public[0] = 0xab;
        public[31] = 0x07;
        let token = k.alive_with_key(Role::Agent, 3, &public);
        assert_eq!(token.len(), "baton/demo/alive/agent/3/".len() + 64);
        assert_eq!(k.parse(&token), Some(Topic::Alive(Role::Agent, 3)));
        assert_eq!(k.alive_public_key(&token), Some(public));
        assert_eq!(k.alive_public_key(&k.alive(Role::Agent, 3)), None);
        let upper = token
            .to_uppercase()
            .replace("BATON/DEMO/ALIVE/AGENT", "baton/demo/alive/agent");
        assert_eq!(k.parse(&upper), None, "hex is lowercase only");
        assert_eq!(k.parse(&token[..token.len() - 1]), None, "63 digits");
        assert_eq!(k.parse(&format!("{token}/x")), None);
    }

    #[test]
    fn parses_what_it_builds() {
        let k = keys();
        for id in [0, 1, 42, u32::MAX].map(AgentId) {
            assert_eq!(k.parse(&k.agent_state(id)), Some(Topic::AgentState(id)));
            assert_eq!(k.parse(&k.agent_cmd(id)), Some(Topic::AgentCmd(id)));
            assert_eq!(
                k.parse(&k.agent_telemetry(id)),
                Some(Topic::AgentTelemetry(id))
            );
            assert_eq!(k.agent_of(&k.agent_state(id)), Some(id));
            for role in Role::ALL {
                assert_eq!(
                    k.parse(&k.ready(role, id.0)),
                    Some(Topic::Ready(role, id.0))
                );
                assert_eq!(
                    k.parse(&k.alive(role, id.0)),
                    Some(Topic::Alive(role, id.0))
                );
            }
            assert_eq!(k.agent_of(&k.alive(Role::Agent, id.0)), Some(id));
            assert_eq!(k.agent_of(&k.alive(Role::World, id.0)), None);
        }
        assert_eq!(k.parse(&k.world_tick()), Some(Topic::WorldTick));
        assert_eq!(k.parse(&k.events()), Some(Topic::Events));
        assert_eq!(k.agent_of(&k.events()), None);
    }

    #[test]
    fn garbage_keys_parse_to_none() {
        let k = keys();
        for bad in [
            "",
            "baton",
            "baton/demo",
            "baton/demo/",
            "baton/demox/agent/1/state",
            "baton/other/agent/1/state",
            "baton/demo/agent/1",
            "baton/demo/agent//state",
            "baton/demo/agent/*/state",
            "baton/demo/agent/01/state",
            "baton/demo/agent/+1/state",
            "baton/demo/agent/-1/state",
            "baton/demo/agent/4294967296/state",
            "baton/demo/agent/1/state/extra",
            "baton/demo/agent/1/pose",
            "baton/demo/agent/١/state",
            "baton/demo/world/tock",
            "baton/demo/events/1",
            "baton/demo/alive/robot/1",
            "baton/demo/alive/agent",
            "baton/demo/alive/agent/x",
            "/baton/demo/events",
        ] {
            assert_eq!(k.parse(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn bad_swarm_names_are_refused_with_the_reason() {
        assert_eq!(Keys::new(""), Err(KeyError::EmptySwarm));
        for (name, c) in [
            ("a/b", '/'),
            ("*", '*'),
            ("x$", '$'),
            ("#1", '#'),
            ("q?", '?'),
        ] {
            let err = Keys::new(name).unwrap_err();
            assert_eq!(
                err,
                KeyError::ForbiddenChar {
                    name: name.into(),
                    found: c
                }
            );
            let msg = err.to_string();
            assert!(msg.contains(name) && msg.contains(c), "{msg}");
        }
        assert!(Keys::new("lab-2_robots.v1").is_ok());
    }
}
