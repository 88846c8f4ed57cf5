use mission_kit::behavior::{Behavior, BehaviorContext, Parameter};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;

/// Stay put: ûᵢ = 0 for every agent, complete once the behavior has run for
/// `dwell` seconds. With a required graph, all motion during it comes from
/// the framework keeping or assembling that graph.
#[derive(Clone, Debug)]
pub struct Hold {
    pub graph: Graph,
    pub dwell: f64,
}

impl Hold {
    pub fn new(graph: Graph, dwell: f64) -> Self {
        Hold { graph, dwell }
    }
}

impl Behavior for Hold {
    fn name(&self) -> &str {
        "hold"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, _ctx: &BehaviorContext<'_>) -> Vec2 {
        Vec2::zeros()
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        ctx.elapsed >= self.dwell
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![Parameter {
            name: "dwell",
            value: self.dwell,
            unit: "s",
            meaning: "time each agent holds before it reports done",
        }]
    }
}

/// `Plan::new` (in the vocabulary crate) checked with a real behavior.
#[cfg(test)]
mod plan_tests {
    use super::Hold;
    use mission_kit::behavior::Behavior;
    use mission_kit::graph::Graph;
    use mission_kit::ids::AgentId;
    use mission_kit::plan::{Plan, PlanError};
    use std::sync::Arc;

    #[test]
    fn refuses_edges_to_agents_outside_the_team() {
        let b: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 9)]), 1.0));
        let err = Plan::new([1, 2, 3].map(AgentId), vec![b]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "behavior 0 (hold) requires an edge to agent 9, which is not in the team"
        );
        assert_eq!(Plan::new([], vec![]).unwrap_err(), PlanError::EmptyTeam);
        assert_eq!(
            Plan::new([AgentId(1)], vec![]).unwrap_err(),
            PlanError::NoBehaviors
        );
    }
}
