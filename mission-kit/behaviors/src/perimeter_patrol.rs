//! Perimeter patrol: the team walks once around a building, on its outline
//! offset outward by δ, spaced along the path by arc length.
//!
//! # The path and the reference
//! The path is [`ClosedPath::offset_outline`]: the boundary of the outline
//! grown by δ (arcs around convex corners, mitred concave corners, notches
//! narrower than 2δ bridged), counter-clockwise. With L its length, v the
//! patrol speed, s₀ the arc length of the path point nearest `start`, and
//! member k (0-based, in the given order) trailing the first by k·σ:
//!
//! ```text
//! s_k(t) = s₀ − k·σ + v·min(t, L/v)
//! ```
//!
//! so each member's reference makes exactly one lap, in L/v seconds, and
//! stops where it began.
//!
//! # The law
//! With π(x) the projection of x onto the path (arc length s̃, point q,
//! unit tangent τ, distance d = ‖q − xᵢ‖) and e_s the signed arc-length
//! gap from s̃ to s_k(t) (shortest way round, in [−L/2, L/2)):
//!
//! ```text
//! ûᵢ = sat_V( φ(d)·sat_V(v_ff + k_s·e_s)·τ  +  k_n·(q − xᵢ) )
//! v_ff = v while t < L/v, then 0;    φ(d) = max(0, 1 − d/w)
//! ```
//!
//! a path-following vector field (a normal term converging onto the path,
//! a tangential term moving along it) with a time-parameterised reference
//! for the along-path progress, in the spirit of path following in the
//! path's Frenet frame (Micaelli & Samson, INRIA RR-2097, 1993) with a
//! virtual target moving along the path (Lapierre, Soetanto & Pascoal,
//! CDC 2003), here for a single integrator: once on the path the
//! along-path error obeys ė_s = −k_s e_s. The tangential term fades out over the capture width w, so a robot
//! farther than w from the path only moves onto it, and one within w never
//! leaves the tube of width w (where tangential motion would take it away,
//! at a mitred concave corner, φ shrinks and the normal term wins). The
//! normal term points from xᵢ to its nearest path point: a robot between
//! the wall and the path moves away from the wall, one outside the path
//! stops at δ. So the nominal patrol never closes on a wall below
//! min(its start distance, δ − w − arc tolerance).
//!
//! # Required graph and completion
//! The line over the members, in order; adjacent members are σ apart along
//! the path, so σ < Δ keeps them in range. Member k is done when
//! t ≥ L/v and ‖xᵢ − p(s_k(L/v))‖ ≤ ε. Agents not in the team hold and are
//! done.

use super::control::{NotPositive, positive, saturate};
use super::offset_path::{ClosedPath, PathError};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter, Without};
use mission_kit::geometry::{Polygon, Vec2};
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeSet;
use std::sync::Arc;
use thiserror::Error;

/// Why a patrol was refused.
#[derive(Debug, Error, PartialEq)]
pub enum PatrolError {
    #[error("a patrol needs at least one member")]
    NoMembers,
    #[error("{0} appears twice in the patrol order")]
    Repeated(AgentId),
    #[error("the patrol path: {0}")]
    Path(#[from] PathError),
    #[error("the patrol speed {speed} must be below the robots' top speed {max_speed}")]
    TooFast { speed: f64, max_speed: f64 },
    #[error("the team spans {span} m of a path only {length} m long")]
    TeamTooLong { span: f64, length: f64 },
    #[error("the capture width {width} must be below the offset {offset}")]
    CaptureTooWide { width: f64, offset: f64 },
    #[error("the start point is not finite")]
    BadStart,
    #[error(transparent)]
    Parameter(#[from] NotPositive),
}

/// One lap around a building's offset outline (module docs).
#[derive(Clone, Debug)]
pub struct PerimeterPatrol {
    members: Vec<AgentId>,
    graph: Graph,
    path: ClosedPath,
    offset: f64,
    start_s: f64,
    spacing: f64,
    speed: f64,
    max_speed: f64,
    /// k_n: gain onto the path (1/s).
    pub normal_gain: f64,
    /// k_s: gain on the along-path error (1/s).
    pub along_gain: f64,
    /// ε: distance to the final reference that counts as done (m).
    pub epsilon: f64,
    capture_width: f64,
}

/// Default sagitta of the sampled corner arcs (m).
pub const ARC_TOLERANCE: f64 = 1e-3;

impl PerimeterPatrol {
    /// `members` (first leads) walk once around `outline` offset by
    /// `offset` δ, starting near `start`, `spacing` σ apart along the path,
    /// at `speed` v; the nominal control is capped at `max_speed` V > v.
    /// Defaults: k_n = 2, k_s = 1, ε = 0.03 m, w = δ/2, arcs sampled to 1 mm.
    pub fn new(
        members: &[AgentId],
        outline: &Polygon,
        offset: f64,
        start: Vec2,
        spacing: f64,
        speed: f64,
        max_speed: f64,
    ) -> Result<Self, PatrolError> {
        if members.is_empty() {
            return Err(PatrolError::NoMembers);
        }
        for (i, id) in members.iter().enumerate() {
            if members[..i].contains(id) {
                return Err(PatrolError::Repeated(*id));
            }
        }
        if !(start.x.is_finite() && start.y.is_finite()) {
            return Err(PatrolError::BadStart);
        }
        let spacing = positive("spacing", spacing)?;
        let speed = positive("speed", speed)?;
        let max_speed = positive("max_speed", max_speed)?;
        if speed >= max_speed {
            return Err(PatrolError::TooFast { speed, max_speed });
        }
        let path = ClosedPath::offset_outline(outline, offset, ARC_TOLERANCE)?;
        let span = spacing * (members.len() - 1) as f64;
        if span >= path.length() - spacing && members.len() > 1 {
            return Err(PatrolError::TeamTooLong {
                span,
                length: path.length(),
            });
        }
        let start_s = path.project(start).s;
        Ok(PerimeterPatrol {
            members: members.to_vec(),
            graph: Graph::line(members),
            path,
            offset,
            start_s,
            spacing,
            speed,
            max_speed,
            normal_gain: 2.0,
            along_gain: 1.0,
            epsilon: 0.03,
            capture_width: offset / 2.0,
        })
    }

    /// The same patrol walked clockwise: its path reversed, the members
    /// still trailing the first by σ. The paper leaves the direction open;
    /// a row of buildings across a street from another is walked in mirror
    /// image, so that both teams lead away from the base and come back the
    /// way their last robots stand.
    pub fn clockwise(self) -> Self {
        let start = self.path.point_at(self.start_s);
        let mut points = self.path.points().to_vec();
        points.reverse();
        let path = ClosedPath::new(points).expect("a path reversed is a path");
        let start_s = path.project(start).s;
        PerimeterPatrol {
            path,
            start_s,
            ..self
        }
    }

    /// The same patrol with capture width `w` (m), 0 < w < δ (default δ/2).
    pub fn with_capture_width(mut self, w: f64) -> Result<Self, PatrolError> {
        let w = positive("capture_width", w)?;
        if w >= self.offset {
            return Err(PatrolError::CaptureTooWide {
                width: w,
                offset: self.offset,
            });
        }
        self.capture_width = w;
        Ok(self)
    }

    /// The offset path being patrolled.
    pub fn path(&self) -> &ClosedPath {
        &self.path
    }

    /// δ, the offset from the walls (m).
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// L/v, the time of one lap (s).
    pub fn lap_time(&self) -> f64 {
        self.path.length() / self.speed
    }

    fn rank(&self, id: AgentId) -> Option<usize> {
        self.members.iter().position(|&m| m == id)
    }

    /// s_k(t) for member `id` after `elapsed` seconds (not wrapped).
    pub fn reference_s(&self, id: AgentId, elapsed: f64) -> Option<f64> {
        let k = self.rank(id)?;
        let t = elapsed.clamp(0.0, self.lap_time());
        Some(self.start_s - k as f64 * self.spacing + self.speed * t)
    }

    /// p(s_k(t)): member `id`'s reference point.
    pub fn reference_point(&self, id: AgentId, elapsed: f64) -> Option<Vec2> {
        self.reference_s(id, elapsed).map(|s| self.path.point_at(s))
    }
}

impl Behavior for PerimeterPatrol {
    fn name(&self) -> &str {
        "perimeter-patrol"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let Some(s_ref) = self.reference_s(ctx.me, ctx.elapsed) else {
            return Vec2::zeros();
        };
        let here = self.path.project(ctx.position);
        let e_s = self.path.signed_gap(here.s, s_ref);
        let feed_forward = if ctx.elapsed < self.lap_time() {
            self.speed
        } else {
            0.0
        };
        let fade = (1.0 - here.distance / self.capture_width).max(0.0);
        let along = (feed_forward + self.along_gain * e_s).clamp(-self.max_speed, self.max_speed);
        let u = fade * along * here.tangent + self.normal_gain * (here.point - ctx.position);
        saturate(u, self.max_speed)
    }

    /// The robots left close up: each takes the next place in the file
    /// (references one spacing apart, as planned), the file's graph a line
    /// over them.
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        if !self.members.iter().any(|a| lost.contains(a)) {
            return Without::SameLaw;
        }
        let left: Vec<AgentId> = (self.members.iter())
            .filter(|a| !lost.contains(a))
            .copied()
            .collect();
        Without::Replaced(Arc::new(PerimeterPatrol {
            graph: Graph::line(&left),
            members: left,
            ..self.clone()
        }))
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        match self.reference_point(ctx.me, ctx.elapsed) {
            None => true,
            Some(end) => {
                ctx.elapsed >= self.lap_time() && (ctx.position - end).norm() <= self.epsilon
            }
        }
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = Parameter::new;
        vec![
            p(
                "offset",
                self.offset,
                "m",
                "delta, distance of the path from the walls",
            ),
            p(
                "path_length",
                self.path.length(),
                "m",
                "L, one lap of the offset path",
            ),
            p(
                "start_s",
                self.start_s,
                "m",
                "s0, arc length where the first member starts",
            ),
            p(
                "spacing",
                self.spacing,
                "m",
                "sigma, arc length between consecutive members",
            ),
            p(
                "speed",
                self.speed,
                "m/s",
                "v, speed of the reference along the path",
            ),
            p(
                "max_speed",
                self.max_speed,
                "m/s",
                "V, saturation of the nominal control",
            ),
            p(
                "normal_gain",
                self.normal_gain,
                "1/s",
                "k_n, gain onto the path",
            ),
            p(
                "along_gain",
                self.along_gain,
                "1/s",
                "k_s, gain on the along-path error",
            ),
            p(
                "epsilon",
                self.epsilon,
                "m",
                "distance to the final reference when done",
            ),
            p(
                "capture_width",
                self.capture_width,
                "m",
                "w, tangential motion fades out beyond it",
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids, lone_context};
    use mission_kit::facts::Facts;

    const ROBOT_RADIUS: f64 = 0.08;

    fn l_building() -> Polygon {
        Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.2, 0.0),
            Vec2::new(1.2, 0.5),
            Vec2::new(0.6, 0.5),
            Vec2::new(0.6, 1.0),
            Vec2::new(0.0, 1.0),
        ])
    }

    fn wall_distance(poly: &Polygon, p: Vec2) -> f64 {
        poly.edges()
            .map(|e| e.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Clockwise, the first robot's reference leaves the start the other
    /// way round: on the bottom side of the L (its start) it moves −x,
    /// where counter-clockwise it moves +x; the lap length is the same.
    #[test]
    fn a_clockwise_patrol_walks_the_same_path_the_other_way() {
        let b = l_building();
        let start = Vec2::new(0.6, -0.25);
        let ccw = PerimeterPatrol::new(&ids(3), &b, 0.25, start, 0.3, 0.1, 0.2).unwrap();
        let cw = ccw.clone().clockwise();
        assert!((cw.path.length() - ccw.path.length()).abs() < 1e-9);
        let u = |p: &PerimeterPatrol| {
            p.nominal_control(&lone_context(AgentId(1), start, 1.0, &[], Facts::none()))
        };
        assert!(u(&ccw).x > 0.05, "{:?}", u(&ccw));
        assert!(u(&cw).x < -0.05, "{:?}", u(&cw));
        // It starts where it did.
        assert!((cw.path.point_at(cw.start_s) - ccw.path.point_at(ccw.start_s)).norm() < 1e-9);
    }

    #[test]
    fn refuses_bad_patrols() {
        let b = l_building();
        let s = Vec2::new(-0.5, 0.0);
        assert_eq!(
            PerimeterPatrol::new(&[], &b, 0.25, s, 0.3, 0.1, 0.2).unwrap_err(),
            PatrolError::NoMembers
        );
        assert!(matches!(
            PerimeterPatrol::new(&ids(4), &b, 0.25, s, 0.3, 0.2, 0.2),
            Err(PatrolError::TooFast { .. })
        ));
        assert!(matches!(
            PerimeterPatrol::new(&ids(4), &b, -0.25, s, 0.3, 0.1, 0.2),
            Err(PatrolError::Path(PathError::BadOffset(_)))
        ));
        let ok = PerimeterPatrol::new(&ids(4), &b, 0.25, s, 0.3, 0.1, 0.2).unwrap();
        assert!(matches!(
            ok.with_capture_width(0.25),
            Err(PatrolError::CaptureTooWide { .. })
        ));
        assert!(matches!(
            PerimeterPatrol::new(&ids(20), &b, 0.25, s, 0.3, 0.1, 0.2),
            Err(PatrolError::TeamTooLong { .. })
        ));
        let bow = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ]);
        assert_eq!(
            PerimeterPatrol::new(&ids(2), &bow, 0.25, s, 0.3, 0.1, 0.2).unwrap_err(),
            PatrolError::Path(PathError::NotSimple)
        );
    }

    #[test]
    fn an_outsider_holds_and_a_member_never_gets_nan() {
        let p = PerimeterPatrol::new(&ids(3), &l_building(), 0.25, Vec2::zeros(), 0.3, 0.1, 0.2)
            .unwrap();
        let ctx = lone_context(AgentId(9), Vec2::new(0.3, 0.3), 0.0, &[], Facts::none());
        assert_eq!(p.nominal_control(&ctx), Vec2::zeros());
        assert!(p.is_complete(&ctx));
        // Exactly on its reference point, and deep inside the building.
        for x in [
            p.reference_point(AgentId(2), 0.0).unwrap(),
            Vec2::new(0.3, 0.3),
        ] {
            let ctx = lone_context(AgentId(2), x, 0.0, &[], Facts::none());
            let u = p.nominal_control(&ctx);
            assert!(u.norm().is_finite() && u.norm() <= 0.2 + 1e-12);
        }
    }

    /// Runs a patrol of four from `starts`; checks it completes, never
    /// brings a robot's disc onto a wall, and makes one lap each.
    fn patrol_once(building: &Polygon, starts: Vec<Vec2>, label: &str) {
        let team = ids(4);
        let patrol =
            PerimeterPatrol::new(&team, building, 0.25, Vec2::new(-0.3, -0.3), 0.35, 0.1, 0.2)
                .unwrap();
        let path = patrol.path().clone();
        let mut sim = Sim::new(&team, starts, 0.01, 0.2);
        let mut last_s: Vec<f64> = sim.x.iter().map(|x| path.project(*x).s).collect();
        let mut progress = [0.0; 4];
        let mut closest = f64::INFINITY;
        let mut widest_link: f64 = 0.0;
        let max_steps = ((patrol.lap_time() + 40.0) / sim.dt) as usize;
        let mut done = false;
        for _ in 0..max_steps {
            sim.step(&patrol);
            for (k, x) in sim.x.iter().enumerate() {
                closest = closest.min(wall_distance(building, *x));
                let s = path.project(*x).s;
                progress[k] += path.signed_gap(last_s[k], s);
                last_s[k] = s;
            }
            if sim.t > 15.0 {
                for k in 1..4 {
                    widest_link = widest_link.max((sim.x[k] - sim.x[k - 1]).norm());
                }
            }
            if sim.all_complete(&patrol) {
                done = true;
                break;
            }
        }
        assert!(done, "{label}: not done at t = {} {:?}", sim.t, sim.x);
        assert!(sim.t >= patrol.lap_time());
        assert!(
            closest > ROBOT_RADIUS,
            "{label}: came within {closest} of a wall"
        );
        assert!(
            widest_link < 0.45,
            "{label}: adjacent members {widest_link} apart"
        );
        for (k, p) in progress.iter().enumerate() {
            assert!(
                (p - path.length()).abs() < 0.3,
                "{label}: member {k} went {p} m of a {} m lap",
                path.length()
            );
        }
    }

    /// Starts near each member's first reference point (as after an
    /// approach), a disc of radius `jitter` around it, clear of the walls.
    fn starts_near_references(rng: &mut TestRng, building: &Polygon, jitter: f64) -> Vec<Vec2> {
        let team = ids(4);
        let patrol =
            PerimeterPatrol::new(&team, building, 0.25, Vec2::new(-0.3, -0.3), 0.35, 0.1, 0.2)
                .unwrap();
        let mut x: Vec<Vec2> = Vec::new();
        for &id in &team {
            let r = patrol.reference_point(id, 0.0).unwrap();
            loop {
                let p = r + Vec2::new(rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter));
                let clear = wall_distance(building, p) > ROBOT_RADIUS + 0.02
                    && !building.contains(p)
                    && x.iter().all(|q| (q - p).norm() > 0.1);
                if clear {
                    x.push(p);
                    break;
                }
            }
        }
        x
    }

    #[test]
    fn four_robots_lap_an_l_shaped_building_without_touching_it() {
        let building = l_building();
        for seed in 0..12 {
            let mut rng = TestRng::new(900 + seed);
            let starts = starts_near_references(&mut rng, &building, 0.2);
            patrol_once(&building, starts, &format!("L seed {seed}"));
        }
    }

    #[test]
    fn four_robots_lap_a_rectangle_without_touching_it() {
        let building = Polygon::rectangle(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.6));
        for seed in 0..8 {
            let mut rng = TestRng::new(950 + seed);
            let starts = starts_near_references(&mut rng, &building, 0.2);
            patrol_once(&building, starts, &format!("rectangle seed {seed}"));
        }
    }

    #[test]
    fn robots_starting_anywhere_around_the_building_never_cut_through_it() {
        let building = l_building();
        let team = ids(4);
        let patrol = PerimeterPatrol::new(
            &team,
            &building,
            0.25,
            Vec2::new(-0.3, -0.3),
            0.35,
            0.1,
            0.2,
        )
        .unwrap();
        for seed in 0..12 {
            let mut rng = TestRng::new(970 + seed);
            let mut x: Vec<Vec2> = Vec::new();
            while x.len() < 4 {
                let p = Vec2::new(rng.uniform(-0.8, 2.0), rng.uniform(-0.8, 1.8));
                if wall_distance(&building, p) > ROBOT_RADIUS + 0.02 && !building.contains(p) {
                    x.push(p);
                }
            }
            // The documented floor: min(start distance, δ − w − arc
            // tolerance), less a little for Euler steps.
            let start_gap = x
                .iter()
                .map(|p| wall_distance(&building, *p))
                .fold(f64::INFINITY, f64::min);
            let floor = start_gap.min(0.25 - 0.125 - ARC_TOLERANCE) - 2e-3;
            let mut sim = Sim::new(&team, x, 0.01, 0.2);
            let mut closest = f64::INFINITY;
            let steps = ((patrol.lap_time() + 40.0) / sim.dt) as usize;
            sim.run_watched(&patrol, steps, |s| {
                for p in &s.x {
                    closest = closest.min(wall_distance(&building, *p));
                }
            });
            assert!(
                closest > ROBOT_RADIUS,
                "seed {seed}: within {closest} of a wall"
            );
            assert!(
                closest >= floor,
                "seed {seed}: {closest} below the floor {floor}"
            );
            assert!(
                sim.all_complete(&patrol),
                "seed {seed}: not done {:?}",
                sim.x
            );
        }
    }
}
