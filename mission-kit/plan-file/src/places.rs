//! Places on the map a plan may name instead of coordinates ([`PointDoc`],
//! `building = "…"`), and `$<fact>`, a building known only at run time:
//! `$target`, the building the team is looking for, or a decided fact
//! such as `$search-1.team-1`, the building FIND's first round gave
//! team-1 ([`behaviors::BuildingRound`]).
//!
//! A [`Places`] answers for given values of such facts (or none yet).
//! Asked for a fact it has no value for, it fails and remembers which
//! ([`Places::wanted`]): the stage builder then builds the behavior once
//! per value the fact may take and wraps the variants in a
//! [`behaviors::ByFact`] on it.

use super::doc::PointDoc;
use behaviors::Absent;
use behaviors::voronoi::Domain;
use mission_kit::geometry::{Polygon, Segment, Vec2, cross};
use mission_kit::map::{Building, DoorFrame, Inset, Map};
use std::cell::RefCell;
use std::collections::BTreeMap;

/// The word that stands for the target building.
pub const TARGET: &str = "$target";

/// Half the width (m) of the thin hole an interior wall cuts out of a
/// coverage domain, and how far its ends stay off the outline (so the
/// hole lies strictly inside the domain, as [`Domain`] requires).
const WALL_HOLE_HALF_WIDTH: f64 = 0.01;
const WALL_HOLE_END_GAP: f64 = 0.005;

/// A fact that names a building, which a plan may write `$<fact>` for.
#[derive(Clone, Debug)]
pub(super) struct BuildingFact {
    /// The buildings it may name.
    pub values: Vec<String>,
    /// `None` for a sensed fact (`target`); for a decided one, what its
    /// branch does without a value ([`behaviors::ByFact::decided`]).
    pub decided: Option<Absent>,
}

/// Fact name (without the `$`) → what it may be.
pub(super) type BuildingFacts = BTreeMap<String, BuildingFact>;

/// The map a plan names (if any) and the values its facts have.
pub(super) struct Places<'a> {
    map: Option<&'a Map>,
    facts: Option<&'a BuildingFacts>,
    bound: BTreeMap<String, String>,
    wanted: RefCell<Option<String>>,
}

impl<'a> Places<'a> {
    /// Places on `map`, naming no fact.
    pub fn new(map: Option<&'a Map>) -> Self {
        Places {
            map,
            facts: None,
            bound: BTreeMap::new(),
            wanted: RefCell::new(None),
        }
    }

    /// Places on `map` that may name `facts`, those in `bound` with the
    /// value given.
    pub fn with_facts(
        map: Option<&'a Map>,
        facts: &'a BuildingFacts,
        bound: BTreeMap<String, String>,
    ) -> Self {
        Places {
            facts: Some(facts),
            bound,
            ..Places::new(map)
        }
    }

    /// The first fact a lookup asked for while it had no value.
    pub fn wanted(&self) -> Option<String> {
        self.wanted.borrow().clone()
    }

    /// The building `$<fact>` names, for `reference` = `<fact>`.
    fn fact(&self, reference: &str, what: &str) -> Result<&str, String> {
        let known = || {
            let names: Vec<String> = (self.facts.into_iter().flat_map(|f| f.keys()))
                .map(|k| format!("${k}"))
                .collect();
            if names.is_empty() {
                "none here".to_string()
            } else {
                names.join(", ")
            }
        };
        if !self.facts.is_some_and(|f| f.contains_key(reference)) {
            return Err(format!(
                "{what} names `${reference}`, which is not a fact of the plan naming a building \
                 (known: {})",
                known()
            ));
        }
        match self.bound.get(reference) {
            Some(v) => Ok(v),
            None => {
                self.wanted
                    .borrow_mut()
                    .get_or_insert(reference.to_string());
                Err(format!(
                    "{what} names `${reference}`, which is only known at run time"
                ))
            }
        }
    }

    /// `$<fact>.<part>` split at the longest fact name the plan knows
    /// (fact names may hold dots): `(fact, part)`, the part `None` for a
    /// bare `$<fact>`.
    fn split_fact<'p>(&self, reference: &'p str) -> (&'p str, Option<&'p str>) {
        let known = |f: &str| self.facts.is_some_and(|t| t.contains_key(f));
        let mut at = reference.len();
        loop {
            if known(&reference[..at]) {
                return match at == reference.len() {
                    true => (reference, None),
                    false => (&reference[..at], Some(&reference[at + 1..])),
                };
            }
            match reference[..at].rfind('.') {
                Some(i) => at = i,
                None => return (reference, None),
            }
        }
    }

    fn map(&self, what: &str) -> Result<&'a Map, String> {
        self.map.ok_or_else(|| {
            format!("{what} names a place on a map, but the plan has no `mission.map`")
        })
    }

    /// The building called `name` (or the one a `$<fact>` names).
    pub fn building(&self, name: &str, what: &str) -> Result<&'a Building, String> {
        let map = self.map(what)?;
        let name = match name.strip_prefix('$') {
            Some(reference) => self.fact(reference, what)?,
            None => name,
        };
        map.building_index(name)
            .map(|i| &map.buildings[i])
            .ok_or_else(|| {
                let known: Vec<&str> = map.buildings.iter().map(|b| b.name.as_str()).collect();
                format!(
                    "{what}: the map has no building `{name}`; buildings: {}, or {TARGET}",
                    known.join(", ")
                )
            })
    }

    /// Whether the axes of `place` (the frame its offsets are in) are
    /// mirrored from the world's, as a door's front frame is for a door
    /// facing −y: counter-clockwise in them is clockwise in the world.
    pub fn mirrored(&self, place: &str, what: &str) -> Result<bool, String> {
        let (_, (x, y)) = self.place(place, what)?;
        Ok(cross(x, y) < 0.0)
    }

    /// A point as written: coordinates, a place, or a place and an offset.
    pub fn point(&self, p: &PointDoc, what: &str) -> Result<Vec2, String> {
        match p {
            PointDoc::Xy(xy) => finite(*xy, what),
            PointDoc::Place(place) => Ok(self.place(place, what)?.0),
            PointDoc::Offset { at, offset } => {
                let (origin, frame) = self.place(at, what)?;
                let d = finite(*offset, what)?;
                Ok(origin + frame.0 * d.x + frame.1 * d.y)
            }
            PointDoc::PerTarget(table) => {
                let map = self.map(what)?;
                let target = self.fact(&TARGET[1..], what)?;
                let candidates = || {
                    (map.target_candidates.iter())
                        .map(|&i| map.buildings[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                if let Some(key) = table.keys().find(|k| {
                    !map.target_candidates
                        .iter()
                        .any(|&i| &map.buildings[i].name == *k)
                }) {
                    return Err(format!(
                        "{what}: `{key}` is not a target candidate of the map; candidates: {}",
                        candidates()
                    ));
                }
                match table.get(target) {
                    Some(p) => self.point(p, what),
                    None => Err(format!(
                        "{what} gives no point for target `{target}`; give one per candidate: {}",
                        candidates()
                    )),
                }
            }
        }
    }

    /// A place and the frame its offsets are in (x axis, y axis).
    fn place(&self, place: &str, what: &str) -> Result<(Vec2, (Vec2, Vec2)), String> {
        let world = (Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0));
        let map = self.map(what)?;
        match place {
            "base" => return Ok((map.base.center(), world)),
            "safe-zone" => {
                return match &map.safe_zone {
                    Some(z) => Ok((z.center(), world)),
                    None => Err(format!(
                        "{what}: the map has no [safe_zone]: each of its insets has one, \
                         `<building>.safe-zone` or `$target.safe-zone`"
                    )),
                };
            }
            _ => {}
        }
        let (b, part) = match place.strip_prefix('$') {
            Some(reference) => {
                let (fact, part) = self.split_fact(reference);
                (
                    self.building(&place[..fact.len() + 1], what)?,
                    part.unwrap_or("center"),
                )
            }
            None => match place.rsplit_once('.') {
                Some((b, p)) => (self.building(b, what)?, p),
                None => (self.building(place, what)?, "center"),
            },
        };
        match part {
            "center" => Ok((b.outline.centroid(), world)),
            "entrance" | "front" => {
                let Some(door) = b.entrance else {
                    return Err(format!("{what}: building `{}` has no entrance", b.name));
                };
                Ok(door_axes(DoorFrame::of(&b.outline, door), part == "front"))
            }
            "inset-entrance" | "inset-front" => {
                let Some(inset) = &b.inset else {
                    return Err(format!("{what}: building `{}` has no inset", b.name));
                };
                let f = DoorFrame::of(&inset.outline, inset.entrance);
                Ok(door_axes(f, part == "inset-front"))
            }
            "inset" => match &b.inset {
                Some(inset) => Ok((inset.outline.centroid(), world)),
                None => Err(format!("{what}: building `{}` has no inset", b.name)),
            },
            "safe-zone" => match map
                .building_index(&b.name)
                .and_then(|i| map.safe_zone_of(i))
            {
                Some(z) => Ok((z.center(), world)),
                None => Err(format!("{what}: the map has no safe zone for `{}`", b.name)),
            },
            other => Err(format!(
                "{what}: `{place}`: `{other}` is not a part of a building; expected `center`, \
                 `entrance`, `front`, `safe-zone`, `inset`, `inset-entrance` or `inset-front`"
            )),
        }
    }

    /// A building's rooms: its inset's outline if it has one, else its own.
    pub fn rooms(&self, name: &str, what: &str) -> Result<Polygon, String> {
        Ok(self.building(name, what)?.rooms().clone())
    }

    /// The yard of a building's inset.
    pub fn yard(&self, name: &str, what: &str) -> Result<Polygon, String> {
        let b = self.building(name, what)?;
        match &b.inset {
            Some(inset) => Ok(inset.yard.clone()),
            None => Err(format!(
                "{what}: building `{}` has no inset, so no yard",
                b.name
            )),
        }
    }

    /// A polygon given as `outline` points or as a `building`'s outline.
    pub fn outline(
        &self,
        outline: &Option<Vec<[f64; 2]>>,
        building: &Option<String>,
        what: &str,
    ) -> Result<Polygon, String> {
        match (outline, building) {
            (Some(points), None) => super::behavior::polygon(points, what.trim_matches('`')),
            (None, Some(name)) => Ok(self.building(name, what)?.outline.clone()),
            (Some(_), Some(_)) => Err(format!("give {what} or `building`, not both")),
            (None, None) => Err(format!("missing field: give {what} or `building`")),
        }
    }

    /// Building `name`'s index and its inset, for a hand-over.
    pub fn inset(&self, name: &str, what: &str) -> Result<(u16, &'a Inset), String> {
        let map = self.map(what)?;
        let b = self.building(name, what)?;
        let Some(inset) = &b.inset else {
            return Err(format!(
                "{what}: building `{}` has no inset; a hand-over needs one ([buildings.inset] \
                 in the map)",
                b.name
            ));
        };
        let index = map
            .building_index(&b.name)
            .and_then(|i| u16::try_from(i).ok());
        Ok((
            index.ok_or_else(|| format!("{what}: too many buildings"))?,
            inset,
        ))
    }

    /// The coverage domain of a building: its rooms' outline (its inset's,
    /// if it has one), each interior wall
    /// a thin hole (the robots' wall rows keep them off the wall itself;
    /// the hole makes the cells respect the rooms).
    pub fn building_domain(&self, name: &str, what: &str) -> Result<Domain, String> {
        let b = self.building(name, what)?;
        let walls = b
            .inset
            .as_ref()
            .map_or(&b.interior_walls, |i| &i.interior_walls);
        let holes = walls.iter().map(wall_hole).collect();
        Domain::new(b.rooms().clone(), holes).map_err(|e| format!("{what}: {e}"))
    }
}

/// A door's origin and offset axes: the door's frame (x to the right of
/// someone walking out, y out), or with `front` its x axis turned to the
/// world's +x where the door's own points −x: the same offsets then
/// mean the same side of the door in a row of buildings facing one
/// street and in the mirrored row across it.
fn door_axes(f: DoorFrame, front: bool) -> (Vec2, (Vec2, Vec2)) {
    let along = if front && f.along.x < 0.0 {
        -f.along
    } else {
        f.along
    };
    (f.origin, (along, f.out))
}

fn finite([x, y]: [f64; 2], what: &str) -> Result<Vec2, String> {
    if x.is_finite() && y.is_finite() {
        Ok(Vec2::new(x, y))
    } else {
        Err(format!("{what} must be finite, got [{x}, {y}]"))
    }
}

/// A thin rectangle around a wall, its ends pulled in off the outline.
fn wall_hole(w: &Segment) -> Polygon {
    let d = (w.b - w.a).normalize();
    let n = Vec2::new(-d.y, d.x) * WALL_HOLE_HALF_WIDTH;
    let (a, b) = (w.a + d * WALL_HOLE_END_GAP, w.b - d * WALL_HOLE_END_GAP);
    Polygon::new(vec![a - n, b - n, b + n, a + n])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> Map {
        let path = test_support::fixtures::path("maps/one-scale.toml");
        Map::load(path).unwrap()
    }

    /// `target` and a decided `search-1.team-1`, over every building.
    fn facts(m: &Map) -> BuildingFacts {
        let all: Vec<String> = m.buildings.iter().map(|b| b.name.clone()).collect();
        BuildingFacts::from([
            (
                "target".to_string(),
                BuildingFact {
                    values: all.clone(),
                    decided: None,
                },
            ),
            (
                "search-1.team-1".to_string(),
                BuildingFact {
                    values: all,
                    decided: Some(Absent::Done),
                },
            ),
        ])
    }

    #[test]
    fn places_resolve_on_a_map() {
        let m = map();
        let known = facts(&m);
        let p = Places::with_facts(Some(&m), &known, BTreeMap::new());
        assert_eq!(
            p.point(&PointDoc::Place("base".into()), "goal").unwrap(),
            m.base.center()
        );
        // The north building's door is on its south wall (y = 0.4): out is -y,
        // and right of someone walking out (facing south) is west.
        let q = PointDoc::Offset {
            at: "north.entrance".into(),
            offset: [0.1, 0.3],
        };
        let v = p.point(&q, "goal").unwrap();
        assert!(
            (v - Vec2::new(0.2 - 0.1, 0.4 - 0.3)).norm() < 1e-12,
            "{v:?}"
        );
        assert_eq!(p.wanted(), None);
        assert!(
            p.point(&PointDoc::Place("$target.entrance".into()), "goal")
                .is_err()
        );
        assert_eq!(p.wanted().as_deref(), Some("target"));
        let bound = |fact: &str, v: &str| BTreeMap::from([(fact.to_string(), v.to_string())]);
        let t = Places::with_facts(Some(&m), &known, bound("target", "south-east"));
        let v = t
            .point(&PointDoc::Place("$target.entrance".into()), "goal")
            .unwrap();
        assert!((v - Vec2::new(2.2, -0.4)).norm() < 1e-12);
        // A fact name with dots, bare and with a part.
        let d = Places::with_facts(Some(&m), &known, bound("search-1.team-1", "south-east"));
        let door = d.point(&PointDoc::Place("$search-1.team-1.entrance".into()), "goal");
        assert_eq!(door.unwrap(), v);
        let centre = d.point(&PointDoc::Place("$search-1.team-1".into()), "goal");
        let se = &m.buildings[m.building_index("south-east").unwrap()];
        assert_eq!(centre.unwrap(), se.outline.centroid());
        let q = Places::with_facts(Some(&m), &known, BTreeMap::new());
        assert!(
            q.point(&PointDoc::Place("$search-1.team-1.entrance".into()), "goal")
                .is_err()
        );
        assert_eq!(q.wanted().as_deref(), Some("search-1.team-1"));
        let err = q
            .point(&PointDoc::Place("$search-2.team-1".into()), "goal")
            .unwrap_err();
        assert!(
            err.contains("`$search-2.team-1`, which is not a fact") && err.contains("$target"),
            "{err}"
        );
        let err = p
            .point(&PointDoc::Place("nowhere.entrance".into()), "goal")
            .unwrap_err();
        assert!(err.contains("no building `nowhere`"), "{err}");
        let err = p
            .point(&PointDoc::Place("south.entrance".into()), "goal")
            .unwrap_err();
        assert!(err.contains("has no entrance"), "{err}");
        let none = Places::new(None);
        assert!(
            none.point(&PointDoc::Place("base".into()), "goal")
                .unwrap_err()
                .contains("mission.map")
        );
    }

    #[test]
    fn a_building_domain_has_its_rooms() {
        let m = map();
        let p = Places::new(Some(&m));
        let d = p.building_domain("north", "domain").unwrap();
        let outline = m.buildings[m.building_index("north").unwrap()]
            .outline
            .area();
        assert!(
            d.area() < outline && d.area() > outline - 0.02,
            "{}",
            d.area()
        );
    }
}
