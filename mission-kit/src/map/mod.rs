//! Maps: the arena, buildings, base, safe zone and hidden target of a
//! mission such as "Securing a Building" (docs/design.md §7), read from TOML.
//!
//! A [`Map`] is checked data: every polygon simple, every building inside
//! the arena and clear of the others, every name resolved, the subject's
//! spots inside rooms and clear of walls. [`Map::from_toml_str`] reports the
//! first problem as a [`SourceError`] `file:line:column: message` naming
//! what is wrong and what was expected.
//!
//! # The file format
//!
//! Points are `[x, y]` in metres, polygons lists of points in order around
//! the shape (either direction; the last joins the first). A commented
//! example (the shipped map, `missions/maps/securing-a-building.toml`, is a
//! full one):
//!
//! ```toml
//! name = "two-huts"
//! # Buildings that may hold the target: `Map::choose_target(seed)` picks
//! # one, and one of its subject spots. Each needs an entrance, a marker and
//! # a subject spot.
//! target_candidates = ["hut"]
//!
//! [arena]                 # the rectangle robots live in; its sides are walls
//! min = [-2.0, -1.5]
//! max = [2.0, 1.5]
//!
//! [sensing]               # optional; the default radius is 0.5 m
//! radius = 0.5            # a robot senses what is this close and in sight
//!
//! [subject]               # optional; these are the defaults
//! radius = 0.05           # the subject is a disc of this radius (m)
//! max_speed = 0.1         # m/s when following its escort
//! escort_radius = 0.6     # robots this close (centre to centre) escort it
//!
//! [base]                  # a disc (center + radius) or a polygon
//! center = [-1.5, 0.0]
//! radius = 0.4
//!
//! [safe_zone]             # a polygon (or a disc)
//! polygon = [[1.5, -0.4], [1.9, -0.4], [1.9, 0.4], [1.5, 0.4]]
//!
//! [[buildings]]
//! name = "hut"
//! outline = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
//! # optional: a gap in the outline, both ends on one edge of it
//! entrance = [[-0.2, -0.5], [0.2, -0.5]]
//! # optional: walls inside the outline (rooms), each [[x, y], [x, y]]
//! interior_walls = [[[0.0, 0.5], [0.0, 0.1]]]
//!
//! [[buildings]]
//! name = "shed"
//! outline = [[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]
//!
//! [[markers]]             # the sign a robot sees if this is the target
//! building = "hut"
//! position = [0.3, -0.5]  # on the building's outline
//!
//! [[subject_spots]]       # where the subject may wait, inside the building
//! building = "hut"
//! position = [-0.25, 0.25]
//! ```
//!
//! # Walls
//!
//! Each building's walls are its outline's edges minus the entrance gap,
//! plus its interior walls ([`Map::walls`]); the arena's sides bound
//! everything.
//!
//! # Layout
//! - this file: [`Map`] and its parts, loading, queries, [`TargetChoice`].
//! - `file`: the serde structs of the TOML, with spans.
//! - `validate`: file → [`Map`], every check and its message.
//! - `reach`: [`Map::reachable`], a grid flood fill for "can a robot of
//!   this radius drive from here to there".

mod file;
mod reach;
#[cfg(test)]
mod tests;
mod validate;

use crate::geometry::{Polygon, Segment, Vec2};
use crate::rng::SplitMix64;
use crate::source::SourceError;
use std::path::Path;

/// The fact a robot learns on seeing the target's marker: the building's
/// name ([`crate::FactValue::Name`]).
pub const FACT_TARGET: &str = "target";
/// The fact a robot learns on seeing the target's entrance: the middle of
/// the gap ([`crate::FactValue::Point`]).
pub const FACT_TARGET_ENTRANCE: &str = "target.entrance";
/// The fact a robot learns on seeing the subject: its position
/// ([`crate::FactValue::Point`], tracking: the latest report wins).
pub const FACT_SUBJECT_POSITION: &str = "subject.position";

/// How far (m) a marker or an entrance end may be from the outline and
/// still count as on it.
pub const ON_OUTLINE_TOLERANCE: f64 = 1e-6;

/// The default sensing radius (m).
pub const DEFAULT_SENSING_RADIUS: f64 = 0.5;

/// The rectangle robots live in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub min: Vec2,
    pub max: Vec2,
}

impl Rect {
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    pub fn polygon(&self) -> Polygon {
        Polygon::rectangle(self.min, self.max)
    }
}

/// A region: the base station or the safe zone.
#[derive(Clone, Debug, PartialEq)]
pub enum Zone {
    Disc { center: Vec2, radius: f64 },
    Polygon(Polygon),
}

impl Zone {
    /// The zone as a polygon (a disc as a 32-gon), for drawing.
    pub fn polygon(&self) -> Polygon {
        match self {
            Zone::Disc { center, radius } => Polygon::new(
                (0..32)
                    .map(|k| {
                        let t = std::f64::consts::TAU * k as f64 / 32.0;
                        center + *radius * Vec2::new(t.cos(), t.sin())
                    })
                    .collect(),
            ),
            Zone::Polygon(p) => p.clone(),
        }
    }

    pub fn contains(&self, p: Vec2) -> bool {
        match self {
            Zone::Disc { center, radius } => (p - center).norm() <= *radius,
            Zone::Polygon(poly) => poly.contains(p),
        }
    }

    /// The disc's centre or the polygon's centroid.
    pub fn center(&self) -> Vec2 {
        match self {
            Zone::Disc { center, .. } => *center,
            Zone::Polygon(poly) => poly.centroid(),
        }
    }
}

/// One building.
#[derive(Clone, Debug, PartialEq)]
pub struct Building {
    pub name: String,
    /// A simple polygon.
    pub outline: Polygon,
    /// The gap in the outline robots enter by; both ends on one edge.
    pub entrance: Option<Segment>,
    /// Walls inside the outline.
    pub interior_walls: Vec<Segment>,
}

impl Building {
    /// The outline's edges with the entrance cut out, then the interior
    /// walls.
    pub fn walls(&self) -> Vec<Segment> {
        let mut out = Vec::new();
        for e in self.outline.edges() {
            match self
                .entrance
                .filter(|g| on_segment(&e, g.a) && on_segment(&e, g.b))
            {
                Some(gap) => {
                    let d = e.b - e.a;
                    let t = |p: Vec2| (p - e.a).dot(&d) / d.norm_squared();
                    let (ta, tb) = (t(gap.a).min(t(gap.b)), t(gap.a).max(t(gap.b)));
                    if ta > 0.0 {
                        out.push(Segment::new(e.a, e.a + d * ta));
                    }
                    if tb < 1.0 {
                        out.push(Segment::new(e.a + d * tb, e.b));
                    }
                }
                None => out.push(e),
            }
        }
        out.extend(self.interior_walls.iter().copied());
        out
    }

    /// The entrance's width (m), 0 without one.
    pub fn entrance_width(&self) -> f64 {
        self.entrance.map_or(0.0, |g| (g.b - g.a).norm())
    }
}

/// Whether `p` is on segment `s` (within [`ON_OUTLINE_TOLERANCE`]).
pub(crate) fn on_segment(s: &Segment, p: Vec2) -> bool {
    s.distance(p) <= ON_OUTLINE_TOLERANCE
}

/// A point that belongs to building `building` (an index into
/// [`Map::buildings`]): a marker or a subject spot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub building: usize,
    pub position: Vec2,
}

/// The simulated subject's body (see crate `world`, module `subject`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubjectParams {
    /// Radius of its disc (m).
    pub radius: f64,
    /// Fastest it walks (m/s).
    pub max_speed: f64,
    /// Robots at most this far (centre to centre, m) escort it.
    pub escort_radius: f64,
}

impl Default for SubjectParams {
    fn default() -> Self {
        SubjectParams {
            radius: 0.05,
            max_speed: 0.1,
            escort_radius: 0.6,
        }
    }
}

/// A checked map (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Map {
    pub name: String,
    pub arena: Rect,
    pub buildings: Vec<Building>,
    /// Indices into `buildings` of the ones that may hold the target, in
    /// file order.
    pub target_candidates: Vec<usize>,
    pub base: Zone,
    pub safe_zone: Zone,
    /// Target markers; only the chosen target's are seen.
    pub markers: Vec<Placed>,
    /// Where the subject may wait.
    pub subject_spots: Vec<Placed>,
    /// A robot senses what is this close (m) and in sight.
    pub sensing_radius: f64,
    pub subject: SubjectParams,
}

/// Where the target is this run: [`Map::choose_target`].
#[derive(Clone, Debug, PartialEq)]
pub struct TargetChoice {
    pub seed: u64,
    /// Index into [`Map::buildings`].
    pub building: usize,
    /// The building's name (the value of the `target` fact).
    pub name: String,
    /// Index into [`Map::subject_spots`].
    pub spot: usize,
    /// Where the subject waits.
    pub subject: Vec2,
}

impl Map {
    /// Parses and checks a map; `file_name` only labels errors.
    pub fn from_toml_str(file_name: &str, text: &str) -> Result<Map, SourceError> {
        let raw: file::MapFile =
            toml::from_str(text).map_err(|e| SourceError::from_toml(file_name, text, &e))?;
        validate::validate(file_name, text, raw)
    }

    /// Reads and checks the map file at `path` (the one file read in
    /// mission-kit; an unreadable file is an error at 1:1).
    pub fn load(path: impl AsRef<Path>) -> Result<Map, SourceError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SourceError::at(&name, "", 0..0, format!("cannot read the map: {e}")))?;
        Map::from_toml_str(&name, &text)
    }

    /// The map in the file format; [`Map::from_toml_str`] reads it back
    /// equal.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(&file::MapFile::from_map(self)).expect("a map always serialises")
    }

    /// The index of the building called `name`.
    pub fn building_index(&self, name: &str) -> Option<usize> {
        self.buildings.iter().position(|b| b.name == name)
    }

    /// The building whose outline holds `p`.
    pub fn building_containing(&self, p: Vec2) -> Option<usize> {
        self.buildings.iter().position(|b| b.outline.contains(p))
    }

    /// Every wall with its building: outlines minus entrances, interior
    /// walls (not the arena's sides).
    pub fn walls(&self) -> Vec<(usize, Segment)> {
        self.buildings
            .iter()
            .enumerate()
            .flat_map(|(i, b)| b.walls().into_iter().map(move |w| (i, w)))
            .collect()
    }

    /// The subject spots in building `b`, as indices into
    /// [`Map::subject_spots`].
    pub fn spots_in(&self, b: usize) -> Vec<usize> {
        (0..self.subject_spots.len())
            .filter(|&i| self.subject_spots[i].building == b)
            .collect()
    }

    /// The markers of building `b`.
    pub fn markers_of(&self, b: usize) -> impl Iterator<Item = Vec2> + '_ {
        self.markers
            .iter()
            .filter(move |m| m.building == b)
            .map(|m| m.position)
    }

    /// Up to `n` starting points in the base, `spacing` apart: the points
    /// of a square grid of step `spacing` centred on the base's centre that
    /// lie in the base and outside every building, nearest the centre
    /// first (ties by y, then x). Fewer than `n` if the base is too small.
    pub fn base_positions(&self, n: usize, spacing: f64) -> Vec<Vec2> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Vec::new();
        }
        let c = self.base.center();
        let extent = match &self.base {
            Zone::Disc { radius, .. } => *radius,
            Zone::Polygon(p) => p
                .vertices
                .iter()
                .map(|v| (v - c).norm())
                .fold(0.0, f64::max),
        };
        let k = (extent / spacing).ceil() as i64;
        let mut points: Vec<Vec2> = (-k..=k)
            .flat_map(|i| (-k..=k).map(move |j| c + Vec2::new(i as f64, j as f64) * spacing))
            .filter(|&p| self.base.contains(p) && self.building_containing(p).is_none())
            .collect();
        points.sort_by(|a, b| {
            let key = |p: &Vec2| ((p - c).norm(), p.y, p.x);
            let (ka, kb) = (key(a), key(b));
            ka.0.total_cmp(&kb.0)
                .then(ka.1.total_cmp(&kb.1))
                .then(ka.2.total_cmp(&kb.2))
        });
        points.truncate(n);
        points
    }

    /// The target building and the subject's spot for `seed`: the same seed
    /// gives the same choice on every machine; over seeds every candidate
    /// and every spot of it comes up (splitmix64 of the seed picks the
    /// building, of the next state the spot).
    pub fn choose_target(&self, seed: u64) -> TargetChoice {
        let mut rng = SplitMix64::new(seed);
        let pick = rng.next_u64() % self.target_candidates.len() as u64;
        let building = self.target_candidates[pick as usize];
        let spots = self.spots_in(building);
        let spot = spots[(rng.next_u64() % spots.len() as u64) as usize];
        TargetChoice {
            seed,
            building,
            name: self.buildings[building].name.clone(),
            spot,
            subject: self.subject_spots[spot].position,
        }
    }
}
