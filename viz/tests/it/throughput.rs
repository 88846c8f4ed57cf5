//! The bridge records every message of 64 agents at 30 Hz, paced in real
//! time, without dropping one.
//!
//! A synthetic swarm (tests/common) publishes, every 1/30 s for 10 s, one
//! world tick (64 poses, the link graph) and, from 8 host sessions of 8
//! agents each, 64 states (each with 64 relayed estimates, as the real
//! agents' gossip) and 64 telemetry messages with Voronoi cells: 129
//! messages per tick, 38 700 in all, over Zenoh on 127.0.0.1, recorded to
//! an `.rrd` file. Asserted: every message arrives (received = sent, no
//! gaps in any sender's sequence numbers) and every frame is complete. How
//! fast the bridge is (the lag from a tick's last message to its frame)
//! is not a test's to say: a loaded machine is slower, and that is no
//! fault of the bridge; the report's `recording.lag_ms_*` has it.

use crate::common::{Fake, WAIT};
use std::sync::mpsc;
use std::time::Duration;
use viz::{Bridge, BridgeOptions, Target};

const N: usize = 64;
const HOSTS: usize = 8;
const HZ: u64 = 30;
const TICKS: u64 = 10 * HZ;

// Puts use Zenoh's blocking congestion control (`net::put_message`): with
// the default (drop), one run in two under other builds' load lost a frame.
// Since: 0 lost in every run, also with both cores busy (p99 lag 11.7 ms).
#[tokio::test(flavor = "multi_thread")]
async fn records_every_message_of_64_agents_at_30_hz() {
    let fake = Fake::new("viz-throughput", N, HOSTS).await;
    let scene = crate::common::scene("throughput-64", N);
    let dir = std::env::temp_dir().join(format!("baton-viz-throughput-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("throughput.rrd");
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
    let sent = fake
        .publish(TICKS, Duration::from_nanos(1_000_000_000 / HZ))
        .await;
    let logged = tokio::task::spawn_blocking(move || {
        let mut at = vec![false; TICKS as usize];
        while at.iter().any(|logged| !logged) {
            match frames.recv_timeout(WAIT) {
                Ok((tick, _)) => at[tick as usize] = true,
                Err(_) => break,
            }
        }
        at
    })
    .await
    .unwrap();
    let report = bridge.finish().await;
    fake.close().await;
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    assert!(size > 0, "{}: nothing recorded", path.display());
    let _ = std::fs::remove_dir_all(&dir);

    assert!(logged.iter().all(|l| *l), "every frame was logged");
    let sent_total = sent.ticks + sent.states + sent.telemetry + sent.events;
    let received =
        report.ticks.received + report.states.received + report.telemetry.received + report.events;
    assert_eq!(received, sent_total, "{}", report.line());
    assert_eq!(
        report.ticks.missing + report.states.missing + report.telemetry.missing,
        0
    );
    assert_eq!(report.decode.dropped(), 0);
    assert_eq!((report.paint.frames, report.assembly.partial), (TICKS, 0));
}
