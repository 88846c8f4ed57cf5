//! The coverage cost and Lloyd's algorithm (full information).
//!
//! H(x) = Σᵢ ∫_{Vᵢ(x)} ‖p − xᵢ‖² φ(p) dp (Cortés, Martínez, Karataş &
//! Bullo, "Coverage control for mobile sensing networks", IEEE T-RA 2004,
//! eq. (1) with f(r) = r²). Its partial derivative is
//! ∂H/∂xᵢ = 2 Mᵢ (xᵢ − Cᵢ), Mᵢ the mass and Cᵢ the centre of mass of Vᵢ, so
//! the gradient flow is ẋᵢ = k (Cᵢ − xᵢ) (the [`crate::Coverage`]
//! law) and its discrete twin is Lloyd's step xᵢ ← Cᵢ. Each Lloyd step
//! cannot increase H: moving each xᵢ to Cᵢ minimises ∫_{Vᵢ} ‖p − xᵢ‖² φ for
//! the fixed partition (parallel-axis theorem), then re-partitioning gives
//! every point its nearest site. That argument holds for any domain, convex
//! or not, and for the quadrature's discrete measure as long as it does not
//! move between the two half-steps (exact for uniform and low-degree
//! polynomial φ, see [`super::density`]).

use super::cell::{Cell, partition};
use super::density::{Density, Quadrature};
use super::domain::Domain;
use mission_kit::geometry::Vec2;

/// H(x) over a computed partition (each cell about its own site).
pub fn partition_cost(cells: &[Cell], density: &dyn Density, quadrature: &Quadrature) -> f64 {
    cells
        .iter()
        .map(|c| c.moments(density, quadrature).second)
        .sum()
}

/// H(x) = Σᵢ ∫_{Vᵢ} ‖p − xᵢ‖² φ(p) dp for robots at `positions`
/// (full-information partition of `domain`).
pub fn coverage_cost(
    domain: &Domain,
    positions: &[Vec2],
    density: &dyn Density,
    quadrature: &Quadrature,
) -> f64 {
    partition_cost(&partition(domain, positions), density, quadrature)
}

/// The target of a site whose cell is `cell`: its centre of mass, or, for
/// a cell with no mass, the closest point of the domain to the site (the
/// site itself if it is inside, so it stays; a site outside is drawn in).
pub fn target(
    cell: &Cell,
    domain: &Domain,
    density: &dyn Density,
    quadrature: &Quadrature,
) -> Vec2 {
    cell.mass_centroid(density, quadrature)
        .unwrap_or_else(|| domain.closest_point(cell.site.position))
}

/// One Lloyd step: every robot moves to [`target`] of its cell.
pub fn lloyd_step(
    domain: &Domain,
    positions: &[Vec2],
    density: &dyn Density,
    quadrature: &Quadrature,
) -> Vec<Vec2> {
    partition(domain, positions)
        .iter()
        .map(|c| target(c, domain, density, quadrature))
        .collect()
}
