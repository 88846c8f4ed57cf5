use super::*;
use std::collections::BTreeSet;

/// The example of the module docs.
const EXAMPLE: &str = r#"name = "two-huts"
target_candidates = ["hut"]

[arena]
min = [-2.0, -1.5]
max = [2.0, 1.5]

[sensing]
radius = 0.5

[subject]
radius = 0.05
max_speed = 0.1
escort_radius = 0.6

[base]
center = [-1.5, 0.0]
radius = 0.4

[safe_zone]
polygon = [[1.5, -0.4], [1.9, -0.4], [1.9, 0.4], [1.5, 0.4]]

[[buildings]]
name = "hut"
outline = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
entrance = [[-0.2, -0.5], [0.2, -0.5]]
interior_walls = [[[0.0, 0.5], [0.0, 0.1]]]

[[buildings]]
name = "shed"
outline = [[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]

[[markers]]
building = "hut"
position = [0.3, -0.5]

[[subject_spots]]
building = "hut"
position = [-0.25, 0.25]
"#;

/// The one-scale map of the old flagship (tests/fixtures/maps): three
/// target candidates in a corridor, kept as a fixture for the map's rules.
fn one_scale_path() -> std::path::PathBuf {
    test_support::fixtures::path("maps/one-scale.toml")
}

fn shipped_path() -> std::path::PathBuf {
    test_support::repo::path("missions/maps/securing-a-building.toml")
}

/// The example with the first occurrence of `from` replaced by `to`.
fn edited(from: &str, to: &str) -> String {
    assert!(EXAMPLE.contains(from), "the example has no {from:?}");
    EXAMPLE.replacen(from, to, 1)
}

/// Asserts that `text` fails on the line holding `line_with` (its first
/// occurrence) with a message containing `message`.
pub(super) fn assert_error(text: &str, line_with: &str, message: &str) {
    let err = Map::from_toml_str("m.toml", text).unwrap_err();
    let line = text
        .lines()
        .position(|l| l.contains(line_with))
        .expect("the marker line is in the text")
        + 1;
    assert_eq!(err.location.line, line, "wrong line for: {err}");
    assert!(err.message.contains(message), "unexpected message: {err}");
    assert!(
        err.to_string().starts_with(&format!("m.toml:{line}:")),
        "{err}"
    );
}

#[test]
fn the_example_loads_with_its_walls() {
    let map = Map::from_toml_str("m.toml", EXAMPLE).unwrap();
    assert_eq!(map.buildings.len(), 2);
    assert_eq!(map.target_candidates, vec![0]);
    let hut = &map.buildings[0];
    assert_eq!(hut.entrance_width(), 0.4);
    // 4 edges, the south one split around the door, plus 1 interior wall.
    let walls = hut.walls();
    assert_eq!(walls.len(), 6);
    let door_middle = Vec2::new(0.0, -0.5);
    assert!(walls.iter().all(|w| w.distance(door_middle) >= 0.2 - 1e-12));
    assert!(
        walls
            .iter()
            .any(|w| w.distance(Vec2::new(0.35, -0.5)) < 1e-12)
    );
    assert_eq!(map.building_containing(Vec2::new(1.0, 0.8)), Some(1));
    assert_eq!(map.building_containing(Vec2::new(-1.5, 0.0)), None);
    assert!(map.base.contains(Vec2::new(-1.4, 0.1)));
    assert!(
        map.safe_zone
            .as_ref()
            .unwrap()
            .contains(Vec2::new(1.7, 0.0))
    );
    assert_eq!(map.walls().len(), 6 + 4);
}

#[test]
fn maps_round_trip_through_the_file_format() {
    let shipped = Map::load(shipped_path()).unwrap();
    let one_scale = Map::load(one_scale_path()).unwrap();
    for map in [
        Map::from_toml_str("m.toml", EXAMPLE).unwrap(),
        shipped,
        one_scale,
    ] {
        let text = map.to_toml_string();
        let back = Map::from_toml_str("again.toml", &text).unwrap();
        assert_eq!(back, map, "{text}");
    }
    // Optional sections take their defaults.
    let bare = edited("[sensing]\nradius = 0.5\n", "").replace(
        "[subject]\nradius = 0.05\nmax_speed = 0.1\nescort_radius = 0.6\n",
        "",
    );
    let map = Map::from_toml_str("m.toml", &bare).unwrap();
    assert_eq!(map.sensing_radius, DEFAULT_SENSING_RADIUS);
    assert_eq!(map.subject, SubjectParams::default());
}

#[test]
fn a_toml_syntax_error_is_located() {
    let text = edited("max = [2.0, 1.5]", "max = [2.0 1.5]");
    let err = Map::from_toml_str("m.toml", &text).unwrap_err();
    assert_eq!(err.location.line, 6, "{err}");
}

#[test]
fn a_missing_field_is_named() {
    let text = edited(
        "outline = [[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]\n",
        "",
    );
    let err = Map::from_toml_str("m.toml", &text).unwrap_err();
    assert!(err.message.contains("missing field `outline`"), "{err}");
    // The shed's table, from its header on.
    let shed = text.lines().position(|l| l.contains("\"shed\"")).unwrap() + 1;
    assert!(
        err.location.line == shed || err.location.line == shed - 1,
        "{err}"
    );
}

#[test]
fn an_unknown_field_is_refused() {
    let text = edited("radius = 0.5\n", "raduis = 0.5\n");
    assert_error(&text, "raduis", "unknown field `raduis`");
}

#[test]
fn a_self_intersecting_outline_is_refused() {
    let text = edited(
        "[[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]",
        "[[0.8, 0.6], [1.2, 1.0], [1.2, 0.6], [0.8, 1.0]]",
    );
    assert_error(
        &text,
        "[1.2, 1.0], [1.2, 0.6]",
        "outline is not a simple polygon (edges 0 and 2 cross)",
    );
}

#[test]
fn a_subject_spot_inside_a_wall_is_refused() {
    let text = edited("position = [-0.25, 0.25]", "position = [0.02, 0.3]");
    assert_error(&text, "[0.02, 0.3]", "is inside a wall of building `hut`");
}

#[test]
fn a_subject_spot_outside_every_building_is_refused() {
    let text = edited("position = [-0.25, 0.25]", "position = [-1.0, 1.0]");
    assert_error(&text, "[-1.0, 1.0]", "is outside every building");
    let text = edited("position = [-0.25, 0.25]", "position = [1.0, 0.8]");
    assert_error(&text, "[1.0, 0.8]", "is inside building `shed`, not `hut`");
}

#[test]
fn a_building_outside_the_arena_is_refused() {
    let text = edited("[1.2, 0.6], [1.2, 1.0]", "[2.2, 0.6], [2.2, 1.0]");
    assert_error(
        &text,
        "[2.2, 0.6]",
        "building `shed`: vertex 1 (2.2, 0.6) is outside the arena",
    );
}

#[test]
fn overlapping_buildings_are_refused() {
    let text = edited(
        "[[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]",
        "[[0.4, 0.4], [1.2, 0.4], [1.2, 1.0], [0.4, 1.0]]",
    );
    assert_error(
        &text,
        "[[0.4, 0.4]",
        "building `shed` overlaps building `hut` (line 25)",
    );
    // Wholly inside counts too.
    let text = edited(
        "[[0.8, 0.6], [1.2, 0.6], [1.2, 1.0], [0.8, 1.0]]",
        "[[-0.1, -0.1], [0.1, -0.1], [0.1, 0.0], [-0.1, 0.0]]",
    );
    assert_error(&text, "[[-0.1, -0.1]", "overlaps building `hut`");
}

#[test]
fn unknown_building_names_are_refused_where_they_are_used() {
    let text = edited(
        r#"target_candidates = ["hut"]"#,
        r#"target_candidates = ["hat"]"#,
    );
    assert_error(
        &text,
        "\"hat\"",
        "unknown building `hat`; expected one of: hut, shed",
    );
    let text = edited(
        "building = \"hut\"\nposition = [0.3",
        "building = \"hot\"\nposition = [0.3",
    );
    assert_error(&text, "\"hot\"", "unknown building `hot`");
}

#[test]
fn an_entrance_off_the_outline_is_refused() {
    let text = edited(
        "entrance = [[-0.2, -0.5], [0.2, -0.5]]",
        "entrance = [[-0.2, -0.4], [0.2, -0.4]]",
    );
    assert_error(
        &text,
        "entrance",
        "entrance (-0.2, -0.4) .. (0.2, -0.4) is not on the building's outline",
    );
    // Both ends on the outline but on different edges is no door either.
    let text = edited(
        "entrance = [[-0.2, -0.5], [0.2, -0.5]]",
        "entrance = [[0.5, 0.0], [0.2, -0.5]]",
    );
    assert_error(&text, "entrance", "is not on the building's outline");
}

#[test]
fn other_bad_values_are_located_too() {
    assert_error(
        &edited("radius = 0.4", "radius = nan"),
        "nan",
        "base.radius: expected a finite number > 0, got NaN",
    );
    assert_error(
        &edited("position = [0.3, -0.5]", "position = [0.3, -0.3]"),
        "[0.3, -0.3]",
        "is not on the outline of building `hut`",
    );
    let twice =
        Map::from_toml_str("m.toml", &edited("name = \"shed\"", "name = \"hut\"")).unwrap_err();
    assert_eq!(
        twice.to_string(),
        "m.toml:30:8: building `hut` is defined twice (first at line 24); expected unique names"
    );
    assert_error(
        &edited("center = [-1.5, 0.0]", "center = [-1.9, 0.0]"),
        "[base]",
        "base is not inside the arena",
    );
    assert_error(
        &edited("entrance = [[-0.2, -0.5], [0.2, -0.5]]\n", ""),
        "target_candidates",
        "target candidate `hut` has no entrance",
    );
}

#[test]
fn the_seed_choice_is_deterministic_and_covers_every_spot() {
    for map in [Map::load(shipped_path()), Map::load(one_scale_path())] {
        seed_choice_covers_every_spot(&map.unwrap());
    }
}

fn seed_choice_covers_every_spot(map: &Map) {
    let mut buildings = BTreeSet::new();
    let mut spots = BTreeSet::new();
    for seed in 0..200 {
        let c = map.choose_target(seed);
        assert_eq!(c, map.choose_target(seed));
        assert!(map.target_candidates.contains(&c.building));
        assert_eq!(map.subject_spots[c.spot].building, c.building);
        assert_eq!(c.name, map.buildings[c.building].name);
        assert_eq!(c.subject, map.subject_spots[c.spot].position);
        buildings.insert(c.building);
        spots.insert(c.spot);
    }
    assert_eq!(buildings.len(), map.target_candidates.len());
    assert_eq!(spots.len(), map.subject_spots.len());
    // Different seeds do differ.
    assert!((0..10).any(|s| map.choose_target(s) != map.choose_target(s + 1)));
}

#[test]
fn the_one_scale_map_has_three_candidates_and_every_target_is_reachable() {
    let map = Map::load(one_scale_path()).unwrap();
    assert_eq!(map.name, "one-scale");
    assert_eq!(map.buildings.len(), 6);
    assert_eq!(map.target_candidates.len(), 3);
    // Robot radius 0.085 m (Dₐ = 0.17 m) plus a margin.
    let robot = 0.1;
    let base = map.base.center();
    let safe = map.safe_zone.as_ref().unwrap().center();
    for &b in &map.target_candidates {
        let building = &map.buildings[b];
        assert!(building.entrance_width() >= 0.4, "{}", building.name);
        let door = building.entrance.map(|g| (g.a + g.b) / 2.0).unwrap();
        assert!(map.reachable(base, door, robot), "{}", building.name);
        for s in map.spots_in(b) {
            let spot = map.subject_spots[s].position;
            assert!(
                map.reachable(base, spot, robot),
                "spot {spot:?} of {}",
                building.name
            );
            assert!(
                map.reachable(spot, safe, robot),
                "spot {spot:?} to the safe zone"
            );
        }
    }
    // The flood fill has teeth: close the north building's door to a slit
    // and its rooms are cut off.
    let mut closed = map.clone();
    let north = closed.building_index("north").unwrap();
    let gap = closed.buildings[north].entrance.unwrap();
    let middle = (gap.a + gap.b) / 2.0;
    let half = (gap.b - gap.a).normalize() * 0.08;
    closed.buildings[north].entrance = Some(Segment::new(middle - half, middle + half));
    let spot = closed.subject_spots[closed.spots_in(north)[0]].position;
    assert!(!closed.reachable(base, spot, robot));
    assert!(closed.reachable(base, spot, 0.05));
}

#[test]
fn a_path_is_as_long_as_the_way_round_the_walls() {
    let map = Map::from_toml_str("example.toml", EXAMPLE).unwrap();
    let r = 0.1;
    // Open ground: the straight line, to within the octile metric's 8 %
    // and a step at each end.
    let (a, b) = (Vec2::new(-1.5, -1.2), Vec2::new(1.5, -1.0));
    let straight = (b - a).norm();
    let open = map.path_length(a, b, r).unwrap();
    assert!(
        open >= straight - 0.05 && open <= straight * 1.09,
        "{open} vs {straight}"
    );
    // The hut (1 m square about the origin) stands between these two: the
    // way round it is longer than the straight line by at least what going
    // out to its corner (0.5 + r off the axis) costs.
    let (a, b) = (Vec2::new(-1.2, 0.0), Vec2::new(1.2, 0.0));
    let round = map.path_length(a, b, r).unwrap();
    let corner = Vec2::new(-0.5 - r, 0.5 + r);
    let least = 2.0 * ((corner - a).norm() + 0.5 + r);
    assert!(round > least - 0.05, "{round} vs at least {least}");
    assert!(round < least * 1.2, "{round} vs {least}");
    // Into the hut through its 0.4 m door, and not at all through a slit.
    let inside = Vec2::new(-0.25, 0.25);
    assert!(map.path_length(Vec2::new(0.0, -1.2), inside, r).is_some());
    assert!(
        map.path_length(Vec2::new(0.0, -1.2), inside, 0.25)
            .is_none()
    );
    // An end in a wall has no path.
    assert!(map.path_length(Vec2::new(0.5, 0.0), b, r).is_none());
}

#[test]
fn an_unreadable_file_is_an_error_naming_it() {
    let err = Map::load("/nonexistent/map.toml").unwrap_err();
    assert!(
        err.to_string()
            .starts_with("/nonexistent/map.toml:1:1: cannot read the map"),
        "{err}"
    );
}

#[test]
fn eight_robots_start_in_the_base_apart() {
    let map = Map::load(one_scale_path()).unwrap();
    let start = map.base_positions(8, 0.25);
    assert_eq!(start.len(), 8);
    for (i, p) in start.iter().enumerate() {
        assert!(map.base.contains(*p));
        assert!(map.arena.min.x + 0.1 < p.x);
        for q in &start[i + 1..] {
            assert!((p - q).norm() >= 0.25 - 1e-12);
        }
    }
    assert_eq!(start[0], map.base.center());
    // A base too small for them gives what fits.
    assert_eq!(map.base_positions(100, 0.25).len(), 9);
}

#[test]
fn the_documented_example_is_the_tested_one() {
    // The ```toml block of the module docs, comments and all, parses to
    // the same map as EXAMPLE.
    let docs: String = include_str!("mod.rs")
        .lines()
        .filter_map(|l| l.strip_prefix("//!"))
        .map(|l| l.strip_prefix(' ').unwrap_or(l))
        .skip_while(|l| *l != "```toml")
        .skip(1)
        .take_while(|l| *l != "```")
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(docs.contains("[[subject_spots]]"), "{docs}");
    let documented = Map::from_toml_str("docs", &docs).unwrap();
    assert_eq!(documented, Map::from_toml_str("m.toml", EXAMPLE).unwrap());
}
