//! How long ticks took on the wall clock: the one part of a report that is
//! measured, not computed (never compared between runs, never asserted by
//! a test; `baton bench` reads it).

use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// A distribution of wall-clock durations (ms).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WallTimes {
    pub samples: u64,
    pub mean_ms: f64,
    pub p50_ms: f64,
    pub p99_ms: f64,
    pub max_ms: f64,
}

impl WallTimes {
    /// The distribution of `durations`; `None` when there are none.
    pub fn of(durations: &[Duration]) -> Option<WallTimes> {
        if durations.is_empty() {
            return None;
        }
        let mut ms: Vec<f64> = durations.iter().map(|d| d.as_secs_f64() * 1e3).collect();
        ms.sort_by(f64::total_cmp);
        let at = |p: f64| ms[((ms.len() - 1) as f64 * p).round() as usize];
        Some(WallTimes {
            samples: ms.len() as u64,
            mean_ms: ms.iter().sum::<f64>() / ms.len() as f64,
            p50_ms: at(0.5),
            p99_ms: at(0.99),
            max_ms: ms[ms.len() - 1],
        })
    }
}

/// The time between consecutive calls of [`TickClock::tick`].
#[derive(Clone, Debug, Default)]
pub struct TickClock {
    last: Option<Instant>,
    intervals: Vec<Duration>,
}

impl TickClock {
    /// A tick began now.
    pub fn tick(&mut self) {
        self.tick_at(Instant::now());
    }

    /// A tick began at `at` (stamped where it happened, e.g. in the world
    /// node's tick hook, so that whoever counts it later adds no delay).
    pub fn tick_at(&mut self, at: Instant) {
        if let Some(last) = self.last.replace(at) {
            self.intervals.push(at.saturating_duration_since(last));
        }
    }

    /// The intervals measured so far.
    pub fn times(&self) -> Option<WallTimes> {
        WallTimes::of(&self.intervals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_known_list() {
        let d: Vec<Duration> = (1..=100).map(Duration::from_millis).collect();
        let w = WallTimes::of(&d).unwrap();
        assert_eq!((w.samples, w.p50_ms, w.max_ms), (100, 51.0, 100.0));
        assert_eq!(w.p99_ms, 99.0);
        assert!((w.mean_ms - 50.5).abs() < 1e-9);
        assert_eq!(WallTimes::of(&[]), None);
    }
}
