//! Planar geometry: the shapes the barrier rows and the world are made of.
//!
//! Vectors are nalgebra's `Vector2<f64>` (the same type rapier2d uses, so
//! no conversions at the crate borders). Shapes are plain data with the
//! queries the framework needs: closest points (for wall barriers
//! h = d(x, S)² − r², docs/design.md §3), containment, area, simplicity.

use serde::{Deserialize, Serialize};

/// A 2-D vector or point, metres or metres per second.
pub type Vec2 = nalgebra::Vector2<f64>;

/// The z component of the 3-D cross product of two planar vectors.
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// A straight wall piece between two points.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub a: Vec2,
    pub b: Vec2,
}

impl Segment {
    pub fn new(a: Vec2, b: Vec2) -> Self {
        Segment { a, b }
    }

    /// The point of the segment closest to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let d = self.b - self.a;
        let len2 = d.norm_squared();
        if len2 == 0.0 {
            return self.a;
        }
        let t = ((p - self.a).dot(&d) / len2).clamp(0.0, 1.0);
        self.a + d * t
    }

    /// Euclidean distance from `p` to the segment.
    pub fn distance(&self, p: Vec2) -> f64 {
        (p - self.closest_point(p)).norm()
    }

    /// Whether the two closed segments share a point.
    pub fn intersects(&self, other: &Segment) -> bool {
        let o1 = orientation(self.a, self.b, other.a);
        let o2 = orientation(self.a, self.b, other.b);
        let o3 = orientation(other.a, other.b, self.a);
        let o4 = orientation(other.a, other.b, self.b);
        if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
            return true;
        }
        (o1 == 0.0 && on_segment(self.a, self.b, other.a))
            || (o2 == 0.0 && on_segment(self.a, self.b, other.b))
            || (o3 == 0.0 && on_segment(other.a, other.b, self.a))
            || (o4 == 0.0 && on_segment(other.a, other.b, self.b))
    }
}

fn orientation(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    cross(b - a, c - a)
}

fn on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// A closed polygon given by its vertices in order (either orientation);
/// the last vertex joins the first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    pub vertices: Vec<Vec2>,
}

impl Polygon {
    pub fn new(vertices: Vec<Vec2>) -> Self {
        Polygon { vertices }
    }

    /// Axis-aligned rectangle with corners `min` and `max`, counter-clockwise.
    pub fn rectangle(min: Vec2, max: Vec2) -> Self {
        Polygon::new(vec![
            min,
            Vec2::new(max.x, min.y),
            max,
            Vec2::new(min.x, max.y),
        ])
    }

    /// The boundary edges, closing the loop.
    pub fn edges(&self) -> impl Iterator<Item = Segment> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| Segment::new(self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Signed area (shoelace): positive for counter-clockwise vertices.
    pub fn signed_area(&self) -> f64 {
        self.edges().map(|e| cross(e.a, e.b)).sum::<f64>() / 2.0
    }

    /// Area, whatever the orientation.
    pub fn area(&self) -> f64 {
        self.signed_area().abs()
    }

    /// Whether `p` is inside (even-odd rule; points on the boundary may go
    /// either way).
    pub fn contains(&self, p: Vec2) -> bool {
        let mut inside = false;
        for e in self.edges() {
            if (e.a.y > p.y) != (e.b.y > p.y) {
                let x = e.a.x + (p.y - e.a.y) * (e.b.x - e.a.x) / (e.b.y - e.a.y);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// The boundary point closest to `p`.
    pub fn closest_boundary_point(&self, p: Vec2) -> Vec2 {
        self.edges()
            .map(|e| e.closest_point(p))
            .min_by(|x, y| (x - p).norm_squared().total_cmp(&(y - p).norm_squared()))
            .unwrap_or(p)
    }

    /// Whether the polygon is simple: at least three vertices, no repeated
    /// consecutive vertex, non-zero area, and no two non-adjacent edges touch.
    pub fn is_simple(&self) -> bool {
        let n = self.vertices.len();
        if n < 3 || self.area() == 0.0 {
            return false;
        }
        let edges: Vec<Segment> = self.edges().collect();
        if edges.iter().any(|e| e.a == e.b) {
            return false;
        }
        for i in 0..n {
            for j in (i + 1)..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    // Adjacent edges share one vertex; they must not fold back
                    // onto each other (collinear overlap).
                    let (e, f) = (&edges[i], &edges[j]);
                    let shared = if j == i + 1 { e.b } else { e.a };
                    let u = if j == i + 1 {
                        e.a - shared
                    } else {
                        e.b - shared
                    };
                    let v = if j == i + 1 {
                        f.b - shared
                    } else {
                        f.a - shared
                    };
                    if cross(u, v) == 0.0 && u.dot(&v) > 0.0 {
                        return false;
                    }
                } else if edges[i].intersects(&edges[j]) {
                    return false;
                }
            }
        }
        true
    }

    /// The centroid of the enclosed area.
    pub fn centroid(&self) -> Vec2 {
        let a = self.signed_area();
        if a == 0.0 {
            let n = self.vertices.len().max(1) as f64;
            return self.vertices.iter().sum::<Vec2>() / n;
        }
        let mut c = Vec2::zeros();
        for e in self.edges() {
            c += (e.a + e.b) * cross(e.a, e.b);
        }
        c / (6.0 * a)
    }
}

/// An elliptical obstacle {x : (x − c)ᵀ P (x − c) ≤ 1}, as in the paper's
/// obstacle barrier h(x) = (x − c)ᵀ P (x − c) − 1. `shape` must be symmetric
/// positive definite.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ellipse {
    pub center: Vec2,
    pub shape: nalgebra::Matrix2<f64>,
}

impl Ellipse {
    /// An axis-aligned ellipse with semi-axes `a` (x) and `b` (y).
    pub fn axis_aligned(center: Vec2, a: f64, b: f64) -> Self {
        Ellipse {
            center,
            shape: nalgebra::Matrix2::new(1.0 / (a * a), 0.0, 0.0, 1.0 / (b * b)),
        }
    }

    /// A disc of radius `r`.
    pub fn disc(center: Vec2, r: f64) -> Self {
        Self::axis_aligned(center, r, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_area_contains_and_centroid() {
        let sq = Polygon::rectangle(Vec2::new(0.0, 0.0), Vec2::new(2.0, 1.0));
        assert_eq!(sq.area(), 2.0);
        assert!(sq.signed_area() > 0.0);
        assert!(sq.contains(Vec2::new(1.0, 0.5)));
        assert!(!sq.contains(Vec2::new(3.0, 0.5)));
        assert!((sq.centroid() - Vec2::new(1.0, 0.5)).norm() < 1e-12);
        assert!(sq.is_simple());
    }

    #[test]
    fn bow_tie_is_not_simple() {
        let bow = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ]);
        assert!(!bow.is_simple());
        let spike = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
        ]);
        assert!(!spike.is_simple());
    }

    #[test]
    fn segment_closest_point_clamps_to_ends() {
        let s = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0));
        assert_eq!(s.closest_point(Vec2::new(0.5, 2.0)), Vec2::new(0.5, 0.0));
        assert_eq!(s.closest_point(Vec2::new(-3.0, 1.0)), Vec2::new(0.0, 0.0));
        assert_eq!(s.distance(Vec2::new(2.0, 0.0)), 1.0);
    }
}
