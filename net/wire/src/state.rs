//! [`AgentState`]: what an agent shares with its neighbours every tick.

use super::codec::{
    WireMessage, first_bad, first_bad_item, first_out_of_range, pose_finite, vec2_finite,
};
use mission_kit::facts::{Fact, FactValue, Facts};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::phase::{Mode, Phase};
use mission_kit::pose::Pose;
use serde::{Deserialize, Serialize};

/// The shared state of one agent, on `baton/S/agent/<id>/state`
/// (schema `baton.AgentState/v1`).
///
/// What a Python `cbor2.loads` user sees (floats are CBOR floats; a Python
/// sender must write `1.0`, not `1`):
///
/// ```text
/// {
///   "version": 1,
///   "id": 3,                      # agent id
///   "seq": 120,                   # per-agent publish counter, +1 per message
///   "time": 1.2,                  # mission time, s
///   "pose": {"position": [x, y], "heading": theta},   # m, rad
///   "velocity": [ux, uy],         # the safe command u, m/s
///   "phase": {"k": 2, "mode": "execute"},  # or "assemble"
///   "consensus": 0.83,            # sigma while executing, eta while assembling
///   "facts": {"target": {"value": {"name": "north"},  # gossiped facts
///             "learned_at": 40.2, "by": 6, "tracking": false}},  # (may be absent)
///   "relayed": [                  # multi-hop gossip (may be absent)
///     {"id": 5, "position": [x, y], "velocity": [vx, vy],
///      "time_measured": 1.1, "hops": 2}
///   ]
/// }
/// ```
///
/// `phase` + `consensus` is `agent::consensus::ConsensusValue`: one value
/// tagged with the phase it belongs to (Algorithm 1 shares σᵢ while
/// executing and ηᵢ while assembling, never both).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentState {
    pub version: u16,
    pub id: AgentId,
    pub seq: u64,
    pub time: f64,
    pub pose: Pose,
    pub velocity: Vec2,
    pub phase: Phase,
    pub consensus: f64,
    /// What the agent knows (its detections and gossip), merged by every
    /// receiver with `Facts::merge`.
    #[serde(default)]
    pub facts: Facts,
    #[serde(default)]
    pub relayed: Vec<RelayedEstimate>,
}

/// Where another agent was, as known to the sender (mirrors
/// `agent::radio::Sighting`, with `measured_at` named `time_measured`).
/// The sender's own entry has `hops: 0`; a receiver adds one hop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RelayedEstimate {
    pub id: AgentId,
    pub position: Vec2,
    /// The last known velocity, for bounded extrapolation (m/s).
    pub velocity: Vec2,
    /// Mission time when the position was measured (s).
    pub time_measured: f64,
    /// Radio hops between the agent and the sender.
    pub hops: u32,
}

fn fact_finite(f: &Fact) -> bool {
    f.learned_at.is_finite()
        && match &f.value {
            FactValue::Number(x) => x.is_finite(),
            FactValue::Point(p) => p.iter().all(|x| x.is_finite()),
            FactValue::Flag(_) | FactValue::Name(_) => true,
        }
}

impl AgentState {
    /// σᵢ, if the agent is executing.
    pub fn sigma(&self) -> Option<f64> {
        (self.phase.mode == Mode::Execute).then_some(self.consensus)
    }

    /// ηᵢ, if the agent is assembling.
    pub fn eta(&self) -> Option<f64> {
        (self.phase.mode == Mode::Assemble).then_some(self.consensus)
    }
}

impl Default for AgentState {
    fn default() -> Self {
        AgentState {
            version: Self::VERSION,
            id: AgentId(0),
            seq: 0,
            time: 0.0,
            pose: Pose::new(0.0, 0.0, 0.0),
            velocity: Vec2::zeros(),
            phase: Phase::default(),
            consensus: 0.0,
            facts: Facts::new(),
            relayed: Vec::new(),
        }
    }
}

impl WireMessage for AgentState {
    const SCHEMA: &'static str = "baton.AgentState";
    const VERSION: u16 = 1;

    fn version(&self) -> u16 {
        self.version
    }

    fn non_finite_field(&self) -> Option<String> {
        first_bad([
            ("time", self.time.is_finite()),
            ("pose", pose_finite(&self.pose)),
            ("velocity", vec2_finite(&self.velocity)),
            ("consensus", self.consensus.is_finite()),
            ("facts", self.facts.iter().all(|(_, f)| fact_finite(f))),
        ])
        .or_else(|| {
            first_bad_item("relayed", &self.relayed, |r| {
                if !vec2_finite(&r.position) {
                    Some("position")
                } else if !vec2_finite(&r.velocity) {
                    Some("velocity")
                } else if !r.time_measured.is_finite() {
                    Some("time_measured")
                } else {
                    None
                }
            })
        })
    }

    fn out_of_range_field(&self) -> Option<(String, &'static str)> {
        use crate::codec::{
            COORDINATE_LIMIT, MAX_COORDINATE, MAX_SPEED, SPEED_LIMIT, TIME_LIMIT, time_within,
            vec2_within,
        };
        first_out_of_range([
            ("time", time_within(self.time), TIME_LIMIT),
            (
                "pose",
                vec2_within(&self.pose.position, MAX_COORDINATE),
                COORDINATE_LIMIT,
            ),
            (
                "velocity",
                vec2_within(&self.velocity, MAX_SPEED),
                SPEED_LIMIT,
            ),
        ])
        .or_else(|| {
            self.relayed.iter().enumerate().find_map(|(i, r)| {
                let (field, limit) = if !vec2_within(&r.position, MAX_COORDINATE) {
                    ("position", COORDINATE_LIMIT)
                } else if !vec2_within(&r.velocity, MAX_SPEED) {
                    ("velocity", SPEED_LIMIT)
                } else if !time_within(r.time_measured) {
                    ("time_measured", TIME_LIMIT)
                } else {
                    return None;
                };
                Some((format!("relayed[{i}].{field}"), limit))
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DecodeError;
    use ciborium::Value;

    fn small() -> AgentState {
        AgentState {
            id: AgentId(3),
            seq: 7,
            time: 0.5,
            pose: Pose::new(1.0, -2.0, 0.25),
            velocity: Vec2::new(0.1, 0.0),
            phase: Phase::new(1, Mode::Execute),
            consensus: 0.75,
            facts: {
                let mut f = Facts::new();
                f.learn(
                    "target",
                    Fact {
                        value: FactValue::Name("b3".into()),
                        learned_at: 0.25,
                        by: AgentId(3),
                        tracking: false,
                    },
                );
                f
            },
            relayed: vec![RelayedEstimate {
                id: AgentId(5),
                position: Vec2::new(4.0, 4.0),
                velocity: Vec2::new(0.0, 0.1),
                time_measured: 0.25,
                hops: 2,
            }],
            ..AgentState::default()
        }
    }

    fn text_keys(v: &Value) -> Vec<&str> {
        v.as_map()
            .expect("a CBOR map")
            .iter()
            .map(|(k, _)| k.as_text().expect("a string key"))
            .collect()
    }

    #[test]
    fn encodes_as_maps_with_string_keys() {
        let bytes = small().encode();
        let v: Value = ciborium::from_reader(bytes.as_slice()).unwrap();
        let keys = text_keys(&v);
        assert_eq!(
            keys,
            [
                "version",
                "id",
                "seq",
                "time",
                "pose",
                "velocity",
                "phase",
                "consensus",
                "facts",
                "relayed"
            ]
        );
        let get =
            |name: &str| &v.as_map().unwrap()[keys.iter().position(|k| *k == name).unwrap()].1;
        assert_eq!(get("version"), &Value::Integer(1.into()));
        assert_eq!(get("id"), &Value::Integer(3.into()));
        assert_eq!(text_keys(get("pose")), ["position", "heading"]);
        assert_eq!(text_keys(get("phase")), ["k", "mode"]);
        assert_eq!(
            get("phase").as_map().unwrap()[1].1,
            Value::Text("execute".into())
        );
        assert_eq!(text_keys(get("facts")), ["target"]);
        let relayed = get("relayed").as_array().unwrap();
        assert_eq!(
            text_keys(&relayed[0]),
            ["id", "position", "velocity", "time_measured", "hops"]
        );
        assert_eq!(get("velocity").as_array().unwrap().len(), 2);
    }

    #[test]
    fn round_trips_and_reads_sigma_or_eta() {
        let s = small();
        let back = AgentState::decode(&s.encode()).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.sigma(), Some(0.75));
        assert_eq!(back.eta(), None);
        assert_eq!(AgentState::schema_string(), "baton.AgentState/v1");
    }

    #[test]
    fn facts_and_relayed_may_be_absent() {
        let mut v: Value = ciborium::from_reader(small().encode().as_slice()).unwrap();
        v.as_map_mut()
            .unwrap()
            .retain(|(k, _)| !matches!(k.as_text(), Some("facts" | "relayed")));
        let mut bytes = Vec::new();
        ciborium::into_writer(&v, &mut bytes).unwrap();
        let back = AgentState::decode(&bytes).unwrap();
        assert!(back.facts.is_empty() && back.relayed.is_empty());
    }

    #[test]
    fn non_finite_floats_are_named() {
        let mut s = small();
        s.pose.position.x = f64::NAN;
        let err = AgentState::decode(&s.encode()).unwrap_err();
        assert_eq!(
            err,
            DecodeError::NonFinite {
                schema: "baton.AgentState",
                field: "pose".into()
            }
        );
        assert!(err.to_string().contains("baton.AgentState") && err.to_string().contains("pose"));
        let mut s = small();
        s.relayed[0].time_measured = f64::INFINITY;
        let err = AgentState::decode(&s.encode()).unwrap_err();
        assert!(
            err.to_string().contains("relayed[0].time_measured"),
            "{err}"
        );
        let mut s = small();
        s.velocity.y = f64::NEG_INFINITY;
        assert!(s.check().is_err());
    }
}
