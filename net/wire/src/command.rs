//! [`Command`]: what an agent asks the world (or its robot) to do.

use super::codec::{WireMessage, first_bad, first_out_of_range, vec2_finite};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::map::HandOverAsk;
use serde::{Deserialize, Serialize};

/// One agent's command for one tick, on `baton/S/agent/<id>/cmd`
/// (schema `baton.Command/v1`).
///
/// What a Python `cbor2.loads` user sees:
///
/// ```text
/// {
///   "version": 1,
///   "id": 3,
///   "tick": 120,        # the world tick this answers (lockstep clock)
///   "seq": 121,         # per-agent command counter
///   "control": {"type": "velocity", "u": [ux, uy]}            # m/s
///           or {"type": "unicycle", "v": 0.2, "omega": -0.5}  # m/s, rad/s
///   # only while waiting to be handed over (docs/design.md §6):
///   "hand_over": {"building": 1, "inward": True, "team_size": 4}
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Command {
    pub version: u16,
    pub id: AgentId,
    pub tick: u64,
    pub seq: u64,
    pub control: Control,
    /// Asks the world to hand this robot's team over between a building's
    /// door and its inset's (absent from the encoding when `None`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand_over: Option<HandOverAsk>,
}

/// The control input, for single-integrator or unicycle robots (the
/// latter after the near-identity diffeomorphism, docs/design.md §3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Control {
    /// Single integrator ẋ = u.
    Velocity { u: Vec2 },
    /// Unicycle: forward speed and turn rate.
    Unicycle { v: f64, omega: f64 },
}

impl Default for Control {
    fn default() -> Self {
        Control::Velocity { u: Vec2::zeros() }
    }
}

impl Default for Command {
    fn default() -> Self {
        Command {
            version: Self::VERSION,
            id: AgentId(0),
            tick: 0,
            seq: 0,
            control: Control::default(),
            hand_over: None,
        }
    }
}

impl WireMessage for Command {
    const SCHEMA: &'static str = "baton.Command";
    const VERSION: u16 = 1;

    fn version(&self) -> u16 {
        self.version
    }

    fn non_finite_field(&self) -> Option<String> {
        match &self.control {
            Control::Velocity { u } => first_bad([("control.u", vec2_finite(u))]),
            Control::Unicycle { v, omega } => first_bad([
                ("control.v", v.is_finite()),
                ("control.omega", omega.is_finite()),
            ]),
        }
    }

    fn out_of_range_field(&self) -> Option<(String, &'static str)> {
        use crate::codec::{MAX_SPEED, MAX_TURN_RATE, SPEED_LIMIT, TURN_LIMIT, vec2_within};
        match &self.control {
            Control::Velocity { u } => {
                first_out_of_range([("control.u", vec2_within(u, MAX_SPEED), SPEED_LIMIT)])
            }
            Control::Unicycle { v, omega } => first_out_of_range([
                ("control.v", v.abs() <= MAX_SPEED, SPEED_LIMIT),
                ("control.omega", omega.abs() <= MAX_TURN_RATE, TURN_LIMIT),
            ]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DecodeError, DropReason};
    use ciborium::cbor;

    #[test]
    fn both_controls_round_trip() {
        for control in [
            Control::Velocity {
                u: Vec2::new(0.1, -0.2),
            },
            Control::Unicycle {
                v: 0.2,
                omega: -1.5,
            },
        ] {
            let c = Command {
                id: AgentId(9),
                tick: 40,
                seq: 41,
                control,
                ..Command::default()
            };
            assert_eq!(Command::decode(&c.encode()), Ok(c));
        }
    }

    #[test]
    fn a_hand_over_ask_rides_along_and_is_absent_otherwise() {
        let ask = HandOverAsk {
            building: 2,
            inward: true,
            team_size: 4,
        };
        let c = Command {
            id: AgentId(3),
            hand_over: Some(ask),
            ..Command::default()
        };
        assert_eq!(Command::decode(&c.encode()), Ok(c));
        // As a Python client writes it.
        let mut bytes = Vec::new();
        let v = cbor!({
            "version" => 1, "id" => 3, "tick" => 0, "seq" => 0,
            "control" => {"type" => "velocity", "u" => [0.0, 0.0]},
            "hand_over" => {"building" => 2, "inward" => true, "team_size" => 4}
        })
        .unwrap();
        ciborium::into_writer(&v, &mut bytes).unwrap();
        assert_eq!(Command::decode(&bytes).unwrap().hand_over, Some(ask));
        // Without one, the encoding has no `hand_over` key: the bytes of a
        // command are what they were before asks existed.
        let plain = Command::default().encode();
        let value: ciborium::Value = ciborium::from_reader(&plain[..]).unwrap();
        let keys: Vec<String> = (value.as_map().unwrap().iter())
            .map(|(k, _)| k.as_text().unwrap().to_string())
            .collect();
        assert_eq!(keys, ["version", "id", "tick", "seq", "control"]);
    }

    #[test]
    fn nan_command_is_refused() {
        let c = Command {
            control: Control::Unicycle {
                v: 0.1,
                omega: f64::NAN,
            },
            ..Command::default()
        };
        let err = Command::decode(&c.encode()).unwrap_err();
        assert_eq!(err.reason(), DropReason::NonFinite);
        assert_eq!(
            err.to_string(),
            "baton.Command: field `control.omega` is not a finite number"
        );
    }

    #[test]
    fn unknown_control_type_names_the_field() {
        let mut bytes = Vec::new();
        let v = cbor!({
            "version" => 1, "id" => 1, "tick" => 0, "seq" => 0,
            "control" => {"type" => "teleport", "to" => [0.0, 0.0]}
        })
        .unwrap();
        ciborium::into_writer(&v, &mut bytes).unwrap();
        match Command::decode(&bytes).unwrap_err() {
            DecodeError::WrongShape {
                schema,
                field,
                detail,
            } => {
                assert_eq!(schema, "baton.Command");
                assert_eq!(field.as_deref(), Some("control"));
                assert!(detail.contains("teleport"), "{detail}");
            }
            other => panic!("{other:?}"),
        }
    }
}
