//! "Can a robot of radius r drive from here to there?" by flood fill over
//! a grid of the arena: a cell is free when its centre is at least r from
//! every wall and from the arena's sides, and neighbouring free cells
//! (4-connected) join. The grid step is r/4 (at most 2 cm), so a gap
//! narrower than about 2r + step is closed and one wider than 2r + 2·step
//! is open: a conservative answer for map checks, not a path planner.

use super::Map;
use crate::geometry::Vec2;
use std::collections::VecDeque;

impl Map {
    /// Whether a disc of radius `clearance` can move from `from` to `to`
    /// without touching a wall (module docs). False if either end is not
    /// itself clear.
    pub fn reachable(&self, from: Vec2, to: Vec2, clearance: f64) -> bool {
        if !(clearance.is_finite() && clearance > 0.0) {
            return false;
        }
        let step = (clearance / 4.0).min(0.02);
        let walls: Vec<_> = self.walls().into_iter().map(|(_, w)| w).collect();
        let (min, max) = (self.arena.min, self.arena.max);
        let nx = ((max.x - min.x) / step).ceil() as usize;
        let ny = ((max.y - min.y) / step).ceil() as usize;
        let centre = |i: usize, j: usize| {
            Vec2::new(
                min.x + (i as f64 + 0.5) * step,
                min.y + (j as f64 + 0.5) * step,
            )
        };
        let free = |p: Vec2| {
            let side = (p.x - min.x)
                .min(max.x - p.x)
                .min(p.y - min.y)
                .min(max.y - p.y);
            side >= clearance && walls.iter().all(|w| w.distance(p) >= clearance)
        };
        let cell = |p: Vec2| {
            let i = ((p.x - min.x) / step).floor();
            let j = ((p.y - min.y) / step).floor();
            (i >= 0.0 && j >= 0.0 && (i as usize) < nx && (j as usize) < ny)
                .then_some((i as usize, j as usize))
        };
        let (Some(start), Some(goal)) = (cell(from), cell(to)) else {
            return false;
        };
        if !free(from) || !free(to) {
            return false;
        }
        // 0 unknown, 1 free and queued, 2 blocked.
        let mut seen = vec![0u8; nx * ny];
        let mut queue = VecDeque::from([start]);
        seen[start.1 * nx + start.0] = 1;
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
                if a >= nx || b >= ny || seen[b * nx + a] != 0 {
                    continue;
                }
                // The goal's cell counts as free: `to` itself is clear.
                let ok = (a, b) == goal || free(centre(a, b));
                seen[b * nx + a] = if ok { 1 } else { 2 };
                if ok {
                    queue.push_back((a, b));
                }
            }
        }
        false
    }
}
