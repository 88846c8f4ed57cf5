//! The region to cover: a simple polygon, convex or not, minus holes
//! (obstacles, interior walls as thin polygons), and its triangulation.
//!
//! The domain is triangulated once, when it is made, by a constrained
//! Delaunay triangulation (the `spade` crate: exact predicates, well kept)
//! of all its rings, keeping the triangles inside the outer ring and outside
//! every hole. Each Voronoi cell is then the union of the convex pieces
//! "domain triangle ∩ half-planes", so the domain's non-convexity and holes
//! never meet a clip (see [`super`] for why this is exact).

use mission_kit::geometry::{Polygon, Segment, Vec2};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::HashMap;
use thiserror::Error;

/// Why a domain was refused. Each variant names the ring at fault so a map
/// author can find it (`ring` 0 is the outer boundary, k ≥ 1 is hole k − 1).
#[derive(Debug, Error, PartialEq)]
pub enum DomainError {
    #[error("ring {ring} has a coordinate that is not a finite number")]
    NonFinite { ring: usize },
    #[error(
        "ring {ring} is not a simple polygon (fewer than 3 vertices, zero area, or self-touching)"
    )]
    NotSimple { ring: usize },
    #[error("hole {hole} is not strictly inside the outer boundary (holes may not touch it)")]
    HoleOutside { hole: usize },
    #[error("holes {a} and {b} touch or overlap (merge them into one polygon)")]
    HolesOverlap { a: usize, b: usize },
    #[error("the triangulation of the domain failed: {0}")]
    Triangulation(String),
}

/// A polygonal domain with holes, triangulated. Build it with
/// [`Domain::new`]; the fields are read-only after that.
#[derive(Clone, Debug)]
pub struct Domain {
    outer: Polygon,
    holes: Vec<Polygon>,
    /// Counter-clockwise triangles whose union is the domain.
    triangles: Vec<[Vec2; 3]>,
    min: Vec2,
    max: Vec2,
}

fn rings_touch(a: &Polygon, b: &Polygon) -> bool {
    a.edges().any(|e| b.edges().any(|f| e.intersects(&f)))
}

impl Domain {
    /// A domain: the inside of `outer` minus the inside of each hole.
    /// `outer` and every hole must be simple (either orientation); holes
    /// must lie strictly inside `outer` and must not touch each other. A
    /// wall that meets the outer wall is a notch of the outer polygon, and
    /// walls that meet each other are one (non-convex) hole polygon.
    pub fn new(outer: Polygon, holes: Vec<Polygon>) -> Result<Domain, DomainError> {
        for (ring, p) in std::iter::once(&outer).chain(&holes).enumerate() {
            if p.vertices
                .iter()
                .any(|v| !(v.x.is_finite() && v.y.is_finite()))
            {
                return Err(DomainError::NonFinite { ring });
            }
            if !p.is_simple() {
                return Err(DomainError::NotSimple { ring });
            }
        }
        for (k, h) in holes.iter().enumerate() {
            if rings_touch(h, &outer) || !h.vertices.iter().all(|&v| outer.contains(v)) {
                return Err(DomainError::HoleOutside { hole: k });
            }
            for (j, g) in holes.iter().enumerate().take(k) {
                if rings_touch(h, g) || g.contains(h.vertices[0]) || h.contains(g.vertices[0]) {
                    return Err(DomainError::HolesOverlap { a: j, b: k });
                }
            }
        }
        let triangles = triangulate(&outer, &holes)?;
        let (mut min, mut max) = (outer.vertices[0], outer.vertices[0]);
        for v in &outer.vertices {
            min = min.inf(v);
            max = max.sup(v);
        }
        Ok(Domain {
            outer,
            holes,
            triangles,
            min,
            max,
        })
    }

    /// A domain without holes.
    pub fn polygon(outer: Polygon) -> Result<Domain, DomainError> {
        Domain::new(outer, Vec::new())
    }

    pub fn outer(&self) -> &Polygon {
        &self.outer
    }

    pub fn holes(&self) -> &[Polygon] {
        &self.holes
    }

    /// The triangles (counter-clockwise) whose union is the domain.
    pub fn triangles(&self) -> &[[Vec2; 3]] {
        &self.triangles
    }

    /// Corners of the axis-aligned bounding box.
    pub fn bounds(&self) -> (Vec2, Vec2) {
        (self.min, self.max)
    }

    /// Area by the shoelace formula of the rings (independent of the
    /// triangulation): area(outer) − Σ area(holes).
    pub fn area(&self) -> f64 {
        self.outer.area() - self.holes.iter().map(Polygon::area).sum::<f64>()
    }

    /// Every boundary edge, outer ring first.
    pub fn boundary(&self) -> impl Iterator<Item = Segment> + '_ {
        std::iter::once(&self.outer)
            .chain(&self.holes)
            .flat_map(Polygon::edges)
    }

    /// Whether `p` is in the domain (points on the boundary may go either
    /// way, as for [`Polygon::contains`]).
    pub fn contains(&self, p: Vec2) -> bool {
        self.outer.contains(p) && !self.holes.iter().any(|h| h.contains(p))
    }

    /// `p` itself if it is in the domain, else the closest boundary point.
    /// A non-finite `p` gives the first outer vertex, so callers never see NaN.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return self.outer.vertices[0];
        }
        if self.contains(p) {
            return p;
        }
        self.boundary()
            .map(|e| e.closest_point(p))
            .min_by(|a, b| (a - p).norm_squared().total_cmp(&(b - p).norm_squared()))
            .unwrap_or(p)
    }
}

/// Constrained Delaunay triangulation of the rings, keeping the faces with
/// odd crossing parity: a flood fill from the outer face flips "inside"
/// each time it crosses a constraint (ring) edge, which is exact because
/// the rings are simple and disjoint.
fn triangulate(outer: &Polygon, holes: &[Polygon]) -> Result<Vec<[Vec2; 3]>, DomainError> {
    let mut vertices = Vec::new();
    let mut edges = Vec::new();
    for ring in std::iter::once(outer).chain(holes) {
        let base = vertices.len();
        let n = ring.vertices.len();
        vertices.extend(ring.vertices.iter().map(|v| Point2::new(v.x, v.y)));
        edges.extend((0..n).map(|i| [base + i, base + (i + 1) % n]));
    }
    let mut conflicts = 0usize;
    let cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::try_bulk_load_cdt(vertices, edges, |_| conflicts += 1)
            .map_err(|e| DomainError::Triangulation(format!("{e:?}")))?;
    if conflicts > 0 {
        return Err(DomainError::Triangulation(format!(
            "{conflicts} ring edges cross"
        )));
    }
    let mut parity = HashMap::new();
    let mut todo: Vec<_> = cdt.convex_hull().map(|e| (e.rev(), false)).collect();
    while let Some((edge, outside_parity)) = todo.pop() {
        let Some(face) = edge.face().as_inner() else {
            continue;
        };
        if parity.contains_key(&face.fix()) {
            continue;
        }
        let inside = outside_parity ^ edge.is_constraint_edge();
        parity.insert(face.fix(), inside);
        todo.push((edge.next().rev(), inside));
        todo.push((edge.prev().rev(), inside));
    }
    let triangles: Vec<[Vec2; 3]> = cdt
        .inner_faces()
        .filter(|f| parity.get(&f.fix()).copied().unwrap_or(false))
        .map(|f| f.positions().map(|p| Vec2::new(p.x, p.y)))
        .collect();
    if triangles.is_empty() {
        return Err(DomainError::Triangulation("no triangle inside".into()));
    }
    Ok(triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
        Polygon::rectangle(Vec2::new(x0, y0), Vec2::new(x1, y1))
    }

    #[test]
    fn triangles_tile_a_square_with_a_hole() {
        let d = Domain::new(rect(0.0, 0.0, 4.0, 3.0), vec![rect(1.0, 1.0, 2.0, 2.5)]).unwrap();
        let sum: f64 = d
            .triangles()
            .iter()
            .map(|t| mission_kit::geometry::cross(t[1] - t[0], t[2] - t[0]) / 2.0)
            .sum();
        assert!((sum - 10.5).abs() < 1e-12, "{sum}");
        assert!((d.area() - 10.5).abs() < 1e-12);
        for t in d.triangles() {
            assert!(mission_kit::geometry::cross(t[1] - t[0], t[2] - t[0]) > 0.0);
            assert!(d.contains((t[0] + t[1] + t[2]) / 3.0));
        }
    }

    #[test]
    fn bad_domains_are_refused_with_the_ring_named() {
        let outer = rect(0.0, 0.0, 4.0, 3.0);
        assert_eq!(
            Domain::new(outer.clone(), vec![rect(3.0, 1.0, 5.0, 2.0)]).unwrap_err(),
            DomainError::HoleOutside { hole: 0 }
        );
        assert_eq!(
            Domain::new(outer.clone(), vec![rect(0.0, 1.0, 1.0, 2.0)]).unwrap_err(),
            DomainError::HoleOutside { hole: 0 }
        );
        assert_eq!(
            Domain::new(
                outer.clone(),
                vec![rect(1.0, 1.0, 2.0, 2.0), rect(1.5, 1.5, 2.5, 2.5)]
            )
            .unwrap_err(),
            DomainError::HolesOverlap { a: 0, b: 1 }
        );
        assert_eq!(
            Domain::new(
                outer.clone(),
                vec![rect(1.0, 1.0, 3.0, 2.5), rect(1.5, 1.5, 2.0, 2.0)]
            )
            .unwrap_err(),
            DomainError::HolesOverlap { a: 0, b: 1 }
        );
        let bow = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ]);
        assert_eq!(
            Domain::polygon(bow).unwrap_err(),
            DomainError::NotSimple { ring: 0 }
        );
        let nan = rect(0.0, 0.0, f64::NAN, 1.0);
        assert_eq!(
            Domain::polygon(nan).unwrap_err(),
            DomainError::NonFinite { ring: 0 }
        );
    }

    #[test]
    fn closest_point_projects_from_outside_and_from_holes() {
        let d = Domain::new(rect(0.0, 0.0, 4.0, 3.0), vec![rect(1.0, 1.0, 2.0, 2.0)]).unwrap();
        assert_eq!(d.closest_point(Vec2::new(3.0, 1.0)), Vec2::new(3.0, 1.0));
        assert_eq!(d.closest_point(Vec2::new(5.0, 1.0)), Vec2::new(4.0, 1.0));
        assert_eq!(d.closest_point(Vec2::new(1.2, 1.5)), Vec2::new(1.0, 1.5));
        assert!(d.closest_point(Vec2::new(f64::NAN, 0.0)).x.is_finite());
    }
}
