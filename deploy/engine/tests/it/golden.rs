//! The deterministic part of two reports, held against recorded ones:
//! robotarium-5 and securing-a-building, seed 0, on the local transport
//! (bit-identical to Zenoh lockstep, see `local`). Every value the
//! recording has must come back the same, to the last bit of every float;
//! fields the report gained since are allowed (the report only grows).
//!
//! The recordings (`tests/golden/*.json`) were made by `baton run <name>
//! --transport local --report …` before the engine moved out of the
//! command line, so they pin that the move changed nothing a run does. A
//! deliberate change of behavior re-records them:
//! `BATON_BLESS=1 cargo test --release -p baton-engine --test it golden`.

use engine::{RunOptions, Transport, scenario};
use serde_json::Value;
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

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}-seed-0.json"))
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

fn check(name: &str) {
    let now = report_json(name);
    let path = golden(name);
    if std::env::var_os("BATON_BLESS").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&now).unwrap()).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (BATON_BLESS=1 records it)", path.display()));
    let mut recorded: Value = serde_json::from_str(&text).unwrap();
    strip(&mut recorded);
    let mut out = Vec::new();
    differences(&recorded, &now, name, &mut out);
    assert!(
        out.is_empty(),
        "{} values differ from {}:\n{}",
        out.len(),
        path.display(),
        out.iter().take(40).cloned().collect::<Vec<_>>().join("\n")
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
