//! [`Mailbox`]: the states a host has heard, kept once for all its agents.
//!
//! Every hosted agent hears every state on the network: before, each
//! state was copied into each hosted agent's queue as it arrived, and its
//! radio dropped all but its neighbours' at the step (N hosted agents × N
//! states a tick, each a copy and a heap push). The mailbox keeps each
//! state once and hands agent i, at its step of tick t, the states its
//! radio would have taken then: every state heard before the step, of a
//! seq before t, not handed to it at an earlier step. With a perfect radio
//! (no delay, no loss) only those of i's neighbours in t's link graph are
//! handed (the radio checks range at delivery, which is this step, so the
//! others would be dropped: they are counted as its radio would count
//! them, without a copy); with delay or loss all are, as a
//! network delivers them (a delayed state may reach a robot that comes in
//! range later, and every state heard draws from the receiver's loss
//! stream). States are handed by sender id, then in arrival order, so what
//! an agent hears does not depend on how the network interleaved senders.

use mission_kit::{AgentId, Graph};
use std::collections::{BTreeMap, VecDeque};
use std::sync::Arc;
use wire::AgentState;

/// States kept per sender at most: a hosted agent that stops stepping
/// (its robot left the world's ticks) holds back pruning, and this bounds
/// what it holds back. At one state a tick per sender, it is 64 ticks.
pub(crate) const KEEP_PER_SENDER: usize = 64;

/// A step's offer marker: the tick it stepped and the arrival stamp then.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Offered {
    tick: u64,
    stamp: u64,
}

/// The states a host heard, each kept once, handed out at steps (module
/// docs).
#[derive(Debug)]
pub(crate) struct Mailbox {
    /// Per sender, its states in arrival order, each with its arrival stamp.
    by_sender: BTreeMap<AgentId, VecDeque<(u64, Arc<AgentState>)>>,
    /// The stamp of the newest arrival.
    stamp: u64,
    /// Per hosted agent, its last step's marker.
    offered: BTreeMap<AgentId, Offered>,
    /// No delay, no loss: hand only the step's neighbours' states.
    perfect_radio: bool,
}

impl Mailbox {
    pub(crate) fn new(perfect_radio: bool) -> Self {
        Mailbox {
            by_sender: BTreeMap::new(),
            stamp: 0,
            offered: BTreeMap::new(),
            perfect_radio,
        }
    }

    /// A state heard on the network.
    pub(crate) fn put(&mut self, state: AgentState) {
        self.stamp += 1;
        let queue = self.by_sender.entry(state.id).or_default();
        queue.push_back((self.stamp, Arc::new(state)));
        if queue.len() > KEEP_PER_SENDER {
            queue.pop_front();
        }
    }

    /// Hands `hear` the states agent `me` takes at its step of tick `t`
    /// (links: t's link graph), and marks them handed. Returns how many
    /// due states a perfect radio was not handed for range (the radio's
    /// `out_of_range`, counted without copying them).
    pub(crate) fn offer(
        &mut self,
        me: AgentId,
        t: u64,
        links: &Graph,
        mut hear: impl FnMut(&Arc<AgentState>),
    ) -> u64 {
        let before = self.offered.get(&me).copied();
        // Due now (seq < t) and not taken at the step before: arrived
        // after it, or was not yet due then.
        let due = |stamp: u64, seq: u64| {
            seq < t && before.is_none_or(|b| stamp > b.stamp || seq >= b.tick)
        };
        let mut near: Vec<AgentId> = match self.perfect_radio {
            true => links.neighbors(me).collect(),
            false => Vec::new(),
        };
        near.sort_unstable();
        let mut out_of_range = 0;
        for (j, queue) in self.by_sender.iter().filter(|(j, _)| **j != me) {
            let in_range = !self.perfect_radio || near.binary_search(j).is_ok();
            for (_, state) in queue.iter().filter(|(s, st)| due(*s, st.seq)) {
                match in_range {
                    true => hear(state),
                    false => out_of_range += 1,
                }
            }
        }
        self.offered.insert(
            me,
            Offered {
                tick: t,
                stamp: self.stamp,
            },
        );
        out_of_range
    }

    /// Forgets the states every hosted agent that has stepped has taken or
    /// can no longer take (arrived before its last step and due then).
    pub(crate) fn prune(&mut self) {
        let Some(tick) = self.offered.values().map(|o| o.tick).min() else {
            return;
        };
        let stamp = (self.offered.values().map(|o| o.stamp).min()).unwrap_or(0);
        for queue in self.by_sender.values_mut() {
            queue.retain(|(s, state)| !(*s <= stamp && state.seq < tick));
        }
        self.by_sender.retain(|_, queue| !queue.is_empty());
    }

    /// States kept, over every sender.
    #[cfg(test)]
    fn kept(&self) -> usize {
        self.by_sender.values().map(VecDeque::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(id: u32, seq: u64) -> AgentState {
        AgentState {
            id: AgentId(id),
            seq,
            time: seq as f64 * 0.01,
            ..AgentState::default()
        }
    }

    fn line() -> Graph {
        // 1 - 2 - 3
        Graph::from_pairs([(1, 2), (2, 3)])
    }

    fn heard(m: &mut Mailbox, me: u32, t: u64, links: &Graph) -> Vec<(u32, u64)> {
        heard_and_dropped(m, me, t, links).0
    }

    fn heard_and_dropped(
        m: &mut Mailbox,
        me: u32,
        t: u64,
        links: &Graph,
    ) -> (Vec<(u32, u64)>, u64) {
        let mut out = Vec::new();
        let dropped = m.offer(AgentId(me), t, links, |s| out.push((s.id.0, s.seq)));
        (out, dropped)
    }

    #[test]
    fn a_perfect_radio_hands_only_the_neighbours_due_states() {
        let mut m = Mailbox::new(true);
        for id in [3, 1, 2] {
            m.put(state(id, 0));
        }
        m.put(state(3, 1)); // not due at tick 1: seq 1
        // 3 is out of range of 1: its due state is counted, not handed.
        assert_eq!(heard_and_dropped(&mut m, 1, 1, &line()), (vec![(2, 0)], 1));
        assert_eq!(heard(&mut m, 2, 1, &line()), vec![(1, 0), (3, 0)]);
        // Tick 2: only what was not taken at tick 1.
        assert_eq!(heard(&mut m, 2, 2, &line()), vec![(3, 1)]);
    }

    #[test]
    fn an_imperfect_radio_hands_every_other_agents_state_by_sender() {
        let mut m = Mailbox::new(false);
        for id in [3, 1, 2] {
            m.put(state(id, 0));
        }
        assert_eq!(
            heard_and_dropped(&mut m, 1, 1, &line()),
            (vec![(2, 0), (3, 0)], 0)
        );
    }

    #[test]
    fn a_late_state_is_handed_at_the_next_step_and_only_once() {
        let mut m = Mailbox::new(true);
        assert_eq!(heard(&mut m, 2, 1, &line()), vec![]);
        m.put(state(1, 0)); // arrives after agent 2 stepped tick 1
        assert_eq!(heard(&mut m, 2, 2, &line()), vec![(1, 0)]);
        assert_eq!(heard(&mut m, 2, 3, &line()), vec![]);
    }

    #[test]
    fn pruning_keeps_what_some_agent_may_still_take() {
        let mut m = Mailbox::new(true);
        m.put(state(1, 0));
        m.put(state(3, 0));
        heard(&mut m, 2, 1, &line());
        m.put(state(1, 1)); // due at tick 2
        m.prune();
        assert_eq!(m.kept(), 1, "the seq-0 states were taken");
        assert_eq!(heard(&mut m, 2, 2, &line()), vec![(1, 1)]);
        m.prune();
        assert_eq!(m.kept(), 0);
    }

    #[test]
    fn a_sender_keeps_a_bounded_queue() {
        let mut m = Mailbox::new(true);
        for seq in 0..(KEEP_PER_SENDER as u64 + 10) {
            m.put(state(1, seq));
        }
        assert_eq!(m.kept(), KEEP_PER_SENDER);
    }
}
