//! Conversions between the brain's types and the wire messages.
//!
//! The phase needs none (the brain and the wire share `mission_kit::Phase`).
//! Sightings and relayed estimates are one record under two names, so
//! their conversions are total both ways.

use crate::brain::StepTelemetry;
use crate::consensus::ConsensusValue;
use crate::constraints::RowKind;
use crate::radio::Sighting;
use crate::safety::{FilterCounters, FilterStatus};
use mission_kit::AgentId;
use wire::{AgentState, RelayedEstimate, Telemetry};

impl From<Sighting> for RelayedEstimate {
    fn from(s: Sighting) -> Self {
        RelayedEstimate {
            id: s.id,
            position: s.position,
            velocity: s.velocity,
            time_measured: s.measured_at,
            hops: s.hops,
        }
    }
}

impl From<RelayedEstimate> for Sighting {
    fn from(r: RelayedEstimate) -> Self {
        Sighting {
            id: r.id,
            position: r.position,
            velocity: r.velocity,
            measured_at: r.time_measured,
            hops: r.hops,
        }
    }
}

/// The consensus value a neighbour's shared state carries.
pub fn consensus_of(state: &AgentState) -> ConsensusValue {
    ConsensusValue {
        phase: state.phase,
        value: state.consensus,
    }
}

/// A row kind as telemetry names it: `connectivity:3`, `wall:0`, ….
pub fn row_kind_name(kind: &RowKind) -> String {
    match kind {
        RowKind::Connectivity { peer } => format!("connectivity:{}", peer.0),
        RowKind::Collision { peer } => format!("collision:{}", peer.0),
        RowKind::Ellipse { index } => format!("ellipse:{index}"),
        RowKind::Wall { index } => format!("wall:{index}"),
        RowKind::Near { index } => format!("near:{index}"),
        RowKind::Away { index } => format!("away:{index}"),
        RowKind::Sight { peer, wall } => format!("sight:{}:{wall}", peer.0),
        RowKind::InputBound => "input_bound".to_owned(),
    }
}

/// The telemetry message of one step of agent `id` at `tick`.
pub fn telemetry_of(
    id: AgentId,
    tick: u64,
    step: &StepTelemetry,
    counters: &FilterCounters,
) -> Telemetry {
    let (status, max_slack) = match step.status {
        FilterStatus::Exact => ("exact", 0.0),
        FilterStatus::Relaxed { max_slack } => ("relaxed", max_slack),
        FilterStatus::Braked => ("braked", 0.0),
    };
    Telemetry {
        id,
        tick,
        rows: u32::try_from(step.rows).unwrap_or(u32::MAX),
        active: step.active.iter().map(row_kind_name).collect(),
        solve_ns: step.solve_ns,
        status: status.to_owned(),
        max_slack: if max_slack.is_finite() {
            max_slack
        } else {
            0.0
        },
        relaxed: counters.relaxed,
        braked: counters.braked,
        nominal: step.nominal,
        unheard_required: step.unheard_required.clone(),
        cell: step.cell.clone(),
        ..Telemetry::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::Vec2;

    #[test]
    fn sightings_round_trip() {
        let s = Sighting {
            id: AgentId(4),
            position: Vec2::new(1.0, 2.0),
            velocity: Vec2::new(-0.1, 0.0),
            measured_at: 3.5,
            hops: 2,
        };
        assert_eq!(Sighting::from(RelayedEstimate::from(s)), s);
    }

    #[test]
    fn telemetry_names_the_status() {
        let step = StepTelemetry {
            rows: 3,
            active: vec![RowKind::Connectivity { peer: AgentId(2) }],
            solve_ns: 10,
            status: FilterStatus::Relaxed { max_slack: 0.5 },
            unheard_required: vec![AgentId(9)],
            nominal: Vec2::zeros(),
            cell: None,
        };
        let t = telemetry_of(AgentId(1), 5, &step, &FilterCounters::default());
        assert_eq!(t.status, "relaxed");
        assert_eq!(t.max_slack, 0.5);
        assert_eq!(t.active, vec!["connectivity:2".to_owned()]);
        assert_eq!(t.unheard_required, vec![AgentId(9)]);
    }
}
