//! The map file as written: serde structs mirroring the TOML, with
//! `toml::Spanned` on every value an error may need to point at.
//!
//! Nothing here is checked beyond what serde checks (types, required
//! fields, unknown fields); [`super::validate`] turns a [`MapFile`] into a
//! [`super::Map`] or a located [`crate::SourceError`]. Going the other way,
//! [`MapFile::from_map`] writes a [`super::Map`] back in the same format
//! (spans empty), which is how maps round-trip.

use super::{Building, Map, SubjectParams, Zone};
use crate::geometry::{Polygon, Segment, Vec2};
use serde::{Deserialize, Serialize};
use toml::Spanned;

/// `[x, y]` in metres.
pub(crate) type Point = [f64; 2];

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MapFile {
    pub name: Spanned<String>,
    pub target_candidates: Spanned<Vec<Spanned<String>>>,
    pub arena: Spanned<ArenaFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<Spanned<SensingFile>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subject: Option<Spanned<SubjectFile>>,
    pub base: Spanned<ZoneFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safe_zone: Option<Spanned<ZoneFile>>,
    pub buildings: Vec<Spanned<BuildingFile>>,
    #[serde(default)]
    pub markers: Vec<Spanned<PlacedFile>>,
    #[serde(default)]
    pub subject_spots: Vec<Spanned<PlacedFile>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ArenaFile {
    pub min: Spanned<Point>,
    pub max: Spanned<Point>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensingFile {
    pub radius: Spanned<f64>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SubjectFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<Spanned<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<Spanned<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub escort_radius: Option<Spanned<f64>>,
}

/// A disc (`center` + `radius`) or a `polygon`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ZoneFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<Spanned<Point>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<Spanned<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Spanned<Vec<Point>>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BuildingFile {
    pub name: Spanned<String>,
    pub outline: Spanned<Vec<Point>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entrance: Option<Spanned<[Point; 2]>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interior_walls: Vec<Spanned<[Point; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inset: Option<Spanned<InsetFile>>,
}

/// `[buildings.inset]`: the building at robot scale ([`super::Inset`]).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InsetFile {
    pub yard: Spanned<Vec<Point>>,
    pub outline: Spanned<Vec<Point>>,
    pub entrance: Spanned<[Point; 2]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interior_walls: Vec<Spanned<[Point; 2]>>,
    pub safe_zone: Spanned<ZoneFile>,
}

/// A point that belongs to a building: a marker or a subject spot.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlacedFile {
    pub building: Spanned<String>,
    pub position: Spanned<Point>,
}

fn s<T>(value: T) -> Spanned<T> {
    Spanned::new(0..0, value)
}

fn p(v: Vec2) -> Point {
    [v.x, v.y]
}

fn seg(w: &Segment) -> Spanned<[Point; 2]> {
    s([p(w.a), p(w.b)])
}

fn zone(z: &Zone) -> Spanned<ZoneFile> {
    s(match z {
        Zone::Disc { center, radius } => ZoneFile {
            center: Some(s(p(*center))),
            radius: Some(s(*radius)),
            polygon: None,
        },
        Zone::Polygon(poly) => ZoneFile {
            center: None,
            radius: None,
            polygon: Some(polygon(poly)),
        },
    })
}

impl MapFile {
    /// The file that reads back as `map`.
    pub(crate) fn from_map(map: &Map) -> MapFile {
        let name_of = |b: usize| s(map.buildings[b].name.clone());
        let placed = |building: usize, position: Vec2| {
            s(PlacedFile {
                building: name_of(building),
                position: s(p(position)),
            })
        };
        let SubjectParams {
            radius,
            max_speed,
            escort_radius,
        } = map.subject;
        MapFile {
            name: s(map.name.clone()),
            target_candidates: s(map.target_candidates.iter().map(|&b| name_of(b)).collect()),
            arena: s(ArenaFile {
                min: s(p(map.arena.min)),
                max: s(p(map.arena.max)),
            }),
            sensing: Some(s(SensingFile {
                radius: s(map.sensing_radius),
            })),
            subject: Some(s(SubjectFile {
                radius: Some(s(radius)),
                max_speed: Some(s(max_speed)),
                escort_radius: Some(s(escort_radius)),
            })),
            base: zone(&map.base),
            safe_zone: map.safe_zone.as_ref().map(zone),
            buildings: map.buildings.iter().map(building).collect(),
            markers: map
                .markers
                .iter()
                .map(|m| placed(m.building, m.position))
                .collect(),
            subject_spots: map
                .subject_spots
                .iter()
                .map(|m| placed(m.building, m.position))
                .collect(),
        }
    }
}

fn building(b: &Building) -> Spanned<BuildingFile> {
    s(BuildingFile {
        name: s(b.name.clone()),
        outline: polygon(&b.outline),
        entrance: b.entrance.as_ref().map(seg),
        interior_walls: b.interior_walls.iter().map(seg).collect(),
        inset: b.inset.as_ref().map(|i| {
            s(InsetFile {
                yard: polygon(&i.yard),
                outline: polygon(&i.outline),
                entrance: seg(&i.entrance),
                interior_walls: i.interior_walls.iter().map(seg).collect(),
                safe_zone: zone(&i.safe_zone),
            })
        }),
    })
}

fn polygon(poly: &Polygon) -> Spanned<Vec<Point>> {
    s(poly.vertices.iter().copied().map(p).collect())
}
