//! LP helpers: closed-form cases, consistency with the box-only fast path, and bounds against
//! feasible points from the QP kernel.

use crate::support::solver_common;

use crate::support::testgen::{LegProblem, LegShape, Rng};
use myofmu::solver::lp::{maximise_box, maximise_linear, minimise_max_ratio};
use myofmu::solver::reference::reference_settings;
use myofmu::solver::{DualSolver, Problem, QuadraticCost, Settings, Status};
use solver_common::eq_residual;

#[test]
fn box_fast_path() {
    let c = [1.0, -2.0, 0.0, 0.0, 3.0];
    let l = [0.0, -1.0, 0.5, -1.0, 0.0];
    let u = [2.0, 1.0, 1.0, 1.0, f64::INFINITY];
    let mut x = [0.0; 5];
    assert_eq!(
        maximise_box(&c[..4], &l[..4], &u[..4], &mut x[..4]).0,
        Status::Solved
    );
    assert_eq!(&x[..4], &[2.0, -1.0, 0.5, 0.0]);
    let (st, obj) = maximise_box(&c[..4], &l[..4], &u[..4], &mut x[..4]);
    assert_eq!((st, obj), (Status::Solved, 4.0));
    assert_eq!(maximise_box(&c, &l, &u, &mut x).0, Status::Unbounded);
    assert_eq!(
        maximise_box(&c[..2], &[1.0, 0.0], &[0.0, 1.0], &mut x[..2]).0,
        Status::InvalidInput
    );
}

#[test]
fn lp_without_rows_equals_box_fast_path() {
    let mut rng = Rng::new(21);
    for _ in 0..20 {
        let n = 30;
        let c: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
        let l: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 0.0)).collect();
        let u: Vec<f64> = (0..n).map(|_| rng.range(0.0, 2.0)).collect();
        let mut x = vec![0.0; n];
        let (_, obj_box) = maximise_box(&c, &l, &u, &mut x);
        let r = maximise_linear(
            &c,
            &Problem::new(0, n, &[], &[], &l, &u),
            reference_settings(),
        );
        assert_eq!(r.status, Status::Solved);
        assert!((r.objective - obj_box).abs() <= 1e-7 * obj_box.abs().max(1.0));
    }
}

#[test]
fn single_row_knapsack_is_greedy() {
    // max Σ c_i x_i s.t. Σ x_i = 2.5, 0 ≤ x ≤ 1: fill the largest c first.
    let c = [0.3, 0.9, 0.1, 0.5];
    let a = [1.0; 4];
    let (l, u) = ([0.0; 4], [1.0; 4]);
    let r = maximise_linear(
        &c,
        &Problem::new(1, 4, &a, &[2.5], &l, &u),
        reference_settings(),
    );
    assert_eq!(r.status, Status::Solved);
    let obj = 0.9 + 0.5 + 0.5 * 0.3;
    assert!((r.objective - obj).abs() < 1e-7, "{}", r.objective);
    let x_exp = [0.5, 1.0, 0.0, 1.0];
    for (a, b) in r.x.iter().zip(&x_exp) {
        assert!((a - b).abs() < 1e-6, "{:?}", r.x);
    }
}

#[test]
fn lp_status_infeasible_and_unbounded() {
    let a = [1.0, 1.0];
    let r = maximise_linear(
        &[1.0, 0.0],
        &Problem::new(1, 2, &a, &[3.0], &[0.0; 2], &[1.0; 2]),
        reference_settings(),
    );
    assert_eq!(r.status, Status::Infeasible);
    let r = maximise_linear(
        &[1.0, 0.0],
        &Problem::new(
            1,
            2,
            &a,
            &[0.0],
            &[f64::NEG_INFINITY; 2],
            &[f64::INFINITY; 2],
        ),
        reference_settings(),
    );
    assert_eq!(r.status, Status::Unbounded);
}

#[test]
fn lp_optimum_bounds_feasible_points_on_leg_problems() {
    // Any QP solution is feasible for the LP, and the LP optimum is within the box-only one.
    let mut rng = Rng::new(22);
    let mut qp = DualSolver::new(50, 7, Settings::default()).unwrap();
    for k in 0..20 {
        let p = LegProblem::random(&mut rng, LegShape::default());
        let c: Vec<f64> = (0..p.n)
            .map(|i| {
                if i < p.muscles {
                    rng.range(-1.0, 1.0)
                } else {
                    0.0
                }
            })
            .collect();
        assert_eq!(
            qp.solve(&p.view(), &QuadraticCost::new(&p.weights)),
            Status::Solved
        );
        let feasible: f64 = c.iter().zip(qp.x()).map(|(a, b)| a * b).sum();
        let r = maximise_linear(&c, &p.view(), reference_settings());
        assert!(r.status.is_solved(), "{k}: {:?}", r.status);
        assert!(eq_residual(&p.view(), &r.x) < 1e-6);
        assert!(
            r.objective >= feasible - 1e-7,
            "{k}: LP {} < feasible {feasible}",
            r.objective
        );
        let mut xb = vec![0.0; p.n];
        let (_, ub) = maximise_box(&c, &p.lower, &p.upper, &mut xb);
        assert!(r.objective <= ub + 1e-7);
    }
}

#[test]
fn min_max_single_row_closed_form() {
    // min t s.t. |x_i| ≤ t s_i, Σ a_i x_i = b: t = |b| / Σ |a_i| s_i, x_i = sign(a_i b) t s_i.
    let a = [2.0, -1.0, 0.5, 3.0];
    let s = [1.0, 2.0, 4.0, 0.5];
    let b = [7.0];
    let inf = [f64::INFINITY; 4];
    let ninf = [f64::NEG_INFINITY; 4];
    let r = minimise_max_ratio(
        &s,
        &Problem::new(1, 4, &a, &b, &ninf, &inf),
        1e-9,
        reference_settings(),
    );
    assert_eq!(r.status, Status::Solved);
    let t: f64 = 7.0 / (2.0 + 2.0 + 2.0 + 1.5);
    assert!((r.objective - t).abs() < 1e-6, "t = {} vs {t}", r.objective);
    for i in 0..4 {
        let xi = a[i].signum() * t * s[i];
        assert!((r.x[i] - xi).abs() < 1e-5, "{:?}", r.x);
    }
}

#[test]
fn min_max_on_leg_problems_is_no_worse_than_the_qp_point() {
    let mut rng = Rng::new(23);
    let mut qp = DualSolver::new(50, 7, Settings::default()).unwrap();
    for k in 0..20 {
        let p = LegProblem::random(&mut rng, LegShape::default());
        // Scale: 1 for muscles (activation), reserve bound for reserves.
        let s: Vec<f64> = (0..p.n)
            .map(|i| if i < p.muscles { 1.0 } else { 1000.0 })
            .collect();
        assert_eq!(
            qp.solve(&p.view(), &QuadraticCost::new(&p.weights)),
            Status::Solved
        );
        let t_qp = qp
            .x()
            .iter()
            .zip(&s)
            .fold(0.0f64, |acc, (x, s)| acc.max(x.abs() / s));
        let r = minimise_max_ratio(&s, &p.view(), 1e-8, reference_settings());
        assert!(r.status.is_solved(), "{k}: {:?}", r.status);
        assert!(r.objective <= t_qp + 1e-6, "{k}: {} > {t_qp}", r.objective);
        assert!(eq_residual(&p.view(), &r.x) < 1e-6);
        let worst =
            r.x.iter()
                .zip(&s)
                .fold(0.0f64, |acc, (x, s)| acc.max(x.abs() / s));
        assert!(worst <= r.objective + 1e-7);
    }
}
