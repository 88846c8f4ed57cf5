//! The centralized QP built the Robotarium's way reproduces
//! `dxi_reference` of every recorded case in
//! `tests/fixtures/robotarium_si_barrier_v1.json` (recorded by running the
//! Robotarium simulator's barrier certificate) to 1e-6, and its G, h, q
//! equal the QP the Robotarium simulator built. The unicycle mapping is
//! checked against the recorded mapping case. `BATON_FIXTURES` overrides
//! the folder.

use agent::centralized::{TeamQp, robotarium_limit_nominal, robotarium_si_barrier};
use agent::class_k::ClassK;
use agent::unicycle::{NearIdentity, UnicycleCommand};
use mission_kit::{Pose, Vec2};
use serde_json::Value;

fn fixture() -> Value {
    let path = test_support::fixtures::path("robotarium_si_barrier_v1.json");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read fixture {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn num(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

/// A 2×N row-major array [[x…],[y…]] as N vectors.
fn columns(v: &Value) -> Vec<Vec2> {
    let rows = v.as_array().expect("2xN array");
    let xs = rows[0].as_array().unwrap();
    let ys = rows[1].as_array().unwrap();
    xs.iter()
        .zip(ys)
        .map(|(x, y)| Vec2::new(num(x), num(y)))
        .collect()
}

fn dense_rows(qp: &TeamQp) -> Vec<Vec<f64>> {
    let p = qp.problem();
    let mut g = vec![vec![0.0; p.variables()]; p.b.len()];
    for &(r, c, v) in &p.a_entries {
        g[r][c] += v;
    }
    g
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn centralized_qp_reproduces_every_robotarium_case() {
    let data = fixture();
    let cases = data["si_cases"].as_array().expect("si_cases");
    assert!(
        cases.len() >= 11,
        "expected the 11 recorded cases, found {}",
        cases.len()
    );
    let mut worst = 0.0f64;
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let params = &case["params"];
        let gain = num(&params["barrier_gain"]);
        let radius = num(&params["safety_radius"]);
        let limit = num(&params["magnitude_limit"]);
        let x = columns(&case["x"]);
        let nominal = columns(&case["dxi_nominal"]);
        let mut qp = robotarium_si_barrier(&x, &nominal, gain, radius, limit).unwrap();
        if case["function"].as_str()
            == Some("create_single_integrator_barrier_certificate_with_boundary")
        {
            let b: Vec<f64> = params["boundary_points"]
                .as_array()
                .unwrap()
                .iter()
                .map(num)
                .collect();
            qp.add_robotarium_boundary([b[0], b[1], b[2], b[3]], radius, gain);
        }

        // The assembled QP is the one rps built.
        let g_rps: Vec<Vec<f64>> = case["qp"]["G"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_array().unwrap().iter().map(num).collect())
            .collect();
        let h_rps: Vec<f64> = case["qp"]["h"]
            .as_array()
            .unwrap()
            .iter()
            .map(num)
            .collect();
        let q_rps: Vec<f64> = case["qp"]["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(num)
            .collect();
        let g = dense_rows(&qp);
        assert_eq!(g.len(), g_rps.len(), "{name}: row count");
        for (r, (ours, theirs)) in g.iter().zip(&g_rps).enumerate() {
            for (c, (a, b)) in ours.iter().zip(theirs).enumerate() {
                assert!(close(*a, *b, 1e-9), "{name}: G[{r}][{c}] = {a} vs rps {b}");
            }
            assert!(
                close(qp.problem().b[r], h_rps[r], 1e-9),
                "{name}: h[{r}] = {} vs rps {}",
                qp.problem().b[r],
                h_rps[r]
            );
        }
        for (k, (a, b)) in qp.problem().q.iter().zip(&q_rps).enumerate() {
            assert!(close(*a, *b, 1e-9), "{name}: q[{k}] = {a} vs rps {b}");
        }

        // And its optimum is the reference optimum.
        let out = qp.solve().unwrap_or_else(|e| panic!("{name}: {e}"));
        let reference = columns(&case["dxi_reference"]);
        for (i, (u, r)) in out.iter().zip(&reference).enumerate() {
            let err = (u - r).amax();
            worst = worst.max(err);
            assert!(
                err <= 1e-6,
                "{name}: robot {i}: {u:?} vs reference {r:?} (off by {err:e})"
            );
        }
        // rps itself used loose tolerances: it agrees only to ~2e-2.
        let rps = columns(&case["dxi_out_rps"]);
        for (u, r) in out.iter().zip(&rps) {
            assert!((u - r).amax() <= 2e-2, "{name}: far from rps's own answer");
        }
    }
}

#[test]
fn speed_limit_rescaling_matches_rps() {
    let v = robotarium_limit_nominal(&[Vec2::new(0.5, 0.3), Vec2::new(0.1, 0.0)], 0.2);
    assert!((v[0].norm() - 0.2).abs() < 1e-15);
    assert_eq!(v[1], Vec2::new(0.1, 0.0));
    // The cubic class-K function is the rps gain·h³.
    assert_eq!(ClassK::Cubic { gamma: 100.0 }.eval(0.5), 12.5);
}

#[test]
fn unicycle_mapping_matches_the_recorded_case() {
    let data = fixture();
    let case = &data["mapping_cases"][0];
    let d = num(&case["projection_distance"]);
    let poses = case["poses"].as_array().unwrap();
    let row = |k: usize| -> Vec<f64> { poses[k].as_array().unwrap().iter().map(num).collect() };
    let (xs, ys, thetas) = (row(0), row(1), row(2));
    let dxi = columns(&case["dxi"]);
    let dxu = columns(&case["dxu"]);
    let si_to_uni = columns(&case["si_to_uni_mapping_dyn"]);
    let uni_to_si_states = columns(&case["uni_to_si_states"]);
    let uni_to_si_dyn = columns(&case["uni_to_si_dyn"]);
    let map = NearIdentity {
        projection_distance: d,
        angular_limit: Some(std::f64::consts::PI),
    };
    for i in 0..xs.len() {
        let pose = Pose::new(xs[i], ys[i], thetas[i]);
        let cmd = map.to_unicycle(&pose, dxi[i]);
        assert!((cmd.v - si_to_uni[i].x).abs() < 1e-12, "robot {i}: v");
        assert!((cmd.omega - si_to_uni[i].y).abs() < 1e-12, "robot {i}: ω");
        assert!(
            (map.point(&pose) - uni_to_si_states[i]).amax() < 1e-12,
            "robot {i}: point"
        );
        let back = map.to_single_integrator(
            &pose,
            UnicycleCommand {
                v: dxu[i].x,
                omega: dxu[i].y,
            },
        );
        assert!((back - uni_to_si_dyn[i]).amax() < 1e-12, "robot {i}: ṗ");
    }
}
