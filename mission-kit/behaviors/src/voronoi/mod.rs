//! Voronoi partitions of a polygonal domain among robots, and the coverage
//! cost that Lloyd's algorithm and the [`crate::Coverage`]
//! behavior descend (docs/design.md §7, "Voronoi area coverage").
//!
//! The domain Q is a simple polygon, convex or not, minus holes (obstacles,
//! interior walls drawn as thin polygons): a building interior with rooms.
//! Robot i's cell is Vᵢ = {p ∈ Q : ‖p − xᵢ‖ ≤ ‖p − xⱼ‖ ∀j} (Euclidean
//! distance, as in Cortés et al. 2004; a geodesic cell that "goes around"
//! walls is a different object and is not built here).
//!
//! # How cells are made, and why so
//! Q is triangulated once ([`Domain::new`], constrained Delaunay by
//! `spade`). A cell is Q ∩ ⋂ⱼ Hᵢⱼ for the bisector half-planes Hᵢⱼ, i.e.
//! ⋃ₜ (Tₜ ∩ ⋂ⱼ Hᵢⱼ) over the triangles Tₜ of Q: every clip is convex ∩
//! half-plane, which Sutherland–Hodgman does exactly. Clipping the
//! non-convex outer ring itself by the half-planes would also give exact
//! areas but leaves zero-area bridges where a cell splits in two (an
//! L-shape cut across both arms, two rooms behind one wall), and holes would
//! need a polygon difference on top; the triangle route has neither
//! problem. Consequences: each cell is a list of disjoint convex pieces
//! (several parts when the cell is disconnected), areas of the cells add up
//! to area(Q) up to rounding (measured worst 3e-14 m² over the square, L,
//! U and 12 m × 8 m building test domains, 1 to 12 robots), and
//! the boundary for drawing is rebuilt from the domain edges and bisector
//! lines ([`Cell::boundary`]) with no bridges.
//!
//! # Why not the `geo` crate
//! geo (0.33) has `Voronoi::voronoi_cells_with_params` with a
//! `VoronoiClip::Polygon` boundary, but reading its source
//! (`geo/src/algorithm/voronoi.rs`) shows two faults on our domains: it
//! skips the clip for every cell whose bounding box lies inside the clip
//! polygon's bounding box — right for a rectangle, wrong for an L, a U or a
//! building with walls, where such a cell comes back unclipped over the
//! notch or the walls — and it flattens multi-part intersections into the
//! output list, so a cell split in two (or clipped away) shifts every later
//! index and "cell i belongs to robot i" no longer holds. It would also add
//! geo and its i_overlay/rstar stacks to every agent binary (docs/design.md §1: an
//! agent for a real robot stays small). We do not link geo, so these points
//! are not demonstrated by a test here. What the cells need is small: a
//! constrained triangulation (from `spade`, the same triangulator geo uses,
//! already in the workspace through rapier's parry) and convex half-plane
//! clips.
//!
//! # Edge cases (all tested, none gives NaN)
//! - Two robots at exactly the same point: split by symbolic perturbation
//!   (each reads as xₖ + ε dₖ, dₖ a direction fixed by its key), so each
//!   gets a cone of the shared cell ([`HalfPlane::bisector`]).
//! - A robot outside Q: its cell is the part of Q nearer to it, possibly
//!   empty; an empty cell has no centroid and [`target`] sends the robot to
//!   the closest point of Q.
//! - A robot on the boundary of Q or of a hole: nothing special.
//! - A non-finite position: that site owns nothing and constrains no one.
//!
//! # Layout
//! - [`domain`]: [`Domain`], validation and triangulation.
//! - [`clip`]: [`HalfPlane`] and the convex clips.
//! - [`cell`]: [`Site`], [`Cell`], [`cell_of`], [`partition`].
//! - [`density`]: [`Density`] φ, [`Quadrature`] (accuracy documented there).
//! - [`lloyd`]: [`coverage_cost`] H(x), [`lloyd_step`], [`target`].

pub mod cell;
pub mod clip;
pub mod density;
pub mod domain;
pub mod lloyd;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_lloyd;

pub use cell::{Cell, Site, cell_of, partition};
pub use clip::HalfPlane;
pub use density::{Bump, Density, DensityFn, GaussianMixture, Moments, Quadrature, Uniform};
pub use domain::{Domain, DomainError};
pub use lloyd::{coverage_cost, lloyd_step, partition_cost, target};
