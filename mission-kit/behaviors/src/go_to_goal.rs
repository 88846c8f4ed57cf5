//! Go-to-goal: every agent drives to its own goal point.
//!
//! # The law
//! ```text
//! ûᵢ = sat_v(k (gᵢ − xᵢ))
//! ```
//! the saturated proportional law ([`super::go_to_point`]): straight to
//! the goal at speed v, then an exponential approach once within v/k. Each
//! agent uses only its own position and goal; the framework's barrier QP
//! adds collision avoidance and keeps the required graph.
//!
//! # Required graph and completion
//! The graph the caller gives (the links the team must keep on the way).
//! Agent i is done when ‖xᵢ − gᵢ‖ ≤ ε. An agent without a goal holds
//! (û = 0) and is done at once.

use super::control::{NotPositive, finite, go_to_point, positive};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeMap;
use thiserror::Error;

/// Why a go-to-goal was refused.
#[derive(Debug, Error, PartialEq)]
pub enum GoToGoalError {
    #[error("the goal of {0} is not a finite point")]
    BadGoal(AgentId),
    #[error(transparent)]
    Parameter(#[from] NotPositive),
}

/// Each agent to its own goal (see the module docs for the law).
#[derive(Clone, Debug)]
pub struct GoToGoal {
    graph: Graph,
    goals: BTreeMap<AgentId, Vec2>,
    gain: f64,
    max_speed: f64,
    epsilon: f64,
}

impl GoToGoal {
    /// Agents drive to `goals` at up to `max_speed` (m/s), done within
    /// `epsilon` (m), keeping `graph`. Gain k = 1/s; see [`Self::with_gain`].
    pub fn new(
        graph: Graph,
        goals: BTreeMap<AgentId, Vec2>,
        max_speed: f64,
        epsilon: f64,
    ) -> Result<Self, GoToGoalError> {
        if let Some((&id, _)) = goals.iter().find(|(_, g)| !finite(**g)) {
            return Err(GoToGoalError::BadGoal(id));
        }
        Ok(GoToGoal {
            graph,
            goals,
            gain: 1.0,
            max_speed: positive("max_speed", max_speed)?,
            epsilon: positive("epsilon", epsilon)?,
        })
    }

    /// The same behavior with proportional gain `gain` (1/s).
    pub fn with_gain(mut self, gain: f64) -> Result<Self, GoToGoalError> {
        self.gain = positive("gain", gain)?;
        Ok(self)
    }

    /// gᵢ, if agent `id` has a goal.
    pub fn goal(&self, id: AgentId) -> Option<Vec2> {
        self.goals.get(&id).copied()
    }

    pub fn goals(&self) -> &BTreeMap<AgentId, Vec2> {
        &self.goals
    }

    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }

    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }
}

impl Behavior for GoToGoal {
    fn name(&self) -> &str {
        "go-to-goal"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        match self.goal(ctx.me) {
            Some(g) => go_to_point(ctx.position, g, self.gain, self.max_speed),
            None => Vec2::zeros(),
        }
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.goal(ctx.me)
            .is_none_or(|g| (ctx.position - g).norm() <= self.epsilon)
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![
            Parameter {
                name: "gain",
                value: self.gain,
                unit: "1/s",
                meaning: "k, proportional gain towards the goal",
            },
            Parameter {
                name: "max_speed",
                value: self.max_speed,
                unit: "m/s",
                meaning: "v, saturation of the nominal control",
            },
            Parameter {
                name: "epsilon",
                value: self.epsilon,
                unit: "m",
                meaning: "distance to the goal that counts as arrived",
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids, lone_context};
    use mission_kit::facts::Facts;

    #[test]
    fn refuses_bad_parameters() {
        let g = Graph::empty(ids(2));
        let mut goals = BTreeMap::new();
        goals.insert(AgentId(2), Vec2::new(f64::NAN, 0.0));
        assert_eq!(
            GoToGoal::new(g.clone(), goals, 0.2, 0.01).unwrap_err(),
            GoToGoalError::BadGoal(AgentId(2))
        );
        assert!(matches!(
            GoToGoal::new(g.clone(), BTreeMap::new(), 0.0, 0.01),
            Err(GoToGoalError::Parameter(NotPositive {
                name: "max_speed",
                ..
            }))
        ));
        assert!(GoToGoal::new(g.clone(), BTreeMap::new(), 0.2, -1.0).is_err());
        let ok = GoToGoal::new(g, BTreeMap::new(), 0.2, 0.01).unwrap();
        assert!(ok.with_gain(f64::INFINITY).is_err());
    }

    #[test]
    fn an_agent_without_goal_holds_and_is_done() {
        let b = GoToGoal::new(Graph::empty(ids(1)), BTreeMap::new(), 0.2, 0.01).unwrap();
        let ctx = lone_context(AgentId(1), Vec2::new(1.0, 2.0), 0.0, &[], Facts::none());
        assert_eq!(b.nominal_control(&ctx), Vec2::zeros());
        assert!(b.is_complete(&ctx));
        // On its goal: zero control, no NaN.
        let goals = BTreeMap::from([(AgentId(1), Vec2::new(1.0, 2.0))]);
        let b = GoToGoal::new(Graph::empty(ids(1)), goals, 0.2, 0.01).unwrap();
        assert_eq!(b.nominal_control(&ctx), Vec2::zeros());
        assert!(b.is_complete(&ctx));
    }

    #[test]
    fn six_agents_reach_their_goals_from_spread_starts() {
        let team = ids(6);
        for seed in 0..30 {
            let mut rng = TestRng::new(seed);
            let starts = rng.spread(6, 1.5, 0.05);
            let goals: BTreeMap<AgentId, Vec2> =
                team.iter().copied().zip(rng.spread(6, 1.5, 0.05)).collect();
            let b = GoToGoal::new(Graph::line(&team), goals.clone(), 0.2, 0.01).unwrap();
            let mut sim = Sim::new(&team, starts, 0.01, 0.2);
            // Straight lines of at most 3·√2 m at 0.2 m/s: about 21 s, plus
            // the exponential tail.
            assert!(sim.run_until_complete(&b, 4000), "seed {seed}");
            for (i, id) in team.iter().enumerate() {
                assert!((sim.x[i] - goals[id]).norm() <= 0.01, "seed {seed} {id}");
            }
        }
    }
}
