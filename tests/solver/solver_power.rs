//! General exponent p and a user-defined separable cost.

use crate::support::solver_common;

use crate::support::testgen::{LegProblem, LegShape, Rng};
use myofmu::solver::cost::clamp_with_slope;
use myofmu::solver::reference::{
    default_settings, reference_settings, solve_power_reference, solve_qp_reference,
};
use myofmu::solver::{DualSolver, PowerCost, QuadraticCost, SeparableCost, Settings, Status};
use solver_common::{check_kkt, rel_diff, rel_obj};

#[test]
fn power_costs_match_clarabel_power_cones() {
    let mut rng = Rng::new(11);
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    for &p_exp in &[1.5, 2.5, 3.0] {
        let (mut iters, mut worst_dx, mut worst_obj, mut fallbacks, mut failures) =
            (0, 0.0f64, 0.0f64, 0, 0);
        for k in 0..40 {
            let p = LegProblem::random(&mut rng, LegShape::default());
            let prob = p.view();
            let cost = PowerCost::new(&p.weights, p_exp);
            solver.reset();
            let st = solver.solve(&prob, &cost);
            let label = format!("p = {p_exp}, problem {k}");
            assert_eq!(st, Status::Solved, "{label}: {:?}", solver.info());
            check_kkt(&prob, &cost, solver.x(), solver.lambda(), 1e-9, 1e-10)
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            let mut r = solve_power_reference(&prob, &p.weights, p_exp, reference_settings());
            if !r.status.is_solved() {
                // Epigraphs t ≥ |x|^p span many decades (reserves): tight settings can stall.
                r = solve_power_reference(&prob, &p.weights, p_exp, default_settings());
                fallbacks += 1;
            }
            if !r.status.is_solved() {
                eprintln!("{label}: clarabel {:?}", r.clarabel_status);
                failures += 1;
                continue;
            }
            // Power cones are less accurate in Clarabel than the QP; the kernel's point is
            // KKT-verified independently above.
            let dx = rel_diff(solver.x(), &r.x);
            worst_dx = worst_dx.max(dx);
            // For p > 2 the cost is flat near 0 (|x|^p), so an interior-point objective error
            // ε moves x by ~ε^(1/p), and Clarabel's power cones stall early on these scales:
            // 1e-5 holds for p ≤ 2, only 1e-3 beyond (the KKT check above is the exact test).
            let tol_x = if p_exp <= 2.0 { 1e-5 } else { 1e-3 };
            assert!(dx <= tol_x, "{label}: x differs by {dx:e}");

            let dobj = rel_obj(solver.info().objective, r.objective);
            worst_obj = worst_obj.max(dobj);
            assert!(dobj <= 1e-7, "{label}: objective differs by {dobj:e}");
            iters += solver.info().iterations;
        }
        eprintln!(
            "p = {p_exp}: mean cold iterations {:.1}, worst dx {worst_dx:e}, worst dobj {worst_obj:e}, clarabel fallbacks {fallbacks}",
            iters as f64 / 40.0
        );
        // Clarabel (not the kernel) stalls on a fifth of the p = 3 cases (InsufficientProgress).
        assert!(failures <= 12, "clarabel failed on {failures} of 40");
    }
}

#[test]
fn power_two_equals_quadratic() {
    let mut rng = Rng::new(12);
    let p = LegProblem::random(&mut rng, LegShape::default());
    let mut a = DualSolver::new(50, 7, Settings::default()).unwrap();
    let mut b = DualSolver::new(50, 7, Settings::default()).unwrap();
    assert_eq!(
        a.solve(&p.view(), &QuadraticCost::new(&p.weights)),
        Status::Solved
    );
    assert_eq!(
        b.solve(&p.view(), &PowerCost::new(&p.weights, 2.0)),
        Status::Solved
    );
    assert!(rel_diff(a.x(), b.x()) < 1e-12);
}

#[test]
fn p_one_is_rejected_by_the_kernel_but_solved_as_lp() {
    let mut rng = Rng::new(13);
    let p = LegProblem::random(&mut rng, LegShape::default());
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    assert_eq!(
        solver.solve(&p.view(), &PowerCost::new(&p.weights, 1.0)),
        Status::InvalidInput
    );
    let r = solve_power_reference(&p.view(), &p.weights, 1.0, reference_settings());
    assert!(r.status.is_solved());
    // The L1 optimum is no worse in L1 than the L2 optimum.
    let q = solve_qp_reference(&p.view(), &p.weights, reference_settings());
    let l1 = |x: &[f64]| {
        x.iter()
            .zip(&p.weights)
            .map(|(v, w)| w * v.abs())
            .sum::<f64>()
    };
    assert!(r.objective <= l1(&q.x) * (1.0 + 1e-8));
    assert!(solver_common::eq_residual(&p.view(), &r.x) < 1e-6);
}

/// A tracking cost `w (x − x_ref)²`, as a user would write it: the kernel needs only the
/// box-constrained minimiser of `f(x) − s x` and its slope.
struct Tracking<'a> {
    w: &'a [f64],
    x_ref: &'a [f64],
}

impl SeparableCost for Tracking<'_> {
    fn len(&self) -> usize {
        self.w.len()
    }
    fn argmin(&self, i: usize, s: f64, lo: f64, hi: f64) -> (f64, f64) {
        let d = 0.5 / self.w[i];
        clamp_with_slope(self.x_ref[i] + s * d, d, lo, hi)
    }
    fn value(&self, i: usize, x: f64) -> f64 {
        self.w[i] * (x - self.x_ref[i]).powi(2)
    }
    fn derivative(&self, i: usize, x: f64) -> f64 {
        2.0 * self.w[i] * (x - self.x_ref[i])
    }
    fn validate(&self) -> Result<(), &'static str> {
        Ok(())
    }
}

#[test]
fn user_defined_tracking_cost() {
    let mut rng = Rng::new(14);
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    for k in 0..30 {
        let mut p = LegProblem::random(&mut rng, LegShape::default());
        let x_ref: Vec<f64> = (0..p.n)
            .map(|i| if i < p.muscles { rng.uniform() } else { 0.0 })
            .collect();
        let cost = Tracking {
            w: &p.weights,
            x_ref: &x_ref,
        };
        assert_eq!(
            solver.solve(&p.view(), &cost),
            Status::Solved,
            "tracking {k}"
        );
        check_kkt(&p.view(), &cost, solver.x(), solver.lambda(), 1e-9, 1e-10).unwrap();
        // Same problem by substitution y = x − x_ref in the plain quadratic kernel.
        let x = solver.x().to_vec();
        let m = p.m;
        for (i, &xr) in x_ref.iter().enumerate() {
            for j in 0..m {
                p.b[j] -= p.a[i * m + j] * xr;
            }
            p.lower[i] -= xr;
            p.upper[i] -= xr;
        }
        let mut plain = DualSolver::new(50, 7, Settings::default()).unwrap();
        assert_eq!(
            plain.solve(&p.view(), &QuadraticCost::new(&p.weights)),
            Status::Solved
        );
        let y: Vec<f64> = plain.x().iter().zip(&x_ref).map(|(y, r)| y + r).collect();
        assert!(
            rel_diff(&x, &y) < 1e-8,
            "tracking {k}: {}",
            rel_diff(&x, &y)
        );
    }
}
