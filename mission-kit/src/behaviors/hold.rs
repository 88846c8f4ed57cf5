use crate::behavior::{Behavior, BehaviorContext, Parameter};
use crate::geometry::Vec2;
use crate::graph::Graph;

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
