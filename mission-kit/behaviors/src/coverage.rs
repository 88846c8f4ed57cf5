//! Voronoi area coverage: Lloyd's gradient flow (Cortés, Martínez, Karataş
//! & Bullo, "Coverage control for mobile sensing networks", IEEE T-RA 2004).
//!
//! # The law
//! ```text
//! ûᵢ = sat_v( k (Cᵢ − xᵢ) )
//! ```
//! with Cᵢ the centre of mass of agent i's Voronoi cell Vᵢ under the density
//! φ, and sat_v scaling a vector down to length v (`max_speed`). Unsaturated,
//! this is −(k / 2Mᵢ) ∂H/∂xᵢ for the coverage cost
//! H(x) = Σᵢ ∫_{Vᵢ} ‖p − xᵢ‖² φ(p) dp ([`crate::voronoi::coverage_cost`]),
//! so H decreases along the flow and the team converges to a centroidal
//! Voronoi configuration (xᵢ = Cᵢ ∀i); saturation only rescales each ûᵢ by
//! a positive factor, which keeps ∂H/∂xᵢ · ûᵢ ≤ 0.
//!
//! # What agent i knows
//! Vᵢ is computed by agent i alone, from its own position and the positions
//! of the neighbours it *hears* this tick (`ctx.neighbors`, in range, not
//! only its required-graph neighbours). The consequence: if some Voronoi
//! neighbour j is out of range, i's cell is larger than its true cell
//! (it is the cell of a partition without j) and overlaps j's, so Cᵢ is
//! biased towards j's region and the team may settle where the locally
//! computed cells are centroidal but the true partition is not. Agent i can
//! check locally whether its cell is exact: if it hears every robot within
//! range ρ and its computed cell has radius R ≤ ρ/2 ([`Cell::radius`]), no
//! unheard robot can cut it (Cortés, Martínez & Bullo, "Spatially-distributed
//! coverage optimization and control with limited-range interactions", ESAIM
//! COCV 2005; tested in `voronoi::tests`). With a 0.5 m radio range this
//! holds only for cells of radius ≤ 0.25 m, so in a building the team acts
//! on overlapping, over-large cells until it is dense enough.
//!
//! # Required graph and completion
//! The graph is the caller's (e.g. a line over the team, or the plan's); it
//! only tells the framework which links to keep. Agent i is done when
//! ‖Cᵢ − xᵢ‖ ≤ ε, a local test.
//!
//! # Degenerate cases
//! An empty cell (agent outside the domain with everyone nearer; zero
//! density over its cell) has no centroid: the target is then the closest
//! point of the domain ([`crate::voronoi::target`]), so an agent inside
//! stays put and counts as done, and one outside is drawn in. A
//! non-finite own position gives ûᵢ = 0 and "not done". ûᵢ is never NaN.

use crate::voronoi::{Cell, Density, Domain, Quadrature, Site, Uniform, cell_of, target};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use std::sync::Arc;

/// Voronoi coverage of a domain (see the module docs for the law).
#[derive(Clone, Debug)]
pub struct Coverage {
    graph: Graph,
    domain: Arc<Domain>,
    density: Arc<dyn Density>,
    /// How the density is integrated over a cell.
    pub quadrature: Quadrature,
    /// k: gain towards the centroid (1/s).
    pub gain: f64,
    /// v: the largest speed asked for (m/s).
    pub max_speed: f64,
    /// ε: ‖Cᵢ − xᵢ‖ below which agent i is done (m).
    pub epsilon: f64,
}

fn saturate(u: Vec2, v: f64) -> Vec2 {
    let n = u.norm();
    if n > v && n > 0.0 { u * (v / n) } else { u }
}

fn finite(p: Vec2) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

impl Coverage {
    /// Coverage of `domain` with uniform density over `graph`.
    /// Defaults: k = 1 /s, v = 0.2 m/s, ε = 0.02 m, quadrature h = 0.5 m.
    pub fn new(graph: Graph, domain: impl Into<Arc<Domain>>) -> Self {
        Coverage {
            graph,
            domain: domain.into(),
            density: Arc::new(Uniform),
            quadrature: Quadrature::default(),
            gain: 1.0,
            max_speed: 0.2,
            epsilon: 0.02,
        }
    }

    /// The same behavior with density φ.
    pub fn with_density(mut self, density: Arc<dyn Density>) -> Self {
        self.density = density;
        self
    }

    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    pub fn density(&self) -> &dyn Density {
        self.density.as_ref()
    }

    /// Agent `ctx.me`'s cell as it computes it from what it hears: what the
    /// Rerun bridge draws under `swarm/voronoi/<i>` (use
    /// [`Cell::boundary`] for line strips, [`Cell::pieces`] for fills).
    pub fn local_cell(&self, ctx: &BehaviorContext<'_>) -> Cell {
        let me = Site::new(u64::from(ctx.me.0), ctx.position);
        let heard: Vec<Site> = ctx
            .neighbors
            .iter()
            .filter(|n| n.id != ctx.me)
            .map(|n| Site::new(u64::from(n.id.0), n.position))
            .collect();
        cell_of(&self.domain, me, &heard)
    }

    /// Cᵢ, or the fallback target of an empty cell (module docs); `None`
    /// only for a non-finite own position.
    pub fn target(&self, ctx: &BehaviorContext<'_>) -> Option<Vec2> {
        if !finite(ctx.position) {
            return None;
        }
        let t = target(
            &self.local_cell(ctx),
            &self.domain,
            self.density(),
            &self.quadrature,
        );
        finite(t).then_some(t)
    }
}

impl Behavior for Coverage {
    fn name(&self) -> &str {
        "voronoi-coverage"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let Some(c) = self.target(ctx) else {
            return Vec2::zeros();
        };
        let u = saturate((c - ctx.position) * self.gain, self.max_speed);
        if finite(u) { u } else { Vec2::zeros() }
    }

    /// Agent `ctx.me`'s cell as it computes it from what it hears
    /// ([`Coverage::local_cell`]), as rings ([`Cell::rings`]).
    fn cell(&self, ctx: &BehaviorContext<'_>) -> Option<Vec<Vec<Vec2>>> {
        finite(ctx.position).then(|| self.local_cell(ctx).rings(&self.domain))
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.target(ctx)
            .is_some_and(|c| (c - ctx.position).norm() <= self.epsilon)
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![
            Parameter {
                name: "gain",
                value: self.gain,
                unit: "1/s",
                meaning: "gain k of u = k (C - x) towards the cell's centre of mass",
            },
            Parameter {
                name: "max_speed",
                value: self.max_speed,
                unit: "m/s",
                meaning: "the nominal speed is saturated at this value",
            },
            Parameter {
                name: "epsilon",
                value: self.epsilon,
                unit: "m",
                meaning: "an agent is done when its cell's centre of mass is this close",
            },
            Parameter {
                name: "quadrature_max_edge",
                value: self.quadrature.max_edge,
                unit: "m",
                meaning: "largest sub-triangle edge when integrating a non-uniform density",
            },
        ]
    }
}

#[cfg(test)]
#[path = "coverage_tests.rs"]
mod tests;
