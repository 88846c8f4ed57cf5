//! The bridge over real Zenoh sessions on 127.0.0.1, fed by a synthetic
//! swarm (tests/common): everything sent is received and logged once, a
//! garbage payload is dropped and counted, and the `.rrd` file it saves
//! is read back with Rerun's own Python reader (`rerun-sdk==0.36.3`):
//! every layer of the entity tree exists (buildings, zones and Voronoi
//! cells included), and every available link joins two robots within Δ.

use test_support::python;

use crate::common::{DELTA, Fake, WAIT};
use std::process::Command;
use std::sync::mpsc;
use std::time::Duration;
use viz::{Bridge, BridgeOptions, Target};

const N: usize = 6;
const TICKS: u64 = 80;

#[tokio::test(flavor = "multi_thread")]
async fn everything_sent_is_logged_and_reads_back() {
    let fake = Fake::new("viz-loopback", N, 2).await;
    let scene = crate::common::scene("loopback", N);
    let dir = std::env::temp_dir().join(format!("baton-viz-loopback-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("loopback.rrd");
    let rec = viz::open(&Target::Save(path.clone()), &scene).unwrap();
    let (frames_tx, frames) = mpsc::channel();
    let options = BridgeOptions {
        id: 0,
        on_frame: Some(frames_tx),
    };
    let bridge = Bridge::start(&fake.bridge_session, &fake.keys, scene, rec, options)
        .await
        .unwrap();
    fake.wait_for_bridge().await;
    fake.publish_oddities(0.0).await;
    // Paced (500 Hz): unpaced, the small world ticks outrun the agents'
    // messages by more than the assembler's patience (LATE_TICKS), which
    // no lockstep world can do.
    let sent = fake.publish(TICKS, Duration::from_millis(2)).await;
    // The last frame logged means every earlier message was handled.
    let last = tokio::task::spawn_blocking(move || {
        loop {
            match frames.recv_timeout(WAIT) {
                Ok((tick, _)) if tick == TICKS - 1 => return Ok(()),
                Ok(_) => {}
                Err(e) => return Err(e),
            }
        }
    });
    let last = last.await.unwrap();
    let report = bridge.finish().await;
    assert!(
        last.is_ok(),
        "the last frame was not logged: {}",
        report.line()
    );
    fake.close().await;

    assert_eq!(report.ticks.received, sent.ticks);
    assert_eq!(report.states.received, sent.states + 1, "one garbage state");
    assert_eq!(report.telemetry.received, sent.telemetry);
    assert_eq!(report.events, sent.events + 2, "one detection, one note");
    assert_eq!(report.decode.dropped(), 1);
    assert_eq!(report.decode.malformed, 1);
    assert_eq!(
        (
            report.ticks.missing,
            report.states.missing,
            report.telemetry.missing
        ),
        (0, 0, 0)
    );
    assert_eq!(report.paint.frames, TICKS);
    assert_eq!(report.assembly.partial, 0);
    assert_eq!(report.paint.transitions, sent.events);
    assert_eq!(report.paint.transitions, 3 * N as u64);
    assert_eq!((report.paint.detections, report.paint.notes), (1, 1));
    assert_eq!(report.paint.log_errors, 0);
    assert_eq!(report.flush_error, None);

    // Read the file back with Rerun's reader.
    let python = python::python_with_zenoh().unwrap_or_else(|e| panic!("{e}"));
    let script = test_support::repo::package().join("scripts/rrd_dump.py");
    let out = Command::new(&python)
        .arg(script)
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "rrd_dump.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dump: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let entities: Vec<&str> = (dump["entities"].as_array().unwrap().iter())
        .map(|e| e.as_str().unwrap())
        .collect();
    for path in viz::style::ALL_PATHS {
        assert!(
            entities.contains(&format!("/{path}").as_str()),
            "{path} missing from {entities:?}"
        );
    }
    for path in [
        "world/walls",
        "world/buildings",
        "world/base",
        "world/safe_zone",
    ] {
        let statics = dump["static"].as_array().unwrap();
        assert!(
            statics.iter().any(|s| s == &format!("/{path}")),
            "{path} not static"
        );
    }
    assert_eq!(
        dump["transitions"].as_array().unwrap().len() as u64,
        sent.events
    );
    assert_eq!(dump["detections"].as_array().unwrap().len(), 1);
    let ticks = dump["ticks"].as_object().unwrap();
    assert_eq!(ticks.len() as u64, TICKS);
    let mut links = 0;
    for (tick, frame) in ticks {
        let robots = points(&frame["robots"]);
        assert_eq!(robots.len(), N, "tick {tick}");
        // Positions are what the fake world sent (f32 in the recording),
        // y negated: Rerun's 2-D views draw y downwards, the world's y is up.
        let t: u64 = tick.parse().unwrap();
        for (i, p) in robots.iter().enumerate() {
            let want = crate::common::position(i, N, t);
            assert!((p[0] - want.x).abs() < 1e-5 && (p[1] + want.y).abs() < 1e-5);
        }
        for strip in frame["available"].as_array().unwrap() {
            let ends = points(strip);
            assert_eq!(ends.len(), 2);
            let on_robot = |q: &[f64; 2]| robots.iter().any(|r| r == q);
            assert!(
                on_robot(&ends[0]) && on_robot(&ends[1]),
                "tick {tick}: {ends:?}"
            );
            let d = ((ends[0][0] - ends[1][0]).powi(2) + (ends[0][1] - ends[1][1]).powi(2)).sqrt();
            assert!(d <= DELTA + 1e-5, "tick {tick}: link of {d} m");
            links += 1;
        }
    }
    assert!(links > 0, "no links recorded");
    // The chords (i, i+2) are beyond the fake world's link range: while
    // the robots assemble stage 1 they are shown as missing.
    let missing: usize = (ticks.values())
        .map(|f| f["missing"].as_array().map_or(0, |m| m.len()))
        .sum();
    assert!(missing > 0, "no missing links recorded");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `[[x, y], ...]` from JSON.
fn points(v: &serde_json::Value) -> Vec<[f64; 2]> {
    (v.as_array().unwrap().iter())
        .map(|p| {
            let p = p.as_array().unwrap();
            [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]
        })
        .collect()
}
