//! Conversions between the brain's types and the wire messages.
//!
//! The brain keeps its own [`Phase`] and [`Mode`] (they order Algorithm 1);
//! the wire carries [`WirePhase`] and [`WireMode`]. They are the same
//! pair (k, mode), so the conversions are total both ways. Sightings and
//! relayed estimates are likewise one record under two names.

use crate::brain::StepTelemetry;
use crate::consensus::{ConsensusValue, Mode, Phase};
use crate::constraints::RowKind;
use crate::radio::Sighting;
use crate::safety::{FilterCounters, FilterStatus};
use mission_kit::AgentId;
use mission_kit::wire::{AgentState, RelayedEstimate, Telemetry, WireMode, WirePhase};

impl From<Mode> for WireMode {
    fn from(m: Mode) -> Self {
        match m {
            Mode::Assemble => WireMode::Assemble,
            Mode::Execute => WireMode::Execute,
        }
    }
}

impl From<WireMode> for Mode {
    fn from(m: WireMode) -> Self {
        match m {
            WireMode::Assemble => Mode::Assemble,
            WireMode::Execute => Mode::Execute,
        }
    }
}

impl From<Phase> for WirePhase {
    fn from(p: Phase) -> Self {
        WirePhase::new(p.k, p.mode.into())
    }
}

impl From<WirePhase> for Phase {
    fn from(p: WirePhase) -> Self {
        Phase {
            k: p.k,
            mode: p.mode.into(),
        }
    }
}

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
        phase: state.phase.into(),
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
        ..Telemetry::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::Vec2;

    #[test]
    fn phases_round_trip() {
        for k in [0, 1, 7] {
            for mode in [Mode::Assemble, Mode::Execute] {
                let p = Phase { k, mode };
                let w: WirePhase = p.into();
                assert_eq!(w.k, k);
                assert_eq!(Phase::from(w), p);
            }
        }
    }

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
        };
        let t = telemetry_of(AgentId(1), 5, &step, &FilterCounters::default());
        assert_eq!(t.status, "relaxed");
        assert_eq!(t.max_slack, 0.5);
        assert_eq!(t.active, vec!["connectivity:2".to_owned()]);
        assert_eq!(t.unheard_required, vec![AgentId(9)]);
    }
}
