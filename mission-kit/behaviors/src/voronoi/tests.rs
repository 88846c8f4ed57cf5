//! Partition tests on convex and non-convex domains: one cell per robot,
//! areas add up, cells are disjoint and cover the domain, every cell point
//! is nearest its own robot; plus the edge cases of the module docs.

use super::clip::convex_intersection_area;
use super::*;
use crate::testkit::TestRng;
use mission_kit::geometry::{Polygon, Vec2};
use proptest::prelude::*;

/// The behaviors' seeded test source, plus points in a domain.
pub(super) struct Rng(TestRng);

impl Rng {
    pub(super) fn new(seed: u64) -> Self {
        Rng(TestRng::new(seed))
    }
    pub(super) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform(lo, hi)
    }
    /// A point uniform in the domain (rejection from its bounding box).
    pub(super) fn in_domain(&mut self, d: &Domain) -> Vec2 {
        let (min, max) = d.bounds();
        loop {
            let p = Vec2::new(self.uniform(min.x, max.x), self.uniform(min.y, max.y));
            if d.contains(p) {
                return p;
            }
        }
    }
}

fn poly(pts: &[(f64, f64)]) -> Polygon {
    Polygon::new(pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect())
}

pub(super) fn square() -> Domain {
    Domain::polygon(poly(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)])).unwrap()
}

pub(super) fn l_shape() -> Domain {
    Domain::polygon(poly(&[
        (0.0, 0.0),
        (4.0, 0.0),
        (4.0, 1.5),
        (1.5, 1.5),
        (1.5, 4.0),
        (0.0, 4.0),
    ]))
    .unwrap()
}

pub(super) fn u_shape() -> Domain {
    Domain::polygon(poly(&[
        (0.0, 0.0),
        (5.0, 0.0),
        (5.0, 4.0),
        (3.5, 4.0),
        (3.5, 1.2),
        (1.5, 1.2),
        (1.5, 4.0),
        (0.0, 4.0),
    ]))
    .unwrap()
}

/// A 12 m × 8 m building: a corridor wall along y = 4 with a doorway, room
/// walls as thin (10 cm) hole polygons (a ⊥-shaped and a cross-shaped
/// wall, a free-standing wall) leaving doorways, and a pillar.
pub(super) fn building() -> Domain {
    let outer = Polygon::rectangle(Vec2::new(0.0, 0.0), Vec2::new(12.0, 8.0));
    let west = poly(&[
        (0.6, 3.95),
        (5.0, 3.95),
        (5.0, 4.05),
        (3.05, 4.05),
        (3.05, 7.4),
        (2.95, 7.4),
        (2.95, 4.05),
        (0.6, 4.05),
    ]);
    let east = poly(&[
        (6.0, 3.95),
        (8.95, 3.95),
        (8.95, 0.6),
        (9.05, 0.6),
        (9.05, 3.95),
        (11.4, 3.95),
        (11.4, 4.05),
        (9.05, 4.05),
        (9.05, 7.4),
        (8.95, 7.4),
        (8.95, 4.05),
        (6.0, 4.05),
    ]);
    let south = Polygon::rectangle(Vec2::new(4.45, 0.6), Vec2::new(4.55, 3.4));
    let pillar = Polygon::rectangle(Vec2::new(5.5, 5.5), Vec2::new(6.5, 6.3));
    Domain::new(outer, vec![west, east, south, pillar]).unwrap()
}

pub(super) fn all_domains() -> Vec<(&'static str, Domain)> {
    vec![
        ("square", square()),
        ("L", l_shape()),
        ("U", u_shape()),
        ("building", building()),
    ]
}

fn in_convex(poly: &Polygon, p: Vec2, tol: f64) -> bool {
    poly.edges()
        .all(|e| mission_kit::geometry::cross(e.b - e.a, p - e.a) >= -tol * (e.b - e.a).norm())
}

fn bbox(p: &Polygon) -> (Vec2, Vec2) {
    p.vertices
        .iter()
        .fold((p.vertices[0], p.vertices[0]), |(lo, hi), v| {
            (lo.inf(v), hi.sup(v))
        })
}

fn boxes_overlap(a: (Vec2, Vec2), b: (Vec2, Vec2)) -> bool {
    a.0.x < b.1.x && b.0.x < a.1.x && a.0.y < b.1.y && b.0.y < a.1.y
}

/// Checks every partition property; returns |Σ areas − area(Q)|.
pub(super) fn check_partition(d: &Domain, sites: &[Vec2], cells: &[Cell], rng: &mut Rng) -> f64 {
    assert_eq!(cells.len(), sites.len(), "one cell per robot");
    let total: f64 = cells.iter().map(Cell::area).sum();
    let area_err = (total - d.area()).abs();
    assert!(
        area_err <= 1e-9,
        "areas add to {total}, domain {}",
        d.area()
    );
    let finite: Vec<Vec2> = sites
        .iter()
        .copied()
        .filter(|s| s.x.is_finite() && s.y.is_finite())
        .collect();
    // Every cell point is at least as near its own robot as any other.
    for c in cells {
        assert!(c.area() >= 0.0 && c.area().is_finite());
        for piece in &c.pieces {
            let v = &piece.vertices;
            let centre = v.iter().sum::<Vec2>() / v.len() as f64;
            assert!(
                d.contains(centre) || d.boundary().any(|e| e.distance(centre) < 1e-9),
                "piece outside the domain"
            );
            for _ in 0..4 {
                let k = 1 + (rng.uniform(0.0, (v.len() - 2) as f64) as usize).min(v.len() - 3);
                let (r1, r2) = (rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0));
                let (a, b) = if r1 + r2 > 1.0 {
                    (1.0 - r1, 1.0 - r2)
                } else {
                    (r1, r2)
                };
                let p = v[0] + (v[k] - v[0]) * a + (v[k + 1] - v[0]) * b;
                let mine = (p - c.site.position).norm();
                for s in &finite {
                    assert!(
                        mine <= (p - s).norm() + 1e-9,
                        "{p} nearer {s} than {}",
                        c.site.position
                    );
                }
            }
        }
    }
    // Each domain point (away from ties) lies in exactly one cell: its owner's.
    if !finite.is_empty() {
        for _ in 0..150 {
            let p = rng.in_domain(d);
            let mut dist: Vec<(f64, usize)> = sites
                .iter()
                .enumerate()
                .filter(|(_, s)| s.x.is_finite() && s.y.is_finite())
                .map(|(i, s)| ((p - s).norm(), i))
                .collect();
            dist.sort_by(|a, b| a.0.total_cmp(&b.0));
            if dist.len() > 1 && dist[1].0 - dist[0].0 < 1e-6 {
                continue;
            }
            let holders: Vec<usize> = (0..cells.len())
                .filter(|&i| cells[i].pieces.iter().any(|q| in_convex(q, p, 1e-12)))
                .collect();
            assert_eq!(holders, vec![dist[0].1], "point {p} held by {holders:?}");
        }
    }
    // Pairwise intersection areas vanish.
    let boxes: Vec<Vec<_>> = cells
        .iter()
        .map(|c| c.pieces.iter().map(bbox).collect())
        .collect();
    let mut overlap = 0.0;
    for i in 0..cells.len() {
        for j in (i + 1)..cells.len() {
            for (p, bp) in cells[i].pieces.iter().zip(&boxes[i]) {
                for (q, bq) in cells[j].pieces.iter().zip(&boxes[j]) {
                    if boxes_overlap(*bp, *bq) {
                        overlap += convex_intersection_area(&p.vertices, &q.vertices);
                    }
                }
            }
        }
    }
    assert!(overlap <= 1e-10, "cells overlap by {overlap} m²");
    area_err
}

#[test]
fn partitions_tile_every_domain_for_many_seeds() {
    let mut worst: f64 = 0.0;
    for (name, d) in all_domains() {
        for n in [1usize, 2, 3, 5, 8, 12] {
            for seed in 0..12 {
                let mut rng = Rng::new(seed * 1000 + n as u64);
                let sites: Vec<Vec2> = (0..n).map(|_| rng.in_domain(&d)).collect();
                let cells = partition(&d, &sites);
                let err = check_partition(&d, &sites, &cells, &mut rng);
                worst = worst.max(err);
                for c in &cells {
                    assert!(
                        !c.is_empty(),
                        "{name}: a robot inside the domain owns its spot"
                    );
                }
            }
        }
    }
}

#[test]
fn a_cell_split_across_the_arms_of_a_u_is_exact_and_drawn_without_a_bridge() {
    let d = u_shape();
    // Robot 0 sits in the notch (outside Q), robot 1 low in the base: the
    // bisector y = 1.6 gives robot 0 the top of both arms, two parts.
    let sites = [Vec2::new(2.5, 3.0), Vec2::new(2.5, 0.2)];
    let cells = partition(&d, &sites);
    check_partition(&d, &sites, &cells, &mut Rng::new(1));
    assert!((cells[0].area() - 7.2).abs() < 1e-12, "{}", cells[0].area());
    // Its centroid is in the notch, outside the domain: documented.
    let c = cells[0].centroid().unwrap();
    assert!((c - Vec2::new(2.5, 2.8)).norm() < 1e-12, "{c}");
    assert!(!d.contains(c));
    let boundary = cells[0].boundary(&d);
    let length: f64 = boundary.iter().map(|s| (s.b - s.a).norm()).sum();
    assert!((length - 15.6).abs() < 1e-9, "perimeter {length}");
    for s in &boundary {
        let m = (s.a + s.b) / 2.0;
        assert!(
            !(m.x > 1.5 + 1e-9 && m.x < 3.5 - 1e-9 && m.y > 1.2 + 1e-9),
            "bridge {s:?}"
        );
    }
}

#[test]
fn cell_boundaries_in_the_building_are_the_domain_edges_and_shared_bisectors() {
    let d = building();
    for seed in 0..5 {
        let mut rng = Rng::new(70 + seed);
        let sites: Vec<Vec2> = (0..6).map(|_| rng.in_domain(&d)).collect();
        let cells = partition(&d, &sites);
        let drawn: Vec<Vec<mission_kit::geometry::Segment>> =
            cells.iter().map(|c| c.boundary(&d)).collect();
        let on_domain_edge = |s: &mission_kit::geometry::Segment| {
            d.boundary()
                .any(|e| e.distance(s.a) < 1e-9 && e.distance(s.b) < 1e-9)
        };
        // The domain-edge parts of all cells add up to the domain's outline.
        let outline: f64 = d.boundary().map(|s| (s.b - s.a).norm()).sum();
        let on_edges: f64 = drawn
            .iter()
            .flatten()
            .filter(|s| on_domain_edge(s))
            .map(|s| (s.b - s.a).norm())
            .sum();
        assert!((on_edges - outline).abs() < 1e-9, "{on_edges} vs {outline}");
        // Every other segment lies on the bisector with some robot j, inside
        // the domain, and robot j's cell draws it too.
        let mut interior = 0;
        for (i, segs) in drawn.iter().enumerate() {
            for s in segs.iter().filter(|s| !on_domain_edge(s)) {
                interior += 1;
                let m = (s.a + s.b) / 2.0;
                assert!(d.contains(m), "segment outside the domain: {s:?}");
                let di = (m - sites[i]).norm();
                let j = (0..sites.len())
                    .filter(|&j| j != i)
                    .min_by(|&a, &b| (m - sites[a]).norm().total_cmp(&(m - sites[b]).norm()))
                    .unwrap();
                assert!(
                    ((m - sites[j]).norm() - di).abs() < 1e-9,
                    "not on a bisector: {s:?}"
                );
                assert!(
                    drawn[j].iter().any(|t| t.distance(m) < 1e-9),
                    "only one side draws {s:?}"
                );
            }
        }
        assert!(interior > 0);
    }
}

#[test]
fn coincident_robots_share_their_spot_and_separate() {
    for (_, d) in all_domains() {
        let mut rng = Rng::new(3);
        let p = rng.in_domain(&d);
        let q = rng.in_domain(&d);
        for sites in [vec![p, p], vec![p, p, p, q], vec![q, p, p, p, p]] {
            let cells = partition(&d, &sites);
            check_partition(&d, &sites, &cells, &mut rng);
            for c in &cells {
                let ct = c.centroid();
                assert!(ct.is_none_or(|v| v.x.is_finite() && v.y.is_finite()));
            }
            // Robots at p get distinct centroids, so Lloyd pulls them apart.
            let at_p: Vec<Vec2> = cells
                .iter()
                .filter(|c| c.site.position == p)
                .filter_map(Cell::centroid)
                .collect();
            assert!(at_p.len() >= 2);
            for i in 0..at_p.len() {
                for j in (i + 1)..at_p.len() {
                    assert!((at_p[i] - at_p[j]).norm() > 1e-6);
                }
            }
        }
    }
}

#[test]
fn robots_on_the_boundary_and_at_corners() {
    let d = building();
    let sites = [
        Vec2::new(0.0, 0.0),  // outer corner
        Vec2::new(6.0, 0.0),  // outer edge
        Vec2::new(4.45, 2.0), // edge of a wall
        Vec2::new(9.05, 0.6), // wall corner
        Vec2::new(6.0, 6.3),  // pillar edge
        Vec2::new(11.0, 7.0), // inside
    ];
    let cells = partition(&d, &sites);
    check_partition(&d, &sites, &cells, &mut Rng::new(11));
    assert!(cells.iter().all(|c| c.area() > 0.0));
}

#[test]
fn robots_outside_the_domain_and_non_finite_ones() {
    let d = l_shape();
    // Far outside: nobody nearer to it, so its cell is empty.
    let sites = [
        Vec2::new(1.0, 1.0),
        Vec2::new(0.5, 3.0),
        Vec2::new(30.0, 30.0),
    ];
    let cells = partition(&d, &sites);
    check_partition(&d, &sites, &cells, &mut Rng::new(5));
    assert!(cells[2].is_empty() && cells[2].centroid().is_none());
    let t = target(&cells[2], &d, &Uniform, &Quadrature::default());
    assert!(
        d.boundary().any(|e| e.distance(t) < 1e-12),
        "drawn to the boundary: {t}"
    );
    // Just outside, in the notch: it owns the nearby part of both arms.
    let sites = [Vec2::new(1.0, 0.5), Vec2::new(3.0, 3.0)];
    let cells = partition(&d, &sites);
    check_partition(&d, &sites, &cells, &mut Rng::new(6));
    assert!(cells[1].area() > 0.0);
    // NaN robot: owns nothing, constrains nobody.
    let sites = [
        Vec2::new(1.0, 1.0),
        Vec2::new(f64::NAN, 2.0),
        Vec2::new(3.0, 0.5),
    ];
    let cells = partition(&d, &sites);
    check_partition(&d, &sites, &cells, &mut Rng::new(8));
    assert!(cells[1].is_empty());
    assert_eq!(cells[0].half_planes.len(), 1);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any robots anywhere near the domain (inside, outside, on top of each
    /// other): the cells tile the domain.
    #[test]
    fn cells_tile_the_domain_for_arbitrary_robots(
        which in 0usize..4,
        pts in prop::collection::vec((-0.2f64..1.2, -0.2f64..1.2), 1..10),
        dup in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let (_, d) = all_domains().swap_remove(which);
        let (min, max) = d.bounds();
        let mut sites: Vec<Vec2> = pts
            .iter()
            .map(|&(u, v)| min + Vec2::new(u * (max.x - min.x), v * (max.y - min.y)))
            .collect();
        if dup {
            sites.push(sites[0]);
        }
        let cells = partition(&d, &sites);
        let err = check_partition(&d, &sites, &cells, &mut Rng::new(seed));
        prop_assert!(err <= 1e-9);
    }
}

#[test]
fn a_cell_from_the_sites_in_range_is_exact_when_its_radius_is_at_most_half_the_range() {
    // The limited-range test the Coverage behavior documents: the cell from
    // the sites within ρ is a superset of the true cell, and equal to it
    // whenever its radius R satisfies 2R ≤ ρ.
    let mut exact_cases = 0;
    let mut inexact_cases = 0;
    for (name, d) in all_domains() {
        let (min, max) = d.bounds();
        let size = (max - min).norm();
        for seed in 0..10 {
            let mut rng = Rng::new(500 + seed);
            let x: Vec<Vec2> = (0..10).map(|_| rng.in_domain(&d)).collect();
            let sites: Vec<Site> = x
                .iter()
                .enumerate()
                .map(|(i, &p)| Site::new(i as u64, p))
                .collect();
            for rho in [0.2 * size, 0.35 * size, 0.6 * size] {
                for me in &sites {
                    let full = cell_of(&d, *me, &sites);
                    let near: Vec<Site> = sites
                        .iter()
                        .copied()
                        .filter(|s| (s.position - me.position).norm() <= rho)
                        .collect();
                    let local = cell_of(&d, *me, &near);
                    assert!(local.area() >= full.area() - 1e-12, "{name}/{seed}");
                    if 2.0 * local.radius() <= rho {
                        exact_cases += 1;
                        assert!((local.area() - full.area()).abs() < 1e-12, "{name}/{seed}");
                    } else if local.area() > full.area() + 1e-9 {
                        inexact_cases += 1;
                    }
                }
            }
        }
    }
    // Both branches were exercised.
    assert!(
        exact_cases > 50 && inexact_cases > 50,
        "{exact_cases} {inexact_cases}"
    );
}

/// Whether `p` lies inside the closed ring (even–odd rule).
fn ring_contains(ring: &[Vec2], p: Vec2) -> bool {
    let mut inside = false;
    for k in 0..ring.len() {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

fn ring_area(ring: &[Vec2]) -> f64 {
    (0..ring.len())
        .map(|k| {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        .abs()
        / 2.0
}

#[test]
fn two_robots_in_a_square_get_one_closed_ring_each() {
    let d = square();
    let x = [Vec2::new(1.0, 2.0), Vec2::new(3.0, 2.0)];
    for (i, cell) in partition(&d, &x).iter().enumerate() {
        let rings = cell.rings(&d);
        assert_eq!(rings.len(), 1, "cell {i}: {rings:?}");
        // Left half: (0,0) (2,0) (2,4) (0,4) in some order and direction.
        assert_eq!(rings[0].len(), 4, "cell {i}: {rings:?}");
        assert!((ring_area(&rings[0]) - cell.area()).abs() < 1e-12);
        assert!(ring_contains(&rings[0], x[i]));
        assert!(!ring_contains(&rings[0], x[1 - i]));
    }
}

#[test]
fn rings_of_random_partitions_enclose_their_robot_and_the_cell_area() {
    // Non-convex domains with several robots: each cell's rings are closed
    // (every segment used), the robot lies inside by the even–odd rule, and
    // the rings' areas (outer minus holes) give the cell's area.
    let mut rng = Rng::new(7);
    for (name, d) in all_domains() {
        for n in 1..8 {
            let x: Vec<Vec2> = (0..n).map(|_| rng.in_domain(&d)).collect();
            for (i, cell) in partition(&d, &x).iter().enumerate() {
                let rings = cell.rings(&d);
                let inside = rings.iter().filter(|r| ring_contains(r, x[i])).count();
                assert_eq!(
                    inside % 2,
                    1,
                    "{name}: robot {i} of {n}: inside {inside} rings"
                );
                // A ring inside another (odd depth) bounds a hole.
                let area: f64 = rings
                    .iter()
                    .map(|r| {
                        let depth = (rings.iter())
                            .filter(|o| !std::ptr::eq(*o, r) && ring_contains(o, r[0]))
                            .count();
                        if depth % 2 == 0 {
                            ring_area(r)
                        } else {
                            -ring_area(r)
                        }
                    })
                    .sum();
                assert!(
                    (area - cell.area()).abs() < 1e-9,
                    "{name}: {area} vs {}",
                    cell.area()
                );
            }
        }
    }
}
