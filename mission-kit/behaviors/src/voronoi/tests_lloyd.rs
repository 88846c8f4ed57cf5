//! Lloyd's algorithm with full information: the coverage cost never rises
//! (within rounding, or within the documented quadrature error for a
//! Gaussian density) and the robots converge to a centroidal Voronoi
//! configuration, on convex and non-convex domains.

use super::tests::{Rng, all_domains, building, l_shape};
use super::*;
use mission_kit::geometry::Vec2;

/// φ(p) = 1 + 0.6·u + 0.4·u·v² with u, v ∈ [0, 1] the position scaled to
/// the domain's box: degree 3, so the quadrature is exact (module docs of
/// [`super::density`]) and the descent argument holds to rounding.
#[derive(Debug)]
struct Cubic {
    min: Vec2,
    size: Vec2,
}

impl Density for Cubic {
    fn value(&self, p: Vec2) -> f64 {
        let u = (p.x - self.min.x) / self.size.x;
        let v = (p.y - self.min.y) / self.size.y;
        1.0 + 0.6 * u + 0.4 * u * v * v
    }
}

fn cubic(d: &Domain) -> Cubic {
    let (min, max) = d.bounds();
    Cubic {
        min,
        size: max - min,
    }
}

struct Run {
    costs: Vec<f64>,
    /// max over robots of ‖Cᵢ − xᵢ‖ at the end.
    residual: f64,
    /// Largest rise H_{k+1} − H_k seen, relative to H₀ (≤ 0 when monotone).
    worst_rise: f64,
    /// Where the robots ended.
    last: Vec<Vec2>,
}

fn run_lloyd(d: &Domain, x0: Vec<Vec2>, phi: &dyn Density, q: &Quadrature, iters: usize) -> Run {
    let mut x = x0;
    let mut costs = vec![coverage_cost(d, &x, phi, q)];
    for _ in 0..iters {
        x = lloyd_step(d, &x, phi, q);
        assert!(x.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
        costs.push(coverage_cost(d, &x, phi, q));
    }
    let next = lloyd_step(d, &x, phi, q);
    let residual = x
        .iter()
        .zip(&next)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    let worst_rise = costs
        .windows(2)
        .map(|w| (w[1] - w[0]) / costs[0])
        .fold(f64::MIN, f64::max);
    Run {
        costs,
        residual,
        worst_rise,
        last: x,
    }
}

fn starts(d: &Domain, n: usize, seed: u64) -> Vec<Vec2> {
    let mut rng = Rng::new(seed);
    (0..n).map(|_| rng.in_domain(d)).collect()
}

#[test]
fn lloyd_descends_and_converges_uniform_density() {
    for (name, d) in all_domains() {
        for seed in 0..3 {
            let r = run_lloyd(
                &d,
                starts(&d, 6, 40 + seed),
                &Uniform,
                &Quadrature::default(),
                400,
            );
            assert!(
                r.worst_rise <= 1e-12,
                "{name}/{seed}: cost rose by {:e} H₀",
                r.worst_rise
            );
            let (h0, hn) = (r.costs[0], *r.costs.last().unwrap());
            assert!(hn < h0, "{name}/{seed}: {h0} → {hn}");
            assert!(
                r.residual < 1e-3,
                "{name}/{seed}: ‖C − x‖ = {:e}",
                r.residual
            );
        }
    }
}

#[test]
fn lloyd_descends_and_converges_cubic_density() {
    for (name, d) in all_domains() {
        let phi = cubic(&d);
        let r = run_lloyd(&d, starts(&d, 6, 7), &phi, &Quadrature::default(), 400);
        assert!(
            r.worst_rise <= 1e-12,
            "{name}: cost rose by {:e} H₀",
            r.worst_rise
        );
        assert!(r.residual < 1e-3, "{name}: ‖C − x‖ = {:e}", r.residual);
    }
}

#[test]
fn lloyd_gathers_robots_where_a_gaussian_density_peaks() {
    let d = building();
    let peak = Vec2::new(10.0, 6.0);
    let phi = GaussianMixture {
        floor: 0.05,
        bumps: vec![Bump {
            center: peak,
            sigma: 1.5,
            weight: 1.0,
        }],
    };
    let q = Quadrature::new(0.2);
    let x0 = starts(&d, 6, 99);
    let r = run_lloyd(&d, x0.clone(), &phi, &q, 250);
    // Not a polynomial: quadrature points move with the cells, so allow the
    // quadrature's own relative error (module docs) per step.
    assert!(r.worst_rise <= 1e-10, "cost rose by {:e} H₀", r.worst_rise);
    assert!(r.residual < 2e-3, "‖C − x‖ = {:e}", r.residual);
    // More robots near the peak than a uniform density would put there.
    let near = |xs: &[Vec2]| xs.iter().filter(|p| (*p - peak).norm() < 3.0).count();
    let u = run_lloyd(&d, x0, &Uniform, &q, 250).last;
    assert!(
        near(&r.last) > near(&u),
        "{} vs {}",
        near(&r.last),
        near(&u)
    );
}

#[test]
fn lloyd_separates_coincident_robots_and_pulls_in_an_outsider() {
    let d = l_shape();
    let p = Vec2::new(0.7, 0.7);
    let x0 = vec![p, p, p, Vec2::new(3.5, 1.0), Vec2::new(9.0, 9.0)];
    let r = run_lloyd(&d, x0, &Uniform, &Quadrature::default(), 400);
    assert!(r.worst_rise <= 1e-12);
    let x = r.last;
    for i in 0..x.len() {
        assert!(d.contains(x[i]), "robot {i} at {}", x[i]);
        for j in (i + 1)..x.len() {
            assert!(
                (x[i] - x[j]).norm() > 0.3,
                "robots {i} and {j} still together"
            );
        }
    }
}
