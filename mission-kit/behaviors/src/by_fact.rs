//! [`ByFact`]: a branch on a fact: the behavior that runs depends on what
//! the agent has learned (docs/design.md §7, "branch on facts").
//!
//! A plan that says `building = "$target"` cannot be built before the
//! target is known; the plan builder builds one variant per possible value
//! (each target candidate of the map) and wraps them here. While agent i
//! does not know the fact yet it holds (ûᵢ = 0) and is not done, so a
//! team never runs ahead on a guess; once it knows, it runs the variant of
//! the value it knows.
//!
//! All variants must need the same graph: the sequencer assembles 𝒢ₖ
//! before anyone may have learned the fact, so 𝒢ₖ cannot depend on it.

use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use mission_kit::map::HandOverAsk;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use thiserror::Error;

/// Why a branch was refused.
#[derive(Debug, Error, PartialEq)]
pub enum ByFactError {
    #[error("a branch on `{fact}` needs at least one variant")]
    NoVariants { fact: String },
    #[error(
        "the branch on `{fact}` needs one graph for every value, but `{value}` needs another than `{first}`"
    )]
    GraphsDiffer {
        fact: String,
        first: String,
        value: String,
    },
}

/// One behavior per value of a `Name` fact.
#[derive(Clone, Debug)]
pub struct ByFact {
    fact: String,
    variants: BTreeMap<String, Arc<dyn Behavior>>,
    graph: Graph,
    name: String,
}

impl ByFact {
    /// Checks there is a variant and that every variant needs one graph.
    pub fn new(
        fact: impl Into<String>,
        variants: BTreeMap<String, Arc<dyn Behavior>>,
    ) -> Result<ByFact, ByFactError> {
        let fact = fact.into();
        let Some((first, b)) = variants.iter().next() else {
            return Err(ByFactError::NoVariants { fact });
        };
        let graph = b.required_graph().clone();
        if let Some((value, _)) = variants.iter().find(|(_, v)| v.required_graph() != &graph) {
            return Err(ByFactError::GraphsDiffer {
                fact,
                first: first.clone(),
                value: value.clone(),
            });
        }
        let name = b.name().to_string();
        Ok(ByFact {
            fact,
            variants,
            graph,
            name,
        })
    }

    /// The fact the branch reads.
    pub fn fact(&self) -> &str {
        &self.fact
    }

    /// The variant for `value`, if the branch has one.
    pub fn variant(&self, value: &str) -> Option<&Arc<dyn Behavior>> {
        self.variants.get(value)
    }

    fn chosen(&self, ctx: &BehaviorContext<'_>) -> Option<&Arc<dyn Behavior>> {
        ctx.facts
            .name(&self.fact)
            .and_then(|v| self.variants.get(v))
    }
}

impl Behavior for ByFact {
    fn name(&self) -> &str {
        &self.name
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    /// The known value's variant; ûᵢ = 0 while the fact is unknown (or
    /// names a value with no variant).
    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        self.chosen(ctx)
            .map_or(Vec2::zeros(), |b| b.nominal_control(ctx))
    }

    fn cell(&self, ctx: &BehaviorContext<'_>) -> Option<Vec<Vec<Vec2>>> {
        self.chosen(ctx).and_then(|b| b.cell(ctx))
    }

    fn hand_over(&self, ctx: &BehaviorContext<'_>) -> Option<HandOverAsk> {
        self.chosen(ctx).and_then(|b| b.hand_over(ctx))
    }

    /// The known value's variant's test; not done while the fact is unknown.
    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.chosen(ctx).is_some_and(|b| b.is_complete(ctx))
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.variants
            .values()
            .next()
            .map(|b| b.parameters())
            .unwrap_or_default()
    }

    /// Every variant without them (one graph for all, as when built).
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        if !lost.iter().any(|&a| self.graph.contains_node(a)) {
            return Without::SameLaw;
        }
        let mut variants = BTreeMap::new();
        for (value, b) in &self.variants {
            match mission_kit::behavior::without(b, lost) {
                Ok(b) => variants.insert(value.clone(), b),
                Err(why) => {
                    return Without::Cannot(format!("when `{}` is {value}: {why}", self.fact));
                }
            };
        }
        match ByFact::new(self.fact.clone(), variants) {
            Ok(b) => Without::Replaced(Arc::new(b)),
            Err(e) => Without::Cannot(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GoToGoal, Hold};
    use mission_kit::facts::{Fact, FactValue, Facts};
    use mission_kit::ids::AgentId;

    fn goal(x: f64) -> Arc<dyn Behavior> {
        Arc::new(
            GoToGoal::new(
                Graph::empty([AgentId(1)]),
                BTreeMap::from([(AgentId(1), Vec2::new(x, 0.0))]),
                0.2,
                0.01,
            )
            .unwrap(),
        )
    }

    fn ctx(facts: &Facts) -> BehaviorContext<'_> {
        BehaviorContext {
            me: AgentId(1),
            position: Vec2::zeros(),
            heading: 0.0,
            elapsed: 0.0,
            neighbors: &[],
            facts,
        }
    }

    #[test]
    fn runs_the_variant_of_the_known_value_and_holds_before() {
        let b = ByFact::new(
            "target",
            BTreeMap::from([("east".to_string(), goal(1.0)), ("west".into(), goal(-1.0))]),
        )
        .unwrap();
        let mut facts = Facts::new();
        assert_eq!(b.nominal_control(&ctx(&facts)), Vec2::zeros());
        assert!(!b.is_complete(&ctx(&facts)));
        facts.learn(
            "target",
            Fact {
                value: FactValue::Name("west".into()),
                learned_at: 1.0,
                by: AgentId(2),
                tracking: false,
            },
        );
        assert!(b.nominal_control(&ctx(&facts)).x < 0.0);
    }

    #[test]
    fn variants_must_share_their_graph() {
        let other: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 2)]), 0.0));
        let err = ByFact::new(
            "target",
            BTreeMap::from([("a".to_string(), goal(1.0)), ("b".into(), other)]),
        )
        .unwrap_err();
        assert!(matches!(err, ByFactError::GraphsDiffer { .. }), "{err}");
        assert!(ByFact::new("target", BTreeMap::new()).is_err());
    }
}
