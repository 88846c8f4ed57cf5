//! Finite-time assembly (the
//! paper's theorem on Tₖ) and forward invariance, measured.
//!
//! Robots are single integrators with û = 0 and no input bound, so all
//! motion comes from the connectivity rows 2(xᵢ−xⱼ)ᵀuᵢ ≤ ᾱ(h)/2, solved by
//! the exact solver and integrated by Euler with dt = Tₖ/2000, for every
//! ρ ∈ {0, 0.25, 0.5, 0.75} and γ ∈ {0.5, 1, 5}.
//!
//! The theorem assumes every robot's QP stays feasible. The asserted test
//! uses 500 configurations of a family where that holds along the whole
//! run ([`star_forest`]: leaders with up to three followers in a narrow
//! cone, every edge starting beyond Δ); 6,000 runs. It checks:
//! - every required edge is within Δ no later than Tₖ = maxₑ |h₀|^(1−ρ)/(γ(1−ρ))
//!   plus one step. Why one step: the theorem is for continuous time;
//!   holding u over a step adds −dt²‖uᵢ−uⱼ‖² to h, which delays an edge by
//!   up to ½·ln(‖e₀‖/Δ) steps at ρ = 0 (measured: 1.46 steps after an
//!   edge's own bound Tₑ, 1.0 after Tₖ; ρ ≥ 0.25 on time); the first sample
//!   at or after the crossing may be one more step away.
//! - once within Δ an edge stays within Δ up to the discretisation
//!   tolerance of [`dip_tolerance`]: one Euler step from h ≥ 0 lowers h by
//!   at most maxₕ≥₀(dt·ᾱ(h) − h) + dt²U², U the run's largest ‖uᵢ − uⱼ‖.
//!
//! A second test runs a general family (random connected graphs on a
//! circle), where the hypothesis can fail: robots whose required
//! neighbours drift to opposite sides get an infeasible or ill-conditioned
//! QP (large vertex solutions, so large sampling deficits), and the bound
//! plus one step need not hold. What holds at every ρ, and is asserted, is
//! the step itself: while both ends' QPs are feasible, each step raises h
//! by at least the theorem's rate, h⁺ ≥ h − dt·ᾱ(h) − dt²‖uᵢ − uⱼ‖² (each
//! end's row takes ᾱ/2); at ρ = 0 that sums to the discrete bound.
//! Set `BATON_DEBUG_FT=1` to print every infeasible step and stalled edge.
use agent::class_k::FiniteTimeAlpha;
use agent::constraints::{HalfPlane, connectivity_row};
use agent::qp::{ExactSolver, Qp2Solver};
use mission_kit::{AgentId, Vec2};
use rand::RngExt;
use test_support::rng::{ChaCha8Rng, seeded};

const CONFIGURATIONS: usize = 500;
const DELTA: f64 = 0.5;
/// "Within Δ" means h ≥ −1e-9 (Δ² − ‖e‖², so ‖e‖ ≤ Δ + 1e-9 m): with
/// ρ > 0 the push γ|h|^ρ near h = 0 falls under the solver's 1e-10
/// feasibility tolerance, and h creeps towards 0 from about −1e-13.
const H_TOLERANCE: f64 = 1e-9;
const STEPS_PER_BOUND: f64 = 2000.0;

struct Configuration {
    positions: Vec<Vec2>,
    edges: Vec<(usize, usize)>,
}

/// Well-conditioned family: one to three stars. Each hub's leaves sit in a
/// cone of at most 120° (as seen from the hub), at 1.0 to 3.0·Δ, so every
/// robot's required neighbours stay well inside a half-plane and its QP is
/// feasible and well conditioned along the whole run.
fn star_forest(rng: &mut ChaCha8Rng) -> Configuration {
    let stars = rng.random_range(1..=3usize);
    let mut positions = Vec::new();
    let mut edges = Vec::new();
    for s in 0..stars {
        let hub = positions.len();
        let hub_at = Vec2::new(6.0 * s as f64, rng.random_range(-1.0..1.0));
        positions.push(hub_at);
        let leaves = rng.random_range(1..=3usize);
        let axis = rng.random_range(0.0..std::f64::consts::TAU);
        let half_cone = rng.random_range(0.05..(std::f64::consts::PI / 6.0));
        for _ in 0..leaves {
            let t = axis + rng.random_range(-half_cone..half_cone);
            let r = DELTA * rng.random_range(1.05..3.0);
            positions.push(hub_at + Vec2::new(t.cos(), t.sin()) * r);
            edges.push((hub, positions.len() - 1));
        }
    }
    Configuration { positions, edges }
}

/// General family: 3 to 8 robots at random angles (at least 20° apart) on
/// a random circle, in convex position so every QP is feasible at the
/// start, and a random connected graph (spanning tree plus 20 % of the
/// other pairs). Robots with required neighbours on nearly opposite sides
/// appear as the polygon shrinks, and their QP's vertex solution gets large.
fn circle_configuration(rng: &mut ChaCha8Rng) -> Configuration {
    loop {
        let n = rng.random_range(3..=8usize);
        let radius = rng.random_range(0.4..1.6);
        let center = Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let mut angles: Vec<f64> = (0..n)
            .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
            .collect();
        angles.sort_by(f64::total_cmp);
        let spacing = angles
            .windows(2)
            .map(|w| w[1] - w[0])
            .chain(std::iter::once(
                std::f64::consts::TAU - (angles[n - 1] - angles[0]),
            ))
            .fold(f64::INFINITY, f64::min);
        if spacing < 0.35 {
            continue;
        }
        let positions: Vec<Vec2> = angles
            .iter()
            .map(|t| center + Vec2::new(t.cos(), t.sin()) * radius)
            .collect();
        let mut edges = Vec::new();
        for i in 1..n {
            edges.push((rng.random_range(0..i), i));
        }
        for i in 0..n {
            for j in (i + 1)..n {
                if !edges.contains(&(i, j)) && rng.random_bool(0.2) {
                    edges.push((i, j));
                }
            }
        }
        if edges
            .iter()
            .any(|&(i, j)| (positions[i] - positions[j]).norm() > DELTA)
        {
            return Configuration { positions, edges };
        }
    }
}

/// The largest drop of h in one Euler step that starts at h ≥ 0:
/// maxₕ≥₀(dt·γh^ρ − h) + dt²U² (ρ = 0: dt·γ; else at h* = (dtγρ)^(1/(1−ρ))).
fn dip_tolerance(alpha: &FiniteTimeAlpha, dt: f64, u_rel_max: f64) -> f64 {
    let (g, r) = (alpha.gamma, alpha.rho);
    let drift = if r == 0.0 {
        dt * g
    } else {
        let h_star = (dt * g * r).powf(1.0 / (1.0 - r));
        dt * g * h_star.powf(r) - h_star
    };
    drift + dt * dt * u_rel_max * u_rel_max
}

/// What one run measured.
struct RunResult {
    /// Steps after Tₖ at which the last edge entered Δ (≤ 0: on time).
    lateness_steps: f64,
    /// Worst dip below h = 0 after entering, as a fraction of the tolerance.
    dip_ratio: f64,
    infeasible_steps: usize,
    /// ρ = 0 only: whether each edge entered no later than the discrete
    /// bound N·γ·dt ≥ |h₀| + Σₜ dt²‖uᵢ−uⱼ‖² (+1 step) allows.
    within_discrete_bound: bool,
    /// Every edge entered Δ within the horizon.
    entered_all: bool,
    /// At every step where both ends' QPs were feasible, each edge's h rose
    /// by at least the theorem's rate less the hold's dt²‖uᵢ − uⱼ‖².
    rate_held: bool,
}

fn run(cfg: &Configuration, alpha: &FiniteTimeAlpha, horizon_bounds: f64) -> RunResult {
    let n = cfg.positions.len();
    let mut x = cfg.positions.clone();
    let h_of = |x: &[Vec2], (i, j): (usize, usize)| DELTA * DELTA - (x[i] - x[j]).norm_squared();
    let h0: Vec<f64> = cfg.edges.iter().map(|&e| h_of(&x, e)).collect();
    let bounds: Vec<f64> = h0.iter().map(|&h| alpha.time_bound(h)).collect();
    let t_k = bounds.iter().copied().fold(0.0, f64::max);
    let dt = t_k / STEPS_PER_BOUND;
    let horizon = (horizon_bounds * STEPS_PER_BOUND) as usize + 4;
    let mut solver = ExactSolver::default();
    let mut first_in: Vec<Option<usize>> = h0
        .iter()
        .map(|&h| (h >= -H_TOLERANCE).then_some(0))
        .collect();
    let mut min_h_after = vec![f64::INFINITY; cfg.edges.len()];
    // Σ dt²‖uᵢ−uⱼ‖² per edge, up to its entry.
    let mut deficit = vec![0.0; cfg.edges.len()];
    let mut u_rel_max = 0.0f64;
    let mut infeasible_steps = 0;
    let mut rate_held = true;
    let mut rows: Vec<HalfPlane> = Vec::new();
    for step in 0..=horizon {
        for (e, &edge) in cfg.edges.iter().enumerate() {
            let h = h_of(&x, edge);
            match first_in[e] {
                None if h >= -H_TOLERANCE => first_in[e] = Some(step),
                Some(_) => min_h_after[e] = min_h_after[e].min(h),
                None => {}
            }
        }
        if step == horizon {
            break;
        }
        let mut u = vec![Vec2::zeros(); n];
        let mut solved = vec![true; n];
        for (i, ui) in u.iter_mut().enumerate() {
            rows.clear();
            for &(a, b) in &cfg.edges {
                let j = if a == i {
                    b
                } else if b == i {
                    a
                } else {
                    continue;
                };
                rows.push(connectivity_row(x[i], x[j], AgentId(j as u32), DELTA, alpha).plane);
            }
            match solver.solve(Vec2::zeros(), &rows) {
                Ok(sol) => *ui = sol.u,
                Err(err) => {
                    if std::env::var_os("BATON_DEBUG_FT").is_some() {
                        eprintln!(
                            "step {step} agent {i}: {err} x={:?} rows={rows:?} alpha={alpha:?}",
                            x[i]
                        );
                    }
                    infeasible_steps += 1;
                    solved[i] = false;
                }
            }
        }
        for (e, &(i, j)) in cfg.edges.iter().enumerate() {
            let rel = (u[i] - u[j]).norm();
            u_rel_max = u_rel_max.max(rel);
            if first_in[e].is_none() {
                deficit[e] += dt * dt * rel * rel;
            }
        }
        let before: Vec<f64> = cfg.edges.iter().map(|&e| h_of(&x, e)).collect();
        for i in 0..n {
            x[i] += u[i] * dt;
        }
        for (e, &(i, j)) in cfg.edges.iter().enumerate() {
            if solved[i] && solved[j] {
                let h = before[e];
                let hold = dt * dt * (u[i] - u[j]).norm_squared();
                // Each end's row holds up to the solver's feasibility
                // tolerance: together 2·dt·tolerance of h.
                let feasibility = 2.0 * dt * solver.tolerance;
                let floor = h - dt * alpha.eval(h) - hold - feasibility;
                // Round-off of the terms' own size (a vertex solution's
                // hold reaches 1e4 on ill-conditioned steps).
                let scale = 1.0 + h.abs() + hold + dt * alpha.eval(h).abs();
                rate_held &= h_of(&x, (i, j)) >= floor - 1e-12 * scale;
            }
        }
    }
    let tol = dip_tolerance(alpha, dt, u_rel_max);
    let mut result = RunResult {
        lateness_steps: f64::NEG_INFINITY,
        dip_ratio: 0.0,
        infeasible_steps,
        within_discrete_bound: true,
        entered_all: true,
        rate_held,
    };
    for (e, &(i, j)) in cfg.edges.iter().enumerate() {
        // An edge that never entered counts as entering after the horizon.
        let hit = first_in[e].unwrap_or(horizon + 1);
        if first_in[e].is_none() && std::env::var_os("BATON_DEBUG_FT").is_some() {
            eprintln!(
                "edge ({i},{j}) h0={} final h={} bound={} t_k={t_k} x0={:?}",
                h0[e],
                h_of(&x, (i, j)),
                bounds[e],
                cfg.positions
            );
        }
        result.entered_all &= first_in[e].is_some();
        result.lateness_steps = result.lateness_steps.max(hit as f64 - t_k / dt);
        if min_h_after[e] < 0.0 {
            result.dip_ratio = result
                .dip_ratio
                .max((-min_h_after[e] - H_TOLERANCE).max(0.0) / tol);
        }
        if alpha.rho == 0.0 && h0[e] < 0.0 {
            let allowed = ((-h0[e] + deficit[e]) / (alpha.gamma * dt) * (1.0 + 1e-9)).ceil() + 1.0;
            result.within_discrete_bound &= hit as f64 <= allowed;
        }
    }
    result
}

fn grid() -> Vec<FiniteTimeAlpha> {
    let mut out = Vec::new();
    for rho in [0.0, 0.25, 0.5, 0.75] {
        for gamma in [0.5, 1.0, 5.0] {
            out.push(FiniteTimeAlpha::new(gamma, rho).unwrap());
        }
    }
    out
}

#[test]
fn required_edges_assemble_within_the_theorem_bound_and_stay() {
    let mut rng = seeded(20_261_213);
    let configs: Vec<Configuration> = (0..CONFIGURATIONS).map(|_| star_forest(&mut rng)).collect();
    assert!(configs.iter().all(|c| {
        c.edges
            .iter()
            .any(|&(i, j)| (c.positions[i] - c.positions[j]).norm() > DELTA)
    }));
    let mut runs = 0;
    for alpha in grid() {
        for (c, cfg) in configs.iter().enumerate() {
            let r = run(cfg, &alpha, 2.0);
            assert_eq!(
                r.infeasible_steps, 0,
                "configuration {c}: a QP became infeasible"
            );
            assert!(r.entered_all, "configuration {c}: an edge never entered Δ");
            // 1e-9: Tₖ/dt is 2000 up to rounding.
            assert!(
                r.lateness_steps <= 1.0 + 1e-9,
                "ρ={} γ={} configuration {c}: an edge entered Δ {:.3} steps after Tₖ",
                alpha.rho,
                alpha.gamma,
                r.lateness_steps
            );
            assert!(
                r.dip_ratio <= 1.0,
                "ρ={} γ={} configuration {c}: an edge left Δ by {:.3}× the discretisation tolerance",
                alpha.rho,
                alpha.gamma,
                r.dip_ratio
            );
            assert!(
                r.rate_held,
                "ρ={} γ={} configuration {c}: a step raised h less than the rate",
                alpha.rho, alpha.gamma
            );
            runs += 1;
        }
    }
    assert_eq!(runs, CONFIGURATIONS * 12);
}

/// The general family. Every step at which both ends' QPs were feasible
/// raises h at the theorem's rate less the hold (every ρ, every run), and
/// at ρ = 0, on runs with no infeasible step, every edge enters Δ within
/// the discrete bound. Runs in which some robot's QP became infeasible
/// (its required neighbours ended on opposite sides) are outside the
/// theorem's hypothesis for the bound.
#[test]
fn general_configurations_keep_the_theorem_s_rate_at_every_step() {
    let mut rng = seeded(7);
    let configs: Vec<Configuration> = (0..200).map(|_| circle_configuration(&mut rng)).collect();
    for alpha in grid() {
        for (c, cfg) in configs.iter().enumerate() {
            let r = run(cfg, &alpha, 4.0);
            assert!(
                r.rate_held,
                "ρ={} γ={} configuration {c}: a step raised h less than the rate",
                alpha.rho, alpha.gamma
            );
            assert!(
                r.infeasible_steps > 0 || r.within_discrete_bound,
                "ρ=0 γ={} configuration {c}: later than the discrete bound",
                alpha.gamma
            );
        }
    }
}
