//! Scatter: spread out until every robot is at least a distance apart,
//! staying inside a region.
//!
//! # The law
//! With R = d(1 + m) the repulsion range (d the distance to reach, m a
//! margin so the robots settle strictly beyond d), rᵢⱼ = ‖xᵢ − xⱼ‖, and
//! for the region's boundary the closest point q, the signed distance
//! b (positive inside) and the inward unit normal n:
//!
//! ```text
//! ûᵢ = sat_v( k Σ_{j heard, rᵢⱼ < R} (R − rᵢⱼ)(xᵢ − xⱼ)/rᵢⱼ  +  k max(0, R/2 − b) n )
//! ```
//!
//! the negative gradient of the penalty Σ ½k(R − rᵢⱼ)²₊ + ½k(R/2 − b)²₊:
//! the classic artificial-potential repulsion (Khatib, "Real-time obstacle
//! avoidance for manipulators and mobile robots", IJRR 5(1), 1986) in the
//! dispersion form of Howard, Matarić & Sukhatme, "Mobile sensor network
//! deployment using potential fields", DARS 2002. The region term keeps
//! each robot R/2 inside the boundary, so the robots end as discs of
//! radius R/2 packed into the region: a region too small for that packing
//! never completes. Robots on one point split along a direction fixed by
//! their ids (the lower id one way, the higher the other).
//!
//! # Required graph and completion
//! The caller's graph, usually empty (scattering breaks links); its nodes
//! are the team, and agents off it hold and are done. Member i is done when
//! it is inside the region and every robot it hears is at least d away.

use super::control::{NotPositive, positive, saturate, tie_break_direction};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter};
use mission_kit::geometry::{Polygon, Vec2};
use mission_kit::graph::Graph;
use thiserror::Error;

/// Why a scatter was refused.
#[derive(Debug, Error, PartialEq)]
pub enum ScatterError {
    #[error("the scatter region is not a simple polygon")]
    BadRegion,
    #[error(transparent)]
    Parameter(#[from] NotPositive),
}

/// Spread to at least `distance` apart inside `region` (module docs).
#[derive(Clone, Debug)]
pub struct Scatter {
    graph: Graph,
    region: Polygon,
    distance: f64,
    margin: f64,
    max_speed: f64,
    /// k: repulsion gain (1/s).
    pub gain: f64,
}

impl Scatter {
    /// The nodes of `graph` spread to `distance` d apart inside `region` at
    /// up to `max_speed`. Defaults: margin m = 0.1, k = 2.
    pub fn new(
        graph: Graph,
        distance: f64,
        region: Polygon,
        max_speed: f64,
    ) -> Result<Self, ScatterError> {
        if !region.is_simple() {
            return Err(ScatterError::BadRegion);
        }
        Ok(Scatter {
            graph,
            region,
            distance: positive("distance", distance)?,
            margin: 0.1,
            max_speed: positive("max_speed", max_speed)?,
            gain: 2.0,
        })
    }

    /// The same scatter with margin `m` > 0 (repulsion range d(1 + m)).
    pub fn with_margin(mut self, margin: f64) -> Result<Self, ScatterError> {
        self.margin = positive("margin", margin)?;
        Ok(self)
    }

    /// R = d(1 + m), the repulsion range (m).
    pub fn range(&self) -> f64 {
        self.distance * (1.0 + self.margin)
    }

    pub fn region(&self) -> &Polygon {
        &self.region
    }

    /// The region term at `x`.
    fn region_push(&self, x: Vec2) -> Vec2 {
        let q = self.region.closest_boundary_point(x);
        let inside = self.region.contains(x);
        let b = (x - q).norm();
        let signed = if inside { b } else { -b };
        let depth = self.range() / 2.0 - signed;
        if depth <= 0.0 {
            return Vec2::zeros();
        }
        let inward = if b > 1e-9 {
            if inside { (x - q) / b } else { (q - x) / b }
        } else {
            // On the boundary: towards the centroid.
            let c = self.region.centroid() - x;
            if c.norm() > 1e-9 {
                c.normalize()
            } else {
                Vec2::zeros()
            }
        };
        self.gain * depth * inward
    }
}

impl Behavior for Scatter {
    fn name(&self) -> &str {
        "scatter"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        if !self.graph.contains_node(ctx.me) {
            return Vec2::zeros();
        }
        let range = self.range();
        let mut u = Vec2::zeros();
        for n in ctx.neighbors.iter().filter(|n| n.id != ctx.me) {
            let away = ctx.position - n.position;
            let r = away.norm();
            if r < range {
                let dir = if r > 1e-9 {
                    away / r
                } else {
                    tie_break_direction(ctx.me.0, n.id.0)
                };
                u += self.gain * (range - r) * dir;
            }
        }
        saturate(u + self.region_push(ctx.position), self.max_speed)
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        if !self.graph.contains_node(ctx.me) {
            return true;
        }
        self.region.contains(ctx.position)
            && ctx
                .neighbors
                .iter()
                .filter(|n| n.id != ctx.me)
                .all(|n| (n.position - ctx.position).norm() >= self.distance)
    }

    fn parameters(&self) -> Vec<Parameter> {
        let p = Parameter::new;
        vec![
            p(
                "distance",
                self.distance,
                "m",
                "d, the least distance between robots when done",
            ),
            p("margin", self.margin, "1", "m, repulsion reaches d(1 + m)"),
            p(
                "max_speed",
                self.max_speed,
                "m/s",
                "v, saturation of the nominal control",
            ),
            p("gain", self.gain, "1/s", "k, repulsion gain"),
            p(
                "region_area",
                self.region.area(),
                "m^2",
                "area of the region to stay in",
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::TestRng;
    use crate::testsim::{Sim, ids};
    use mission_kit::ids::AgentId;

    fn arena() -> Polygon {
        Polygon::rectangle(Vec2::new(-1.2, -1.2), Vec2::new(1.2, 1.2))
    }

    #[test]
    fn refuses_bad_scatters() {
        let bow = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ]);
        let g = Graph::empty(ids(3));
        assert_eq!(
            Scatter::new(g.clone(), 0.4, bow, 0.2).unwrap_err(),
            ScatterError::BadRegion
        );
        assert!(Scatter::new(g.clone(), -0.4, arena(), 0.2).is_err());
        assert!(
            Scatter::new(g, 0.4, arena(), 0.2)
                .unwrap()
                .with_margin(0.0)
                .is_err()
        );
    }

    #[test]
    fn eight_robots_from_a_huddle_spread_to_the_distance() {
        let team = ids(8);
        let b = Scatter::new(Graph::empty(team.clone()), 0.4, arena(), 0.2).unwrap();
        for seed in 0..25 {
            let mut rng = TestRng::new(40 + seed);
            let mut x = rng.spread(8, 0.15, 0.0);
            x[1] = x[0]; // two on one point
            let centre = Vec2::new(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8));
            for p in x.iter_mut() {
                *p += centre;
            }
            let mut sim = Sim::new(&team, x, 0.01, 0.2);
            assert!(sim.run_until_complete(&b, 6000), "seed {seed}: {:?}", sim.x);
            for i in 0..8 {
                assert!(arena().contains(sim.x[i]), "seed {seed}: {i} left");
                for j in 0..i {
                    let r = (sim.x[i] - sim.x[j]).norm();
                    assert!(r >= 0.4, "seed {seed}: {i},{j} at {r}");
                }
            }
        }
    }

    #[test]
    fn a_robot_outside_comes_back_in_and_one_alone_holds() {
        let b = Scatter::new(Graph::empty(ids(1)), 0.4, arena(), 0.2).unwrap();
        let mut sim = Sim::new(&ids(1), vec![Vec2::new(2.0, 0.3)], 0.01, 0.2);
        assert!(!sim.all_complete(&b));
        assert!(sim.run_until_complete(&b, 2000));
        sim.run_watched(&b, 500, |_| {});
        assert!(arena().contains(sim.x[0]));
        assert!(sim.x[0].x <= 1.2 - 0.2 - 1e-3, "{:?}", sim.x[0]);
        // Not a member: holds.
        let ctx = crate::testsim::lone_context(
            AgentId(5),
            Vec2::new(5.0, 5.0),
            0.0,
            &[],
            mission_kit::facts::Facts::none(),
        );
        assert_eq!(b.nominal_control(&ctx), Vec2::zeros());
        assert!(b.is_complete(&ctx));
    }
}
