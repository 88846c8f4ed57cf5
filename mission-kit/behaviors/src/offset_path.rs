//! Closed paths parameterised by arc length, and the outward offset of a
//! building outline that perimeter patrols follow.
//!
//! The offset of a simple polygon P by δ > 0 is the boundary of the
//! Minkowski sum P ⊕ B(δ): straight pieces parallel to the walls at
//! distance δ, circular arcs of radius δ around convex corners, and at
//! concave (reflex) corners the two parallel pieces simply meet (their
//! intersection, which is farther than δ from the corner). Where a notch
//! of the outline is narrower than 2δ the raw offset crosses itself; the
//! valid part is the outer loop. The offset is computed by the
//! `cavalier_contours` crate (parallel offset of closed polylines with
//! arcs: offset every segment, join the gaps at convex corners with arcs,
//! cut the raw offset at its self-intersections and drop the slices closer
//! than δ to the input; see the crate's and the original CavalierContours
//! C++ library's documentation), and the outer loop's arcs are then sampled
//! into chords whose sagitta is at most a given tolerance, so the sampled
//! path lies between δ − tolerance and δ from the walls.

use cavalier_contours::polyline::{
    PlineCreation, PlineSource, PlineSourceMut, Polyline, seg_arc_radius_and_center,
};
use mission_kit::geometry::{Polygon, Vec2, cross};
use thiserror::Error;

/// Why a path could not be made.
#[derive(Debug, Error, PartialEq)]
pub enum PathError {
    #[error("a closed path needs at least 3 distinct points, got {0}")]
    TooFewPoints(usize),
    #[error("a path point is not finite")]
    NotFinite,
    #[error("the building outline is not a simple polygon")]
    NotSimple,
    #[error("the offset distance must be a positive finite number, got {0}")]
    BadOffset(f64),
    #[error("the arc tolerance must be a positive finite number, got {0}")]
    BadTolerance(f64),
    #[error("the offset of the outline came out empty")]
    EmptyOffset,
}

/// A closed polyline with its arc-length parameterisation s ∈ [0, L);
/// any s is read modulo L.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedPath {
    points: Vec<Vec2>,
    /// `cumulative[k]` = arc length from `points[0]` to `points[k]`;
    /// `cumulative[n]` = L.
    cumulative: Vec<f64>,
}

/// Where a point projects onto a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Arc length of the closest path point, in [0, L).
    pub s: f64,
    /// The closest path point.
    pub point: Vec2,
    /// Unit tangent of the path there (direction of increasing s).
    pub tangent: Vec2,
    /// Distance from the projected point to the path.
    pub distance: f64,
}

impl ClosedPath {
    /// The loop through `points` (the last joins the first). Consecutive
    /// repeats are dropped.
    pub fn new(points: Vec<Vec2>) -> Result<Self, PathError> {
        if points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
            return Err(PathError::NotFinite);
        }
        let mut clean: Vec<Vec2> = Vec::with_capacity(points.len());
        for p in points {
            if clean.last().is_none_or(|q| (q - p).norm() > 1e-12) {
                clean.push(p);
            }
        }
        while clean.len() > 1 && (clean[0] - clean[clean.len() - 1]).norm() <= 1e-12 {
            clean.pop();
        }
        if clean.len() < 3 {
            return Err(PathError::TooFewPoints(clean.len()));
        }
        let n = clean.len();
        let mut cumulative = Vec::with_capacity(n + 1);
        cumulative.push(0.0);
        for k in 0..n {
            let step = (clean[(k + 1) % n] - clean[k]).norm();
            cumulative.push(cumulative[k] + step);
        }
        Ok(ClosedPath {
            points: clean,
            cumulative,
        })
    }

    /// The outward offset of `outline` by `offset` (module docs), counter-
    /// clockwise, arcs sampled with sagitta ≤ `tolerance`, starting at the
    /// sample nearest the outline's first vertex.
    pub fn offset_outline(
        outline: &Polygon,
        offset: f64,
        tolerance: f64,
    ) -> Result<Self, PathError> {
        if !(offset.is_finite() && offset > 0.0) {
            return Err(PathError::BadOffset(offset));
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(PathError::BadTolerance(tolerance));
        }
        if !outline.is_simple() {
            return Err(PathError::NotSimple);
        }
        let mut vertices = outline.vertices.clone();
        if outline.signed_area() < 0.0 {
            vertices.reverse();
        }
        let mut pline: Polyline<f64> = Polyline::with_capacity(vertices.len(), true);
        for v in &vertices {
            pline.add(v.x, v.y, 0.0);
        }
        // Counter-clockwise: positive offsets go left (inward), so outward
        // is negative.
        let outer = pline
            .parallel_offset(-offset)
            .into_iter()
            .max_by(|a, b| a.area().abs().total_cmp(&b.area().abs()))
            .ok_or(PathError::EmptyOffset)?;
        let mut points = sample_arcs(&outer, tolerance);
        if points.len() >= 3 && signed_area(&points) < 0.0 {
            points.reverse();
        }
        // Start where the outline starts, so the parameterisation does not
        // depend on the offset algorithm's choice of first vertex.
        let anchor = vertices[0];
        if let Some(k) = (0..points.len()).min_by(|&a, &b| {
            (points[a] - anchor)
                .norm()
                .total_cmp(&(points[b] - anchor).norm())
        }) {
            points.rotate_left(k);
        }
        ClosedPath::new(points)
    }

    /// L, the length of one lap (m).
    pub fn length(&self) -> f64 {
        self.cumulative[self.points.len()]
    }

    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// s read modulo L, in [0, L).
    pub fn wrap(&self, s: f64) -> f64 {
        let w = s.rem_euclid(self.length());
        if w >= self.length() { 0.0 } else { w }
    }

    /// The signed shortest arc-length step from `from` to `to` around the
    /// loop, in [−L/2, L/2).
    pub fn signed_gap(&self, from: f64, to: f64) -> f64 {
        let l = self.length();
        (to - from + l / 2.0).rem_euclid(l) - l / 2.0
    }

    /// The segment holding arc length `s` (wrapped) and the fraction along it.
    fn locate(&self, s: f64) -> (usize, f64) {
        let s = self.wrap(s);
        let n = self.points.len();
        // The last k with cumulative[k] ≤ s.
        let k = self.cumulative[..n]
            .partition_point(|&c| c <= s)
            .saturating_sub(1);
        let len = self.cumulative[k + 1] - self.cumulative[k];
        let t = if len > 0.0 {
            (s - self.cumulative[k]) / len
        } else {
            0.0
        };
        (k, t)
    }

    fn segment(&self, k: usize) -> (Vec2, Vec2) {
        let n = self.points.len();
        (self.points[k], self.points[(k + 1) % n])
    }

    /// p(s): the path point at arc length `s`.
    pub fn point_at(&self, s: f64) -> Vec2 {
        let (k, t) = self.locate(s);
        let (a, b) = self.segment(k);
        a + t * (b - a)
    }

    /// The unit tangent at arc length `s`.
    pub fn tangent_at(&self, s: f64) -> Vec2 {
        let (k, _) = self.locate(s);
        let (a, b) = self.segment(k);
        (b - a).normalize()
    }

    /// The closest point of the path to `x`; among equally close segments
    /// the first (lowest s) wins, so every agent gets the same answer.
    pub fn project(&self, x: Vec2) -> Projection {
        let mut best: Option<(f64, usize, f64)> = None;
        for k in 0..self.points.len() {
            let (a, b) = self.segment(k);
            let d = b - a;
            let len2 = d.norm_squared();
            let t = if len2 > 0.0 {
                ((x - a).dot(&d) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let dist2 = (a + t * d - x).norm_squared();
            if best.is_none_or(|(bd, _, _)| dist2 < bd) {
                best = Some((dist2, k, t));
            }
        }
        let (dist2, k, t) = best.expect("a path has at least 3 points");
        let (a, b) = self.segment(k);
        let s = self.wrap(self.cumulative[k] + t * (b - a).norm());
        Projection {
            s,
            point: a + t * (b - a),
            tangent: (b - a).normalize(),
            distance: dist2.sqrt(),
        }
    }
}

fn signed_area(points: &[Vec2]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|k| cross(points[k], points[(k + 1) % n]))
        .sum::<f64>()
        / 2.0
}

/// The vertices of a closed polyline with arcs, each arc replaced by chords
/// of sagitta ≤ `tolerance`.
fn sample_arcs(pline: &Polyline<f64>, tolerance: f64) -> Vec<Vec2> {
    let n = pline.vertex_count();
    let mut out = Vec::new();
    for k in 0..n {
        let v1 = pline.at(k);
        let v2 = pline.at((k + 1) % n);
        out.push(Vec2::new(v1.x, v1.y));
        if v1.bulge_is_zero() {
            continue;
        }
        let sweep = 4.0 * v1.bulge.atan();
        let (radius, c) = seg_arc_radius_and_center(v1, v2);
        // Sagitta of a chord spanning angle φ: R(1 − cos(φ/2)).
        let half = if tolerance >= radius {
            std::f64::consts::FRAC_PI_2
        } else {
            (1.0 - tolerance / radius).acos()
        };
        let pieces = (sweep.abs() / (2.0 * half)).ceil().max(1.0) as usize;
        let a0 = (v1.y - c.y).atan2(v1.x - c.x);
        for j in 1..pieces {
            let a = a0 + sweep * j as f64 / pieces as f64;
            out.push(Vec2::new(c.x + radius * a.cos(), c.y + radius * a.sin()));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An L-shaped building: one concave corner at (1, 1).
    pub(crate) fn l_building() -> Polygon {
        Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ])
    }

    fn distance_to_outline(poly: &Polygon, p: Vec2) -> f64 {
        poly.edges()
            .map(|e| e.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_square_offset_is_sides_plus_a_circle() {
        let sq = Polygon::rectangle(Vec2::zeros(), Vec2::new(1.0, 1.0));
        let path = ClosedPath::offset_outline(&sq, 0.25, 1e-4).unwrap();
        let exact = 4.0 + std::f64::consts::TAU * 0.25;
        // Chords are a little shorter than the arcs they replace.
        assert!(
            path.length() < exact && path.length() > exact - 1e-3,
            "{}",
            path.length()
        );
        for p in path.points() {
            let d = distance_to_outline(&sq, *p);
            assert!((d - 0.25).abs() < 1e-9, "{p:?} at {d}");
        }
    }

    #[test]
    fn the_concave_corner_of_an_l_is_mitred_and_the_path_clears_the_walls() {
        let l = l_building();
        // Clockwise input gives the same loop.
        let mut cw = l.clone();
        cw.vertices.reverse();
        for poly in [&l, &cw] {
            let path = ClosedPath::offset_outline(poly, 0.2, 1e-3).unwrap();
            // The outline is 8 m long. Five convex corners of 90° become
            // arcs of radius δ (5π/2 rad in all); at the concave corner the
            // two parallel pieces meet, each δ short of the corner's end.
            let straight = 8.0 - 2.0 * 0.2;
            let arcs = 2.5 * std::f64::consts::PI * 0.2;
            assert!(
                (path.length() - (straight + arcs)).abs() < 5e-3,
                "{}",
                path.length()
            );
            assert!(signed_area(path.points()) > 0.0);
            // The mitre point of the concave corner is on the path.
            let mitre = Vec2::new(1.2, 1.2);
            assert!(path.project(mitre).distance < 1e-9);
            // Every point of the path (not only the vertices) clears the walls.
            let n = 2000;
            for k in 0..n {
                let p = path.point_at(path.length() * k as f64 / n as f64);
                let d = distance_to_outline(poly, p);
                assert!(d > 0.2 - 1e-3 - 1e-9 && d < 0.2 + 1e-9, "{p:?} at {d}");
            }
        }
    }

    #[test]
    fn a_notch_narrower_than_twice_the_offset_is_bridged() {
        // A U with a 0.2 m slot: offset 0.3 closes the slot.
        let u = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.2, 0.0),
            Vec2::new(1.2, 1.0),
            Vec2::new(0.7, 1.0),
            Vec2::new(0.7, 0.3),
            Vec2::new(0.5, 0.3),
            Vec2::new(0.5, 1.0),
            Vec2::new(0.0, 1.0),
        ]);
        let path = ClosedPath::offset_outline(&u, 0.3, 1e-3).unwrap();
        for k in 0..1000 {
            let p = path.point_at(path.length() * k as f64 / 1000.0);
            assert!(distance_to_outline(&u, p) > 0.3 - 1e-3 - 1e-9, "{p:?}");
            assert!(!u.contains(p));
        }
    }

    #[test]
    fn arc_length_queries() {
        let sq = ClosedPath::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ])
        .unwrap();
        assert_eq!(sq.length(), 4.0);
        assert!((sq.point_at(1.5) - Vec2::new(1.0, 0.5)).norm() < 1e-12);
        assert!((sq.point_at(-0.5) - Vec2::new(0.0, 0.5)).norm() < 1e-12);
        assert!((sq.point_at(4.0) - Vec2::zeros()).norm() < 1e-12);
        assert!((sq.tangent_at(2.5) - Vec2::new(-1.0, 0.0)).norm() < 1e-12);
        let pr = sq.project(Vec2::new(0.5, -0.3));
        assert!((pr.s - 0.5).abs() < 1e-12 && (pr.distance - 0.3).abs() < 1e-12);
        assert!((sq.signed_gap(3.9, 0.1) - 0.2).abs() < 1e-12);
        assert!((sq.signed_gap(0.1, 3.9) + 0.2).abs() < 1e-12);
        assert_eq!(
            ClosedPath::new(vec![Vec2::zeros(), Vec2::zeros(), Vec2::x()]).unwrap_err(),
            PathError::TooFewPoints(2)
        );
        let bad = Polygon::rectangle(Vec2::zeros(), Vec2::new(1.0, 1.0));
        assert_eq!(
            ClosedPath::offset_outline(&bad, 0.0, 1e-3).unwrap_err(),
            PathError::BadOffset(0.0)
        );
    }
}
