//! Voronoi cells clipped to a [`Domain`]: Vᵢ = {p ∈ Q : ‖p − xᵢ‖ ≤ ‖p − xⱼ‖ ∀j}.
//!
//! Vᵢ = Q ∩ ⋂ⱼ Hᵢⱼ with Hᵢⱼ the bisector half-plane of (xᵢ, xⱼ). Q is a
//! union of triangles Tₜ (see [`super::domain`]), so
//! Vᵢ = ⋃ₜ (Tₜ ∩ ⋂ⱼ Hᵢⱼ): each term is a convex clip of a convex triangle,
//! exact by Sutherland–Hodgman. The cell is kept as that list of disjoint
//! convex pieces; its boundary, for drawing, is rebuilt exactly from the
//! domain edges and the bisector lines ([`Cell::boundary`]).

use super::clip::{HalfPlane, clip_convex_all, clip_segment, segment_pieces, twice_signed_area};
use super::density::{Density, Moments, Quadrature, Uniform};
use super::domain::Domain;
use mission_kit::geometry::{Polygon, Segment, Vec2};

/// A generator of the partition: a robot's position and a key that breaks
/// ties between robots at exactly the same point (the agent id, or the
/// index in a list). Keys must differ between sites.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    pub key: u64,
    pub position: Vec2,
}

impl Site {
    pub fn new(key: u64, position: Vec2) -> Self {
        Site { key, position }
    }

    fn is_finite(&self) -> bool {
        self.position.x.is_finite() && self.position.y.is_finite()
    }
}

/// The Voronoi cell of one site within a domain.
///
/// A cell may be empty (a site outside the domain whose every point is
/// closer to someone else; a site with a non-finite position), or made of
/// several disconnected parts (e.g. two rooms behind a wall): both are
/// represented exactly, as zero or more pieces.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The site this cell belongs to.
    pub site: Site,
    /// Disjoint convex polygons (counter-clockwise) whose union is the cell.
    pub pieces: Vec<Polygon>,
    /// The bisector half-planes Hᵢⱼ that define the cell (one per other
    /// site, in the order given).
    pub half_planes: Vec<HalfPlane>,
}

/// The cell of `me` among `others` (which may include `me` itself: a site
/// with `me`'s key is skipped). Non-finite sites are ignored; a non-finite
/// `me` gets an empty cell.
pub fn cell_of(domain: &Domain, me: Site, others: &[Site]) -> Cell {
    let half_planes: Vec<HalfPlane> = if me.is_finite() {
        others
            .iter()
            .filter(|o| o.key != me.key && o.is_finite())
            .filter_map(|o| HalfPlane::bisector(me.position, me.key, o.position, o.key))
            .collect()
    } else {
        Vec::new()
    };
    let pieces = if me.is_finite() {
        domain
            .triangles()
            .iter()
            .map(|t| clip_convex_all(t, &half_planes))
            .filter(|p| twice_signed_area(p) > 0.0)
            .map(Polygon::new)
            .collect()
    } else {
        Vec::new()
    };
    Cell {
        site: me,
        pieces,
        half_planes,
    }
}

/// The Voronoi partition of `domain` among `positions` (site i has key i):
/// one cell per position, in order. Full information: every cell knows
/// every site.
pub fn partition(domain: &Domain, positions: &[Vec2]) -> Vec<Cell> {
    let sites: Vec<Site> = positions
        .iter()
        .enumerate()
        .map(|(i, &p)| Site::new(i as u64, p))
        .collect();
    sites.iter().map(|&s| cell_of(domain, s, &sites)).collect()
}

impl Cell {
    /// Area (m²), exact up to rounding (shoelace of the pieces).
    pub fn area(&self) -> f64 {
        self.pieces
            .iter()
            .map(|p| twice_signed_area(&p.vertices))
            .sum::<f64>()
            / 2.0
    }

    /// Whether the cell has no area.
    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    /// ∫φ, ∫φ p, ∫φ ‖p − xᵢ‖² over the cell (xᵢ = the cell's site).
    pub fn moments(&self, density: &dyn Density, quadrature: &Quadrature) -> Moments {
        let x = self.site.position;
        let mut m = Moments::default();
        for p in &self.pieces {
            let q = quadrature.convex(&p.vertices, density, x);
            m.mass += q.mass;
            m.first += q.first;
            m.second += q.second;
        }
        m
    }

    /// R = the largest distance from the site to a point of the cell (0 for
    /// an empty cell). The local-exactness test of Cortés, Martínez & Bullo
    /// (2005): if the cell computed from every site within distance ρ of
    /// xᵢ has R ≤ ρ/2, it is the true cell, since any site beyond ρ has its
    /// bisector farther than ρ/2 ≥ R from xᵢ and cannot cut it. So an agent
    /// that hears everyone within radio range ρ can tell on its own whether
    /// its cell is exact.
    pub fn radius(&self) -> f64 {
        let x = self.site.position;
        self.pieces
            .iter()
            .flat_map(|p| p.vertices.iter())
            .map(|v| (v - x).norm())
            .fold(0.0, f64::max)
    }

    /// Centroid of the area, `None` for an empty cell.
    pub fn centroid(&self) -> Option<Vec2> {
        self.moments(&Uniform, &Quadrature::default()).centroid()
    }

    /// Centre of mass Cᵢ = ∫φ p / ∫φ under `density`, `None` when the cell
    /// has no mass. On a non-convex domain Cᵢ may lie outside the domain
    /// (a cell wrapped around a wall corner): Lloyd still decreases the cost,
    /// but a robot heading there is stopped by the obstacle barriers.
    pub fn mass_centroid(&self, density: &dyn Density, quadrature: &Quadrature) -> Option<Vec2> {
        self.moments(density, quadrature).centroid()
    }

    /// The cell's boundary as segments, for drawing (`swarm/voronoi/<i>`):
    /// the parts of the domain's edges inside every Hᵢⱼ, and the parts of
    /// each bisector line inside the domain and every other Hᵢₖ. Exact
    /// (no tolerance), with no internal triangulation edges and no bridges;
    /// segments of one cell share end points but come in no set order.
    pub fn boundary(&self, domain: &Domain) -> Vec<Segment> {
        if self.is_empty() {
            return Vec::new();
        }
        let mut out = Vec::new();
        for e in domain.boundary() {
            if let Some((t0, t1)) = clip_segment(e.a, e.b, &self.half_planes) {
                let d = e.b - e.a;
                out.push(Segment::new(e.a + d * t0, e.a + d * t1));
            }
        }
        let (min, max) = domain.bounds();
        let reach = (max - min).norm() + 1.0;
        for (k, h) in self.half_planes.iter().enumerate() {
            // The bisector line, long enough to cross the whole domain.
            let tangent = Vec2::new(-h.normal.y, h.normal.x);
            let mid = (min + max) / 2.0;
            let foot = mid - h.normal * h.eval(mid);
            let (a, b) = (foot - tangent * reach, foot + tangent * reach);
            let others: Vec<HalfPlane> = self
                .half_planes
                .iter()
                .enumerate()
                .filter(|&(j, g)| j != k && g != h)
                .map(|(_, g)| *g)
                .collect();
            let Some((t0, t1)) = clip_segment(a, b, &others) else {
                continue;
            };
            let s = Segment::new(a + (b - a) * t0, a + (b - a) * t1);
            out.extend(segment_pieces(s, domain.boundary(), |p| domain.contains(p)));
        }
        out
    }

    /// The cell's boundary ([`Cell::boundary`]) joined into closed rings:
    /// one per part's outer boundary and one per hole inside it, in no set
    /// orientation, each ring's last point joining its first (not
    /// repeated). Segments meet where they end up to rounding: an end is
    /// matched to the nearest free end within 1e-9 of the domain's size.
    /// A chain that does not close (it should not happen) comes back open
    /// rather than being dropped.
    pub fn rings(&self, domain: &Domain) -> Vec<Vec<Vec2>> {
        let mut segments: Vec<Segment> = self
            .boundary(domain)
            .into_iter()
            .filter(|s| (s.b - s.a).norm() > 0.0)
            .collect();
        let (min, max) = domain.bounds();
        let tolerance = 1e-9 * (1.0 + (max - min).norm());
        let mut rings = Vec::new();
        while let Some(first) = segments.pop() {
            let mut ring = vec![first.a, first.b];
            loop {
                let end = *ring.last().expect("a ring has points");
                if (end - ring[0]).norm() <= tolerance && ring.len() > 2 {
                    ring.pop();
                    break;
                }
                let next = segments
                    .iter()
                    .enumerate()
                    .map(|(k, s)| (k, (s.a - end).norm().min((s.b - end).norm())))
                    .filter(|&(_, d)| d <= tolerance)
                    .min_by(|x, y| x.1.total_cmp(&y.1));
                let Some((k, _)) = next else { break };
                let s = segments.swap_remove(k);
                let far = if (s.a - end).norm() <= (s.b - end).norm() {
                    s.b
                } else {
                    s.a
                };
                ring.push(far);
            }
            rings.push(ring);
        }
        rings
    }
}
