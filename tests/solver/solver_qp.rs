//! The p = 2 kernel against Clarabel and against independently checked KKT conditions.

use crate::support::solver_common;

use crate::support::testgen::{LegProblem, LegSequence, LegShape, Rng};
use myofmu::solver::reference::{default_settings, reference_settings, solve_qp_reference};
use myofmu::solver::{DualSolver, Problem, QuadraticCost, Settings, Status};
use solver_common::{check_kkt, rel_diff, rel_obj};

const TOL_EQ: f64 = 1e-9;
const TOL_KKT: f64 = 1e-10;

/// Solves with the kernel (cold) and Clarabel, checks KKT of the kernel's answer and agreement.
/// Returns (kernel iterations, Clarabel iterations); Clarabel's are 0 if it failed (then only
/// the independently checked KKT conditions vouch for the kernel).
fn solve_and_compare(solver: &mut DualSolver, p: &LegProblem, label: &str) -> (u32, u32) {
    let prob = p.view();
    let cost = QuadraticCost::new(&p.weights);
    solver.reset();
    let st = solver.solve(&prob, &cost);
    assert_eq!(
        st,
        Status::Solved,
        "{label}: kernel status, info {:?}",
        solver.info()
    );
    check_kkt(&prob, &cost, solver.x(), solver.lambda(), TOL_EQ, TOL_KKT)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let mut r = solve_qp_reference(&prob, &p.weights, reference_settings());
    if !r.status.is_solved() {
        // Tight tolerances can stall Clarabel on ill-conditioned data; its defaults then serve,
        // but only to their own (~1e-8 gap) accuracy, so the match is looser there.
        r = solve_qp_reference(&prob, &p.weights, default_settings());
        eprintln!("{label}: clarabel needed default tolerances");
        if r.status.is_solved() {
            // Clarabel is the less accurate one here: the kernel's point is feasible to 1e-9
            // and KKT-verified, so it must not cost more than Clarabel's.
            let (ko, co) = (solver.info().objective, r.objective);
            assert!(
                ko <= co * (1.0 + 1e-9),
                "{label}: kernel {ko} > clarabel {co}"
            );
            return (solver.info().iterations, r.iterations);
        }
    }
    if !r.status.is_solved() {
        eprintln!(
            "{label}: clarabel {:?}; kernel KKT verified",
            r.clarabel_status
        );
        return (solver.info().iterations, 0);
    }
    let dx = rel_diff(solver.x(), &r.x);
    let dobj = rel_obj(solver.info().objective, r.objective);
    assert!(dx <= 1e-5, "{label}: x differs from clarabel by {dx:e}");
    assert!(
        dobj <= 1e-7,
        "{label}: objective differs by {dobj:e} ({} vs {})",
        solver.info().objective,
        r.objective
    );
    (solver.info().iterations, r.iterations)
}

#[test]
fn random_leg_problems_match_clarabel() {
    let mut rng = Rng::new(1);
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    let (mut kmax, mut ksum, mut csum) = (0, 0, 0);
    let count = 300;
    for k in 0..count {
        let p = LegProblem::random(&mut rng, LegShape::default());
        let (ki, ci) = solve_and_compare(&mut solver, &p, &format!("problem {k}"));
        assert!(ci > 0, "clarabel must solve the well-posed problems");
        kmax = kmax.max(ki);
        ksum += ki;
        csum += ci;
    }
    eprintln!(
        "cold kernel iterations: mean {:.2} max {kmax}; clarabel mean {:.2}",
        ksum as f64 / count as f64,
        csum as f64 / count as f64
    );
}

#[test]
fn thirteen_rows_and_no_reserves() {
    let mut rng = Rng::new(2);
    let mut solver = DualSolver::new(60, 13, Settings::default()).unwrap();
    for k in 0..100 {
        let shape = LegShape {
            m: 13,
            muscles: 47,
            ..LegShape::default()
        };
        let p = LegProblem::random(&mut rng, shape);
        solve_and_compare(&mut solver, &p, &format!("13 rows {k}"));
    }
    for k in 0..100 {
        let shape = LegShape {
            reserves: false,
            muscles: 50,
            ..LegShape::default()
        };
        let mut p = LegProblem::random(&mut rng, shape);
        p.make_feasible(&mut rng);
        solve_and_compare(&mut solver, &p, &format!("no reserves {k}"));
    }
}

#[test]
fn saturated_muscles_use_reserves() {
    // Large torques: many activations at 1, reserves carry the rest.
    let mut rng = Rng::new(3);
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    let mut at_upper = 0;
    for k in 0..100 {
        let shape = LegShape {
            torque_max: 2000.0,
            reserve_bound: 1e4,
            ..LegShape::default()
        };
        let p = LegProblem::random(&mut rng, shape);
        solve_and_compare(&mut solver, &p, &format!("saturated {k}"));
        at_upper += solver.x()[..p.muscles]
            .iter()
            .filter(|&&v| v == 1.0)
            .count();
    }
    assert!(
        at_upper > 100,
        "the test should exercise upper bounds ({at_upper})"
    );
}

#[test]
fn warm_start_gives_the_same_answer_in_fewer_steps() {
    let mut rng = Rng::new(4);
    let seq = LegSequence::new(&mut rng, LegShape::default(), 0.02);
    let mut p = seq.base.clone();
    let mut warm = DualSolver::new(50, 7, Settings::default()).unwrap();
    let mut cold = DualSolver::new(
        50,
        7,
        Settings {
            warm_start: false,
            ..Settings::default()
        },
    )
    .unwrap();
    let (mut wi, mut ci) = (0, 0);
    for k in 0..400 {
        seq.step_into(k, &mut p);
        let prob = p.view();
        let cost = QuadraticCost::new(&p.weights);
        assert_eq!(warm.solve(&prob, &cost), Status::Solved, "warm step {k}");
        assert_eq!(cold.solve(&prob, &cost), Status::Solved, "cold step {k}");
        assert!(k == 0 || warm.info().warm_started);
        assert!(!cold.info().warm_started);
        check_kkt(&prob, &cost, warm.x(), warm.lambda(), TOL_EQ, TOL_KKT).unwrap();
        let d = rel_diff(warm.x(), cold.x());
        assert!(d < 1e-9, "step {k}: warm and cold differ by {d:e}");
        wi += warm.info().iterations;
        ci += cold.info().iterations;
    }
    eprintln!("iterations over 400 steps: warm {wi}, cold {ci}");
    assert!(wi < ci, "warm start should save iterations ({wi} vs {ci})");
    // Identical data: the previous multipliers are already optimal.
    let prob = p.view();
    let cost = QuadraticCost::new(&p.weights);
    warm.solve(&prob, &cost);
    assert_eq!(warm.info().iterations, 0);
}

#[test]
fn nearly_rank_deficient_rows() {
    let mut rng = Rng::new(5);
    let mut clarabel_failed = 0;
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    for k in 0..60 {
        let reserves = k % 2 == 0;
        let shape = LegShape {
            reserves,
            muscles: if reserves { 43 } else { 50 },
            ..LegShape::default()
        };
        let mut p = LegProblem::random(&mut rng, shape);
        // Row 1 := row 0 · 0.7 + 1e-6 relative noise (cond(A) ~ 1e6; at 1e-7 the problem is
        // ill-posed: Clarabel only reaches AlmostSolved) on the muscle columns (two coordinates crossed by
        // the same muscles in nearly fixed ratio).
        let m = p.m;
        for i in 0..p.muscles {
            p.a[i * m + 1] = 0.7 * p.a[i * m] * (1.0 + 1e-6 * rng.range(-1.0, 1.0));
        }
        if reserves {
            p.b[1] = 0.7 * p.b[0] + rng.range(-5.0, 5.0);
        } else {
            p.make_feasible(&mut rng);
        }
        let (_, ci) = solve_and_compare(&mut solver, &p, &format!("near rank deficient {k}"));
        clarabel_failed += (ci == 0) as u32;
    }
    assert!(
        clarabel_failed <= 6,
        "Clarabel failed on {clarabel_failed} of 60"
    );
}

#[test]
fn zero_row_is_balanced_by_its_reserve() {
    let mut rng = Rng::new(6);
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    for k in 0..50 {
        let mut p = LegProblem::random(&mut rng, LegShape::default());
        let m = p.m;
        let j = k % m;
        for i in 0..p.muscles {
            p.a[i * m + j] = 0.0;
        }
        solve_and_compare(&mut solver, &p, &format!("zero row {k}"));
        let reserve = solver.x()[p.muscles + j];
        assert!(
            (reserve - p.b[j]).abs() <= 1e-9,
            "reserve {reserve} vs b {}",
            p.b[j]
        );
    }
}

#[test]
fn zero_row_without_reserve() {
    let mut rng = Rng::new(7);
    let shape = LegShape {
        reserves: false,
        muscles: 50,
        ..LegShape::default()
    };
    let mut p = LegProblem::random(&mut rng, shape);
    let m = p.m;
    for i in 0..p.n {
        p.a[i * m + 3] = 0.0;
    }
    p.make_feasible(&mut rng); // b_3 = 0 exactly
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    solve_and_compare(&mut solver, &p, "zero row, b = 0");
    p.b[3] = 1e-3;
    let cost = QuadraticCost::new(&p.weights);
    assert_eq!(solver.solve(&p.view(), &cost), Status::Infeasible);
}

/// Clarabel must agree that the problem is infeasible.
fn assert_infeasible(solver: &mut DualSolver, prob: &Problem, w: &[f64], label: &str) {
    let cost = QuadraticCost::new(w);
    solver.reset();
    let st = solver.solve(prob, &cost);
    assert_eq!(st, Status::Infeasible, "{label}: info {:?}", solver.info());
    assert!(
        solver.info().iterations < 30,
        "{label}: detected late ({})",
        solver.info().iterations
    );
    let r = solve_qp_reference(prob, w, reference_settings());
    assert_eq!(
        r.status,
        Status::Infeasible,
        "{label}: clarabel says {:?}",
        r.clarabel_status
    );
}

#[test]
fn infeasible_box_is_reported() {
    let mut rng = Rng::new(8);
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    for k in 0..50 {
        // Small reserves and large torques: some coordinate cannot be balanced.
        let shape = LegShape {
            reserve_bound: 5.0,
            torque_max: 5000.0,
            ..LegShape::default()
        };
        let mut p = LegProblem::random(&mut rng, shape);
        p.b[k % 7] = 5e4;
        assert_infeasible(&mut solver, &p.view(), &p.weights, &format!("box {k}"));
    }
}

#[test]
fn jointly_infeasible_but_every_row_in_range() {
    // x1 + x2 = 1.9, x1 − x2 = 0.9 ⇒ x1 = 1.4 > 1, although each row's range contains b.
    let a = [1.0, 1.0, 1.0, -1.0];
    let b = [1.9, 0.9];
    let (l, u) = ([0.0; 2], [1.0; 2]);
    let w = [1.0, 1.0];
    let mut solver = DualSolver::new(2, 2, Settings::default()).unwrap();
    assert_infeasible(&mut solver, &Problem::new(2, 2, &a, &b, &l, &u), &w, "2x2");

    // The same, embedded in a leg-sized problem: two coordinates driven by muscles whose
    // combined reach in the (row0 − row1) direction is too small.
    let mut rng = Rng::new(9);
    for k in 0..30 {
        let shape = LegShape {
            reserves: false,
            m: 2,
            muscles: 20,
            ..LegShape::default()
        };
        let mut p = LegProblem::random(&mut rng, shape);
        for i in 0..p.n {
            let v = p.a[2 * i].abs().max(1.0);
            p.a[2 * i] = v;
            p.a[2 * i + 1] = v * rng.range(0.9, 1.1);
        }
        // b in the row ranges (both rows are positive combinations) but off the thin image.
        let tot0: f64 = (0..p.n).map(|i| p.a[2 * i]).sum();
        p.b[0] = 0.5 * tot0;
        p.b[1] = 0.5 * tot0 * (1.0 + 0.15 * if k % 2 == 0 { 1.0 } else { -1.0 });
        let prob = p.view();
        let rmax: f64 = (0..p.n).map(|i| p.a[2 * i + 1]).sum();
        assert!(p.b[1] < rmax && p.b[1] > 0.0);
        assert_infeasible(
            &mut solver_for(&p),
            &prob,
            &p.weights,
            &format!("thin image {k}"),
        );
    }
}

fn solver_for(p: &LegProblem) -> DualSolver {
    DualSolver::new(p.n, p.m, Settings::default()).unwrap()
}

#[test]
fn invalid_input_is_rejected() {
    let mut solver = DualSolver::new(2, 1, Settings::default()).unwrap();
    let a = [1.0, 1.0];
    let (l, u) = ([0.0; 2], [1.0; 2]);
    assert_eq!(
        solver.solve(
            &Problem::new(1, 2, &a, &[1.0], &l, &u),
            &QuadraticCost::new(&[1.0, 0.0])
        ),
        Status::InvalidInput
    );
    assert_eq!(
        solver.solve(
            &Problem::new(1, 2, &a, &[1.0], &[0.0, 2.0], &u),
            &QuadraticCost::new(&[1.0; 2])
        ),
        Status::InvalidInput
    );
    // Larger than the workspace.
    assert_eq!(
        solver.solve(
            &Problem::new(1, 3, &[1.0; 3], &[1.0], &[0.0; 3], &[1.0; 3]),
            &QuadraticCost::new(&[1.0; 3])
        ),
        Status::InvalidInput
    );
    // Smaller shapes fit in the same workspace.
    let st = solver.solve(
        &Problem::new(1, 2, &a, &[1.0], &l, &u),
        &QuadraticCost::new(&[1.0; 2]),
    );
    assert_eq!(st, Status::Solved);
    assert!((solver.x()[0] - 0.5).abs() < 1e-15 && (solver.x()[1] - 0.5).abs() < 1e-15);
}

#[test]
fn settings_validation_and_seeded_multipliers() {
    assert!(Settings::default().validate().is_ok());
    let bad = [
        Settings {
            max_iter: 0,
            ..Settings::default()
        },
        Settings {
            tol_feas_abs: f64::NAN,
            ..Settings::default()
        },
        Settings {
            tol_feas_abs: 0.0,
            tol_feas_rel: 0.0,
            ..Settings::default()
        },
        Settings {
            reg_rel: 1.0,
            ..Settings::default()
        },
    ];
    for s in bad {
        assert!(s.validate().is_err(), "{s:?}");
        // The solver refuses them too, instead of panicking.
        assert!(DualSolver::new(3, 1, s).is_err(), "{s:?}");
    }
    // Multipliers restored from elsewhere (e.g. an FMU state) seed the next solve.
    let mut rng = Rng::new(41);
    let p = LegProblem::random(&mut rng, LegShape::default());
    let cost = QuadraticCost::new(&p.weights);
    let mut first = DualSolver::new(50, 7, Settings::default()).unwrap();
    assert_eq!(first.solve(&p.view(), &cost), Status::Solved);
    let mut second = DualSolver::new(50, 7, Settings::default()).unwrap();
    second.set_lambda(50, first.lambda()).unwrap();
    assert_eq!(second.solve(&p.view(), &cost), Status::Solved);
    assert!(second.info().warm_started);
    assert_eq!(second.info().iterations, 0);
    assert!(rel_diff(second.x(), first.x()) < 1e-12);
    assert!(second.set_lambda(51, first.lambda()).is_err());
}
