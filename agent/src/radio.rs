//! The radio layer of an agent, transport-free (docs/design.md §4, §6).
//!
//! Two jobs, both pure logic so they are testable without a network:
//!
//! - [`Radio`]: what a robot hears. A message from agent j reaches agent i
//!   only if the current link graph says (i, j) are in range; on top of
//!   that the paper's robustness test adds a uniformly distributed delay
//!   and packet loss. Messages wait in a queue until their delivery time,
//!   and are checked against the link graph *at delivery* (a robot that
//!   drove out of range while the packet was in flight does not hear it).
//!   Every drop is counted by reason.
//! - [`EstimateTable`]: what a robot knows of agents out of range. Each
//!   robot shares the freshest positions it knows (its own at 0 hops);
//!   receivers keep, per agent, the freshest report and its hop count.
//!   An estimate is extrapolated from the last reported velocity for at
//!   most `max_extrapolation` seconds, never invented, and dropped after
//!   `max_age`.

use crate::brain::PositionEstimate;
use mission_kit::{AgentId, Graph, Vec2};
// ChaCha8: rand documents its stream as portable (StdRng's may change
// between rand versions, and a seeded `--loss` run must not).
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::{BTreeMap, BinaryHeap};

/// The paper's communication imperfections. Zero delay and loss is a
/// perfect radio within range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RadioConfig {
    /// Delays are uniform in [delay_min, delay_max] seconds.
    pub delay_min: f64,
    pub delay_max: f64,
    /// Probability that a message is lost, in [0, 1].
    pub loss: f64,
    pub seed: u64,
}

impl Default for RadioConfig {
    fn default() -> Self {
        RadioConfig {
            delay_min: 0.0,
            delay_max: 0.0,
            loss: 0.0,
            seed: 0,
        }
    }
}

impl RadioConfig {
    /// No delay and no loss: a state reaches exactly the robots in range
    /// at the tick after it was sent.
    pub fn is_perfect(&self) -> bool {
        self.delay_min == 0.0 && self.delay_max == 0.0 && self.loss == 0.0
    }

    /// Checks the ranges, naming the bad field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.delay_min >= 0.0 && self.delay_min.is_finite()) {
            return Err(format!("delay_min must be ≥ 0 s, got {}", self.delay_min));
        }
        if !(self.delay_max >= self.delay_min && self.delay_max.is_finite()) {
            return Err(format!(
                "delay_max must be ≥ delay_min ({} s), got {}",
                self.delay_min, self.delay_max
            ));
        }
        if !(0.0..=1.0).contains(&self.loss) {
            return Err(format!("loss must lie in [0, 1], got {}", self.loss));
        }
        Ok(())
    }
}

/// Messages dropped, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RadioCounters {
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
    pub out_of_range: u64,
}

struct InFlight<M> {
    at: f64,
    order: u64,
    from: AgentId,
    message: M,
}

impl<M> PartialEq for InFlight<M> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl<M> Eq for InFlight<M> {}
impl<M> PartialOrd for InFlight<M> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<M> Ord for InFlight<M> {
    /// Reversed, so the heap pops the earliest delivery (ties: sent first).
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .at
            .total_cmp(&self.at)
            .then_with(|| other.order.cmp(&self.order))
    }
}

/// The receiving side of one agent's radio.
pub struct Radio<M> {
    me: AgentId,
    config: RadioConfig,
    rng: ChaCha8Rng,
    queue: BinaryHeap<InFlight<M>>,
    order: u64,
    pub counters: RadioCounters,
}

impl<M> std::fmt::Debug for Radio<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Radio")
            .field("me", &self.me)
            .field("config", &self.config)
            .field("in_flight", &self.queue.len())
            .field("counters", &self.counters)
            .finish()
    }
}

impl<M> Radio<M> {
    /// The radio of agent `me`; the seed is mixed with the id so that each
    /// agent's losses are independent but reproducible.
    pub fn new(me: AgentId, config: RadioConfig) -> Result<Self, String> {
        config.validate()?;
        let seed = config.seed ^ (u64::from(me.0).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        Ok(Radio {
            me,
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            queue: BinaryHeap::new(),
            order: 0,
            counters: RadioCounters::default(),
        })
    }

    /// A message from `from` arrives at the antenna at time `now`.
    pub fn receive(&mut self, now: f64, from: AgentId, message: M) {
        self.counters.sent += 1;
        if self.config.loss > 0.0 && self.rng.random_bool(self.config.loss) {
            self.counters.lost += 1;
            return;
        }
        let delay = if self.config.delay_max > self.config.delay_min {
            self.rng
                .random_range(self.config.delay_min..self.config.delay_max)
        } else {
            self.config.delay_min
        };
        self.order += 1;
        self.queue.push(InFlight {
            at: now + delay,
            order: self.order,
            from,
            message,
        });
    }

    /// The messages due by `now` whose sender is linked to this agent in
    /// `links` (the world's link graph now), in delivery order.
    pub fn deliver(&mut self, now: f64, links: &Graph) -> Vec<(AgentId, M)> {
        let mut out = Vec::new();
        while self.queue.peek().is_some_and(|m| m.at <= now) {
            let m = self.queue.pop().expect("peeked");
            if links.has_pair(self.me, m.from) {
                self.counters.delivered += 1;
                out.push((m.from, m.message));
            } else {
                self.counters.out_of_range += 1;
            }
        }
        out
    }

    /// `n` messages that arrived now from senders out of range in the
    /// link graph now: what [`Radio::deliver`] would count for them on a
    /// perfect radio, without queuing them.
    pub fn dropped_for_range(&mut self, n: u64) {
        self.counters.sent += n;
        self.counters.out_of_range += n;
    }

    /// Messages still in flight.
    pub fn in_flight(&self) -> usize {
        self.queue.len()
    }
}

/// One agent's report of where another agent was.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sighting {
    pub id: AgentId,
    pub position: Vec2,
    pub velocity: Vec2,
    /// When the position was measured (mission time, s).
    pub measured_at: f64,
    /// Radio hops between the agent and whoever holds this sighting.
    pub hops: u32,
}

/// What an agent knows of everyone, for multi-hop gossip.
#[derive(Clone, Debug)]
pub struct EstimateTable {
    me: AgentId,
    /// Estimates older than this are forgotten (s).
    pub max_age: f64,
    /// Extrapolation along the last velocity stops after this long (s).
    pub max_extrapolation: f64,
    known: BTreeMap<AgentId, Sighting>,
}

impl EstimateTable {
    pub fn new(me: AgentId, max_age: f64, max_extrapolation: f64) -> Self {
        EstimateTable {
            me,
            max_age,
            max_extrapolation,
            known: BTreeMap::new(),
        }
    }

    /// Takes in a sighting heard from a neighbour (one more hop than the
    /// neighbour had). Keeps it if fresher than what is known; ties go to
    /// fewer hops. Non-finite sightings and sightings of oneself are ignored.
    pub fn merge(&mut self, heard: &Sighting) {
        if heard.id == self.me
            || !(heard.position.x.is_finite()
                && heard.position.y.is_finite()
                && heard.velocity.x.is_finite()
                && heard.velocity.y.is_finite()
                && heard.measured_at.is_finite())
        {
            return;
        }
        let candidate = Sighting {
            hops: heard.hops.saturating_add(1),
            ..*heard
        };
        let better = match self.known.get(&heard.id) {
            None => true,
            Some(k) => {
                candidate.measured_at > k.measured_at
                    || (candidate.measured_at == k.measured_at && candidate.hops < k.hops)
            }
        };
        if better {
            self.known.insert(heard.id, candidate);
        }
    }

    /// Forgets estimates older than `max_age` at `now`.
    pub fn expire(&mut self, now: f64) {
        let max_age = self.max_age;
        self.known.retain(|_, s| now - s.measured_at <= max_age);
    }

    /// What to gossip: every fresh sighting held, plus one's own at 0 hops.
    pub fn to_share(&self, own: Sighting) -> Vec<Sighting> {
        std::iter::once(Sighting { hops: 0, ..own })
            .chain(self.known.values().copied())
            .collect()
    }

    /// Position estimates at `now` for the brain (agents it does not hear
    /// directly), extrapolated along the last velocity for at most
    /// `max_extrapolation` seconds.
    pub fn estimates(&self, now: f64) -> Vec<PositionEstimate> {
        self.known
            .values()
            .filter(|s| now - s.measured_at <= self.max_age)
            .map(|s| {
                let age = (now - s.measured_at).max(0.0);
                PositionEstimate {
                    id: s.id,
                    position: s.position + s.velocity * age.min(self.max_extrapolation),
                    age,
                }
            })
            .collect()
    }

    pub fn get(&self, id: AgentId) -> Option<&Sighting> {
        self.known.get(&id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair_graph() -> Graph {
        Graph::from_pairs([(1, 2)])
    }

    #[test]
    fn out_of_range_messages_are_dropped_and_counted() {
        let mut r: Radio<u32> = Radio::new(AgentId(1), RadioConfig::default()).unwrap();
        r.receive(0.0, AgentId(2), 7);
        r.receive(0.0, AgentId(3), 8);
        let got = r.deliver(0.0, &pair_graph());
        assert_eq!(got, vec![(AgentId(2), 7)]);
        assert_eq!(r.counters.out_of_range, 1);
        assert_eq!(r.counters.delivered, 1);
    }

    #[test]
    fn delays_hold_messages_until_due_and_keep_order() {
        let cfg = RadioConfig {
            delay_min: 0.1,
            delay_max: 0.1,
            ..RadioConfig::default()
        };
        let mut r: Radio<u32> = Radio::new(AgentId(1), cfg).unwrap();
        r.receive(0.0, AgentId(2), 1);
        r.receive(0.0, AgentId(2), 2);
        assert!(r.deliver(0.05, &pair_graph()).is_empty());
        let got: Vec<u32> = r
            .deliver(0.1, &pair_graph())
            .into_iter()
            .map(|m| m.1)
            .collect();
        assert_eq!(got, vec![1, 2]);
    }

    #[test]
    fn loss_rate_is_what_was_asked_and_reproducible() {
        let cfg = RadioConfig {
            loss: 0.3,
            seed: 42,
            ..RadioConfig::default()
        };
        let run = || {
            let mut r: Radio<u32> = Radio::new(AgentId(1), cfg).unwrap();
            for k in 0..20_000 {
                r.receive(0.0, AgentId(2), k);
            }
            r.counters
        };
        let a = run();
        assert_eq!(a, run());
        let rate = a.lost as f64 / a.sent as f64;
        assert!((rate - 0.3).abs() < 0.02, "loss rate {rate}");
    }

    #[test]
    fn bad_radio_config_names_the_field() {
        let bad = RadioConfig {
            loss: 1.5,
            ..RadioConfig::default()
        };
        assert!(
            Radio::<u32>::new(AgentId(1), bad)
                .unwrap_err()
                .contains("loss")
        );
    }

    #[test]
    fn gossip_keeps_the_freshest_and_extrapolates_boundedly() {
        let mut t = EstimateTable::new(AgentId(1), 5.0, 0.5);
        let s = |at: f64, x: f64, hops: u32| Sighting {
            id: AgentId(3),
            position: Vec2::new(x, 0.0),
            velocity: Vec2::new(1.0, 0.0),
            measured_at: at,
            hops,
        };
        t.merge(&s(1.0, 0.0, 1));
        t.merge(&s(0.5, 9.0, 0)); // older: ignored
        assert_eq!(t.get(AgentId(3)).unwrap().hops, 2);
        let e = t.estimates(3.0);
        // Extrapolated 0.5 s at most, not the full 2 s of age.
        assert!((e[0].position.x - 0.5).abs() < 1e-12 && (e[0].age - 2.0).abs() < 1e-12);
        t.expire(7.0);
        assert!(t.estimates(7.0).is_empty());
        // Own sightings and NaN are ignored.
        t.merge(&Sighting {
            id: AgentId(1),
            ..s(8.0, 0.0, 0)
        });
        t.merge(&Sighting {
            position: Vec2::new(f64::NAN, 0.0),
            ..s(8.0, 0.0, 0)
        });
        assert!(t.get(AgentId(1)).is_none() && t.get(AgentId(3)).is_none());
    }
}
