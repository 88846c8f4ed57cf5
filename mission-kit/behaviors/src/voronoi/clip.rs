//! Half-planes and the clipping primitives the Voronoi cells are built from.
//!
//! Every clip here is of a *convex* subject (a triangle of the domain, a
//! piece already clipped, a segment) by a half-plane, so Sutherland–Hodgman
//! is exact: the result is again convex and no zero-area bridges can appear
//! (bridges only arise when the subject is non-convex; the domain's
//! non-convexity is carried by its triangulation instead, see
//! [`super::domain`]).

use mission_kit::geometry::{Segment, Vec2, cross};

/// The closed half-plane {p : n·(p − q) ≤ 0}, n a unit normal pointing out
/// of it and q a point on its boundary line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfPlane {
    pub normal: Vec2,
    pub point: Vec2,
}

/// Golden angle (rad): keys times it give well-spread, never-repeating
/// directions for the tie-break of coincident sites.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// The unit direction dₖ assigned to key k for the tie-break of coincident
/// sites (see [`HalfPlane::bisector`]).
fn tie_direction(key: u64) -> Vec2 {
    let theta = ((key % (1 << 40)) as f64 * GOLDEN_ANGLE).rem_euclid(std::f64::consts::TAU);
    Vec2::new(theta.cos(), theta.sin())
}

impl HalfPlane {
    /// n·(p − q): negative inside, zero on the line, positive outside.
    pub fn eval(&self, p: Vec2) -> f64 {
        self.normal.dot(&(p - self.point))
    }

    /// The points at least as close to site `xi` as to site `xj`:
    /// {p : ‖p − xᵢ‖ ≤ ‖p − xⱼ‖} = {p : (xⱼ − xᵢ)·(p − (xᵢ + xⱼ)/2) ≤ 0}.
    ///
    /// Coincident sites (xᵢ = xⱼ exactly) are split by symbolic
    /// perturbation: site k is read as xₖ + ε dₖ for an infinitesimal ε and
    /// a unit direction dₖ fixed by its key, which in the limit gives the
    /// half-plane through xᵢ with normal dⱼ − dᵢ. Every site then wins the
    /// cone of directions around the common point where its dₖ is the most
    /// aligned, a true partition. Returns `None` only when the keys are
    /// equal too (no way to tell the sites apart; the caller skips them).
    pub fn bisector(xi: Vec2, key_i: u64, xj: Vec2, key_j: u64) -> Option<HalfPlane> {
        let d = xj - xi;
        let len = d.x.hypot(d.y);
        if len > 0.0 && len.is_finite() {
            return Some(HalfPlane {
                normal: d / len,
                point: xi + d * 0.5,
            });
        }
        if key_i == key_j || !len.is_finite() {
            return None;
        }
        let n = tie_direction(key_j) - tie_direction(key_i);
        let l = n.x.hypot(n.y);
        (l > 0.0).then(|| HalfPlane {
            normal: n / l,
            point: xi,
        })
    }
}

/// Where segment a→b crosses the line of `h`, given ea = h(a), eb = h(b) of
/// opposite signs. The point is computed from the endpoint pair in a fixed
/// order so that the shared edge of two neighbouring pieces is cut at the
/// very same point whichever way each piece runs along it.
fn crossing(a: Vec2, ea: f64, b: Vec2, eb: f64) -> Vec2 {
    let (p, ep, q, eq) = if (a.x, a.y) <= (b.x, b.y) {
        (a, ea, b, eb)
    } else {
        (b, eb, a, ea)
    };
    let t = ep / (ep - eq);
    p + (q - p) * t
}

/// Sutherland–Hodgman step: the part of convex polygon `poly` inside `h`,
/// written to `out` (cleared first). Vertices on the line are kept.
pub fn clip_convex(poly: &[Vec2], h: &HalfPlane, out: &mut Vec<Vec2>) {
    out.clear();
    let n = poly.len();
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let (ea, eb) = (h.eval(a), h.eval(b));
        if ea <= 0.0 {
            out.push(a);
        }
        if (ea < 0.0 && eb > 0.0) || (ea > 0.0 && eb < 0.0) {
            out.push(crossing(a, ea, b, eb));
        }
    }
    if out.len() < 3 {
        out.clear();
    }
}

/// The part of convex polygon `poly` inside every half-plane of `planes`;
/// empty if nothing (of positive extent) is left.
pub fn clip_convex_all(poly: &[Vec2], planes: &[HalfPlane]) -> Vec<Vec2> {
    let mut cur = poly.to_vec();
    let mut next = Vec::with_capacity(poly.len() + 4);
    for h in planes {
        let mut inside = true;
        let mut outside = true;
        for &p in &cur {
            let e = h.eval(p);
            inside &= e <= 0.0;
            outside &= e >= 0.0;
        }
        if inside {
            continue;
        }
        if outside {
            return Vec::new();
        }
        clip_convex(&cur, h, &mut next);
        std::mem::swap(&mut cur, &mut next);
        if cur.is_empty() {
            return cur;
        }
    }
    cur
}

/// Cyrus–Beck: the parameter interval [t₀, t₁] ⊆ [0, 1] of a + t(b − a)
/// inside every half-plane, or `None` if it is empty or a single point.
pub fn clip_segment(a: Vec2, b: Vec2, planes: &[HalfPlane]) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for h in planes {
        let (ea, eb) = (h.eval(a), h.eval(b));
        if ea > 0.0 && eb > 0.0 {
            return None;
        }
        if ea > 0.0 {
            t0 = t0.max(ea / (ea - eb));
        } else if eb > 0.0 {
            t1 = t1.min(ea / (ea - eb));
        }
        if t0 >= t1 {
            return None;
        }
    }
    Some((t0, t1))
}

/// Twice the signed area of the polygon (shoelace); positive if CCW.
pub fn twice_signed_area(poly: &[Vec2]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| cross(poly[i], poly[(i + 1) % n])).sum()
}

/// Area of the intersection of two convex polygons (either orientation).
pub fn convex_intersection_area(p: &[Vec2], q: &[Vec2]) -> f64 {
    let s = twice_signed_area(q).signum();
    let planes: Vec<HalfPlane> = (0..q.len())
        .filter_map(|i| {
            let (a, b) = (q[i], q[(i + 1) % q.len()]);
            let d = b - a;
            let len = d.norm();
            // Outward normal of edge a→b of a CCW polygon is (d.y, −d.x).
            (len > 0.0).then(|| HalfPlane {
                normal: Vec2::new(d.y, -d.x) * (s / len),
                point: a,
            })
        })
        .collect();
    twice_signed_area(&clip_convex_all(p, &planes)).abs() / 2.0
}

/// The pieces of segment `s` inside the region `inside`, found by cutting
/// `s` at its crossings with `edges` and keeping the sub-segments whose
/// midpoints are inside.
pub fn segment_pieces(
    s: Segment,
    edges: impl Iterator<Item = Segment>,
    inside: impl Fn(Vec2) -> bool,
) -> Vec<Segment> {
    let d = s.b - s.a;
    let mut ts = vec![0.0, 1.0];
    for e in edges {
        let f = e.b - e.a;
        let den = cross(d, f);
        if den == 0.0 {
            continue;
        }
        let w = e.a - s.a;
        let t = cross(w, f) / den;
        let u = cross(w, d) / den;
        if (0.0..=1.0).contains(&u) && t > 0.0 && t < 1.0 {
            ts.push(t);
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.windows(2)
        .filter(|w| w[1] > w[0] && inside(s.a + d * ((w[0] + w[1]) / 2.0)))
        .map(|w| Segment::new(s.a + d * w[0], s.a + d * w[1]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Vec2> {
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ]
    }

    #[test]
    fn bisector_keeps_the_near_side() {
        let h = HalfPlane::bisector(Vec2::new(0.0, 0.0), 0, Vec2::new(2.0, 0.0), 1).unwrap();
        assert!(h.eval(Vec2::new(0.5, 3.0)) < 0.0);
        assert!(h.eval(Vec2::new(1.5, -3.0)) > 0.0);
        assert_eq!(h.eval(Vec2::new(1.0, 7.0)), 0.0);
    }

    #[test]
    fn coincident_sites_split_by_key_into_opposite_half_planes() {
        let x = Vec2::new(0.3, 0.4);
        let a = HalfPlane::bisector(x, 3, x, 8).unwrap();
        let b = HalfPlane::bisector(x, 8, x, 3).unwrap();
        assert!((a.normal + b.normal).norm() < 1e-15);
        assert_eq!(a.point, x);
        assert!(HalfPlane::bisector(x, 3, x, 3).is_none());
    }

    #[test]
    fn clipping_a_square_in_half() {
        let h = HalfPlane {
            normal: Vec2::new(1.0, 0.0),
            point: Vec2::new(0.25, 0.0),
        };
        let c = clip_convex_all(&square(), &[h]);
        assert!((twice_signed_area(&c) / 2.0 - 0.25).abs() < 1e-15);
        assert!(c.iter().all(|p| p.x <= 0.25));
        let far = HalfPlane {
            normal: Vec2::new(1.0, 0.0),
            point: Vec2::new(-1.0, 0.0),
        };
        assert!(clip_convex_all(&square(), &[far]).is_empty());
    }

    #[test]
    fn intersection_area_of_shifted_squares() {
        let q: Vec<Vec2> = square().iter().map(|p| p + Vec2::new(0.5, 0.25)).collect();
        assert!((convex_intersection_area(&square(), &q) - 0.375).abs() < 1e-15);
        let mut cw = square();
        cw.reverse();
        assert!((convex_intersection_area(&q, &cw) - 0.375).abs() < 1e-15);
    }

    #[test]
    fn segment_clipped_by_half_planes_and_by_a_region() {
        let h = HalfPlane {
            normal: Vec2::new(1.0, 0.0),
            point: Vec2::new(0.5, 0.0),
        };
        let (t0, t1) = clip_segment(Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0), &[h]).unwrap();
        assert_eq!((t0, t1), (0.0, 0.25));
        let sq = mission_kit::geometry::Polygon::new(square());
        let s = Segment::new(Vec2::new(-1.0, 0.5), Vec2::new(3.0, 0.5));
        let parts = segment_pieces(s, sq.edges(), |p| sq.contains(p));
        assert_eq!(parts.len(), 1);
        assert!((parts[0].a - Vec2::new(0.0, 0.5)).norm() < 1e-15);
        assert!((parts[0].b - Vec2::new(1.0, 0.5)).norm() < 1e-15);
    }
}
