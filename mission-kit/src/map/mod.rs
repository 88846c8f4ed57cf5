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
//! # Insets: a building at the robots' scale
//!
//! A building may be drawn a second time, large, as its inset ([`Inset`];
//! the paper's zoomed-in map of the target building): then the building
//! itself is the small shape teams search, patrol and ring, its entrance
//! the door a team is handed over by, and its subject spots lie in the
//! inset. The top-level `[safe_zone]` is then optional: each inset has its
//! own. Added to a `[[buildings]]` table (this one of a map whose arena
//! reaches y = 3.0):
//!
//! ```toml
//! [buildings.inset]
//! # Walled ground inside the arena, apart from every building and yard.
//! yard = [[-1.5, 1.2], [1.5, 1.2], [1.5, 3.0], [-1.5, 3.0]]
//! # The building at robot scale, strictly inside the yard, with its door.
//! outline = [[-1.0, 1.8], [1.0, 1.8], [1.0, 2.9], [-1.0, 2.9]]
//! entrance = [[-0.3, 1.8], [0.3, 1.8]]
//! interior_walls = [[[0.0, 2.9], [0.0, 2.3]]]
//! # In the yard, clear of the building.
//! safe_zone = { polygon = [[1.0, 1.3], [1.4, 1.3], [1.4, 1.7], [1.0, 1.7]] }
//! ```
//!
//! # Walls
//!
//! Each building's walls are its outline's edges minus the entrance gap,
//! plus its interior walls, then its inset's walls and its yard's edges
//! ([`Map::walls`]); the arena's sides bound everything.
//!
//! # Layout
//! - this file: [`Map`] and its parts, loading, queries, [`TargetChoice`].
//! - `file`: the serde structs of the TOML, with spans.
//! - `validate`: file → [`Map`], every check and its message.
//! - `reach`: [`Map::reachable`], a grid flood fill for "can a robot of
//!   this radius drive from here to there".

mod file;
#[cfg(test)]
mod inset_tests;
mod reach;
#[cfg(test)]
mod tests;
mod validate;

use crate::geometry::{Polygon, Segment, Vec2};
use crate::rng::SplitMix64;
use crate::source::SourceError;
use serde::{Deserialize, Serialize};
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
    /// The gap in the outline robots enter by; both ends on one edge. With
    /// an [`Inset`], the door a team is handed over by.
    pub entrance: Option<Segment>,
    /// Walls inside the outline.
    pub interior_walls: Vec<Segment>,
    /// The building drawn again at the robots' scale (see [`Inset`]).
    pub inset: Option<Inset>,
}

/// A building drawn again at the robots' scale: the paper's "zoomed-in
/// map of the target building" (Pierpaoli et al., Section V, where FIND
/// and ISOLATE run on a neighbourhood-scale map and RESCUE and
/// FOLLOW-THROUGH on the target building's own map).
///
/// The inset lives in the same world, in a walled `yard` of the arena that
/// no robot drives into: a team enters it only by being handed over from
/// the small building's door to the inset's door ([`Map::hand_over_in`]),
/// rigidly, so a formation arrives as it left. Inside are the building's
/// rooms (outline, entrance, interior walls) and the subject's spots; the
/// yard holds the safe zone the subject is brought to.
#[derive(Clone, Debug, PartialEq)]
pub struct Inset {
    /// The walled ground around the building (a simple polygon inside
    /// the arena); its edges are walls.
    pub yard: Polygon,
    /// The building at robot scale, strictly inside the yard.
    pub outline: Polygon,
    /// The door, on one edge of `outline`.
    pub entrance: Segment,
    pub interior_walls: Vec<Segment>,
    /// Where the subject is safe: in the yard, outside the building.
    pub safe_zone: Zone,
}

impl Inset {
    /// The building's walls (outline minus the door, then the interior
    /// walls), as [`Building::walls`] gives them for a building.
    pub fn walls(&self) -> Vec<Segment> {
        walls_of(&self.outline, Some(self.entrance), &self.interior_walls)
    }
}

/// A door's frame: the origin at the middle of the gap, `out` the unit
/// normal pointing out of the building, `along` the unit vector along the
/// gap to the right of someone walking out (so (along, out) is right-handed
/// like (x, y)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DoorFrame {
    pub origin: Vec2,
    pub along: Vec2,
    pub out: Vec2,
}

impl DoorFrame {
    /// The frame of `gap` in `outline` (the gap lies on one of its edges).
    pub fn of(outline: &Polygon, gap: Segment) -> DoorFrame {
        let origin = (gap.a + gap.b) / 2.0;
        let d = (gap.b - gap.a).normalize();
        let normal = Vec2::new(-d.y, d.x);
        // A point 1 mm off the middle of the gap: inside or out?
        let probe = origin + normal * 1e-3;
        let out = if outline.contains(probe) {
            -normal
        } else {
            normal
        };
        // (along, out) right-handed: along = out rotated by −90°.
        let along = Vec2::new(out.y, -out.x);
        DoorFrame { origin, along, out }
    }

    /// `p` in this frame's coordinates.
    pub fn local(&self, p: Vec2) -> Vec2 {
        let d = p - self.origin;
        Vec2::new(d.dot(&self.along), d.dot(&self.out))
    }

    /// The point whose coordinates in this frame are `q`.
    pub fn global(&self, q: Vec2) -> Vec2 {
        self.origin + self.along * q.x + self.out * q.y
    }
}

/// A robot's request to be handed over, carried in its command each tick
/// it waits (the world's side: crate `world`, module `hand_over`).
///
/// The world moves a team once every one of its members asks for the same
/// move on the same tick: as many robots asking for (`building`,
/// `inward`) with the same `team_size` as that size. A robot that is not
/// a member (a lost one, left out of the live team by its teammates) is
/// not counted and not moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct HandOverAsk {
    /// Index into [`Map::buildings`].
    pub building: u16,
    /// Into the inset (from the building's door) or out of it.
    pub inward: bool,
    /// How many robots move together.
    pub team_size: u16,
}

/// The hand-over of a team between a building's door and its inset's
/// ([`Map::hand_over_in`]): the rigid motion of the plane that takes the
/// one door's frame onto the other's, so a point 0.3 m out from the first
/// door and 0.1 m to its right lands 0.3 m out from the second and 0.1 m
/// to its right, and a formation keeps its shape and its bearing to the
/// door.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HandOver {
    pub from: DoorFrame,
    pub to: DoorFrame,
}

impl HandOver {
    /// Where `p` goes.
    pub fn point(&self, p: Vec2) -> Vec2 {
        self.to.global(self.from.local(p))
    }

    /// What a heading turns by (rad, in (−π, π]).
    pub fn turn(&self) -> f64 {
        crate::geometry::cross(self.from.out, self.to.out).atan2(self.from.out.dot(&self.to.out))
    }

    /// The way back.
    pub fn inverse(&self) -> HandOver {
        HandOver {
            from: self.to,
            to: self.from,
        }
    }
}

impl Building {
    /// The outline's edges with the entrance cut out, then the interior
    /// walls (the inset's walls are [`Inset::walls`]).
    pub fn walls(&self) -> Vec<Segment> {
        walls_of(&self.outline, self.entrance, &self.interior_walls)
    }

    /// The entrance's width (m), 0 without one.
    pub fn entrance_width(&self) -> f64 {
        self.entrance.map_or(0.0, |g| (g.b - g.a).norm())
    }

    /// Where the building's rooms are: the inset's outline if it has one,
    /// else its own (the subject waits in there).
    pub fn rooms(&self) -> &Polygon {
        self.inset.as_ref().map_or(&self.outline, |i| &i.outline)
    }

    /// The outward unit normal of the outline's edge that `p` lies on
    /// (the first such edge), e.g. the way a marker painted there faces.
    pub fn facing(&self, p: Vec2) -> Option<Vec2> {
        let edge = self.outline.edges().find(|e| on_segment(e, p))?;
        Some(DoorFrame::of(&self.outline, edge).out)
    }

    /// The walls of [`Building::rooms`].
    pub fn room_walls(&self) -> Vec<Segment> {
        self.inset
            .as_ref()
            .map_or_else(|| self.walls(), Inset::walls)
    }
}

/// `outline`'s edges with `gap` cut out of the edge it lies on, then
/// `interior`.
fn walls_of(outline: &Polygon, gap: Option<Segment>, interior: &[Segment]) -> Vec<Segment> {
    let mut out = Vec::new();
    for e in outline.edges() {
        match gap.filter(|g| on_segment(&e, g.a) && on_segment(&e, g.b)) {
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
    out.extend(interior.iter().copied());
    out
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
    /// Where the subject is safe, for target candidates without an inset
    /// (each inset has its own: [`Map::safe_zone_of`]). `None` when every
    /// candidate has an inset.
    pub safe_zone: Option<Zone>,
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
    /// walls, then each inset's walls and its yard's edges, building by
    /// building (not the arena's sides).
    pub fn walls(&self) -> Vec<(usize, Segment)> {
        self.buildings
            .iter()
            .enumerate()
            .flat_map(|(i, b)| {
                let inset = b.inset.iter().flat_map(|inset| {
                    let yard = inset.yard.edges().collect::<Vec<_>>();
                    inset.walls().into_iter().chain(yard)
                });
                b.walls().into_iter().chain(inset).map(move |w| (i, w))
            })
            .collect()
    }

    /// The building whose inset's yard holds `p`.
    pub fn yard_containing(&self, p: Vec2) -> Option<usize> {
        (self.buildings.iter()).position(|b| b.inset.as_ref().is_some_and(|i| i.yard.contains(p)))
    }

    /// The hand-over from building `b`'s door to its inset's door, if it
    /// has an inset ([`HandOver`]; its [`HandOver::inverse`] is the way
    /// out).
    pub fn hand_over_in(&self, b: usize) -> Option<HandOver> {
        let building = self.buildings.get(b)?;
        let (inset, door) = (building.inset.as_ref()?, building.entrance?);
        Some(HandOver {
            from: DoorFrame::of(&building.outline, door),
            to: DoorFrame::of(&inset.outline, inset.entrance),
        })
    }

    /// Where the subject is safe when building `b` is the target: its
    /// inset's safe zone, else the map's.
    pub fn safe_zone_of(&self, b: usize) -> Option<&Zone> {
        match self.buildings.get(b).and_then(|b| b.inset.as_ref()) {
            Some(inset) => Some(&inset.safe_zone),
            None => self.safe_zone.as_ref(),
        }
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
        self.choose_target_in(seed, None)
    }

    /// As [`Map::choose_target`], with the building given (an index into
    /// [`Map::buildings`], a target candidate: `mission.target`): the seed
    /// then picks only the subject's spot, from the same state as when it
    /// picks both.
    pub fn choose_target_in(&self, seed: u64, building: Option<usize>) -> TargetChoice {
        let mut rng = SplitMix64::new(seed);
        let pick = rng.next_u64() % self.target_candidates.len() as u64;
        let building = building.unwrap_or(self.target_candidates[pick as usize]);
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
