//! The thread behind a bridge: takes what the swarm said (payloads off the
//! wire, or messages handed over in one process), gathers frames
//! ([`Assembler`]), paints them ([`Painter`]) and at the end flushes the
//! recording and returns the [`BridgeReport`]. Shared by the Zenoh
//! [`crate::Bridge`] and the in-process [`crate::Feed`], so a recording
//! does not depend on how its messages travelled.

use crate::bridge::{BridgeError, BridgeReport, FLUSH_TIMEOUT};
use crate::frame::{Assembler, Frame};
use crate::paint::Painter;
use crate::scene::Scene;
use rerun::RecordingStream;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;
use wire::{AgentState, DecodeCounters, Event, Telemetry, WireMessage, WorldTick};

/// Tracks first, last and count of one sender's sequence numbers.
#[derive(Clone, Copy, Debug)]
struct Seqs {
    first: u64,
    last: u64,
    count: u64,
}

/// Per sender, which sequence numbers were heard (gaps are what never came).
#[derive(Debug, Default)]
struct Gaps(BTreeMap<u32, Seqs>);

impl Gaps {
    fn note(&mut self, sender: u32, seq: u64) {
        let s = self.0.entry(sender).or_insert(Seqs {
            first: seq,
            last: seq,
            count: 0,
        });
        s.first = s.first.min(seq);
        s.last = s.last.max(seq);
        s.count += 1;
    }

    fn missing(&self) -> u64 {
        (self.0.values())
            .map(|s| (s.last - s.first + 1).saturating_sub(s.count))
            .sum()
    }
}

/// Which kind of message a payload is.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Kind {
    Tick,
    State,
    Telemetry,
    Event,
}

/// One message, decoded.
#[derive(Clone, Debug)]
pub(crate) enum Message {
    Tick(WorldTick),
    State(AgentState),
    Telemetry(Telemetry),
    Event(Event),
}

/// A message as it reached the bridge: still encoded (off the wire) or
/// handed over as it is (in one process).
pub(crate) enum Body {
    Bytes(Kind, Vec<u8>),
    Message(Message),
}

/// What the worker is sent, with when it arrived (for the lag figures).
struct Input {
    body: Body,
    at: Instant,
}

/// The worker's queue: cloned into every Zenoh callback.
#[derive(Clone)]
pub(crate) struct Queue {
    tx: mpsc::Sender<Input>,
    queued: Arc<AtomicUsize>,
}

impl Queue {
    /// Queues `body`, stamped with now.
    pub fn send(&self, body: Body) {
        self.queued.fetch_add(1, Ordering::Relaxed);
        let _ = self.tx.send(Input {
            body,
            at: Instant::now(),
        });
    }
}

/// A running worker thread and its queue.
pub(crate) struct Worker {
    pub queue: Queue,
    thread: std::thread::JoinHandle<BridgeReport>,
}

impl Worker {
    /// Starts the thread painting `scene` and what it is sent into `rec`.
    pub fn start(
        scene: Scene,
        rec: RecordingStream,
        on_frame: Option<mpsc::Sender<(u64, Instant)>>,
    ) -> Result<Worker, BridgeError> {
        let (tx, rx) = mpsc::channel::<Input>();
        let queued = Arc::new(AtomicUsize::new(0));
        let q = queued.clone();
        let thread = std::thread::Builder::new()
            .name("baton-viz".into())
            .spawn(move || work(rx, q, scene, rec, on_frame))
            .map_err(|e| BridgeError {
                what: "starting the worker thread".into(),
                reason: e.to_string(),
            })?;
        Ok(Worker {
            queue: Queue { tx, queued },
            thread,
        })
    }

    /// Waits for the thread to log what is queued, flush and report
    /// (blocking: call from a thread that may block). Every clone of the
    /// queue must be gone first (the thread runs until its last sender).
    pub fn join(self) -> BridgeReport {
        drop(self.queue);
        self.thread.join().unwrap_or_else(|_| BridgeReport {
            flush_error: Some("the viz worker thread panicked".into()),
            ..BridgeReport::default()
        })
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

/// Decodes a payload of `kind`, counting it in `report` (a bad payload is
/// dropped and counted, never a panic).
fn decode(kind: Kind, bytes: &[u8], report: &mut BridgeReport) -> Option<Message> {
    fn take<M: WireMessage>(d: &mut DecodeCounters, b: &[u8]) -> Option<M> {
        d.decode::<M>(b)
    }
    let d = &mut report.decode;
    match kind {
        Kind::Tick => take::<WorldTick>(d, bytes).map(Message::Tick),
        Kind::State => take::<AgentState>(d, bytes).map(Message::State),
        Kind::Telemetry => take::<Telemetry>(d, bytes).map(Message::Telemetry),
        Kind::Event => take::<Event>(d, bytes).map(Message::Event),
    }
}

/// The worker: decode, gather, paint, until every sender is gone.
fn work(
    rx: mpsc::Receiver<Input>,
    queued: Arc<AtomicUsize>,
    scene: Scene,
    rec: RecordingStream,
    on_frame: Option<mpsc::Sender<(u64, Instant)>>,
) -> BridgeReport {
    let mut report = BridgeReport::default();
    let mut assembler = Assembler::new(scene.robots.iter().copied());
    let mut painter = Painter::new(rec, scene);
    let (mut tick_gaps, mut state_gaps, mut telemetry_gaps) =
        (Gaps::default(), Gaps::default(), Gaps::default());
    let mut arrived: BTreeMap<u64, Instant> = BTreeMap::new();
    let mut lags: Vec<f64> = Vec::new();
    let mut paint =
        |frames: Vec<Frame>, painter: &mut Painter, arrived: &mut BTreeMap<u64, Instant>| {
            for f in frames {
                painter.frame(&f);
                let now = Instant::now();
                if let Some(at) = arrived.remove(&f.tick) {
                    lags.push((now - at).as_secs_f64() * 1e3);
                }
                if let Some(tx) = &on_frame {
                    let _ = tx.send((f.tick, now));
                }
            }
        };
    while let Ok(input) = rx.recv() {
        let depth = queued.fetch_sub(1, Ordering::Relaxed);
        report.max_queue = report.max_queue.max(depth);
        let kind = match &input.body {
            Body::Bytes(kind, _) => *kind,
            Body::Message(Message::Tick(_)) => Kind::Tick,
            Body::Message(Message::State(_)) => Kind::State,
            Body::Message(Message::Telemetry(_)) => Kind::Telemetry,
            Body::Message(Message::Event(_)) => Kind::Event,
        };
        match kind {
            Kind::Tick => report.ticks.received += 1,
            Kind::State => report.states.received += 1,
            Kind::Telemetry => report.telemetry.received += 1,
            Kind::Event => report.events += 1,
        }
        let message = match input.body {
            Body::Bytes(kind, bytes) => decode(kind, &bytes, &mut report),
            Body::Message(m) => Some(m),
        };
        match message {
            Some(Message::Tick(w)) => {
                tick_gaps.note(0, w.tick);
                painter.note_world(w.time, w.tick);
                arrived.insert(w.tick, input.at);
                assembler.world(w);
            }
            Some(Message::State(s)) => {
                state_gaps.note(s.id.0, s.seq);
                painter.note_state(s.id, s.time, s.seq);
                assembler.state(s);
            }
            Some(Message::Telemetry(t)) => {
                telemetry_gaps.note(t.id.0, t.tick);
                assembler.telemetry(t);
            }
            Some(Message::Event(e)) => painter.event(&e),
            None => {}
        }
        paint(assembler.ready(), &mut painter, &mut arrived);
    }
    paint(assembler.drain(), &mut painter, &mut arrived);
    painter.flush_events();
    report.ticks.missing = tick_gaps.missing();
    report.states.missing = state_gaps.missing();
    report.telemetry.missing = telemetry_gaps.missing();
    report.assembly = assembler.counters;
    report.paint = painter.counters;
    lags.sort_by(f64::total_cmp);
    report.lag_ms = [
        percentile(&lags, 0.5),
        percentile(&lags, 0.99),
        lags.last().copied().unwrap_or(0.0),
    ];
    if let Err(e) = painter.recording().flush_with_timeout(FLUSH_TIMEOUT) {
        report.flush_error = Some(e.to_string());
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_count_what_never_came() {
        let mut g = Gaps::default();
        for s in [3, 4, 6, 7] {
            g.note(1, s);
        }
        for s in [0, 1, 2] {
            g.note(2, s);
        }
        assert_eq!(g.missing(), 1);
        assert_eq!(percentile(&[1.0, 2.0, 3.0], 0.5), 2.0);
        assert_eq!(percentile(&[], 0.5), 0.0);
    }
}
