//! The barrier rows of agent i's QP, each a half-plane aᵀuᵢ ≤ b in the
//! agent's own velocity (paper, Section III; docs/design.md §3).
//!
//! | row | barrier h | row |
//! |---|---|---|
//! | connectivity, edge (i,j) required | h = Δ² − ‖xᵢ−xⱼ‖² | 2(xᵢ−xⱼ)ᵀuᵢ ≤ ᾱ(h)/2 |
//! | collision, any neighbour j | h = ‖xᵢ−xⱼ‖² − Dₐ² | −2(xᵢ−xⱼ)ᵀuᵢ ≤ α(h)/2 |
//! | ellipse obstacle (paper) | h = (x−o)ᵀP(x−o) − 1 | −2(x−o)ᵀPuᵢ ≤ α(h) |
//! | wall segment / polygon edge | h = d(x,S)² − r² | −2(x−c)ᵀuᵢ ≤ α(h), c closest point |
//! | line of sight, edge (i,j) required, wall end w | h = σ·s(w) − m | −σ∇ᵢsᵀuᵢ ≤ α(h)/2 ([`sight_row`]) |
//! | input bound ‖uᵢ‖ ≤ u_max | regular polygon inscribed in the disc | nₖᵀuᵢ ≤ u_max cos(π/m) |
//!
//! The pairwise rows are the distributed form of the paper: each of the two
//! agents takes half of the class-𝒦 term, so if both satisfy their row the
//! pair satisfies ḣ ≥ −ᾱ(h) (connectivity; the finite-time condition) or
//! ḣ ≥ −α(h) (collision). Obstacles do not move, so the agent takes the
//! whole term.

use crate::class_k::{ClassK, FiniteTimeAlpha};
use mission_kit::geometry::cross;
use mission_kit::{AgentId, Ellipse, Polygon, Segment, Vec2};
use serde::{Deserialize, Serialize};

/// A half-plane aᵀu ≤ b in the 2-D velocity space.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HalfPlane {
    pub a: Vec2,
    pub b: f64,
}

impl HalfPlane {
    pub fn new(a: Vec2, b: f64) -> Self {
        HalfPlane { a, b }
    }

    /// aᵀu − b: positive when `u` violates the row.
    pub fn violation(&self, u: Vec2) -> f64 {
        self.a.dot(&u) - self.b
    }
}

/// Where a row comes from; connectivity rows are the only soft ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RowKind {
    /// Keep or build the required edge to `peer` (FCBF, ᾱ(h)/2).
    Connectivity { peer: AgentId },
    /// Keep at least Dₐ from `peer`.
    Collision { peer: AgentId },
    /// Stay out of ellipse number `index` of the map.
    Ellipse { index: usize },
    /// Stay `r` away from wall segment number `index` of the map.
    Wall { index: usize },
    /// Keep number `index` of the running stage (Section V-B): stay in
    /// range of a point (FCBF with the full ᾱ, soft like connectivity) …
    Near { index: usize },
    /// … or off an area (FCBF on the signed distance, hard like walls).
    Away { index: usize },
    /// Keep the required edge to `peer` clear of the end of wall `wall`
    /// (walls block the radio).
    Sight { peer: AgentId, wall: usize },
    /// One side of the input-bound polygon.
    InputBound,
}

impl RowKind {
    /// Soft rows may be relaxed with a penalised slack when the QP is
    /// infeasible; all others are hard.
    pub fn is_soft(&self) -> bool {
        matches!(
            self,
            RowKind::Connectivity { .. } | RowKind::Near { .. } | RowKind::Sight { .. }
        )
    }
}

/// One row of agent i's QP, with the barrier value it came from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub plane: HalfPlane,
    pub kind: RowKind,
    /// The barrier value h at the current state (0 for input-bound rows).
    pub h: f64,
}

/// Every tunable of the barrier rows. Units: metres, seconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BarrierParams {
    /// Δ: the communication range a required edge must stay within.
    pub delta: f64,
    /// ᾱ of the connectivity rows: γ and ρ.
    pub connectivity: FiniteTimeAlpha,
    /// Dₐ: the minimum centre-to-centre distance between robots.
    pub safety_distance: f64,
    /// α of the collision rows.
    pub collision: ClassK,
    /// α of the obstacle and wall rows.
    pub obstacle: ClassK,
    /// r: the clearance kept from walls (robot radius plus margin).
    pub wall_clearance: f64,
    /// Obstacles and walls farther than this are left out of the QP.
    pub obstacle_horizon: f64,
    /// u_max (m/s), or `None` for no input bound.
    pub u_max: Option<f64>,
    /// Number of sides of the input-bound polygon (≥ 3).
    pub input_polygon_sides: usize,
}

impl Default for BarrierParams {
    /// Robotarium-like numbers: Δ = 0.5 m, Dₐ = 0.17 m, u_max = 0.2 m/s.
    fn default() -> Self {
        BarrierParams {
            delta: 0.5,
            connectivity: FiniteTimeAlpha {
                gamma: 1.0,
                rho: 0.5,
            },
            safety_distance: 0.17,
            collision: ClassK::Linear { gamma: 10.0 },
            obstacle: ClassK::Linear { gamma: 10.0 },
            wall_clearance: 0.1,
            obstacle_horizon: 1.0,
            u_max: Some(0.2),
            input_polygon_sides: 8,
        }
    }
}

/// Connectivity row of agent i for required edge (i, j):
/// h = Δ² − ‖xᵢ−xⱼ‖², 2(xᵢ−xⱼ)ᵀuᵢ ≤ ᾱ(h)/2.
pub fn connectivity_row(
    xi: Vec2,
    xj: Vec2,
    peer: AgentId,
    delta: f64,
    alpha: &FiniteTimeAlpha,
) -> Row {
    let e = xi - xj;
    let h = delta * delta - e.norm_squared();
    Row {
        plane: HalfPlane::new(2.0 * e, alpha.eval(h) / 2.0),
        kind: RowKind::Connectivity { peer },
        h,
    }
}

/// How far an end of a wall is kept off the line of a required edge (m).
pub const SIGHT_MARGIN: f64 = 0.02;

/// Line-of-sight rows of agent i for required edge (i, j): walls block
/// the radio, so an edge within Δ is cut when the segment xᵢxⱼ crosses a
/// wall. Robots never cross a wall (its rows keep them `r` off it), so
/// the segment can come to cross one only by sweeping over one of its
/// ends w. For each end w of each wall whose foot on the segment lies
/// strictly between the robots and within `horizon` of it, with s(w) =
/// cross(xⱼ − xᵢ, w − xᵢ)/‖xⱼ − xᵢ‖ the signed distance of w from the
/// edge's line and σ the side w must stay on (its own side, the sign of
/// s(w); if the wall cuts the edge now, the side of its other end w′),
/// the barrier
///
/// ```text
/// h = σ·s(w) − m,   −σ·∇ₓᵢs(w)ᵀuᵢ ≤ ᾱ(h)/2
/// ```
///
/// keeps w off the edge. Agent j's row is the same barrier (s changes
/// sign with the edge's direction, and so does σ), so each takes half as
/// the connectivity rows do, with their finite-time ᾱ: an edge already
/// cut (w on the far side, h < −m) is driven back into sight in finite
/// time, and a linear α's demand at h < 0 would exceed the input bound
/// for a robot with little leverage on s (w near its peer's end). Soft,
/// like the connectivity
/// rows whose guarantee it completes (docs/design.md, "Where the code
/// differs": the paper's radio is a disc).
pub fn sight_rows(
    xi: Vec2,
    xj: Vec2,
    peer: AgentId,
    walls: &[Segment],
    horizon: f64,
    alpha: &FiniteTimeAlpha,
) -> Vec<Row> {
    let d = xj - xi;
    let len = d.norm();
    if len.is_nan() || len <= 1e-9 {
        return Vec::new();
    }
    let edge = Segment::new(xi, xj);
    let side = |p: Vec2| cross(d, p - xi) / len;
    let mut rows: Vec<Row> = Vec::new();
    let mut seen: Vec<Vec2> = Vec::new();
    let ends = (walls.iter().enumerate()).flat_map(|(index, w)| [(index, w.a), (index, w.b)]);
    for (index, w) in ends {
        let t = (w - xi).dot(&d) / (len * len);
        let s = side(w);
        if !(t > 0.0 && t < 1.0) || s.abs() > horizon || seen.contains(&w) {
            continue;
        }
        seen.push(w);
        // Every wall that ends at w: one that cuts the edge now gives the
        // side to bring w back to (its body's); else w keeps its own. A
        // corner is one point with one row, whichever of its walls is
        // listed first.
        let mut cut_side = None;
        let mut off_line = false;
        for wall in walls.iter().filter(|v| v.a == w || v.b == w) {
            let other = if wall.a == w { wall.b } else { wall.a };
            off_line |= s.abs() >= 1e-12 || side(other).abs() >= 1e-12;
            if cut_side.is_none() && edge.intersects(wall) && side(other) != 0.0 {
                cut_side = Some(side(other).signum());
            }
        }
        if !off_line {
            // Walls along the edge's line hide nothing off it.
            continue;
        }
        let sigma = match cut_side {
            Some(sigma) => sigma,
            None if s != 0.0 => s.signum(),
            None => continue,
        };
        // ∇ₓᵢ of cross(xⱼ − xᵢ, w − xᵢ) is (rᵧ, −rₓ) with r = xⱼ − w; of
        // 1/‖d‖, d/‖d‖³.
        let r = xj - w;
        let grad = Vec2::new(r.y, -r.x) / len + cross(d, w - xi) * d / (len * len * len);
        let h = sigma * s - SIGHT_MARGIN;
        rows.push(Row {
            plane: HalfPlane::new(-sigma * grad, alpha.eval(h) / 2.0),
            kind: RowKind::Sight { peer, wall: index },
            h,
        });
    }
    rows
}

/// Row of a keep-near (Section V-B: agent i stays within `range` of the
/// fixed point p, e.g. a base operator's radio): h = range² − ‖xᵢ − p‖²,
/// 2(xᵢ − p)ᵀuᵢ ≤ ᾱ(h). The full ᾱ, where an edge row takes ᾱ/2: a point
/// does not move, so this robot alone makes ḣ ≥ −ᾱ(h) hold, and from
/// h₀ < 0 it is in range within T = |h₀|^(1−ρ)/(γ(1−ρ)) (the bound of the
/// paper's theorem, not 2T).
pub fn near_row(x: Vec2, point: Vec2, index: usize, range: f64, alpha: &FiniteTimeAlpha) -> Row {
    let e = x - point;
    let h = range * range - e.norm_squared();
    Row {
        plane: HalfPlane::new(2.0 * e, alpha.eval(h)),
        kind: RowKind::Near { index },
        h,
    }
}

/// Rows of a keep-away (Section V-B: stay `distance` off an unsafe area)
/// as a finite-time barrier on the signed distance s(x) to the area's
/// boundary (positive outside): h = s(x) − distance, −∇sᵀu ≤ ᾱ(h), ∇s the
/// unit vector away from the closest boundary point. Outside the area,
/// one row per edge within `horizon` of it (as wall rows: right at
/// concave corners); inside, one row on the nearest edge, which drives the
/// robot out and `distance` beyond within T = |h₀|^(1−ρ)/(γ(1−ρ)), h₀ =
/// −(depth + distance). The unit gradient keeps the row feasible up to the
/// edge (a squared distance's gradient vanishes there).
pub fn away_rows(
    x: Vec2,
    area: &Polygon,
    index: usize,
    distance: f64,
    horizon: f64,
    alpha: &FiniteTimeAlpha,
) -> Vec<Row> {
    let row = |c: Vec2, sign: f64| {
        let d = (x - c).norm();
        if d.is_nan() || d <= 1e-12 {
            return None;
        }
        let grad = sign * (x - c) / d;
        let h = sign * d - distance;
        Some(Row {
            plane: HalfPlane::new(-grad, alpha.eval(h)),
            kind: RowKind::Away { index },
            h,
        })
    };
    if area.contains(x) {
        let nearest = (area.edges())
            .map(|e| e.closest_point(x))
            .min_by(|a, b| (x - a).norm().total_cmp(&(x - b).norm()));
        nearest.and_then(|c| row(c, -1.0)).into_iter().collect()
    } else {
        (area.edges())
            .filter(|e| e.distance(x) <= horizon + distance)
            .filter_map(|e| row(e.closest_point(x), 1.0))
            .collect()
    }
}

/// Collision row of agent i against neighbour j:
/// h = ‖xᵢ−xⱼ‖² − Dₐ², −2(xᵢ−xⱼ)ᵀuᵢ ≤ α(h)/2.
pub fn collision_row(xi: Vec2, xj: Vec2, peer: AgentId, d_a: f64, alpha: &ClassK) -> Row {
    let e = xi - xj;
    let h = e.norm_squared() - d_a * d_a;
    Row {
        plane: HalfPlane::new(-2.0 * e, alpha.eval(h) / 2.0),
        kind: RowKind::Collision { peer },
        h,
    }
}

/// Ellipse obstacle row (the paper's obstacle barrier):
/// h = (x−o)ᵀP(x−o) − 1, ∇h = 2P(x−o), row −∇hᵀu ≤ α(h).
pub fn ellipse_row(x: Vec2, ellipse: &Ellipse, index: usize, alpha: &ClassK) -> Row {
    let d = x - ellipse.center;
    let pd = ellipse.shape * d;
    let h = d.dot(&pd) - 1.0;
    Row {
        plane: HalfPlane::new(-2.0 * pd, alpha.eval(h)),
        kind: RowKind::Ellipse { index },
        h,
    }
}

/// Wall row: h = d(x, S)² − r² with the gradient 2(x − c) taken at the
/// closest point c of the segment; row −2(x−c)ᵀu ≤ α(h). A polygon is its
/// edges, one row each, which stays correct at the concave corners of
/// non-convex buildings where a single closest-point row would not.
pub fn wall_row(x: Vec2, wall: &Segment, index: usize, clearance: f64, alpha: &ClassK) -> Row {
    let c = wall.closest_point(x);
    let d = x - c;
    let h = d.norm_squared() - clearance * clearance;
    Row {
        plane: HalfPlane::new(-2.0 * d, alpha.eval(h)),
        kind: RowKind::Wall { index },
        h,
    }
}

/// The input bound ‖u‖ ≤ u_max as a regular `sides`-gon inscribed in the
/// disc: nₖᵀu ≤ u_max·cos(π/sides). Inscribed, so every feasible u has
/// ‖u‖ ≤ u_max; the polygon loses at most 1 − cos(π/sides) of the speed
/// (7.6 % for an octagon).
pub fn input_bound_rows(u_max: f64, sides: usize) -> impl Iterator<Item = Row> {
    let sides = sides.max(3);
    let apothem = u_max * (std::f64::consts::PI / sides as f64).cos();
    (0..sides).map(move |k| {
        let theta = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / sides as f64;
        Row {
            plane: HalfPlane::new(Vec2::new(theta.cos(), theta.sin()), apothem),
            kind: RowKind::InputBound,
            h: 0.0,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The connectivity row by hand, at ρ = 0.25 (where ρ and 1 − ρ
    /// differ): Δ = 0.6, γ = 0.5, xᵢ = (0, 0).
    /// - xⱼ = (0.7, 0): h = 0.36 − 0.49 = −0.13, ᾱ(h) = −0.5·0.13^0.25 =
    ///   −0.5·0.600462428… = −0.300231214…; the row is
    ///   2(xᵢ − xⱼ)ᵀu = (−1.4, 0)ᵀu ≤ ᾱ/2 = −0.150115607…: each end takes
    ///   half, so together they give ḣ ≥ −ᾱ(h).
    /// - xⱼ = (0.5, 0): h = 0.11, ᾱ/2 = 0.25·0.11^0.25 = 0.143975362….
    /// - the theorem's T from h₀ = −0.13: 0.13^0.75/(0.5·0.75) =
    ///   0.577332819… (with ρ and 1 − ρ swapped it would be 4.80).
    #[test]
    fn the_connectivity_row_and_its_bound_by_hand_at_rho_one_quarter() {
        let alpha = FiniteTimeAlpha::new(0.5, 0.25).unwrap();
        let x = Vec2::zeros();
        let out = connectivity_row(x, Vec2::new(0.7, 0.0), AgentId(2), 0.6, &alpha);
        assert!((out.plane.a - Vec2::new(-1.4, 0.0)).norm() < 1e-15);
        assert!((out.h - -0.13).abs() < 1e-15);
        assert!(
            (out.plane.b - -0.150_115_607_022_221_1).abs() < 1e-15,
            "{}",
            out.plane.b
        );
        let inside = connectivity_row(x, Vec2::new(0.5, 0.0), AgentId(2), 0.6, &alpha);
        assert!((inside.plane.b - 0.143_975_362_266_331).abs() < 1e-15);
        assert!((alpha.time_bound(-0.13) - 0.577_332_819_590_421_8).abs() < 1e-12);
        assert_eq!(alpha.time_bound(0.01), 0.0);
    }

    /// The ellipse row against its barrier h(x) = (x − o)ᵀP(x − o) − 1: the
    /// row's normal is −∇h (central differences), its bound α(h).
    #[test]
    fn the_ellipse_row_is_its_barrier_s_gradient() {
        // A rotated ellipse: P = [[4, 1], [1, 25]] (positive definite).
        let mut e = Ellipse::axis_aligned(Vec2::new(0.3, -0.2), 0.5, 0.2);
        e.shape[(0, 1)] = 1.0;
        e.shape[(1, 0)] = 1.0;
        let h = |x: Vec2| {
            let d = x - e.center;
            d.dot(&(e.shape * d)) - 1.0
        };
        let k = ClassK::Linear { gamma: 3.0 };
        for x in [
            Vec2::new(1.2, 0.4),
            Vec2::new(-0.5, -0.9),
            Vec2::new(0.3, 0.1),
        ] {
            let row = ellipse_row(x, &e, 0, &k);
            let eps = 1e-6;
            let grad = Vec2::new(
                (h(x + Vec2::new(eps, 0.0)) - h(x - Vec2::new(eps, 0.0))) / (2.0 * eps),
                (h(x + Vec2::new(0.0, eps)) - h(x - Vec2::new(0.0, eps))) / (2.0 * eps),
            );
            assert!(
                (row.plane.a + grad).norm() < 1e-8,
                "{:?} vs {grad:?}",
                row.plane.a
            );
            assert!((row.h - h(x)).abs() < 1e-14);
            assert!((row.plane.b - 3.0 * h(x)).abs() < 1e-14);
        }
    }

    #[test]
    fn broken_edge_forces_approach_and_kept_edge_allows_drift() {
        let alpha = FiniteTimeAlpha::new(1.0, 0.5).unwrap();
        // Broken: ‖e‖ = 1 > Δ = 0.5, h < 0, the row forces eᵀu < 0.
        let r = connectivity_row(Vec2::new(1.0, 0.0), Vec2::zeros(), AgentId(2), 0.5, &alpha);
        assert!(r.h < 0.0 && r.plane.b < 0.0);
        assert!(r.plane.violation(Vec2::zeros()) > 0.0);
        assert!(r.plane.violation(Vec2::new(-1.0, 0.0)) <= 0.0);
        // Kept: u = 0 satisfies it.
        let r = connectivity_row(Vec2::new(0.3, 0.0), Vec2::zeros(), AgentId(2), 0.5, &alpha);
        assert!(r.h > 0.0 && r.plane.violation(Vec2::zeros()) < 0.0);
    }

    #[test]
    fn collision_row_blocks_closing_in() {
        let k = ClassK::Linear { gamma: 1.0 };
        let r = collision_row(Vec2::new(0.2, 0.0), Vec2::zeros(), AgentId(2), 0.17, &k);
        // Moving straight at the neighbour fast violates; moving away is fine.
        assert!(r.plane.violation(Vec2::new(-1.0, 0.0)) > 0.0);
        assert!(r.plane.violation(Vec2::new(1.0, 0.0)) < 0.0);
    }

    #[test]
    fn input_polygon_is_inscribed() {
        let rows: Vec<Row> = input_bound_rows(0.2, 8).collect();
        assert_eq!(rows.len(), 8);
        for k in 0..360 {
            let t = (k as f64).to_radians();
            let u = Vec2::new(t.cos(), t.sin()) * 0.2;
            // Points on the circle are outside or on the polygon.
            assert!(rows.iter().any(|r| r.plane.violation(u) >= -1e-12));
            // Points at the apothem are inside.
            let v = u * (std::f64::consts::PI / 8.0).cos() * 0.999;
            assert!(rows.iter().all(|r| r.plane.violation(v) <= 0.0));
        }
    }

    #[test]
    fn wall_and_ellipse_rows_push_away() {
        let k = ClassK::Linear { gamma: 1.0 };
        let wall = Segment::new(Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0));
        let r = wall_row(Vec2::new(0.15, 0.0), &wall, 0, 0.1, &k);
        assert!(r.h > 0.0);
        assert!(r.plane.violation(Vec2::new(-1.0, 0.0)) > 0.0);
        let e = Ellipse::disc(Vec2::zeros(), 0.5);
        let r = ellipse_row(Vec2::new(0.6, 0.0), &e, 0, &k);
        assert!(r.h > 0.0 && r.plane.violation(Vec2::new(-1.0, 0.0)) > 0.0);
    }

    /// The connectivity rows' ᾱ the line-of-sight tests use.
    const SIGHT_TEST_ALPHA: FiniteTimeAlpha = FiniteTimeAlpha {
        gamma: 0.5,
        rho: 0.5,
    };

    /// s(w) of the edge from xᵢ to xⱼ, as [`sight_rows`] defines it.
    fn signed(xi: Vec2, xj: Vec2, w: Vec2) -> f64 {
        cross(xj - xi, w - xi) / (xj - xi).norm()
    }

    #[test]
    fn a_sight_row_is_the_barrier_on_the_wall_ends_side() {
        let alpha = SIGHT_TEST_ALPHA;
        // A wall hanging down to w = (0, 0.1) over an edge below it.
        let walls = [Segment::new(Vec2::new(0.0, 1.0), Vec2::new(0.0, 0.1))];
        let (xi, xj) = (Vec2::new(-0.2, 0.0), Vec2::new(0.25, 0.05));
        let rows: Vec<Row> = sight_rows(xi, xj, AgentId(2), &walls, 0.15, &alpha);
        assert_eq!(rows.len(), 1, "{rows:?}");
        let row = rows[0];
        assert_eq!(
            row.kind,
            RowKind::Sight {
                peer: AgentId(2),
                wall: 0
            }
        );
        let w = Vec2::new(0.0, 0.1);
        let s = signed(xi, xj, w);
        assert!(s > 0.0 && (row.h - (s - SIGHT_MARGIN)).abs() < 1e-12);
        // The row's normal is −σ∇ₓᵢ s: against a finite difference.
        let eps = 1e-7;
        for dir in [Vec2::x(), Vec2::y()] {
            let ds = (signed(xi + eps * dir, xj, w) - signed(xi - eps * dir, xj, w)) / (2.0 * eps);
            assert!((-row.plane.a.dot(&dir) - ds).abs() < 1e-6, "{dir:?}: {ds}");
        }
        assert!((row.plane.b - alpha.eval(row.h) / 2.0).abs() < 1e-12);
        // Agent j's row is the same barrier.
        let theirs = sight_rows(xj, xi, AgentId(1), &walls, 0.15, &alpha);
        assert_eq!(theirs.len(), 1);
        assert!((theirs[0].h - row.h).abs() < 1e-12);
        // Moving i up (the segment towards w) is what the row limits.
        assert!(row.plane.a.y > 0.0);
    }

    #[test]
    fn sight_rows_only_for_wall_ends_over_the_segment_and_a_cut_edge_is_pulled_back() {
        let alpha = SIGHT_TEST_ALPHA;
        let walls = [Segment::new(Vec2::new(0.0, 1.0), Vec2::new(0.0, 0.1))];
        // Beyond the ends of the segment, or farther than the horizon: none.
        let none = |xi: Vec2, xj: Vec2| sight_rows(xi, xj, AgentId(2), &walls, 0.15, &alpha).len();
        assert_eq!(none(Vec2::new(0.1, 0.0), Vec2::new(0.5, 0.0)), 0);
        assert_eq!(none(Vec2::new(-0.5, -0.2), Vec2::new(0.5, -0.2)), 0);
        // Cut: the segment passes above w, through the wall. σ is the
        // wall's other end's side, so h < 0 and the row pushes it down.
        let (xi, xj) = (Vec2::new(-0.2, 0.15), Vec2::new(0.2, 0.15));
        let rows = sight_rows(xi, xj, AgentId(2), &walls, 0.15, &alpha);
        assert_eq!(rows.len(), 1);
        assert!(rows[0].h < -SIGHT_MARGIN, "{:?}", rows[0]);
        assert!(
            rows[0].plane.b < 0.0,
            "u = 0 must violate the row: {:?}",
            rows[0]
        );
        // Down, under the wall's end, satisfies it; up does not.
        assert!(rows[0].plane.violation(Vec2::new(0.0, -1.0)) < 0.0);
        assert!(rows[0].plane.violation(Vec2::new(0.0, 1.0)) > 0.0);
        assert!(rows[0].kind.is_soft());
        // A wall along the edge's own line: no row.
        let along = [Segment::new(Vec2::new(0.0, 0.3), Vec2::new(0.0, 0.4))];
        let (xi, xj) = (Vec2::new(0.0, 0.0), Vec2::new(0.0, 0.7));
        assert!(sight_rows(xi, xj, AgentId(2), &along, 0.15, &alpha).is_empty());
    }

    #[test]
    fn a_corner_is_one_row_on_the_side_of_the_wall_that_cuts_the_edge() {
        // The east end of a slab, its corners (0.45, 0.45) and (0.45, 0.55)
        // each the end of two walls; the edge at x = 0.35 is cut by the
        // long walls. Both corners ask to go east, round the end (the east
        // wall alone would keep them west: it does not cut the edge).
        let alpha = SIGHT_TEST_ALPHA;
        let slab = Polygon::new(vec![
            Vec2::new(-0.75, 0.45),
            Vec2::new(0.45, 0.45),
            Vec2::new(0.45, 0.55),
            Vec2::new(-0.75, 0.55),
        ]);
        let walls: Vec<Segment> = slab.edges().collect();
        let (xi, xj) = (Vec2::new(0.35, 0.25), Vec2::new(0.35, 0.75));
        let rows = sight_rows(xi, xj, AgentId(2), &walls, 0.15, &alpha);
        assert_eq!(rows.len(), 2, "{rows:?}");
        for row in &rows {
            assert!(row.h < 0.0, "{row:?}");
            assert!(row.plane.violation(Vec2::new(1.0, 0.0)) < 0.0, "{row:?}");
            assert!(row.plane.violation(Vec2::zeros()) > 0.0, "{row:?}");
            assert!(row.plane.violation(Vec2::new(-1.0, 0.0)) > 0.0, "{row:?}");
        }
        // Round the end and in sight: the corners stay west of the edge.
        let (xi, xj) = (Vec2::new(0.5, 0.25), Vec2::new(0.5, 0.75));
        let rows = sight_rows(xi, xj, AgentId(2), &walls, 0.15, &alpha);
        assert_eq!(rows.len(), 2, "{rows:?}");
        for row in &rows {
            assert!((row.h - (0.05 - SIGHT_MARGIN)).abs() < 1e-12, "{row:?}");
            assert!(row.plane.violation(Vec2::zeros()) < 0.0, "{row:?}");
        }
    }
}
