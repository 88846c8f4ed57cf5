//! World configuration: what exists and how robots may move.
//!
//! A [`WorldConfig`] is plain data (serde), so a scenario file can carry it.
//! [`WorldConfig::validate`] checks it before any body is built, and
//! [`WorldConfig::robotarium`] gives the Robotarium testbed's numbers as a
//! starting point.
//!
//! Dynamics (docs/design.md §3): a single integrator ẋ = u with ‖u‖ ≤ u_max, or a
//! unicycle (ẋ = v cosθ, ẏ = v sinθ, θ̇ = ω) with |v| ≤ v_max, |ω| ≤ ω_max
//! and, optionally, differential-drive wheel limits. For the wheel limit
//! Baton scales (v, ω) down together until the faster wheel is at its limit,
//! which keeps the turning radius the controller asked for; the Robotarium
//! clips each wheel on its own, which bends the path. This is a deliberate
//! difference (the agent's QP assumed the curvature it sent).

use crate::error::WorldError;
use crate::obstacle::Opening;
use mission_kit::map::HandOver;
use mission_kit::{AgentId, Polygon, Segment, Vec2};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The axis-aligned rectangle robots live in; its edges are walls.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Arena {
    pub min: Vec2,
    pub max: Vec2,
}

impl Arena {
    pub fn new(min: Vec2, max: Vec2) -> Self {
        Arena { min, max }
    }

    /// A `width` × `height` arena centred on the origin.
    pub fn centered(width: f64, height: f64) -> Self {
        Arena::new(
            Vec2::new(-width / 2.0, -height / 2.0),
            Vec2::new(width / 2.0, height / 2.0),
        )
    }

    /// The boundary as a counter-clockwise rectangle.
    pub fn polygon(&self) -> Polygon {
        Polygon::rectangle(self.min, self.max)
    }

    /// Signed distance from `p` to the boundary: positive inside, negative
    /// outside (the distance to the nearest side, not to a corner).
    pub fn clearance(&self, p: Vec2) -> f64 {
        (p.x - self.min.x)
            .min(self.max.x - p.x)
            .min(p.y - self.min.y)
            .min(self.max.y - p.y)
    }
}

/// Differential-drive wheel limits (Robotarium GRITSbot numbers in
/// [`UnicycleLimits::robotarium`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WheelLimits {
    /// Wheel radius r (m).
    pub wheel_radius: f64,
    /// Distance L between the wheels (m).
    pub axle_length: f64,
    /// Largest wheel speed (rad/s); wheel speeds are (v ± ωL/2)/r.
    pub max_wheel_speed: f64,
}

/// Limits of a unicycle robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnicycleLimits {
    /// |v| ≤ this (m/s).
    pub max_linear: f64,
    /// |ω| ≤ this (rad/s).
    pub max_angular: f64,
    /// Optional wheel-speed limit, applied after the two above.
    pub wheels: Option<WheelLimits>,
}

impl UnicycleLimits {
    /// The Robotarium's GRITSbot: v ≤ 0.2 m/s, wheel radius 0.016 m, axle
    /// 0.105 m, wheel speed ≤ 0.2/0.016 = 12.5 rad/s, and the simulator's
    /// ω ≤ 2·(r/diameter)·(v_max/r) = 0.4/0.11 ≈ 3.64 rad/s.
    pub fn robotarium() -> Self {
        let wheel_radius = 0.016;
        let max_linear = 0.2;
        UnicycleLimits {
            max_linear,
            max_angular: 2.0 * max_linear / 0.11,
            wheels: Some(WheelLimits {
                wheel_radius,
                axle_length: 0.105,
                max_wheel_speed: max_linear / wheel_radius,
            }),
        }
    }
}

/// How one robot moves under its commands.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Dynamics {
    /// ẋ = u, ‖u‖ ≤ `max_speed` (m/s). The heading stays as given.
    SingleIntegrator { max_speed: f64 },
    /// ẋ = v cosθ, ẏ = v sinθ, θ̇ = ω within the limits.
    Unicycle(UnicycleLimits),
}

impl Dynamics {
    /// The fastest the robot's centre can move (m/s).
    pub fn max_speed(&self) -> f64 {
        match self {
            Dynamics::SingleIntegrator { max_speed } => *max_speed,
            Dynamics::Unicycle(l) => match l.wheels {
                Some(w) => l.max_linear.min(w.max_wheel_speed * w.wheel_radius),
                None => l.max_linear,
            },
        }
    }

    fn validate(&self, what: &str) -> Result<(), WorldError> {
        let positive = |name: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(WorldError::config(
                    format!("{what}.{name}"),
                    format!("must be finite and > 0, got {x}"),
                ))
            }
        };
        match self {
            Dynamics::SingleIntegrator { max_speed } => positive("max_speed", *max_speed),
            Dynamics::Unicycle(l) => {
                positive("max_linear", l.max_linear)?;
                positive("max_angular", l.max_angular)?;
                if let Some(w) = l.wheels {
                    positive("wheels.wheel_radius", w.wheel_radius)?;
                    positive("wheels.axle_length", w.axle_length)?;
                    positive("wheels.max_wheel_speed", w.max_wheel_speed)?;
                }
                Ok(())
            }
        }
    }
}

/// Everything the world is made of, except the robots' starting poses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldConfig {
    pub arena: Arena,
    /// Free-standing wall pieces.
    pub walls: Vec<Segment>,
    /// Solid buildings (simple polygons); their edges are walls and no
    /// robot may start inside one.
    pub buildings: Vec<Polygon>,
    /// Entrances: gaps in building edges (no wall there). A building with
    /// an entrance is hollow in effect: robots may drive in.
    #[serde(default)]
    pub openings: Vec<Opening>,
    /// Radius of every robot's disc (m).
    pub robot_radius: f64,
    /// Dynamics of every robot not listed in `dynamics_overrides`.
    pub dynamics: Dynamics,
    /// Per-robot dynamics, for mixed teams.
    #[serde(default)]
    pub dynamics_overrides: BTreeMap<AgentId, Dynamics>,
    /// Δ: robots at most this far apart (centre to centre, m) can talk.
    pub radio_range: f64,
    /// Whether walls and building edges block the radio.
    pub occlusion: bool,
    /// Simulation step (s).
    pub dt: f64,
    /// Two bodies closer than this (gap, m) are reported as in contact.
    /// The solver stops bodies at a gap of about zero, so this only absorbs
    /// rounding; the default is 1 mm.
    #[serde(default = "default_contact_tolerance")]
    pub contact_tolerance: f64,
    /// The doors a team may be handed over between, by building index: a
    /// building's small door and its inset's ([`mission_kit::map::HandOver`],
    /// carried out by [`crate::hand_over`]).
    #[serde(default)]
    pub hand_overs: BTreeMap<u16, HandOver>,
    /// The least gap (m, surface to surface) a handed-over robot lands
    /// from any other robot; the default is 5 cm.
    #[serde(default = "default_hand_over_gap")]
    pub hand_over_gap: f64,
}

fn default_hand_over_gap() -> f64 {
    0.05
}

fn default_contact_tolerance() -> f64 {
    1e-3
}

impl WorldConfig {
    /// The Robotarium testbed: a 3.2 m × 2.0 m arena centred on the origin,
    /// no walls, GRITSbots (radius 0.055 m, [`UnicycleLimits::robotarium`]),
    /// dt = 0.033 s, Δ = 0.5 m (the paper's benchmark range), occlusion on.
    pub fn robotarium() -> Self {
        WorldConfig {
            arena: Arena::centered(3.2, 2.0),
            walls: Vec::new(),
            buildings: Vec::new(),
            openings: Vec::new(),
            robot_radius: 0.055,
            dynamics: Dynamics::Unicycle(UnicycleLimits::robotarium()),
            dynamics_overrides: BTreeMap::new(),
            radio_range: 0.5,
            occlusion: true,
            dt: 0.033,
            contact_tolerance: default_contact_tolerance(),
            hand_overs: BTreeMap::new(),
            hand_over_gap: default_hand_over_gap(),
        }
    }

    /// An empty `arena` with single-integrator robots (‖u‖ ≤ `max_speed`);
    /// radius, Δ, dt and occlusion as in [`WorldConfig::robotarium`].
    pub fn single_integrator(arena: Arena, max_speed: f64) -> Self {
        WorldConfig {
            arena,
            dynamics: Dynamics::SingleIntegrator { max_speed },
            ..WorldConfig::robotarium()
        }
    }

    pub fn with_walls(mut self, walls: Vec<Segment>) -> Self {
        self.walls = walls;
        self
    }

    pub fn with_buildings(mut self, buildings: Vec<Polygon>) -> Self {
        self.buildings = buildings;
        self
    }

    pub fn with_openings(mut self, openings: Vec<Opening>) -> Self {
        self.openings = openings;
        self
    }

    pub fn with_radio_range(mut self, range: f64) -> Self {
        self.radio_range = range;
        self
    }

    pub fn with_occlusion(mut self, on: bool) -> Self {
        self.occlusion = on;
        self
    }

    pub fn with_dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    pub fn with_dynamics_for(mut self, id: AgentId, dynamics: Dynamics) -> Self {
        self.dynamics_overrides.insert(id, dynamics);
        self
    }

    /// The dynamics of robot `id`.
    pub fn dynamics_of(&self, id: AgentId) -> Dynamics {
        self.dynamics_overrides
            .get(&id)
            .copied()
            .unwrap_or(self.dynamics)
    }

    /// The fastest any robot can move (m/s).
    pub fn max_speed(&self) -> f64 {
        self.dynamics_overrides
            .values()
            .map(Dynamics::max_speed)
            .fold(self.dynamics.max_speed(), f64::max)
    }

    /// Checks every number and shape; the error names the field at fault.
    pub fn validate(&self) -> Result<(), WorldError> {
        let finite_vec = |v: Vec2| v.x.is_finite() && v.y.is_finite();
        let a = &self.arena;
        if !(finite_vec(a.min) && finite_vec(a.max) && a.min.x < a.max.x && a.min.y < a.max.y) {
            return Err(WorldError::config(
                "arena",
                format!("needs finite min < max, got {:?} .. {:?}", a.min, a.max),
            ));
        }
        for (name, x, allow_zero) in [
            ("robot_radius", self.robot_radius, false),
            ("dt", self.dt, false),
            ("radio_range", self.radio_range, true),
            ("contact_tolerance", self.contact_tolerance, true),
            ("hand_over_gap", self.hand_over_gap, true),
        ] {
            if !(x.is_finite() && (x > 0.0 || (allow_zero && x == 0.0))) {
                let bound = if allow_zero { ">= 0" } else { "> 0" };
                return Err(WorldError::config(
                    name,
                    format!("must be finite and {bound}, got {x}"),
                ));
            }
        }
        self.dynamics.validate("dynamics")?;
        for (id, d) in &self.dynamics_overrides {
            d.validate(&format!("dynamics_overrides[{}]", id.0))?;
        }
        for (i, w) in self.walls.iter().enumerate() {
            if !(finite_vec(w.a) && finite_vec(w.b)) || w.a == w.b {
                return Err(WorldError::config(
                    format!("walls[{i}]"),
                    format!("needs two distinct finite ends, got {:?} .. {:?}", w.a, w.b),
                ));
            }
        }
        for (i, b) in self.buildings.iter().enumerate() {
            if !b.vertices.iter().all(|&v| finite_vec(v)) || !b.is_simple() {
                return Err(WorldError::config(
                    format!("buildings[{i}]"),
                    "must be a simple polygon with finite vertices",
                ));
            }
        }
        for (i, o) in self.openings.iter().enumerate() {
            let on_an_edge = self
                .buildings
                .get(o.building)
                .is_some_and(|b| b.edges().any(|e| o.is_on(&e)));
            if !(finite_vec(o.a) && finite_vec(o.b)) || o.a == o.b || !on_an_edge {
                return Err(WorldError::config(
                    format!("openings[{i}]"),
                    format!(
                        "needs two distinct points on one edge of buildings[{}], got {:?} .. {:?}",
                        o.building, o.a, o.b
                    ),
                ));
            }
        }
        Ok(())
    }
}
