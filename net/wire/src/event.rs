//! [`Event`]: what happened, for logs, the viewer and the report.

use super::codec::{WireMessage, first_bad, vec2_finite};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::phase::Mode;
use serde::{Deserialize, Serialize};

/// One event, on `baton/S/events` (schema `baton.Event/v1`).
///
/// What a Python `cbor2.loads` user sees (`kind["type"]` says which):
///
/// ```text
/// {
///   "version": 1,
///   "time": 12.5,          # mission time, s
///   "agent": 3,            # who reports it
///   "kind": {"type": "phase_entered", "k": 2, "mode": "execute", "behavior": "rendezvous"}
///        or {"type": "detection", "what": "target", "position": [x, y]}
///        or {"type": "agent_lost", "id": 7}
///        or {"type": "note", "text": "..."}
/// }
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub version: u16,
    pub time: f64,
    pub agent: AgentId,
    pub kind: EventKind,
}

/// What an [`Event`] is about.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum EventKind {
    /// The agent entered phase (k, mode); `behavior` names behavior k.
    PhaseEntered {
        k: u32,
        mode: Mode,
        behavior: String,
    },
    /// A sensor saw something (`target`, `entrance`, `subject`, …).
    Detection { what: String, position: Vec2 },
    /// The reporter stopped hearing agent `id` (liveliness lost).
    AgentLost { id: AgentId },
    /// Free text.
    Note { text: String },
}

impl Default for EventKind {
    fn default() -> Self {
        EventKind::Note {
            text: String::new(),
        }
    }
}

impl Default for Event {
    fn default() -> Self {
        Event {
            version: Self::VERSION,
            time: 0.0,
            agent: AgentId(0),
            kind: EventKind::default(),
        }
    }
}

impl WireMessage for Event {
    const SCHEMA: &'static str = "baton.Event";
    const VERSION: u16 = 1;

    fn version(&self) -> u16 {
        self.version
    }

    fn non_finite_field(&self) -> Option<String> {
        let position_ok = match &self.kind {
            EventKind::Detection { position, .. } => vec2_finite(position),
            _ => true,
        };
        first_bad([
            ("time", self.time.is_finite()),
            ("kind.position", position_ok),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_round_trips() {
        for kind in [
            EventKind::PhaseEntered {
                k: 2,
                mode: Mode::Execute,
                behavior: "cyclic_pursuit".into(),
            },
            EventKind::Detection {
                what: "target".into(),
                position: Vec2::new(3.0, -1.5),
            },
            EventKind::AgentLost { id: AgentId(7) },
            EventKind::Note {
                text: "ünïcode ✓".into(),
            },
        ] {
            let e = Event {
                time: 12.5,
                agent: AgentId(3),
                kind,
                ..Event::default()
            };
            assert_eq!(Event::decode(&e.encode()).as_ref(), Ok(&e));
        }
    }

    #[test]
    fn kind_is_tagged_by_type() {
        let e = Event {
            kind: EventKind::AgentLost { id: AgentId(7) },
            ..Event::default()
        };
        let v: ciborium::Value = ciborium::from_reader(e.encode().as_slice()).unwrap();
        let kind = &v.as_map().unwrap()[3];
        assert_eq!(kind.0.as_text(), Some("kind"));
        let inner = kind.1.as_map().unwrap();
        assert_eq!(inner[0].0.as_text(), Some("type"));
        assert_eq!(inner[0].1.as_text(), Some("agent_lost"));
    }

    #[test]
    fn nan_detection_is_refused() {
        let e = Event {
            kind: EventKind::Detection {
                what: "subject".into(),
                position: Vec2::new(f64::NAN, 0.0),
            },
            ..Event::default()
        };
        let err = Event::decode(&e.encode()).unwrap_err();
        assert!(err.to_string().contains("kind.position"), "{err}");
    }
}
