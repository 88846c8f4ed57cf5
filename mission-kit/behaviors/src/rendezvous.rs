use mission_kit::AgentId;
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use std::collections::BTreeSet;
use std::sync::Arc;

/// Rendezvous by the consensus protocol ûᵢ = k Σⱼ∈𝒩ᵢ (xⱼ − xᵢ) over the
/// required graph (connected ⇒ all agents meet at the average of their
/// starting points). Agent i is done when every required neighbour it hears
/// is within `epsilon` and it hears all of them.
#[derive(Clone, Debug)]
pub struct Rendezvous {
    pub graph: Graph,
    pub gain: f64,
    pub epsilon: f64,
}

impl Rendezvous {
    pub fn new(graph: Graph, gain: f64, epsilon: f64) -> Self {
        Rendezvous {
            graph,
            gain,
            epsilon,
        }
    }
}

impl Behavior for Rendezvous {
    fn name(&self) -> &str {
        "rendezvous"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let mut u = Vec2::zeros();
        for j in self.graph.neighbors(ctx.me) {
            if let Some(n) = ctx.neighbor(j) {
                u += n.position - ctx.position;
            }
        }
        u * self.gain
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.graph.neighbors(ctx.me).all(|j| {
            ctx.neighbor(j)
                .is_some_and(|n| (n.position - ctx.position).norm() <= self.epsilon)
        })
    }

    /// The same consensus over the graph without the lost: a robot is done
    /// when the neighbours it has left are near (the default would keep
    /// waiting for the lost ones, since its completion test reads its own
    /// graph).
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        Without::Replaced(Arc::new(Rendezvous {
            graph: self.graph.without(lost),
            ..self.clone()
        }))
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![
            Parameter {
                name: "gain",
                value: self.gain,
                unit: "1/s",
                meaning: "consensus gain k",
            },
            Parameter {
                name: "epsilon",
                value: self.epsilon,
                unit: "m",
                meaning: "distance to every required neighbour that counts as met",
            },
        ]
    }
}
