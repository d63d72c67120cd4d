//! Static-optimisation kernel, cold vs warm-started, beside Clarabel, on slowly varying
//! leg-shaped problems (sinusoidal b and A, as successive FMU steps).
//! Run: `cargo bench --bench solver`.

use myofmu::solver::reference::{default_settings, solve_qp_reference};
use myofmu::solver::{DualSolver, PowerCost, QuadraticCost, SeparableCost, Settings, Status};
use myofmu_test_support::stats::median;
use myofmu_test_support::testgen::{LegSequence, LegShape, Rng};
use std::hint::black_box;
use std::time::Instant;

fn pct(v: &[f64], q: f64) -> f64 {
    // v sorted
    v[((v.len() - 1) as f64 * q) as usize]
}

struct Run {
    med_us: f64,
    p90_us: f64,
    mean_iter: f64,
    max_iter: u32,
    /// Line-search trials per solve (kernel only).
    mean_ls: f64,
}

#[derive(Clone, Copy)]
enum Cost {
    Quadratic,
    Power(f64),
}

fn solve_timed<C: SeparableCost>(
    solver: &mut DualSolver,
    prob: &myofmu::solver::Problem,
    cost: &C,
) -> (Status, f64) {
    let t0 = Instant::now();
    let st = solver.solve(prob, cost);
    (st, t0.elapsed().as_secs_f64() * 1e6)
}

/// Times `steps` consecutive solves of the sequence with one workspace (so `warm` carries
/// the multipliers from step to step). Each solve is timed alone; 3 passes, fastest per step.
fn run_kernel(seq: &LegSequence, steps: usize, warm: bool, cost: Cost) -> Run {
    let shape = (seq.base.n, seq.base.m);
    let settings = Settings {
        warm_start: warm,
        ..Settings::default()
    };
    let mut best = vec![f64::INFINITY; steps];
    let mut iters = vec![0u32; steps];
    let mut ls = vec![0u32; steps];
    let mut p = seq.base.clone();
    for _pass in 0..3 {
        let mut solver = DualSolver::new(shape.0, shape.1, settings).unwrap();
        for k in 0..steps {
            seq.step_into(k, &mut p);
            let prob = p.view();
            let (st, dt) = match cost {
                Cost::Quadratic => solve_timed(&mut solver, &prob, &QuadraticCost::new(&p.weights)),
                Cost::Power(e) => solve_timed(&mut solver, &prob, &PowerCost::new(&p.weights, e)),
            };
            assert_eq!(st, Status::Solved, "step {k}: {:?}", solver.info());
            black_box(solver.x());
            best[k] = best[k].min(dt);
            iters[k] = solver.info().iterations;
            ls[k] = solver.info().linesearch_evals;
        }
    }
    let mean_ls = ls.iter().map(|&v| v as f64).sum::<f64>() / steps as f64;
    let mean_iter = iters.iter().map(|&v| v as f64).sum::<f64>() / steps as f64;
    let max_iter = *iters.iter().max().unwrap();
    let med_us = median(&mut best);
    Run {
        med_us,
        p90_us: pct(&best, 0.9),
        mean_iter,
        max_iter,
        mean_ls,
    }
}

fn run_clarabel(seq: &LegSequence, steps: usize, stride: usize) -> Run {
    let mut times = Vec::new();
    let mut iters = Vec::new();
    let mut p = seq.base.clone();
    for k in (0..steps).step_by(stride) {
        seq.step_into(k, &mut p);
        let t0 = Instant::now();
        let r = solve_qp_reference(&p.view(), &p.weights, default_settings());
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        assert!(r.status.is_solved());
        iters.push(r.iterations);
        black_box(r.x);
    }
    let mean_iter = iters.iter().map(|&v| v as f64).sum::<f64>() / iters.len() as f64;
    let max_iter = *iters.iter().max().unwrap();
    let med_us = median(&mut times);
    Run {
        med_us,
        p90_us: pct(&times, 0.9),
        mean_iter,
        max_iter,
        mean_ls: 0.0,
    }
}

fn print(label: &str, r: &Run) {
    println!(
        "  {label:<22} median {:>9.3} us   p90 {:>9.3} us   iterations mean {:>5.2} max {:>3}   line-search trials {:>5.2}",
        r.med_us, r.p90_us, r.mean_iter, r.max_iter, r.mean_ls
    );
}

fn main() {
    let steps = 2000;
    let cases = [
        ("m=7, 43 muscles + 7 reserves", LegShape::default(), 0.05),
        ("m=7, fast variation", LegShape::default(), 0.3),
        (
            "m=13, 47 muscles + 13 reserves",
            LegShape {
                m: 13,
                muscles: 47,
                ..LegShape::default()
            },
            0.05,
        ),
    ];
    for (label, shape, omega) in cases {
        let mut rng = Rng::new(2024);
        let seq = LegSequence::new(&mut rng, shape, omega);
        println!("{label}: {steps} steps, omega {omega} rad/step");
        let cold = run_kernel(&seq, steps, false, Cost::Quadratic);
        let warm = run_kernel(&seq, steps, true, Cost::Quadratic);
        let cl = run_clarabel(&seq, steps, 10);
        print("kernel p=2 cold", &cold);
        print("kernel p=2 warm", &warm);
        print("clarabel p=2 (default)", &cl);
        println!(
            "  ratio clarabel/kernel: cold {:.0}x, warm {:.0}x",
            cl.med_us / cold.med_us,
            cl.med_us / warm.med_us
        );
        if omega == 0.05 && shape.m == 7 {
            let pw = Cost::Power(1.5);
            print("kernel p=1.5 cold", &run_kernel(&seq, steps, false, pw));
            print("kernel p=1.5 warm", &run_kernel(&seq, steps, true, pw));
        }
    }
}
