//! Convex hulls of point sets, for containment (is the subject inside the
//! team's hull?).

use mission_kit::geometry::{Vec2, cross};

/// The convex hull of `points`, counter-clockwise, without collinear or
/// repeated points (Andrew's monotone chain, "Another efficient algorithm
/// for convex hulls in two dimensions", IPL 9(5), 1979). Non-finite points
/// are ignored. Fewer than three non-collinear points give the one or two
/// extreme points.
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = points
        .iter()
        .copied()
        .filter(|p| p.x.is_finite() && p.y.is_finite())
        .collect();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(
                    hull[hull.len() - 1] - hull[hull.len() - 2],
                    p - hull[hull.len() - 2],
                ) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop(); // the last point of each chain starts the other
    }
    hull
}

/// Whether `p` lies inside the convex hull of `points` or on its boundary
/// (within 1e-12 m). False for an empty set or a non-finite `p`.
pub fn inside_convex_hull(points: &[Vec2], p: Vec2) -> bool {
    if !(p.x.is_finite() && p.y.is_finite()) {
        return false;
    }
    let hull = convex_hull(points);
    const EPS: f64 = 1e-12;
    match hull.len() {
        0 => false,
        1 => (hull[0] - p).norm() <= EPS,
        2 => mission_kit::geometry::Segment::new(hull[0], hull[1]).distance(p) <= EPS,
        n => (0..n).all(|k| {
            let (a, b) = (hull[k], hull[(k + 1) % n]);
            // Signed distance of p to the left of a→b.
            cross(b - a, p - a) / (b - a).norm() >= -EPS
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use mission_kit::geometry::Polygon;

    #[test]
    fn hull_of_a_square_with_inner_and_edge_points() {
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.5, 0.5),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.5, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert!(Polygon::new(h).signed_area() > 0.0);
        assert!(inside_convex_hull(&pts, Vec2::new(0.2, 0.9)));
        assert!(inside_convex_hull(&pts, Vec2::new(1.0, 0.5)));
        assert!(!inside_convex_hull(&pts, Vec2::new(1.01, 0.5)));
        assert!(!inside_convex_hull(&pts, Vec2::new(f64::NAN, 0.5)));
    }

    #[test]
    fn degenerate_sets() {
        assert!(!inside_convex_hull(&[], Vec2::zeros()));
        assert!(inside_convex_hull(&[Vec2::zeros()], Vec2::zeros()));
        let line = [Vec2::zeros(), Vec2::new(2.0, 0.0), Vec2::new(1.0, 0.0)];
        assert_eq!(convex_hull(&line).len(), 2);
        assert!(inside_convex_hull(&line, Vec2::new(1.5, 0.0)));
        assert!(!inside_convex_hull(&line, Vec2::new(1.5, 0.1)));
    }

    #[test]
    fn agrees_with_polygon_containment_of_the_hull() {
        for seed in 0..20 {
            let mut rng = TestRng::new(seed);
            let pts = rng.spread(8, 1.0, 0.0);
            let hull = Polygon::new(convex_hull(&pts));
            for _ in 0..50 {
                let p = Vec2::new(rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2));
                if (hull.closest_boundary_point(p) - p).norm() > 1e-9 {
                    assert_eq!(
                        inside_convex_hull(&pts, p),
                        hull.contains(p),
                        "seed {seed} {p:?}"
                    );
                }
            }
            // Every input point is inside its own hull.
            assert!(pts.iter().all(|&p| inside_convex_hull(&pts, p)));
        }
    }
}
