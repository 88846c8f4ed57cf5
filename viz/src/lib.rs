//! # viz: the Rerun bridge
//!
//! A Zenoh subscriber (or, in one process, a [`Feed`]) that turns what a swarm says on the wire (docs/design.md §5)
//! into a Rerun recording (docs/design.md §8): live in a viewer it spawns or
//! connects to, or saved as an `.rrd` file. It works the same whether the
//! swarm runs in one process (`baton run` hands it the world's session) or
//! across hosts (`baton viz` opens its own session and joins). This is the
//! only crate that links `rerun` (0.36.3, `sdk` feature only).
//!
//! # The recording
//! Timelines `tick` (the world's tick) and `sim_time` (seconds). Entities
//! ([`style`] has the paths), each layer one entity with N instances —
//! docs/design.md §8's per-robot paths (`swarm/trails/<i>`, `consensus/sigma/<i>`,
//! …) are batched, since the viewer slows with hundreds of entities:
//!
//! | path | archetype | what |
//! |---|---|---|
//! | `world/walls` | LineStrips2D (static) | arena boundary and walls, closed |
//! | `world/buildings` | LineStrips2D (static) | one closed strip per building, labelled |
//! | `world/base`, `world/safe_zone` | LineStrips2D (static) | closed outlines |
//! | `swarm/robots` | Points2D | one point per robot, team colour, id label |
//! | `swarm/trails` | LineStrips2D | one strip per robot (last 10 s, a point per 0.1 s) |
//! | `swarm/links/available` | LineStrips2D | world link graph: in range Δ and in sight |
//! | `swarm/links/required_missing` | LineStrips2D | required by a running behavior, not available |
//! | `swarm/voronoi` | LineStrips2D | one closed strip per ring of each agent's Voronoi cell (from telemetry), labelled with its id |
//! | `graph` | GraphNodes (static), GraphEdges | the topology view (edges = available links) |
//! | `consensus/sigma`, `consensus/eta` | Scalars ×N | σᵢ while executing, ηᵢ while assembling (NaN otherwise: a gap) |
//! | `control/norm` | Scalars ×N | ‖uᵢ‖ of the safe command |
//! | `qp/solve_us` | Scalars ×N | time in the QP solvers (µs) |
//! | `events/transitions` | TextLog | one line per agent phase switch |
//! | `events/detections`, `events/notes` | TextLog | sensor detections; agents lost, notes |
//!
//! Rerun's GraphEdges cannot be coloured per edge, so the available and
//! missing links live in the 2-D world view as coloured line strips, and
//! the graph view shows the available ones.
//!
//! # Layout
//! - [`scene`]: [`Scene`], the static picture (walls, zones, teams, Δ,
//!   each behavior's required graph) the caller builds from the scenario.
//! - [`frame`]: [`Assembler`], gathering one [`Frame`] per tick from the
//!   world's tick and every agent's state and telemetry.
//! - [`paint`]: [`Painter`], frames and events as Rerun entities.
//! - [`style`]: entity paths, timelines, colours, widths.
//! - [`blueprint`]: the viewer layout (world, plots, graph, event log).
//! - [`target`]: [`Target`] (save, spawn, connect) and [`open`].
//! - [`bridge`]: [`Bridge`], the Zenoh subscriber, and its [`BridgeReport`].
//! - [`feed`]: [`Feed`], the same without a wire (a swarm in one process
//!   hands its messages over).
//! - `worker`: the thread both run: decode, gather, paint, flush.

pub mod blueprint;
pub mod bridge;
pub mod feed;
pub mod frame;
pub mod paint;
pub mod scene;
pub mod style;
pub mod target;
mod worker;

pub use bridge::{Bridge, BridgeError, BridgeOptions, BridgeReport};
pub use feed::Feed;
pub use frame::{Assembler, Frame};
pub use paint::Painter;
pub use scene::{Area, Polygon, Scene, Stage, Team};
pub use target::{Target, TargetError, open};
