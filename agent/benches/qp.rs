//! Criterion benchmarks of the QP solvers.
//!
//! - `per_robot/{exact,clarabel}/<m>`: the per-robot QP with m = 4, 8, 12,
//!   16, 32 rows, both solvers on the same 64 problems per size (time per
//!   problem = reported time / 64). Problems look like a robot's: an
//!   input-bound polygon plus neighbour rows through a feasible region,
//!   with a nominal outside it so one or two rows end up active.
//! - `centralized/<N>`: the team QP of Section IV for N = 8, 50, 200
//!   robots scattered at 0.25 m minimum spacing (about one robot per
//!   0.15 m²), heading to random goals: collision rows (α = 10h, Dₐ =
//!   0.17 m) for the pairs within 1 m, and each robot's octagon input
//!   bound (0.2 m/s).
//! - `centralized_robotarium/<N>`: the Robotarium's certificate (all pairs,
//!   γh³) at N = 8 and 50; at N = 200 its far-pair rows (right-hand sides
//!   above 1e8) stall Clarabel, see `TeamQp::add_collision_pairs_within`.
//!
//! Run: `cargo bench -p baton-agent --bench qp`; medians are in
//! `$CARGO_TARGET_DIR/criterion/<group>/<id>/new/estimates.json`.

use agent::ClassK;
use agent::HalfPlane;
use agent::centralized::{TeamQp, robotarium_si_barrier};
use agent::constraints::input_bound_rows;
use agent::qp::{ClarabelSolver, ExactSolver, Qp2Solver};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mission_kit::Vec2;
use rand::RngExt;
use std::hint::black_box;
use test_support::rng::{ChaCha8Rng, seeded};

const PROBLEMS: usize = 64;

fn robot_problem(rng: &mut ChaCha8Rng, m: usize) -> (Vec2, Vec<HalfPlane>) {
    // Input polygon with min(m, 8) sides (at least 3), the rest neighbours.
    let sides = m.clamp(3, 8).min(m);
    let mut rows: Vec<HalfPlane> = if m >= 3 {
        input_bound_rows(0.2, sides).map(|r| r.plane).collect()
    } else {
        Vec::new()
    };
    let u0 = Vec2::new(rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05));
    while rows.len() < m {
        let t: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let a = Vec2::new(t.cos(), t.sin()) * rng.random_range(0.2..1.5);
        rows.push(HalfPlane::new(a, a.dot(&u0) + rng.random_range(0.0..0.1)));
    }
    let t: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let nominal = Vec2::new(t.cos(), t.sin()) * rng.random_range(0.1..0.4);
    (nominal, rows)
}

fn per_robot(c: &mut Criterion) {
    let mut group = c.benchmark_group("per_robot");
    for m in [4usize, 8, 12, 16, 32] {
        let mut rng = seeded(m as u64);
        let problems: Vec<(Vec2, Vec<HalfPlane>)> =
            (0..PROBLEMS).map(|_| robot_problem(&mut rng, m)).collect();
        group.throughput(Throughput::Elements(PROBLEMS as u64));
        group.bench_with_input(BenchmarkId::new("exact", m), &problems, |b, ps| {
            let mut s = ExactSolver::default();
            b.iter(|| {
                for (nominal, rows) in ps {
                    black_box(s.solve(black_box(*nominal), black_box(rows)).unwrap());
                }
            })
        });
        group.bench_with_input(BenchmarkId::new("clarabel", m), &problems, |b, ps| {
            let mut s = ClarabelSolver::default();
            b.iter(|| {
                for (nominal, rows) in ps {
                    black_box(s.solve(black_box(*nominal), black_box(rows)).unwrap());
                }
            })
        });
    }
    group.finish();
}

fn scatter(rng: &mut ChaCha8Rng, n: usize) -> Vec<Vec2> {
    let half = (n as f64 * 0.15).sqrt() / 2.0;
    let mut pts: Vec<Vec2> = Vec::with_capacity(n);
    while pts.len() < n {
        let p = Vec2::new(rng.random_range(-half..half), rng.random_range(-half..half));
        if pts.iter().all(|q| (p - q).norm() >= 0.25) {
            pts.push(p);
        }
    }
    pts
}

fn team(n: usize) -> (Vec<Vec2>, Vec<Vec2>) {
    let mut rng = seeded(1000 + n as u64);
    let x = scatter(&mut rng, n);
    let goals = scatter(&mut rng, n);
    let nominal = x.iter().zip(&goals).map(|(p, g)| g - p).collect();
    (x, nominal)
}

fn centralized(c: &mut Criterion) {
    let mut group = c.benchmark_group("centralized");
    group.sample_size(10);
    for n in [8usize, 50, 200] {
        group.bench_with_input(BenchmarkId::from_parameter(n), &team(n), |b, (x, v)| {
            b.iter(|| {
                let mut qp = TeamQp::new(x, v).unwrap();
                qp.add_collision_pairs_within(0.17, &ClassK::Linear { gamma: 10.0 }, 1.0)
                    .add_input_bounds(0.2, 8);
                black_box(qp.solve().unwrap())
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("centralized_robotarium");
    group.sample_size(10);
    for n in [8usize, 50] {
        group.bench_with_input(BenchmarkId::from_parameter(n), &team(n), |b, (x, v)| {
            b.iter(|| {
                let qp = robotarium_si_barrier(x, v, 100.0, 0.17, 0.2).unwrap();
                black_box(qp.solve().unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, per_robot, centralized);
criterion_main!(benches);
