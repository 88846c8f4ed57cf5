//! Cyclic pursuit around a point: robots on a cycle graph circle a centre
//! `c` at radius `R`, evenly spaced, each using only the robot ahead of it
//! on the cycle.
//!
//! # The law
//! With pᵢ = xᵢ − c, `next` the agent after i in the cycle order, n the
//! number of agents, β = 2π/n and J the rotation by +90°:
//!
//! ```text
//! ûᵢ = k·(Rot(−β)·p_next − pᵢ)  +  k_r·(R − ‖pᵢ‖)·pᵢ/‖pᵢ‖  +  ω·J·pᵢ
//!      └─ circulant pursuit ─┘     └──── radius ────┘       └ circulation ┘
//! ```
//!
//! The first term is a linear circulant pursuit law in the spirit of
//! Marshall, Broucke & Francis, "Formations of vehicles in cyclic pursuit"
//! (IEEE TAC 49(11), 2004): agent i steers towards the point a turn of β
//! behind its leader. Why it converges, in complex notation zᵢ = pᵢ:
//!
//! - The radius and pursuit terms commute with rotations about c, so in the
//!   frame turning at ω (wᵢ = e^(−iωt) zᵢ) the circulation term vanishes.
//! - The pursuit term is ẇ = k(e^(−iβ)S − I)w with S the cyclic shift. Its
//!   eigenvalues are k(e^(i(2πj/n − β)) − 1), j = 0…n−1: zero for j = 1,
//!   the evenly spaced polygon with ids counter-clockwise (any size and
//!   phase), and real part ≤ −k(1 − cos(2π/n)) for every other mode, which
//!   decays. Unlike angle-gap laws, no winding number is conserved: a
//!   pentagram-ordered start still ends on the polygon.
//! - The radius term vanishes on the circle of radius R and maps a polygon
//!   to a scaled copy of itself, so it fixes the polygon's size at R.
//!
//! The terms couple nonlinearly, so this is local asymptotic stability of
//! the rotating polygon (plus the linear analysis above); the tests check
//! convergence from random starts. On the circle only ω·J·pᵢ remains: the
//! robots turn at ω (counter-clockwise for ω > 0, each chasing `next`), at
//! speed ωR.
//!
//! # Required graph and completion
//! The cycle over `order` (each agent needs only `next`, but the cycle is
//! what the team must keep). Agent i is done when it hears `next`, its
//! radius is within `radius_tolerance` of R, the angle from it to `next`
//! about c is within `angle_tolerance` of 2π/n, and it has run for at least
//! `min_time`.

use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::{Vec2, cross};
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeSet;
use std::f64::consts::TAU;
use std::sync::Arc;
use thiserror::Error;

/// Why a cyclic pursuit was refused.
#[derive(Debug, Error, PartialEq)]
pub enum CyclicPursuitError {
    #[error("cyclic pursuit needs at least 3 agents, got {0}")]
    TooFewAgents(usize),
    #[error("{0} appears twice in the cycle order")]
    Repeated(AgentId),
    #[error("the circle radius must be a positive number, got {0}")]
    BadRadius(f64),
}

/// Robots on a cycle circling `center` at `radius` (see the module docs for
/// the law). Gains and tolerances are public fields with working defaults.
#[derive(Clone, Debug)]
pub struct CyclicPursuit {
    order: Vec<AgentId>,
    graph: Graph,
    /// c: the point circled (m).
    pub center: Vec2,
    /// R: the circle radius (m).
    pub radius: f64,
    /// k: pursuit gain (1/s).
    pub pursuit_gain: f64,
    /// k_r: radius gain (1/s).
    pub radial_gain: f64,
    /// ω: angular speed on the circle (rad/s, counter-clockwise positive).
    pub angular_speed: f64,
    /// Allowed |‖pᵢ‖ − R| for completion (m).
    pub radius_tolerance: f64,
    /// Allowed error of the angle to `next` against 2π/n (rad).
    pub angle_tolerance: f64,
    /// Seconds an agent must have run the behavior before it is done.
    pub min_time: f64,
    /// A point fact to circle instead of `center` once it is known (the
    /// paper's RESCUE closes round the subject where it was sensed:
    /// `subject.position`, tracked); `center` until then.
    pub center_fact: Option<String>,
    /// Whether the required graph leaves the ring's closing edge out
    /// ([`CyclicPursuit::open`]).
    open: bool,
    /// Whether the law is the mirror image ([`CyclicPursuit::clockwise`]).
    clockwise: bool,
    /// The angle about the centre (rad, counter-clockwise from +x) the
    /// parked ring's gap is centred on ([`CyclicPursuit::parked`]).
    park: Option<f64>,
}

impl CyclicPursuit {
    /// Cyclic pursuit of `order` (agent i chases the one after it, the last
    /// chases the first) around `center` at `radius`. Defaults: k = 1,
    /// k_r = 1, ω = 0.2 rad/s, tolerances 0.02 m and 0.05 rad, min_time 10 s.
    pub fn new(order: &[AgentId], center: Vec2, radius: f64) -> Result<Self, CyclicPursuitError> {
        if order.len() < 3 {
            return Err(CyclicPursuitError::TooFewAgents(order.len()));
        }
        for (i, id) in order.iter().enumerate() {
            if order[..i].contains(id) {
                return Err(CyclicPursuitError::Repeated(*id));
            }
        }
        if !(radius.is_finite() && radius > 0.0) {
            return Err(CyclicPursuitError::BadRadius(radius));
        }
        Ok(CyclicPursuit {
            order: order.to_vec(),
            graph: Graph::cycle(order),
            center,
            radius,
            pursuit_gain: 1.0,
            radial_gain: 1.0,
            angular_speed: 0.2,
            radius_tolerance: 0.02,
            angle_tolerance: 0.05,
            min_time: 10.0,
            center_fact: None,
            open: false,
            clockwise: false,
            park: None,
        })
    }

    /// The mirror image of this pursuit: `next` ahead of each agent
    /// clockwise (ûᵢ = k·(Rot(+β)·p_next − pᵢ) + radius − ω·J·pᵢ), the
    /// polygon's ids clockwise, turning clockwise at ω. Reflected starts
    /// give reflected paths; so one plan rings a building and its mirror
    /// image across a street alike. (Reversing the order instead reaches
    /// the same polygon by another path: each agent would chase the one
    /// behind it.)
    pub fn clockwise(mut self) -> Self {
        self.clockwise = true;
        self
    }

    /// +1 counter-clockwise, −1 clockwise.
    fn sense(&self) -> f64 {
        if self.clockwise { -1.0 } else { 1.0 }
    }

    /// The same pursuit over the ring without its closing edge (last to
    /// first) as the required graph: a line in `order`. The law still
    /// closes the ring (the last chases the first when it hears it); what
    /// the framework keeps is the line. For robots that come to the ring
    /// bunched on one side (a team arriving in file): until they have
    /// spread round it, the closing edge spans most of the circle and
    /// the building or the subject in the middle cuts it
    /// (docs/design.md, "Where the code differs").
    pub fn open(mut self) -> Self {
        self.graph = Graph::line(&self.order);
        self.open = true;
        self
    }

    /// The same ring brought to rest with the gap between its last robot
    /// and its first centred at angle `gap_at` about the centre (rad,
    /// counter-clockwise from +x): ω = 0, the first robot goes along the
    /// circle to θ₀ = gap_at + s·β/2 (s = +1 counter-clockwise, −1
    /// clockwise) and stays, and the others pursue as before, so each
    /// ends β behind the one it chases: the whole ring turns, in order, to
    /// rest with its open side where a team is to join it. The first
    /// robot goes backwards (against s, up to a lap), towards the robot
    /// that chases it, which gives way at once; forwards it would run into
    /// the robot ahead, which moves only once the turn has come round the
    /// ring to it (it chases its own next), and pass it. Only a target
    /// less than π/4 ahead is reached forwards. Not
    /// in the paper, whose security ring circles until RESCUE ends; a
    /// circling ring's gap is wherever it happens to be when the rescuers
    /// come out.
    pub fn parked(mut self, gap_at: f64) -> Self {
        self.park = Some(gap_at);
        self.angular_speed = 0.0;
        self
    }

    /// θ₀, where the first robot rests, if the ring is parked.
    fn park_angle(&self) -> Option<f64> {
        (self.park).map(|g| g + self.sense() * self.spacing() / 2.0)
    }

    /// Whether `me` is the parked ring's first robot.
    fn is_parker(&self, me: AgentId) -> bool {
        self.park.is_some() && self.order.first() == Some(&me)
    }

    /// The point circled now: the fact's, if it names a known point.
    fn center_at(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        (self.center_fact.as_deref())
            .and_then(|f| ctx.facts.point(f))
            .unwrap_or(self.center)
    }

    /// The cycle order.
    pub fn order(&self) -> &[AgentId] {
        &self.order
    }

    /// The agent `me` chases, if `me` is on the cycle.
    pub fn next_of(&self, me: AgentId) -> Option<AgentId> {
        let i = self.order.iter().position(|&a| a == me)?;
        Some(self.order[(i + 1) % self.order.len()])
    }

    /// β = 2π/n, the desired angle from an agent to its `next` about c.
    pub fn spacing(&self) -> f64 {
        TAU / self.order.len() as f64
    }

    /// The angle from `p` to `q` about the origin, counter-clockwise, in
    /// [0, 2π).
    fn angle_between(p: Vec2, q: Vec2) -> f64 {
        cross(p, q).atan2(p.dot(&q)).rem_euclid(TAU)
    }
}

/// How far (rad) a parked ring's first robot at angle `at` is to go
/// along the ring's sense `s` to rest at `rest`: negative (backwards) but
/// for a rest less than π/4 ahead ([`CyclicPursuit::parked`]).
fn park_error(s: f64, at: f64, rest: f64) -> f64 {
    let back = (s * (at - rest)).rem_euclid(TAU);
    if back > TAU - TAU / 8.0 {
        TAU - back
    } else {
        -back
    }
}

/// `a` wrapped into (−π, π].
fn wrap_pi(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > TAU / 2.0 { w - TAU } else { w }
}

/// Rotation of `v` by `theta` radians.
pub(crate) fn rotate(v: Vec2, theta: f64) -> Vec2 {
    let (s, c) = theta.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// The cycle `order` without the agents in `lost`: `None` if none of
/// them is on it, else the agents left in order, or why no cycle can be
/// made of them (fewer than three). Both pursuit laws close their cycle so.
pub(crate) fn cycle_without(
    order: &[AgentId],
    lost: &BTreeSet<AgentId>,
) -> Result<Option<Vec<AgentId>>, String> {
    if !order.iter().any(|a| lost.contains(a)) {
        return Ok(None);
    }
    let left: Vec<AgentId> = (order.iter())
        .filter(|a| !lost.contains(a))
        .copied()
        .collect();
    if left.len() < 3 {
        return Err(format!(
            "a cyclic pursuit needs 3 robots, {} are left",
            left.len()
        ));
    }
    Ok(Some(left))
}

impl Behavior for CyclicPursuit {
    fn name(&self) -> &str {
        "cyclic-pursuit"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    /// Agents off the cycle hold still (û = 0). An agent that does not hear
    /// `next` keeps only the radius and circulation terms.
    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let Some(next) = self.next_of(ctx.me) else {
            return Vec2::zeros();
        };
        let center = self.center_at(ctx);
        let p = ctx.position - center;
        let r = p.norm();
        // At the centre any direction is radial; the pursuit term moves the
        // agent off it.
        let radial_dir = if r > 1e-9 { p / r } else { Vec2::x() };
        let s = self.sense();
        let mut u = self.radial_gain * (self.radius - r) * radial_dir
            + s * self.angular_speed * Vec2::new(-p.y, p.x);
        if let (true, Some(rest)) = (self.is_parker(ctx.me), self.park_angle()) {
            let ahead = park_error(s, p.y.atan2(p.x), rest);
            let tangent = s * Vec2::new(-radial_dir.y, radial_dir.x);
            return u + self.pursuit_gain * self.radius * ahead * tangent;
        }
        if let Some(n) = ctx.neighbor(next) {
            let pn = n.position - center;
            u += self.pursuit_gain * (rotate(pn, -s * self.spacing()) - p);
        }
        u
    }

    /// The cycle closed over the robots left, spaced 2π/(n − k): agent i
    /// chases the next one still there. Needs three.
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        let left = match cycle_without(&self.order, lost) {
            Ok(Some(left)) => left,
            Ok(None) => return Without::SameLaw,
            Err(why) => return Without::Cannot(why),
        };
        let graph = if self.open {
            Graph::line(&left)
        } else {
            Graph::cycle(&left)
        };
        Without::Replaced(Arc::new(CyclicPursuit {
            graph,
            order: left,
            ..self.clone()
        }))
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        let Some(next) = self.next_of(ctx.me) else {
            return true;
        };
        let center = self.center_at(ctx);
        let p = ctx.position - center;
        if let (true, Some(rest)) = (self.is_parker(ctx.me), self.park_angle()) {
            return ctx.elapsed >= self.min_time
                && (p.norm() - self.radius).abs() <= self.radius_tolerance
                && wrap_pi(rest - p.y.atan2(p.x)).abs() <= self.angle_tolerance;
        }
        let Some(n) = ctx.neighbor(next) else {
            return false;
        };
        let pn = n.position - center;
        // The angle to `next` the way the ring runs.
        let gap = if self.clockwise {
            Self::angle_between(pn, p)
        } else {
            Self::angle_between(p, pn)
        };
        ctx.elapsed >= self.min_time
            && (p.norm() - self.radius).abs() <= self.radius_tolerance
            && (gap - self.spacing()).abs() <= self.angle_tolerance
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = Parameter::new;
        vec![
            p("center_x", self.center.x, "m", "x of the centre c circled"),
            p("center_y", self.center.y, "m", "y of the centre c circled"),
            p("radius", self.radius, "m", "circle radius R"),
            p(
                "pursuit_gain",
                self.pursuit_gain,
                "1/s",
                "k, gain towards Rot(-2pi/n)(x_next - c)",
            ),
            p(
                "radial_gain",
                self.radial_gain,
                "1/s",
                "k_r, gain holding the radius",
            ),
            p(
                "angular_speed",
                self.angular_speed,
                "rad/s",
                "omega, turn rate on the circle (ccw > 0)",
            ),
            p(
                "radius_tolerance",
                self.radius_tolerance,
                "m",
                "allowed radius error when done",
            ),
            p(
                "angle_tolerance",
                self.angle_tolerance,
                "rad",
                "allowed spacing error when done",
            ),
            p(
                "min_time",
                self.min_time,
                "s",
                "time an agent runs before it may be done",
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::{TestRng, all_complete, euler};
    use mission_kit::behavior::NeighborState;

    fn ids(n: u32) -> Vec<AgentId> {
        (1..=n).map(AgentId).collect()
    }

    #[test]
    fn refuses_bad_parameters() {
        let c = Vec2::zeros();
        assert_eq!(
            CyclicPursuit::new(&ids(2), c, 1.0).unwrap_err(),
            CyclicPursuitError::TooFewAgents(2)
        );
        let twice = [AgentId(1), AgentId(2), AgentId(1)];
        assert_eq!(
            CyclicPursuit::new(&twice, c, 1.0).unwrap_err(),
            CyclicPursuitError::Repeated(AgentId(1))
        );
        assert!(CyclicPursuit::new(&ids(3), c, 0.0).is_err());
        assert!(CyclicPursuit::new(&ids(3), c, f64::NAN).is_err());
    }

    /// A parked ring comes to rest with the gap between its last robot
    /// and its first centred where it was asked, in order: its first robot
    /// went backwards, 200° round, and no robot passed the one it chases.
    #[test]
    fn a_parked_ring_rests_with_its_gap_where_asked_and_keeps_its_order() {
        let (c, r) = (Vec2::new(0.3, -0.2), 0.4);
        let order = ids(4);
        let gap_at = TAU / 4.0;
        let mut cp = CyclicPursuit::new(&order, c, r).unwrap().parked(gap_at);
        cp.min_time = 0.0;
        let beta = cp.spacing();
        let rest = gap_at + beta / 2.0;
        // Evenly spaced, the first robot 200° past its rest.
        let start = rest + 200f64.to_radians();
        let mut x: Vec<Vec2> = (0..4)
            .map(|k| c + rotate(Vec2::new(r, 0.0), start + beta * k as f64))
            .collect();
        let angle = |p: Vec2| (p - c).y.atan2((p - c).x);
        let mut t = 0.0;
        for _ in 0..4000 {
            t = euler(&cp, &order, &mut x, t, 0.01, 1);
            for k in 0..4 {
                let ahead = (angle(x[(k + 1) % 4]) - angle(x[k])).rem_euclid(TAU);
                assert!(
                    (0.05..TAU - 0.05).contains(&ahead),
                    "t = {t}: robot {k} met the next"
                );
            }
        }
        assert!(all_complete(&cp, &order, &x, t));
        assert!(wrap_pi(angle(x[0]) - rest).abs() < 0.01, "{}", angle(x[0]));
        // The gap, from the last robot to the first, is centred at gap_at.
        let last = angle(x[3]);
        assert!(wrap_pi(last + beta / 2.0 - gap_at).abs() < 0.02, "{last}");
        // Past its rest it goes back; just short of it, forwards; the
        // mirrored ring alike.
        assert!((park_error(1.0, rest + 0.1, rest) + 0.1).abs() < 1e-9);
        assert!((park_error(1.0, rest - 0.1, rest) - 0.1).abs() < 1e-9);
        assert!((park_error(1.0, rest - 1.0, rest) + TAU - 1.0).abs() < 1e-9);
        assert!((park_error(-1.0, rest - 0.1, rest) + 0.1).abs() < 1e-9);
    }

    #[test]
    fn requires_the_cycle_and_lists_parameters() {
        let cp = CyclicPursuit::new(&ids(5), Vec2::zeros(), 0.4).unwrap();
        assert_eq!(cp.required_graph(), &Graph::cycle(&ids(5)));
        assert_eq!(cp.next_of(AgentId(5)), Some(AgentId(1)));
        assert_eq!(cp.next_of(AgentId(9)), None);
        let names: Vec<&str> = cp.parameters().iter().map(|p| p.name).collect();
        assert!(names.contains(&"radius") && names.contains(&"min_time"));
    }

    #[test]
    fn on_the_circle_only_the_circulation_is_left() {
        let (c, r) = (Vec2::new(0.3, -0.2), 0.5);
        let mut cp = CyclicPursuit::new(&ids(5), c, r).unwrap();
        cp.min_time = 0.0;
        let beta = cp.spacing();
        let pos = |k: u32| c + rotate(Vec2::new(r, 0.0), 0.7 + beta * (k - 1) as f64);
        let all: Vec<NeighborState> = (1..=5)
            .map(|k| NeighborState {
                id: AgentId(k),
                position: pos(k),
            })
            .collect();
        for k in 1..=5 {
            let ctx = BehaviorContext {
                me: AgentId(k),
                position: pos(k),
                heading: 0.0,
                elapsed: 0.0,
                neighbors: &all,
                facts: mission_kit::facts::Facts::none(),
            };
            let u = cp.nominal_control(&ctx);
            let p = pos(k) - c;
            let tangential = cp.angular_speed * Vec2::new(-p.y, p.x);
            assert!((u - tangential).norm() < 1e-12, "agent {k}: {u:?}");
            assert!(cp.is_complete(&ctx));
        }
        // Not done before min_time, nor without hearing `next`.
        cp.min_time = 1.0;
        let ctx = BehaviorContext {
            me: AgentId(1),
            position: pos(1),
            heading: 0.0,
            elapsed: 0.5,
            neighbors: &all,
            facts: mission_kit::facts::Facts::none(),
        };
        assert!(!cp.is_complete(&ctx));
        let alone = BehaviorContext {
            elapsed: 5.0,
            neighbors: &[],
            facts: mission_kit::facts::Facts::none(),
            ..ctx
        };
        assert!(!cp.is_complete(&alone));
    }

    #[test]
    fn five_integrators_settle_on_the_circle_from_spread_starts() {
        let team = ids(5);
        let center = Vec2::new(0.2, 0.1);
        let cp = CyclicPursuit::new(&team, center, 0.5).unwrap();
        for seed in 0..20 {
            let mut x = TestRng::new(seed).spread(5, 1.2, 0.05);
            let t = euler(&cp, &team, &mut x, 0.0, 0.01, 4000);
            assert!(
                all_complete(&cp, &team, &x, t),
                "seed {seed}: not done at {x:?}"
            );
            for (k, xi) in x.iter().enumerate() {
                let p = xi - center;
                assert!(
                    (p.norm() - 0.5).abs() < 1e-3,
                    "seed {seed} agent {k}: r = {}",
                    p.norm()
                );
                let pn = x[(k + 1) % 5] - center;
                let gap = CyclicPursuit::angle_between(p, pn);
                assert!(
                    (gap - cp.spacing()).abs() < 1e-3,
                    "seed {seed} agent {k}: gap {gap}"
                );
            }
        }
    }

    #[test]
    fn the_clockwise_pursuit_is_the_mirror_image() {
        // Reflected in the x axis about a centre on it, the clockwise law
        // runs the reflected paths (to rounding), ends done with the ids
        // clockwise, and turns the other way.
        let team = ids(4);
        let center = Vec2::new(0.3, 0.0);
        let ccw = CyclicPursuit::new(&team, center, 0.4).unwrap();
        let cw = ccw.clone().clockwise();
        let mirror = |x: &[Vec2]| x.iter().map(|p| Vec2::new(p.x, -p.y)).collect::<Vec<_>>();
        for seed in 0..5 {
            let mut a = TestRng::new(40 + seed).spread(4, 1.0, 0.05);
            let mut b = mirror(&a);
            let ta = euler(&ccw, &team, &mut a, 0.0, 0.01, 3000);
            let tb = euler(&cw, &team, &mut b, 0.0, 0.01, 3000);
            for (p, q) in mirror(&a).iter().zip(&b) {
                assert!((p - q).norm() < 1e-9, "seed {seed}: {p:?} vs {q:?}");
            }
            assert!(all_complete(&cw, &team, &b, tb), "seed {seed}: {b:?}");
            assert!(all_complete(&ccw, &team, &a, ta));
            // Clockwise: from each agent to its next is −β about c.
            let (p, pn) = (b[0] - center, b[1] - center);
            let gap = CyclicPursuit::angle_between(pn, p);
            assert!((gap - cw.spacing()).abs() < 1e-2, "seed {seed}: {gap}");
        }
        // On the circle the clockwise law turns clockwise.
        let me = BehaviorContext {
            me: AgentId(1),
            position: center + Vec2::new(0.4, 0.0),
            heading: 0.0,
            elapsed: 0.0,
            neighbors: &[],
            facts: mission_kit::facts::Facts::none(),
        };
        assert!(cw.nominal_control(&me).y < 0.0);
        assert!(ccw.nominal_control(&me).y > 0.0);
    }

    #[test]
    fn a_pentagram_ordered_start_still_ends_evenly_spaced() {
        // Ids placed two slots apart (winding number 2 around c): angle-gap
        // laws would keep the pentagram, the circulant law does not.
        let team = ids(5);
        let cp = CyclicPursuit::new(&team, Vec2::zeros(), 0.5).unwrap();
        let mut x: Vec<Vec2> = (0..5)
            .map(|k| {
                rotate(
                    Vec2::new(0.5, 0.0),
                    2.0 * cp.spacing() * k as f64 + 0.01 * k as f64,
                )
            })
            .collect();
        let t = euler(&cp, &team, &mut x, 0.0, 0.01, 6000);
        assert!(all_complete(&cp, &team, &x, t), "{x:?}");
    }

    #[test]
    fn around_a_fact_circles_it_once_known_and_an_open_ring_keeps_a_line() {
        use mission_kit::facts::{Fact, FactValue, Facts};
        let team = ids(4);
        let mut b = CyclicPursuit::new(&team, Vec2::zeros(), 0.3).unwrap();
        b.center_fact = Some("subject.position".into());
        let at = Vec2::new(2.0, 0.0);
        let ctx = |facts: &Facts| -> Vec2 {
            b.nominal_control(&BehaviorContext {
                me: AgentId(1),
                position: at,
                heading: 0.0,
                elapsed: 0.0,
                neighbors: &[],
                facts,
            })
        };
        // Unknown: the centre as given, 2 m west; the radial term pulls west.
        assert!(ctx(Facts::none()).x < 0.0);
        let mut facts = Facts::new();
        facts.learn(
            "subject.position",
            Fact {
                value: FactValue::Point([3.0, 0.0]),
                learned_at: 1.0,
                by: AgentId(2),
                tracking: true,
            },
        );
        // Known: the subject 1 m east is the centre; pulled east.
        assert!(ctx(&facts).x > 0.0);
        let open = b.clone().open();
        assert_eq!(open.required_graph(), &Graph::line(&team));
        let w = mission_kit::behavior::without(
            &(Arc::new(open) as Arc<dyn Behavior>),
            &[AgentId(2)].into(),
        )
        .unwrap();
        assert_eq!(
            w.required_graph(),
            &Graph::line(&[AgentId(1), AgentId(3), AgentId(4)])
        );
    }
}
