//! The deterministic part of two reports, held against recorded ones:
//! robotarium-5 and securing-a-building, seed 0, on the local transport
//! (bit-identical to Zenoh lockstep, see `local`). Every value the
//! recording has must come back the same, to the last bit of every float;
//! fields the report gained since are allowed (the report only grows).
//!
//! A recording made by the code it checks proves only that nothing
//! changed, so each recorded value is also either re-derived here from
//! the plan and the rest of the report, independently of the engine
//! ([`rederive`]: closed forms such as the finite-time bound, and the
//! report's invariants), or listed in [`PINNED`] with the reason it can
//! only be pinned. A test checks that every value of both recordings is
//! one or the other.
//!
//! A deliberate change of behavior re-records them, in two steps:
//! `BATON_BLESS=diff cargo test --release --workspace --test it golden`
//! prints every value that would change and fails (passes where none
//! would); `BATON_BLESS=overwrite`
//! prints them and writes the files. Any other value is refused.

use engine::{RunOptions, Transport, scenario};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::path::PathBuf;

/// What depends on the machine: timing, and what only a network run has.
const NOT_DETERMINISTIC: &[&str] = &[
    "wall_time",
    "real_time_factor",
    "tick_wall",
    "control_wall",
    "brain_time",
    "messages",
    "recording",
];

/// Values that are checked against the recording only, by path pattern
/// (`[]` any index), and why nothing independent can re-derive them.
const PINNED: &[(&str, &str)] = &[
    (
        "min_distance",
        "closed-loop output of rapier's integration and the filters",
    ),
    ("min_distance_pair", "as min_distance"),
    ("min_distance_time", "as min_distance"),
    ("max_required_edge", "closed-loop output"),
    ("ticks", "when consensus switched last: closed-loop output"),
    (
        "events[].tick",
        "closed-loop output; its time is re-derived from it",
    ),
    ("events[].agent", "who entered first: closed-loop output"),
    (
        "events[].entered",
        "how many agents in that tick: closed-loop output",
    ),
    (
        "events[].entry",
        "one tick or spread over several: closed-loop output",
    ),
    ("agents[].steps", "one per tick the agent stepped"),
    (
        "timelines[].control_effort",
        "∫‖u‖² dt of the executed motion: closed-loop output",
    ),
    (
        "timelines[].behaviors[].start",
        "closed-loop output (the events' times)",
    ),
    ("timelines[].behaviors[].end", "as start"),
    (
        "transitions[].start",
        "closed-loop output: when the first agent switched",
    ),
    ("transitions[].assembled_at", "closed-loop output"),
    (
        "transitions[].mean_speed",
        "closed-loop output of the executed motion",
    ),
    ("transitions[].max_speed", "as mean_speed"),
    (
        "transitions[].new_edges[].distance_at_start",
        "where the robots stood: closed-loop output",
    ),
    (
        "transitions[].new_edges[].distance_at_first_execute",
        "closed-loop output",
    ),
    (
        "transitions[].new_edges[].distance_at_last_execute",
        "closed-loop output",
    ),
    (
        "transitions[].new_edges",
        "empty where every new edge was in range at the transition's start; entries are checked one by one",
    ),
    (
        "transitions[].new_edges[].a",
        "the plan's new edges: read from the compiled plan",
    ),
    ("transitions[].new_edges[].b", "as a"),
    (
        "provenance.plan_hash",
        "securing-a-building's hashes its maps too (robotarium-5's is re-derived)",
    ),
    (
        "provenance.baton_version",
        "the crate's version, which a release changes",
    ),
    (
        "provenance.schema_version",
        "the report's schema, changed with docs/report.md",
    ),
    (
        "provenance.framework",
        "the plan's settings as the engine prints them",
    ),
    (
        "mission",
        "the map's outcome (positions, sightings, phases): closed-loop output",
    ),
    (
        "world",
        "the world's contact and clip counters (0 in both: any contact fails the run's safety)",
    ),
    (
        "agents[].id",
        "the plan's agents, in id order (re-derived as team)",
    ),
    (
        "agents[].relaxed",
        "per agent; their sum is re-derived as relaxed",
    ),
    ("agents[].braked", "as relaxed"),
    ("agents[].solver_faults", "as relaxed"),
    ("timelines[].id", "as agents[].id"),
    (
        "timelines[].behaviors[].behavior",
        "the plan's behavior names, as events' labels",
    ),
    (
        "timelines[].behaviors[].ran",
        "the behavior the robot ran in the stage (Behavior::name_for): its team's part, asserted by decided.rs",
    ),
    (
        "events[].label",
        "the plan's names for each phase, as the engine writes them",
    ),
    ("events[].team", "the team size, re-derived as team"),
    ("scenario", "the run's input"),
    ("seed", "the run's input"),
    ("transport", "the run's input"),
    (
        "collision_tolerance",
        "a constant of the books (engine::books::tracker)",
    ),
    ("connectivity_tolerance", "as collision_tolerance"),
];

fn golden(name: &str) -> PathBuf {
    test_support::repo::package().join(format!("tests/golden/{name}-seed-0.json"))
}

fn report_json(name: &str) -> Value {
    let s = scenario::build(name, 0).unwrap();
    let options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
    let r = engine::run(&s, &options, &mut |_| {}).unwrap();
    let mut v: Value = serde_json::from_str(&r.to_json()).unwrap();
    strip(&mut v);
    v
}

fn strip(v: &mut Value) {
    if let Value::Object(m) = v {
        for k in NOT_DETERMINISTIC {
            m.remove(*k);
        }
    }
}

/// Every path where `recorded` has a value that `now` lacks or differs in.
fn differences(recorded: &Value, now: &Value, at: &str, out: &mut Vec<String>) {
    match (recorded, now) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, va) in a {
                match b.get(k) {
                    Some(vb) => differences(va, vb, &format!("{at}.{k}"), out),
                    None => out.push(format!("{at}.{k}: gone")),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (va, vb)) in a.iter().zip(b).enumerate() {
                differences(va, vb, &format!("{at}[{i}]"), out);
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push(format!("{at}: recorded {a}, now {b}")),
    }
}

/// Every leaf of `v` as a pattern path (`a.b[].c`), with its value.
fn leaves<'a>(v: &'a Value, at: &str, out: &mut Vec<(String, &'a Value)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let next = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                leaves(x, &next, out);
            }
        }
        Value::Array(a) if a.iter().any(|x| x.is_object() || x.is_array()) => {
            for x in a {
                leaves(x, &format!("{at}[]"), out);
            }
        }
        _ => out.push((at.to_string(), v)),
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The plan's settings, read from the plan file itself (not the engine).
struct Settings {
    delta: f64,
    gamma: f64,
    rho: f64,
    u_max: f64,
    safety_distance: f64,
    dt: f64,
    agents: usize,
}

fn settings(name: &str) -> (Settings, String) {
    let path = test_support::repo::path(format!("missions/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    let num = |table: &str, key: &str| -> f64 {
        let v = &doc[table][key];
        v.as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .unwrap_or_else(|| panic!("{}: {table}.{key}", path.display()))
    };
    let agents = match &doc["mission"]["agents"] {
        toml::Value::Array(a) => a.len(),
        toml::Value::Integer(n) => *n as usize,
        other => panic!("mission.agents = {other}"),
    };
    let s = Settings {
        delta: num("framework", "delta"),
        gamma: num("framework", "gamma"),
        rho: num("framework", "rho"),
        u_max: num("framework", "u_max"),
        safety_distance: num("framework", "safety_distance"),
        dt: num("mission", "dt"),
        agents,
    };
    (s, text)
}

/// The paths [`rederive`] checks (pattern paths, as [`leaves`] writes).
const REDERIVED: &[&str] = &[
    "sim_time",
    "dt",
    "team",
    "delta",
    "safety_distance",
    "finished",
    "stopped",
    "unfinished",
    "lost",
    "switches",
    "collision_ticks",
    "connectivity_violations",
    "occluded_required_edges",
    "first_occluded_edge",
    "keep_violations",
    "max_keep_excess",
    "relaxed",
    "braked",
    "solver_faults",
    "radio",
    "events[].time",
    "events[].k",
    "events[].mode",
    "transitions[].k",
    "transitions[].behavior",
    "transitions[].end",
    "transitions[].duration",
    "transitions[].bound",
    "transitions[].input_limited_time",
    "transitions[].bound_reachable",
    "transitions[].needed_slack",
    "transitions[].relaxed_steps",
    "transitions[].braked_steps",
    "transitions[].new_edges[].h0",
    "transitions[].new_edges[].bound",
    "transitions[].new_edges[].input_limited_time",
    "timelines[].behaviors[].k",
    "provenance.plan",
    "provenance.plan_hash",
];

/// Re-derives from the plan file and the report's other values every path
/// in [`REDERIVED`] (robotarium-5's plan hash from its file).
fn rederive(name: &str, r: &Value) {
    let (p, text) = settings(name);
    let ctx = |what: &str| format!("{name}: {what}");
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{}: {a} vs {b}",
            ctx(what)
        );
    };
    // The run's inputs.
    close(f(&r["dt"]), p.dt, "dt");
    close(f(&r["delta"]), p.delta, "delta");
    close(
        f(&r["safety_distance"]),
        p.safety_distance,
        "safety_distance",
    );
    assert_eq!(r["team"], p.agents as u64, "{}", ctx("team"));
    assert_eq!(r["provenance"]["plan"], name, "{}", ctx("plan"));
    if name == "robotarium-5" {
        let hash: String = (Sha256::digest(text.as_bytes()).iter())
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(r["provenance"]["plan_hash"], hash, "{}", ctx("plan_hash"));
    }
    close(
        f(&r["sim_time"]),
        r["ticks"].as_u64().unwrap() as f64 * p.dt,
        "sim_time = ticks·dt",
    );
    // A finished run, as the shipped ones are: every agent's last phase
    // is past the plan, nobody was lost, no radio faults were set.
    assert_eq!(r["finished"], true, "{}", ctx("finished"));
    assert_eq!(r["stopped"], "finished", "{}", ctx("stopped"));
    assert!(r["unfinished"].is_null(), "{}", ctx("unfinished"));
    assert_eq!(r["lost"], Value::Array(vec![]), "{}", ctx("lost"));
    assert!(r["radio"].is_null(), "{}", ctx("radio"));
    // Safety: no tick closer than Dₐ less the tolerance, so none counted.
    let tolerance = f(&r["collision_tolerance"]);
    assert!(
        f(&r["min_distance"]) >= p.safety_distance - tolerance,
        "{}",
        ctx("min_distance")
    );
    assert_eq!(r["collision_ticks"], 0, "{}", ctx("collision_ticks"));
    // Connectivity: every required edge within Δ + tolerance and none cut.
    assert!(
        f(&r["max_required_edge"]) <= p.delta + f(&r["connectivity_tolerance"]),
        "{}",
        ctx("max_required_edge")
    );
    assert_eq!(r["connectivity_violations"], 0, "{}", ctx("violations"));
    assert_eq!(r["occluded_required_edges"], 0, "{}", ctx("occluded"));
    assert!(r["first_occluded_edge"].is_null(), "{}", ctx("occluded"));
    assert_eq!(r["keep_violations"], 0, "{}", ctx("keep_violations"));
    assert!(
        r["max_keep_excess"].is_null() || f(&r["max_keep_excess"]) <= 1e-3,
        "{}",
        ctx("max_keep_excess")
    );
    // The filter's totals are the sums of the agents'.
    for key in ["relaxed", "braked", "solver_faults"] {
        let sum: u64 = (r["agents"].as_array().unwrap().iter())
            .map(|a| a[key].as_u64().unwrap())
            .sum();
        assert_eq!(r[key], sum, "{}", ctx(key));
    }
    // Events: at their tick's time, in time and phase order (assemble k,
    // execute k, assemble k + 1, …, finished); every phase of the plan
    // entered by the whole team, the last event the team finishing.
    let events = r["events"].as_array().unwrap();
    let behaviors = r["transitions"].as_array().unwrap().len() as u64;
    let rank = |e: &Value| -> (u64, u64) {
        let k = e["k"].as_u64().unwrap();
        match e["mode"].as_str().unwrap() {
            "assemble" => (k, 0),
            "execute" => (k, 1),
            "finished" => (behaviors, 2),
            other => panic!("{}: mode {other}", ctx("event")),
        }
    };
    // A phase's first agent enters it after the previous phase's first
    // did, and its last after the previous phase's last (one event for
    // both when the whole team entered in one tick).
    let (mut time, mut firsts, mut lasts) = (0.0, (0, 0), (0, 0));
    for e in events {
        let t = f(&e["time"]);
        close(t, e["tick"].as_u64().unwrap() as f64 * p.dt, "event time");
        assert!(t >= time, "{}", ctx("events in time order"));
        time = t;
        let entry = e["entry"].as_str().unwrap();
        if entry != "last" {
            assert!(rank(e) >= firsts, "{}", ctx("first entries in phase order"));
            firsts = rank(e);
        }
        if entry != "first" {
            assert!(rank(e) >= lasts, "{}", ctx("last entries in phase order"));
            lasts = rank(e);
        }
    }
    let last = (time, lasts);
    let all_entered = |k: u64, mode: u64| {
        (events.iter()).any(|e| rank(e) == (k, mode) && e["entered"] == e["team"])
    };
    for k in 0..behaviors {
        assert!(
            all_entered(k, 0) && all_entered(k, 1),
            "{}",
            ctx("phase entered")
        );
    }
    assert_eq!(last.1, (behaviors, 2), "{}", ctx("finished last"));
    assert!(all_entered(behaviors, 2), "{}", ctx("all finished"));
    rederive_transitions(name, r, &p);
    // Switches: each agent enters assemble and execute of each behavior.
    let timelines = r["timelines"].as_array().unwrap();
    let entered: usize = (timelines.iter())
        .map(|t| 2 * t["behaviors"].as_array().unwrap().len())
        .sum();
    assert_eq!(r["switches"], entered as u64, "{}", ctx("switches"));
    for t in timelines {
        for (k, b) in t["behaviors"].as_array().unwrap().iter().enumerate() {
            assert_eq!(b["k"], k as u64, "{}", ctx("timeline k"));
        }
    }
}

/// Each transition against the finite-time theorem (paper, Section III):
/// for a new edge at distance d₀ > Δ, h₀ = Δ² − d₀² and
/// T = |h₀|^(1−ρ) / (γ(1−ρ)); the input bound needs (d₀ − Δ)/(2·u_max)
/// at least; the transition's bound is its edges' largest; its edges are
/// assembled within T plus two steps (the zero-order hold's lag) when the
/// team entered the transition together.
fn rederive_transitions(name: &str, r: &Value, p: &Settings) {
    let ctx = |what: &str| format!("{name}: transition {what}");
    let timelines = r["timelines"].as_array().unwrap();
    let events = r["events"].as_array().unwrap();
    for t in r["transitions"].as_array().unwrap() {
        let k = t["k"].as_u64().unwrap() as usize;
        let start = f(&t["start"]);
        let (mut bound, mut input) = (0.0f64, 0.0f64);
        let mut reachable = true;
        for e in t["new_edges"].as_array().unwrap() {
            let d0 = f(&e["distance_at_start"]);
            let h0 = p.delta * p.delta - d0 * d0;
            // An edge already within Δ needs no time.
            let t_edge = if h0 >= 0.0 {
                0.0
            } else {
                (-h0).powf(1.0 - p.rho) / (p.gamma * (1.0 - p.rho))
            };
            let ilt = (d0 - p.delta).max(0.0) / (2.0 * p.u_max);
            assert!((f(&e["h0"]) - h0).abs() < 1e-12, "{}", ctx("h0"));
            assert!(
                (f(&e["bound"]) - t_edge).abs() < 1e-9,
                "{}",
                ctx("edge bound")
            );
            assert!(
                (f(&e["input_limited_time"]) - ilt).abs() < 1e-9,
                "{}",
                ctx("edge input-limited time")
            );
            bound = bound.max(t_edge);
            input = input.max(ilt);
            reachable &= ilt <= t_edge;
        }
        assert!((f(&t["bound"]) - bound).abs() < 1e-9, "{}", ctx("bound"));
        assert!(
            (f(&t["input_limited_time"]) - input).abs() < 1e-9,
            "{}",
            ctx("input-limited time")
        );
        assert_eq!(t["bound_reachable"], reachable, "{}", ctx("reachable"));
        // The theorem times an edge from when both its ends assemble: the
        // transition's start only when the whole team entered together
        // (securing-a-building's teams enter some stages apart, and the
        // report does not say when each edge's ends did).
        let together = (events.iter())
            .any(|e| e["k"] == t["k"] && e["mode"] == "assemble" && e["entry"] == "all");
        let assembled = f(&t["assembled_at"]);
        let slack = t["needed_slack"] == true;
        assert!(
            !together || slack || assembled - start <= bound + 2.0 * p.dt + 1e-9,
            "{}: assembled {assembled} from {start}, bound {bound}",
            ctx("within its bound")
        );
        // The transition ends when the last agent starts executing k, and
        // runs from there back to its start.
        let starts: Vec<f64> = (timelines.iter())
            .filter_map(|tl| tl["behaviors"].get(k))
            .map(|b| f(&b["start"]))
            .collect();
        let end = starts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!((f(&t["end"]) - end).abs() < 1e-9, "{}", ctx("end"));
        assert!(
            (f(&t["duration"]) - (end - start)).abs() < 1e-9,
            "{}",
            ctx("duration")
        );
        // The behavior it leads to is the one every agent then runs.
        for tl in timelines {
            assert_eq!(
                tl["behaviors"][k]["behavior"],
                t["behavior"],
                "{}",
                ctx("name")
            );
        }
        // The theorem's bound holds only without slack or brake. None
        // brakes; robotarium-5 needs no slack. In securing-a-building
        // the maneuvering team's few relaxed steps inside the inset fall
        // in every transition still open then (the security team enters
        // RESCUE's and FOLLOW-THROUGH's stages only as it leaves its ring).
        let relaxed = t["relaxed_steps"].as_u64().unwrap();
        assert_eq!(slack, relaxed > 0, "{}", ctx("slack"));
        assert!(name != "robotarium-5" || !slack, "{}", ctx("slack"));
        assert_eq!(t["braked_steps"], 0, "{}", ctx("braked"));
    }
}

/// Whether `path` is covered by one of `patterns` (a pattern covers the
/// path itself and the fields below it, not the entries of an array it
/// names: those have patterns of their own).
fn covered(path: &str, patterns: &[&str]) -> bool {
    patterns.iter().any(|p| {
        path == *p
            || path
                .strip_prefix(p)
                .is_some_and(|rest| rest.starts_with('.'))
    })
}

fn check(name: &str) {
    let now = report_json(name);
    rederive(name, &now);
    let path = golden(name);
    let recorded = std::fs::read_to_string(&path).map(|text| {
        let mut recorded: Value = serde_json::from_str(&text).unwrap();
        strip(&mut recorded);
        recorded
    });
    let mut out = Vec::new();
    if let Ok(recorded) = &recorded {
        differences(recorded, &now, name, &mut out);
    }
    let listing = || out.iter().take(40).cloned().collect::<Vec<_>>().join("\n");
    match std::env::var("BATON_BLESS").as_deref() {
        Err(_) => {}
        Ok("overwrite") => {
            eprintln!(
                "re-recording {} ({} values change):\n{}",
                path.display(),
                out.len(),
                listing()
            );
            std::fs::write(&path, serde_json::to_string_pretty(&now).unwrap()).unwrap();
            return;
        }
        Ok("diff") if recorded.is_ok() && out.is_empty() => {}
        Ok("diff") => panic!(
            "{} values would change in {} (BATON_BLESS=overwrite writes them):\n{}",
            out.len(),
            path.display(),
            listing()
        ),
        Ok(other) => panic!(
            "BATON_BLESS={other:?}: say `diff` to see what would change, `overwrite` to write it"
        ),
    }
    if let Err(e) = recorded {
        panic!("{}: {e} (BATON_BLESS=overwrite records it)", path.display());
    }
    assert!(
        out.is_empty(),
        "{} values differ from {}:\n{}",
        out.len(),
        path.display(),
        listing()
    );
}

#[test]
fn robotarium_5_reports_what_it_always_did() {
    check("robotarium-5");
}

#[test]
fn securing_a_building_reports_what_it_always_did() {
    check("securing-a-building");
}

/// Every value of both recordings is re-derived or pinned with a reason,
/// and no pattern of either list is dead.
#[test]
fn every_recorded_value_is_rederived_or_pinned_with_a_reason() {
    let mut used = std::collections::BTreeSet::new();
    for name in ["robotarium-5", "securing-a-building"] {
        let text = std::fs::read_to_string(golden(name)).unwrap();
        let mut recorded: Value = serde_json::from_str(&text).unwrap();
        strip(&mut recorded);
        let mut all = Vec::new();
        leaves(&recorded, "", &mut all);
        for (path, _) in &all {
            let pinned: Vec<&str> = PINNED.iter().map(|(p, _)| *p).collect();
            let hit: Vec<&str> = (REDERIVED.iter().chain(&pinned))
                .copied()
                .filter(|p| covered(path, &[p]))
                .collect();
            assert!(
                !hit.is_empty(),
                "{name}: {path} is neither re-derived nor pinned"
            );
            used.extend(hit);
        }
    }
    for (p, why) in PINNED {
        assert!(!why.is_empty());
        assert!(used.contains(p), "pinned {p} matches no recorded value");
    }
    for p in REDERIVED {
        assert!(used.contains(p), "re-derived {p} matches no recorded value");
    }
}
