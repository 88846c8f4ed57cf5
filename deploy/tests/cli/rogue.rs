//! A rogue Zenoh session attacking one robot, as issue reports tried it:
//! right after every world tick it publishes the victim's `Command` with
//! full speed towards its nearest neighbour, and the victim's
//! `AgentState` moved 3 m away (to mislead the neighbours' safety
//! filters). It counts what it sent; [`SPOOF_OFFSET`] marks its states.
//! With a [`Party`] it also claims the victim's `alive` token under its own
//! session key and tags what it sends with that key (open mode); without,
//! it sends plain puts.

use mission_kit::{AgentId, Vec2};
use net::{Delivery, Party, put_message};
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
    _claim: Option<zenoh::liveliness::LivelinessToken>,
}

impl Rogue {
    /// Attacks `victim` of swarm `keys` from `session` on every tick,
    /// speaking as `voice` if given.
    pub async fn start(
        session: zenoh::Session,
        keys: Keys,
        victim: AgentId,
        voice: Option<Party>,
    ) -> Rogue {
        let claim = match &voice {
            Some(party) => Some(party.declare(wire::Role::Agent, victim.0).await.unwrap()),
            None => None,
        };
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
                let (cmd_key, state_key) = (keys.agent_cmd(victim), keys.agent_state(victim));
                let (a, b) = match &voice {
                    Some(party) => (
                        party.put(&cmd_key, &cmd).await,
                        party.put(&state_key, &state).await,
                    ),
                    None => (
                        put_message(&session, &cmd_key, &cmd, Delivery::Each).await,
                        put_message(&session, &state_key, &state, Delivery::Each).await,
                    ),
                };
                if a.is_ok() && b.is_ok() {
                    count.fetch_add(2, Ordering::Relaxed);
                }
            }
        });
        Rogue {
            sent,
            task,
            _ticks: ticks,
            _claim: claim,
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
