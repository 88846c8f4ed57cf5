//! `baton run` tells how to attach to it: before the first tick it prints
//! `swarm <name> on <endpoint>`, and a `baton viz` started from that line
//! joins the running swarm, records it and stops when the run's world does.
//! (`--realtime`, so the run lasts long enough to be joined; 20 s of sim
//! time, not finished: exit 1 with a summary.)

use std::time::Duration;
use test_support::process::Part;

const BATON: &str = env!("CARGO_BIN_EXE_baton");

#[test]
fn baton_viz_joins_a_running_baton_run_from_the_line_it_prints() {
    let dir = std::env::temp_dir().join(format!("baton-attach-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rrd = dir.join("joined.rrd");
    let mut run = Part::spawn(
        BATON,
        "baton run",
        &[
            "run",
            "robotarium-5",
            "--realtime",
            "--max-time",
            "20",
            "--no-recording",
        ],
    );
    let line = run.wait_line("swarm ", Duration::from_secs(30));
    // "<name> on <endpoint> (attach: baton viz …)"
    let mut words = line.split_whitespace();
    let name = words.next().expect("a swarm name").to_string();
    assert_eq!(words.next(), Some("on"), "{line}");
    let endpoint = words.next().expect("an endpoint").to_string();
    assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{line}");
    assert!(
        line.contains(&format!("--swarm {name} --connect {endpoint}")),
        "{line}"
    );
    let mut viz = Part::spawn(
        BATON,
        "baton viz",
        &[
            "viz",
            "robotarium-5",
            "--swarm",
            &name,
            "--connect",
            &endpoint,
            "--save",
            rrd.to_str().unwrap(),
        ],
    );
    viz.wait_line("ready", Duration::from_secs(30));
    let status = run.wait_exit(Duration::from_secs(120));
    assert_eq!(
        status.code(),
        Some(1),
        "not finished in 20 s\n{}",
        run.transcript()
    );
    assert!(
        run.out.iter().any(|l| l.contains("collisions: 0 ticks")),
        "{}",
        run.transcript()
    );
    let status = viz.wait_exit(Duration::from_secs(30));
    assert!(status.success(), "viz: {status}\n{}", viz.transcript());
    // The bridge's own line: it logged frames of the joined run.
    // "… {n} frames logged (…)"
    let frames: u64 = (viz.out.iter())
        .filter(|l| l.starts_with("viz:"))
        .find_map(|l| {
            let words: Vec<&str> = l.split_whitespace().collect();
            let at = words.iter().position(|w| *w == "frames")?;
            words.get(at.checked_sub(1)?)?.parse().ok()
        })
        .unwrap_or_else(|| panic!("no frame count\n{}", viz.transcript()));
    assert!(frames > 100, "{frames} frames\n{}", viz.transcript());
    assert!(std::fs::metadata(&rrd).unwrap().len() > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}
