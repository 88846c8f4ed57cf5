//! Places on the map a plan may name instead of coordinates ([`PointDoc`],
//! `building = "…"`), and `$target`, the building the team is looking for.
//!
//! A [`Places`] answers for one value of `$target` (or none yet). Asked
//! for `$target` when it has none, it fails and remembers that it was
//! asked ([`Places::wanted_target`]): the stage builder then builds the
//! behavior once per target candidate of the map and wraps the variants in
//! a [`behaviors::ByFact`] on the `target` fact.

use super::doc::PointDoc;
use behaviors::voronoi::Domain;
use mission_kit::geometry::{Polygon, Segment, Vec2};
use mission_kit::map::{Building, DoorFrame, Inset, Map};
use std::cell::Cell;

/// The word that stands for the target building.
pub const TARGET: &str = "$target";

/// Half the width (m) of the thin hole an interior wall cuts out of a
/// coverage domain, and how far its ends stay off the outline (so the
/// hole lies strictly inside the domain, as [`Domain`] requires).
const WALL_HOLE_HALF_WIDTH: f64 = 0.01;
const WALL_HOLE_END_GAP: f64 = 0.005;

/// The map a plan names (if any) and the value `$target` has.
pub(super) struct Places<'a> {
    map: Option<&'a Map>,
    target: Option<&'a str>,
    wanted_target: Cell<bool>,
}

impl<'a> Places<'a> {
    pub fn new(map: Option<&'a Map>, target: Option<&'a str>) -> Self {
        Places {
            map,
            target,
            wanted_target: Cell::new(false),
        }
    }

    /// Whether a lookup asked for `$target` while it had no value.
    pub fn wanted_target(&self) -> bool {
        self.wanted_target.get()
    }

    fn map(&self, what: &str) -> Result<&'a Map, String> {
        self.map.ok_or_else(|| {
            format!("{what} names a place on a map, but the plan has no `mission.map`")
        })
    }

    /// The building called `name` (or `$target`'s).
    pub fn building(&self, name: &str, what: &str) -> Result<&'a Building, String> {
        let map = self.map(what)?;
        let name = if name == TARGET {
            match self.target {
                Some(t) => t,
                None => {
                    self.wanted_target.set(true);
                    return Err(format!(
                        "{what} names `{TARGET}`, which is only known at run time"
                    ));
                }
            }
        } else {
            name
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
                let Some(target) = self.target else {
                    self.wanted_target.set(true);
                    return Err(format!(
                        "{what} depends on the target, known only at run time"
                    ));
                };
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
        let (name, part) = match place.rsplit_once('.') {
            Some((b, p)) => (b, p),
            None => (place, "center"),
        };
        let b = self.building(name, what)?;
        match part {
            "center" => Ok((b.outline.centroid(), world)),
            "entrance" => {
                let Some(door) = b.entrance else {
                    return Err(format!("{what}: building `{}` has no entrance", b.name));
                };
                let f = DoorFrame::of(&b.outline, door);
                Ok((f.origin, (f.along, f.out)))
            }
            "safe-zone" => match map
                .building_index(&b.name)
                .and_then(|i| map.safe_zone_of(i))
            {
                Some(z) => Ok((z.center(), world)),
                None => Err(format!("{what}: the map has no safe zone for `{}`", b.name)),
            },
            other => Err(format!(
                "{what}: `{place}`: `{other}` is not a part of a building; expected `center`, \
                 `entrance` or `safe-zone`"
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
        let path = test_support::repo::path("missions/maps/securing-a-building.toml");
        Map::load(path).unwrap()
    }

    #[test]
    fn places_resolve_on_the_shipped_map() {
        let m = map();
        let p = Places::new(Some(&m), None);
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
        assert!(!p.wanted_target());
        assert!(
            p.point(&PointDoc::Place("$target.entrance".into()), "goal")
                .is_err()
        );
        assert!(p.wanted_target());
        let t = Places::new(Some(&m), Some("south-east"));
        let v = t
            .point(&PointDoc::Place("$target.entrance".into()), "goal")
            .unwrap();
        assert!((v - Vec2::new(2.2, -0.4)).norm() < 1e-12);
        let err = p
            .point(&PointDoc::Place("nowhere.entrance".into()), "goal")
            .unwrap_err();
        assert!(err.contains("no building `nowhere`"), "{err}");
        let err = p
            .point(&PointDoc::Place("south.entrance".into()), "goal")
            .unwrap_err();
        assert!(err.contains("has no entrance"), "{err}");
        let none = Places::new(None, None);
        assert!(
            none.point(&PointDoc::Place("base".into()), "goal")
                .unwrap_err()
                .contains("mission.map")
        );
    }

    #[test]
    fn a_building_domain_has_its_rooms() {
        let m = map();
        let p = Places::new(Some(&m), None);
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
