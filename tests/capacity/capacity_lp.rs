#![allow(clippy::needless_range_loop)] // index-heavy numerical checks read clearer with indices
//! The capacity LP kernel (bounded dual simplex) against independent answers on random
//! problems of the leg's shape: Clarabel's optimum, and the kernel's own dual certificate
//! (the weak-duality bound `bᵀy + Σ_j max(d_j l_j, d_j u_j)` must meet `cᵀx`, and `x` must be
//! feasible), cold and warm started; and infeasible problems must be reported so.
use crate::support::testgen::Rng;
use myofmu::solver::lp::maximise_linear;
use myofmu::solver::reference::reference_settings;
use myofmu::solver::simplex::{Basis, DualSimplex, Lp, SimplexSettings};
use myofmu::solver::{Problem, Status};

#[derive(Clone)]
struct P {
    m: usize,
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    l: Vec<f64>,
    u: Vec<f64>,
}

impl P {
    fn lp(&self) -> Lp<'_> {
        Lp {
            m: self.m,
            n: self.n,
            a: &self.a,
            b: &self.b,
            c: &self.c,
            lower: &self.l,
            upper: &self.u,
        }
    }
}

/// Muscle-like columns (moment arms up to 6 cm, about half zero), boxes like tendon force
/// bounds, a feasible right-hand side; `scalar` adds a free-ish column that the objective
/// maximises (the ratio LPs), otherwise the objective is one row of moment arms.
fn random(rng: &mut Rng, m: usize, nm: usize, scalar: bool) -> P {
    let n = nm + scalar as usize;
    let mut a = vec![0.0; m * n];
    for i in 0..nm {
        for k in 0..m {
            if rng.uniform() < 0.5 {
                a[i * m + k] = rng.range(-0.06, 0.06);
            }
        }
    }
    let l: Vec<f64> = (0..n).map(|_| rng.range(0.0, 30.0)).collect();
    let mut u: Vec<f64> = l.iter().map(|l| l + rng.range(50.0, 3000.0)).collect();
    let mut c = vec![0.0; n];
    if scalar {
        for k in 0..m {
            a[nm * m + k] = -rng.range(-1.0, 1.0);
        }
        c[nm] = 1.0;
        u[nm] = 1e4;
    } else {
        for i in 0..nm {
            if rng.uniform() < 0.6 {
                c[i] = rng.range(-0.06, 0.06);
            }
        }
    }
    let mut l = l;
    if scalar {
        l[nm] = -1e4;
    }
    let x0: Vec<f64> = (0..n).map(|j| rng.range(l[j], u[j])).collect();
    let mut x0 = x0;
    if scalar {
        x0[nm] = 0.0;
    }
    let b = (0..m)
        .map(|k| (0..n).map(|j| a[j * m + k] * x0[j]).sum())
        .collect();
    P {
        m,
        n,
        a,
        b,
        c,
        l,
        u,
    }
}

/// Feasibility of x and the duality gap from the kernel's multipliers, relative.
fn certificate(p: &P, x: &[f64], y: &[f64]) -> (f64, f64) {
    let mut feas = 0.0f64;
    for k in 0..p.m {
        let ax: f64 = (0..p.n).map(|j| p.a[j * p.m + k] * x[j]).sum();
        let scale = 1.0
            + (0..p.n)
                .map(|j| (p.a[j * p.m + k] * x[j]).abs())
                .sum::<f64>();
        feas = feas.max((ax - p.b[k]).abs() / scale);
    }
    for j in 0..p.n {
        assert!(x[j] >= p.l[j] - 1e-9 * (1.0 + p.l[j].abs()));
        assert!(x[j] <= p.u[j] + 1e-9 * (1.0 + p.u[j].abs()));
    }
    let obj: f64 = p.c.iter().zip(x).map(|(c, x)| c * x).sum();
    let mut ub: f64 = p.b.iter().zip(y).map(|(b, y)| b * y).sum();
    let mut scale = ub.abs();
    for j in 0..p.n {
        let d = p.c[j] - (0..p.m).map(|k| p.a[j * p.m + k] * y[k]).sum::<f64>();
        ub += (d * p.l[j]).max(d * p.u[j]);
        scale += (d * p.l[j]).abs().max((d * p.u[j]).abs());
    }
    (feas, (ub - obj) / (1.0 + scale + obj.abs()))
}

fn check_against_clarabel(p: &P, obj: f64) {
    let prob = Problem::new(p.m, p.n, &p.a, &p.b, &p.l, &p.u);
    let r = maximise_linear(&p.c, &prob, reference_settings());
    assert!(r.status.is_solved(), "clarabel {:?}", r.status);
    let tol = 1e-6 * (1.0 + r.objective.abs());
    assert!(
        (r.objective - obj).abs() <= tol,
        "simplex {obj} clarabel {} (m {}, n {})",
        r.objective,
        p.m,
        p.n
    );
}

#[test]
fn random_problems_match_clarabel_and_certify() {
    let mut rng = Rng::new(7);
    let s = SimplexSettings::default();
    let mut ds = DualSimplex::new(50);
    let mut worst_gap = 0.0f64;
    let mut worst_feas = 0.0f64;
    let mut iters = 0u32;
    let mut count = 0;
    for trial in 0..300 {
        let m = [3, 6, 7, 8][trial % 4];
        let scalar = trial % 3 == 0;
        let p = random(&mut rng, m, 43, scalar);
        let mut basis = Basis::new(50);
        let info = ds.solve(&p.lp(), &mut basis, &s);
        assert_eq!(info.status, Status::Solved, "trial {trial}");
        let (feas, gap) = certificate(&p, &ds.x[..p.n], ds.duals(p.m));
        worst_gap = worst_gap.max(gap.abs());
        worst_feas = worst_feas.max(feas);
        iters += info.iterations;
        count += 1;
        if trial % 5 == 0 {
            check_against_clarabel(&p, info.objective);
        }
    }
    eprintln!(
        "{count} random LPs: worst relative duality gap {worst_gap:.2e}, worst row residual \
         {worst_feas:.2e}, mean {:.1} iterations cold",
        iters as f64 / count as f64
    );
    assert!(worst_gap < 1e-9 && worst_feas < 1e-9);
}

#[test]
fn warm_start_on_a_drifting_sequence() {
    let mut rng = Rng::new(11);
    let s = SimplexSettings::default();
    let mut ds = DualSimplex::new(50);
    let mut basis = Basis::new(50);
    let mut base = random(&mut rng, 7, 43, true);
    let (mut cold, mut warm) = (0u32, 0u32);
    for step in 0..200 {
        // Small drift of the data, as from one time step to the next.
        for v in base.a.iter_mut() {
            if *v != 0.0 {
                *v *= 1.0 + 0.002 * rng.range(-1.0, 1.0);
            }
        }
        for j in 0..43 {
            base.u[j] *= 1.0 + 0.003 * rng.range(-1.0, 1.0);
        }
        for b in base.b.iter_mut() {
            *b += 0.2 * rng.range(-1.0, 1.0);
        }
        let info = ds.solve(&base.lp(), &mut basis, &s);
        if info.status != Status::Solved {
            continue;
        }
        let (feas, gap) = certificate(&base, &ds.x[..base.n], ds.duals(base.m));
        assert!(
            gap.abs() < 1e-9 && feas < 1e-9,
            "step {step}: gap {gap} feas {feas}"
        );
        if step % 20 == 0 {
            check_against_clarabel(&base, info.objective);
        }
        warm += info.iterations;
        let mut fresh = Basis::new(50);
        cold += ds.solve(&base.lp(), &mut fresh, &s).iterations;
    }
    eprintln!("200 drifting steps: {warm} pivots warm, {cold} cold");
    assert!(warm * 2 < cold);
}

#[test]
fn infeasible_problems_are_reported() {
    let mut rng = Rng::new(3);
    let s = SimplexSettings::default();
    let mut ds = DualSimplex::new(50);
    for trial in 0..100 {
        let mut p = random(&mut rng, 6, 43, false);
        // A torque no muscle set can make.
        let k = trial % 6;
        let reach: f64 = (0..p.n)
            .map(|j| {
                (p.a[j * p.m + k] * p.u[j])
                    .abs()
                    .max((p.a[j * p.m + k] * p.l[j]).abs())
            })
            .sum();
        p.b[k] = 1.5 * reach + 1.0;
        let mut basis = Basis::new(50);
        let info = ds.solve(&p.lp(), &mut basis, &s);
        assert_eq!(info.status, Status::Infeasible, "trial {trial}");
        if trial % 10 == 0 {
            let prob = Problem::new(p.m, p.n, &p.a, &p.b, &p.l, &p.u);
            let r = maximise_linear(&p.c, &prob, reference_settings());
            assert_eq!(r.status, Status::Infeasible);
        }
    }
}

#[test]
fn dependent_rows_and_fixed_variables() {
    let mut rng = Rng::new(5);
    let s = SimplexSettings::default();
    let mut ds = DualSimplex::new(50);
    for trial in 0..50 {
        let mut p = random(&mut rng, 5, 43, false);
        // Row 4 = row 0 + row 1 (consistent), some variables fixed.
        for j in 0..p.n {
            p.a[j * 5 + 4] = p.a[j * 5] + p.a[j * 5 + 1];
        }
        p.b[4] = p.b[0] + p.b[1];
        for j in (0..p.n).step_by(7) {
            p.u[j] = p.l[j];
        }
        // Re-derive a feasible b with the fixed variables.
        let x0: Vec<f64> = (0..p.n).map(|j| 0.5 * (p.l[j] + p.u[j])).collect();
        for k in 0..5 {
            p.b[k] = (0..p.n).map(|j| p.a[j * 5 + k] * x0[j]).sum();
        }
        let mut basis = Basis::new(50);
        let info = ds.solve(&p.lp(), &mut basis, &s);
        assert_eq!(info.status, Status::Solved, "trial {trial}");
        let (feas, gap) = certificate(&p, &ds.x[..p.n], ds.duals(p.m));
        assert!(gap.abs() < 1e-9 && feas < 1e-9, "gap {gap} feas {feas}");
        check_against_clarabel(&p, info.objective);
    }
}

/// A family of LPs that differ in their last column (the force polygon's directions): the
/// kernel told that the other columns are unchanged gives what a full solve gives, bit for
/// bit; a promise it can see is wrong (another row count) is ignored.
#[test]
fn a_family_sharing_its_columns_solves_as_full_solves() {
    let mut rng = Rng::new(29);
    let s = SimplexSettings::default();
    let (mut reuse, mut full) = (DualSimplex::new(50), DualSimplex::new(50));
    let base = random(&mut rng, 7, 43, true);
    let mut bases_r: Vec<Basis> = (0..12).map(|_| Basis::new(50)).collect();
    let mut bases_f = bases_r.clone();
    for round in 0..3 {
        for k in 0..12 {
            let mut p = base.clone();
            let t = k as f64 * 0.5 + round as f64 * 0.01;
            for i in 0..7 {
                p.a[43 * 7 + i] = (t + i as f64).sin() * 0.5;
            }
            let same = if k == 0 { 0 } else { 43 };
            let a = reuse.solve_same_prefix(&p.lp(), &mut bases_r[k], &s, same);
            let b = full.solve(&p.lp(), &mut bases_f[k], &s);
            assert_eq!(a.status, b.status, "round {round} direction {k}");
            assert_eq!(a.objective.to_bits(), b.objective.to_bits());
            assert_eq!(a.iterations, b.iterations);
            assert_eq!(&reuse.x[..p.n], &full.x[..p.n]);
        }
    }
    // Another row count: the promise cannot hold and is not taken.
    let small = random(&mut rng, 5, 43, true);
    let mut b1 = Basis::new(50);
    let mut b2 = Basis::new(50);
    let a = reuse.solve_same_prefix(&small.lp(), &mut b1, &s, 43);
    let b = full.solve(&small.lp(), &mut b2, &s);
    assert_eq!(a.objective.to_bits(), b.objective.to_bits());
}
