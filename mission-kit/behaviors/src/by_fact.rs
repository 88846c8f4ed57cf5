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
//! All variants of a branch on a sensed fact must need the same graph:
//! the sequencer assembles 𝒢ₖ before anyone may have learned the fact, so
//! 𝒢ₖ cannot depend on it.
//!
//! A branch on a *decided* fact ([`ByFact::decided`]; a role, a FIND
//! round's building, mission_kit::decision) is different: every brain
//! decides the value itself and rebuilds its plan with the branch taken
//! ([`Behavior::resolve`]), so its variants may need different graphs
//! (security ring or entry formation, by team). Until it is taken the
//! branch needs the union of its variants' graphs (more edges, never
//! fewer). A decision may also give no value, meaning nothing to do
//! ([`Absent::Done`]: a team left without a building in a round) or not
//! decidable yet ([`Absent::Wait`]: roles before the target is seen).

use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::facts::Facts;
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

/// What a branch on a decided fact does while the fact has no value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Absent {
    /// Hold and wait (the decision needs an input nobody knows yet).
    Wait,
    /// Hold and be done (the decision gave this team nothing).
    Done,
}

/// One behavior per value of a `Name` fact.
#[derive(Clone, Debug)]
pub struct ByFact {
    fact: String,
    variants: BTreeMap<String, Arc<dyn Behavior>>,
    graph: Graph,
    name: String,
    /// `Some` for a branch on a decided fact (module docs).
    decided: Option<Absent>,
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
            decided: None,
        })
    }

    /// A branch on a decided fact (module docs): variants may need
    /// different graphs; until it is taken it needs their union.
    pub fn decided(
        fact: impl Into<String>,
        variants: BTreeMap<String, Arc<dyn Behavior>>,
        absent: Absent,
    ) -> Result<ByFact, ByFactError> {
        let fact = fact.into();
        let Some(first) = variants.values().next() else {
            return Err(ByFactError::NoVariants { fact });
        };
        let name = first.name().to_string();
        let graph = (variants.values()).fold(Graph::default(), |g, b| g.union(b.required_graph()));
        Ok(ByFact {
            fact,
            variants,
            graph,
            name,
            decided: Some(absent),
        })
    }

    /// The same kind of branch over other variants.
    fn like(&self, variants: BTreeMap<String, Arc<dyn Behavior>>) -> Result<ByFact, ByFactError> {
        match self.decided {
            Some(absent) => ByFact::decided(self.fact.clone(), variants, absent),
            None => ByFact::new(self.fact.clone(), variants),
        }
    }

    /// Whether this agent is done for want of a value: a decided branch
    /// that gave it nothing to do.
    fn nothing_to_do(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.decided == Some(Absent::Done) && !ctx.facts.is_known(&self.fact)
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

    /// The first variant's, as [`Behavior::name`] is.
    fn name_for(&self, me: AgentId) -> &str {
        self.variants
            .values()
            .next()
            .map_or(&self.name, |b| b.name_for(me))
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

    /// The known value's variant's test; not done while the fact is
    /// unknown, unless it is a decision that gave nothing to do.
    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.nothing_to_do(ctx) || self.chosen(ctx).is_some_and(|b| b.is_complete(ctx))
    }

    /// A decided branch whose value `view` has: that variant (itself
    /// resolved). A decided branch that gave nothing to do: hold over no
    /// edges, done. Otherwise the branch over its variants resolved, if
    /// any of them changes.
    fn resolve(&self, view: &Facts) -> Option<Arc<dyn Behavior>> {
        if self.decided.is_some() {
            if let Some(b) = view.name(&self.fact).and_then(|v| self.variants.get(v)) {
                return Some(b.resolve(view).unwrap_or_else(|| b.clone()));
            }
            if self.decided == Some(Absent::Done) && !view.is_known(&self.fact) {
                let graph = Graph::empty(self.graph.nodes());
                return Some(Arc::new(crate::Hold::new(graph, 0.0)));
            }
        }
        let resolved: BTreeMap<String, Option<Arc<dyn Behavior>>> = (self.variants.iter())
            .map(|(v, b)| (v.clone(), b.resolve(view)))
            .collect();
        if resolved.values().all(Option::is_none) {
            return None;
        }
        let variants = (resolved.into_iter())
            .map(|(v, r)| {
                let b = r.unwrap_or_else(|| self.variants[&v].clone());
                (v, b)
            })
            .collect();
        // Variants resolved alike keep one graph; if they do not, the
        // branch stays as it was until the decision settles.
        self.like(variants)
            .ok()
            .map(|b| Arc::new(b) as Arc<dyn Behavior>)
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
        match self.like(variants) {
            Ok(b) => Without::Replaced(Arc::new(b)),
            Err(e) => Without::Cannot(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GoToGoal, Hold};
    use mission_kit::facts::{Fact, FactValue};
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

    fn named(value: &str) -> Fact {
        Fact {
            value: FactValue::Name(value.into()),
            learned_at: 0.0,
            by: AgentId(1),
            tracking: false,
        }
    }

    #[test]
    fn a_decided_branch_needs_the_union_until_it_is_taken_and_then_its_variants_graph() {
        let ring: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 2)]), 0.0));
        let line: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(2, 3)]), 0.0));
        let b = ByFact::decided(
            "roles",
            BTreeMap::from([("a b".to_string(), ring), ("b a".into(), line)]),
            Absent::Wait,
        )
        .unwrap();
        assert_eq!(b.required_graph(), &Graph::from_pairs([(1, 2), (2, 3)]));
        let mut view = Facts::new();
        assert!(b.resolve(&view).is_none());
        assert!(!b.is_complete(&ctx(&view)), "waits for the decision");
        view.set("roles", named("b a"));
        let taken = b.resolve(&view).unwrap();
        assert_eq!(taken.required_graph(), &Graph::from_pairs([(2, 3)]));
        // A value with no variant leaves the branch as it is.
        view.set("roles", named("c"));
        assert!(b.resolve(&view).is_none());
    }

    #[test]
    fn a_decision_that_gave_nothing_is_done_and_resolves_to_holding() {
        let b = ByFact::decided(
            "search-3.b",
            BTreeMap::from([("east".to_string(), goal(1.0))]),
            Absent::Done,
        )
        .unwrap();
        let none = Facts::new();
        assert!(b.is_complete(&ctx(&none)));
        assert_eq!(b.nominal_control(&ctx(&none)), Vec2::zeros());
        let held = b.resolve(&none).unwrap();
        assert_eq!(held.name(), "hold");
        assert!(held.is_complete(&ctx(&none)));
        // A sensed branch is never taken by resolve: it waits for its fact.
        let sensed =
            ByFact::new("target", BTreeMap::from([("east".to_string(), goal(1.0))])).unwrap();
        assert!(sensed.resolve(&none).is_none());
        assert!(!sensed.is_complete(&ctx(&none)));
    }

    #[test]
    fn a_sensed_branch_takes_the_decided_branches_inside_it() {
        let inner = |g: Graph| -> Arc<dyn Behavior> {
            let a: Arc<dyn Behavior> = Arc::new(Hold::new(g, 0.0));
            let b: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 3)]), 0.0));
            Arc::new(
                ByFact::decided(
                    "roles",
                    BTreeMap::from([("x".to_string(), a), ("y".into(), b)]),
                    Absent::Wait,
                )
                .unwrap(),
            )
        };
        let outer = ByFact::new(
            "target",
            BTreeMap::from([
                ("east".to_string(), inner(Graph::from_pairs([(1, 2)]))),
                ("west".into(), inner(Graph::from_pairs([(1, 2)]))),
            ]),
        )
        .unwrap();
        let mut view = Facts::new();
        view.set("roles", named("y"));
        let taken = outer.resolve(&view).unwrap();
        assert_eq!(taken.required_graph(), &Graph::from_pairs([(1, 3)]));
    }
}
