//! The scenarios `baton run` knows: a team, its start, its plan and the
//! framework's parameters, each built from a seed (which moves the start).
//!
//! # `robotarium-5` (DESIGN §6)
//! Five robots, ids 1..5, in a Robotarium-sized arena (3.2 m × 2 m).
//! 1. Cyclic pursuit around the origin at R = 0.4 m on the cycle
//!    1-2-3-4-5-1. On that circle a cycle edge is 2R·sin(π/5) = 0.470 m
//!    and a diagonal 2R·sin(2π/5) = 0.761 m, so with Δ = 0.6 m the cycle
//!    is in range and (2,5), (3,5) are not.
//! 2. Formation with leader 1, goal (0.9, 0): a fan around robot 5, graph
//!    1-2, 2-3, 3-4, 4-5, 5-1, 2-5, 3-5 (triangles (1,2,5), (2,3,5),
//!    (3,4,5): minimally rigid), robots 1..4 at 60° steps 0.35 m from 5.
//!    Its only edges outside the cycle are (2,5) and (3,5), which the
//!    transition must assemble before the formation may start.
//!
//! The robots start on an open arc west of the circle, ids counter-
//! clockwise, with (1,5) beyond Δ: the first assembly has work to do too.
//! Barrier: u_max = 0.2 m/s (octagon), Dₐ = 0.17 m, ᾱ(h) = 0.5·sign(h)|h|^0.5
//! (ρ = 0.5, within the DESIGN's "on time" range), linear α = 10h for
//! collisions; consensus: min-plus with n = 5 (exact, ≥ any diameter here).

use agent::consensus::ConsensusRule;
use agent::{BarrierParams, BrainConfig, ClassK, FiniteTimeAlpha};
use mission_kit::behaviors::{CyclicPursuit, FormationWithLeader};
use mission_kit::{AgentId, Behavior, Graph, Plan, Pose, Vec2};
use std::collections::BTreeMap;
use std::sync::Arc;
use thiserror::Error;
use world::Arena;

/// A runnable scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: &'static str,
    pub seed: u64,
    pub plan: Arc<Plan>,
    pub config: BrainConfig,
    /// Every robot and its starting pose, in id order.
    pub start: Vec<(AgentId, Pose)>,
    /// The arena the Zenoh run's world builds (walls at its edges).
    pub arena: Arena,
    /// Default tick (s) and time limit (s) of `baton run`.
    pub dt: f64,
    pub max_time: f64,
}

/// A known scenario's name and one-line description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScenarioInfo {
    pub name: &'static str,
    pub summary: &'static str,
}

/// Every scenario `build` knows.
pub const SCENARIOS: &[ScenarioInfo] = &[ScenarioInfo {
    name: "robotarium-5",
    summary: "5 robots: cyclic pursuit (cycle graph), then formation with leader 1 (assembles (2,5), (3,5))",
}];

/// Why a scenario could not be built. Unknown names list the known ones,
/// so the message alone tells the user what to type.
#[derive(Debug, Error, PartialEq)]
pub enum ScenarioError {
    #[error("unknown scenario `{name}`; known scenarios: {known}")]
    Unknown { name: String, known: String },
    #[error("scenario `{name}` is inconsistent: {reason}")]
    Invalid { name: &'static str, reason: String },
}

/// Builds the scenario called `name` with `seed`.
pub fn build(name: &str, seed: u64) -> Result<Scenario, ScenarioError> {
    match name {
        "robotarium-5" => robotarium_5(seed),
        _ => Err(ScenarioError::Unknown {
            name: name.to_string(),
            known: SCENARIOS
                .iter()
                .map(|s| s.name)
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

/// The constants of `robotarium-5`, public for tests and reports.
pub mod robotarium5 {
    use mission_kit::Vec2;

    /// Δ, the range every required edge must keep (m).
    pub const DELTA: f64 = 0.6;
    /// Dₐ, the minimum centre distance between robots (m).
    pub const SAFETY_DISTANCE: f64 = 0.17;
    /// u_max (m/s).
    pub const U_MAX: f64 = 0.2;
    /// γ and ρ of the connectivity barrier's ᾱ.
    pub const GAMMA: f64 = 0.5;
    pub const RHO: f64 = 0.5;
    /// Cyclic pursuit: centre, radius (m), angular speed (rad/s).
    pub const CENTER: Vec2 = Vec2::new(0.0, 0.0);
    pub const RADIUS: f64 = 0.4;
    pub const ANGULAR_SPEED: f64 = 0.2;
    /// Seconds each robot circles before it may call the pursuit done.
    pub const PURSUIT_MIN_TIME: f64 = 15.0;
    /// Formation: edge length of the fan (m), the leader's goal.
    pub const FORMATION_SIDE: f64 = 0.35;
    pub const GOAL: Vec2 = Vec2::new(0.9, 0.0);
    /// Where the open start arc is centred, its radius and angular step.
    pub const START_CENTER: Vec2 = Vec2::new(-0.95, 0.1);
    pub const START_RADIUS: f64 = 0.4;
    pub const START_STEP_DEG: f64 = 55.0;
    /// Largest seed-driven displacement of a start position (m).
    pub const START_JITTER: f64 = 0.04;
}

/// SplitMix64, enough to move a start by a seed.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The `robotarium-5` scenario (see the module docs).
pub fn robotarium_5(seed: u64) -> Result<Scenario, ScenarioError> {
    use robotarium5::*;
    let invalid = |reason: String| ScenarioError::Invalid {
        name: "robotarium-5",
        reason,
    };
    let ids: Vec<AgentId> = (1..=5).map(AgentId).collect();

    let mut pursuit =
        CyclicPursuit::new(&ids, CENTER, RADIUS).map_err(|e| invalid(e.to_string()))?;
    pursuit.angular_speed = ANGULAR_SPEED;
    pursuit.min_time = PURSUIT_MIN_TIME;

    let fan = Graph::from_pairs([(1, 2), (2, 3), (3, 4), (4, 5), (5, 1), (2, 5), (3, 5)]);
    let mut shape: BTreeMap<AgentId, Vec2> = (0..4u32)
        .map(|k| {
            let t = std::f64::consts::FRAC_PI_3 * k as f64;
            (AgentId(k + 1), FORMATION_SIDE * Vec2::new(t.cos(), t.sin()))
        })
        .collect();
    shape.insert(AgentId(5), Vec2::zeros());
    let formation = FormationWithLeader::from_shape(fan, &shape, AgentId(1), GOAL)
        .map_err(|e| invalid(e.to_string()))?;

    let behaviors: Vec<Arc<dyn Behavior>> = vec![Arc::new(pursuit), Arc::new(formation)];
    let plan = Plan::new(ids.iter().copied(), behaviors).map_err(|e| invalid(e.to_string()))?;

    let barrier = BarrierParams {
        delta: DELTA,
        connectivity: FiniteTimeAlpha::new(GAMMA, RHO).map_err(invalid)?,
        safety_distance: SAFETY_DISTANCE,
        collision: ClassK::Linear { gamma: 10.0 },
        obstacle: ClassK::Linear { gamma: 10.0 },
        wall_clearance: 0.1,
        obstacle_horizon: 1.0,
        u_max: Some(U_MAX),
        input_polygon_sides: 8,
    };
    let config = BrainConfig::new(
        barrier,
        ConsensusRule::MinPlus {
            n: ids.len() as u32,
        },
    );

    let mut state = seed ^ 0x5EED_0FBA_7000;
    let start = ids
        .iter()
        .enumerate()
        .map(|(k, &id)| {
            let t = (k as f64 * START_STEP_DEG).to_radians();
            let jitter_r = START_JITTER * splitmix(&mut state);
            let jitter_t = std::f64::consts::TAU * splitmix(&mut state);
            let p = START_CENTER
                + START_RADIUS * Vec2::new(t.cos(), t.sin())
                + jitter_r * Vec2::new(jitter_t.cos(), jitter_t.sin());
            let heading = std::f64::consts::TAU * splitmix(&mut state);
            (id, Pose::new(p.x, p.y, heading))
        })
        .collect();

    Ok(Scenario {
        name: "robotarium-5",
        seed,
        plan: Arc::new(plan),
        config,
        start,
        arena: Arena::centered(3.2, 2.0),
        dt: 0.01,
        max_time: 300.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_names_list_the_known_scenarios() {
        let err = build("securing-a-building", 0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown scenario `securing-a-building`; known scenarios: robotarium-5"
        );
    }

    #[test]
    fn robotarium_5_geometry_fits_its_range() {
        use robotarium5::*;
        let s = build("robotarium-5", 7).unwrap();
        let side = 2.0 * RADIUS * (std::f64::consts::PI / 5.0).sin();
        let diagonal = 2.0 * RADIUS * (2.0 * std::f64::consts::PI / 5.0).sin();
        assert!(side < DELTA && diagonal > DELTA);
        let g1 = s.plan.required_graph(1);
        let new = g1.edges_missing_from(&s.plan.required_graph(0));
        let pairs: Vec<(u32, u32)> = new.iter().map(|e| (e.ends().0.0, e.ends().1.0)).collect();
        assert_eq!(pairs, vec![(2, 5), (3, 5)]);
        // The start is connected in range but (1,5) is beyond Δ.
        let x: Vec<Vec2> = s.start.iter().map(|(_, p)| p.position).collect();
        assert!((x[0] - x[4]).norm() > DELTA);
        for w in x.windows(2) {
            let d = (w[0] - w[1]).norm();
            assert!(d < DELTA && d > SAFETY_DISTANCE, "{d}");
        }
    }
}
