//! The static geometry: walls, building edges and the arena boundary.
//!
//! A building's outline may have [`Opening`]s (entrances): gaps in one of
//! its edges where no wall stands, so robots can drive in and the radio
//! and sensors see through. The building still counts as one region for
//! [`StaticGeometry::building_containing`].
//!
//! Every static piece of the world is a [`Segment`] labelled with the
//! [`Obstacle`] it belongs to, in one fixed order (walls, then each
//! building's edges, then the arena's four sides). The physics layer builds
//! one rapier collider per segment in that order, and contacts name the
//! obstacle they touched.
//!
//! [`StaticGeometry::geometric_line_of_sight`] is the pure-geometry
//! occlusion rule (exact segment intersection in f64). The world answers
//! line-of-sight with a rapier ray cast; this function is the reference
//! the tests check the ray cast against.

use crate::config::{Arena, WorldConfig};
pub use crate::obstacle::{Obstacle, Opening};
use mission_kit::{Polygon, Segment, Vec2};
use serde::{Deserialize, Serialize};

/// What is left of `edge` once the `openings` on it are cut out.
fn cut(edge: Segment, openings: &[Opening]) -> Vec<Segment> {
    let d = edge.b - edge.a;
    let len2 = d.norm_squared();
    let t = |p: Vec2| ((p - edge.a).dot(&d) / len2).clamp(0.0, 1.0);
    let mut gaps: Vec<(f64, f64)> = openings
        .iter()
        .filter(|o| o.is_on(&edge))
        .map(|o| (t(o.a).min(t(o.b)), t(o.a).max(t(o.b))))
        .collect();
    if gaps.is_empty() {
        return vec![edge];
    }
    gaps.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut from = 0.0;
    for (a, b) in gaps {
        if a > from {
            out.push(Segment::new(edge.a + d * from, edge.a + d * a));
        }
        from = f64::max(from, b);
    }
    if from < 1.0 {
        out.push(Segment::new(edge.a + d * from, edge.b));
    }
    out
}

/// Walls, buildings and arena of a world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StaticGeometry {
    pub arena: Arena,
    pub walls: Vec<Segment>,
    pub buildings: Vec<Polygon>,
    /// Entrances cut into the buildings' outlines.
    #[serde(default)]
    pub openings: Vec<Opening>,
}

impl StaticGeometry {
    pub fn new(arena: Arena, walls: Vec<Segment>, buildings: Vec<Polygon>) -> Self {
        StaticGeometry {
            arena,
            walls,
            buildings,
            openings: Vec::new(),
        }
    }

    pub fn with_openings(mut self, openings: Vec<Opening>) -> Self {
        self.openings = openings;
        self
    }

    pub fn from_config(config: &WorldConfig) -> Self {
        StaticGeometry::new(config.arena, config.walls.clone(), config.buildings.clone())
            .with_openings(config.openings.clone())
    }

    /// Every static segment with its owner: walls, building edges (minus
    /// their openings), arena sides, in that order.
    pub fn segments(&self) -> impl Iterator<Item = (Obstacle, Segment)> + '_ {
        let walls = self
            .walls
            .iter()
            .enumerate()
            .map(|(i, s)| (Obstacle::Wall(i), *s));
        let buildings = self.buildings.iter().enumerate().flat_map(|(i, b)| {
            let openings: Vec<Opening> = self
                .openings
                .iter()
                .filter(|o| o.building == i)
                .copied()
                .collect();
            b.edges()
                .flat_map(|e| cut(e, &openings))
                .map(move |e| (Obstacle::Building(i), e))
                .collect::<Vec<_>>()
        });
        let arena: Vec<Segment> = self.arena.polygon().edges().collect();
        walls
            .chain(buildings)
            .chain(arena.into_iter().map(|e| (Obstacle::ArenaBoundary, e)))
    }

    /// The segments that block the radio and sight: walls and building
    /// edges (the arena boundary cannot lie between two robots inside it).
    pub fn occluders(&self) -> impl Iterator<Item = Segment> + '_ {
        self.segments()
            .filter(|(o, _)| *o != Obstacle::ArenaBoundary)
            .map(|(_, s)| s)
    }

    /// The closest wall or building edge to `p` and its distance, if any.
    pub fn nearest_obstacle(&self, p: Vec2) -> Option<(Obstacle, f64)> {
        self.segments()
            .filter(|(o, _)| *o != Obstacle::ArenaBoundary)
            .map(|(o, s)| (o, s.distance(p)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The building whose interior holds `p`, if any.
    pub fn building_containing(&self, p: Vec2) -> Option<usize> {
        self.buildings.iter().position(|b| b.contains(p))
    }

    /// Pure-geometry line of sight: no wall or building edge shares a
    /// point with the closed segment from `a` to `b`.
    pub fn geometric_line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        let ab = Segment::new(a, b);
        !self.occluders().any(|s| s.intersects(&ab))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_are_labelled_in_order() {
        let g = StaticGeometry::new(
            Arena::centered(4.0, 4.0),
            vec![Segment::new(Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0))],
            vec![Polygon::rectangle(Vec2::new(1.0, 1.0), Vec2::new(1.5, 1.5))],
        );
        let owners: Vec<Obstacle> = g.segments().map(|(o, _)| o).collect();
        assert_eq!(owners[0], Obstacle::Wall(0));
        assert_eq!(&owners[1..5], &[Obstacle::Building(0); 4]);
        assert_eq!(&owners[5..], &[Obstacle::ArenaBoundary; 4]);
        assert!(!g.geometric_line_of_sight(Vec2::new(-0.5, 0.0), Vec2::new(0.5, 0.0)));
        assert!(g.geometric_line_of_sight(Vec2::new(-0.5, 1.5), Vec2::new(0.5, 1.5)));
        assert_eq!(g.building_containing(Vec2::new(1.2, 1.2)), Some(0));
    }

    #[test]
    fn openings_cut_gaps_into_building_edges() {
        let g = StaticGeometry::new(
            Arena::centered(4.0, 4.0),
            vec![],
            vec![Polygon::rectangle(Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0))],
        )
        .with_openings(vec![Opening {
            building: 0,
            a: Vec2::new(0.6, 0.0),
            b: Vec2::new(0.3, 0.0),
        }]);
        let edges: Vec<Segment> = g
            .segments()
            .filter(|(o, _)| *o == Obstacle::Building(0))
            .map(|(_, s)| s)
            .collect();
        assert_eq!(edges.len(), 5);
        assert_eq!(
            edges[0],
            Segment::new(Vec2::new(0.0, 0.0), Vec2::new(0.3, 0.0))
        );
        assert!((edges[1].a - Vec2::new(0.6, 0.0)).norm() < 1e-12);
        // Sight passes through the door, not through the wall beside it.
        assert!(g.geometric_line_of_sight(Vec2::new(0.45, -0.5), Vec2::new(0.45, 0.5)));
        assert!(!g.geometric_line_of_sight(Vec2::new(0.8, -0.5), Vec2::new(0.8, 0.5)));
        assert_eq!(g.building_containing(Vec2::new(0.5, 0.5)), Some(0));
    }
}
