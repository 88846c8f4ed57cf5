//! The scenarios `baton run` knows: a team, its start, its plan and the
//! framework's parameters, each built from a plan file and a seed (which
//! moves the start).
//!
//! Shipped scenarios are plan files under `missions/` compiled into the
//! binary (so `baton run robotarium-5` works from anywhere); `baton run
//! path/to/plan.toml` runs any plan file (see `mission_kit::plan_file` for
//! the format).
//!
//! # `robotarium-5` (DESIGN §6, `missions/robotarium-5.toml`)
//! Five robots, ids 1..5, in a Robotarium-sized arena (3.2 m × 2 m):
//! cyclic pursuit on the cycle 1-2-3-4-5-1 at R = 0.4 m, then formation
//! with leader 1 on a minimally rigid fan around robot 5, whose only new
//! edges are (2,5) and (3,5). Barrier: u_max = 0.2 m/s (octagon),
//! Dₐ = 0.17 m, ᾱ(h) = 0.5·sign(h)|h|^0.5 (ρ = 0.5), α = 10h for
//! collisions; consensus: min-plus with n = 5. The file's comments give
//! the geometry.

use agent::consensus::ConsensusRule;
use agent::{BarrierParams, BrainConfig, ClassK, FiniteTimeAlpha};
use mission_kit::plan_file::{ConsensusSpec, FrameworkSpec};
use mission_kit::{AgentId, Map, MissionPlan, Plan, Pose, Segment, TargetChoice};
use std::path::Path;
use std::sync::Arc;
use thiserror::Error;
use world::Arena;

/// A runnable scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub seed: u64,
    pub plan: Arc<Plan>,
    /// The teams of the plan file, by name.
    pub teams: std::collections::BTreeMap<String, Vec<AgentId>>,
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
        summary: "5 robots: cyclic pursuit (cycle graph), then formation with leader 1 (assembles (2,5), (3,5))",
        file: "missions/robotarium-5.toml",
        text: include_str!("../../missions/robotarium-5.toml"),
    },
    ScenarioInfo {
        name: "securing-a-building",
        summary: "8 robots, 6 buildings: find the target, isolate it, rescue the subject, leave two beacons (Pierpaoli et al.)",
        file: "missions/securing-a-building.toml",
        text: include_str!("../../missions/securing-a-building.toml"),
    },
];

/// Maps the shipped plans name, compiled in beside them (path relative to
/// `missions/`, text).
pub const MAPS: &[(&str, &str)] = &[(
    "maps/securing-a-building.toml",
    include_str!("../../missions/maps/securing-a-building.toml"),
)];

/// A shipped map by the name a shipped plan gives it.
fn shipped_map(name: &str) -> Result<Map, String> {
    let Some((file, text)) = MAPS.iter().find(|(n, _)| *n == name) else {
        let known: Vec<&str> = MAPS.iter().map(|(n, _)| *n).collect();
        return Err(format!(
            "no shipped map `{name}`; shipped: {}",
            known.join(", ")
        ));
    };
    Map::from_toml_str(&format!("missions/{file}"), text).map_err(|e| e.to_string())
}

/// Why a scenario could not be built. Unknown names list the known ones,
/// so the message alone tells the user what to type.
#[derive(Debug, Error, PartialEq)]
pub enum ScenarioError {
    #[error(
        "unknown scenario `{name}`; known scenarios: {known} (or give a plan file, e.g. missions/robotarium-5.toml)"
    )]
    Unknown { name: String, known: String },
    /// The plan file is wrong; the message is `file:line:column: …`.
    #[error("{0}")]
    Plan(String),
    #[error("scenario `{name}` is inconsistent: {reason}")]
    Invalid { name: String, reason: String },
}

/// Builds the scenario called `name` (a shipped scenario, or the path of a
/// plan file ending in `.toml`) with `seed`.
pub fn build(name: &str, seed: u64) -> Result<Scenario, ScenarioError> {
    if let Some(info) = SCENARIOS.iter().find(|s| s.name == name) {
        let plan = MissionPlan::from_toml_str_with_maps(info.file, info.text, &shipped_map)
            .map_err(|e| ScenarioError::Plan(e.to_string()))?;
        return from_plan(plan, seed);
    }
    if name.ends_with(".toml") {
        let plan =
            MissionPlan::load(Path::new(name)).map_err(|e| ScenarioError::Plan(e.to_string()))?;
        return from_plan(plan, seed);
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
        wall_clearance: 0.1,
        obstacle_horizon: 1.0,
        u_max: Some(f.u_max),
        input_polygon_sides: 8,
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
                        g.union(&plan.required_graph(k - 1))
                    };
                    [g, both]
                })
                .map(|g| agent::consensus::safe_averaging_threshold(&g))
                .fold(0.0, f64::max);
            ConsensusRule::Averaging {
                sigma_bar: bar,
                eta_bar: bar,
            }
        }
    };
    Ok(BrainConfig::new(barrier, consensus))
}

/// A scenario from a checked plan file.
pub fn from_plan(plan: MissionPlan, seed: u64) -> Result<Scenario, ScenarioError> {
    let invalid = |reason: String| ScenarioError::Invalid {
        name: plan.name.clone(),
        reason,
    };
    let mut config = brain_config(&plan.framework, &plan.plan).map_err(invalid)?;
    let (w, h) = plan.arena.unwrap_or((10.0, 10.0));
    let mut arena = Arena::centered(w, h);
    let map = plan.map.clone().map(|m| {
        let choice = m.choose_target(seed);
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
        start: plan.start.poses(&plan.agents, seed),
        name: plan.name,
        seed,
        plan: Arc::new(plan.plan),
        teams: plan.teams,
        config,
        arena,
        dt: plan.dt,
        max_time: plan.max_time,
    })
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
    fn robotarium_5_geometry_fits_its_range() {
        let radius: f64 = 0.4; // the pursuit circle, in the plan file
        let s = build("robotarium-5", 7).unwrap();
        let (delta, safety_distance) = (s.config.barrier.delta, s.config.barrier.safety_distance);
        let side = 2.0 * radius * (std::f64::consts::PI / 5.0).sin();
        let diagonal = 2.0 * radius * (2.0 * std::f64::consts::PI / 5.0).sin();
        assert!(side < delta && diagonal > delta);
        let g1 = s.plan.required_graph(1);
        let new = g1.edges_missing_from(&s.plan.required_graph(0));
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
