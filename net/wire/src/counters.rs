//! Counting what arrives and what is dropped (docs/design.md §5: "a bad payload is
//! dropped and counted").

use super::codec::{DecodeError, WireMessage};
use serde::{Deserialize, Serialize};

/// Why a payload was dropped; one counter of [`DecodeCounters`] each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DropReason {
    TooLarge,
    Malformed,
    WrongShape,
    UnsupportedVersion,
    NonFinite,
    OutOfRange,
    WrongSchema,
    /// Not sent by the session that owns the key (`net::trust`): no tag,
    /// another sender's key, or a tag that does not verify.
    RefusedSource,
}

/// Payloads received and dropped, by reason. Plain numbers, so a node can
/// put them into its telemetry or a report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DecodeCounters {
    pub received: u64,
    pub too_large: u64,
    pub malformed: u64,
    pub wrong_shape: u64,
    pub unsupported_version: u64,
    pub non_finite: u64,
    /// Finite values no robot can have ([`crate::MAX_COORDINATE`] …).
    #[serde(default)]
    pub out_of_range: u64,
    pub wrong_schema: u64,
    /// Refused by source (see [`DropReason::RefusedSource`]).
    #[serde(default)]
    pub refused_source: u64,
}

impl DecodeCounters {
    /// Counts one received payload and, if `result` is an error, its drop.
    pub fn record<T>(&mut self, result: &Result<T, DecodeError>) {
        self.received += 1;
        if let Err(e) = result {
            *self.counter(e.reason()) += 1;
        }
    }

    /// Counts one received payload dropped for `reason` before decoding
    /// (e.g. refused by source).
    pub fn refuse(&mut self, reason: DropReason) {
        self.received += 1;
        *self.counter(reason) += 1;
    }

    /// Decodes and counts; `None` for a dropped payload.
    pub fn decode<T: WireMessage>(&mut self, bytes: &[u8]) -> Option<T> {
        let result = T::decode(bytes);
        self.record(&result);
        result.ok()
    }

    /// The counter of one reason.
    pub fn dropped_for(&self, reason: DropReason) -> u64 {
        match reason {
            DropReason::TooLarge => self.too_large,
            DropReason::Malformed => self.malformed,
            DropReason::WrongShape => self.wrong_shape,
            DropReason::UnsupportedVersion => self.unsupported_version,
            DropReason::NonFinite => self.non_finite,
            DropReason::OutOfRange => self.out_of_range,
            DropReason::WrongSchema => self.wrong_schema,
            DropReason::RefusedSource => self.refused_source,
        }
    }

    /// All drops.
    pub fn dropped(&self) -> u64 {
        self.too_large
            + self.malformed
            + self.wrong_shape
            + self.unsupported_version
            + self.non_finite
            + self.out_of_range
            + self.wrong_schema
            + self.refused_source
    }

    /// Payloads decoded and kept.
    pub fn accepted(&self) -> u64 {
        self.received.saturating_sub(self.dropped())
    }

    /// Adds another set of counters (e.g. one per subscriber) into this one.
    pub fn merge(&mut self, other: &DecodeCounters) {
        self.received += other.received;
        self.too_large += other.too_large;
        self.malformed += other.malformed;
        self.wrong_shape += other.wrong_shape;
        self.unsupported_version += other.unsupported_version;
        self.non_finite += other.non_finite;
        self.out_of_range += other.out_of_range;
        self.wrong_schema += other.wrong_schema;
        self.refused_source += other.refused_source;
    }

    fn counter(&mut self, reason: DropReason) -> &mut u64 {
        match reason {
            DropReason::TooLarge => &mut self.too_large,
            DropReason::Malformed => &mut self.malformed,
            DropReason::WrongShape => &mut self.wrong_shape,
            DropReason::UnsupportedVersion => &mut self.unsupported_version,
            DropReason::NonFinite => &mut self.non_finite,
            DropReason::OutOfRange => &mut self.out_of_range,
            DropReason::WrongSchema => &mut self.wrong_schema,
            DropReason::RefusedSource => &mut self.refused_source,
        }
    }
}
