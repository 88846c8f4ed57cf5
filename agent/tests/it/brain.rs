//! `AgentBrain` end to end without a network: three robots run a two-behavior
//! plan whose second graph needs an edge that is broken at the start. The
//! framework must assemble it (within Δ when the second behavior starts),
//! keep the first graph's edge, and finish the plan, with every command
//! finite and within u_max. Out-of-range positions come from a perfect
//! relay, standing in for the multi-hop gossip of the agent node.

use agent::consensus::{ConsensusRule, Mode};
use agent::{
    AgentBrain, BarrierParams, BrainConfig, FiniteTimeAlpha, NeighborReport, Percept,
    PositionEstimate,
};
use behaviors::Hold;
use mission_kit::{AgentId, Behavior, Graph, Plan, Pose, Vec2};
use std::sync::Arc;

#[test]
fn a_missing_edge_is_assembled_before_the_next_behavior_runs() {
    let team: Vec<AgentId> = (1..=3).map(AgentId).collect();
    let first: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 2), (2, 3)]), 1.0));
    let second: Arc<dyn Behavior> =
        Arc::new(Hold::new(Graph::from_pairs([(1, 2), (2, 3), (1, 3)]), 1.0));
    let plan = Arc::new(Plan::new(team.clone(), vec![first, second]).unwrap());
    let barrier = BarrierParams {
        delta: 0.5,
        connectivity: FiniteTimeAlpha::new(1.0, 0.5).unwrap(),
        u_max: Some(0.2),
        ..BarrierParams::default()
    };
    let config = BrainConfig::new(barrier, ConsensusRule::MinPlus { n: 3 });
    let mut brains: Vec<AgentBrain> = team
        .iter()
        .map(|&id| AgentBrain::new(id, plan.clone(), config.clone()))
        .collect();
    // A bent line: (1,2) and (2,3) within Δ, (1,3) at 0.8 m.
    let mut x = [
        Vec2::new(0.0, 0.0),
        Vec2::new(0.4, 0.15),
        Vec2::new(0.8, 0.0),
    ];
    let dt = 0.02;
    let mut second_started_with: Option<f64> = None;
    let mut relaxed_or_braked = 0;
    for tick in 0..5_000 {
        let time = tick as f64 * dt;
        let shared: Vec<_> = brains.iter().map(|b| b.shared()).collect();
        let mut commands = Vec::new();
        for (i, brain) in brains.iter_mut().enumerate() {
            let heard: Vec<NeighborReport> = (0..3)
                .filter(|&j| j != i && (x[i] - x[j]).norm() <= barrier.delta)
                .map(|j| NeighborReport {
                    id: team[j],
                    position: x[j],
                    consensus: shared[j],
                })
                .collect();
            // A perfect relay: out-of-range team mates' positions, fresh.
            let relayed: Vec<PositionEstimate> = (0..3)
                .filter(|&j| j != i && (x[i] - x[j]).norm() > barrier.delta)
                .map(|j| PositionEstimate {
                    id: team[j],
                    position: x[j],
                    age: 0.0,
                })
                .collect();
            let out = brain.step(&Percept {
                time,
                pose: Pose {
                    position: x[i],
                    heading: 0.0,
                },
                neighbors: &heard,
                estimates: &relayed,
                silent: &[],
            });
            assert!(out.command.x.is_finite() && out.command.y.is_finite());
            assert!(out.command.norm() <= 0.2 + 1e-9);
            if let Some(sw) = out.switched
                && sw.to.k == 1
                && sw.to.mode == Mode::Execute
                && second_started_with.is_none()
            {
                second_started_with = Some((x[0] - x[2]).norm());
            }
            commands.push(out.command);
        }
        for (xi, u) in x.iter_mut().zip(&commands) {
            *xi += u * dt;
        }
        // The first graph's edges hold throughout (up to a discretisation hair).
        assert!((x[0] - x[1]).norm() <= 0.5 + 1e-6 && (x[1] - x[2]).norm() <= 0.5 + 1e-6);
        if brains.iter().all(|b| b.phase().k == 2) {
            break;
        }
    }
    for b in &brains {
        relaxed_or_braked += b.counters().relaxed + b.counters().braked;
        assert_eq!(b.phase().k, 2, "{} did not finish the plan", b.id());
    }
    let d13 = second_started_with.expect("the second behavior started");
    assert!(
        d13 <= 0.5 + 1e-9,
        "edge (1,3) was {d13} m long when behavior 2 started"
    );
    assert_eq!(relaxed_or_braked, 0);
}

/// `on_agent_lost = "drop"` in the brain: robots 1 and 2 of a line
/// 1-2-3 whose agent 3 is gone (its robot stands still, a silent obstacle).
/// Under `continue` agent 2's assembly waits for 3 for ever; dropped, the
/// plan without 3 needs only (1, 2), and the two finish it.
#[test]
fn a_dropped_agent_leaves_the_graph_its_neighbours_wait_for() {
    let team: Vec<AgentId> = (1..=3).map(AgentId).collect();
    let line: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 2), (2, 3)]), 0.5));
    let plan = Arc::new(Plan::new(team.clone(), vec![line]).unwrap());
    let run = |on_agent_lost: mission_kit::OnAgentLost| {
        let mut config =
            BrainConfig::new(BarrierParams::default(), ConsensusRule::MinPlus { n: 3 });
        config.on_agent_lost = on_agent_lost;
        let mut brains: Vec<AgentBrain> = (team[..2].iter())
            .map(|&id| AgentBrain::new(id, plan.clone(), config.clone()))
            .collect();
        let dropped: Vec<bool> = (brains.iter_mut())
            .map(|b| b.drop_agent(AgentId(3)).unwrap())
            .collect();
        let x = [Vec2::new(0.0, 0.0), Vec2::new(0.3, 0.0)];
        let stopped = [mission_kit::NeighborState {
            id: AgentId(3),
            position: Vec2::new(0.6, 0.0),
        }];
        for tick in 0..500 {
            let shared: Vec<_> = brains.iter().map(|b| b.shared()).collect();
            for (i, brain) in brains.iter_mut().enumerate() {
                let other = NeighborReport {
                    id: team[1 - i],
                    position: x[1 - i],
                    consensus: shared[1 - i],
                };
                let out = brain.step(&Percept {
                    time: tick as f64 * 0.02,
                    pose: Pose {
                        position: x[i],
                        heading: 0.0,
                    },
                    neighbors: &[other],
                    estimates: &[],
                    silent: &stopped,
                });
                assert!(out.command.norm() <= 0.2 + 1e-9);
            }
        }
        let finished = brains.iter().all(|b| b.phase().k >= 1);
        (
            dropped,
            finished,
            brains[1].plan().required_graph(0).clone(),
        )
    };
    let (dropped, finished, graph) = run(mission_kit::OnAgentLost::Continue);
    assert_eq!(dropped, [false, false]);
    assert!(!finished, "under continue agent 2 waits for agent 3");
    assert_eq!(graph, Graph::from_pairs([(1, 2), (2, 3)]));
    let (dropped, finished, graph) = run(mission_kit::OnAgentLost::Drop);
    assert_eq!(dropped, [true, true]);
    assert!(finished, "dropped, the two finish the plan");
    assert_eq!(graph, Graph::from_pairs([(1, 2)]));
}

/// A brain that joins a running team takes up its phase with a value of 0
/// and never goes back.
#[test]
fn a_joining_brain_takes_up_its_teams_phase_and_only_forward() {
    let team: Vec<AgentId> = (1..=2).map(AgentId).collect();
    let hold = |d| -> Arc<dyn Behavior> { Arc::new(Hold::new(Graph::from_pairs([(1, 2)]), d)) };
    let plan = Arc::new(Plan::new(team, vec![hold(1.0), hold(1.0), hold(1.0)]).unwrap());
    let config = BrainConfig::new(BarrierParams::default(), ConsensusRule::MinPlus { n: 2 });
    let mut b = AgentBrain::new(AgentId(2), plan, config);
    let execute_1 = agent::consensus::Phase::new(1, Mode::Execute);
    b.join_at(execute_1, 12.0);
    assert_eq!((b.phase(), b.shared().value), (execute_1, 0.0));
    b.join_at(agent::consensus::Phase::new(0, Mode::Execute), 13.0);
    assert_eq!(b.phase(), execute_1);
}

/// A plan that decides at run time (mission_kit::decision): the brain
/// takes its decision from what it learns, rebuilds its plan with the
/// branch taken (the graph follows) and never shares the derived fact.
#[test]
fn a_brain_decides_from_what_it_learns_and_keeps_the_decision_to_itself() {
    use behaviors::{Absent, ByFact, DecidingTeam, Roles};
    use mission_kit::{Fact, FactValue, Facts};
    use std::collections::BTreeMap;
    let team: Vec<AgentId> = (1..=3).map(AgentId).collect();
    let hold = |pairs: &[(u32, u32)]| -> Arc<dyn Behavior> {
        Arc::new(Hold::new(Graph::from_pairs(pairs.iter().copied()), 0.5))
    };
    let branch = ByFact::decided(
        "roles",
        BTreeMap::from([
            ("t1 t2".to_string(), hold(&[(1, 2)])),
            ("t2 t1".to_string(), hold(&[(2, 3)])),
        ]),
        Absent::Wait,
    )
    .unwrap();
    let teams = vec![
        DecidingTeam {
            name: "t1".into(),
            members: [AgentId(1)].into(),
        },
        DecidingTeam {
            name: "t2".into(),
            members: [AgentId(2), AgentId(3)].into(),
        },
    ];
    let roles = Roles::new(
        "roles",
        "target",
        teams,
        vec!["lead".into(), "guard".into()],
    );
    let plan = Plan::new(team.clone(), vec![Arc::new(branch)])
        .unwrap()
        .with_decisions(vec![Arc::new(roles)]);
    let mut config = BrainConfig::new(BarrierParams::default(), ConsensusRule::MinPlus { n: 3 });
    config.on_agent_lost = mission_kit::OnAgentLost::Drop;
    let mut brain = AgentBrain::new(AgentId(2), Arc::new(plan), config);
    let undecided = Graph::from_pairs([(1, 2), (2, 3)]);
    assert_eq!(brain.plan().required_graph(0), &undecided);
    assert!(brain.derived().is_empty());
    let mut seen = Facts::new();
    seen.learn(
        "target",
        Fact {
            value: FactValue::Name("north".into()),
            learned_at: 4.0,
            by: AgentId(3),
            tracking: false,
        },
    );
    assert!(brain.learn(&seen));
    assert_eq!(brain.derived().name("roles"), Some("t2 t1"));
    assert_eq!(brain.derived().name("roles.guard"), Some("t1"));
    assert_eq!(brain.plan().required_graph(0), &Graph::from_pairs([(2, 3)]));
    assert!(
        !brain.facts().is_known("roles"),
        "derived facts are not gossiped"
    );
    // Team t1 gone: two roles, one team; undecided again, the branch's
    // union without agent 1.
    assert!(brain.drop_agent(AgentId(1)).unwrap());
    assert!(!brain.derived().is_known("roles"));
    assert_eq!(brain.plan().required_graph(0), &Graph::from_pairs([(2, 3)]));
    assert!(!brain.plan().required_graph(0).contains_node(AgentId(1)));
}
