//! Static optimisations the dual Newton kernel stalls on, as the twin fuzzing met them (a pad
//! pressed at 5e4-1e5 N with far-off inputs: columns 10^5 times apart, right-hand sides of
//! 8e4 N m; and criterion 4's capped least-squares problem of a pad step, every weight 1,
//! after its three tries), saved from the FMU in `stalled/`. The static optimisation hands them to
//! `solve_scaled_reference`; its answer is checked here against the problem's own optimality
//! conditions, not against another solver's, at an interior point's accuracy: a variable
//! within 1e-7 of its box's width from a bound counts as on it, and stationarity holds to
//! 1e-7 of the terms that cancel in it (with Clarabel's default tolerances instead of the
//! tight ones it uses, a bound was missed by 4e-5).
use myofmu::solver::reference::{default_settings, solve_power_reference, solve_scaled_reference};
use myofmu::solver::{DualSolver, Problem, QuadraticCost, Settings};

struct Saved {
    m: usize,
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    weights: Vec<f64>,
}

fn load(name: &str) -> Saved {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/solver/stalled")
        .join(name);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let f = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    // The files write infinite bounds as ±1e300.
    let inf = |x: Vec<f64>| -> Vec<f64> {
        x.into_iter()
            .map(|v| {
                if v.abs() >= 1e300 {
                    v.signum() * f64::INFINITY
                } else {
                    v
                }
            })
            .collect()
    };
    assert_eq!(v["p"].as_f64(), Some(2.0));
    Saved {
        m: v["m"].as_u64().unwrap() as usize,
        n: v["n"].as_u64().unwrap() as usize,
        a: f("a"),
        b: f("b"),
        lower: inf(f("lower")),
        upper: inf(f("upper")),
        weights: f("weights"),
    }
}

#[test]
fn stalled_pad_problems_are_solved_to_their_optimality_conditions() {
    for name in [
        "pad_criterion3.json",
        "pad_criterion6.json",
        "capped_criterion4.json",
    ] {
        let s = load(name);
        let prob = Problem::new(s.m, s.n, &s.a, &s.b, &s.lower, &s.upper);
        // What the kernel and the plain referee make of it (printed: they are why the
        // scaled referee exists, not what is judged).
        let mut k = DualSolver::new(
            s.n,
            s.m,
            Settings {
                max_iter: 500,
                ..Settings::default()
            },
        )
        .unwrap();
        let ks = k.solve(&prob, &QuadraticCost::new(&s.weights));
        let plain = solve_power_reference(&prob, &s.weights, 2.0, default_settings());
        let r = solve_scaled_reference(&prob, &s.weights, 2.0);
        println!(
            "{name}: kernel {ks:?} after {} steps; Clarabel unscaled {:?}; scaled {:?} in {} iterations",
            k.info().iterations,
            plain.clarabel_status,
            r.clarabel_status,
            r.iterations
        );
        assert!(r.status.is_solved(), "{name}: {:?}", r.clarabel_status);

        let b_inf = s.b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for row in 0..s.m {
            let ax: f64 = (0..s.n).map(|j| prob.column(j)[row] * r.x[j]).sum();
            assert!(
                (ax - s.b[row]).abs() <= 1e-7 * b_inf,
                "{name}: row {row}: {ax} vs {}",
                s.b[row]
            );
        }
        // Stationarity on the box: 2 w x - a^T lambda is 0 inside, >= 0 at the lower bound,
        // <= 0 at the upper one (the kernel's sign: grad f = A^T lambda on free variables).
        for j in 0..s.n {
            let (x, lo, hi) = (r.x[j], s.lower[j], s.upper[j]);
            assert!(
                lo <= x && x <= hi,
                "{name}: x[{j}] = {x} outside [{lo}, {hi}]"
            );
            let atl: f64 = prob
                .column(j)
                .iter()
                .zip(&r.lambda)
                .map(|(a, l)| a * l)
                .sum();
            let g = 2.0 * s.weights[j] * x - atl;
            // The size of the terms that cancel (|a| |lambda| reaches 10^10 on a pad column).
            let terms: f64 = prob
                .column(j)
                .iter()
                .zip(&r.lambda)
                .map(|(a, l)| (a * l).abs())
                .sum();
            let scale = (2.0 * s.weights[j] * x).abs().max(terms).max(1e-9);
            let tol = 1e-7 * scale;
            let width = (hi - lo).max(1e-300);
            let (at_lo, at_hi) = ((x - lo) <= 1e-7 * width, (hi - x) <= 1e-7 * width);
            let ok = match (at_lo, at_hi) {
                (true, true) => true,
                (true, false) => g >= -tol,
                (false, true) => g <= tol,
                (false, false) => g.abs() <= tol,
            };
            assert!(
                ok,
                "{name}: x[{j}] = {x} in [{lo}, {hi}]: 2wx - a'l = {g} (scale {scale})"
            );
        }
    }
}
