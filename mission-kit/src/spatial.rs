//! Pairs of points within a distance, found in O(N + pairs) with a uniform
//! grid: what keeps the link graph, the closest pair and the collision
//! look-ups linear in the number of robots.
//!
//! Points go into square cells of side `radius`; a pair within `radius`
//! lies in the same or adjacent cells, so each point is checked against
//! the 3 × 3 cells around its own only. The robots' positions change every
//! tick and every query has the same radius (Δ), so a grid rebuilt per
//! tick (one sort) is cheaper than a tree (an R-tree or k-d tree crate
//! rebuilds in O(N log N) too and answers each query in O(log N)).
//!
//! Every function gives exactly what the all-pairs loop gives, in the same
//! order ((i, j), i < j, lexicographic), so callers keep their results
//! bit for bit; small sets, a radius that is not a positive finite number
//! and non-finite points take the all-pairs loop itself.

use crate::geometry::Vec2;

/// Below this many points the all-pairs loop is as fast as the grid.
const SMALL: usize = 24;

/// The pairs found, and how many candidate pairs were measured to find
/// them (the work, for complexity tests).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NearPairs {
    /// (i, j), i < j, with ‖pᵢ − pⱼ‖ ≤ radius, in lexicographic order.
    pub pairs: Vec<(usize, usize)>,
    /// Candidate pairs whose distance was computed.
    pub examined: u64,
}

/// The pairs of `points` at most `radius` apart.
pub fn pairs_within(points: &[Vec2], radius: f64) -> NearPairs {
    let mut out = NearPairs::default();
    let mut consider = |i: usize, j: usize| {
        out.examined += 1;
        if (points[i] - points[j]).norm() <= radius {
            out.pairs.push((i, j));
        }
    };
    match Grid::new(points, radius) {
        None => {
            for i in 0..points.len() {
                for j in i + 1..points.len() {
                    consider(i, j);
                }
            }
        }
        Some(grid) => {
            grid.for_each_candidate(&mut consider);
            out.pairs.sort_unstable();
        }
    }
    out
}

/// The closest pair of `points`: (i, j, distance), the first in
/// lexicographic order among equally close pairs, as the all-pairs loop
/// with a strict `<` finds it. `hint` is a distance the closest pair is
/// likely within (e.g. the radio range): pairs within it are searched on
/// the grid, and only when none is that close are all pairs measured.
/// `None` for fewer than two points.
pub fn closest_pair(points: &[Vec2], hint: f64) -> Option<(usize, usize, f64)> {
    let consider = |best: &mut Option<(usize, usize, f64)>, i: usize, j: usize| {
        let d = (points[i] - points[j]).norm();
        if d.is_nan() {
            return;
        }
        let better = match *best {
            None => true,
            Some((bi, bj, bd)) => d < bd || (d == bd && (i, j) < (bi, bj)),
        };
        if better {
            *best = Some((i, j, d));
        }
    };
    if let Some(grid) = Grid::new(points, hint) {
        let mut near = None;
        grid.for_each_candidate(&mut |i, j| consider(&mut near, i, j));
        if near.is_some_and(|(_, _, d)| d <= hint) {
            return near;
        }
    }
    let mut best = None;
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            consider(&mut best, i, j);
        }
    }
    best
}

/// Points sorted by cell.
struct Grid {
    side: f64,
    /// (cell, point index), sorted.
    cells: Vec<((i64, i64), usize)>,
}

impl Grid {
    /// A grid of side `side` over `points`; `None` where the all-pairs
    /// loop is to be used instead (module docs).
    fn new(points: &[Vec2], side: f64) -> Option<Grid> {
        let usable = points.len() >= SMALL
            && side.is_finite()
            && side > 0.0
            && points.iter().all(|p| p.x.is_finite() && p.y.is_finite());
        if !usable {
            return None;
        }
        let mut grid = Grid {
            side,
            cells: Vec::with_capacity(points.len()),
        };
        grid.cells = (points.iter().enumerate())
            .map(|(i, &p)| (grid.cell_of(p), i))
            .collect();
        grid.cells.sort_unstable();
        Some(grid)
    }

    fn cell_of(&self, p: Vec2) -> (i64, i64) {
        // Saturating casts: a point a billion cells out is still a cell.
        (
            (p.x / self.side).floor() as i64,
            (p.y / self.side).floor() as i64,
        )
    }

    /// Calls `f(i, j)`, i < j, once for every pair in the same or adjacent
    /// cells (in no particular order).
    fn for_each_candidate(&self, f: &mut impl FnMut(usize, usize)) {
        // The runs of points sharing a cell: (cell, start, end) in `cells`.
        let mut runs: Vec<((i64, i64), usize, usize)> = Vec::new();
        for (k, &(cell, _)) in self.cells.iter().enumerate() {
            match runs.last_mut() {
                Some((c, _, end)) if *c == cell => *end = k + 1,
                _ => runs.push((cell, k, k + 1)),
            }
        }
        for &((cx, cy), start, end) in &runs {
            for dx in -1..=1i64 {
                for dy in -1..=1i64 {
                    let (Some(nx), Some(ny)) = (cx.checked_add(dx), cy.checked_add(dy)) else {
                        continue;
                    };
                    let near = (nx, ny);
                    let Ok(r) = runs.binary_search_by_key(&near, |&(c, _, _)| c) else {
                        continue;
                    };
                    let (_, from, to) = runs[r];
                    for &(_, i) in &self.cells[start..end] {
                        for &(_, j) in &self.cells[from..to] {
                            if j > i {
                                f(i, j);
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn all_pairs(points: &[Vec2], radius: f64) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                if (points[i] - points[j]).norm() <= radius {
                    out.push((i, j));
                }
            }
        }
        out
    }

    fn cloud() -> impl Strategy<Value = Vec<Vec2>> {
        // Coordinates on a 0.05 m lattice too, so that ties and pairs
        // exactly `radius` apart occur.
        let coordinate = (-40i32..40i32).prop_map(|k| f64::from(k) * 0.05).boxed();
        let free = (-2.0..2.0f64).boxed();
        prop::collection::vec(
            prop_oneof![
                (coordinate.clone(), coordinate).prop_map(|(x, y)| Vec2::new(x, y)),
                (free.clone(), free).prop_map(|(x, y)| Vec2::new(x, y)),
            ],
            0..120,
        )
    }

    proptest! {
        #[test]
        fn the_grid_finds_exactly_the_pairs_of_the_all_pairs_loop(
            points in cloud(),
            radius in prop_oneof![Just(0.5), Just(0.25), 0.01..3.0f64],
        ) {
            let found = pairs_within(&points, radius);
            prop_assert_eq!(found.pairs, all_pairs(&points, radius));
        }

        #[test]
        fn the_closest_pair_is_the_all_pairs_loops(points in cloud(), hint in 0.01..1.0f64) {
            let mut expected: Option<(usize, usize, f64)> = None;
            for i in 0..points.len() {
                for j in i + 1..points.len() {
                    let d = (points[i] - points[j]).norm();
                    if expected.is_none_or(|(_, _, b)| d < b) {
                        expected = Some((i, j, d));
                    }
                }
            }
            prop_assert_eq!(closest_pair(&points, hint), expected);
        }
    }

    #[test]
    fn sparse_points_are_not_all_measured() {
        // 400 points on a 1 m lattice, radius 0.5: nobody is near anybody,
        // and each point is measured against its 8 lattice neighbours at
        // most (each pair once: at most 4 per point), not against 399.
        let points: Vec<Vec2> = (0..400)
            .map(|k| Vec2::new(f64::from(k % 20), f64::from(k / 20)))
            .collect();
        let found = pairs_within(&points, 0.5);
        assert!(found.pairs.is_empty());
        assert!(found.examined <= 4 * 400, "{}", found.examined);
        let lattice = pairs_within(&points, 1.0);
        assert_eq!(lattice.pairs.len(), 2 * 19 * 20);
    }

    #[test]
    fn odd_input_takes_the_all_pairs_loop() {
        let mut points: Vec<Vec2> = (0..30).map(|k| Vec2::new(f64::from(k), 0.0)).collect();
        points[3] = Vec2::new(f64::NAN, 0.0);
        assert_eq!(pairs_within(&points, 1.0).pairs, all_pairs(&points, 1.0));
        assert_eq!(
            pairs_within(&points, f64::INFINITY).pairs.len(),
            29 * 28 / 2
        );
        assert_eq!(closest_pair(&points[..1], 1.0), None);
    }
}
