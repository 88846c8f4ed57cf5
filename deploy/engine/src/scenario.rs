//! Scenarios: a team, its start, its plan and the framework's parameters,
//! each built from a plan file and a seed (which moves the start), and the
//! world a scenario runs in.
//!
//! Shipped scenarios are plan files under `missions/` compiled into the
//! binary (so `baton run robotarium-5` works from anywhere); any plan file
//! runs by its path (see `plan_file` for the format). [`build_with`] takes
//! a [`Compiler`] that knows behaviors of a program's own.
//!
//! # `robotarium-5` (docs/design.md §7, `missions/robotarium-5.toml`)
//! Five robots, ids 1..5, in a Robotarium-sized arena (3.2 m × 2 m):
//! the paper's relative cyclic pursuit on the cycle 1-2-3-4-5-1, then formation
//! with leader 1 on a minimally rigid fan around robot 5, whose only new
//! edges are (2,5) and (3,5). Barrier: u_max = 0.2 m/s (octagon),
//! Dₐ = 0.17 m, ᾱ(h) = 0.5·sign(h)|h|^0.5 (ρ = 0.5), α = 10h for
//! collisions; consensus: the paper's averaging. The file's comments give
//! the geometry.
//!
//! # `swarm-N` ([`crate::swarm`])
//! N robots in teams of five (and four), one team per cell of a grid, each
//! running robotarium-5's mission: a plan generated from N.
//!
//! # `glue-7` (docs/glue.md, `missions/glue-7.toml`)
//! The same five robots and barrier through seven behaviors (relative
//! cyclic pursuit, formation with leader, a leader-follower chain, cyclic
//! pursuit about the centre, go-to-goal, Voronoi coverage, rendezvous),
//! each with a new edge beyond Δ when the one before ends: the paper's
//! comparison of FCBF transitions with rendezvous as glue
//! (`framework.transition`).

use crate::plan_set::{self, PlanSet};
use agent::brain::Transition;
use agent::consensus::ConsensusRule;
use agent::{BarrierParams, BrainConfig, ClassK, FiniteTimeAlpha};
use mission_kit::{AgentId, Map, Plan, Pose, Segment, TargetChoice};
use plan_file::{
    Compiler, ConsensusSpec, FrameworkSpec, MissionPlan, RobotsSpec, StageTeam, TransitionSpec,
};
use sha2::{Digest, Sha256};
use std::cell::RefCell;
use std::path::Path;
use std::sync::Arc;
use thiserror::Error;
use wire::PlanMap;
use world::{Arena, Dynamics, UnicycleLimits, World, WorldConfig};

/// Robot radius = Dₐ/2 minus this (m): bodies touch just inside Dₐ, so a
/// contact in the world means the safety distance was broken.
pub const RADIUS_MARGIN: f64 = 0.005;

/// A runnable scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub seed: u64,
    pub plan: Arc<Plan>,
    /// The teams of the plan file, by name.
    pub teams: std::collections::BTreeMap<String, Vec<AgentId>>,
    /// The agents' configuration; `config.on_agent_lost` is the plan's
    /// `mission.on_agent_lost`, which the world and the books act on too.
    pub config: BrainConfig,
    /// Every robot and its starting pose, in id order.
    pub start: Vec<(AgentId, Pose)>,
    /// The arena the Zenoh run's world builds (walls at its edges).
    pub arena: Arena,
    /// Default tick (s) and time limit (s) of `baton run`.
    pub dt: f64,
    pub max_time: f64,
    /// The map the plan names, and where the seed put the target and the
    /// subject on it.
    pub map: Option<(Arc<Map>, TargetChoice)>,
    /// Each stage's mission phase (`FIND`, …), in stage order.
    pub phases: Vec<Option<String>>,
    /// Each stage's teams and their members, in stage order (what
    /// [`RunReport::switch_spreads`](crate::RunReport::switch_spreads)
    /// measures by).
    pub stage_teams: Vec<Vec<StageTeam>>,
    /// SHA-256 of the plan file's text (hex): what every part of a swarm
    /// must agree on, and what a report names as its plan.
    pub plan_hash: String,
    /// The texts it was compiled from (served to the parts that join).
    pub source: PlanSource,
}

impl Scenario {
    /// The phase of stage `k`, if the plan names one.
    pub fn phase_of(&self, k: u32) -> Option<&str> {
        self.phases.get(k as usize).and_then(|p| p.as_deref())
    }

    /// The phase that starts with stage `k` (its first stage), if any.
    pub fn phase_starting_at(&self, k: u32) -> Option<&str> {
        let here = self.phase_of(k)?;
        (k == 0 || self.phase_of(k - 1) != Some(here)).then_some(here)
    }

    /// Every robot's id, in id order.
    pub fn ids(&self) -> Vec<AgentId> {
        self.start.iter().map(|(id, _)| *id).collect()
    }

    /// The world this scenario runs in with time step `dt`: single
    /// integrators at the scenario's u_max, radio range Δ, occlusion on,
    /// bodies that touch just inside Dₐ ([`RADIUS_MARGIN`]); its map's
    /// buildings, doors and walls if it has a map (`world::map_load`),
    /// else the bare arena.
    pub fn world_config(&self, dt: f64) -> WorldConfig {
        let barrier = &self.config.barrier;
        let u_max = barrier.u_max.unwrap_or(1.0);
        // Unicycles: GRITSbot limits (wheels, turn rate), top speed u_max.
        let dynamics = match self.config.unicycle {
            None => Dynamics::SingleIntegrator { max_speed: u_max },
            Some(_) => Dynamics::Unicycle(UnicycleLimits {
                max_linear: u_max,
                ..UnicycleLimits::robotarium()
            }),
        };
        let template = WorldConfig {
            robot_radius: barrier.safety_distance / 2.0 - RADIUS_MARGIN,
            dynamics,
            ..WorldConfig::single_integrator(self.arena, u_max)
                .with_radio_range(barrier.delta)
                .with_dt(dt)
                .with_occlusion(true)
        };
        match &self.map {
            Some((map, _)) => world::map_load::world_config(map, template),
            None => template,
        }
    }

    /// The world with the robots at the start and, with a map, the mission
    /// sensor of the seed's target (markers, entrance, subject).
    pub fn world(&self, dt: f64) -> Result<World, world::WorldError> {
        let config = self.world_config(dt);
        let sensor = (self.map.as_ref())
            .map(|(map, choice)| world::map_load::mission_sensor(map, choice, &config));
        let mut world = World::new(config, &self.start)?;
        if let Some(sensor) = sensor {
            world.add_sensor(sensor);
        }
        Ok(world)
    }
}

/// The swarm name a scenario's parts use unless told otherwise: the
/// scenario's name (`baton run` makes its own unique one).
pub fn default_swarm_name(scenario: &str) -> String {
    scenario.to_string()
}

/// A known scenario's name, one-line description and plan file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScenarioInfo {
    pub name: &'static str,
    pub summary: &'static str,
    /// Where the plan lives in the repository, and its text.
    pub file: &'static str,
    pub text: &'static str,
}

/// Every scenario shipped in the binary.
pub const SCENARIOS: &[ScenarioInfo] = &[
    ScenarioInfo {
        name: "robotarium-5",
        summary: "5 robots: the paper's cyclic pursuit (relative positions), then formation with leader 1 (assembles (2,5), (3,5))",
        file: "missions/robotarium-5.toml",
        text: include_str!("../../../missions/robotarium-5.toml"),
    },
    ScenarioInfo {
        name: "securing-a-building",
        summary: "8 robots, 6 buildings: find the target, isolate it, rescue the subject, leave two beacons (Pierpaoli et al.)",
        file: "missions/securing-a-building.toml",
        text: include_str!("../../../missions/securing-a-building.toml"),
    },
    ScenarioInfo {
        name: "glue-7",
        summary: "5 robots, 7 behaviors, every transition with new edges beyond Delta: the paper's comparison of transition glue (--set framework.transition=rendezvous-glue)",
        file: "missions/glue-7.toml",
        text: include_str!("../../../missions/glue-7.toml"),
    },
];

/// Maps the shipped plans name, compiled in beside them (path relative to
/// `missions/`, text).
pub const MAPS: &[(&str, &str)] = &[(
    "maps/securing-a-building.toml",
    include_str!("../../../missions/maps/securing-a-building.toml"),
)];

/// A shipped map's file and text by the name a shipped plan gives it.
fn shipped_map_text(name: &str) -> Result<(&'static str, &'static str), String> {
    match MAPS.iter().find(|(n, _)| *n == name) {
        Some(&(file, text)) => Ok((file, text)),
        None => {
            let known: Vec<&str> = MAPS.iter().map(|(n, _)| *n).collect();
            Err(format!(
                "no shipped map `{name}`; shipped: {}",
                known.join(", ")
            ))
        }
    }
}

/// The texts a scenario is compiled from: its plan file and every map the
/// plan loads. A part on another host compiles the same scenario from
/// them ([`from_source`]), so only the world's host needs the files.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PlanSource {
    /// The plan file's name (as given, or `missions/<name>.toml` for a
    /// shipped one).
    pub file: String,
    pub text: String,
    /// The maps the plan loads, in the order it loads them.
    pub maps: Vec<PlanMap>,
}

impl PlanSource {
    /// The content hash: SHA-256 (lower-case hex) of the plan's text,
    /// followed for each map by a 0 byte, the map's name, a 0 byte and its
    /// text. A plan that loads no map hashes to its text's SHA-256.
    pub fn hash(&self) -> String {
        let mut h = Sha256::new();
        h.update(self.text.as_bytes());
        for m in &self.maps {
            h.update([0]);
            h.update(m.name.as_bytes());
            h.update([0]);
            h.update(m.text.as_bytes());
        }
        hex(&h.finalize())
    }
}

/// Why a scenario could not be built. Unknown names list the known ones,
/// so the message alone tells the user what to type.
#[derive(Debug, Error, PartialEq)]
pub enum ScenarioError {
    #[error(
        "unknown scenario `{name}`; known scenarios: {known}, swarm-N (N robots, N ≥ 8; or give a plan file, e.g. missions/robotarium-5.toml)"
    )]
    Unknown { name: String, known: String },
    /// The plan file is wrong; the message is `file:line:column: …`.
    #[error("{0}")]
    Plan(String),
    #[error("scenario `{name}` is inconsistent: {reason}")]
    Invalid { name: String, reason: String },
}

/// Builds the scenario called `name` (a shipped scenario, or the path of a
/// plan file ending in `.toml`) with `seed`, with the shipped behaviors.
pub fn build(name: &str, seed: u64) -> Result<Scenario, ScenarioError> {
    build_with(name, seed, &Compiler::new())
}

/// [`build`] with `compiler`, which may know behaviors of the program's own.
pub fn build_with(name: &str, seed: u64, compiler: &Compiler) -> Result<Scenario, ScenarioError> {
    build_with_sets(name, seed, compiler, &[])
}

/// [`build`] with the plan's fields changed by `sets` first
/// (`--set`, [`crate::plan_set`]).
pub fn build_set(name: &str, seed: u64, sets: &[PlanSet]) -> Result<Scenario, ScenarioError> {
    build_with_sets(name, seed, &Compiler::new(), sets)
}

/// [`build_with`] with the plan's fields changed by `sets` first
/// (`--set`, [`crate::plan_set`]).
pub fn build_with_sets(
    name: &str,
    seed: u64,
    compiler: &Compiler,
    sets: &[PlanSet],
) -> Result<Scenario, ScenarioError> {
    let edit =
        |file: &str, text: &str| plan_set::apply(file, text, sets).map_err(ScenarioError::Plan);
    if let Some(info) = SCENARIOS.iter().find(|s| s.name == name) {
        let read = |map: &str| {
            let (file, text) = shipped_map_text(map)?;
            Ok((format!("missions/{file}"), text.to_string()))
        };
        let text = edit(info.file, info.text)?;
        return compile(compiler, info.file, text, seed, &read).map_err(|e| with_sets(e, sets));
    }
    if let Some(n) = crate::swarm::size_of(name) {
        let n = n.map_err(ScenarioError::Plan)?;
        let file = crate::swarm::file_of(n);
        let text = edit(&file, &crate::swarm::plan_text(n))?;
        let no_map = |map: &str| Err(format!("swarm-N names no map, got `{map}`"));
        return compile(compiler, &file, text, seed, &no_map).map_err(|e| with_sets(e, sets));
    }
    if name.ends_with(".toml") {
        let text = std::fs::read_to_string(name)
            .map_err(|e| ScenarioError::Plan(format!("{name}: cannot read the plan file: {e}")))?;
        let text = edit(name, &text)?;
        let folder = Path::new(name)
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let read = |map: &str| {
            let path = folder.join(map);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("{}: cannot read the map file: {e}", path.display()))?;
            Ok((path.display().to_string(), text))
        };
        return compile(compiler, name, text, seed, &read).map_err(|e| with_sets(e, sets));
    }
    Err(ScenarioError::Unknown {
        name: name.to_string(),
        known: SCENARIOS
            .iter()
            .map(|s| s.name)
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// The scenario another part serves (its plan's texts and seed), compiled
/// here with `compiler`; maps come from the source, never from disk.
pub fn from_source(
    source: PlanSource,
    seed: u64,
    compiler: &Compiler,
) -> Result<Scenario, ScenarioError> {
    let read = |map: &str| {
        let found = source.maps.iter().find(|m| m.name == map).ok_or_else(|| {
            format!("the served plan names map `{map}`, which was not served with it")
        })?;
        Ok((format!("{} (served)", found.name), found.text.clone()))
    };
    compile(compiler, &source.file, source.text.clone(), seed, &read)
}

/// Finds a map by the name a plan gives it: the name errors show and its
/// text.
type ReadMap<'a> = dyn Fn(&str) -> Result<(String, String), String> + 'a;

/// A plan error of a plan changed by `sets` says so: its line and column
/// are in the changed text (the same lines, `crate::plan_set`).
fn with_sets(e: ScenarioError, sets: &[PlanSet]) -> ScenarioError {
    match e {
        ScenarioError::Plan(msg) if !sets.is_empty() => {
            let sets: Vec<String> = sets.iter().map(|s| format!("--set {s}")).collect();
            ScenarioError::Plan(format!(
                "{msg}\n  (the plan as changed by {})",
                sets.join(", ")
            ))
        }
        other => other,
    }
}

/// Compiles the plan `text` (named `file`), loading its maps with `read`
/// and keeping every map's text in the scenario's [`PlanSource`].
fn compile(
    compiler: &Compiler,
    file: &str,
    text: String,
    seed: u64,
    read: &ReadMap<'_>,
) -> Result<Scenario, ScenarioError> {
    let loaded = RefCell::new(Vec::new());
    let plan = compiler
        .compile_with_maps(file, &text, &|map: &str| {
            let (shown, map_text) = read(map)?;
            let parsed = Map::from_toml_str(&shown, &map_text).map_err(|e| e.to_string())?;
            loaded.borrow_mut().push(PlanMap {
                name: map.to_string(),
                text: map_text,
            });
            Ok(parsed)
        })
        .map_err(plan_error)?;
    let source = PlanSource {
        file: file.to_string(),
        text,
        maps: loaded.into_inner(),
    };
    from_plan(plan, seed, source)
}

fn plan_error(e: mission_kit::SourceError) -> ScenarioError {
    ScenarioError::Plan(e.to_string())
}

/// The agent crate's settings for a plan's framework parameters. The
/// averaging rule's thresholds sit above the stuck-agent fixed point of
/// every graph consensus runs over in `plan` (each 𝒢ₖ and each 𝒢ₖ₋₁ ∪ 𝒢ₖ).
pub fn brain_config(f: &FrameworkSpec, plan: &Plan) -> Result<BrainConfig, String> {
    let barrier = BarrierParams {
        delta: f.delta,
        connectivity: FiniteTimeAlpha::new(f.gamma, f.rho)?,
        safety_distance: f.safety_distance,
        collision: ClassK::Linear {
            gamma: f.collision_gamma,
        },
        obstacle: ClassK::Linear {
            gamma: f.collision_gamma,
        },
        u_max: Some(f.u_max),
        // Wall clearance, obstacle horizon, input polygon: the agent's own.
        ..BarrierParams::default()
    };
    let consensus = match f.consensus {
        ConsensusSpec::MinPlus { n } => ConsensusRule::MinPlus { n },
        ConsensusSpec::Averaging => {
            let bar = (0..plan.len())
                .flat_map(|k| {
                    let g = plan.required_graph(k);
                    let both = if k == 0 {
                        g.clone()
                    } else {
                        g.union(plan.required_graph(k - 1))
                    };
                    [g.clone(), both]
                })
                .map(|g| agent::consensus::safe_averaging_threshold(&g))
                .fold(0.0, f64::max);
            ConsensusRule::Averaging {
                sigma_bar: bar,
                eta_bar: bar,
            }
        }
    };
    let mut config = BrainConfig::new(barrier, consensus);
    config.transition = match f.transition {
        TransitionSpec::Fcbf => Transition::Fcbf,
        TransitionSpec::RendezvousGlue => Transition::RendezvousGlue,
    };
    Ok(config)
}

/// A scenario from a checked plan and the texts it was compiled from
/// (hashed, [`PlanSource::hash`]).
pub fn from_plan(
    plan: MissionPlan,
    seed: u64,
    source: PlanSource,
) -> Result<Scenario, ScenarioError> {
    let invalid = |reason: String| ScenarioError::Invalid {
        name: plan.name.clone(),
        reason,
    };
    let mut config = brain_config(&plan.framework, &plan.plan).map_err(invalid)?;
    config.on_agent_lost = plan.on_agent_lost;
    if plan.robots == RobotsSpec::Unicycle {
        // The Robotarium's projection distance and turn-rate limit.
        config.unicycle = Some(agent::unicycle::NearIdentity::robotarium());
    }
    let (w, h) = plan.arena.unwrap_or((10.0, 10.0));
    let mut arena = Arena::centered(w, h);
    let map = plan.map.clone().map(|m| {
        let choice = m.choose_target_in(seed, plan.target);
        (m, choice)
    });
    if let Some((m, _)) = &map {
        // The robots' wall rows: every wall with the doors left open (the
        // world builds the same walls, see `world::map_load`).
        config
            .walls
            .extend(m.walls().into_iter().map(|(_, w): (usize, Segment)| w));
        arena = Arena::new(m.arena.min, m.arena.max);
        // And the arena's sides: the world has them as colliders too.
        // Measured: without them the last robot of a chain backing off to
        // its spacing at the start drove into the base's west side.
        config.walls.extend(arena.polygon().edges());
    }
    Ok(Scenario {
        map,
        phases: plan.phases.clone(),
        stage_teams: plan.stage_teams.clone(),
        start: plan.start.poses(&plan.agents, seed),
        name: plan.name,
        seed,
        plan: Arc::new(plan.plan),
        teams: plan.teams,
        config,
        arena,
        dt: plan.dt,
        max_time: plan.max_time,
        plan_hash: source.hash(),
        source,
    })
}

/// SHA-256 of a plan file's text, as lower-case hex (the hash of a plan
/// that loads no map).
pub fn plan_hash(text: &str) -> String {
    hex(&Sha256::digest(text.as_bytes()))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::Vec2;

    #[test]
    fn unknown_names_list_the_known_scenarios() {
        let err = build("securing-a-city", 0).unwrap_err();
        assert!(
            err.to_string().starts_with(
                "unknown scenario `securing-a-city`; known scenarios: robotarium-5, securing-a-building"
            ),
            "{err}"
        );
    }

    #[test]
    fn robotarium_5_world_holds_the_start_and_touches_at_the_safety_distance() {
        let s = build("robotarium-5", 0).unwrap();
        let config = s.world_config(0.02);
        let b = &s.config.barrier;
        assert!(2.0 * config.robot_radius < b.safety_distance);
        assert!(2.0 * config.robot_radius > b.safety_distance - 0.02);
        assert_eq!((config.radio_range, config.dt), (b.delta, 0.02));
        assert!(config.occlusion);
        assert_eq!(config.max_speed(), b.u_max.unwrap());
        // The world accepts the start: every robot inside, none overlapping.
        World::new(config, &s.start).unwrap();
    }

    #[test]
    fn the_plan_hash_is_the_texts_sha256() {
        let s = build("robotarium-5", 0).unwrap();
        assert_eq!(s.plan_hash, plan_hash(SCENARIOS[0].text));
        assert_eq!(s.plan_hash.len(), 64);
        // Another seed, same plan; another plan, another hash.
        assert_eq!(build("robotarium-5", 3).unwrap().plan_hash, s.plan_hash);
        let b = build("securing-a-building", 0).unwrap();
        assert_ne!(b.plan_hash, s.plan_hash);
        // A plan with a map hashes the map too.
        assert_eq!(b.source.maps.len(), 1);
        assert_ne!(b.plan_hash, plan_hash(SCENARIOS[1].text));
    }

    #[test]
    fn a_scenario_compiled_from_its_served_source_is_the_same() {
        for name in ["robotarium-5", "securing-a-building"] {
            let here = build(name, 4).unwrap();
            let there = from_source(here.source.clone(), 4, &Compiler::new()).unwrap();
            assert_eq!(there.plan_hash, here.plan_hash);
            assert_eq!(there.start, here.start);
            assert_eq!(there.ids(), here.ids());
            assert_eq!(there.phases, here.phases);
        }
        let mut missing = build("securing-a-building", 0).unwrap().source;
        missing.maps.clear();
        let err = from_source(missing, 0, &Compiler::new()).unwrap_err();
        assert!(err.to_string().contains("not served with it"), "{err}");
    }

    #[test]
    fn robotarium_5_geometry_fits_its_range() {
        let radius: f64 = 0.4; // the pursuit circle, in the plan file
        let s = build("robotarium-5", 7).unwrap();
        let (delta, safety_distance) = (s.config.barrier.delta, s.config.barrier.safety_distance);
        let side = 2.0 * radius * (std::f64::consts::PI / 5.0).sin();
        let diagonal = 2.0 * radius * (2.0 * std::f64::consts::PI / 5.0).sin();
        assert!(side < delta && diagonal > delta);
        let g1 = s.plan.required_graph(1);
        let new = g1.edges_missing_from(s.plan.required_graph(0));
        let pairs: Vec<(u32, u32)> = new.iter().map(|e| (e.ends().0.0, e.ends().1.0)).collect();
        assert_eq!(pairs, vec![(2, 5), (3, 5)]);
        // The start is connected in range but (1,5) is beyond Δ.
        let x: Vec<Vec2> = s.start.iter().map(|(_, p)| p.position).collect();
        assert!((x[0] - x[4]).norm() > delta);
        for w in x.windows(2) {
            let d = (w[0] - w[1]).norm();
            assert!(d < delta && d > safety_distance, "{d}");
        }
    }
}
