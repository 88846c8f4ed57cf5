//! Colours, sizes and the entity paths of the recording (docs/design.md §8, with
//! the per-agent paths batched: see the crate docs).

use rerun::Color;

/// Static layers.
pub const WALLS: &str = "world/walls";
pub const BUILDINGS: &str = "world/buildings";
pub const BASE: &str = "world/base";
pub const SAFE_ZONE: &str = "world/safe_zone";
/// One Points2D entity: every robot is an instance.
pub const ROBOTS: &str = "swarm/robots";
/// One LineStrips2D entity: one strip per robot.
pub const TRAILS: &str = "swarm/trails";
/// One LineStrips2D entity: one two-point strip per link in range and
/// sight (the world's link graph).
pub const LINKS_AVAILABLE: &str = "swarm/links/available";
/// One LineStrips2D entity: one strip per required edge the world's link
/// graph does not have.
pub const LINKS_MISSING: &str = "swarm/links/required_missing";
/// One LineStrips2D entity: one closed strip per ring of each Voronoi cell.
pub const VORONOI: &str = "swarm/voronoi";
/// GraphNodes (robots) and GraphEdges (available links).
pub const GRAPH: &str = "graph";
/// Scalars with one instance per robot (the series' names are the ids).
pub const SIGMA: &str = "consensus/sigma";
pub const ETA: &str = "consensus/eta";
pub const CONTROL_NORM: &str = "control/norm";
pub const QP_SOLVE_US: &str = "qp/solve_us";
/// TextLog entities.
pub const TRANSITIONS: &str = "events/transitions";
pub const DETECTIONS: &str = "events/detections";
pub const NOTES: &str = "events/notes";

/// Timelines.
pub const SIM_TIME: &str = "sim_time";
pub const TICK: &str = "tick";

/// Every entity path a recording of a swarm with Voronoi cells and a full
/// map has (the layers a scene lacks are left out).
pub const ALL_PATHS: &[&str] = &[
    WALLS,
    BUILDINGS,
    BASE,
    SAFE_ZONE,
    ROBOTS,
    TRAILS,
    LINKS_AVAILABLE,
    LINKS_MISSING,
    VORONOI,
    GRAPH,
    SIGMA,
    ETA,
    CONTROL_NORM,
    QP_SOLVE_US,
    TRANSITIONS,
    DETECTIONS,
    NOTES,
];

/// Team colours (colour-blind friendly, Okabe–Ito).
pub const TEAM_COLORS: [[u8; 3]; 6] = [
    [0, 114, 178],
    [230, 159, 0],
    [0, 158, 115],
    [204, 121, 167],
    [86, 180, 233],
    [213, 94, 0],
];

pub fn team_color(team: usize) -> Color {
    let [r, g, b] = TEAM_COLORS[team % TEAM_COLORS.len()];
    Color::from_rgb(r, g, b)
}

/// Per-robot series colours: spread over the hue circle.
pub fn series_color(index: usize, n: usize) -> Color {
    let h = index as f32 / n.max(1) as f32;
    let [r, g, b] = hsv(h, 0.75, 0.85);
    Color::from_rgb(r, g, b)
}

fn hsv(h: f32, s: f32, v: f32) -> [u8; 3] {
    let i = (h * 6.0).floor();
    let f = h * 6.0 - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - f * s), v * (1.0 - (1.0 - f) * s));
    let (r, g, b) = match i as i32 % 6 {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    [r, g, b].map(|c| (c * 255.0).round() as u8)
}

pub const WALL_COLOR: [u8; 4] = [200, 200, 200, 255];
pub const BUILDING_COLOR: [u8; 4] = [160, 120, 80, 255];
pub const BASE_COLOR: [u8; 4] = [80, 160, 255, 255];
pub const SAFE_ZONE_COLOR: [u8; 4] = [90, 200, 90, 255];
pub const LINK_COLOR: [u8; 4] = [120, 200, 120, 255];
pub const MISSING_COLOR: [u8; 4] = [235, 60, 60, 255];
pub const VORONOI_COLOR: [u8; 4] = [180, 140, 255, 255];
pub const TRAIL_ALPHA: u8 = 110;

/// Line widths (m, world units).
pub const WALL_WIDTH: f32 = 0.012;
pub const LINK_WIDTH: f32 = 0.006;
pub const MISSING_WIDTH: f32 = 0.01;
pub const TRAIL_WIDTH: f32 = 0.004;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_distinct_and_colours_differ() {
        let set: std::collections::BTreeSet<_> = ALL_PATHS.iter().collect();
        assert_eq!(set.len(), ALL_PATHS.len());
        assert_ne!(series_color(0, 5), series_color(1, 5));
        assert_eq!(team_color(0), team_color(TEAM_COLORS.len()));
    }
}
