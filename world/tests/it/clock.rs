//! The clocks decide when to step, from times handed in.

use mission_kit::{AgentId, Vec2};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};
use world::{
    Answer, Arena, Command, LatestCommands, LockstepClock, RealtimeClock, StepReason, World,
    WorldConfig,
};

const MS: Duration = Duration::from_millis(1);

#[test]
fn lockstep_steps_only_when_all_live_agents_answered_or_the_deadline_passed() {
    let t0 = Instant::now();
    let ids = [AgentId(1), AgentId(2), AgentId(3)];
    let mut clock = LockstepClock::new(ids, 50 * MS);
    assert_eq!(
        clock.should_step(t0 + 1000 * MS),
        None,
        "nothing published yet"
    );

    clock.published(0, t0);
    assert_eq!(clock.answer(AgentId(1), 0), Answer::Accepted);
    assert_eq!(clock.answer(AgentId(1), 0), Answer::Duplicate);
    assert_eq!(clock.answer(AgentId(2), 0), Answer::Accepted);
    assert!(!clock.ready_to_step(0));
    assert_eq!(clock.missing(), vec![AgentId(3)]);
    assert_eq!(clock.should_step(t0 + 49 * MS), None);
    assert_eq!(clock.answer(AgentId(9), 0), Answer::Unknown);
    assert_eq!(clock.answer(AgentId(3), 1), Answer::Future);
    assert!(!clock.ready_to_step(0));
    assert_eq!(clock.answer(AgentId(3), 0), Answer::Accepted);
    assert!(clock.ready_to_step(0));
    assert!(
        !clock.ready_to_step(1),
        "only the published tick can be ready"
    );
    assert_eq!(clock.should_step(t0 + MS), Some(StepReason::AllAnswered));
    clock.stepped(StepReason::AllAnswered);

    // Tick 1: agent 3 is silent; the deadline steps the world.
    let t1 = t0 + 10 * MS;
    clock.published(1, t1);
    assert!(
        !clock.ready_to_step(1),
        "answers to tick 0 do not carry over"
    );
    assert_eq!(clock.answer(AgentId(3), 0), Answer::Stale);
    clock.answer(AgentId(1), 1);
    clock.answer(AgentId(2), 1);
    assert_eq!(clock.should_step(t1 + 49 * MS), None);
    assert!(!clock.deadline_passed(t1 + 49 * MS));
    assert!(clock.deadline_passed(t1 + 50 * MS));
    assert_eq!(clock.should_step(t1 + 50 * MS), Some(StepReason::Deadline));
    clock.stepped(StepReason::Deadline);

    // Tick 2: agent 3 is marked dead and no longer waited for.
    let t2 = t1 + 60 * MS;
    clock.published(2, t2);
    clock.mark_dead(AgentId(3));
    assert_eq!(clock.answer(AgentId(3), 2), Answer::Dead);
    clock.answer(AgentId(1), 2);
    assert!(!clock.ready_to_step(2));
    clock.answer(AgentId(2), 2);
    assert_eq!(clock.should_step(t2), Some(StepReason::AllAnswered));
    // It comes back: waited for again.
    clock.mark_alive(AgentId(3));
    assert_eq!(clock.should_step(t2), None);
    assert_eq!(clock.answer(AgentId(3), 2), Answer::Accepted);
    assert_eq!(clock.should_step(t2), Some(StepReason::AllAnswered));
    clock.stepped(StepReason::AllAnswered);

    let c = clock.counters();
    assert_eq!((c.complete_steps, c.deadline_steps), (2, 1));
    assert_eq!(c.stale_answers, 1);

    // With every agent dead, the world runs free.
    let mut empty = LockstepClock::new(ids, 50 * MS);
    for id in ids {
        empty.mark_dead(id);
    }
    empty.published(0, t0);
    assert_eq!(empty.should_step(t0), Some(StepReason::AllAnswered));
}

#[test]
fn an_answer_from_an_agent_that_died_since_does_not_stand_in_for_a_live_one() {
    // The clock counts answers before it looks at who gave them: three
    // answers for three live agents, but one of them came from an agent
    // that died after answering and a live one is still silent.
    let ids = [1, 2, 3, 4].map(AgentId);
    let t0 = Instant::now();
    let mut clock = LockstepClock::new(ids, 50 * MS);
    clock.published(0, t0);
    for id in [1, 2, 4] {
        assert_eq!(clock.answer(AgentId(id), 0), Answer::Accepted);
    }
    clock.mark_dead(AgentId(4));
    assert!(!clock.ready_to_step(0), "agent 3 has not answered");
    assert_eq!(clock.should_step(t0), None);
    assert_eq!(clock.answer(AgentId(3), 0), Answer::Accepted);
    assert_eq!(clock.should_step(t0), Some(StepReason::AllAnswered));
}

#[test]
fn lockstep_loop_drives_a_world_deterministically() {
    // A toy loop: the world publishes, agents answer with the tick they
    // saw, the clock says when to step. Agent 2 skips every third tick.
    let run = || {
        let config = WorldConfig::single_integrator(Arena::centered(4.0, 4.0), 0.2);
        let robots = [
            (AgentId(1), mission_kit::Pose::new(-0.5, 0.0, 0.0)),
            (AgentId(2), mission_kit::Pose::new(0.5, 0.0, 0.0)),
        ];
        let mut world = World::new(config, &robots).unwrap();
        let mut clock = LockstepClock::new([AgentId(1), AgentId(2)], 20 * MS);
        let mut now = Instant::now();
        let start = now;
        let mut report = world.snapshot();
        let mut deadlines = 0;
        while report.tick < 30 {
            clock.published(report.tick, now);
            let mut cmds = BTreeMap::new();
            for id in [AgentId(1), AgentId(2)] {
                if id == AgentId(2) && report.tick % 3 == 2 {
                    continue;
                }
                clock.answer(id, report.tick);
                let p = report.poses[&id].position;
                cmds.insert(id, Command::Velocity(-p));
            }
            now += MS;
            let reason = loop {
                if let Some(r) = clock.should_step(now) {
                    break r;
                }
                now += 5 * MS;
            };
            deadlines += (reason == StepReason::Deadline) as u32;
            clock.stepped(reason);
            report = world.step(&cmds);
        }
        (report, deadlines, now - start)
    };
    let (a, da, ta) = run();
    let (b, db, tb) = run();
    assert_eq!(da, 10);
    assert_eq!((da, ta), (db, tb));
    assert_eq!(a, b);
    assert_eq!(a.commands.missing, 1, "agent 2 skipped tick 29");
}

#[test]
fn realtime_clock_steps_every_dt_and_skips_what_it_cannot_catch_up() {
    let t0 = Instant::now();
    let mut clock = RealtimeClock::new(10 * MS, t0).with_max_catch_up(5);
    assert_eq!(clock.next_step_at(), t0 + 10 * MS);
    assert_eq!(clock.poll(t0 + 5 * MS), 0);
    assert_eq!(clock.poll(t0 + 10 * MS), 1);
    assert_eq!(clock.poll(t0 + 10 * MS), 0, "a step is handed out once");
    assert_eq!(clock.next_step_at(), t0 + 20 * MS);
    assert_eq!(clock.steps_due(t0 + 35 * MS), 2);
    assert_eq!(clock.poll(t0 + 35 * MS), 2);
    // A stall until 1 s: 97 steps due, 5 run, 92 skipped.
    assert_eq!(clock.poll(t0 + 1000 * MS), 5);
    assert_eq!(clock.steps_skipped(), 92);
    assert_eq!(clock.steps_taken(), 8);
    assert_eq!(clock.next_step_at(), t0 + 1010 * MS);
    assert_eq!(clock.poll(t0 + 1010 * MS), 1);
}

#[test]
fn latest_commands_keep_the_newest_and_drop_the_stale() {
    let t0 = Instant::now();
    let mut latest = LatestCommands::new(Some(100 * MS));
    let go = |x| Command::Velocity(Vec2::new(x, 0.0));
    latest.update(AgentId(1), go(0.1), t0);
    latest.update(AgentId(2), go(0.2), t0 + 50 * MS);
    latest.update(AgentId(1), go(0.3), t0 + 60 * MS);
    // Reordered delivery: an older command does not replace a newer one.
    latest.update(AgentId(1), go(0.9), t0 + 55 * MS);
    let now = latest.current(t0 + 70 * MS);
    assert_eq!(now[&AgentId(1)], go(0.3));
    assert_eq!(now[&AgentId(2)], go(0.2));
    let later = latest.current(t0 + 155 * MS);
    assert_eq!(later.keys().copied().collect::<Vec<_>>(), vec![AgentId(1)]);
    latest.forget(AgentId(1));
    assert!(!latest.current(t0 + 70 * MS).contains_key(&AgentId(1)));
}
