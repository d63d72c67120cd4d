//! The three-variable boxed least squares against Clarabel on random problems of the leg's
//! shape (7 rows, columns of torque scale), with faces of every kind active; and its disk
//! version (the minimal-joint-torque foot force in the exact Coulomb cone) against Clarabel's
//! second-order cone.

use crate::support::testgen::Rng;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use myofmu::solver::box_lsq::disk_least_squares;
use myofmu::solver::reference::reference_settings;

/// |C x − b|² as Clarabel's ½ xᵀ P x + qᵀ x: P = 2 CᵀC (its upper triangle, column-major),
/// q = −2 Cᵀb.
fn least_squares_cost(columns: &[Vec<f64>; 3], b: &[f64]) -> (CscMatrix<f64>, Vec<f64>) {
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, c)| a * c).sum::<f64>();
    let mut colptr = vec![0];
    let (mut rows, mut vals) = (vec![], vec![]);
    for j in 0..3 {
        for i in 0..=j {
            rows.push(i);
            vals.push(2.0 * dot(&columns[i], &columns[j]));
        }
        colptr.push(rows.len());
    }
    let p = CscMatrix::new(3, 3, colptr, rows, vals);
    let q = (0..3).map(|i| -2.0 * dot(&columns[i], b)).collect();
    (p, q)
}

fn value(columns: &[Vec<f64>; 3], b: &[f64], x: &[f64; 3]) -> f64 {
    b.iter()
        .enumerate()
        .map(|(r, bi)| {
            let cx: f64 = (0..3).map(|k| columns[k][r] * x[k]).sum();
            (bi - cx).powi(2)
        })
        .sum()
}

#[test]
fn degenerate_columns_and_fixed_variables() {
    // A zero column (a direction no torque sees: it stays at 0) and a fixed seat: the one
    // free variable solves, inside the disk.
    let zero = vec![0.0; 7];
    let c: Vec<f64> = (0..7).map(|r| r as f64 + 1.0).collect();
    let b: Vec<f64> = c.iter().map(|v| 0.3 * v).collect();
    let x = disk_least_squares([&zero, &c, &zero], &b, 1.0, 0.0, 0.0);
    assert_eq!(x[0], 0.0);
    assert!((x[1] - 0.3).abs() < 1e-12, "{x:?}");
    assert_eq!(x[2], 0.0);
    // The same with a disk smaller than the free minimum: on the circle.
    let x = disk_least_squares([&zero, &c, &zero], &b, 0.1, 0.0, 0.0);
    assert!(x[0].abs() < 1e-12 && (x[1] - 0.1).abs() < 1e-12, "{x:?}");
    // Two equal columns: the minimum is a line; any point of it has the least residual.
    let x = disk_least_squares([&c, &c, &zero], &b, 1.0, -1.0, 1.0);
    assert!((x[0] + x[1] - 0.3).abs() < 1e-9, "{x:?}");
}

/// Clarabel: minimise ½ xᵀ(2CᵀC)x − 2(Cᵀb)ᵀx subject to |(x_0, x_1)| ≤ radius, lo ≤ x_2 ≤ hi.
fn clarabel_disk(columns: &[Vec<f64>; 3], b: &[f64], radius: f64, lo: f64, hi: f64) -> [f64; 3] {
    let (p, q) = least_squares_cost(columns, b);
    // Rows: x_2 ≤ hi, −x_2 ≤ −lo (nonnegative cone), then (radius, x_0, x_1) in the
    // second-order cone as s = h − A x = (radius, x_0, x_1).
    let a = CscMatrix::new(
        5,
        3,
        vec![0, 1, 2, 4],
        vec![3, 4, 0, 1],
        vec![-1.0, -1.0, 1.0, -1.0],
    );
    let h = [hi, -lo, radius, 0.0, 0.0];
    let cones = [
        SupportedConeT::NonnegativeConeT(2),
        SupportedConeT::SecondOrderConeT(3),
    ];
    let mut s = DefaultSolver::new(&p, &q, &a, &h, &cones, reference_settings()).unwrap();
    s.solve();
    // At the reference settings' tight tolerances a few of these random problems end
    // AlmostSolved; the comparison below still asks the answer to 1e-6.
    assert!(
        matches!(
            s.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "{:?}",
        s.solution.status
    );
    [s.solution.x[0], s.solution.x[1], s.solution.x[2]]
}

#[test]
fn the_disk_version_agrees_with_clarabels_second_order_cone() {
    let mut rng = Rng::new(20261219);
    // Cases by where the answer lies: (on the circle, the seat at a bound).
    let mut seen = [[0usize; 2]; 2];
    for case in 0..400 {
        let columns: [Vec<f64>; 3] =
            std::array::from_fn(|_| (0..7).map(|_| rng.range(-80.0, 80.0)).collect());
        let b: Vec<f64> = (0..7).map(|_| rng.range(-150.0, 150.0)).collect();
        let radius = [0.05, 0.4, 2.0, 50.0][case % 4] * rng.range(0.2, 1.0);
        let (lo, hi) = if case % 8 < 4 {
            (0.0, rng.range(0.0, 2.0))
        } else {
            (-rng.range(0.0, 50.0), rng.range(0.0, 50.0))
        };
        let x = disk_least_squares([&columns[0], &columns[1], &columns[2]], &b, radius, lo, hi);
        let r = clarabel_disk(&columns, &b, radius, lo, hi);
        let norm = x[0].hypot(x[1]);
        assert!(
            norm <= radius * (1.0 + 1e-12) && x[2] >= lo && x[2] <= hi,
            "case {case}: x {x:?} outside the disk {radius} or [{lo}, {hi}]"
        );
        let (fx, fr) = (value(&columns, &b, &x), value(&columns, &b, &r));
        assert!(
            fx <= fr * (1.0 + 1e-9) + 1e-9,
            "case {case}: objective {fx} against Clarabel's {fr}"
        );
        for k in 0..3 {
            let scale = if k < 2 { radius } else { 1.0 + hi - lo };
            assert!(
                (x[k] - r[k]).abs() <= 1e-6 * (1.0 + scale),
                "case {case}: x {x:?}, Clarabel {r:?}"
            );
        }
        let on_circle = (norm - radius).abs() <= 1e-9 * radius;
        seen[on_circle as usize][(x[2] == lo || x[2] == hi) as usize] += 1;
    }
    assert!(
        seen.iter().flatten().all(|&n| n > 0),
        "cases by (circle, seat bound): {seen:?}"
    );
}
