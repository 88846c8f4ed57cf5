//! Mission plan files (TOML): the mission's robots, its teams, the
//! framework's parameters, where the robots start, and the stages.
//!
//! ```toml
//! [mission]
//! name = "two-teams"
//! agents = [1, 2, 3, 4]
//! arena = [4.0, 3.0]          # width, height (m), centred on the origin
//! on_agent_lost = "continue"  # or "drop": go on without it; "abort": stop every robot
//! robots = "single-integrator" # or "unicycle": GRITSbot-like differential drive
//!
//! [framework]                 # docs/design.md §3; every field optional
//! delta = 0.6                 # Δ (m)
//! safety_distance = 0.17      # Dₐ (m)
//! u_max = 0.2                 # m/s
//! gamma = 0.5                 # ᾱ(h) = γ·sign(h)|h|^ρ
//! rho = 0.5
//! consensus = "min-plus"      # or "averaging"
//! transition = "fcbf"         # or "rendezvous-glue" (the paper's baseline)
//!
//! [teams]                     # optional: without it, team `all`
//! red = [1, 2]
//! blue = [3, 4]
//!
//! [start]
//! positions = { 1 = [0.0, 0.0], 2 = [0.3, 0.0], 3 = [0.0, 0.3], 4 = [0.3, 0.3] }
//! jitter = 0.02               # seed-driven displacement (m)
//!
//! [[stage]]
//! name = "meet"
//! teams.red = { behavior = "rendezvous", graph = "complete" }
//! teams.blue = { behavior = "hold", dwell = 2.0 }
//! ```
//!
//! A stage gives each named team a behavior; its required graph is the
//! union of the teams' (see [`behaviors::Stage`]). `until = "fact"`
//! ends a stage early once an agent knows the fact; `phase = "FIND"` names
//! the mission phase it belongs to (reports time each phase).
//!
//! With `mission.map = "maps/x.toml"` (relative to the plan file) stages
//! may name the map's places instead of coordinates ([`doc::PointDoc`]):
//! `"base"`, `"safe-zone"`, `"north"` (a building's centroid),
//! `"north.entrance"`, `{ at = "north.entrance", offset = [x, y] }` (in the
//! door's frame), `building = "north"` for outlines, and `$target` for the
//! building found at run time (one variant per candidate, chosen by the
//! gossiped `target` fact), or a point per candidate `{ north = […], … }`.
//! `[start] base_spacing = 0.2` starts the robots in the map's base.
//!
//! Extra constraints (the paper's Section IV-B) hold while a stage runs:
//!
//! ```toml
//! [[stage.keep]]          # robot 8 stays within 0.5 m of the base
//! agent = 8
//! within = 0.5
//! of = "base"
//! [[stage.keep]]          # the stage's robots keep 0.3 m off a building
//! away = 0.3
//! from = "north"          # or a polygon [[x, y], …]; `agents = […]` to choose
//! ```
//!
//! Every error is `file:line:column: message` ([`SourceError`]): TOML
//! syntax, unknown fields, a missing field, an unknown behavior (the
//! message lists the known ones), an unknown team, an edge or a shape
//! entry naming an agent outside the team, an empty team, a bad number.
//! Nothing is built unless the whole file is right.
//!
//! # Layout
//! - [`doc`]: the serde types, as written.
//! - [`registry`]: [`Compiler`], the shipped behaviors plus those a
//!   program registers (a behavior of your own, without forking).
//! - `entry`: a team's entry once its behavior is looked up, and what a
//!   registered builder is given ([`BehaviorArgs`]).
//! - `build`: the checks, and the [`MissionPlan`] they produce.
//! - `decisions`: what a plan decides at run time (`[roles]` and its
//!   groups, `task-allocation` rounds) and the variants a `$<fact>` makes.
//! - `places`: places on the map, and `$<fact>` buildings.

pub mod doc;
pub mod registry;

mod behavior;
mod build;
#[cfg(test)]
mod decision_tests;
mod decisions;
mod entry;
mod places;
#[cfg(test)]
mod tests;

use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::map::Map;
use mission_kit::plan::Plan;
use mission_kit::pose::Pose;
use mission_kit::rng::SplitMix64;
use mission_kit::source::SourceError;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// The consensus rule a plan asks for (the agent crate implements both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConsensusSpec {
    /// Exact min-plus consensus with horizon `n` (the team size).
    MinPlus { n: u32 },
    /// The paper's averaging rule.
    Averaging,
}

/// How the robots get from one behavior's graph to the next (the paper's
/// comparison of transition "glue").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TransitionSpec {
    /// The paper's minimally invasive transition: bₖ₋₁ keeps running,
    /// bent only as far as FCBF rows on 𝒢ₖ's new edges require.
    #[default]
    Fcbf,
    /// The baseline: rendezvous over 𝒢ₖ₋₁ (the graph still held) until
    /// 𝒢ₖ is assembled, without rows for the new edges.
    RendezvousGlue,
}

/// What kind of robot the mission runs on (`mission.robots`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RobotsSpec {
    /// ẋ = u: the robot goes where the barrier filter says.
    #[default]
    SingleIntegrator,
    /// Differential drive (v, ω) within GRITSbot-like limits; the agents
    /// control a point ahead of the axle through the near-identity map.
    Unicycle,
}

/// The framework's parameters as numbers; the agent crate turns them into
/// its barrier and sequencer settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameworkSpec {
    pub delta: f64,
    pub safety_distance: f64,
    pub u_max: f64,
    pub gamma: f64,
    pub rho: f64,
    pub collision_gamma: f64,
    pub consensus: ConsensusSpec,
    pub transition: TransitionSpec,
}

/// Where the robots start, before the seed's jitter.
#[derive(Clone, Debug, PartialEq)]
pub enum StartSpec {
    Positions {
        at: BTreeMap<AgentId, Vec2>,
        jitter: f64,
    },
    /// Agents in id order at angles 0, step, 2·step, … on a circle.
    Arc {
        center: Vec2,
        radius: f64,
        step_deg: f64,
        jitter: f64,
    },
}

impl StartSpec {
    /// Every agent's start pose for `seed`: the written position moved by
    /// at most `jitter` in a seed-driven direction, and a seed-driven
    /// heading. The same seed gives the same start.
    pub fn poses(&self, agents: &[AgentId], seed: u64) -> Vec<(AgentId, Pose)> {
        let mut rng = SplitMix64::new(seed ^ 0x5EED_0FBA_7000);
        let jitter = match self {
            StartSpec::Positions { jitter, .. } | StartSpec::Arc { jitter, .. } => *jitter,
        };
        let base = self.written(agents);
        agents
            .iter()
            .zip(base)
            .map(|(&id, p)| {
                let r = jitter * rng.next_f64();
                let t = std::f64::consts::TAU * rng.next_f64();
                let p = p + r * Vec2::new(t.cos(), t.sin());
                let heading = std::f64::consts::TAU * rng.next_f64();
                (id, Pose::new(p.x, p.y, heading))
            })
            .collect()
    }
}

impl StartSpec {
    /// Every agent's start position as written (no jitter), in the order
    /// of `agents` (the mission's, for an arc).
    pub fn written(&self, agents: &[AgentId]) -> Vec<Vec2> {
        match self {
            StartSpec::Positions { at, .. } => agents.iter().map(|a| at[a]).collect(),
            StartSpec::Arc {
                center,
                radius,
                step_deg,
                ..
            } => (0..agents.len())
                .map(|k| {
                    let t = (k as f64 * step_deg).to_radians();
                    center + *radius * Vec2::new(t.cos(), t.sin())
                })
                .collect(),
        }
    }
}

/// One team of one stage: the team's name (`teams.NAME` of the
/// `[[stage]]`) and its members, in id order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StageTeam {
    pub name: String,
    pub members: Vec<AgentId>,
}

/// A checked plan file.
#[derive(Clone, Debug)]
pub struct MissionPlan {
    pub name: String,
    pub description: String,
    pub agents: Vec<AgentId>,
    pub teams: BTreeMap<String, Vec<AgentId>>,
    /// One behavior per stage ([`behaviors::Stage`]).
    pub plan: Plan,
    pub framework: FrameworkSpec,
    pub start: StartSpec,
    /// (width, height) in m, centred on the origin, if given.
    pub arena: Option<(f64, f64)>,
    pub dt: f64,
    pub max_time: f64,
    /// What the world does when an agent is lost (`mission.on_agent_lost`).
    pub on_agent_lost: mission_kit::OnAgentLost,
    /// Single integrators or unicycles (`mission.robots`).
    pub robots: RobotsSpec,
    /// The map the plan names (`mission.map`), if any.
    pub map: Option<Arc<Map>>,
    /// The target building's index in the map (`mission.target`); `None`:
    /// the seed chooses.
    pub target: Option<usize>,
    /// Each stage's mission phase (`phase = "FIND"`), in stage order.
    pub phases: Vec<Option<String>>,
    /// Each stage's teams, in stage order (within a stage, by team name):
    /// who runs which part of it. Agents in none of a stage's teams hold
    /// still through it.
    pub stage_teams: Vec<Vec<StageTeam>>,
}

/// Loads the map a plan names (`mission.map`, as written).
pub type MapLoader<'a> = dyn Fn(&str) -> Result<Map, String> + 'a;

pub use entry::{BehaviorArgs, BehaviorBuilder};
pub use registry::Compiler;

impl MissionPlan {
    /// Parses and checks a plan with the shipped behaviors; `file` names it
    /// in errors, and a map it names is read from disk relative to `file`'s
    /// folder ([`Compiler::compile`]).
    pub fn from_toml_str(file: &str, text: &str) -> Result<MissionPlan, SourceError> {
        Compiler::new().compile(file, text)
    }

    /// As [`MissionPlan::from_toml_str`], with `load_map` finding the map
    /// a plan names (e.g. among maps compiled into a binary).
    pub fn from_toml_str_with_maps(
        file: &str,
        text: &str,
        load_map: &MapLoader<'_>,
    ) -> Result<MissionPlan, SourceError> {
        Compiler::new().compile_with_maps(file, text, load_map)
    }

    /// Reads, parses and checks the plan file at `path`.
    pub fn load(path: &Path) -> Result<MissionPlan, SourceError> {
        Compiler::new().load(path)
    }

    /// The phase stage `k` belongs to, if the plan names one.
    pub fn phase_of(&self, k: usize) -> Option<&str> {
        self.phases.get(k).and_then(|p| p.as_deref())
    }
}
