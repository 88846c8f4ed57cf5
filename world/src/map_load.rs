//! A [`Map`] made into a world: static geometry, and the run's
//! [`MissionSensor`] for a [`TargetChoice`].
//!
//! The correspondence, so indices in contacts and detections can be read
//! back against the map:
//! - the arena is the map's arena;
//! - `buildings[i]` of the config is `map.buildings[i]`'s outline (solid:
//!   its edges are walls, no robot may start inside; regions for
//!   [`crate::StaticGeometry::building_containing`]);
//! - each entrance is an [`Opening`] of its building (no wall there);
//! - `walls` are the interior walls, then with an inset its building's
//!   walls and its yard's edges, building by building in map order
//!   ([`interior_wall_owners`] says whose each is);
//! - occlusion is on (walls block the radio and the sensors);
//! - each building with an inset has its hand-over
//!   ([`mission_kit::Map::hand_over_in`]) under its index.
//!
//! Robot radius, dynamics, Δ, dt and contact tolerance come from the
//! template config the caller passes (the scenario's numbers).
//!
//! ```
//! use mission_kit::{AgentId, Map, Pose};
//! use world::{WorldConfig, map_load};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/maps/securing-a-building.toml");
//! let map = Map::load(path).unwrap();
//! let choice = map.choose_target(7);
//! let template = WorldConfig::robotarium().with_radio_range(0.5);
//! let start = map.base.center();
//! let robots = [(AgentId(1), Pose::new(start.x, start.y, 0.0))];
//! let world = map_load::world(&map, &choice, template, &robots).unwrap();
//! assert_eq!(world.config().buildings.len(), 6);
//! ```

use crate::config::{Arena, WorldConfig};
use crate::error::WorldError;
use crate::mission_sensor::MissionSensor;
use crate::statics::Opening;
use crate::subject::Subject;
use crate::world::World;
use mission_kit::map::{Building, HandOver};
use mission_kit::{AgentId, Map, Pose, Segment, TargetChoice, Vec2};
use std::collections::BTreeMap;

/// The world config of `map` (module docs), other numbers from `template`.
pub fn world_config(map: &Map, template: WorldConfig) -> WorldConfig {
    let openings = map
        .buildings
        .iter()
        .enumerate()
        .filter_map(|(i, b)| {
            b.entrance.map(|g| Opening {
                building: i,
                a: g.a,
                b: g.b,
            })
        })
        .collect();
    WorldConfig {
        arena: Arena::new(map.arena.min, map.arena.max),
        walls: map.buildings.iter().flat_map(inner_walls).collect(),
        buildings: map.buildings.iter().map(|b| b.outline.clone()).collect(),
        openings,
        occlusion: true,
        hand_overs: hand_over_doors(map),
        ..template
    }
}

/// The hand-over of each building with an inset, by building index
/// ([`mission_kit::Map::hand_over_in`]).
pub fn hand_over_doors(map: &Map) -> BTreeMap<u16, HandOver> {
    (0..map.buildings.len())
        .filter_map(|b| Some((u16::try_from(b).ok()?, map.hand_over_in(b)?)))
        .collect()
}

/// The building (index into `map.buildings`) of each of
/// [`world_config`]'s `walls`.
pub fn interior_wall_owners(map: &Map) -> Vec<usize> {
    map.buildings
        .iter()
        .enumerate()
        .flat_map(|(i, b)| std::iter::repeat_n(i, inner_walls(b).count()))
        .collect()
}

/// The walls of `b` that are not its outline's: its interior walls, then
/// its inset's walls and its yard's edges.
fn inner_walls(b: &Building) -> impl Iterator<Item = Segment> + '_ {
    let inset = b
        .inset
        .iter()
        .flat_map(|i| i.walls().into_iter().chain(i.yard.edges()));
    b.interior_walls.iter().copied().chain(inset)
}

/// The sensor of a run whose target is `choice`, in a world of `config`
/// (its robot radius and dt). The map's sensing radius and subject
/// parameters apply.
pub fn mission_sensor(map: &Map, choice: &TargetChoice, config: &WorldConfig) -> MissionSensor {
    let building = &map.buildings[choice.building];
    MissionSensor {
        target: choice.name.clone(),
        target_building: choice.building,
        markers: (map.markers_of(choice.building))
            .map(|m| (m, building.facing(m).unwrap_or_else(Vec2::zeros)))
            .collect(),
        entrance: building.entrance.map(|g| (g.a + g.b) / 2.0),
        subject: Subject::new(choice.subject, map.subject),
        radius: map.sensing_radius,
        robot_radius: config.robot_radius,
        dt: config.dt,
        safe_zone: map.safe_zone_of(choice.building).map(|z| z.polygon()),
    }
}

/// The world of `map` with `robots` at their starting poses and the
/// mission sensor of `choice` added.
pub fn world(
    map: &Map,
    choice: &TargetChoice,
    template: WorldConfig,
    robots: &[(AgentId, Pose)],
) -> Result<World, WorldError> {
    let config = world_config(map, template);
    let sensor = mission_sensor(map, choice, &config);
    let mut world = World::new(config, robots)?;
    world.add_sensor(sensor);
    Ok(world)
}
