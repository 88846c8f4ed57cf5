//! [`Bridge`]: the Zenoh subscriber that feeds the [`Painter`](crate::Painter).
//!
//! [`Bridge::start`] declares subscribers on the swarm's world ticks,
//! agent states, telemetry and events (docs/design.md §5) on a session it is
//! given — the world's own session in `baton run`, a session of its own in
//! `baton viz` — and then a liveliness token `baton/S/alive/viz/<id>`
//! (declarations travel in order on a link, so a peer that sees the token
//! knows the subscribers). The callbacks only copy the payload into an
//! unbounded channel, so Zenoh's receive threads never wait on Rerun; one
//! worker thread decodes (a bad payload is dropped and counted, never a
//! panic), gathers frames ([`Assembler`](crate::Assembler)) and logs them
//! ([`crate::worker`], shared with the in-process [`crate::Feed`]). [`Bridge::finish`]
//! undeclares, drains what is queued, flushes the recording and returns a
//! [`BridgeReport`]: what arrived, what was missing (gaps in the per-agent
//! sequence numbers), and how far behind the worker ran.

use crate::frame::AssemblyCounters;
use crate::paint::PaintCounters;
use crate::scene::Scene;
use crate::worker::{Body, Kind, Worker};
use rerun::RecordingStream;
use std::sync::mpsc;
use std::time::{Duration, Instant};
use wire::{DecodeCounters, Keys, Role};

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

/// A running bridge; see the module docs.
pub struct Bridge {
    subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    token: zenoh::liveliness::LivelinessToken,
    worker: Worker,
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
        let worker = Worker::start(scene, rec, options.on_frame)?;
        let mut subscribers = Vec::new();
        for (key, kind) in [
            (keys.world_tick(), Kind::Tick),
            (keys.all_agent_states(), Kind::State),
            (keys.all_agent_telemetry(), Kind::Telemetry),
            (keys.events(), Kind::Event),
        ] {
            let queue = worker.queue.clone();
            let sub = session
                .declare_subscriber(&key)
                .callback(move |sample| {
                    let bytes = sample.payload().to_bytes().into_owned();
                    queue.send(Body::Bytes(kind, bytes));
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
        Ok(Bridge {
            subscribers,
            token,
            worker,
        })
    }

    /// Stops listening, logs what is still queued, flushes the recording.
    pub async fn finish(self) -> BridgeReport {
        // Undeclared, the subscribers drop their callbacks (and with them
        // their clones of the queue), so the worker ends once it has
        // drained.
        for s in self.subscribers {
            let _ = s.undeclare().await;
        }
        let _ = self.token.undeclare().await;
        let worker = self.worker;
        tokio::task::spawn_blocking(move || worker.join())
            .await
            .unwrap_or_else(|e| BridgeReport {
                flush_error: Some(format!("the viz worker did not finish: {e}")),
                ..BridgeReport::default()
            })
    }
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
