//! Agents killed, and started again, mid-mission, in the local transport
//! (`RunOptions::kills`, `restarts`: the agents' own code and the rapier
//! world in one loop, deterministic). The same runs over Zenoh, with
//! processes killed for real, are `deploy/tests/cli/losses.rs`.
//!
//! - `on_agent_lost = "drop"`: robotarium-5's pursuit without agent 3
//!   closes its cycle over four robots, the formation goes on without 3's
//!   slot, and the four finish; securing-a-building without agent 4,
//!   killed on its first lap, finishes; a lost formation leader's goal
//!   goes to the next robot; a pursuit left with two is refused, named,
//!   and no robot moves after the loss.
//! - Whatever the outcome, a killed agent never brings a collision: every
//!   agent of robotarium-5 killed at three moments of its plan.
//! - A restarted agent (`continue`) joins its team where its neighbours
//!   are and the plan finishes. (Not every restart does: the formation of
//!   robotarium-5, started from another phase of the pursuit, can stall
//!   with two robots pressed at Dₐ; docs/deploy.md gives the figures.)

use engine::report::Stopped;
use engine::{RunOptions, RunReport, Scenario, Transport, scenario};
use mission_kit::{AgentId, OnAgentLost};

fn build(name: &str, seed: u64, on_agent_lost: OnAgentLost) -> Scenario {
    let mut s = scenario::build(name, seed).unwrap();
    s.config.on_agent_lost = on_agent_lost;
    s
}

fn run(s: &Scenario, kills: &[(u32, f64)], restarts: &[(u32, f64)]) -> RunReport {
    let mut options = RunOptions::for_scenario(s).with_transport(Transport::Local);
    options.kills = kills.iter().map(|&(id, at)| (AgentId(id), at)).collect();
    options.restarts = restarts.iter().map(|&(id, at)| (AgentId(id), at)).collect();
    engine::run(s, &options, &mut |_| {}).unwrap()
}

fn contacts(r: &RunReport) -> u64 {
    r.world.as_ref().map_or(0, |w| w.robot_robot + w.robot_wall)
}

fn summary(r: &RunReport) -> String {
    format!(
        "finished {}, stopped {:?}, {} collision ticks, {} contacts, min {:.4} m, {}",
        r.finished,
        r.stopped,
        r.collision_ticks,
        contacts(r),
        r.min_distance,
        r.unfinished.as_deref().unwrap_or("")
    )
}

#[test]
fn drop_robotarium_5_finishes_without_the_agent_killed_mid_pursuit() {
    let s = build("robotarium-5", 0, OnAgentLost::Drop);
    let r = run(&s, &[(3, 9.27)], &[]);
    assert!(r.finished, "{}", summary(&r));
    assert_eq!((r.collision_ticks, contacts(&r)), (0, 0), "{}", summary(&r));
    assert_eq!(r.lost.len(), 1);
    assert_eq!((r.lost[0].id, r.lost[0].tick), (3, 927));
    // A dropped agent started again is not taken back: the same run.
    let again = run(&s, &[(3, 9.27)], &[(3, 12.0)]);
    assert_eq!((again.ticks, again.min_distance), (r.ticks, r.min_distance));
    // The formation's team event counts the four left.
    let formation = (r.events.iter())
        .find(|e| e.k == 1 && e.mode == "execute")
        .expect("the formation started");
    assert_eq!((formation.entered, formation.team), (4, 4));
    // Agent 3 stayed where it was killed: its timeline ends in pursuit.
    let three = r.timelines.iter().find(|t| t.id == 3).unwrap();
    assert!(
        three.behaviors.iter().all(|b| b.k == 0),
        "{:?}",
        three.behaviors
    );
}

/// Agent 4, the last of team 1's file, killed on its first lap (FIND,
/// round 1, north-west): the three others go on, find the target, and
/// one beacon stays where two would (4 was one of them).
#[test]
fn drop_securing_a_building_finishes_without_a_searcher_killed_on_its_lap() {
    let s = build("securing-a-building", 0, OnAgentLost::Drop);
    let r = run(&s, &[(4, 32.0)], &[]);
    assert!(r.finished, "{}", summary(&r));
    assert_eq!((r.collision_ticks, contacts(&r)), (0, 0), "{}", summary(&r));
    assert_eq!(r.lost[0].id, 4);
    let m = r.mission.as_ref().unwrap();
    let four = r.timelines.iter().find(|t| t.id == 4).unwrap();
    assert_eq!(four.behaviors.last().unwrap().behavior, "find 1: patrol");
    assert!(m.subject_in_safe_zone, "{m:?}");
    assert_eq!(m.robots_in_target, [3], "{m:?}");
    assert_eq!(m.robots_at_base, [1, 2, 5, 6, 7, 8], "{m:?}");
}

/// The formation's leader, agent 1, killed mid-pursuit: the formation
/// goes on with agent 2, the lowest id left, pulled to the goal.
#[test]
fn drop_hands_a_lost_formation_leaders_goal_to_the_next() {
    let s = build("robotarium-5", 0, OnAgentLost::Drop);
    let r = run(&s, &[(1, 16.0)], &[]);
    assert!(r.finished, "{}", summary(&r));
    assert_eq!((r.collision_ticks, contacts(&r)), (0, 0), "{}", summary(&r));
    assert_eq!(r.drop_refused, None);
}

/// Three of robotarium-5's five lost at once in its pursuit: a cyclic
/// pursuit needs three robots, so the drop is refused, named, and no
/// robot moves after the loss.
#[test]
fn drop_refuses_a_pursuit_left_with_two() {
    let s = build("robotarium-5", 0, OnAgentLost::Drop);
    let r = run(&s, &[(1, 5.0), (2, 5.0), (3, 5.0)], &[]);
    assert!(!r.finished);
    assert_eq!(r.stopped, Stopped::AgentLost);
    assert_eq!(
        r.drop_refused.as_deref(),
        Some(
            "behavior 0 (cyclic-pursuit) cannot go on without agents 1, 2, 3: \
             team `all`: a cyclic pursuit needs 3 robots, 2 are left"
        )
    );
    assert_eq!(r.ticks, r.lost[0].tick, "no step after the loss");
}

#[test]
fn a_killed_agent_never_brings_a_collision() {
    let mut runs = Vec::new();
    for on_agent_lost in [OnAgentLost::Drop, OnAgentLost::Continue] {
        let s = build("robotarium-5", 0, on_agent_lost);
        for id in 1..=5 {
            // In the first assembly, mid-pursuit, in the formation.
            for at in [1.0, 9.27, 30.0] {
                let mut s = s.clone();
                s.max_time = 120.0;
                let r = run(&s, &[(id, at)], &[]);
                runs.push((format!("{on_agent_lost:?} kill {id}@{at}"), r));
            }
        }
    }
    let bad: Vec<String> = (runs.iter())
        .filter(|(_, r)| r.collision_ticks > 0 || contacts(r) > 0)
        .map(|(name, r)| format!("{name}: {}", summary(r)))
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn a_restarted_agent_joins_its_team_and_the_plan_finishes() {
    let s = build("robotarium-5", 0, OnAgentLost::Continue);
    let r = run(&s, &[(3, 3.0)], &[(3, 4.0)]);
    assert!(r.finished, "{}", summary(&r));
    assert_eq!((r.collision_ticks, contacts(&r)), (0, 0), "{}", summary(&r));
    // Agent 3 took up the pursuit where the others were (no second start
    // of the plan: its timeline has each behavior once).
    let three = r.timelines.iter().find(|t| t.id == 3).unwrap();
    let ks: Vec<u32> = three.behaviors.iter().map(|b| b.k).collect();
    assert_eq!(ks, [0, 1], "{:?}", three.behaviors);
    // Without the restart the run cannot finish (continue waits for it).
    let mut s = s.clone();
    s.max_time = 60.0;
    assert!(!run(&s, &[(3, 3.0)], &[]).finished);
}
