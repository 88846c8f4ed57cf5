//! What the static world is made of, named: [`Obstacle`] (which wall,
//! building or boundary a segment belongs to) and [`Opening`] (an entrance
//! in a building's outline). Plain data, used by the configuration, the
//! errors and the static geometry alike.

use mission_kit::{Segment, Vec2};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which static thing a segment belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Obstacle {
    /// `walls[i]` of the config.
    Wall(usize),
    /// `buildings[i]` of the config.
    Building(usize),
    /// The arena's boundary.
    ArenaBoundary,
}

impl fmt::Display for Obstacle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Obstacle::Wall(i) => write!(f, "wall {i}"),
            Obstacle::Building(i) => write!(f, "building {i}"),
            Obstacle::ArenaBoundary => write!(f, "the arena boundary"),
        }
    }
}

/// A gap (an entrance) in the outline of `buildings[building]`, from `a`
/// to `b`, both on one of its edges (within [`Opening::TOLERANCE`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Opening {
    pub building: usize,
    pub a: Vec2,
    pub b: Vec2,
}

impl Opening {
    /// How far (m) an end may be from the edge and still be on it.
    pub const TOLERANCE: f64 = 1e-6;

    /// Whether both ends lie on `edge`.
    pub fn is_on(&self, edge: &Segment) -> bool {
        edge.distance(self.a) <= Self::TOLERANCE && edge.distance(self.b) <= Self::TOLERANCE
    }
}
