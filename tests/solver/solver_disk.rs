//! The kernel's disk pair (the pad's exact Coulomb cone, `Problem::disk`) against Clarabel's
//! second-order cone on random problems of the leg's shape with a pad: quadratic and power
//! costs, pad columns and prices as the static optimisation's, cold and warm; and the
//! min-max level with the disk (column generation) against Clarabel's SOCP.
use crate::support::solver_common::{eq_residual, rel_diff};
use crate::support::testgen::{LegProblem, LegSequence, LegShape, Rng};
use myofmu::solver::lp::minimise_max_ratio;
use myofmu::solver::minmax::MinMax;
use myofmu::solver::reference::{reference_settings, solve_scaled_reference};
use myofmu::solver::{DualSolver, PowerCost, QuadraticCost, Settings, Status};

/// The leg's shape with reserves as wide as the static optimisation's (a pad pushed beyond
/// its disk leaves the rest to them).
fn shape() -> LegShape {
    LegShape {
        reserve_bound: 1e6,
        ..Default::default()
    }
}

/// A leg problem with a pad of columns up to `column` N m, radius 0.6, pushed `push` times
/// the radius.
fn with_pad(rng: &mut Rng, column: f64, weight: f64, push: f64) -> LegProblem {
    let mut p = LegProblem::random(rng, shape());
    p.add_pad(rng, column, 0.6, weight, push);
    p
}

/// Angle (deg) between the foot-force directions `n + u` of two tangential fractions.
fn direction_deg(a: &[f64], b: &[f64]) -> f64 {
    let (fa, fb) = ([1.0, a[0], a[1]], [1.0, b[0], b[1]]);
    let dot: f64 = fa.iter().zip(&fb).map(|(x, y)| x * y).sum();
    let cross = [
        fa[1] * fb[2] - fa[2] * fb[1],
        fa[2] * fb[0] - fa[0] * fb[2],
        fa[0] * fb[1] - fa[1] * fb[0],
    ];
    let s = cross.iter().map(|x| x * x).sum::<f64>().sqrt();
    s.atan2(dot).to_degrees()
}

#[test]
fn the_disk_pair_matches_clarabels_second_order_cone() {
    let mut rng = Rng::new(7);
    let mut solver = DualSolver::new(60, 7, Settings::default()).unwrap();
    let (mut worst_x, mut worst_deg, mut on_circle, mut total) = (0.0f64, 0.0f64, 0, 0);
    let mut retried = 0;
    for k in 0..120 {
        // Pad columns and prices: the static optimisation's at 150 N, a stiffer pad, and one
        // pressed near 10^5 N (quadratic only: there Clarabel's power cones are accurate to
        // no better than 1e-2 degree, while the kernel's point has the lower objective).
        let (column, weight) = [(50.0, 1e-6), (2e3, 1e-2), (1e4, 1e-6)][k % 3];
        let push = [0.5, 1.5, 4.0][(k / 3) % 3];
        let p = with_pad(&mut rng, column, weight, push);
        let prob = p.view();
        let pw = if column > 5e3 {
            2.0
        } else {
            [2.0, 1.5, 3.0][(k / 9) % 3]
        };
        let mut status = Status::Unsolved;
        // As the static optimisation does: once more with ten times the budget.
        for max_iter in [50, 500] {
            solver.reset();
            solver
                .set_settings(Settings {
                    max_iter,
                    ..Settings::default()
                })
                .unwrap();
            status = if pw == 2.0 {
                solver.solve(&prob, &QuadraticCost::new(&p.weights))
            } else {
                solver.solve(&prob, &PowerCost::new(&p.weights, pw))
            };
            if status != Status::MaxIterations {
                break;
            }
            retried += 1;
        }
        assert_eq!(status, Status::Solved, "{k}: {:?}", solver.info());
        // Scaled for the interior point (pad columns 10^4 times the reserves').
        let r = solve_scaled_reference(&prob, &p.weights, pw);
        assert!(
            r.status.is_solved(),
            "{k}: Clarabel {:?}",
            r.clarabel_status
        );
        let x = solver.x();
        let f = p.n - 2;
        let (u, v) = (&x[f..], &r.x[f..]);
        let norm = u[0].hypot(u[1]);
        assert!(norm <= 0.6 * (1.0 + 1e-12), "{k}: |u| = {norm}");
        total += 1;
        let binds = (norm - 0.6).abs() <= 1e-9;
        on_circle += binds as u32;
        let deg = direction_deg(u, v).abs();
        worst_deg = worst_deg.max(deg);
        // The interior point's accuracy on the static optimisation's own scales (pad columns
        // 10^4, priced 1e-6) and with power cones is ~1e-3 of the largest variable, ~1e-5 on
        // the others; the
        // kernel's point is no worse: feasible to its tolerance and at most Clarabel's
        // objective.
        let tol_x = if column > 5e3 || pw != 2.0 {
            1e-2
        } else {
            1e-4
        };
        // The pad's price makes its direction a flat valley of the objective, which Clarabel's
        // power cones resolve to a few 1e-3 degrees only.
        let tol_deg = if pw != 2.0 { 0.02 } else { 1e-3 };
        let dx = rel_diff(&x[..f], &r.x[..f]);
        worst_x = worst_x.max(dx);
        let obj = solver.info().objective;
        assert!(eq_residual(&prob, x) < 1e-8 * (1.0 + column));
        assert!(
            obj <= r.objective * (1.0 + 1e-6) + 1e-12,
            "{k}: {obj} > {}",
            r.objective
        );
        assert!(
            deg < tol_deg && dx < tol_x,
            "{k} (p {pw}, column {column}, push {push}): kernel u {u:?}, Clarabel {v:?}: {deg:.2e} deg, x {dx:.1e}"
        );
        // Where friction binds the answer is on the circle, not at a pyramid corner.
        if binds {
            let corner = (u[0].abs() - u[1].abs()).abs() < 1e-6;
            assert!(!corner || (u[0].abs() - 0.6 / 2f64.sqrt()).abs() > 1e-6);
        }
    }
    eprintln!(
        "{total} problems, {on_circle} with friction binding, {retried} needing the larger budget: direction within {worst_deg:.1e} deg of Clarabel's, muscles and reserves within {worst_x:.1e}"
    );
    assert!(
        on_circle > 30 && on_circle < total,
        "{on_circle} of {total} bind"
    );
}

/// Warm starts along a slowly varying sequence give what cold starts give, in few steps.
#[test]
fn warm_disk_solves_equal_cold_ones() {
    let mut rng = Rng::new(11);
    let mut seq = LegSequence::new(&mut rng, shape(), 0.05);
    seq.base.add_pad(&mut rng, 2e3, 0.6, 1e-6, 3.0);
    let mut p = seq.base.clone();
    let mut warm = DualSolver::new(60, 7, Settings::default()).unwrap();
    let mut cold = DualSolver::new(60, 7, Settings::default()).unwrap();
    let (mut iters, mut worst) = (0, 0.0f64);
    for k in 0..200 {
        seq.step_into(k, &mut p);
        let cost = QuadraticCost::new(&p.weights);
        assert_eq!(warm.solve(&p.view(), &cost), Status::Solved, "{k}");
        cold.reset();
        assert_eq!(cold.solve(&p.view(), &cost), Status::Solved, "{k}");
        if k > 0 {
            assert!(warm.info().warm_started);
            iters += warm.info().iterations;
        }
        worst = worst.max(rel_diff(warm.x(), cold.x()));
    }
    eprintln!(
        "warm disk solves: {:.2} Newton steps a step, within {worst:.1e} of cold",
        iters as f64 / 199.0
    );
    assert!(worst < 1e-7);
}

/// The min-max level with the disk in the LP by column generation equals Clarabel's level of
/// the whole SOCP (the pad out of the max).
#[test]
fn the_min_max_level_with_the_disk_equals_clarabels() {
    let mut rng = Rng::new(5);
    let mut mm = MinMax::new(60, 7);
    let (mut lo, mut hi) = (vec![0.0; 60], vec![0.0; 60]);
    let (mut worst, mut pivots, mut solved) = (0.0f64, 0, 0);
    for k in 0..100 {
        let p = with_pad(&mut rng, [50.0, 500.0][k % 2], 1.0, [1.5, 4.0][(k / 2) % 2]);
        let n = p.n;
        let s: Vec<f64> = (0..n)
            .map(|i| if i >= n - 2 { f64::INFINITY } else { 1.0 })
            .collect();
        let r = minimise_max_ratio(&s, &p.view(), 0.0, reference_settings());
        assert!(r.status.is_solved(), "{k}: {:?}", r.status);
        let info = mm.level(&s, &p.view(), &mut lo[..n], &mut hi[..n]);
        assert_eq!(info.status, Status::Solved, "{k}: {info:?}");
        let rel = (info.level - r.objective).abs() / r.objective.max(1e-9);
        worst = worst.max(rel);
        pivots += info.pivots;
        solved += 1;
        assert!(
            rel < 1e-7,
            "{k}: {} vs Clarabel {}",
            info.level,
            r.objective
        );
    }
    eprintln!(
        "{solved} levels with the disk within {worst:.1e} of Clarabel's; {:.1} pivots a problem",
        pivots as f64 / solved as f64
    );
}
