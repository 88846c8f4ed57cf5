//! A running swarm under noise on every key (issue-style: "random bytes
//! and NaN/inf-poisoned copies of real messages on every key"): while
//! robotarium-5 runs over Zenoh in lockstep, a session that joined the
//! world's endpoint hears everything the parts publish and, for one sample
//! in four, publishes a copy of it with one float replaced by NaN, +∞ or
//! −∞ on the same key, and random bytes on another key of the swarm.
//! Nothing may panic; the run finishes without a collision or a contact,
//! and the parts count what they dropped.
//!
//! The noise session holds no part's key, so the parts refuse its payloads
//! by source before decoding them (`net::trust`): this tests the trust
//! gate under a flood of noise, not the decoders. Copies that would stay
//! valid (another seq, tick or id: forgeries rather than noise) are refused
//! the same way (the CLI test `trust.rs` spoofs on purpose). NaN, ∞ and
//! out-of-range values from a *trusted* sender, which do reach the
//! decoders, are the node tests' (`world/tests/it/node.rs`: a trusted
//! agent's NaN commands; `agent/tests/it/node.rs`: the world's own NaN
//! ticks), and the decoders meet random bytes in the fuzz targets.

use ciborium::Value;
use engine::{RunEvent, RunOptions, scenario};
use net::{NetConfig, open_session};
use rand::{Rng, RngExt};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use zenoh::sample::Locality;

#[test]
fn a_swarm_survives_poisoned_copies_and_random_bytes_on_every_key() {
    let s = scenario::build("robotarium-5", 0).unwrap();
    let options = RunOptions::for_scenario(&s);
    let (tx, rx) = std::sync::mpsc::channel::<(String, String)>();
    let stop = Arc::new(AtomicBool::new(false));
    let sent = Arc::new(AtomicU64::new(0));
    let (stop_noise, sent_noise) = (stop.clone(), sent.clone());
    let noise = std::thread::spawn(move || {
        let (swarm, endpoint) = rx.recv().expect("the run announces its swarm");
        let rt = tokio::runtime::Runtime::new().unwrap();
        rt.block_on(async move {
            let session = open_session(&NetConfig::loopback_connecting_to(&endpoint))
                .await
                .unwrap();
            let (heard_tx, mut heard) = tokio::sync::mpsc::channel::<(String, Vec<u8>)>(256);
            let _sub = session
                .declare_subscriber(format!("baton/{swarm}/**"))
                .allowed_origin(Locality::Remote)
                .callback(move |sample| {
                    let key = sample.key_expr().as_str().to_owned();
                    // A full queue skips samples: the noise keeps pace.
                    let _ = heard_tx.try_send((key, sample.payload().to_bytes().into_owned()));
                })
                .await
                .unwrap();
            let mut rng = test_support::rng::seeded(7);
            let mut keys: Vec<String> = Vec::new();
            let mut n = 0u64;
            while !stop_noise.load(Ordering::Relaxed) {
                let Ok(Some((key, payload))) =
                    tokio::time::timeout(std::time::Duration::from_millis(100), heard.recv()).await
                else {
                    continue;
                };
                n += 1;
                if !n.is_multiple_of(4) {
                    continue;
                }
                if !keys.contains(&key) {
                    keys.push(key.clone());
                }
                let Some(copy) = poisoned(&payload, &mut rng) else {
                    continue;
                };
                let other = keys[(n as usize / 4) % keys.len()].clone();
                let len = rng.random_range(0..=payload.len().max(1));
                let junk: Vec<u8> = (0..len).map(|_| rng.random::<u8>()).collect();
                if session.put(&key, copy).await.is_ok() && session.put(&other, junk).await.is_ok()
                {
                    sent_noise.fetch_add(2, Ordering::Relaxed);
                }
            }
            let _ = session.close().await;
        });
    });
    let r = engine::run(&s, &options, &mut |e| {
        if let RunEvent::Swarm { name, endpoint } = e {
            let _ = tx.send((name.to_string(), endpoint.to_string()));
        }
    })
    .unwrap();
    stop.store(true, Ordering::Relaxed);
    noise.join().expect("the noise thread does not panic");
    let sent = sent.load(Ordering::Relaxed);
    let m = r.messages.clone().expect("a zenoh run counts messages");
    let dropped = m.host_dropped + m.world_commands_dropped + m.monitor_dropped;
    assert!(sent > 1000, "the noise ran ({sent} payloads)");
    assert!(dropped > 0, "the noise was dropped and counted");
    assert!(
        m.host_refused_source > 0 && m.world_refused_source > 0,
        "the noise is refused by source: {m:?}"
    );
    assert!(r.finished, "{}", r.summary());
    assert_eq!(r.collision_ticks, 0, "{}", r.summary());
    let world = r.world.expect("the zenoh run has the rapier world");
    assert_eq!(world.robot_robot, 0, "{}", r.summary());
}

/// `payload` (CBOR) with one of its floats, picked at random, replaced by
/// NaN, +∞ or −∞; `None` if it has none.
fn poisoned(payload: &[u8], rng: &mut impl Rng) -> Option<Vec<u8>> {
    /// Visits the floats in order; `f` gets each one's index.
    fn floats(v: &mut Value, next: &mut usize, f: &mut impl FnMut(usize, &mut f64)) {
        match v {
            Value::Float(x) => {
                f(*next, x);
                *next += 1;
            }
            Value::Array(items) => items.iter_mut().for_each(|i| floats(i, next, f)),
            Value::Map(entries) => entries.iter_mut().for_each(|(_, i)| floats(i, next, f)),
            Value::Tag(_, inner) => floats(inner, next, f),
            _ => {}
        }
    }
    let mut value: Value = ciborium::from_reader(payload).ok()?;
    let mut count = 0;
    floats(&mut value, &mut count, &mut |_, _| {});
    if count == 0 {
        return None;
    }
    let pick = rng.random_range(0..count);
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][rng.random_range(0..3)];
    floats(&mut value, &mut 0, &mut |i, x| {
        if i == pick {
            *x = bad;
        }
    });
    let mut out = Vec::new();
    ciborium::into_writer(&value, &mut out).ok()?;
    Some(out)
}
