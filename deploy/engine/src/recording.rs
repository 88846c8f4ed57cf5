//! Recording a run with the Rerun bridge (the `viz` crate).
//!
//! - [`scene_of`]: a scenario's static picture for the bridge (walls,
//!   buildings, Δ, the plan's required graphs), built the same way by
//!   `baton run` and by `baton viz` on another host.
//! - [`default_target`]: where a run records unless told otherwise, the
//!   file `<scenario>.rrd` (a file, so a headless machine never needs a
//!   viewer).
//! - [`Recorder`]: a started bridge and where it records, with the line
//!   that tells the user how to open the result; its report's part
//!   ([`RecordingSummary`]).
//! - [`LocalRecorder`]: the same for a swarm in one process (the local
//!   transport), fed what the world node and the agents would publish.

use crate::report::RecordingSummary;
use crate::scenario::Scenario;
use std::path::PathBuf;
use viz::{Area, Bridge, BridgeOptions, BridgeReport, Feed, Scene, Stage, Target, Team};
use wire::{AgentState, Event, EventKind, Keys, Telemetry, WorldTick};
use world::TickReport;
use world::node::publish::{detection_event, new_sightings, world_event};

/// The static picture of `scenario` (see the module docs).
pub fn scene_of(scenario: &Scenario) -> Scene {
    let world = scenario.world_config(scenario.dt);
    let robots: Vec<_> = scenario.start.iter().map(|(id, _)| *id).collect();
    let mut walls = vec![world.arena.polygon().vertices];
    walls.extend(world.walls.iter().map(|s| vec![s.a, s.b]));
    let map = scenario.map.as_ref().map(|(m, _)| m);
    let buildings = (world.buildings.iter().enumerate())
        .map(|(i, b)| Area {
            name: map.map_or_else(|| format!("building {i}"), |m| m.buildings[i].name.clone()),
            outline: b.vertices.clone(),
        })
        .collect();
    // With a map, the walls drawn are the map's (doors open), not the
    // outlines; the buildings are drawn as areas.
    if let Some(m) = map {
        walls = vec![world.arena.polygon().vertices];
        walls.extend(m.walls().iter().map(|(_, s)| vec![s.a, s.b]));
    }
    let zone = |name: &str, z: &mission_kit::map::Zone| Area {
        name: name.to_string(),
        outline: z.polygon().vertices,
    };
    let teams = colour_teams(scenario, &robots);
    let plan = &scenario.plan;
    let stages = (0..plan.len())
        .map(|k| Stage {
            behavior: plan.behavior(k).map_or("?", |b| b.name()).to_string(),
            required: plan.required_graph(k).edges().map(|e| e.ends()).collect(),
        })
        .collect();
    Scene {
        name: scenario.name.to_string(),
        teams,
        robots,
        robot_radius: world.robot_radius,
        delta: scenario.config.barrier.delta,
        walls,
        buildings,
        base: map.map(|m| zone("base", &m.base)),
        safe_zone: scenario
            .map
            .as_ref()
            .and_then(|(m, choice)| m.safe_zone_of(choice.building))
            .map(|z| zone("safe zone", z)),
        stages,
    }
}

/// The teams robots are coloured by: a plan's teams may overlap (a team of
/// everyone, sub-teams for one stage), so the largest teams that share no
/// robot, biggest first (ties by name), leaving out a team of every robot
/// unless it is the only one.
fn colour_teams(scenario: &Scenario, robots: &[mission_kit::AgentId]) -> Vec<Team> {
    let mut by_size: Vec<(&String, &Vec<mission_kit::AgentId>)> = (scenario.teams.iter())
        .filter(|(_, m)| m.len() < robots.len())
        .collect();
    by_size.sort_by(|a, b| b.1.len().cmp(&a.1.len()).then(a.0.cmp(b.0)));
    let mut taken = std::collections::BTreeSet::new();
    let mut teams = Vec::new();
    for (name, members) in by_size {
        if members.iter().all(|m| !taken.contains(m)) {
            taken.extend(members.iter().copied());
            teams.push(Team {
                name: name.clone(),
                members: members.clone(),
            });
        }
    }
    if teams.is_empty() {
        teams.push(Team {
            name: "team".into(),
            members: robots.to_vec(),
        });
    }
    teams
}

/// A bridge recording a swarm, and where to.
pub struct Recorder {
    bridge: Bridge,
    target: Target,
}

impl Recorder {
    /// Opens `target` and starts a bridge on `session` for the swarm of
    /// `keys`. Call before the world's first tick to record all of it.
    pub async fn start(
        session: &zenoh::Session,
        keys: &Keys,
        scene: Scene,
        target: Target,
        options: BridgeOptions,
    ) -> Result<Recorder, String> {
        let rec = viz::open(&target, &scene).map_err(|e| e.to_string())?;
        let bridge = Bridge::start(session, keys, scene, rec, options)
            .await
            .map_err(|e| e.to_string())?;
        Ok(Recorder { bridge, target })
    }

    /// Stops the bridge and flushes the recording.
    pub async fn finish(self) -> (BridgeReport, Target) {
        (self.bridge.finish().await, self.target)
    }
}

/// A recording of a swarm run in one process: the bridge's worker, fed
/// directly (nothing is encoded), so the recording and its summary are
/// those of a Zenoh run of the same swarm.
pub struct LocalRecorder {
    feed: Feed,
    target: Target,
    /// The world's previous tick report (for when a sighting starts).
    previous: Option<TickReport>,
}

impl LocalRecorder {
    /// Opens `target` for `scene`.
    pub fn start(scene: Scene, target: Target) -> Result<LocalRecorder, String> {
        let rec = viz::open(&target, &scene).map_err(|e| e.to_string())?;
        let feed = Feed::start(scene, rec).map_err(|e| e.to_string())?;
        Ok(LocalRecorder {
            feed,
            target,
            previous: None,
        })
    }

    /// The world's tick as the world node publishes it, with an event for
    /// each sighting that starts at it (as the node does).
    pub fn world(&mut self, report: &TickReport, tick: &WorldTick) {
        self.feed.world(tick.clone());
        for d in new_sightings(report, self.previous.as_ref()) {
            self.feed.event(detection_event(report.time, d));
        }
        self.previous = Some(report.clone());
    }

    /// What an agent published after a step.
    pub fn agent(&self, state: &AgentState, telemetry: &Telemetry, event: Option<&Event>) {
        self.feed.state(state.clone());
        self.feed.telemetry(telemetry.clone());
        if let Some(e) = event {
            self.feed.event(e.clone());
        }
    }

    /// The world's event that `id` is gone, at `time`.
    pub fn lost(&self, id: mission_kit::AgentId, time: f64) {
        self.feed
            .event(world_event(time, EventKind::AgentLost { id }));
    }

    /// Logs what is queued and flushes; the summary for the report.
    pub fn finish(self) -> (BridgeReport, Target) {
        (self.feed.finish(), self.target)
    }
}

impl RecordingSummary {
    /// What `r`, the bridge's report, says, recorded to `target`.
    pub fn new(r: &BridgeReport, target: &Target) -> Self {
        RecordingSummary {
            target: target.to_string(),
            frames: r.paint.frames,
            partial_frames: r.assembly.partial,
            ticks_received: r.ticks.received,
            ticks_missing: r.ticks.missing,
            states_received: r.states.received,
            states_missing: r.states.missing,
            telemetry_received: r.telemetry.received,
            telemetry_missing: r.telemetry.missing,
            events_received: r.events,
            undecodable: r.decode.dropped(),
            transitions: r.paint.transitions,
            detections: r.paint.detections,
            lag_ms_p50: r.lag_ms[0],
            lag_ms_p99: r.lag_ms[1],
            lag_ms_max: r.lag_ms[2],
            flush_error: r.flush_error.clone(),
        }
    }
}

/// The file a run records to by default: `<scenario>.rrd`.
pub fn default_target(scenario: &str) -> Target {
    Target::Save(PathBuf::from(format!("{scenario}.rrd")))
}

/// What to tell the user once a recording is done.
pub fn how_to_open(target: &Target) -> String {
    match target {
        Target::Save(path) => format!(
            "recording written to {p}; open it with `rerun {p}` (pip install rerun-sdk==0.36.3)",
            p = path.display()
        ),
        other => format!("recorded to {other}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robotarium_5_scene_has_the_arena_and_both_graphs() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let scene = scene_of(&s);
        assert_eq!(scene.robots.len(), 5);
        assert_eq!(scene.walls.len(), 1);
        assert_eq!(scene.walls[0].len(), 4);
        assert_eq!(scene.stages.len(), 2);
        assert_eq!(scene.stages[0].required.len(), 5, "the cycle");
        assert_eq!(scene.stages[1].required.len(), 7, "the fan");
        assert_eq!(scene.delta, 0.6);
    }

    #[test]
    fn default_target_is_a_file_named_after_the_scenario() {
        assert_eq!(
            default_target("robotarium-5"),
            Target::Save("robotarium-5.rrd".into())
        );
    }
}
