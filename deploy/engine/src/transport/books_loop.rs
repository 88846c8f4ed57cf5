//! The loop that keeps a Zenoh run's books while the world node runs: the
//! one shared by `baton run` ([`super::zenoh`]) and the world part
//! (`crate::parts::world`).
//!
//! It takes what the world's session hears (the node's tick reports, the
//! agents' states and telemetry, decoded here with the drops counted) and
//! feeds the [`Collector`] in tick order, until every agent is past its
//! plan, or the world node ended and what was still in flight has drained
//! ([`DRAIN`]). What else its owner listens to arrives as
//! [`Input::Other`]; a stop request (an interrupt) stops the node and the
//! loop drains as when the node ends by itself.

use crate::books::Collector;
use crate::report::TeamEvent;
use mission_kit::AgentId;
use std::future::Future;
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;
use wire::{AgentState, DecodeCounters, Keys, Role, Telemetry, Topic};
use world::node::NodeError;
use world::{StopHandle, TickReport, WorldRunSummary};
use zenoh::sample::SampleKind;

/// How long, after the world stopped, to wait for messages still in flight.
pub const DRAIN: Duration = Duration::from_secs(2);

/// What reaches the books loop.
pub enum Input<E> {
    /// A tick report of the world node and when it was published (its
    /// `on_tick` hook, [`Input::tick`]).
    Tick(Box<TickReport>, std::time::Instant),
    /// An `AgentState` payload, as heard.
    State(Vec<u8>),
    /// A `Telemetry` payload, as heard.
    Telemetry(Vec<u8>),
    /// An agent's liveliness token went: its states are no longer waited
    /// for (the books count on without it).
    Lost(AgentId),
    /// An agent's token appeared (a restarted process, or the start).
    Alive(AgentId),
    /// Whatever else the loop's owner listens to.
    Other(E),
}

impl<E> Input<E> {
    /// A tick report stamped now: what the world node's tick hook sends,
    /// so `tick_wall` is the world's period, not the books' (a books loop
    /// woken late would count a long tick and a short one).
    pub fn tick(report: &TickReport) -> Self {
        Input::Tick(Box::new(report.clone()), std::time::Instant::now())
    }
}

/// The subscribers that feed the loop the agents' states, telemetry and
/// losses.
pub struct Monitor {
    subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

impl Monitor {
    /// Subscribes to every agent's states and telemetry on `session`
    /// (before any agent exists, to hear seq 0).
    pub async fn start<E: Send + 'static>(
        session: &zenoh::Session,
        keys: &Keys,
        tx: &mpsc::UnboundedSender<Input<E>>,
    ) -> Result<Monitor, String> {
        let t = tx.clone();
        let states = (session.declare_subscriber(keys.all_agent_states()))
            .callback(move |s| {
                let _ = t.send(Input::State(s.payload().to_bytes().into_owned()));
            })
            .await
            .map_err(|e| format!("subscribing to agent states: {e}"))?;
        let t = tx.clone();
        let telemetry = (session.declare_subscriber(keys.all_agent_telemetry()))
            .callback(move |s| {
                let _ = t.send(Input::Telemetry(s.payload().to_bytes().into_owned()));
            })
            .await
            .map_err(|e| format!("subscribing to telemetry: {e}"))?;
        let (t, parse) = (tx.clone(), keys.clone());
        let lost = (session
            .liveliness()
            .declare_subscriber(keys.alive_of_role(Role::Agent)))
        .callback(move |s| {
            if let Some(Topic::Alive(Role::Agent, id)) = parse.parse(s.key_expr().as_str()) {
                let _ = t.send(match s.kind() {
                    SampleKind::Delete => Input::Lost(AgentId(id)),
                    SampleKind::Put => Input::Alive(AgentId(id)),
                });
            }
        })
        .await
        .map_err(|e| format!("subscribing to the agents' liveliness: {e}"))?;
        Ok(Monitor {
            subscribers: vec![states, telemetry, lost],
        })
    }

    pub async fn close(self) {
        for s in self.subscribers {
            let _ = s.undeclare().await;
        }
    }
}

/// What the loop's owner hears as it runs.
pub trait Listener<E> {
    /// A tick report arrived (before it is counted).
    fn tick(&mut self, _report: &TickReport) {}
    /// Ticks were counted: the team events they made, and the ticks counted.
    fn counted(&mut self, _events: &[TeamEvent], _ticks: u64) {}
    /// Something of the owner's own arrived.
    fn other(&mut self, _input: E, _stop: &StopHandle) {}
}

/// How the loop ended.
pub struct Counted {
    pub books: Collector,
    /// States and telemetry decoded, and dropped as malformed.
    pub decode: DecodeCounters,
    /// The world node's summary, or why it failed.
    pub world: Result<WorldRunSummary, String>,
    /// Whether the stop request fired.
    pub interrupted: bool,
}

/// Runs the books loop; see the module docs.
pub async fn keep_books<E>(
    mut books: Collector,
    rx: &mut mpsc::UnboundedReceiver<Input<E>>,
    mut world_task: JoinHandle<Result<WorldRunSummary, NodeError>>,
    stop: &StopHandle,
    stop_request: impl Future<Output = ()>,
    listener: &mut dyn Listener<E>,
) -> Counted {
    let mut decode = DecodeCounters::default();
    let mut ended: Option<Result<WorldRunSummary, String>> = None;
    let mut interrupted = false;
    let mut stop_request = std::pin::pin!(stop_request);
    while books.end().is_none() {
        // The world is done and every tick it took is counted, or it was
        // interrupted (its books need not be complete): no need to wait
        // for more.
        match &ended {
            Some(Ok(s)) if interrupted || books.ticks() >= s.ticks => break,
            Some(Err(_)) => break,
            _ => {}
        }
        let input = if ended.is_some() {
            // The world is done: take what is still in flight.
            match tokio::time::timeout(DRAIN, rx.recv()).await {
                Ok(Some(input)) => input,
                _ => break,
            }
        } else {
            tokio::select! {
                input = rx.recv() => match input {
                    Some(input) => input,
                    None => break,
                },
                done = &mut world_task => {
                    ended = Some(world_result(done));
                    continue;
                }
                () = &mut stop_request, if !interrupted => {
                    interrupted = true;
                    stop.stop();
                    continue;
                }
            }
        };
        match input {
            Input::Tick(r, at) => {
                listener.tick(&r);
                books.tick_at(*r, at)
            }
            Input::State(b) => {
                if let Some(s) = decode.decode::<AgentState>(&b) {
                    books.state(&s);
                }
            }
            Input::Telemetry(b) => {
                if let Some(t) = decode.decode::<Telemetry>(&b) {
                    books.telemetry(&t);
                }
            }
            Input::Lost(id) => books.lost(id),
            Input::Alive(id) => books.alive(id),
            Input::Other(e) => listener.other(e, stop),
        }
        let before = books.ticks();
        let events = books.advance();
        if !events.is_empty() || books.ticks() > before {
            listener.counted(&events, books.ticks());
        }
    }
    stop.stop();
    let world = match ended {
        Some(w) => w,
        None => world_result(world_task.await),
    };
    Counted {
        books,
        decode,
        world,
        interrupted,
    }
}

/// The world task's end: its summary, or what went wrong.
fn world_result(
    done: Result<Result<WorldRunSummary, NodeError>, tokio::task::JoinError>,
) -> Result<WorldRunSummary, String> {
    match done {
        Ok(Ok(s)) => Ok(s),
        Ok(Err(e)) => Err(e.to_string()),
        Err(e) => Err(e.to_string()),
    }
}
