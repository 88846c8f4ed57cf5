//! The consensus sequencer of
//! Algorithm 1 on n = 8 robots over path, cycle and complete graphs, for
//! the paper's averaging rule (with the safe threshold) and the exact
//! min-plus rule.
//!
//! Bound proved for min-plus (asserted): once every agent has s = 1, let
//! m(t) = minᵢ cᵢ(t). Then cᵢ ≤ m + d(i, argmin) ≤ m + D and m grows by 1
//! per tick, so when the first agent reaches n every other is within D of
//! n and reaches it within D ticks (an agent that switched counts as n for
//! its neighbours, so it lowers nobody): switch spread ≤ D, the diameter.
//! For averaging the spread is measured and printed; the test asserts it
//! stays within 2·D + 2 ticks on these graphs.

use agent::consensus::{
    ConsensusRule, ConsensusValue, Mode, Phase, Sequencer, safe_averaging_threshold,
    stuck_agent_fixed_point,
};
use mission_kit::{AgentId, Graph};

const N: usize = 8;

fn ids() -> Vec<AgentId> {
    (0..N as u32).map(AgentId).collect()
}

fn graphs() -> Vec<(&'static str, Graph)> {
    vec![
        ("path", Graph::line(&ids())),
        ("cycle", Graph::cycle(&ids())),
        ("complete", Graph::complete(&ids())),
    ]
}

fn rules(g: &Graph) -> Vec<(&'static str, ConsensusRule)> {
    let bar = safe_averaging_threshold(g);
    vec![
        (
            "averaging",
            ConsensusRule::Averaging {
                sigma_bar: bar,
                eta_bar: bar,
            },
        ),
        ("min-plus", ConsensusRule::MinPlus { n: N as u32 }),
    ]
}

/// Runs synchronous ticks (each agent hears its neighbours' values of the
/// previous tick). `done(i, t)` is sᵢ at tick t. Returns, per agent, the
/// tick of its first switch out of `phases[i]`, if any within `horizon`.
fn simulate(
    g: &Graph,
    rule: ConsensusRule,
    start: &[Phase],
    done: impl Fn(usize, usize) -> bool,
    horizon: usize,
) -> Vec<Option<usize>> {
    let mut seq: Vec<Sequencer> = start
        .iter()
        .map(|&p| Sequencer::starting_at(rule, 3, p))
        .collect();
    let mut switched = vec![None; N];
    for t in 0..horizon {
        let shared: Vec<ConsensusValue> = seq.iter().map(|s| s.shared()).collect();
        for (i, s) in seq.iter_mut().enumerate() {
            let heard: Vec<ConsensusValue> = g
                .neighbors(AgentId(i as u32))
                .map(|j| shared[j.index()])
                .collect();
            if s.step(done(i, t), &heard).is_some() && switched[i].is_none() {
                switched[i] = Some(t);
            }
        }
        if switched.iter().all(Option::is_some) {
            break;
        }
    }
    switched
}

fn spread(ticks: &[Option<usize>]) -> usize {
    let t: Vec<usize> = ticks.iter().map(|t| t.expect("switched")).collect();
    t.iter().max().unwrap() - t.iter().min().unwrap()
}

#[test]
fn everyone_done_means_everyone_switches_close_together() {
    let start = [Phase::START; N];
    for (gname, g) in graphs() {
        let d = g.diameter().unwrap();
        for (rname, rule) in rules(&g) {
            // All done from tick 0.
            let ticks = simulate(&g, rule, &start, |_, _| true, 10_000);
            assert!(
                ticks.iter().all(Option::is_some),
                "{rname} on {gname}: not all switched"
            );
            let together = spread(&ticks);
            // Done at staggered ticks: agent i from tick 3·((5i) mod 8).
            let ticks = simulate(&g, rule, &start, |i, t| t >= 3 * ((5 * i) % N), 10_000);
            assert!(
                ticks.iter().all(Option::is_some),
                "{rname} on {gname}: not all switched"
            );
            let staggered = spread(&ticks);
            match rule {
                ConsensusRule::MinPlus { .. } => {
                    assert!(
                        together <= d && staggered <= d,
                        "{rname} on {gname}: spread above D"
                    )
                }
                ConsensusRule::Averaging { .. } => assert!(
                    together <= 2 * d + 2 && staggered <= 2 * d + 2,
                    "{rname} on {gname}: spread {together}/{staggered} above 2D+2"
                ),
            }
        }
    }
}

#[test]
fn one_agent_not_done_stops_everyone() {
    let start = [Phase::START; N];
    for (gname, g) in graphs() {
        for (rname, rule) in rules(&g) {
            for stuck in 0..N {
                let ticks = simulate(&g, rule, &start, |i, _| i != stuck, 20_000);
                assert!(
                    ticks.iter().all(Option::is_none),
                    "{rname} on {gname}: a switch happened while agent {stuck} was not done: {ticks:?}"
                );
            }
        }
    }
}

#[test]
fn the_threshold_trap_is_real_for_a_naive_threshold() {
    // docs/design.md §3: with σ̄ = 0.99 the far end of a path of 8 switches although
    // agent 0 is not done; the safe threshold sits above the fixed point.
    let g = Graph::line(&ids());
    let naive = ConsensusRule::Averaging {
        sigma_bar: 0.99,
        eta_bar: 0.99,
    };
    let ticks = simulate(&g, naive, &[Phase::START; N], |i, _| i != 0, 20_000);
    assert!(
        ticks[N - 1].is_some(),
        "expected the far end to switch falsely"
    );
    assert!(safe_averaging_threshold(&g) > stuck_agent_fixed_point(&g));
    assert!(safe_averaging_threshold(&g) > 0.99);
}

#[test]
fn a_neighbour_in_a_later_phase_never_stalls_an_agent() {
    let later = Phase {
        k: 0,
        mode: Mode::Execute,
    };
    for (gname, g) in graphs() {
        let d = g.diameter().unwrap();
        for (rname, rule) in rules(&g) {
            // Agent 0 already moved on (and will never publish a value of
            // the earlier phase again); the others are done with it.
            let mut start = [Phase::START; N];
            start[0] = later;
            let ticks = simulate(&g, rule, &start, |_, _| true, 10_000);
            let mut others_last = 0;
            for (i, t) in ticks.iter().enumerate().skip(1) {
                let t = t.unwrap_or_else(|| panic!("{rname} on {gname}: agent {i} stalled"));
                assert!(
                    t <= 200 * (d + 1),
                    "{rname} on {gname}: agent {i} took {t} ticks"
                );
                others_last = others_last.max(t);
            }
            // And a neighbour left behind counts as not done: agent 0, in
            // Execute(0) with s = 1, hears only earlier phases until the
            // others catch up, so it cannot finish behavior 0 before them.
            let t0 = ticks[0].unwrap_or_else(|| panic!("{rname} on {gname}: agent 0 stalled"));
            assert!(
                t0 > others_last,
                "{rname} on {gname}: agent 0 ran ahead alone"
            );
        }
    }
}

#[test]
fn a_whole_plan_runs_to_the_end_when_every_phase_completes() {
    for (gname, g) in graphs() {
        for (rname, rule) in rules(&g) {
            let mut seq: Vec<Sequencer> = (0..N).map(|_| Sequencer::new(rule, 3)).collect();
            let mut ticks = 0;
            while !seq.iter().all(Sequencer::is_finished) {
                ticks += 1;
                assert!(ticks < 50_000, "{rname} on {gname}: plan did not finish");
                let shared: Vec<ConsensusValue> = seq.iter().map(|s| s.shared()).collect();
                for (i, s) in seq.iter_mut().enumerate() {
                    let heard: Vec<ConsensusValue> = g
                        .neighbors(AgentId(i as u32))
                        .map(|j| shared[j.index()])
                        .collect();
                    s.step(true, &heard);
                }
            }
            // 3 behaviors: 6 phases to leave.
        }
    }
}

/// Two disjoint 4-paths (0–1–2–3 and 4–5–6–7), as a securing-a-building
/// stage's two teams: with the threshold of the whole graph taken at face
/// value the component without the stuck agent settles at exactly 1 and
/// nobody could ever switch (v > 1 never holds); per component, the
/// averaging rule switches each team when its own agents are done, and a
/// team with an agent not done stays, as min-plus does.
#[test]
fn two_disconnected_components_switch_under_averaging() {
    let all = ids();
    let (a, b) = all.split_at(4);
    let g = Graph::line(a).union(&Graph::line(b));
    assert_eq!(g.components().len(), 2);
    let fp = stuck_agent_fixed_point(&g);
    assert!(
        fp < 1.0 - 1e-6,
        "fixed point {fp}: the threshold would be 1"
    );
    assert_eq!(fp, stuck_agent_fixed_point(&Graph::line(a)));
    let start = [Phase::START; N];
    for (rname, rule) in rules(&g) {
        // Everyone done: everyone switches.
        let ticks = simulate(&g, rule, &start, |_, _| true, 10_000);
        assert!(ticks.iter().all(Option::is_some), "{rname}: {ticks:?}");
        // Agent 1 (first team) never done: the second team switches, the
        // first does not.
        let ticks = simulate(&g, rule, &start, |i, _| i != 1, 10_000);
        assert!(ticks[..4].iter().all(Option::is_none), "{rname}: {ticks:?}");
        assert!(ticks[4..].iter().all(Option::is_some), "{rname}: {ticks:?}");
    }
}
