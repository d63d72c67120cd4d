//! The Dormand-Prince integrator (src/solver/ode.rs) on ODEs with known solutions: fifth
//! order of convergence at fixed steps, the tolerance honoured by the adaptive steps, the
//! interval's end hit exactly, replay bit-identical, no allocation.
use crate::support::alloc_counter::allocations;
use myofmu::solver::{DormandPrince, OdeSettings, OdeStatus};

/// A harmonic oscillator and an exponential: x0'' = -x0, x2' = -2 x2 (t-dependent forcing
/// on x3: x3' = cos t). Exact: x0 = cos t, x1 = -sin t, x2 = e^{-2t}, x3 = sin t.
fn rhs(_t: f64, x: &[f64], dx: &mut [f64]) -> bool {
    dx[0] = x[1];
    dx[1] = -x[0];
    dx[2] = -2.0 * x[2];
    dx[3] = _t.cos();
    true
}

fn exact(t: f64) -> [f64; 4] {
    [t.cos(), -t.sin(), (-2.0 * t).exp(), t.sin()]
}

fn max_error(x: &[f64], t: f64) -> f64 {
    x.iter()
        .zip(exact(t))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// Fixed steps (a loose tolerance and the step forced by max_step, so every step is
/// accepted): halving the step divides the error by about 2^5.
#[test]
fn fifth_order_at_fixed_steps() {
    let mut errs = vec![];
    for n in [10u32, 20, 40, 80] {
        let h = 2.0 / n as f64;
        let s = OdeSettings {
            rtol: 1.0,
            atol: 1.0,
            max_step: h,
            ..OdeSettings::default()
        };
        let mut ode = DormandPrince::new(4, s).unwrap();
        let mut x = exact(0.0);
        // One step per call: the steps are exactly h.
        for k in 0..n {
            let st = ode.integrate(&mut rhs, k as f64 * h, (k + 1) as f64 * h, &mut x);
            assert_eq!(st, OdeStatus::Solved);
            assert_eq!(ode.info().steps, 1);
        }
        errs.push(max_error(&x, 2.0));
    }
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        eprintln!("errors {:.3e} -> {:.3e}: order {order:.2}", w[0], w[1]);
        assert!((4.6..5.6).contains(&order), "order {order}");
    }
}

/// Adaptive: the global error over [0, 5] follows the tolerance (within a small factor
/// of it: local error per step, a few tens of steps), and the end is exactly t1.
#[test]
fn tolerance_is_honoured_and_the_end_is_exact() {
    for tol in [1e-4, 1e-6, 1e-8, 1e-10, 1e-12] {
        let s = OdeSettings {
            rtol: tol,
            atol: tol,
            ..OdeSettings::default()
        };
        let mut ode = DormandPrince::new(4, s).unwrap();
        let mut x = exact(0.0);
        let st = ode.integrate(&mut rhs, 0.0, 5.0, &mut x);
        let info = ode.info();
        let err = max_error(&x, 5.0);
        eprintln!(
            "tol {tol:.0e}: error {err:.2e}, {} steps, {} rejected, {} evaluations",
            info.steps, info.rejected, info.evaluations
        );
        assert_eq!(st, OdeStatus::Solved);
        assert_eq!(info.t, 5.0);
        assert!(err < 10.0 * tol, "tol {tol}: error {err}");
    }
}

/// Communication steps of 1, 10, 100 ms over 1 s agree with one call to the tolerance, and
/// each call ends exactly on its grid point.
#[test]
fn split_into_communication_steps() {
    let tol = 1e-10;
    let s = OdeSettings {
        rtol: tol,
        atol: tol,
        ..OdeSettings::default()
    };
    for n in [1u32, 10, 100, 1000] {
        let mut ode = DormandPrince::new(4, s).unwrap();
        let mut x = exact(0.0);
        let dt = 1.0 / n as f64;
        for k in 0..n {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            assert_eq!(ode.integrate(&mut rhs, t0, t1, &mut x), OdeStatus::Solved);
            assert_eq!(ode.info().t, t1);
        }
        let err = max_error(&x, 1.0);
        eprintln!("{n} communication steps: error {err:.2e}");
        assert!(err < 10.0 * tol, "{n} steps: {err}");
    }
}

/// The same calls give the same bits, and a call allocates nothing.
#[test]
fn replay_is_bit_identical_and_allocation_free() {
    let run = || {
        let mut ode = DormandPrince::new(4, OdeSettings::default()).unwrap();
        let mut x = exact(0.0);
        let before = allocations();
        for k in 0..50 {
            ode.integrate(&mut rhs, k as f64 * 0.01, (k + 1) as f64 * 0.01, &mut x);
        }
        (x, allocations() - before)
    };
    let (a, alloc) = run();
    let (b, _) = run();
    assert_eq!(alloc, 0);
    assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
}

/// A failing derivative and bad input are reported, not hidden.
#[test]
fn failures_are_reported() {
    let mut ode = DormandPrince::new(1, OdeSettings::default()).unwrap();
    let mut x = [1.0];
    // Blows up at t = 1: x' = x^2, x(0) = 1.
    let mut blow = |_t: f64, x: &[f64], dx: &mut [f64]| {
        dx[0] = x[0] * x[0];
        true
    };
    let st = ode.integrate(&mut blow, 0.0, 2.0, &mut x);
    assert!(
        matches!(
            st,
            OdeStatus::StepTooSmall | OdeStatus::MaxSteps | OdeStatus::NumericalError
        ),
        "{st:?}"
    );
    assert!(ode.info().t < 1.0 + 1e-6);
    let mut fail = |_t: f64, _x: &[f64], _dx: &mut [f64]| false;
    assert_eq!(
        ode.integrate(&mut fail, 0.0, 1.0, &mut [1.0]),
        OdeStatus::NumericalError
    );
    assert_eq!(
        ode.integrate(&mut rhs, 1.0, 1.0, &mut [1.0]),
        OdeStatus::InvalidInput
    );
    assert!(DormandPrince::new(
        1,
        OdeSettings {
            rtol: 0.0,
            atol: 0.0,
            ..OdeSettings::default()
        }
    )
    .is_err());
}

/// `integrate_continuing` (the first stage taken from the last call's last) gives the same
/// bits as `integrate` over a time-dependent system, one evaluation fewer per communication
/// step, allocating nothing; after the state was changed between calls it evaluates afresh
/// (and agrees with `integrate` again); a patched last derivative is what it starts from.
#[test]
fn continuing_is_bit_identical_with_one_evaluation_fewer() {
    let s = OdeSettings {
        rtol: 1e-10,
        atol: 1e-10,
        ..OdeSettings::default()
    };
    let run = |continuing: bool, kick: bool| {
        let mut ode = DormandPrince::new(4, s).unwrap();
        let mut x = exact(0.0);
        let (mut evals, mut alloc) = (0, 0);
        // Communication steps of 1/30 s: not a binary fraction, so t + (t1 - t) rounds.
        for k in 0..90 {
            let (t0, t1) = (k as f64 / 30.0, (k + 1) as f64 / 30.0);
            if kick && k == 45 {
                x[2] += 1e-3;
            }
            let before = allocations();
            let st = if continuing {
                ode.integrate_continuing(&mut rhs, t0, t1, &mut x)
            } else {
                ode.integrate(&mut rhs, t0, t1, &mut x)
            };
            alloc += allocations() - before;
            assert_eq!(st, OdeStatus::Solved);
            evals += ode.info().evaluations;
        }
        (x.map(f64::to_bits), evals, alloc)
    };
    for kick in [false, true] {
        let (a, ea, _) = run(false, kick);
        let (b, eb, alloc) = run(true, kick);
        eprintln!("kick {kick}: {ea} evaluations fresh, {eb} continuing");
        assert_eq!(a, b, "kick {kick}");
        assert_eq!(alloc, 0);
        assert_eq!(ea - eb, if kick { 88 } else { 89 }, "kick {kick}");
    }
    // A patch of the last derivative is used: zeroing x3's rate changes the next step.
    let mut ode = DormandPrince::new(4, s).unwrap();
    let mut x = exact(0.0);
    ode.integrate(&mut rhs, 0.0, 0.1, &mut x);
    let mut y = x;
    let mut other = ode.clone();
    ode.integrate_continuing(&mut rhs, 0.1, 0.2, &mut x);
    other.last_derivative_mut()[3] = 0.0;
    other.integrate_continuing(&mut rhs, 0.1, 0.2, &mut y);
    assert_ne!(x[3].to_bits(), y[3].to_bits());
}
