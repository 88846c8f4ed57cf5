//! [`Sensed`]: facts the world's simulated sensors teach one agent, carried
//! in the [`WorldTick`] of the tick they were sensed on.
//!
//! Why in the tick and not only as events: in lockstep an agent answers
//! tick t after reading it, so facts that ride in tick t are merged before
//! the agent's step t, on every run alike; an event on another key may
//! arrive before or after the tick. (The world also publishes a
//! `Detection` [`super::Event`] when a robot starts seeing something, for
//! logs and the viewer.)
//!
//! An agent merges its own entries with [`WorldTick::facts_for`]:
//!
//! ```
//! # use mission_kit::{AgentId, Facts};
//! # use wire::WorldTick;
//! # let tick = WorldTick::default();
//! # let mut facts = Facts::new();
//! for (name, fact) in tick.facts_for(AgentId(3)) {
//!     facts.learn(name, fact);
//! }
//! ```

use super::tick::WorldTick;
use mission_kit::facts::{Fact, FactValue};
use mission_kit::ids::AgentId;
use serde::{Deserialize, Serialize};

/// One fact a sensor produced, e.g. `target` = `Name("north")`,
/// `target.entrance` = `Point`, `subject.position` = `Point` (tracking).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensedFact {
    pub name: String,
    pub value: FactValue,
    /// A moving thing's position: newer reports replace older ones
    /// ([`Fact::tracking`]).
    #[serde(default)]
    pub tracking: bool,
}

impl SensedFact {
    pub fn new(name: impl Into<String>, value: FactValue, tracking: bool) -> Self {
        SensedFact {
            name: name.into(),
            value,
            tracking,
        }
    }

    /// Whether every number in the value is finite.
    pub fn is_finite(&self) -> bool {
        match &self.value {
            FactValue::Number(x) => x.is_finite(),
            FactValue::Point(p) => p.iter().all(|x| x.is_finite()),
            FactValue::Flag(_) | FactValue::Name(_) => true,
        }
    }
}

/// A fact sensed by `agent` this tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensed {
    pub agent: AgentId,
    pub fact: SensedFact,
}

impl WorldTick {
    /// The facts agent `id` sensed this tick, learned at the tick's time
    /// and by `id`, ready for [`mission_kit::Facts::learn`].
    pub fn facts_for(&self, id: AgentId) -> impl Iterator<Item = (String, Fact)> + '_ {
        self.sensed
            .iter()
            .filter(move |s| s.agent == id)
            .map(move |s| {
                let fact = Fact {
                    value: s.fact.value.clone(),
                    learned_at: self.time,
                    by: id,
                    tracking: s.fact.tracking,
                };
                (s.fact.name.clone(), fact)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WireMessage;
    use mission_kit::Facts;

    fn tick_with(sensed: Vec<Sensed>) -> WorldTick {
        WorldTick {
            time: 2.5,
            sensed,
            ..WorldTick::default()
        }
    }

    #[test]
    fn sensed_facts_reach_only_their_agent_and_round_trip() {
        let t = tick_with(vec![
            Sensed {
                agent: AgentId(2),
                fact: SensedFact::new("target", FactValue::Name("north".into()), false),
            },
            Sensed {
                agent: AgentId(5),
                fact: SensedFact::new("subject.position", FactValue::Point([1.0, 2.0]), true),
            },
        ]);
        assert_eq!(WorldTick::decode(&t.encode()).as_ref(), Ok(&t));
        let mut facts = Facts::new();
        for (name, fact) in t.facts_for(AgentId(2)) {
            facts.learn(name, fact);
        }
        assert_eq!(facts.name("target"), Some("north"));
        assert_eq!(facts.get("target").unwrap().learned_at, 2.5);
        assert!(!facts.is_known("subject.position"));
        let mine: Vec<_> = t.facts_for(AgentId(5)).collect();
        assert!(mine[0].1.tracking);
    }

    #[test]
    fn a_tick_without_sensed_facts_reads_as_before() {
        // An old payload has no `sensed` key; a new one without facts
        // writes none.
        let t = tick_with(Vec::new());
        let v: ciborium::Value = ciborium::from_reader(t.encode().as_slice()).unwrap();
        let keys: Vec<_> = v
            .as_map()
            .unwrap()
            .iter()
            .map(|(k, _)| k.as_text().unwrap().to_string())
            .collect();
        assert!(!keys.contains(&"sensed".to_string()), "{keys:?}");
        assert_eq!(WorldTick::decode(&t.encode()), Ok(t));
    }

    #[test]
    fn a_nan_sensed_point_is_refused() {
        let t = tick_with(vec![Sensed {
            agent: AgentId(1),
            fact: SensedFact::new("subject.position", FactValue::Point([f64::NAN, 0.0]), true),
        }]);
        let err = WorldTick::decode(&t.encode()).unwrap_err();
        assert!(err.to_string().contains("sensed[0]"), "{err}");
    }
}
