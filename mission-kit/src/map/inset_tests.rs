//! Insets ([`Inset`]): the file format, its checks, the hand-over, and the
//! shipped two-scale map's claims (missions/maps/securing-a-building.toml's
//! header).

use super::tests::assert_error;
use super::*;

/// The module docs' example with the hut drawn again as an inset (the
/// docs' inset snippet), its subject spot moved into the inset's rooms and
/// the top-level safe zone left out.
const INSET_EXAMPLE: &str = r#"name = "one-inset"
target_candidates = ["hut"]

[arena]
min = [-2.0, -1.5]
max = [2.0, 3.0]

[base]
center = [-1.5, 0.0]
radius = 0.4

[[buildings]]
name = "hut"
outline = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
entrance = [[-0.2, -0.5], [0.2, -0.5]]
interior_walls = [[[0.0, 0.5], [0.0, 0.1]]]

[buildings.inset]
# Walled ground inside the arena, apart from every building and yard.
yard = [[-1.5, 1.2], [1.5, 1.2], [1.5, 3.0], [-1.5, 3.0]]
# The building at robot scale, strictly inside the yard, with its door.
outline = [[-1.0, 1.8], [1.0, 1.8], [1.0, 2.9], [-1.0, 2.9]]
entrance = [[-0.3, 1.8], [0.3, 1.8]]
interior_walls = [[[0.0, 2.9], [0.0, 2.3]]]
# In the yard, clear of the building.
safe_zone = { polygon = [[1.0, 1.3], [1.4, 1.3], [1.4, 1.7], [1.0, 1.7]] }

[[buildings]]
name = "shed"
outline = [[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]

[[markers]]
building = "hut"
position = [0.3, -0.5]

[[subject_spots]]
building = "hut"
position = [-0.5, 2.6]
"#;

fn two_scales() -> Map {
    Map::load(test_support::repo::path(
        "missions/maps/securing-a-building.toml",
    ))
    .unwrap()
}

fn edited(from: &str, to: &str) -> String {
    assert!(INSET_EXAMPLE.contains(from), "the example has no {from:?}");
    INSET_EXAMPLE.replacen(from, to, 1)
}

fn close(a: Vec2, b: Vec2) -> bool {
    (a - b).norm() < 1e-12
}

#[test]
fn an_inset_loads_with_its_walls_safe_zone_and_rooms() {
    let map = Map::from_toml_str("m.toml", INSET_EXAMPLE).unwrap();
    let hut = &map.buildings[0];
    let inset = hut.inset.as_ref().unwrap();
    assert!(map.buildings[1].inset.is_none());
    assert_eq!(map.safe_zone, None);
    assert_eq!(map.safe_zone_of(0), Some(&inset.safe_zone));
    assert_eq!(map.safe_zone_of(1), None);
    // Its rooms are the inset's, with the inset's walls: 4 edges, the door's
    // split in two, and 1 interior wall.
    assert_eq!(hut.rooms(), &inset.outline);
    assert_eq!(hut.room_walls().len(), 6);
    assert_eq!(hut.room_walls(), inset.walls());
    // The map's walls: the hut's 6, its inset's 6 and yard's 4, the shed's 4.
    let walls = map.walls();
    assert_eq!(walls.len(), 6 + 6 + 4 + 4);
    assert_eq!(walls.iter().filter(|(b, _)| *b == 0).count(), 16);
    assert_eq!(map.yard_containing(Vec2::new(0.0, 1.5)), Some(0));
    assert_eq!(map.yard_containing(Vec2::new(0.0, 1.0)), None);
    // A robot cannot drive from the neighbourhood into the yard, but can
    // from the yard into the rooms.
    let yard_front = Vec2::new(0.0, 1.5);
    assert!(map.reachable(yard_front, Vec2::new(-0.5, 2.6), 0.085));
    assert!(!map.reachable(map.base.center(), yard_front, 0.085));
}

#[test]
fn the_hand_over_takes_the_small_door_onto_the_insets() {
    let map = Map::from_toml_str("m.toml", INSET_EXAMPLE).unwrap();
    let h = map.hand_over_in(0).unwrap();
    assert!(map.hand_over_in(1).is_none(), "the shed has no inset");
    assert!(map.hand_over_in(9).is_none());
    // Both doors face south (out of the building is −y): the hand-over is
    // the shift between their middles, (0, −0.5) → (0, 1.8).
    assert!(close(h.from.out, Vec2::new(0.0, -1.0)));
    assert!(close(h.from.along, Vec2::new(-1.0, 0.0)), "{:?}", h.from);
    assert_eq!(h.turn(), 0.0);
    let p = Vec2::new(0.1, -0.8);
    assert!(close(h.point(p), Vec2::new(0.1, 1.5)));
    assert!(close(h.inverse().point(h.point(p)), p));
    // A door facing east onto one facing south turns headings by −90°, and
    // a point 0.3 m out and 0.1 m to the right of the one lands 0.3 m out
    // and 0.1 m to the right of the other.
    let mut turned = map.clone();
    let hut = &mut turned.buildings[0];
    hut.entrance = Some(Segment::new(Vec2::new(0.5, -0.2), Vec2::new(0.5, 0.2)));
    let h = turned.hand_over_in(0).unwrap();
    assert!(close(h.from.out, Vec2::new(1.0, 0.0)));
    assert!((h.turn() + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let out_right = |f: &DoorFrame| f.global(Vec2::new(0.1, 0.3));
    assert!(close(h.point(out_right(&h.from)), out_right(&h.to)));
    assert!(close(out_right(&h.to), Vec2::new(-0.1, 1.5)));
}

#[test]
fn insets_round_trip_through_the_file_format() {
    for map in [
        Map::from_toml_str("m.toml", INSET_EXAMPLE).unwrap(),
        two_scales(),
    ] {
        let text = map.to_toml_string();
        assert_eq!(
            Map::from_toml_str("again.toml", &text).unwrap(),
            map,
            "{text}"
        );
    }
}

#[test]
fn the_documented_inset_is_the_tested_one() {
    // The second ```toml block of the module docs is the inset table of
    // INSET_EXAMPLE, comments and all.
    let docs: Vec<String> = include_str!("mod.rs")
        .lines()
        .filter_map(|l| l.strip_prefix("//!"))
        .map(|l| l.strip_prefix(' ').unwrap_or(l).to_string())
        .collect();
    let opening: Vec<usize> = (0..docs.len()).filter(|&i| docs[i] == "```toml").collect();
    assert_eq!(opening.len(), 2);
    let block: String = docs[opening[1] + 1..]
        .iter()
        .take_while(|l| *l != "```")
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(block.starts_with("[buildings.inset]\n"), "{block}");
    assert!(INSET_EXAMPLE.contains(&block), "{block}");
}

#[test]
fn a_bad_inset_is_refused_where_it_is_wrong() {
    assert_error(
        &edited("entrance = [[-0.2, -0.5], [0.2, -0.5]]\n", ""),
        "[buildings.inset]",
        "has an inset but no entrance",
    );
    assert_error(
        &edited("[1.5, 3.0], [-1.5, 3.0]]", "[1.5, 3.5], [-1.5, 3.5]]"),
        "yard =",
        "vertex 2 (1.5, 3.5) is outside the arena",
    );
    assert_error(
        &edited("[1.0, 2.9], [-1.0, 2.9]]", "[1.0, 3.0], [-1.0, 3.0]]"),
        "outline = [[-1.0, 1.8]",
        "not strictly inside its yard",
    );
    assert_error(
        &edited(
            "entrance = [[-0.3, 1.8], [0.3, 1.8]]",
            "entrance = [[-0.3, 1.7], [0.3, 1.7]]",
        ),
        "entrance = [[-0.3, 1.7]",
        "inset.entrance (-0.3, 1.7) .. (0.3, 1.7) is not on the building's outline",
    );
    assert_error(
        &edited("[[[0.0, 2.9], [0.0, 2.3]]]", "[[[0.0, 2.9], [0.0, 1.5]]]"),
        "[[[0.0, 2.9], [0.0, 1.5]]]",
        "inset.interior_walls[0]: expected two distinct points inside",
    );
    // A safe zone outside the yard, or overlapping the building.
    assert_error(
        &edited("[1.4, 1.3], [1.4, 1.7]", "[1.6, 1.3], [1.6, 1.7]"),
        "safe_zone =",
        "inset.safe_zone: expected a zone inside the yard and clear of the building",
    );
    assert_error(
        &edited("[1.4, 1.7], [1.0, 1.7]", "[1.4, 2.0], [0.9, 2.0]"),
        "safe_zone =",
        "clear of the building",
    );
    assert_error(
        &edited("safe_zone = { polygon", "safe_zon = { polygon"),
        "safe_zon =",
        "unknown field `safe_zon`",
    );
}

#[test]
fn yards_are_apart_from_every_building_and_each_other() {
    // The shed moved into the hut's yard: refused at the shed's outline.
    let shed_in_yard = edited(
        "outline = [[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]",
        "outline = [[0.8, 2.95], [1.2, 2.95], [1.2, 2.99], [0.8, 2.99]]",
    );
    assert_error(
        &shed_in_yard,
        "[0.8, 2.95]",
        "building `shed`: its outline overlaps the inset yard of building `hut`",
    );
    // A yard reaching down over the hut itself.
    assert_error(
        &edited(
            "yard = [[-1.5, 1.2], [1.5, 1.2]",
            "yard = [[-1.5, 0.2], [1.5, 0.2]",
        ),
        "yard =",
        "inset.yard overlaps the building's own outline",
    );
    // A second building whose yard overlaps the hut's.
    let second = INSET_EXAMPLE.replace(
        "[[markers]]",
        "[[buildings]]\nname = \"barn\"\noutline = [[1.6, -1.0], [1.9, -1.0], [1.9, -0.7], [1.6, -0.7]]\n\
         entrance = [[1.6, -0.9], [1.6, -0.8]]\n\n[buildings.inset]\n\
         yard = [[1.4, 2.0], [1.9, 2.0], [1.9, 2.9], [1.4, 2.9]]\n\
         outline = [[1.5, 2.4], [1.8, 2.4], [1.8, 2.8], [1.5, 2.8]]\n\
         entrance = [[1.6, 2.4], [1.7, 2.4]]\n\
         safe_zone = { center = [1.65, 2.2], radius = 0.1 }\n\n[[markers]]",
    );
    assert_error(
        &second,
        "yard = [[1.4, 2.0]",
        "building `barn`: its inset yard overlaps the inset yard of building `hut`",
    );
    // The base in a yard.
    assert_error(
        &edited("center = [-1.5, 0.0]", "center = [-1.0, 1.5]"),
        "[base]",
        "inside building `hut` or its inset's yard",
    );
}

#[test]
fn spots_and_safe_zones_follow_the_inset() {
    // A subject spot in the small hut, not its inset's rooms.
    assert_error(
        &edited("position = [-0.5, 2.6]", "position = [-0.25, 0.25]"),
        "[-0.25, 0.25]",
        "is outside every building",
    );
    // In the inset, clear of its walls only.
    assert_error(
        &edited("position = [-0.5, 2.6]", "position = [-0.02, 2.6]"),
        "[-0.02, 2.6]",
        "is inside a wall of building `hut`",
    );
    // A candidate without an inset needs the map's safe zone.
    let no_inset = {
        let a = INSET_EXAMPLE.find("[buildings.inset]").unwrap();
        let b = INSET_EXAMPLE
            .find("[[buildings]]\nname = \"shed\"")
            .unwrap();
        let mut t = INSET_EXAMPLE.to_string();
        t.replace_range(a..b, "");
        t.replace("position = [-0.5, 2.6]", "position = [-0.25, 0.25]")
    };
    assert_error(
        &no_inset,
        "target_candidates",
        "target candidate `hut` has no inset and the map has no [safe_zone]",
    );
    let with_zone = no_inset.replacen(
        "[[buildings]]",
        "[safe_zone]\ncenter = [1.5, -1.0]\nradius = 0.3\n\n[[buildings]]",
        1,
    );
    let map = Map::from_toml_str("m.toml", &with_zone).unwrap();
    assert_eq!(map.safe_zone_of(0).unwrap().center(), Vec2::new(1.5, -1.0));
}

// --- the shipped two-scale map ---------------------------------------------

/// Δ (m) and a robot's radius plus a margin (Dₐ = 0.17 m), as in
/// missions/securing-a-building.toml.
const DELTA: f64 = 0.5;
const ROBOT: f64 = 0.1;

/// How far `p` is from the nearest wall of `map` (m).
fn clearance(map: &Map, p: Vec2) -> f64 {
    (map.walls().iter().map(|(_, w)| w.distance(p))).fold(f64::INFINITY, f64::min)
}

/// Whether the segment from `a` to `b` crosses no wall of `map`.
fn in_sight(map: &Map, a: Vec2, b: Vec2) -> bool {
    let s = Segment::new(a, b);
    map.walls().iter().all(|(_, w)| !w.intersects(&s))
}

#[test]
fn two_scales_has_six_candidates_each_with_an_inset() {
    let map = two_scales();
    assert_eq!(map.buildings.len(), 6);
    assert_eq!(map.target_candidates, (0..6).collect::<Vec<_>>());
    assert_eq!(map.safe_zone, None);
    for (b, building) in map.buildings.iter().enumerate() {
        assert!(building.inset.is_some(), "{}", building.name);
        assert_eq!(map.spots_in(b).len(), 2, "{}", building.name);
        assert_eq!(map.markers_of(b).count(), 1, "{}", building.name);
    }
    // Over seeds 0..24 every building comes up as the target.
    let targets: std::collections::BTreeSet<usize> =
        (0..24).map(|s| map.choose_target(s).building).collect();
    assert_eq!(targets.len(), 6);
}

#[test]
fn four_robots_ring_each_small_building_in_radio_range() {
    // The security team's cyclic pursuit (ISOLATE): four robots on a
    // circle of radius 0.3 m about the building, at any phase of the
    // circle, each within Δ of and in sight of the next, clear of every
    // wall.
    let map = two_scales();
    for b in &map.buildings {
        let c = b.outline.centroid();
        for step in 0..36 {
            let phase = step as f64 * std::f64::consts::TAU / 36.0;
            let ring: Vec<Vec2> = (0..4)
                .map(|k| {
                    let t = phase + k as f64 * std::f64::consts::FRAC_PI_2;
                    c + 0.3 * Vec2::new(t.cos(), t.sin())
                })
                .collect();
            for k in 0..4 {
                let (p, q) = (ring[k], ring[(k + 1) % 4]);
                assert!((p - q).norm() < DELTA, "{}", b.name);
                assert!(in_sight(&map, p, q), "{}: {p:?} to {q:?}", b.name);
                let clear = clearance(&map, p);
                assert!(clear > ROBOT, "{}: {p:?} is {clear} m from a wall", b.name);
            }
        }
    }
}

#[test]
fn a_marker_is_seen_only_from_behind_its_building() {
    let map = two_scales();
    let r = map.sensing_radius;
    // Not from the base, the street's middle or anywhere in front of the
    // building's back wall.
    for b in 0..map.buildings.len() {
        let marker = map.markers_of(b).next().unwrap();
        let back = map.buildings[b].outline.closest_boundary_point(marker);
        let out = (marker - map.buildings[b].outline.centroid()).normalize();
        // The world's rule (crate `world`, `MissionSensor`): in range, in
        // front of the wall it is painted on, in sight of a point 1 mm
        // short of it.
        let facing = map.buildings[b].facing(marker).unwrap();
        let sees = |p: Vec2| {
            (p - marker).norm() <= r
                && (p - marker).dot(&facing) > 0.0
                && in_sight(&map, p, marker - (marker - p).normalize() * 1e-3)
        };
        assert!((facing - out).norm() < 1e-12, "it faces the alley");
        // Every point within sensing range of the marker on this side of
        // the back wall's line (its sides, the street in front, through
        // the door) is blind.
        for i in -25..=25 {
            for j in -25..=25 {
                let p = marker + Vec2::new(i as f64, j as f64) * 0.02;
                let in_front = (p - marker).dot(&out) < 0.0;
                assert!(
                    !(in_front && sees(p)),
                    "{}: seen from {p:?}",
                    map.buildings[b].name
                );
            }
        }
        assert!(!sees(map.base.center()));
        assert!((back - marker).norm() < 1e-9);
        // From the patrol's path behind it (0.25 m off the back wall), yes.
        assert!(sees(marker + out * 0.25), "{}", map.buildings[b].name);
        // And a robot there clears the yard's wall behind it.
        let behind = marker + out * 0.25;
        let clear = clearance(&map, behind);
        assert!(clear > ROBOT, "{}: {clear}", map.buildings[b].name);
        assert!(map.reachable(map.base.center(), behind, ROBOT));
    }
}

#[test]
fn a_team_handed_over_lands_in_the_yard_and_reaches_every_room() {
    let map = two_scales();
    for (b, building) in map.buildings.iter().enumerate() {
        let h = map.hand_over_in(b).unwrap();
        let inset = building.inset.as_ref().unwrap();
        // A 2 × 2 formation 0.3 m apart, 0.3–0.6 m out from the small door.
        let formation = [(-0.15, 0.3), (0.15, 0.3), (-0.15, 0.6), (0.15, 0.6)]
            .map(|(x, y)| h.from.global(Vec2::new(x, y)));
        for p in formation {
            assert!(
                map.reachable(map.base.center(), p, ROBOT),
                "{}: {p:?}",
                building.name
            );
            let q = h.point(p);
            assert_eq!(map.yard_containing(q), Some(b), "{}: {q:?}", building.name);
            assert!(!inset.outline.contains(q));
            for s in map.spots_in(b) {
                let spot = map.subject_spots[s].position;
                assert!(
                    map.reachable(q, spot, ROBOT),
                    "{}: {q:?} to {spot:?}",
                    building.name
                );
                assert!(map.reachable(spot, inset.safe_zone.center(), ROBOT));
            }
            // From the yard there is no way out on the ground.
            assert!(!map.reachable(q, map.base.center(), ROBOT));
        }
        // The door takes two robots abreast 0.3 m apart (a 2 × 2
        // formation) with room to spare.
        assert!((inset.entrance.b - inset.entrance.a).norm() >= 0.3 + 2.0 * ROBOT);
    }
}

#[test]
fn four_robots_ring_the_subject_at_each_spot() {
    // RESCUE's cyclic pursuit round the subject: a ring of radius 0.25 m
    // about each spot is clear of the walls and each robot is in sight of
    // the next.
    let map = two_scales();
    for spot in &map.subject_spots {
        let c = spot.position;
        for k in 0..8 {
            let t = k as f64 * std::f64::consts::TAU / 8.0;
            let p = c + 0.25 * Vec2::new(t.cos(), t.sin());
            let clear = clearance(&map, p);
            assert!(clear > ROBOT, "{c:?}: {p:?} is {clear} m from a wall");
            let next = t + std::f64::consts::FRAC_PI_2;
            let q = c + 0.25 * Vec2::new(next.cos(), next.sin());
            assert!(in_sight(&map, p, q));
        }
    }
}
