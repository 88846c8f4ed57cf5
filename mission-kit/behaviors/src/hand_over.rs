//! [`HandOver`]: a team waits at a door to be moved between the two scales
//! of a two-scale map (a building and its inset, docs/design.md §6).

use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::{Polygon, Vec2};
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use mission_kit::map::HandOverAsk;
use std::collections::BTreeSet;
use std::sync::Arc;

/// Hand the team over between building `building`'s door and its inset's:
/// ûᵢ = 0 (the team holds where it stands, its graph kept), and each agent
/// asks the world to move the team ([`HandOverAsk`] with the team's size,
/// the nodes of the required graph) until it finds itself on the other
/// side. Complete when agent i is inside the inset's yard (`inward`) or
/// outside it (outward). The world moves the whole team at once and
/// rigidly, so the graph stays as it was.
///
/// Losing a member shrinks the team (the graph without it) and so the size
/// asked for: the robots left are moved without the lost one's robot.
#[derive(Clone, Debug)]
pub struct HandOver {
    graph: Graph,
    building: u16,
    inward: bool,
    yard: Polygon,
}

impl HandOver {
    /// The team of `graph`'s nodes handed over into (`inward`) or out of
    /// the inset of building `building`, whose yard is `yard`.
    pub fn new(graph: Graph, building: u16, inward: bool, yard: Polygon) -> Self {
        HandOver {
            graph,
            building,
            inward,
            yard,
        }
    }

    fn across(&self, x: Vec2) -> bool {
        self.yard.contains(x) == self.inward
    }
}

impl Behavior for HandOver {
    fn name(&self) -> &str {
        "hand-over"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, _ctx: &BehaviorContext<'_>) -> Vec2 {
        Vec2::zeros()
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.across(ctx.position)
    }

    fn hand_over(&self, ctx: &BehaviorContext<'_>) -> Option<HandOverAsk> {
        let team_size = u16::try_from(self.graph.nodes().count()).ok()?;
        (!self.across(ctx.position)).then_some(HandOverAsk {
            building: self.building,
            inward: self.inward,
            team_size,
        })
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![
            Parameter::new(
                "building",
                f64::from(self.building),
                "index",
                "the map building whose doors the team crosses between",
            ),
            Parameter::new(
                "inward",
                f64::from(u8::from(self.inward)),
                "1/0",
                "1 into the inset, 0 out of it",
            ),
        ]
    }

    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        Without::Replaced(Arc::new(HandOver {
            graph: self.graph.without(lost),
            ..self.clone()
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::facts::Facts;

    fn yard() -> Polygon {
        Polygon::rectangle(Vec2::new(0.0, 2.0), Vec2::new(2.0, 4.0))
    }

    fn ctx<'a>(me: u32, position: Vec2, facts: &'a Facts) -> BehaviorContext<'a> {
        BehaviorContext {
            me: AgentId(me),
            position,
            heading: 0.0,
            elapsed: 0.0,
            neighbors: &[],
            facts,
        }
    }

    #[test]
    fn each_agent_asks_until_it_is_across_then_is_done() {
        let facts = Facts::default();
        let team = Graph::line(&[1, 2, 3].map(AgentId));
        let inward = HandOver::new(team.clone(), 4, true, yard());
        let street = ctx(2, Vec2::new(1.0, 1.0), &facts);
        let ask = HandOverAsk {
            building: 4,
            inward: true,
            team_size: 3,
        };
        assert_eq!(inward.hand_over(&street), Some(ask));
        assert!(!inward.is_complete(&street));
        assert_eq!(inward.nominal_control(&street), Vec2::zeros());
        let in_yard = ctx(2, Vec2::new(1.0, 3.0), &facts);
        assert_eq!(inward.hand_over(&in_yard), None);
        assert!(inward.is_complete(&in_yard));
        // Outward, the other way round.
        let outward = HandOver::new(team, 4, false, yard());
        assert_eq!(
            outward.hand_over(&in_yard),
            Some(HandOverAsk {
                inward: false,
                ..ask
            })
        );
        assert!(outward.is_complete(&street));
    }

    #[test]
    fn a_lost_member_shrinks_the_team_asked_for() {
        let facts = Facts::default();
        let b: Arc<dyn Behavior> = Arc::new(HandOver::new(
            Graph::line(&[1, 2, 3].map(AgentId)),
            0,
            true,
            yard(),
        ));
        let smaller = mission_kit::behavior::without(&b, &BTreeSet::from([AgentId(3)])).unwrap();
        let ask = smaller
            .hand_over(&ctx(1, Vec2::new(1.0, 1.0), &facts))
            .unwrap();
        assert_eq!(ask.team_size, 2);
        assert!(!smaller.required_graph().contains_node(AgentId(3)));
    }
}
