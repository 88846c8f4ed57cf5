//! [`Telemetry`]: per-step numbers of an agent's safety filter.

use super::codec::{WireMessage, first_bad, vec2_finite};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use serde::{Deserialize, Serialize};

/// The filter statuses a [`Telemetry::status`] can hold (mirrors
/// `agent::safety::FilterStatus`).
pub const FILTER_STATUSES: [&str; 3] = ["exact", "relaxed", "braked"];

/// What one agent's step did, on `baton/S/agent/<id>/telemetry`
/// (schema `baton.Telemetry/v1`). Mirrors `agent::brain::StepTelemetry`
/// plus the filter's running counters.
///
/// What a Python `cbor2.loads` user sees:
///
/// ```text
/// {
///   "version": 1,
///   "id": 3,
///   "tick": 120,
///   "rows": 14,                   # constraint rows built
///   "active": ["connectivity:5", "wall:12", "input_bound"],  # tight rows
///   "solve_ns": 5100,             # time in the QP solvers
///   "status": "relaxed",          # "exact" | "relaxed" | "braked"
///   "max_slack": 0.02,            # largest slack (0.0 unless relaxed)
///   "relaxed": 4, "braked": 0,    # steps relaxed / braked since start
///   "nominal": [ux, uy],          # the behavior's u-hat, m/s
///   "unheard_required": [7],      # required neighbours not heard (may be absent)
///   "cell": [[[x, y], ...], ...] or None  # Voronoi cell as closed rings
///                                       # (parts and holes), when the
///                                       # behavior has one
/// }
/// ```
///
/// Row kinds are `connectivity:<peer>`, `collision:<peer>`,
/// `ellipse:<index>`, `wall:<index>` and `input_bound` (mirroring
/// `agent::constraints::RowKind`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Telemetry {
    pub version: u16,
    pub id: AgentId,
    pub tick: u64,
    pub rows: u32,
    pub active: Vec<String>,
    pub solve_ns: u64,
    pub status: String,
    pub max_slack: f64,
    pub relaxed: u64,
    pub braked: u64,
    pub nominal: Vec2,
    #[serde(default)]
    pub unheard_required: Vec<AgentId>,
    /// The running behavior's cell of this agent (`Behavior::cell`):
    /// closed rings, each ring's last point joining its first.
    #[serde(default)]
    pub cell: Option<Vec<Vec<Vec2>>>,
}

impl Default for Telemetry {
    fn default() -> Self {
        Telemetry {
            version: Self::VERSION,
            id: AgentId(0),
            tick: 0,
            rows: 0,
            active: Vec::new(),
            solve_ns: 0,
            status: FILTER_STATUSES[0].to_owned(),
            max_slack: 0.0,
            relaxed: 0,
            braked: 0,
            nominal: Vec2::zeros(),
            unheard_required: Vec::new(),
            cell: None,
        }
    }
}

impl WireMessage for Telemetry {
    const SCHEMA: &'static str = "baton.Telemetry";
    const VERSION: u16 = 1;

    fn version(&self) -> u16 {
        self.version
    }

    fn non_finite_field(&self) -> Option<String> {
        let cell = self.cell.as_deref().unwrap_or_default();
        first_bad([
            ("max_slack", self.max_slack.is_finite()),
            ("nominal", vec2_finite(&self.nominal)),
        ])
        .or_else(|| {
            cell.iter().enumerate().find_map(|(r, ring)| {
                let i = ring.iter().position(|p| !vec2_finite(p))?;
                Some(format!("cell[{r}][{i}]"))
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_with_and_without_cell() {
        let mut t = Telemetry {
            id: AgentId(2),
            tick: 99,
            rows: 11,
            active: vec!["connectivity:5".into(), "input_bound".into()],
            solve_ns: 4_200,
            status: "relaxed".into(),
            max_slack: 0.125,
            relaxed: 3,
            braked: 1,
            nominal: Vec2::new(0.3, -0.1),
            unheard_required: vec![AgentId(7)],
            ..Telemetry::default()
        };
        assert_eq!(Telemetry::decode(&t.encode()).as_ref(), Ok(&t));
        t.cell = Some(vec![
            vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
            ],
            vec![
                Vec2::new(0.1, 0.1),
                Vec2::new(0.2, 0.1),
                Vec2::new(0.1, 0.2),
            ],
        ]);
        assert_eq!(Telemetry::decode(&t.encode()).as_ref(), Ok(&t));
        t.cell.as_mut().unwrap()[1][2].y = f64::NAN;
        let err = Telemetry::decode(&t.encode()).unwrap_err();
        assert!(err.to_string().contains("`cell[1][2]`"), "{err}");
    }
}
