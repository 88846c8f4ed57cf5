//! A rogue Zenoh session attacking one robot, as issue reports tried it:
//! right after every world tick it publishes the victim's `Command` with
//! full speed towards its nearest neighbour, and the victim's
//! `AgentState` moved 3 m away (to mislead the neighbours' safety
//! filters). It counts what it sent; [`SPOOF_OFFSET`] marks its states.

use mission_kit::{AgentId, Vec2};
use net::put_message;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use tokio::sync::mpsc;
use wire::{AgentState, Command, Control, DecodeCounters, Keys, WorldTick};

/// How far (m, along x) the rogue moves the victim in its spoofed states.
pub const SPOOF_OFFSET: f64 = 3.0;
/// The spoofed command's speed (m/s): a GRITSbot's top speed.
pub const SPOOF_SPEED: f64 = 0.2;

/// The rogue's running attack.
pub struct Rogue {
    sent: Arc<AtomicU64>,
    task: tokio::task::JoinHandle<()>,
    _ticks: zenoh::pubsub::Subscriber<()>,
}

impl Rogue {
    /// Attacks `victim` of swarm `keys` from `session` on every tick.
    pub async fn start(session: zenoh::Session, keys: Keys, victim: AgentId) -> Rogue {
        let (tx, mut rx) = mpsc::unbounded_channel::<WorldTick>();
        let ticks = session
            .declare_subscriber(keys.world_tick())
            .callback(move |s| {
                let mut c = DecodeCounters::default();
                if let Some(t) = net::decode_sample::<WorldTick>(&s, &mut c) {
                    let _ = tx.send(t);
                }
            })
            .await
            .unwrap();
        let sent = Arc::new(AtomicU64::new(0));
        let count = sent.clone();
        let task = tokio::spawn(async move {
            while let Some(tick) = rx.recv().await {
                let Some(me) = tick.poses.iter().find(|p| p.id == victim) else {
                    continue;
                };
                let here = me.pose.position;
                let nearest = (tick.poses.iter())
                    .filter(|p| p.id != victim)
                    .map(|p| p.pose.position)
                    .min_by(|a, b| (*a - here).norm().total_cmp(&(*b - here).norm()));
                let Some(target) = nearest else { continue };
                let d = target - here;
                let u = d * (SPOOF_SPEED / d.norm().max(1e-9));
                let cmd = Command {
                    id: victim,
                    tick: tick.tick,
                    seq: tick.tick,
                    control: Control::Velocity { u },
                    ..Command::default()
                };
                let mut pose = me.pose;
                pose.position += Vec2::new(SPOOF_OFFSET, 0.0);
                let state = AgentState {
                    id: victim,
                    seq: tick.tick,
                    time: tick.time,
                    pose,
                    ..AgentState::default()
                };
                let a = put_message(&session, &keys.agent_cmd(victim), &cmd).await;
                let b = put_message(&session, &keys.agent_state(victim), &state).await;
                if a.is_ok() && b.is_ok() {
                    count.fetch_add(2, Ordering::Relaxed);
                }
            }
        });
        Rogue {
            sent,
            task,
            _ticks: ticks,
        }
    }

    /// Messages sent so far (commands and states).
    pub fn sent(&self) -> u64 {
        self.sent.load(Ordering::Relaxed)
    }

    pub fn stop(self) -> u64 {
        self.task.abort();
        self.sent()
    }
}
