//! "Can a robot of radius r drive from here to there, and how far is it?"
//! over a grid of the arena: a cell is free when its centre is at least r
//! from every wall and from the arena's sides. The grid step is r/4 (at
//! most 2 cm), so a gap narrower than about 2r + step is closed and one
//! wider than 2r + 2·step is open: a conservative answer for map checks
//! and plan costs, not a path planner.
//!
//! [`Map::reachable`] floods 4-connected free cells; [`Map::path_length`]
//! runs Dijkstra over 8-connected free cells (a diagonal step only where
//! both cells beside it are free), whose lengths exceed the shortest path
//! by at most about 8 % (the octile metric's worst case) plus a step.

use super::Map;
use crate::geometry::{Segment, Vec2};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// The arena's grid for one clearance.
struct Grid {
    min: Vec2,
    max: Vec2,
    step: f64,
    nx: usize,
    ny: usize,
    clearance: f64,
    walls: Vec<Segment>,
    /// 0 not looked at, 1 free, 2 blocked.
    state: Vec<u8>,
}

impl Grid {
    fn new(map: &Map, clearance: f64) -> Grid {
        let step = (clearance / 4.0).min(0.02);
        let (min, max) = (map.arena.min, map.arena.max);
        let nx = ((max.x - min.x) / step).ceil() as usize;
        let ny = ((max.y - min.y) / step).ceil() as usize;
        Grid {
            min,
            max,
            step,
            nx,
            ny,
            clearance,
            walls: map.walls().into_iter().map(|(_, w)| w).collect(),
            state: vec![0; nx * ny],
        }
    }

    fn centre(&self, (i, j): (usize, usize)) -> Vec2 {
        Vec2::new(
            self.min.x + (i as f64 + 0.5) * self.step,
            self.min.y + (j as f64 + 0.5) * self.step,
        )
    }

    fn clear(&self, p: Vec2) -> bool {
        let side = (p.x - self.min.x)
            .min(self.max.x - p.x)
            .min(p.y - self.min.y)
            .min(self.max.y - p.y);
        side >= self.clearance && self.walls.iter().all(|w| w.distance(p) >= self.clearance)
    }

    fn cell(&self, p: Vec2) -> Option<(usize, usize)> {
        let i = ((p.x - self.min.x) / self.step).floor();
        let j = ((p.y - self.min.y) / self.step).floor();
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.nx && (j as usize) < self.ny)
            .then_some((i as usize, j as usize))
    }

    /// Whether cell (i, j) is free (looked at once); off the grid is not.
    fn free(&mut self, i: usize, j: usize) -> bool {
        if i >= self.nx || j >= self.ny {
            return false;
        }
        let k = j * self.nx + i;
        if self.state[k] == 0 {
            self.state[k] = if self.clear(self.centre((i, j))) {
                1
            } else {
                2
            };
        }
        self.state[k] == 1
    }

    /// The ends' cells, if both ends are clear and on the grid.
    fn ends(&self, from: Vec2, to: Vec2) -> Option<((usize, usize), (usize, usize))> {
        if !(self.clearance.is_finite() && self.clearance > 0.0) {
            return None;
        }
        let ends = (self.cell(from)?, self.cell(to)?);
        (self.clear(from) && self.clear(to)).then_some(ends)
    }
}

impl Map {
    /// Whether a disc of radius `clearance` can move from `from` to `to`
    /// without touching a wall (module docs). False if either end is not
    /// itself clear.
    pub fn reachable(&self, from: Vec2, to: Vec2, clearance: f64) -> bool {
        let mut grid = Grid::new(self, clearance);
        let Some((start, goal)) = grid.ends(from, to) else {
            return false;
        };
        let mut seen = vec![false; grid.nx * grid.ny];
        let mut queue = VecDeque::from([start]);
        seen[start.1 * grid.nx + start.0] = true;
        while let Some((i, j)) = queue.pop_front() {
            if (i, j) == goal {
                return true;
            }
            let neighbours = [
                (i.wrapping_sub(1), j),
                (i + 1, j),
                (i, j.wrapping_sub(1)),
                (i, j + 1),
            ];
            for (a, b) in neighbours {
                // The goal's cell counts as free: `to` itself is clear.
                if (a, b) != goal && !grid.free(a, b) || seen[b * grid.nx + a] {
                    continue;
                }
                seen[b * grid.nx + a] = true;
                queue.push_back((a, b));
            }
        }
        false
    }

    /// How far a disc of radius `clearance` drives from `from` to `to`
    /// keeping off every wall (m, module docs): the straight legs from
    /// each end to its cell's centre and the grid path between. `None` if
    /// an end is not clear or no way joins them.
    pub fn path_length(&self, from: Vec2, to: Vec2, clearance: f64) -> Option<f64> {
        self.path_lengths(from, &[to], clearance)[0]
    }

    /// [`Map::path_length`] from `from` to each of `to`, in one search.
    pub fn path_lengths(&self, from: Vec2, to: &[Vec2], clearance: f64) -> Vec<Option<f64>> {
        let mut out = vec![None; to.len()];
        let mut grid = Grid::new(self, clearance);
        // Each goal's cell, for the goals that are clear.
        let goals: Vec<Option<(usize, usize)>> = (to.iter())
            .map(|&t| grid.ends(from, t).map(|(_, g)| g))
            .collect();
        let Some(start) = grid.ends(from, from).map(|(s, _)| s) else {
            return out;
        };
        let is_goal = |c: (usize, usize)| goals.contains(&Some(c));
        let mut left = goals.iter().flatten().count();
        // Lengths in integer units: 1000 a straight step, 1414 a diagonal.
        const STRAIGHT: u64 = 1000;
        const DIAGONAL: u64 = 1414;
        let nx = grid.nx;
        let index = |(i, j): (usize, usize)| j * nx + i;
        let mut best = vec![u64::MAX; grid.nx * grid.ny];
        let mut heap = BinaryHeap::from([Reverse((0u64, start))]);
        best[index(start)] = 0;
        while let Some(Reverse((d, (i, j)))) = heap.pop() {
            if d > best[index((i, j))] {
                continue;
            }
            for (k, g) in goals.iter().enumerate() {
                if *g == Some((i, j)) && out[k].is_none() {
                    let legs =
                        (from - grid.centre(start)).norm() + (to[k] - grid.centre((i, j))).norm();
                    out[k] = Some(d as f64 / STRAIGHT as f64 * grid.step + legs);
                    left -= 1;
                }
            }
            if left == 0 {
                break;
            }
            let steps = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)];
            let diagonals = [(-1i64, -1i64), (-1, 1), (1, -1), (1, 1)];
            for (di, dj) in steps.into_iter().chain(diagonals) {
                let (a, b) = ((i as i64 + di) as usize, (j as i64 + dj) as usize);
                // A goal's cell counts as free: the goal itself is clear.
                let ok = |g: &mut Grid, a: usize, b: usize| is_goal((a, b)) || g.free(a, b);
                if !ok(&mut grid, a, b) {
                    continue;
                }
                let diagonal = di != 0 && dj != 0;
                if diagonal && !(ok(&mut grid, a, j) && ok(&mut grid, i, b)) {
                    continue;
                }
                let next = d + if diagonal { DIAGONAL } else { STRAIGHT };
                if next < best[index((a, b))] {
                    best[index((a, b))] = next;
                    heap.push(Reverse((next, (a, b))));
                }
            }
        }
        out
    }
}
