//! Persistent coverage by beacons: some robots drive to given spots and
//! stay there (relays, sentries), while the rest run another behavior.
//!
//! # The law
//! A beacon b with spot y_b runs go-to-goal ([`super::GoToGoal`]),
//! û_b = sat_v(k (y_b − x_b)), which holds it on the spot once there (the
//! law is zero at the goal, and pulls it back if the framework's barrier
//! pushed it off). Every other agent runs the given behavior unchanged.
//!
//! # Required graph and completion
//! The other behavior's graph, with the beacons as (possibly isolated)
//! nodes. A beacon is done as soon as it is within ε of its spot; the
//! others are done when their behavior says so (a [`super::Hold`] with
//! dwell 0 makes the stage end once the beacons are placed). A beacon
//! may wait for the others ([`PersistentCoverage::waiting`]): then it is
//! done only once it also hears one of them. A relay left at the base is
//! alone in its stage's graph, so its consensus runs apart from its
//! team's; done at once in the stage that brings the team back, it would
//! go on through the plan ahead of them and start assembling, alone, the
//! edge that joins it to them again, drawn out towards a team still at
//! work (docs/design.md §7). Waiting there, it stays until they are back.
//! The others are whoever runs `others` now: a drop takes a lost robot
//! out of them, and the beacon waits for the rest.

use super::go_to_goal::{GoToGoal, GoToGoalError};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// Beacons hold spots; the others run `others` (module docs). The error
/// type is [`GoToGoalError`]: the beacons' part is a go-to-goal.
#[derive(Clone, Debug)]
pub struct PersistentCoverage {
    beacons: GoToGoal,
    others: Arc<dyn Behavior>,
    graph: Graph,
    /// Beacons done only once they hear one of the others.
    waiting: BTreeSet<AgentId>,
}

impl PersistentCoverage {
    /// Beacons (the keys of `spots`) go to their spots at up to `max_speed`,
    /// done within `epsilon`; every other agent runs `others`.
    pub fn new(
        spots: BTreeMap<AgentId, Vec2>,
        others: Arc<dyn Behavior>,
        max_speed: f64,
        epsilon: f64,
    ) -> Result<Self, GoToGoalError> {
        let mut graph = others.required_graph().clone();
        for &b in spots.keys() {
            graph.add_node(b);
        }
        let beacons = GoToGoal::new(
            Graph::empty(spots.keys().copied()),
            spots,
            max_speed,
            epsilon,
        )?;
        Ok(PersistentCoverage {
            beacons,
            others,
            graph,
            waiting: BTreeSet::new(),
        })
    }

    /// Beacon `beacon` is done only once it also hears one of the others
    /// (module docs); no change if `beacon` is not a beacon.
    pub fn waiting(mut self, beacon: AgentId) -> Self {
        if self.is_beacon(beacon) {
            self.waiting.insert(beacon);
        }
        self
    }

    /// Whether `ctx.me`, a waiting beacon, hears one of the others.
    fn hears_the_others(&self, ctx: &BehaviorContext<'_>) -> bool {
        let others = self.others.required_graph();
        (ctx.neighbors.iter()).any(|n| !self.is_beacon(n.id) && others.contains_node(n.id))
    }

    /// Whether `id` is a beacon.
    pub fn is_beacon(&self, id: AgentId) -> bool {
        self.beacons.goal(id).is_some()
    }

    /// The spot of beacon `id`.
    pub fn spot(&self, id: AgentId) -> Option<Vec2> {
        self.beacons.goal(id)
    }

    /// What the non-beacons run.
    pub fn others(&self) -> &dyn Behavior {
        self.others.as_ref()
    }
}

impl Behavior for PersistentCoverage {
    fn name(&self) -> &str {
        "persistent-coverage"
    }

    /// A beacon's part is the persistent coverage; the others run theirs.
    fn name_for(&self, me: AgentId) -> &str {
        if self.is_beacon(me) {
            self.name()
        } else {
            self.others.name_for(me)
        }
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        if self.is_beacon(ctx.me) {
            self.beacons.nominal_control(ctx)
        } else {
            self.others.nominal_control(ctx)
        }
    }

    fn cell(&self, ctx: &BehaviorContext<'_>) -> Option<Vec<Vec<Vec2>>> {
        if self.is_beacon(ctx.me) {
            self.beacons.cell(ctx)
        } else {
            self.others.cell(ctx)
        }
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        if self.is_beacon(ctx.me) {
            let waits = self.waiting.contains(&ctx.me);
            self.beacons.is_complete(ctx) && (!waits || self.hears_the_others(ctx))
        } else {
            self.others.is_complete(ctx)
        }
    }

    /// The beacons left keep their spots (and their waiting); the others
    /// run theirs without the lost, or the coverage cannot go on if that
    /// cannot. With no beacon left it is the others' behavior.
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        let touches = |g: &Graph| lost.iter().any(|&a| g.contains_node(a));
        if !touches(&self.graph) {
            return Without::SameLaw;
        }
        let others = match mission_kit::behavior::without(&self.others, lost) {
            Ok(b) => b,
            Err(why) => return Without::Cannot(why),
        };
        let spots: BTreeMap<AgentId, Vec2> = (self.beacons.goals().iter())
            .filter(|(id, _)| !lost.contains(id))
            .map(|(&id, &y)| (id, y))
            .collect();
        if spots.is_empty() {
            return Without::Replaced(others);
        }
        let (v, eps) = (self.beacons.max_speed(), self.beacons.epsilon());
        match PersistentCoverage::new(spots, others, v, eps) {
            Ok(mut b) => {
                b.waiting = self.waiting.difference(lost).copied().collect();
                Without::Replaced(Arc::new(b))
            }
            Err(e) => Without::Cannot(e.to_string()),
        }
    }

    fn parameters(&self) -> Vec<Parameter> {
        let mut p = self.beacons.parameters();
        p.push(Parameter {
            name: "beacons",
            value: self.beacons.goals().len() as f64,
            unit: "1",
            meaning: "number of robots holding spots",
        });
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids};
    use crate::{Hold, Rendezvous};

    #[test]
    fn two_beacons_take_their_spots_while_the_others_meet() {
        let team = ids(5);
        let others = Arc::new(Rendezvous::new(Graph::complete(&team[2..]), 0.5, 0.02));
        let spots = BTreeMap::from([
            (AgentId(1), Vec2::new(-1.0, 1.0)),
            (AgentId(2), Vec2::new(1.0, -1.0)),
        ]);
        let b = PersistentCoverage::new(spots.clone(), others, 0.2, 0.01).unwrap();
        assert!(b.required_graph().contains_node(AgentId(1)));
        assert_eq!(b.required_graph().edge_count(), 3);
        for seed in 0..20 {
            let x = TestRng::new(60 + seed).spread(5, 1.2, 0.05);
            let mut sim = Sim::new(&team, x, 0.01, 0.2);
            sim.nominal_bound = None; // rendezvous is not saturated itself
            assert!(sim.run_until_complete(&b, 5000), "seed {seed}: {:?}", sim.x);
            for (id, y) in &spots {
                assert!((sim.x[id.index() - 1] - y).norm() <= 0.01, "seed {seed}");
            }
            // And the beacons stay put afterwards.
            sim.run_watched(&b, 500, |_| {});
            for (id, y) in &spots {
                assert!((sim.x[id.index() - 1] - y).norm() <= 0.01, "seed {seed}");
            }
        }
    }

    #[test]
    fn with_hold_the_stage_ends_once_the_beacons_are_placed() {
        let team = ids(3);
        let hold = Arc::new(Hold::new(Graph::empty(team.clone()), 0.0));
        let spots = BTreeMap::from([(AgentId(3), Vec2::new(0.5, 0.5))]);
        let b = PersistentCoverage::new(spots, hold, 0.2, 0.01).unwrap();
        let x = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(-0.5, 0.5),
        ];
        let mut sim = Sim::new(&team, x, 0.01, 0.2);
        assert!(!sim.all_complete(&b));
        assert!(sim.run_until_complete(&b, 2000));
        assert_eq!(sim.x[0], Vec2::new(0.0, 0.0));
        assert!(
            PersistentCoverage::new(
                BTreeMap::new(),
                Arc::new(Hold::new(Graph::empty([]), 0.0)),
                0.0,
                0.01
            )
            .is_err()
        );
    }

    #[test]
    fn a_waiting_relay_is_done_only_once_it_hears_one_of_the_others() {
        let team = ids(3);
        let spot = Vec2::new(0.5, 0.5);
        let spots = BTreeMap::from([(AgentId(3), spot)]);
        let others = Arc::new(Rendezvous::new(Graph::line(&team[..2]), 0.5, 0.02));
        let b = PersistentCoverage::new(spots, others, 0.2, 0.01)
            .unwrap()
            .waiting(AgentId(3))
            .waiting(AgentId(1));
        let far = [mission_kit::behavior::NeighborState {
            id: AgentId(9),
            position: Vec2::new(0.0, 0.0),
        }];
        let near = [mission_kit::behavior::NeighborState {
            id: AgentId(2),
            position: Vec2::new(0.7, 0.5),
        }];
        let at_spot = |neighbors| BehaviorContext {
            me: AgentId(3),
            position: spot,
            heading: 0.0,
            elapsed: 1.0,
            neighbors,
            facts: mission_kit::facts::Facts::none(),
        };
        // Alone, or hearing a robot that is not one of the others: not
        // done; hearing one of them: done.
        assert!(!b.is_complete(&at_spot(&[])));
        assert!(!b.is_complete(&at_spot(&far)));
        assert!(b.is_complete(&at_spot(&near)));
        // Agent 1 is no beacon: waiting is for beacons only.
        assert!(!b.is_beacon(AgentId(1)));
        assert_eq!(b.name_for(AgentId(3)), "persistent-coverage");
        assert_eq!(b.name_for(AgentId(1)), "rendezvous");
    }

    #[test]
    fn without_a_lost_robot_the_beacons_wait_for_the_rest() {
        let team = ids(4);
        let others = Arc::new(Rendezvous::new(Graph::line(&team[..3]), 0.5, 0.02));
        let spot = Vec2::new(0.5, 0.5);
        let spots = BTreeMap::from([(AgentId(4), spot)]);
        let b: Arc<dyn Behavior> = Arc::new(
            PersistentCoverage::new(spots, others, 0.2, 0.01)
                .unwrap()
                .waiting(AgentId(4)),
        );
        let heard = |id: u32| mission_kit::behavior::NeighborState {
            id: AgentId(id),
            position: Vec2::new(0.7, 0.5),
        };
        let done = |b: &Arc<dyn Behavior>, n: &[mission_kit::behavior::NeighborState]| {
            b.is_complete(&BehaviorContext {
                me: AgentId(4),
                position: spot,
                heading: 0.0,
                elapsed: 1.0,
                neighbors: n,
                facts: mission_kit::facts::Facts::none(),
            })
        };
        assert!(done(&b, &[heard(3)]));
        // 3 lost: hearing it (a stale state) no longer counts; 2 does.
        let w = mission_kit::behavior::without(&b, &[AgentId(3)].into()).unwrap();
        assert!(!w.required_graph().contains_node(AgentId(3)));
        assert!(w.required_graph().contains_node(AgentId(4)));
        assert!(!done(&w, &[heard(3)]));
        assert!(done(&w, &[heard(2)]));
        // The beacon lost: the others' behavior alone.
        let w = mission_kit::behavior::without(&b, &[AgentId(4)].into()).unwrap();
        assert_eq!(w.name(), "rendezvous");
        // Nobody of it lost: itself.
        let w = mission_kit::behavior::without(&b, &[AgentId(9)].into()).unwrap();
        assert!(Arc::ptr_eq(&w, &b));
    }
}
