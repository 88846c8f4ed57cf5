//! [`Until`]: a team's behavior that is done when the team knows a fact,
//! and not before, whatever its own test says (docs/design.md §7).
//!
//! A stage's `until` stops every team of the stage once the fact is known.
//! A team's `until` is the other way round: the team keeps running its
//! behavior *until* it learns the fact. Securing a Building's security
//! ring circles the target until the rescue team, back from the building,
//! brings it the news of the subject (a team out of radio range of the
//! other learns nothing before they meet again).

use mission_kit::behavior::{Behavior, BehaviorContext, Keep, Parameter, Without};
use mission_kit::facts::Facts;
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use mission_kit::map::HandOverAsk;
use std::collections::BTreeSet;
use std::sync::Arc;

/// `inner`, done exactly when the agent knows `fact` (module docs).
#[derive(Clone, Debug)]
pub struct Until {
    inner: Arc<dyn Behavior>,
    fact: String,
}

impl Until {
    pub fn new(inner: Arc<dyn Behavior>, fact: impl Into<String>) -> Self {
        Until {
            inner,
            fact: fact.into(),
        }
    }

    /// The fact that ends it.
    pub fn fact(&self) -> &str {
        &self.fact
    }
}

impl Behavior for Until {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn name_for(&self, me: AgentId) -> &str {
        self.inner.name_for(me)
    }

    fn required_graph(&self) -> &Graph {
        self.inner.required_graph()
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        self.inner.nominal_control(ctx)
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        ctx.facts.is_known(&self.fact)
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.inner.parameters()
    }

    fn keeps(&self) -> &[Keep] {
        self.inner.keeps()
    }

    fn cell(&self, ctx: &BehaviorContext<'_>) -> Option<Vec<Vec<Vec2>>> {
        self.inner.cell(ctx)
    }

    fn hand_over(&self, ctx: &BehaviorContext<'_>) -> Option<HandOverAsk> {
        self.inner.hand_over(ctx)
    }

    fn resolve(&self, view: &Facts) -> Option<Arc<dyn Behavior>> {
        let inner = self.inner.resolve(view)?;
        Some(Arc::new(Until::new(inner, self.fact.clone())))
    }

    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        match mission_kit::behavior::without(&self.inner, lost) {
            Ok(inner) if Arc::ptr_eq(&inner, &self.inner) => Without::SameLaw,
            Ok(inner) => Without::Replaced(Arc::new(Until::new(inner, self.fact.clone()))),
            Err(why) => Without::Cannot(why),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Hold;
    use mission_kit::facts::{Fact, FactValue};

    #[test]
    fn done_when_the_fact_is_known_and_not_before() {
        let done_at_once: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 2)]), 0.0));
        let b = Until::new(done_at_once, "subject.position");
        let mut facts = Facts::new();
        let ctx = |facts: &Facts| -> bool {
            b.is_complete(&BehaviorContext {
                me: AgentId(1),
                position: Vec2::zeros(),
                heading: 0.0,
                elapsed: 100.0,
                neighbors: &[],
                facts,
            })
        };
        assert!(!ctx(&facts), "its own test does not end it");
        facts.learn(
            "subject.position",
            Fact {
                value: FactValue::Point([1.0, 2.0]),
                learned_at: 3.0,
                by: AgentId(2),
                tracking: true,
            },
        );
        assert!(ctx(&facts));
        // Without agent 2: the inner behavior's graph without it, still Until.
        let w = mission_kit::behavior::without(
            &(Arc::new(b.clone()) as Arc<dyn Behavior>),
            &[AgentId(2)].into(),
        )
        .unwrap();
        assert!(!w.required_graph().contains_node(AgentId(2)));
        assert!(!w.is_complete(&BehaviorContext {
            me: AgentId(1),
            position: Vec2::zeros(),
            heading: 0.0,
            elapsed: 100.0,
            neighbors: &[],
            facts: Facts::none(),
        }));
    }
}
