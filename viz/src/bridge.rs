//! [`Bridge`]: the Zenoh subscriber that feeds the [`Painter`].
//!
//! [`Bridge::start`] declares subscribers on the swarm's world ticks,
//! agent states, telemetry and events (docs/design.md §5) on a session it is
//! given — the world's own session in `baton run`, a session of its own in
//! `baton viz` — and then a liveliness token `baton/S/alive/viz/<id>`
//! (declarations travel in order on a link, so a peer that sees the token
//! knows the subscribers). The callbacks only copy the payload into an
//! unbounded channel, so Zenoh's receive threads never wait on Rerun; one
//! worker thread decodes (a bad payload is dropped and counted, never a
//! panic), gathers frames ([`Assembler`]) and logs them. [`Bridge::finish`]
//! undeclares, drains what is queued, flushes the recording and returns a
//! [`BridgeReport`]: what arrived, what was missing (gaps in the per-agent
//! sequence numbers), and how far behind the worker ran.

use crate::frame::{Assembler, AssemblyCounters};
use crate::paint::{PaintCounters, Painter};
use crate::scene::Scene;
use rerun::RecordingStream;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use wire::{AgentState, DecodeCounters, Event, Keys, Role, Telemetry, WorldTick};

/// How long [`Bridge::finish`] waits for the recording's sink to flush.
pub const FLUSH_TIMEOUT: Duration = Duration::from_secs(30);

/// Options of a bridge.
#[derive(Clone, Debug, Default)]
pub struct BridgeOptions {
    /// The id of its liveliness token `baton/S/alive/viz/<id>`.
    pub id: u32,
    /// If set, gets `(tick, when)` as each frame is logged (measurements).
    pub on_frame: Option<mpsc::Sender<(u64, Instant)>>,
}

/// Why a bridge could not start; names the step.
#[derive(Debug, thiserror::Error)]
#[error("viz bridge: {what}: {reason}")]
pub struct BridgeError {
    pub what: String,
    pub reason: String,
}

/// Messages of one kind: received (decoded or not) and, from the
/// senders' sequence numbers, how many never arrived.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stream {
    pub received: u64,
    /// Within each sender's first..last sequence number heard, the numbers
    /// not heard (0 when nothing was dropped on the way).
    pub missing: u64,
}

/// What a bridge did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BridgeReport {
    pub ticks: Stream,
    pub states: Stream,
    pub telemetry: Stream,
    pub events: u64,
    /// Payloads that did not decode, by reason (all kinds together).
    pub decode: DecodeCounters,
    pub assembly: AssemblyCounters,
    pub paint: PaintCounters,
    /// Most payloads waiting for the worker at once.
    pub max_queue: usize,
    /// From a world tick's arrival to its frame being logged (ms):
    /// median, 99th percentile and maximum over the frames.
    pub lag_ms: [f64; 3],
    /// Flushing the recording at the end failed (the reason).
    pub flush_error: Option<String>,
}

/// Tracks first, last and count of one sender's sequence numbers.
#[derive(Clone, Copy, Debug)]
struct Seqs {
    first: u64,
    last: u64,
    count: u64,
}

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

#[derive(Clone, Copy, Debug)]
enum Kind {
    Tick,
    State,
    Telemetry,
    Event,
}

struct Input {
    kind: Kind,
    bytes: Vec<u8>,
    at: Instant,
}

/// A running bridge; see the module docs.
pub struct Bridge {
    subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    token: zenoh::liveliness::LivelinessToken,
    tx: mpsc::Sender<Input>,
    worker: std::thread::JoinHandle<BridgeReport>,
}

impl Bridge {
    /// Subscribes on `session` to the swarm of `keys` and logs into `rec`.
    pub async fn start(
        session: &zenoh::Session,
        keys: &Keys,
        scene: Scene,
        rec: RecordingStream,
        options: BridgeOptions,
    ) -> Result<Bridge, BridgeError> {
        let (tx, rx) = mpsc::channel::<Input>();
        let queued = Arc::new(AtomicUsize::new(0));
        let mut subscribers = Vec::new();
        for (key, kind) in [
            (keys.world_tick(), Kind::Tick),
            (keys.all_agent_states(), Kind::State),
            (keys.all_agent_telemetry(), Kind::Telemetry),
            (keys.events(), Kind::Event),
        ] {
            let tx = tx.clone();
            let q = queued.clone();
            let sub = session
                .declare_subscriber(&key)
                .callback(move |sample| {
                    q.fetch_add(1, Ordering::Relaxed);
                    let bytes = sample.payload().to_bytes().into_owned();
                    let _ = tx.send(Input {
                        kind,
                        bytes,
                        at: Instant::now(),
                    });
                })
                .await
                .map_err(|e| BridgeError {
                    what: format!("subscribing to {key}"),
                    reason: e.to_string(),
                })?;
            subscribers.push(sub);
        }
        let alive = keys.alive(Role::Viz, options.id);
        let token = session
            .liveliness()
            .declare_token(&alive)
            .await
            .map_err(|e| BridgeError {
                what: format!("declaring {alive}"),
                reason: e.to_string(),
            })?;
        let worker = std::thread::Builder::new()
            .name("baton-viz".into())
            .spawn(move || work(rx, queued, scene, rec, options.on_frame))
            .map_err(|e| BridgeError {
                what: "starting the worker thread".into(),
                reason: e.to_string(),
            })?;
        Ok(Bridge {
            subscribers,
            token,
            tx,
            worker,
        })
    }

    /// Stops listening, logs what is still queued, flushes the recording.
    pub async fn finish(self) -> BridgeReport {
        for s in self.subscribers {
            let _ = s.undeclare().await;
        }
        let _ = self.token.undeclare().await;
        drop(self.tx);
        let worker = self.worker;
        match tokio::task::spawn_blocking(move || worker.join()).await {
            Ok(Ok(report)) => report,
            _ => BridgeReport {
                flush_error: Some("the viz worker thread panicked".into()),
                ..BridgeReport::default()
            },
        }
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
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
    let mut paint = |frames: Vec<crate::frame::Frame>,
                     painter: &mut Painter,
                     arrived: &mut BTreeMap<u64, Instant>| {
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
        let d = &mut report.decode;
        match input.kind {
            Kind::Tick => {
                report.ticks.received += 1;
                if let Some(w) = d.decode::<WorldTick>(&input.bytes) {
                    tick_gaps.note(0, w.tick);
                    painter.note_world(w.time, w.tick);
                    arrived.insert(w.tick, input.at);
                    assembler.world(w);
                }
            }
            Kind::State => {
                report.states.received += 1;
                if let Some(s) = d.decode::<AgentState>(&input.bytes) {
                    state_gaps.note(s.id.0, s.seq);
                    painter.note_state(s.id, s.time, s.seq);
                    assembler.state(s);
                }
            }
            Kind::Telemetry => {
                report.telemetry.received += 1;
                if let Some(t) = d.decode::<Telemetry>(&input.bytes) {
                    telemetry_gaps.note(t.id.0, t.tick);
                    assembler.telemetry(t);
                }
            }
            Kind::Event => {
                report.events += 1;
                if let Some(e) = d.decode::<Event>(&input.bytes) {
                    painter.event(&e);
                }
            }
        }
        paint(assembler.ready(), &mut painter, &mut arrived);
    }
    paint(assembler.drain(), &mut painter, &mut arrived);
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

impl BridgeReport {
    /// One line for the terminal.
    pub fn line(&self) -> String {
        format!(
            "viz: {} ticks, {} states, {} telemetry, {} events received ({} undecodable; missing: {} ticks, {} states, {} telemetry); \
             {} frames logged ({} partial), {} transitions, {} detections; lag p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms; queue max {}",
            self.ticks.received,
            self.states.received,
            self.telemetry.received,
            self.events,
            self.decode.dropped(),
            self.ticks.missing,
            self.states.missing,
            self.telemetry.missing,
            self.paint.frames,
            self.assembly.partial,
            self.paint.transitions,
            self.paint.detections,
            self.lag_ms[0],
            self.lag_ms[1],
            self.lag_ms[2],
            self.max_queue
        )
    }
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
