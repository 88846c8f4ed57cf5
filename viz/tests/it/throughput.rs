//! The bridge keeps up with 64 agents
//! at 30 Hz in real time without dropping messages.
//!
//! A synthetic swarm (tests/common) publishes, every 1/30 s for 10 s, one
//! world tick (64 poses, the link graph) and, from 8 host sessions of 8
//! agents each, 64 states (each with 64 relayed estimates, as the real
//! agents' gossip) and 64 telemetry messages with Voronoi cells: 129
//! messages per tick, 38 700 in all, over Zenoh on 127.0.0.1, recorded to
//! an `.rrd` file. Asserted: every message arrives (received = sent, no
//! gaps in any sender's sequence numbers) and every frame is complete. The
//! lag from a tick's last message being put to its frame being logged
//! (p50, p99, max, first and last second) is measured and printed, not
//! asserted (`cargo test --release -p baton-viz --test it throughput --
//! --nocapture`).

use crate::common::{Fake, WAIT};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use viz::{Bridge, BridgeOptions, Target};

const N: usize = 64;
const HOSTS: usize = 8;
const HZ: u64 = 30;
const TICKS: u64 = 10 * HZ;

// Puts use Zenoh's blocking congestion control (`net::put_message`): with
// the default (drop), one run in two under other builds' load lost a frame.
// Since: 0 lost in every run, also with both cores busy (p99 lag 11.7 ms).
#[tokio::test(flavor = "multi_thread")]
async fn keeps_up_with_64_agents_at_30_hz() {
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
    let wall = Instant::now();
    let sent = fake
        .publish(TICKS, Duration::from_nanos(1_000_000_000 / HZ))
        .await;
    let publish_time = wall.elapsed();
    let logged = tokio::task::spawn_blocking(move || {
        let mut at = vec![None; TICKS as usize];
        while at.iter().any(Option::is_none) {
            match frames.recv_timeout(WAIT) {
                Ok((tick, when)) => at[tick as usize] = Some(when),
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
    let _ = std::fs::remove_dir_all(&dir);

    let lags: Vec<f64> = (logged.iter().zip(&sent.done_at))
        .map(|(l, s)| {
            let l = l.expect("every frame was logged");
            l.saturating_duration_since(*s).as_secs_f64() * 1e3
        })
        .collect();
    let mut sorted = lags.clone();
    sorted.sort_by(f64::total_cmp);
    let pct = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let first = mean(&lags[..HZ as usize]);
    let last = mean(&lags[lags.len() - HZ as usize..]);
    let sent_total = sent.ticks + sent.states + sent.telemetry + sent.events;
    let received =
        report.ticks.received + report.states.received + report.telemetry.received + report.events;
    println!(
        "64 agents at {HZ} Hz for {TICKS} ticks ({:.2} s of publishing): sent {sent_total} messages \
         ({} ticks, {} states, {} telemetry, {} events), received {received}; missing {}; \
         frames {} ({} partial); put-to-logged lag p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms \
         (first second's mean {first:.2} ms, last second's {last:.2} ms); \
         bridge-internal lag p50 {:.2} ms p99 {:.2} ms; queue max {}; recording {:.1} MB",
        publish_time.as_secs_f64(),
        sent.ticks,
        sent.states,
        sent.telemetry,
        sent.events,
        report.ticks.missing + report.states.missing + report.telemetry.missing,
        report.paint.frames,
        report.assembly.partial,
        pct(0.5),
        pct(0.99),
        sorted[sorted.len() - 1],
        report.lag_ms[0],
        report.lag_ms[1],
        report.max_queue,
        size as f64 / 1e6,
    );
    assert_eq!(received, sent_total, "{}", report.line());
    assert_eq!(
        report.ticks.missing + report.states.missing + report.telemetry.missing,
        0
    );
    assert_eq!(report.decode.dropped(), 0);
    assert_eq!((report.paint.frames, report.assembly.partial), (TICKS, 0));
    // How fast (the publisher's pace, the lag and whether it grows) is
    // printed above, not asserted: a loaded machine is slower, and that is
    // no fault of the bridge. Nothing lost is the promise asserted here.
    println!(
        "throughput: publishing took {publish_time:?} for {:.1} s of ticks; lag first second {first:.2} ms, last {last:.2} ms",
        TICKS as f64 / HZ as f64
    );
}
