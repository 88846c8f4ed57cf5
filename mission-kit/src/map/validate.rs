//! From the file as written ([`MapFile`]) to a checked [`Map`], or the
//! first problem found, located at the value at fault.
//!
//! Checks, in this order: the arena; the sensing and subject numbers; each
//! building (unique name, a simple outline inside the arena and clear of
//! the buildings before it, an entrance on one of its edges, interior walls
//! inside it, and an inset's yard inside the arena, its building strictly
//! inside the yard with a door and interior walls, its safe zone in the
//! yard clear of the building; yards apart from every outline and yard);
//! the base and the (optional) safe zone, on open ground; the target
//! candidates (known names, each with an entrance, and an inset or the
//! map's safe zone); markers (known building, on its outline); subject
//! spots (inside the named candidate building's rooms, its inset's if it
//! has one, clear of their walls); and last that every candidate has a
//! marker and a spot.

use super::file::{BuildingFile, InsetFile, MapFile, PlacedFile, Point, ZoneFile};
use super::{Building, DEFAULT_SENSING_RADIUS, Inset, Map, Placed, Rect, SubjectParams, Zone};
use crate::geometry::{Polygon, Segment, Vec2};
use crate::source::SourceError;
use std::ops::Range;
use toml::Spanned;

struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

type R<T> = Result<T, SourceError>;

impl Ctx<'_> {
    fn err<T>(&self, span: Range<usize>, message: impl Into<String>) -> R<T> {
        Err(SourceError::at(self.file, self.text, span, message))
    }

    fn line(&self, span: &Range<usize>) -> usize {
        crate::source::Location::of(self.text, span.start).line
    }

    fn point(&self, what: &str, p: &Spanned<Point>) -> R<Vec2> {
        self.finite_point(what, *p.get_ref(), p.span())
    }

    fn finite_point(&self, what: &str, p: Point, span: Range<usize>) -> R<Vec2> {
        if p.iter().all(|x| x.is_finite()) {
            Ok(Vec2::new(p[0], p[1]))
        } else {
            self.err(
                span,
                format!("{what}: expected finite numbers, got [{}, {}]", p[0], p[1]),
            )
        }
    }

    fn positive(&self, what: &str, x: &Spanned<f64>) -> R<f64> {
        let v = *x.get_ref();
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            self.err(
                x.span(),
                format!("{what}: expected a finite number > 0, got {v}"),
            )
        }
    }

    fn polygon(&self, what: &str, points: &Spanned<Vec<Point>>) -> R<Polygon> {
        let span = points.span();
        let vertices = points
            .get_ref()
            .iter()
            .map(|&p| self.finite_point(what, p, span.clone()))
            .collect::<R<Vec<Vec2>>>()?;
        if vertices.len() < 3 {
            return self.err(
                span,
                format!(
                    "{what}: expected at least 3 vertices, got {}",
                    vertices.len()
                ),
            );
        }
        let poly = Polygon::new(vertices);
        if !poly.is_simple() {
            let why = match first_crossing(&poly) {
                Some((i, j)) => format!("edges {i} and {j} cross"),
                None => "it folds back on itself or has no area".to_string(),
            };
            return self.err(
                span,
                format!(
                    "{what} is not a simple polygon ({why}); expected vertices in order \
                     around the shape, no edge touching a non-adjacent one"
                ),
            );
        }
        Ok(poly)
    }

    fn zone(&self, what: &str, z: &Spanned<ZoneFile>, arena: &Rect) -> R<Zone> {
        let zone = self.zone_shape(what, z)?;
        let inside = match &zone {
            Zone::Disc { center, radius } => {
                let r = Vec2::new(*radius, *radius);
                arena.contains(center - r) && arena.contains(center + r)
            }
            Zone::Polygon(p) => p.vertices.iter().all(|&v| arena.contains(v)),
        };
        if !inside {
            return self.err(z.span(), format!("{what} is not inside the arena"));
        }
        Ok(zone)
    }

    /// A disc or a polygon, unchecked against its surroundings.
    fn zone_shape(&self, what: &str, z: &Spanned<ZoneFile>) -> R<Zone> {
        Ok(
            match (
                &z.get_ref().center,
                &z.get_ref().radius,
                &z.get_ref().polygon,
            ) {
                (Some(c), Some(r), None) => Zone::Disc {
                    center: self.point(&format!("{what}.center"), c)?,
                    radius: self.positive(&format!("{what}.radius"), r)?,
                },
                (None, None, Some(p)) => {
                    Zone::Polygon(self.polygon(&format!("{what}.polygon"), p)?)
                }
                _ => {
                    return self.err(
                        z.span(),
                        format!(
                            "{what}: expected either `center` and `radius` (a disc) or `polygon`"
                        ),
                    );
                }
            },
        )
    }

    /// A door: two distinct points on one edge of `outline`.
    fn gap(&self, what: &str, e: &Spanned<[Point; 2]>, outline: &Polygon) -> R<Segment> {
        let a = self.finite_point(what, e.get_ref()[0], e.span())?;
        let c = self.finite_point(what, e.get_ref()[1], e.span())?;
        let on_one_edge = outline
            .edges()
            .any(|edge| super::on_segment(&edge, a) && super::on_segment(&edge, c));
        if a == c || !on_one_edge {
            return self.err(
                e.span(),
                format!(
                    "{what} {} .. {} is not on the building's outline; \
                     expected two distinct points on one edge of the outline",
                    fmt_point(a),
                    fmt_point(c)
                ),
            );
        }
        Ok(Segment::new(a, c))
    }

    /// Walls inside `outline` (`what` names the list, e.g. "building `x`:
    /// interior_walls").
    fn interior_walls(
        &self,
        what: &str,
        walls: &[Spanned<[Point; 2]>],
        outline: &Polygon,
    ) -> R<Vec<Segment>> {
        let mut out = Vec::new();
        for (i, w) in walls.iter().enumerate() {
            let what = format!("{what}[{i}]");
            let a = self.finite_point(&what, w.get_ref()[0], w.span())?;
            let c = self.finite_point(&what, w.get_ref()[1], w.span())?;
            let inside = inside_or_on(outline, a)
                && inside_or_on(outline, c)
                && outline.contains((a + c) / 2.0);
            if a == c || !inside {
                return self.err(
                    w.span(),
                    format!("{what}: expected two distinct points inside the building's outline"),
                );
            }
            out.push(Segment::new(a, c));
        }
        Ok(out)
    }

    /// `[buildings.inset]` of building `name`: a yard inside the arena, the
    /// building strictly inside the yard, its door and walls, and a safe
    /// zone in the yard outside the building.
    fn inset(&self, name: &str, f: &Spanned<InsetFile>, arena: &Rect) -> R<Inset> {
        let file = f.get_ref();
        let what = |part: &str| format!("building `{name}`: inset.{part}");
        let yard = self.polygon(&what("yard"), &file.yard)?;
        if let Some((i, v)) = (yard.vertices.iter().enumerate()).find(|(_, v)| !arena.contains(**v))
        {
            return self.err(
                file.yard.span(),
                format!(
                    "{}: vertex {i} {} is outside the arena {} .. {}; expected the yard inside \
                     the arena",
                    what("yard"),
                    fmt_point(*v),
                    fmt_point(arena.min),
                    fmt_point(arena.max)
                ),
            );
        }
        let outline = self.polygon(&what("outline"), &file.outline)?;
        let touches = outline
            .edges()
            .any(|e| yard.edges().any(|f| e.intersects(&f)));
        if touches || !outline.vertices.iter().all(|&v| yard.contains(v)) {
            return self.err(
                file.outline.span(),
                format!(
                    "{}: the building is not strictly inside its yard; expected an outline \
                     inside the yard sharing no point with the yard's edges",
                    what("outline")
                ),
            );
        }
        let entrance = self.gap(&what("entrance"), &file.entrance, &outline)?;
        let interior_walls =
            self.interior_walls(&what("interior_walls"), &file.interior_walls, &outline)?;
        let safe_zone = self.zone_shape(&what("safe_zone"), &file.safe_zone)?;
        let zone = safe_zone.polygon();
        if !zone.vertices.iter().all(|&v| yard.contains(v)) || overlap(&zone, &outline) {
            return self.err(
                file.safe_zone.span(),
                format!(
                    "{}: expected a zone inside the yard and clear of the building",
                    what("safe_zone")
                ),
            );
        }
        Ok(Inset {
            yard,
            outline,
            entrance,
            interior_walls,
            safe_zone,
        })
    }

    fn building_ref(&self, name: &Spanned<String>, buildings: &[Building]) -> R<usize> {
        match buildings.iter().position(|b| b.name == *name.get_ref()) {
            Some(i) => Ok(i),
            None => {
                let known: Vec<&str> = buildings.iter().map(|b| b.name.as_str()).collect();
                self.err(
                    name.span(),
                    format!(
                        "unknown building `{}`; expected one of: {}",
                        name.as_ref(),
                        known.join(", ")
                    ),
                )
            }
        }
    }
}

/// The first pair of non-adjacent edges of `poly` that share a point.
fn first_crossing(poly: &Polygon) -> Option<(usize, usize)> {
    let edges: Vec<Segment> = poly.edges().collect();
    let n = edges.len();
    for i in 0..n {
        for j in i + 2..n {
            if !(i == 0 && j == n - 1) && edges[i].intersects(&edges[j]) {
                return Some((i, j));
            }
        }
    }
    None
}

fn fmt_point(p: Vec2) -> String {
    format!("({}, {})", p.x, p.y)
}

/// Whether two simple polygons share any point.
fn overlap(a: &Polygon, b: &Polygon) -> bool {
    a.edges().any(|e| b.edges().any(|f| e.intersects(&f)))
        || a.vertices.iter().any(|&v| b.contains(v))
        || b.vertices.iter().any(|&v| a.contains(v))
}

/// Whether `p` is inside `poly` or on its boundary.
fn inside_or_on(poly: &Polygon, p: Vec2) -> bool {
    poly.contains(p) || poly.edges().any(|e| super::on_segment(&e, p))
}

pub(super) fn validate(file: &str, text: &str, raw: MapFile) -> R<Map> {
    let cx = Ctx { file, text };
    let arena = {
        let min = cx.point("arena.min", &raw.arena.get_ref().min)?;
        let max = cx.point("arena.max", &raw.arena.get_ref().max)?;
        if !(min.x < max.x && min.y < max.y) {
            return cx.err(
                raw.arena.span(),
                format!(
                    "arena: expected min < max in x and y, got min {} max {}",
                    fmt_point(min),
                    fmt_point(max)
                ),
            );
        }
        Rect { min, max }
    };
    let sensing_radius = match &raw.sensing {
        Some(s) => cx.positive("sensing.radius", &s.get_ref().radius)?,
        None => DEFAULT_SENSING_RADIUS,
    };
    let mut subject = SubjectParams::default();
    if let Some(s) = &raw.subject {
        let s = s.get_ref();
        for (field, name, value) in [
            (&s.radius, "subject.radius", &mut subject.radius),
            (&s.max_speed, "subject.max_speed", &mut subject.max_speed),
            (
                &s.escort_radius,
                "subject.escort_radius",
                &mut subject.escort_radius,
            ),
        ] {
            if let Some(x) = field {
                *value = cx.positive(name, x)?;
            }
        }
    }

    let mut buildings: Vec<Building> = Vec::new();
    let mut outline_spans: Vec<Range<usize>> = Vec::new();
    for b in &raw.buildings {
        buildings.push(building(
            &cx,
            &raw.buildings,
            &buildings,
            &outline_spans,
            &arena,
        )?);
        outline_spans.push(b.get_ref().outline.span());
    }
    if buildings.is_empty() {
        return cx.err(
            0..0,
            "no buildings: expected at least one [[buildings]] table",
        );
    }

    let base = cx.zone("base", &raw.base, &arena)?;
    let safe_zone = match &raw.safe_zone {
        Some(z) => Some((cx.zone("safe_zone", z, &arena)?, z.span())),
        None => None,
    };
    let zones = std::iter::once(("base", &base, raw.base.span())).chain(
        safe_zone
            .iter()
            .map(|(z, span)| ("safe_zone", z, span.clone())),
    );
    for (what, zone, span) in zones {
        let c = zone.center();
        let inside = |b: &&Building| {
            b.outline.contains(c) || b.inset.as_ref().is_some_and(|i| i.yard.contains(c))
        };
        if let Some(b) = buildings.iter().find(inside) {
            return cx.err(
                span,
                format!(
                    "{what}: its centre is inside building `{}` or its inset's yard; expected \
                     open ground",
                    b.name
                ),
            );
        }
    }
    let safe_zone = safe_zone.map(|(z, _)| z);

    let mut target_candidates = Vec::new();
    if raw.target_candidates.get_ref().is_empty() {
        return cx.err(
            raw.target_candidates.span(),
            "target_candidates: expected at least one building name",
        );
    }
    for name in raw.target_candidates.get_ref() {
        let b = cx.building_ref(name, &buildings)?;
        if target_candidates.contains(&b) {
            return cx.err(
                name.span(),
                format!("target candidate `{}` is listed twice", name.get_ref()),
            );
        }
        if buildings[b].inset.is_none() && safe_zone.is_none() {
            return cx.err(
                name.span(),
                format!(
                    "target candidate `{}` has no inset and the map has no [safe_zone]; \
                     expected one of them (where the subject is brought)",
                    name.get_ref()
                ),
            );
        }
        if buildings[b].entrance.is_none() {
            return cx.err(
                name.span(),
                format!(
                    "target candidate `{}` has no entrance; expected an `entrance` in its \
                     [[buildings]] table",
                    name.get_ref()
                ),
            );
        }
        target_candidates.push(b);
    }

    let placed = |p: &PlacedFile, what: &str| -> R<Placed> {
        let building = cx.building_ref(&p.building, &buildings)?;
        let position = cx.point(what, &p.position)?;
        Ok(Placed { building, position })
    };
    let mut markers = Vec::new();
    for m in &raw.markers {
        let m = m.get_ref();
        let marker = placed(m, "marker position")?;
        let b = &buildings[marker.building];
        if !b
            .outline
            .edges()
            .any(|e| super::on_segment(&e, marker.position))
        {
            return cx.err(
                m.position.span(),
                format!(
                    "marker {} is not on the outline of building `{}`; expected a point on one \
                     of its edges (markers are painted on the outside wall)",
                    fmt_point(marker.position),
                    b.name
                ),
            );
        }
        markers.push(marker);
    }
    let mut subject_spots = Vec::new();
    for s in &raw.subject_spots {
        let s = s.get_ref();
        let spot = placed(s, "subject spot position")?;
        let (p, span) = (spot.position, s.position.span());
        let named = &buildings[spot.building];
        match buildings.iter().find(|b| b.rooms().contains(p)) {
            None => {
                return cx.err(
                    span,
                    format!(
                        "subject spot {} is outside every building; expected a point inside \
                         building `{}`",
                        fmt_point(p),
                        named.name
                    ),
                );
            }
            Some(b) if b.name != named.name => {
                return cx.err(
                    span,
                    format!(
                        "subject spot {} is inside building `{}`, not `{}`",
                        fmt_point(p),
                        b.name,
                        named.name
                    ),
                );
            }
            Some(_) => {}
        }
        if !target_candidates.contains(&spot.building) {
            return cx.err(
                s.building.span(),
                format!(
                    "subject spot in building `{}`, which is not a target candidate",
                    named.name
                ),
            );
        }
        let clearance = named
            .room_walls()
            .iter()
            .map(|w| w.distance(p))
            .fold(f64::INFINITY, f64::min);
        if clearance < subject.radius {
            return cx.err(
                span,
                format!(
                    "subject spot {} is inside a wall of building `{}` ({clearance:.3} m from \
                     it, less than the subject radius {} m); expected a point at least {} m \
                     clear of every wall",
                    fmt_point(p),
                    named.name,
                    subject.radius,
                    subject.radius
                ),
            );
        }
        subject_spots.push(spot);
    }
    for (name, &b) in raw
        .target_candidates
        .get_ref()
        .iter()
        .zip(&target_candidates)
    {
        for (what, count) in [
            (
                "[[markers]]",
                markers.iter().filter(|m| m.building == b).count(),
            ),
            (
                "[[subject_spots]]",
                subject_spots.iter().filter(|m| m.building == b).count(),
            ),
        ] {
            if count == 0 {
                return cx.err(
                    name.span(),
                    format!(
                        "target candidate `{}` has no {what} entry; expected at least one",
                        name.get_ref()
                    ),
                );
            }
        }
    }

    Ok(Map {
        name: raw.name.into_inner(),
        arena,
        buildings,
        target_candidates,
        base,
        safe_zone,
        markers,
        subject_spots,
        sensing_radius,
        subject,
    })
}

/// The `i`-th `[[buildings]]` table, checked against the arena and the
/// buildings before it (`buildings`, their outlines at `outline_spans`).
fn building(
    cx: &Ctx<'_>,
    raw_buildings: &[Spanned<BuildingFile>],
    buildings: &[Building],
    outline_spans: &[Range<usize>],
    arena: &Rect,
) -> R<Building> {
    let b = raw_buildings[buildings.len()].get_ref();
    let name = b.name.get_ref().clone();
    if let Some(first) = raw_buildings[..buildings.len()]
        .iter()
        .find(|o| *o.get_ref().name.get_ref() == name)
    {
        return cx.err(
            b.name.span(),
            format!(
                "building `{name}` is defined twice (first at line {}); expected unique names",
                cx.line(&first.get_ref().name.span())
            ),
        );
    }
    let what = format!("building `{name}`: outline");
    let outline = cx.polygon(&what, &b.outline)?;
    if let Some((i, v)) = outline
        .vertices
        .iter()
        .enumerate()
        .find(|(_, v)| !arena.contains(**v))
    {
        return cx.err(
            b.outline.span(),
            format!(
                "building `{name}`: vertex {i} {} is outside the arena {} .. {}; \
                 expected every building inside the arena",
                fmt_point(*v),
                fmt_point(arena.min),
                fmt_point(arena.max)
            ),
        );
    }
    for (other, span) in buildings.iter().zip(outline_spans) {
        if overlap(&outline, &other.outline) {
            return cx.err(
                b.outline.span(),
                format!(
                    "building `{name}` overlaps building `{}` (line {}); \
                     expected buildings that share no point",
                    other.name,
                    cx.line(span)
                ),
            );
        }
    }
    let entrance = match &b.entrance {
        None => None,
        Some(e) => Some(cx.gap(&format!("building `{name}`: entrance"), e, &outline)?),
    };
    let interior_walls = cx.interior_walls(
        &format!("building `{name}`: interior_walls"),
        &b.interior_walls,
        &outline,
    )?;
    let inset = match &b.inset {
        None => None,
        Some(f) => {
            if entrance.is_none() {
                return cx.err(
                    f.span(),
                    format!(
                        "building `{name}` has an inset but no entrance; expected an \
                         `entrance` (the door a team is handed over by)"
                    ),
                );
            }
            Some(cx.inset(&name, f, arena)?)
        }
    };
    footprints_apart(cx, b, &outline, inset.as_ref(), buildings, outline_spans)?;
    Ok(Building {
        name,
        outline,
        entrance,
        interior_walls,
        inset,
    })
}

/// Every footprint (an outline or an inset's yard) of building `b` shares
/// no point with those of the buildings before it, nor `b`'s outline with
/// its own yard (outline against outline is checked in [`building`]).
fn footprints_apart(
    cx: &Ctx<'_>,
    b: &BuildingFile,
    outline: &Polygon,
    inset: Option<&Inset>,
    buildings: &[Building],
    outline_spans: &[Range<usize>],
) -> R<()> {
    let name = b.name.get_ref();
    let yard = inset.map(|i| &i.yard);
    let yard_span = || {
        b.inset
            .as_ref()
            .map(|f| f.get_ref().yard.span())
            .unwrap_or_default()
    };
    if let Some(y) = yard
        && overlap(y, outline)
    {
        return cx.err(
            yard_span(),
            format!(
                "building `{name}`: inset.yard overlaps the building's own outline; \
                 expected the yard apart from the neighbourhood"
            ),
        );
    }
    for (other, span) in buildings.iter().zip(outline_spans) {
        let other_yard = other.inset.as_ref().map(|i| &i.yard);
        let clash = [
            (
                Some(outline),
                other_yard,
                b.outline.span(),
                "its outline",
                "inset yard",
            ),
            (
                yard,
                Some(&other.outline),
                yard_span(),
                "its inset yard",
                "outline",
            ),
            (
                yard,
                other_yard,
                yard_span(),
                "its inset yard",
                "inset yard",
            ),
        ]
        .into_iter()
        .find(|(a, o, ..)| matches!((a, o), (Some(a), Some(o)) if overlap(a, o)));
        if let Some((_, _, at, mine, theirs)) = clash {
            return cx.err(
                at,
                format!(
                    "building `{name}`: {mine} overlaps the {theirs} of building `{}` \
                     (line {}); expected footprints that share no point",
                    other.name,
                    cx.line(span)
                ),
            );
        }
    }
    Ok(())
}
