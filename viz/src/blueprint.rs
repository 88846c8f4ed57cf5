//! The viewer layout, built with Rerun's Rust blueprint API (0.36.3).
//!
//! ```text
//! ┌──────────────────────────────┬───────────────┬──────────────┐
//! │ world (2-D): walls, zones,   │ σ per robot   │ topology     │
//! │ robots, trails, links        │ η per robot   │ (graph view) │
//! │ (available / missing),       │ control ‖u‖   ├──────────────┤
//! │ Voronoi cells                │ QP solve µs   │ events (log) │
//! └──────────────────────────────┴───────────────┴──────────────┘
//! ```
//!
//! The time panel follows `sim_time`. What the Rust API of 0.36.3 lacks
//! next to Python's: a 2-D view's visual bounds (so the world view fits
//! its data, which the arena's walls bound) and time-series axis ranges.

use crate::style::*;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, GraphView, Horizontal, SelectionPanel, Spatial2DView, TextLogView,
    TimePanel, TimeSeriesView, Vertical,
};

/// Names of the views (also what a screenshot shows as titles).
pub const WORLD_VIEW: &str = "world";
pub const TOPOLOGY_VIEW: &str = "topology";
pub const EVENTS_VIEW: &str = "events";

/// Baton's blueprint; see the module docs.
pub fn blueprint() -> Blueprint {
    let world = Spatial2DView::new(WORLD_VIEW)
        .with_origin("/")
        .with_contents(["/world/**", "/swarm/**"]);
    let series = |name: &str, path: &str| TimeSeriesView::new(name).with_origin(format!("/{path}"));
    let plots = Vertical::new([
        series("σ (task consensus)", SIGMA).into(),
        series("η (assembly consensus)", ETA).into(),
        series("control ‖u‖ (m/s)", CONTROL_NORM).into(),
        series("QP solve time (µs)", QP_SOLVE_US).into(),
    ]);
    let right = Vertical::new([
        GraphView::new(TOPOLOGY_VIEW)
            .with_origin(format!("/{GRAPH}"))
            .into(),
        TextLogView::new(EVENTS_VIEW).with_origin("/events").into(),
    ]);
    Blueprint::new(
        Horizontal::new([world.into(), plots.into(), right.into()])
            .with_column_shares([3.0, 2.0, 2.0]),
    )
    .with_auto_views(false)
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    .with_time_panel(
        TimePanel::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(SIM_TIME),
    )
}
