//! Known faults of the clarabel crate (0.11.1) that Baton works around in
//! `agent::qp::solve_sparse_qp_robust`. Each test asserts that the fault is
//! still there; when one starts failing after an upgrade, the fault is
//! fixed and its workaround can go.

use agent::qp::{SparseQp, solve_sparse_qp, solve_sparse_qp_robust, tight_settings};

/// min ‖u − û‖² under six unit-normal rows; û itself is feasible, so the
/// answer is û. With equilibration on, Clarabel cycles (the cost oscillates
/// between −1.14 and −1.24, never reaching −‖û‖² = −1.416) until
/// MaxIterations, at tight and at default tolerances alike.
fn cycling_case() -> (SparseQp, [f64; 2]) {
    let nominal = [0.7935150082875823, 0.886522386154477];
    let rows = [
        (
            (0.0050760885048321755, -0.04974166588978611),
            -0.013649869212960578,
        ),
        (
            (0.0032399028931616477, 0.04989491987410024),
            0.0688282270090406,
        ),
        (
            (-0.044346450906958435, 0.023095287223949518),
            0.006410913104617943,
        ),
        (
            (-0.017349737436920053, -0.04689335358950067),
            0.03325683013923595,
        ),
        (
            (-0.04394998735927646, -0.023841111784466767),
            0.06266312120342267,
        ),
        (
            (-0.0497367481969822, 0.00512404906202002),
            0.07073328036581096,
        ),
    ];
    let mut qp = SparseQp::new(vec![2.0, 2.0], vec![-2.0 * nominal[0], -2.0 * nominal[1]]);
    for ((x, y), b) in rows {
        let n = f64::hypot(x, y);
        qp.push_row(&[(0, x / n), (1, y / n)], b / n);
    }
    (qp, nominal)
}

#[test]
fn clarabel_equilibration_cycles() {
    let (qp, nominal) = cycling_case();
    let plain = solve_sparse_qp(&qp, tight_settings());
    assert!(
        plain.is_err(),
        "clarabel now solves it: the workaround may go ({plain:?})"
    );
    let x = solve_sparse_qp_robust(&qp).expect("the fallback solves it");
    assert!((x[0] - nominal[0]).abs() < 1e-8 && (x[1] - nominal[1]).abs() < 1e-8);
}
