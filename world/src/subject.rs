//! The subject of "Securing a Building": a simulated person the robots find
//! and escort to the safe zone.
//!
//! Its rules, per tick (dt):
//! - **Waits until found.** It does not move before some robot has sensed
//!   it ([`Subject::found`], set by the [`crate::MissionSensor`]).
//! - **Follows its escort.** The escort is every robot within
//!   `escort_radius` (centre to centre) and in line of sight. It walks
//!   towards the escort's centroid at most `max_speed`·dt per tick (a
//!   proportional step, so it stops at the centroid rather than
//!   overshooting). With no escort it stands still.
//! - **Collides with walls and robots.** It is a disc of `radius`. A step
//!   that would bring it closer than its radius to a wall (building edge,
//!   interior wall, arena side), cross a wall, or overlap a robot's disc is
//!   not taken as is: it slides along the blocking wall or robot (the step
//!   projected on the tangent), and if that is blocked too it stays. So it
//!   never passes through a wall, whatever the escort does.
//!
//! The subject is not a rapier body: robots are not pushed by it (their
//! own barrier rows keep them clear of it), and it is moved here in f64 by
//! exact geometry on the world's static segments.

use crate::statics::StaticGeometry;
use mission_kit::map::SubjectParams;
use mission_kit::{Segment, Vec2};

/// The subject's state (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Subject {
    pub position: Vec2,
    pub params: SubjectParams,
    /// Whether a robot has sensed it; it moves only once found.
    pub found: bool,
}

/// Something a step may not go into.
enum Blocker {
    Wall(Segment),
    Robot(Vec2),
}

impl Subject {
    pub fn new(position: Vec2, params: SubjectParams) -> Self {
        Subject {
            position,
            params,
            found: false,
        }
    }

    /// One tick of walking (module docs). `escort` are the positions of
    /// the robots escorting it (already filtered by radius and sight);
    /// `robots` every robot's position, `robot_radius` their disc.
    pub fn step(
        &mut self,
        escort: &[Vec2],
        robots: &[Vec2],
        robot_radius: f64,
        geometry: &StaticGeometry,
        dt: f64,
    ) {
        if !self.found || escort.is_empty() || !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let centroid = escort.iter().sum::<Vec2>() / escort.len() as f64;
        let to = centroid - self.position;
        let d = to.norm();
        let reach = self.params.max_speed * dt;
        if !(d.is_finite() && d > 1e-12) {
            return;
        }
        let step = to * (reach / d).min(1.0);
        let walls: Vec<Segment> = geometry.segments().map(|(_, s)| s).collect();
        let blocked = |s: Vec2| self.blocker(s, &walls, robots, robot_radius);
        let next = match blocked(step) {
            None => Some(step),
            Some(b) => {
                let tangent = match b {
                    Blocker::Wall(w) => w.b - w.a,
                    Blocker::Robot(c) => {
                        let n = self.position - c;
                        Vec2::new(-n.y, n.x)
                    }
                };
                let slide = match tangent.try_normalize(1e-12) {
                    Some(t) => t * step.dot(&t),
                    None => Vec2::zeros(),
                };
                (slide.norm() > 1e-12 && blocked(slide).is_none()).then_some(slide)
            }
        };
        if let Some(s) = next {
            self.position += s;
        }
    }

    /// The first thing that moving by `step` would run into, if any. A
    /// step that moves away from a thing already too close is allowed, so
    /// the subject cannot get stuck on rounding.
    fn blocker(
        &self,
        step: Vec2,
        walls: &[Segment],
        robots: &[Vec2],
        robot_radius: f64,
    ) -> Option<Blocker> {
        let (from, to) = (self.position, self.position + step);
        let path = Segment::new(from, to);
        let r = self.params.radius;
        for w in walls {
            let closer = w.distance(to) < r && w.distance(to) < w.distance(from);
            if closer || w.intersects(&path) {
                return Some(Blocker::Wall(*w));
            }
        }
        let gap = r + robot_radius;
        robots
            .iter()
            .find(|c| (to - **c).norm() < gap && (to - **c).norm() < (from - **c).norm())
            .map(|c| Blocker::Robot(*c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Arena;

    fn room() -> StaticGeometry {
        // A wall at x = 0.5 between the subject (at the origin) and the
        // escort beyond it.
        StaticGeometry::new(
            Arena::centered(4.0, 4.0),
            vec![Segment::new(Vec2::new(0.5, -1.0), Vec2::new(0.5, 1.0))],
            vec![],
        )
    }

    fn params() -> SubjectParams {
        SubjectParams {
            radius: 0.05,
            max_speed: 0.1,
            escort_radius: 0.6,
        }
    }

    #[test]
    fn it_waits_until_found_then_walks_at_its_speed() {
        let geometry = room();
        let mut s = Subject::new(Vec2::zeros(), params());
        let escort = [Vec2::new(0.0, 0.4)];
        s.step(&escort, &escort, 0.08, &geometry, 0.1);
        assert_eq!(s.position, Vec2::zeros());
        s.found = true;
        s.step(&escort, &escort, 0.08, &geometry, 0.1);
        assert!((s.position - Vec2::new(0.0, 0.01)).norm() < 1e-12);
        // It stops at the robot's disc, never inside it.
        for _ in 0..1000 {
            s.step(&escort, &escort, 0.08, &geometry, 0.1);
        }
        let gap = (s.position - escort[0]).norm();
        assert!((0.13..0.14).contains(&gap), "{gap}");
    }

    #[test]
    fn a_wall_stops_it_and_it_slides_along() {
        let geometry = room();
        let mut s = Subject::new(Vec2::zeros(), params());
        s.found = true;
        // Escort straight through the wall: it stops a radius short.
        let escort = [Vec2::new(1.5, 0.0)];
        for _ in 0..2000 {
            s.step(&escort, &escort, 0.08, &geometry, 0.1);
        }
        assert!(s.position.x < 0.5 - 0.05 + 1e-9, "{:?}", s.position);
        assert!(s.position.x > 0.5 - 0.05 - 0.011, "{:?}", s.position);
        // Escort beyond the wall and up: it slides up the wall, staying left.
        let escort = [Vec2::new(1.5, 2.0)];
        let y0 = s.position.y;
        let wall = geometry.walls[0];
        for _ in 0..300 {
            s.step(&escort, &escort, 0.08, &geometry, 0.1);
            // Left of the wall until it rounds the wall's end at y = 1.
            assert!(s.position.x < 0.5 - 0.05 + 1e-9 || s.position.y > 1.0);
            assert!(wall.distance(s.position) >= 0.05 - 1e-12);
        }
        assert!(s.position.y > y0 + 0.5, "{:?}", s.position);
        // The wall ends at y = 1: past it, it rounds the end.
        for _ in 0..3000 {
            s.step(&escort, &escort, 0.08, &geometry, 0.1);
        }
        assert!(s.position.y > 1.0, "{:?}", s.position);
    }
}
