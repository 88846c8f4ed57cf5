//! The plan file as written: serde types mirroring the TOML, with spans on
//! everything a later check may need to point at. Nothing here is checked
//! beyond its type; `build` turns a [`PlanDoc`] into a runnable mission.

use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanDoc {
    pub mission: MissionDoc,
    #[serde(default)]
    pub framework: FrameworkDoc,
    /// Team name → members. Optional: without it, one team `all` holds
    /// every agent.
    #[serde(default)]
    pub teams: BTreeMap<Spanned<String>, Spanned<Vec<Spanned<u32>>>>,
    pub start: Option<Spanned<StartDoc>>,
    /// Roles taken at run time (`[roles]`): stages may name a role where
    /// they name a team.
    pub roles: Option<Spanned<RolesDoc>>,
    /// `[[stage]]` tables, run in order.
    #[serde(default, rename = "stage")]
    pub stages: Vec<Spanned<StageDoc>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionDoc {
    pub name: Spanned<String>,
    #[serde(default)]
    pub description: String,
    /// Every robot of the mission.
    pub agents: Spanned<Vec<Spanned<u32>>>,
    /// The arena (width, height) in m, centred on the origin.
    pub arena: Option<Spanned<[f64; 2]>>,
    /// Default tick (s) and time limit (s) of a run.
    #[serde(default = "default_dt")]
    pub dt: Spanned<f64>,
    #[serde(default = "default_max_time")]
    pub max_time: Spanned<f64>,
    /// A map file (path relative to the plan file) whose buildings, base
    /// and safe zone the stages may name (see [`PointDoc`]).
    pub map: Option<Spanned<String>>,
    /// The target building, one of the map's candidates; without it the
    /// seed chooses (`--set mission.target=NAME`).
    pub target: Option<Spanned<String>>,
    /// `continue` (the default), `drop` or `abort`: what the swarm does when an
    /// agent is lost mid-run ([`mission_kit::OnAgentLost`]).
    #[serde(default)]
    pub on_agent_lost: mission_kit::OnAgentLost,
    /// `single-integrator` (the default) or `unicycle` (differential-drive
    /// robots like the Robotarium's GRITSbots).
    #[serde(default)]
    pub robots: crate::RobotsSpec,
}

fn default_dt() -> Spanned<f64> {
    Spanned::new(0..0, 0.01)
}

fn default_max_time() -> Spanned<f64> {
    Spanned::new(0..0, 300.0)
}

/// The framework's parameters (docs/design.md §3): barrier, consensus.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrameworkDoc {
    /// Δ, the radio range every required edge keeps (m).
    pub delta: Spanned<f64>,
    /// Dₐ, the minimum centre distance between robots (m).
    pub safety_distance: Spanned<f64>,
    /// u_max (m/s); the input bound is an inscribed polygon.
    pub u_max: Spanned<f64>,
    /// ᾱ(h) = γ·sign(h)|h|^ρ of the connectivity rows.
    pub gamma: Spanned<f64>,
    pub rho: Spanned<f64>,
    /// Linear α(h) = γ_c·h of the collision and wall rows.
    pub collision_gamma: Spanned<f64>,
    /// `averaging` (the paper's Algorithm 1, the default) or `min-plus`
    /// (exact, needs `n` ≥ the graph's diameter; n = the team size).
    pub consensus: Spanned<String>,
    /// `fcbf` (the paper's minimally invasive transitions) or
    /// `rendezvous-glue` (rendezvous until the next graph is assembled).
    pub transition: Spanned<String>,
}

impl Default for FrameworkDoc {
    fn default() -> Self {
        let s = |v: f64| Spanned::new(0..0, v);
        FrameworkDoc {
            delta: s(0.6),
            safety_distance: s(0.17),
            u_max: s(0.2),
            gamma: s(0.5),
            rho: s(0.5),
            collision_gamma: s(10.0),
            consensus: Spanned::new(0..0, "averaging".to_string()),
            transition: Spanned::new(0..0, "fcbf".to_string()),
        }
    }
}

/// `[roles]`: teams that take roles at run time (behaviors::Roles). The
/// team whose robot first saw `finder` (default: the target) takes the
/// role `first`; the other live teams take `others` in the order of
/// `teams`. A stage that names a role is built once per way the teams may
/// take the roles, and each robot runs the one its plan decided.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RolesDoc {
    pub teams: Vec<Spanned<String>>,
    pub first: Spanned<String>,
    pub others: Vec<Spanned<String>>,
    #[serde(default = "target_fact")]
    pub finder: String,
    /// Groups of the robots that take roles, by name: `{ of = ["security",
    /// "returners"] }` (every robot of those roles and groups, in order),
    /// `{ of = ["maneuvering"], last = 2 }` (its last two robots in the
    /// team's order; or `first = n`). Stages may name a group where they
    /// name a team.
    #[serde(default)]
    pub groups: BTreeMap<String, GroupDoc>,
}

/// One `[roles.groups]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupDoc {
    pub of: Vec<String>,
    pub first: Option<usize>,
    pub last: Option<usize>,
}

fn target_fact() -> String {
    mission_kit::map::FACT_TARGET.to_string()
}

/// Where the robots start.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartDoc {
    /// Explicit positions: agent id (as a string key) → [x, y].
    #[serde(default)]
    pub positions: BTreeMap<Spanned<String>, Spanned<[f64; 2]>>,
    /// Or an arc: agents in id order at angles 0, step, 2·step, …
    pub arc: Option<Spanned<ArcDoc>>,
    /// Or the map's base: agents in id order on a grid of this step (m)
    /// nearest the base's centre first (needs `mission.map`).
    pub base_spacing: Option<Spanned<f64>>,
    /// Largest seed-driven displacement of each start position (m).
    #[serde(default)]
    pub jitter: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArcDoc {
    pub center: [f64; 2],
    pub radius: f64,
    pub step_deg: f64,
}

/// One `[[stage]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageDoc {
    pub name: Spanned<String>,
    /// The stage ends early for an agent once it knows this fact.
    pub until: Option<Spanned<String>>,
    /// The mission phase the stage belongs to (e.g. `FIND`); reports give
    /// each phase's start and end, and runs print it as it starts.
    pub phase: Option<Spanned<String>>,
    /// Team name → its behavior in this stage.
    /// Each entry is resolved by [`crate::Compiler`]: a shipped behavior
    /// ([`BehaviorDoc`]) or one a program registered.
    pub teams: BTreeMap<Spanned<String>, Spanned<toml::Table>>,
    /// Extra constraints while the stage runs (Section IV-B): `[[stage.keep]]`.
    #[serde(default)]
    pub keep: Vec<Spanned<KeepDoc>>,
}

/// One extra constraint of a stage: `{ agent = 8, within = 0.5, of = "base" }`
/// (a robot stays in range of a point) or `{ agents = [1, 2], away = 0.3,
/// from = "north" }` (robots keep off an area: a building's name or a
/// polygon; `agents` defaults to every agent of the stage's teams).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepDoc {
    #[serde(default)]
    pub agent: Option<u32>,
    #[serde(default)]
    pub agents: Option<Vec<u32>>,
    pub within: Option<f64>,
    pub of: Option<PointDoc>,
    pub away: Option<f64>,
    pub from: Option<AreaDoc>,
}

/// An area: a building of the map, or a polygon.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum AreaDoc {
    Building(String),
    Polygon(Vec<[f64; 2]>),
}

/// The graph a pursuit ring keeps: the whole cycle, or the ring without
/// its closing edge (`"open"`: a line in ring order).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ring {
    #[default]
    Closed,
    Open,
}

/// A team's link to a base (Section V-B's keep: a robot in range of a
/// point, the base's radio): `{ within = 0.5, of = "base", at = [x, y] }`.
/// A chain of n reaches `within` + (n − 1)·spacing from `of`; a place
/// farther than that in a straight line (the way the radio measures)
/// cannot be reached with the last robot in range, so the team's last
/// robot (in team order) stays at `at` (a beacon of persistent coverage:
/// the team's relay) and the others go. The place is the entry's goal
/// (or a patrol's start), or `to` if given: a chain coming back from a
/// building names it, leaves the relay where it is and picks it up at
/// the base; there the relay is done only once it hears one of them.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelayDoc {
    pub within: f64,
    pub of: PointDoc,
    pub at: PointDoc,
    #[serde(default)]
    pub to: Option<PointDoc>,
}

/// Which way a hand-over goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// From the building's door into its inset.
    In,
    /// From the inset's door back out.
    Out,
}

/// A behavior with its parameters; `behavior = "<name>"` picks the kind.
///
/// Fields here carry no spans: serde buffers an internally tagged enum,
/// which loses them, so errors inside a behavior point at its table.
#[derive(Debug, Deserialize)]
#[serde(tag = "behavior", rename_all = "kebab-case", deny_unknown_fields)]
pub enum BehaviorDoc {
    /// FIND's task allocation round `fact` (behaviors::BuildingRound):
    /// the map's target candidates that no earlier round gave out, one to
    /// each of the teams `among`, least total travel from where each team
    /// starts (the path round the walls to the building's door). Team t's
    /// building is then `$<fact>.<t>`. The stage's team holds over `graph`
    /// (default: complete) until it has decided.
    TaskAllocation {
        fact: String,
        among: Vec<String>,
        #[serde(default)]
        graph: Option<GraphDoc>,
    },
    /// Persistent coverage: the `beacons` (agent id → spot) go to their
    /// spots and stay; the team's other robots run `others` (a behavior
    /// entry of its own).
    /// `beacons` as a list: the team's last members in id order, one
    /// spot each.
    PersistentCoverage {
        beacons: GoalsDoc,
        others: Box<BehaviorDoc>,
        max_speed: Option<f64>,
        #[serde(default = "goal_epsilon")]
        epsilon: f64,
    },
    /// Stay put for `dwell` seconds.
    Hold {
        #[serde(default)]
        graph: Option<GraphDoc>,
        #[serde(default)]
        dwell: f64,
    },
    /// Wait at `building`'s door (a name or `$target`) to be moved into its
    /// inset (`direction = "in"`) or out of it (`"out"`), the team's
    /// `graph` (default: complete) kept.
    HandOver {
        building: String,
        direction: Direction,
        #[serde(default)]
        graph: Option<GraphDoc>,
    },
    /// ûᵢ = k Σⱼ (xⱼ − xᵢ) over `graph` (default: complete), done within ε.
    Rendezvous {
        #[serde(default)]
        graph: Option<GraphDoc>,
        #[serde(default = "one")]
        gain: f64,
        #[serde(default = "rendezvous_epsilon")]
        epsilon: f64,
    },
    /// Circle `center` at `radius` on a cycle graph in team order (or `order`);
    /// with `around`, circle that point fact once it is known (e.g.
    /// `"subject.position"`), `center` until then.
    /// `ring = "open"` keeps a line, not the cycle (its closing edge left
    /// to form as the robots spread round). `clockwise` and `frame` as for
    /// a pursuit around a building.
    CyclicPursuit {
        center: PointDoc,
        #[serde(default)]
        around: Option<String>,
        #[serde(default)]
        ring: Ring,
        radius: f64,
        #[serde(default)]
        order: Option<OrderDoc>,
        angular_speed: Option<f64>,
        min_time: Option<f64>,
        #[serde(default)]
        clockwise: bool,
        #[serde(default)]
        frame: Option<String>,
    },
    /// The paper's cyclic pursuit, relative positions only: each agent
    /// chases the next in team order (or `order`) with ûᵢ = k·R(φ)(x_next −
    /// xᵢ), φ = −π/n unless given (ids counter-clockwise); no centre.
    RelativeCyclicPursuit {
        #[serde(default)]
        order: Option<OrderDoc>,
        gain: Option<f64>,
        phi: Option<f64>,
        min_time: Option<f64>,
    },
    /// The paper's distance-based formation on `edges`, with `shape`
    /// (agent id → [x, y]) giving the distances and `leader` pulled to `goal`.
    ///
    /// `leader` defaults to the team's first member; `edges` may be a
    /// graph family (`"complete"`) and `shape` a list, one position per
    /// member in id order: a stage that names a role does not know its ids.
    FormationWithLeader {
        #[serde(default)]
        leader: Option<u32>,
        goal: PointDoc,
        edges: GraphDoc,
        shape: ShapeDoc,
    },
    /// Each agent to its own goal (`goals`: agent id → point, or a list,
    /// one point per member in id order).
    GoToGoal {
        #[serde(default)]
        graph: Option<GraphDoc>,
        goals: GoalsDoc,
        max_speed: Option<f64>,
        #[serde(default = "goal_epsilon")]
        epsilon: f64,
    },
    /// A chain in `order` (default: team order, first = leader) walks to
    /// `goal`, followers `spacing` behind their parent; with `relay`, a
    /// goal beyond the base link's reach leaves the chain's last robot
    /// behind as a relay ([`RelayDoc`]).
    LeaderFollower {
        #[serde(default)]
        order: Option<OrderDoc>,
        goal: PointDoc,
        spacing: f64,
        leader_speed: f64,
        max_speed: Option<f64>,
        #[serde(default)]
        relay: Option<Box<RelayDoc>>,
    },
    /// One lap of `outline` (or the map's `building`) offset outward by
    /// `offset`, from `start`.
    PerimeterPatrol {
        #[serde(default)]
        outline: Option<Vec<[f64; 2]>>,
        #[serde(default)]
        building: Option<String>,
        offset: f64,
        start: PointDoc,
        /// Members in patrol order (default: team order); the first starts
        /// at `start`, the others trail it by `spacing` each.
        #[serde(default)]
        order: Option<OrderDoc>,
        spacing: f64,
        speed: f64,
        max_speed: Option<f64>,
        /// Walk the lap clockwise (default: counter-clockwise).
        #[serde(default)]
        clockwise: bool,
        /// A place whose axes `clockwise` is read in (e.g.
        /// `"$target.front"`: mirrored across the street).
        #[serde(default)]
        frame: Option<String>,
        /// As a leader-follower's, measured to `start`.
        #[serde(default)]
        relay: Option<Box<RelayDoc>>,
    },
    /// Cyclic pursuit on a circle about `outline`'s centroid that clears it
    /// by `clearance`, in team order (give the ids counter-clockwise),
    /// turning counter-clockwise (`clockwise = true`: the mirror image,
    /// ids clockwise and turning clockwise); with `frame` (a place, e.g.
    /// `"$target.front"`) both read in that place's axes.
    PursuitAroundBuilding {
        #[serde(default)]
        ring: Ring,
        #[serde(default)]
        outline: Option<Vec<[f64; 2]>>,
        #[serde(default)]
        building: Option<String>,
        clearance: f64,
        #[serde(default)]
        order: Option<OrderDoc>,
        #[serde(default)]
        clockwise: bool,
        #[serde(default)]
        frame: Option<String>,
        /// Bring the ring to rest with its open side (between its last
        /// robot and its first) facing this point
        /// (`CyclicPursuit::parked`).
        #[serde(default)]
        park: Option<PointDoc>,
    },
    /// Spread to at least `distance` apart inside `region`.
    Scatter {
        #[serde(default)]
        graph: Option<GraphDoc>,
        distance: f64,
        /// A polygon, or `building` (its rooms: its inset's outline, if it
        /// has one), or `yard` (a building's inset's yard).
        #[serde(default)]
        region: Option<Vec<[f64; 2]>>,
        #[serde(default)]
        building: Option<String>,
        #[serde(default)]
        yard: Option<String>,
        max_speed: Option<f64>,
    },
    /// A ring of radius `radius` escorts the subject at fact `subject` to `goal`.
    Containment {
        subject: String,
        goal: PointDoc,
        radius: f64,
        escort_speed: f64,
        #[serde(default)]
        order: Option<OrderDoc>,
        /// The ids run clockwise round the ring (in `frame`'s axes, if
        /// given), not counter-clockwise.
        #[serde(default)]
        clockwise: bool,
        #[serde(default)]
        frame: Option<String>,
    },
    /// Lloyd coverage of `domain` (outer polygon) minus `holes`, or of the
    /// map's `building` (its outline minus its interior walls).
    Coverage {
        #[serde(default)]
        graph: Option<GraphDoc>,
        #[serde(default)]
        domain: Option<Vec<PointDoc>>,
        #[serde(default)]
        building: Option<String>,
        #[serde(default)]
        holes: Vec<Vec<[f64; 2]>>,
    },
}

impl BehaviorDoc {
    /// The names of the shipped behaviors, as plan files write them.
    pub const SHIPPED: &'static [&'static str] = &[
        "task-allocation",
        "persistent-coverage",
        "hand-over",
        "hold",
        "rendezvous",
        "cyclic-pursuit",
        "relative-cyclic-pursuit",
        "formation-with-leader",
        "go-to-goal",
        "leader-follower",
        "perimeter-patrol",
        "pursuit-around-building",
        "scatter",
        "containment",
        "coverage",
    ];

    /// Whether `name` is a shipped behavior.
    pub fn is_shipped(name: &str) -> bool {
        Self::SHIPPED.contains(&name)
    }
}

pub(crate) fn goal_epsilon() -> f64 {
    0.02
}

fn one() -> f64 {
    1.0
}

fn rendezvous_epsilon() -> f64 {
    0.05
}

/// The order of a team's robots in a chain, a patrol or a ring: ids, or
/// `"reverse"` (the team's order backwards; a stage naming a role does not
/// know the ids).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum OrderDoc {
    Ids(Vec<u32>),
    Named(String),
}

/// Points for some of a team's robots: agent id → point, or a list given
/// to the members in id order.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum GoalsDoc {
    ById(BTreeMap<String, PointDoc>),
    InOrder(Vec<PointDoc>),
}

/// A formation's shape: agent id → position, or a list, one per member in
/// id order.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum ShapeDoc {
    ById(BTreeMap<String, [f64; 2]>),
    InOrder(Vec<[f64; 2]>),
}

/// A required graph over a team: a named family in the team's id order, or
/// explicit edges.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum GraphDoc {
    /// `"complete"`, `"cycle"`, `"line"`, `"star"` (centre: first member)
    /// or `"none"`.
    Family(String),
    /// `[[1, 2], [2, 3]]`
    Edges(Vec<[u32; 2]>),
}

/// A point: coordinates, or a place on the map (`mission.map`):
///
/// - `[x, y]` (m);
/// - `"base"`, `"safe-zone"`: the zone's centre;
/// - `"<building>"`: the building's centroid; `"<building>.entrance"`: the
///   middle of its entrance;
/// - `{ at = "<place>", offset = [dx, dy] }`: a place moved by an offset.
///   At an entrance the offset is in the door's frame (y points out of
///   the building, x to the right of someone walking out); at
///   `"<building>.front"` (the entrance again) y points out and x along
///   the world's +x (so one offset means the same side in both rows of a
///   street); `inset-entrance` and `inset-front` are the same at its
///   inset's door, `inset` the inset's centroid; elsewhere the offset is
///   in the map's frame.
///
/// - `{ north = …, south-west = … }`: a point per target candidate (each
///   written as any of the above), for where the right place depends on
///   which building turns out to be the target.
///
/// `$target` (and a per-target table) stands for the target building while
/// it is unknown when the plan is written: the behavior is built once per
/// target candidate and each agent runs the variant of the target it
/// learned (see [`behaviors::ByFact`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum PointDoc {
    Xy([f64; 2]),
    Place(String),
    Offset { at: String, offset: [f64; 2] },
    PerTarget(BTreeMap<String, PointDoc>),
}
