//! What the Rerun bridge of a run recorded, as the report gives it.

use serde::Serialize;

/// What the bridge of a run did, for the run's report (`recording`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordingSummary {
    pub target: String,
    /// Frames (one per world tick) logged, and those logged incomplete.
    pub frames: u64,
    pub partial_frames: u64,
    /// Messages received, and missing (gaps in the senders' sequence
    /// numbers: 0 when the bridge heard everything it was sent).
    pub ticks_received: u64,
    pub ticks_missing: u64,
    pub states_received: u64,
    pub states_missing: u64,
    pub telemetry_received: u64,
    pub telemetry_missing: u64,
    pub events_received: u64,
    pub undecodable: u64,
    /// Transition lines logged (one per agent phase switch) and detections.
    pub transitions: u64,
    pub detections: u64,
    /// From a tick's arrival to its frame being logged (ms).
    pub lag_ms_p50: f64,
    pub lag_ms_p99: f64,
    pub lag_ms_max: f64,
    pub flush_error: Option<String>,
}
