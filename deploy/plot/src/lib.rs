//! # plot: Baton's figures
//!
//! PNG figures drawn from the same numbers as a run's report: its
//! [`Series`](engine::report::Series) (each agent's σᵢ/ηᵢ and each
//! robot's ‖uᵢ‖ tick by tick) and its transitions (the time each took to
//! assemble its graph against the finite-time bound, Section IV-A).
//!
//! - [`run`]: the figures of one run (`baton run --plots DIR`):
//!   `consensus.png` (σ and η against time, the switching thresholds),
//!   `control.png` (mean ‖u‖ with its min–max band, transitions shaded),
//!   `transitions.png` (assembly time, bound and input-limited time per
//!   transition).
//! - [`compare`]: runs side by side (the transition policies of
//!   `glue-7`): ‖u‖ of each, and per transition the duration and mean ‖u‖
//!   over seeds.
//! - [`canvas`]: the drawing surface: plotters into an RGB buffer, a
//!   compiled-in font (no system fonts needed), PNG encoding.
//!
//! Drawn with plotters 0.3.7 without its `ttf` feature (which needs the
//! system's fontconfig and freetype) and without `bitmap_encoder` (it pulls
//! an older `image`): ab_glyph rasterises the text, `png` encodes.

pub mod canvas;
pub mod compare;
pub mod run;
pub mod scale;

pub use canvas::{Figure, PlotError};
pub use run::{Thresholds, run_figures, write_run_plots};
