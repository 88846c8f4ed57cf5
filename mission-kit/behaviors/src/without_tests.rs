//! Behaviors for a team that lost agents (`on_agent_lost = "drop"`,
//! [`Behavior::without`]): each rebuilds itself for the robots left, or
//! says why it cannot, and a plan without them names the behavior.

use super::*;
use mission_kit::behavior::{Behavior, without};
use mission_kit::geometry::{Polygon, Vec2};
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use mission_kit::{Plan, PlanError};
use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

fn ids(v: &[u32]) -> Vec<AgentId> {
    v.iter().map(|&i| AgentId(i)).collect()
}

fn lost(v: &[u32]) -> BTreeSet<AgentId> {
    ids(v).into_iter().collect()
}

#[test]
fn a_cycle_closes_over_the_robots_left_and_needs_three() {
    let b: Arc<dyn Behavior> =
        Arc::new(CyclicPursuit::new(&ids(&[1, 2, 3, 4, 5]), Vec2::zeros(), 0.4).unwrap());
    let four = without(&b, &lost(&[3])).unwrap();
    assert_eq!(four.required_graph(), &Graph::cycle(&ids(&[1, 2, 4, 5])));
    assert_eq!(four.name(), "cyclic-pursuit");
    // Agent 2 now chases 4, a quarter turn ahead on the circle.
    let at = |angle: f64| Vec2::new(0.4 * angle.cos(), 0.4 * angle.sin());
    let heard = [mission_kit::NeighborState {
        id: AgentId(4),
        position: at(FRAC_PI_2),
    }];
    let facts = mission_kit::Facts::new();
    let ctx = mission_kit::BehaviorContext {
        me: AgentId(2),
        position: at(0.0),
        heading: 0.0,
        elapsed: 100.0,
        neighbors: &heard,
        facts: &facts,
    };
    assert!(four.is_complete(&ctx), "evenly spaced for four");
    // Untouched when none of its robots is lost: the same behavior.
    assert!(Arc::ptr_eq(&without(&b, &lost(&[9])).unwrap(), &b));
    let three = without(&b, &lost(&[1, 2])).unwrap();
    assert_eq!(three.required_graph(), &Graph::cycle(&ids(&[3, 4, 5])));
    let err = without(&b, &lost(&[1, 2, 3])).unwrap_err();
    assert!(err.contains("needs 3 robots, 2 are left"), "{err}");
}

/// A rendezvous without a robot meets over the neighbours left: the robot
/// whose only other neighbour was lost is done once the one it has left
/// is near (it had waited for the lost one).
#[test]
fn a_rendezvous_meets_over_the_neighbours_left() {
    let graph = Graph::line(&ids(&[1, 2, 3]));
    let b: Arc<dyn Behavior> = Arc::new(Rendezvous::new(graph, 1.0, 0.3));
    let two = without(&b, &lost(&[3])).unwrap();
    assert_eq!(two.required_graph(), &Graph::line(&ids(&[1, 2])));
    let heard = [mission_kit::NeighborState {
        id: AgentId(1),
        position: Vec2::new(0.2, 0.0),
    }];
    let facts = mission_kit::Facts::new();
    let ctx = mission_kit::BehaviorContext {
        me: AgentId(2),
        position: Vec2::zeros(),
        heading: 0.0,
        elapsed: 1.0,
        neighbors: &heard,
        facts: &facts,
    };
    assert!(!b.is_complete(&ctx), "with 3 in its graph, 2 waits for it");
    assert!(two.is_complete(&ctx));
    assert_eq!(two.nominal_control(&ctx), Vec2::new(0.2, 0.0));
}

#[test]
fn a_tree_is_joined_again_round_a_lost_follower_or_leader() {
    let chain = |order: &[u32]| -> Arc<dyn Behavior> {
        Arc::new(LeaderFollower::chain(&ids(order), Vec2::new(1.0, 0.0), 0.3, 0.15, 0.2).unwrap())
    };
    let b = chain(&[1, 2, 3, 4]);
    // A lost follower: its child follows its parent.
    let g = without(&b, &lost(&[2])).unwrap();
    assert_eq!(g.required_graph(), &Graph::from_pairs([(1, 3), (3, 4)]));
    // A lost leader: its child leads.
    let g = without(&b, &lost(&[1])).unwrap();
    assert_eq!(g.required_graph(), &Graph::from_pairs([(2, 3), (3, 4)]));
    let g = without(&b, &lost(&[1, 2])).unwrap();
    assert_eq!(g.required_graph(), &Graph::from_pairs([(3, 4)]));
    // A star: the lost leader's first child leads, the others follow it.
    let mut star = Graph::from_pairs([(1, 2), (1, 3), (1, 4)]);
    star.add_node(AgentId(1));
    let b: Arc<dyn Behavior> =
        Arc::new(LeaderFollower::new(star, AgentId(1), Vec2::zeros(), 0.3, 0.15, 0.2).unwrap());
    let g = without(&b, &lost(&[1])).unwrap();
    assert_eq!(g.required_graph(), &Graph::from_pairs([(2, 3), (2, 4)]));
    let err = without(&chain(&[1, 2]), &lost(&[1, 2])).unwrap_err();
    assert!(err.contains("every robot of the tree was lost"), "{err}");
}

#[test]
fn a_formation_keeps_the_distances_left_and_hands_a_lost_leaders_goal_on() {
    let shape: BTreeMap<AgentId, Vec2> = [
        (1, Vec2::new(0.35, 0.0)),
        (2, Vec2::new(0.175, 0.303)),
        (3, Vec2::new(-0.175, 0.303)),
        (4, Vec2::new(-0.35, 0.0)),
        (5, Vec2::zeros()),
    ]
    .into_iter()
    .map(|(i, p)| (AgentId(i), p))
    .collect();
    let graph = Graph::from_pairs([(1, 2), (2, 3), (3, 4), (4, 5), (5, 1), (2, 5), (3, 5)]);
    let f =
        FormationWithLeader::from_shape(graph, &shape, AgentId(1), Vec2::new(0.9, 0.0)).unwrap();
    let d25 = f.distance(AgentId(2), AgentId(5)).unwrap();
    let b: Arc<dyn Behavior> = Arc::new(f);
    let g = without(&b, &lost(&[3])).unwrap();
    assert_eq!(
        g.required_graph(),
        &Graph::from_pairs([(1, 2), (4, 5), (5, 1), (2, 5)])
    );
    let params = g.parameters();
    assert_eq!(params, b.parameters(), "same gains and tolerances");
    // The leader lost: robot 2, the lowest id left, is pulled to the goal.
    let g = without(&b, &lost(&[1])).unwrap();
    let leader = |g: &Arc<dyn Behavior>| {
        let p = g.parameters();
        p.iter().find(|p| p.name == "leader").unwrap().value
    };
    assert_eq!((leader(&b), leader(&g)), (1.0, 2.0));
    assert_eq!(
        g.required_graph(),
        &Graph::from_pairs([(2, 3), (3, 4), (4, 5), (2, 5), (3, 5)])
    );
    let facts = mission_kit::Facts::new();
    let at_goal = mission_kit::BehaviorContext {
        me: AgentId(2),
        position: Vec2::new(0.9, 0.0),
        heading: 0.0,
        elapsed: 0.0,
        neighbors: &[],
        facts: &facts,
    };
    let away = mission_kit::BehaviorContext {
        position: Vec2::new(0.5, 0.0),
        ..at_goal
    };
    assert_eq!(g.nominal_control(&at_goal), Vec2::zeros());
    assert!(g.nominal_control(&away).x > 0.0, "pulled towards the goal");
    assert_eq!(b.nominal_control(&away), Vec2::zeros(), "2 followed before");
    let err = without(&b, &lost(&[1, 2, 3, 4, 5])).unwrap_err();
    assert!(
        err.contains("every robot of the formation was lost"),
        "{err}"
    );
    assert!(d25 > 0.34, "{d25}");
}

#[test]
fn a_patrol_closes_up_and_a_ring_shortens_its_lead() {
    let outline = Polygon::rectangle(Vec2::new(-1.0, -0.5), Vec2::new(1.0, 0.5));
    let p = PerimeterPatrol::new(
        &ids(&[1, 2, 3, 4]),
        &outline,
        0.25,
        Vec2::new(-1.25, 0.0),
        0.3,
        0.15,
        0.2,
    )
    .unwrap();
    let s3 = p.reference_s(AgentId(3), 1.0).unwrap();
    let b: Arc<dyn Behavior> = Arc::new(p);
    let g = without(&b, &lost(&[2])).unwrap();
    assert_eq!(g.required_graph(), &Graph::line(&ids(&[1, 3, 4])));
    let left = g.nominal_control(&mission_kit::BehaviorContext {
        me: AgentId(3),
        position: Vec2::new(-1.25, 0.0),
        heading: 0.0,
        elapsed: 1.0,
        neighbors: &[],
        facts: &mission_kit::Facts::new(),
    });
    assert!(left.x.is_finite() && left.y.is_finite());
    // Agent 3 takes agent 2's place in the file: one spacing further on.
    let before = s3;
    let p2 = PerimeterPatrol::new(
        &ids(&[1, 3, 4]),
        &outline,
        0.25,
        Vec2::new(-1.25, 0.0),
        0.3,
        0.15,
        0.2,
    )
    .unwrap();
    assert!((p2.reference_s(AgentId(3), 1.0).unwrap() - (before + 0.3)).abs() < 1e-9);

    // A ring of four whose lead r/2 would let the subject out of a
    // triangle (limit r·cos(π/3) = r/2): the lead is shortened.
    let ring: Arc<dyn Behavior> = Arc::new(
        Containment::new(
            &ids(&[5, 6, 7, 8]),
            "subject",
            Vec2::new(2.0, 0.0),
            0.4,
            0.1,
        )
        .unwrap(),
    );
    let three = without(&ring, &lost(&[6])).unwrap();
    assert_eq!(three.required_graph(), &Graph::cycle(&ids(&[5, 7, 8])));
    let lead = (three.parameters().into_iter())
        .find(|p| p.name == "lead")
        .map(|p| p.value);
    let limit = 0.4 * (std::f64::consts::PI / 3.0).cos();
    assert!(
        lead.is_some_and(|l| (l - 0.9 * limit).abs() < 1e-12),
        "{lead:?}"
    );
    assert!(without(&ring, &lost(&[6, 7])).is_err());
}

#[test]
fn a_stage_drops_per_team_and_a_plan_names_what_cannot_go_on() {
    let hold = |pairs: &[(u32, u32)]| -> Arc<dyn Behavior> {
        Arc::new(Hold::new(Graph::from_pairs(pairs.iter().copied()), 0.0))
    };
    let part = |team: &str, members: &[u32], b| TeamPart {
        team: team.into(),
        members: ids(members).into_iter().collect(),
        behavior: b,
    };
    let stage: Arc<dyn Behavior> = Arc::new(
        Stage::new(
            "split",
            vec![
                part("a", &[1, 2], hold(&[(1, 2)])),
                part("b", &[3], hold(&[])),
            ],
            None,
        )
        .unwrap(),
    );
    let g = without(&stage, &lost(&[3])).unwrap();
    assert_eq!(g.required_graph(), &Graph::from_pairs([(1, 2)]));
    let g = without(&stage, &lost(&[2])).unwrap();
    assert_eq!(g.required_graph().edge_count(), 0);

    let pursuit: Arc<dyn Behavior> =
        Arc::new(CyclicPursuit::new(&ids(&[1, 2, 3]), Vec2::zeros(), 0.4).unwrap());
    let plan = Plan::new(ids(&[1, 2, 3]), vec![stage, pursuit]).unwrap();
    let smaller = plan.without(&lost(&[3])).unwrap_err();
    assert_eq!(
        smaller,
        PlanError::CannotDrop {
            index: 1,
            name: "cyclic-pursuit".into(),
            lost: "agent 3".into(),
            why: "a cyclic pursuit needs 3 robots, 2 are left".into(),
        }
    );
    assert_eq!(
        smaller.to_string(),
        "behavior 1 (cyclic-pursuit) cannot go on without agent 3: \
         a cyclic pursuit needs 3 robots, 2 are left"
    );
    let hold_only = Plan::new(ids(&[1, 2, 3]), vec![hold(&[(1, 2), (2, 3)])]).unwrap();
    let two = hold_only.without(&lost(&[2])).unwrap();
    assert_eq!(two.team().collect::<Vec<_>>(), ids(&[1, 3]));
    assert_eq!(two.required_graph(0).edge_count(), 0);
}
