//! [`Feed`]: a bridge without a wire, for a swarm run in one process
//! (`baton run --transport local`).
//!
//! The caller hands over the messages the swarm would have published (the
//! world's ticks, the agents' states, telemetry and events) as they are;
//! the same worker as the Zenoh [`crate::Bridge`] gathers and paints them,
//! so the recording has the same entities and the same report. Nothing is
//! encoded, and nothing can be missing unless the caller leaves it out.

use crate::bridge::{BridgeError, BridgeReport};
use crate::scene::Scene;
use crate::worker::{Body, Message, Worker};
use rerun::RecordingStream;
use wire::{AgentState, Event, Telemetry, WorldTick};

/// A running in-process bridge; see the module docs.
pub struct Feed {
    worker: Worker,
}

impl Feed {
    /// Starts painting `scene` and what it is handed into `rec`.
    pub fn start(scene: Scene, rec: RecordingStream) -> Result<Feed, BridgeError> {
        Ok(Feed {
            worker: Worker::start(scene, rec, None)?,
        })
    }

    /// The world's tick report (what the world node publishes each tick).
    pub fn world(&self, tick: WorldTick) {
        self.worker.queue.send(Body::Message(Message::Tick(tick)));
    }

    /// An agent's state after a step.
    pub fn state(&self, state: AgentState) {
        self.worker.queue.send(Body::Message(Message::State(state)));
    }

    /// An agent's telemetry after a step.
    pub fn telemetry(&self, telemetry: Telemetry) {
        (self.worker.queue).send(Body::Message(Message::Telemetry(telemetry)));
    }

    /// An event (a phase switch, a detection, an agent lost).
    pub fn event(&self, event: Event) {
        self.worker.queue.send(Body::Message(Message::Event(event)));
    }

    /// Logs what is still queued, flushes the recording and reports
    /// (blocks until the worker is done).
    pub fn finish(self) -> BridgeReport {
        self.worker.join()
    }
}
