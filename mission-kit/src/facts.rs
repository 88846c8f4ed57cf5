//! Facts: what the team has learned about the world while the mission runs
//! (docs/design.md §7): the target building, its entrance, the subject's position.
//!
//! A robot's sensor learns a fact; the fact then spreads through the team by
//! gossip, each robot merging what its neighbours share. Plans loop and
//! branch on facts ("patrol the next building until `target` is known") and
//! behaviors may read them (containment escorts the subject at
//! `subject.position`).
//!
//! Merging is deterministic so every robot ends with the same table whatever
//! order messages arrive in: for each name the *earliest* report wins (time
//! learned, then the reporting robot's id), except that a fact marked
//! [`Fact::tracking`] (a moving subject) keeps the *latest* report.

use crate::geometry::Vec2;
use crate::ids::AgentId;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The value of a fact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FactValue {
    Flag(bool),
    Number(f64),
    /// A position in the world frame (m).
    Point([f64; 2]),
    /// A name, e.g. a building's id.
    Name(String),
}

/// One fact, with who learned it and when (sim time, s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fact {
    pub value: FactValue,
    pub learned_at: f64,
    pub by: AgentId,
    /// A tracked fact (a moving subject's position) is replaced by newer
    /// reports; any other fact keeps its first report.
    #[serde(default)]
    pub tracking: bool,
}

/// A robot's table of facts, keyed by name (e.g. `"target"`,
/// `"subject.position"`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Facts {
    entries: BTreeMap<String, Fact>,
}

impl Facts {
    /// An empty table, for where a `&Facts` is needed and none is known.
    pub fn none() -> &'static Facts {
        static NONE: Facts = Facts {
            entries: BTreeMap::new(),
        };
        &NONE
    }

    pub fn new() -> Self {
        Facts::default()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn get(&self, name: &str) -> Option<&Fact> {
        self.entries.get(name)
    }

    pub fn is_known(&self, name: &str) -> bool {
        self.entries.contains_key(name)
    }

    /// The fact `name` as a point, if it is known and is one.
    pub fn point(&self, name: &str) -> Option<Vec2> {
        match self.get(name)?.value {
            FactValue::Point([x, y]) => Some(Vec2::new(x, y)),
            _ => None,
        }
    }

    /// The fact `name` as a name, if it is known and is one.
    pub fn name(&self, name: &str) -> Option<&str> {
        match &self.get(name)?.value {
            FactValue::Name(s) => Some(s),
            _ => None,
        }
    }

    /// The fact `name` as a flag; unknown reads as `false`.
    pub fn flag(&self, name: &str) -> bool {
        matches!(
            self.get(name).map(|f| &f.value),
            Some(FactValue::Flag(true))
        )
    }

    pub fn iter(&self) -> impl Iterator<Item = (&str, &Fact)> {
        self.entries.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// Records `fact` under `name` by the merge rule (module docs). Returns
    /// whether the table changed.
    pub fn learn(&mut self, name: impl Into<String>, fact: Fact) -> bool {
        let name = name.into();
        match self.entries.get(&name) {
            Some(old) if !replaces(&fact, old) => false,
            _ => {
                self.entries.insert(name, fact);
                true
            }
        }
    }

    /// Records `fact` under `name` whatever was there: for facts that are
    /// not learned but decided ([`crate::decision`]), which the merge rule
    /// does not apply to.
    pub fn set(&mut self, name: impl Into<String>, fact: Fact) {
        self.entries.insert(name.into(), fact);
    }

    /// Merges a neighbour's table into this one. Returns whether anything
    /// changed.
    pub fn merge(&mut self, other: &Facts) -> bool {
        let mut changed = false;
        for (name, fact) in &other.entries {
            changed |= self.learn(name.clone(), fact.clone());
        }
        changed
    }
}

/// Whether `new` should replace `old` under the merge rule.
fn replaces(new: &Fact, old: &Fact) -> bool {
    if new == old {
        return false;
    }
    let key = |f: &Fact| (f.learned_at, f.by);
    if old.tracking || new.tracking {
        key(new) > key(old)
    } else {
        key(new) < key(old)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fact(value: FactValue, t: f64, by: u32) -> Fact {
        Fact {
            value,
            learned_at: t,
            by: AgentId(by),
            tracking: false,
        }
    }

    #[test]
    fn merge_is_order_independent() {
        let a = fact(FactValue::Name("b3".into()), 4.0, 2);
        let b = fact(FactValue::Name("b5".into()), 3.0, 7);
        let c = fact(FactValue::Name("b1".into()), 3.0, 5);
        let orders = [[&a, &b, &c], [&c, &b, &a], [&b, &a, &c]];
        let tables: Vec<Facts> = orders
            .iter()
            .map(|order| {
                let mut t = Facts::new();
                for f in order {
                    t.learn("target", (*f).clone());
                }
                t
            })
            .collect();
        assert!(tables.windows(2).all(|w| w[0] == w[1]));
        assert_eq!(tables[0].name("target"), Some("b1"));
    }

    #[test]
    fn tracked_facts_keep_the_latest_report() {
        let mut t = Facts::new();
        let mut p = fact(FactValue::Point([1.0, 2.0]), 1.0, 1);
        p.tracking = true;
        t.learn("subject.position", p.clone());
        p.value = FactValue::Point([1.5, 2.0]);
        p.learned_at = 2.0;
        assert!(t.learn("subject.position", p.clone()));
        p.learned_at = 0.5;
        assert!(!t.learn("subject.position", p));
        assert_eq!(t.point("subject.position"), Some(Vec2::new(1.5, 2.0)));
        assert!(!t.flag("subject.position"));
    }
}
