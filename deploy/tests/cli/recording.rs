//! The Rerun recording of a run, checked with
//! Rerun's own tools (`rerun-sdk==0.36.3` in the test venv: `rerun rrd
//! verify`, the headless viewer, `rerun.experimental.RrdReader` through
//! `viz/scripts/rrd_dump.py`).
//!
//! - `baton run robotarium-5 --save r.rrd` writes a recording that `rerun
//!   rrd verify` accepts; read back, it has the entity tree's layers, one
//!   transition line per agent phase switch of the run's report, and every
//!   available link joins two robots within Δ at its tick;
//! - `rerun --headless --screenshot-to` of it (lavapipe) is not blank: the
//!   world column has robots, links and walls (many non-background pixels
//!   of several colours), the plots column has curves;
//! - `baton viz` in its own process, attached to `baton world` and two
//!   `baton agent` processes, records the same content (robots, links,
//!   missing links per tick, transition lines) as the in-process bridge of
//!   `baton run`, over the whole mission (both runs are lockstep, hence
//!   deterministic).
//!
//! Every wait has a deadline; a [`Part`] that is dropped kills its process.

use test_support::python;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;
use test_support::process::Part;

const BATON: &str = env!("CARGO_BIN_EXE_baton");
const SCENARIO: &str = "robotarium-5";
const DELTA: f64 = 0.6;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("baton-recording-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `rrd_dump.py`'s JSON for `rrd`.
fn dump(rrd: &Path) -> Value {
    let python = python::python_with_zenoh().unwrap_or_else(|e| panic!("{e}"));
    let script = test_support::repo::path("viz/scripts/rrd_dump.py");
    let out = Command::new(&python).arg(script).arg(rrd).output().unwrap();
    assert!(
        out.status.success(),
        "rrd_dump.py {}: {}",
        rrd.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The in-process run, once for all tests: its recording, dump and report.
struct InProcess {
    dir: PathBuf,
    rrd: PathBuf,
    dump: Value,
    report: Value,
}

fn in_process() -> &'static InProcess {
    static RUN: OnceLock<InProcess> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("run");
        let rrd = dir.join("r.rrd");
        let json = dir.join("r.json");
        let mut run = Part::spawn(
            BATON,
            "baton run",
            &[
                "run",
                SCENARIO,
                "--save",
                rrd.to_str().unwrap(),
                "--report",
                json.to_str().unwrap(),
            ],
        );
        let status = run.wait_exit(Duration::from_secs(300));
        assert!(
            status.success(),
            "baton run: {status}\n{}",
            run.transcript()
        );
        let open = format!("open it with `rerun {}`", rrd.display());
        assert!(
            run.out.iter().any(|l| l.contains(&open)),
            "{}",
            run.transcript()
        );
        let report: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        InProcess {
            dump: dump(&rrd),
            dir,
            rrd,
            report,
        }
    })
}

fn points(v: &Value) -> Vec<[f64; 2]> {
    (v.as_array().unwrap().iter())
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect()
}

#[test]
fn baton_run_saves_a_recording_rerun_verifies_and_reads_back() {
    let run = in_process();
    let rerun = python::rerun_cli().unwrap_or_else(|e| panic!("{e}"));
    let verify = Command::new(&rerun)
        .args(["rrd", "verify"])
        .arg(&run.rrd)
        .output()
        .unwrap();
    assert!(verify.status.success(), "rerun rrd verify failed");

    let d = &run.dump;
    let entities: Vec<&str> = (d["entities"].as_array().unwrap().iter())
        .map(|e| e.as_str().unwrap())
        .collect();
    for path in [
        "world/walls",
        "swarm/robots",
        "swarm/trails",
        "swarm/links/available",
        "swarm/links/required_missing",
        "graph",
        "consensus/sigma",
        "consensus/eta",
        "control/norm",
        "qp/solve_us",
        "events/transitions",
    ] {
        assert!(
            entities.contains(&format!("/{path}").as_str()),
            "{path} missing: {entities:?}"
        );
    }

    // One transition line per agent phase switch, as the report counts them.
    let switches = run.report["switches"].as_u64().unwrap();
    let transitions = d["transitions"].as_array().unwrap();
    assert_eq!(transitions.len() as u64, switches);
    assert_eq!(
        switches,
        5 * 4,
        "5 agents: execute 0, assemble 1, execute 1, finished"
    );
    assert_eq!(
        run.report["recording"]["transitions"].as_u64(),
        Some(switches)
    );
    assert_eq!(run.report["recording"]["states_missing"].as_u64(), Some(0));

    // Every available link joins two robots within Δ at its tick.
    let ticks = d["ticks"].as_object().unwrap();
    let ran = run.report["ticks"].as_u64().unwrap();
    assert!(
        ticks.len() as u64 >= ran,
        "{} ticks recorded, the run had {ran}",
        ticks.len()
    );
    let (mut links, mut missing) = (0, 0);
    for (tick, frame) in ticks {
        let robots = points(&frame["robots"]);
        assert_eq!(robots.len(), 5, "tick {tick}");
        for strip in frame["available"].as_array().unwrap() {
            let ends = points(strip);
            let on_robot = |q: &[f64; 2]| robots.iter().any(|r| r == q);
            assert!(
                ends.len() == 2 && on_robot(&ends[0]) && on_robot(&ends[1]),
                "tick {tick}: {ends:?}"
            );
            let dist =
                ((ends[0][0] - ends[1][0]).powi(2) + (ends[0][1] - ends[1][1]).powi(2)).sqrt();
            assert!(
                dist <= DELTA + 1e-5,
                "tick {tick}: an available link of {dist} m"
            );
            links += 1;
        }
        missing += frame["missing"].as_array().map_or(0, |m| m.len());
    }
    // (1,5) starts beyond Δ and (2,5), (3,5) must be assembled: some
    // required links are missing for a while.
    assert!(links > 0 && missing > 0, "links {links}, missing {missing}");
}

#[test]
fn the_headless_viewer_shows_robots_links_and_plots() {
    let run = in_process();
    let rerun = python::rerun_cli().unwrap_or_else(|e| panic!("{e}"));
    let shot = run.dir.join("shot.png");
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let out = Command::new(&rerun)
        .args([
            "--headless",
            "--bind",
            "127.0.0.1",
            "--port",
            &port.to_string(),
        ])
        .args(["--window-size", "1400x800", "--screenshot-to"])
        .arg(&shot)
        .arg(&run.rrd)
        .output()
        .unwrap();
    assert!(
        out.status.success() && shot.exists(),
        "rerun --headless --screenshot-to failed (lavapipe: apt-get install mesa-vulkan-drivers):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    if let Some(copy) = std::env::var_os("BATON_SCREENSHOT_OUT") {
        std::fs::copy(&shot, copy).unwrap();
    }
    let python = python::python_with_zenoh().unwrap();
    let script = test_support::repo::path("viz/scripts/shot_check.py");
    let out = Command::new(&python)
        .arg(script)
        .arg(&shot)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let c: Value = serde_json::from_slice(&out.stdout).unwrap();
    let (w, h) = (c["width"].as_u64().unwrap(), c["height"].as_u64().unwrap());
    let world_area = (w * 3 / 7) * h;
    let columns: Vec<u64> = (c["columns"].as_array().unwrap().iter())
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert!(
        columns[0] * 100 > world_area,
        "world column nearly blank: {c}"
    );
    assert!(
        c["world_colors"].as_u64().unwrap() >= 20,
        "world column of few colours: {c}"
    );
    assert!(
        columns[1] * 200 > (w * 2 / 7) * h,
        "plots column nearly blank: {c}"
    );
}

#[test]
fn baton_viz_in_its_own_process_records_the_same_content() {
    let run = in_process();
    let dir = scratch("viz");
    let rrd = dir.join("b.rrd");
    let swarm = format!("viz-processes-{}", std::process::id());
    let mut world = Part::spawn(
        BATON,
        "world",
        &["world", SCENARIO, "--swarm", &swarm, "--wait-for-viz", "1"],
    );
    let endpoint = world.wait_line("listening on", Duration::from_secs(20));
    let mut viz = Part::spawn(
        BATON,
        "viz",
        &[
            "viz",
            SCENARIO,
            "--swarm",
            &swarm,
            "--connect",
            &endpoint,
            "--save",
            rrd.to_str().unwrap(),
        ],
    );
    viz.wait_line("recording to", Duration::from_secs(20));
    let mut agents: Vec<Part> = ["1..=3", "4..=5"]
        .iter()
        .map(|ids| {
            Part::spawn(
                BATON,
                &format!("agents {ids}"),
                &[
                    "agent",
                    SCENARIO,
                    "--swarm",
                    &swarm,
                    "--ids",
                    ids,
                    "--connect",
                    &endpoint,
                ],
            )
        })
        .collect();
    viz.wait_line("ready", Duration::from_secs(60));
    let status = world.wait_exit(Duration::from_secs(300));
    assert!(status.success(), "world: {status}\n{}", world.transcript());
    for a in &mut agents {
        let status = a.wait_exit(Duration::from_secs(30));
        assert!(status.success(), "{}: {status}\n{}", a.name, a.transcript());
    }
    let status = viz.wait_exit(Duration::from_secs(60));
    assert!(status.success(), "viz: {status}\n{}", viz.transcript());
    let line = viz.wait_line("viz:", Duration::ZERO);
    assert!(
        line.contains("missing: 0 ticks, 0 states, 0 telemetry"),
        "{line}"
    );

    let (a, b) = (&run.dump, &dump(&rrd));
    let (ta, tb) = (
        a["ticks"].as_object().unwrap(),
        b["ticks"].as_object().unwrap(),
    );
    let ran = run.report["ticks"].as_u64().unwrap();
    for t in 0..=ran {
        let key = t.to_string();
        let (fa, fb) = (&ta[&key], &tb[&key]);
        assert!(!fb.is_null(), "tick {t} not in the baton viz recording");
        for layer in ["robots", "labels", "available", "missing"] {
            assert_eq!(fa[layer], fb[layer], "tick {t}, {layer}");
        }
    }
    assert_eq!(
        a["transitions"], b["transitions"],
        "transition lines differ"
    );
    assert_eq!(a["entities"], b["entities"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Whether `p` lies inside the closed ring (even–odd rule).
fn ring_contains(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    for k in 0..ring.len() {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        {
            inside = !inside;
        }
    }
    inside
}

/// The flagship's recording shows the searchers' Voronoi cells while they
/// run coverage in RESCUE ("rescue: search the rooms"; seed 0's target is
/// found by team 1, so robots 1 to 4 search), read back with Rerun's
/// reader: at every tick a cell is drawn, it is labelled with a searcher,
/// its rings hold its own robot and no other searcher, and cells are drawn
/// only between the searchers entering and leaving that stage.
#[test]
fn the_securing_a_building_recording_shows_the_searchers_voronoi_cells() {
    let dir = scratch("sab");
    let rrd = dir.join("s.rrd");
    let mut run = Part::spawn(
        BATON,
        "baton run",
        &[
            "run",
            "securing-a-building",
            "--save",
            rrd.to_str().unwrap(),
        ],
    );
    let status = run.wait_exit(Duration::from_secs(600));
    assert!(
        status.success(),
        "baton run: {status}\n{}",
        run.transcript()
    );
    let d = dump(&rrd);
    let entities = d["entities"].as_array().unwrap();
    assert!(
        entities.iter().any(|e| e == "/swarm/voronoi"),
        "no swarm/voronoi: {entities:?}"
    );

    // The ticks each searcher executes the search stage in.
    let transitions = d["transitions"].as_array().unwrap();
    let window = |agent: &str| {
        let of: Vec<(u64, &str)> = (transitions.iter())
            .filter_map(|t| Some((t[0].as_u64()?, t[1].as_str()?)))
            .filter(|(_, line)| line.starts_with(&format!("{agent} ")))
            .collect();
        let k = of
            .iter()
            .position(|(_, l)| l.contains("executes") && l.contains("rescue: search the rooms"))
            .unwrap_or_else(|| panic!("{agent} never searches: {of:?}"));
        (of[k].0, of.get(k + 1).map_or(u64::MAX, |n| n.0))
    };
    const SEARCHERS: [&str; 4] = ["1", "2", "3", "4"];
    // The rooms they cover: the north building's inset (seed 0's target),
    // in the world's axes (the recording's view negates y: viz/src/paint.rs).
    let map = mission_kit::Map::load(test_support::repo::path(
        "missions/maps/securing-a-building.toml",
    ))
    .unwrap();
    let rooms = map.buildings[map.building_index("north").unwrap()]
        .rooms()
        .clone();
    let walls: Vec<mission_kit::Segment> = map.walls().iter().map(|(_, w)| *w).collect();
    let windows = SEARCHERS.map(|id| (id, window(&format!("agent {id}"))));

    let mut drawn = [0u64; SEARCHERS.len()];
    let mut ticks_with_cells = 0;
    let mut first_last = (u64::MAX, 0);
    for (tick, frame) in d["ticks"].as_object().unwrap() {
        let Some(rings) = frame["voronoi"].as_array() else {
            continue;
        };
        let t: u64 = tick.parse().unwrap();
        ticks_with_cells += 1;
        first_last = (first_last.0.min(t), first_last.1.max(t));
        let labels = frame["voronoi_labels"].as_array().unwrap();
        assert_eq!(labels.len(), rings.len(), "tick {t}");
        let robots = points(&frame["robots"]);
        let robot_labels = frame["labels"].as_array().unwrap();
        let robot = |id: &str| robots[robot_labels.iter().position(|l| l == id).unwrap()];
        for (id, (enter, leave)) in &windows {
            let own: Vec<Vec<[f64; 2]>> = (rings.iter().zip(labels))
                .filter(|(_, l)| l.as_str() == Some(id))
                .map(|(r, _)| points(r))
                .collect();
            if own.is_empty() {
                continue;
            }
            assert!(
                *enter <= t && t <= *leave,
                "tick {t}: agent {id}'s cell drawn outside its search ({enter}..{leave})"
            );
            let holds = |p: [f64; 2]| own.iter().filter(|r| ring_contains(r, p)).count() % 2 == 1;
            // A searcher still in the doorway, outside the rooms, has the
            // rooms' part nearest it for its cell, and its neighbours' cells
            // reach the door line it stands on; in the rooms, each robot is
            // in its own cell and in the cell of no other searcher near it.
            let in_rooms = |id: &str| {
                let [x, y] = robot(id);
                rooms.contains(mission_kit::Vec2::new(x, -y))
            };
            assert!(
                holds(robot(id)) || !in_rooms(id),
                "tick {t}: robot {id} in the rooms but outside its cell {own:?}"
            );
            // A cell is built over the robots its robot hears (within
            // Δ = 0.5 m, in sight): one farther off may lie in it.
            let near = |other: &str| {
                let ([a, b], [c, d]) = (robot(id), robot(other));
                let link = mission_kit::Segment::new(
                    mission_kit::Vec2::new(a, -b),
                    mission_kit::Vec2::new(c, -d),
                );
                (a - c).hypot(b - d) < 0.45 && !walls.iter().any(|w| w.intersects(&link))
            };
            for other in SEARCHERS.iter().filter(|o| *o != id) {
                assert!(
                    !holds(robot(other)) || !in_rooms(other) || !near(other),
                    "tick {t}: robot {other} inside {id}'s cell ({:?} {:?})",
                    robot(id),
                    robot(other)
                );
            }
            drawn[SEARCHERS.iter().position(|s| s == id).unwrap()] += 1;
        }
        for l in labels {
            assert!(
                SEARCHERS.iter().any(|s| l == *s),
                "tick {t}: a cell of agent {l}"
            );
        }
    }
    // Every searcher's cells were drawn and checked.
    assert!(drawn.iter().all(|&n| n > 0), "cells drawn: {drawn:?}");
    // Drawn through the search: at least half its ticks have cells.
    let (enter, leave) = windows[0].1;
    assert!(
        ticks_with_cells * 2 >= leave - enter,
        "{ticks_with_cells} ticks with cells in a search of {} ticks",
        leave - enter
    );
    let _ = std::fs::remove_dir_all(&dir);
}
