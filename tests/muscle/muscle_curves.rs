//! Unit tests of the Thelen2003 curves and solvers: values from the formulas of Thelen (2003)
//! and OpenSim written out independently, shape properties, and OpenSim 4.6 itself probed at
//! chosen points (tests/muscle_data/, made by gen_opensim_probe.py there).

use myofmu::muscle::curves::{
    activation_rate, active_force_length, active_force_length_and_deriv, active_force_length_deriv,
    passive_force_length, passive_force_length_deriv, ForceVelocity, PassiveCurve, TendonCurve,
};
use myofmu::muscle::pennation::{default_maximum_pennation_angle, FixedWidthPennation};
use myofmu::muscle::{EquilibriumStatus, FiberVelocity, Thelen, ThelenParams};
use std::collections::HashMap;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

macro_rules! assert_close {
    ($a:expr, $b:expr, $tol:expr) => {{
        let (a, b): (f64, f64) = ($a, $b);
        assert!(
            close(a, b, $tol),
            "{} = {a:.15e}, expected {b:.15e}",
            stringify!($a)
        );
    }};
}

/// Central difference of `f` at `x`.
fn num_deriv(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

fn gait_params() -> ThelenParams {
    // Typical gait2392 values (glut_med1_r).
    ThelenParams {
        max_isometric_force: 819.0,
        optimal_fiber_length: 0.0535,
        tendon_slack_length: 0.078,
        pennation_angle_at_optimal: 0.13962634,
        max_contraction_velocity: 10.0,
        fmax_tendon_strain: 0.033,
        fmax_muscle_strain: 0.6,
        kshape_active: 0.5,
        kshape_passive: 4.0,
        af: 0.3,
        flen: 1.8,
        activation_time_constant: 0.01,
        deactivation_time_constant: 0.04,
        minimum_activation: 0.01,
    }
}

#[test]
fn active_force_length_known_points() {
    assert_eq!(active_force_length(1.0, 0.45), 1.0);
    // exp(-0.5^2 / 0.45)
    assert_close!(active_force_length(0.5, 0.45), 0.5737534207374327, 1e-15);
    assert_close!(active_force_length(1.5, 0.45), 0.5737534207374327, 1e-15);
    // One "standard width" sqrt(k) from optimum gives 1/e.
    assert_close!(
        active_force_length(1.0 + 0.5f64.sqrt(), 0.5),
        (-1.0f64).exp(),
        1e-14
    );
    for i in 0..200 {
        let l = 0.2 + i as f64 * 0.01;
        let d = num_deriv(|x| active_force_length(x, 0.5), l, 1e-6);
        assert_close!(active_force_length_deriv(l, 0.5), d, 1e-7);
        let (f2, d2) = active_force_length_and_deriv(l, 0.5);
        assert_close!(f2, active_force_length(l, 0.5), 1e-15);
        assert_close!(d2, d, 1e-7);
        // Rises to the optimum, falls after it.
        assert!(active_force_length_deriv(l, 0.5) * (1.0 - l) >= 0.0);
    }
}

#[test]
fn passive_force_length_known_points() {
    assert_eq!(passive_force_length(0.9, 4.0, 0.6), 0.0);
    assert_eq!(passive_force_length(1.0, 4.0, 0.6), 0.0);
    // 1 at a strain of FmaxMuscleStrain.
    assert_close!(passive_force_length(1.6, 4.0, 0.6), 1.0, 1e-14);
    // (e^2 - 1) / (e^4 - 1) = 1 / (e^2 + 1)
    assert_close!(
        passive_force_length(1.3, 4.0, 0.6),
        0.11920292202211757,
        1e-14
    );
    let mut prev = 0.0;
    for i in 0..150 {
        let l = 1.0 + 1e-3 + i as f64 * 0.01;
        let f = passive_force_length(l, 5.0, 0.6);
        assert!(f > prev);
        prev = f;
        let d = num_deriv(|x| passive_force_length(x, 5.0, 0.6), l, 1e-7);
        assert_close!(passive_force_length_deriv(l, 5.0, 0.6), d, 1e-6);
        let (pf, pd) = PassiveCurve::new(5.0, 0.6).force_and_deriv(l);
        assert_close!(pf, f, 1e-14);
        assert_close!(pd, d, 1e-6);
    }
    // Continuous at the optimal length.
    assert!(passive_force_length(1.0 + 1e-9, 4.0, 0.6) < 1e-8);
}

#[test]
fn tendon_curve_known_points() {
    let t = TendonCurve::new(0.033);
    // Thelen (2003): e_toe = 0.609 e0, k_lin = 1.712 / e0 (rounded in the paper).
    assert_close!(t.e_toe / 0.033, 0.609, 1e-3);
    assert_close!(t.k_lin * 0.033, 1.712, 1e-3);
    assert_eq!(t.force(0.99), 0.0);
    assert_eq!(t.force(1.0), 0.0);
    assert_close!(t.force(1.0 + t.e_toe), 0.33, 1e-14);
    assert_close!(t.force(1.033), 1.0, 1e-13);
    // Toe: 0.33 (exp(3 x / e_toe) - 1) / (exp(3) - 1); linear beyond.
    assert_close!(t.force(1.01), 0.059714002009785425, 1e-12);
    assert_close!(t.force(1.03), 0.844375296406696, 1e-12);
    // C1 at the end of the toe.
    let knee = 1.0 + t.e_toe;
    let left = (t.force(knee) - t.force(knee - 1e-7)) / 1e-7;
    let right = (t.force(knee + 1e-7) - t.force(knee)) / 1e-7;
    assert_close!(left, right, 1e-4);
    for i in 1..100 {
        let l = 1.0 + i as f64 * 0.0005;
        let d = num_deriv(|x| t.force(x), l, 1e-8);
        assert_close!(t.force_deriv(l), d, 1e-5);
        assert_eq!(t.force_and_deriv(l), (t.force(l), t.force_deriv(l)));
        let f = t.force(l);
        assert_close!(1.0 + t.strain_at_force(f), l, 1e-12);
    }
    assert_eq!(t.strain_at_force(0.0), 0.0);
    assert_eq!(t.strain_at_force(-1.0), 0.0);
}

#[test]
fn force_velocity_known_points() {
    let fv = ForceVelocity::new(0.25, 1.4, 0.95);
    for a in [0.01, 0.2, 1.0] {
        assert_eq!(fv.multiplier(a, 0.0), 1.0);
        assert_eq!(fv.velocity(a, 1.0), 0.0);
        // Zero force at the maximum shortening speed (0.25 + 0.75 a) v_max, and beyond.
        let vmax = 0.25 + 0.75 * a;
        assert!(fv.multiplier(a, -vmax).abs() < 1e-15);
        assert_eq!(fv.multiplier(a, -2.0 * vmax), 0.0);
    }
    // Concentric, a = 1: v = (fv - 1) / (1 + fv / Af) => fv = (1 + v) / (1 - v / Af).
    assert_close!(fv.multiplier(1.0, -0.5), 0.5 / 3.0, 1e-15);
    // Eccentric, a = 1: b = (2 + 2/Af)(Flen - fv)/(Flen - 1), v = (fv - 1)/b.
    assert_close!(fv.multiplier(1.0, 0.1), 1.2857142857142858, 1e-14);
    assert_close!(fv.velocity(1.0, 1.2857142857142858), 0.1, 1e-14);
    // At a = 0.01 the curve is compressed in velocity by 0.2575.
    assert_close!(fv.multiplier(0.01, -0.5 * 0.2575), 0.5 / 3.0, 1e-14);
    // Past 0.95 Flen it continues linearly, so it passes Flen.
    assert!(fv.multiplier(1.0, 100.0) > 1.4);
}

#[test]
fn force_velocity_inverse_continuity_monotonicity() {
    let fv = ForceVelocity::new(0.3, 1.8, 0.95);
    for a in [0.01, 0.5, 1.0] {
        let mut prev = -1.0;
        for i in 0..=4000 {
            let v = -1.5 + i as f64 * 0.001;
            let (f, d) = fv.multiplier_and_deriv(a, v);
            assert!(f.is_finite() && f >= 0.0 && f >= prev, "a {a} v {v}");
            prev = f;
            if f > 0.0 {
                assert_close!(fv.velocity(a, f), v, 1e-12);
                let nd = num_deriv(|x| fv.multiplier(a, x), v, 1e-8);
                // Skip the kinks.
                if (fv.multiplier_and_deriv(a, v + 1e-6).1 - fv.multiplier_and_deriv(a, v - 1e-6).1)
                    .abs()
                    < 1e-3
                {
                    assert_close!(d, nd, 1e-5);
                }
            }
        }
    }
}

#[test]
fn force_velocity_continuous_at_branch_points() {
    let fv = ForceVelocity::new(0.3, 1.8, 0.95);
    for a in [0.01, 0.5, 1.0] {
        let k = 0.25 + 0.75 * a;
        // Shortening limit, isometric point and start of the eccentric extrapolation.
        for v in [-k, 0.0, fv.velocity(a, 0.95 * 1.8)] {
            let (l, r) = (fv.multiplier(a, v - 1e-10), fv.multiplier(a, v + 1e-10));
            assert!((l - r).abs() < 1e-8, "a {a} v {v}: {l} {r}");
        }
        // The extrapolation is the tangent at the knee.
        let knee = fv.velocity(a, 0.95 * 1.8);
        let (_, d_in) = fv.multiplier_and_deriv(a, knee - 1e-9);
        let (_, d_out) = fv.multiplier_and_deriv(a, knee + 1e-9);
        assert_close!(d_in, d_out, 1e-6);
    }
}

#[test]
fn activation_rate_known_points() {
    // Rising: tau = 0.01 (0.5 + 1.5 * 0.2) = 0.008.
    assert_close!(
        activation_rate(0.2, 1.0, 0.01, 0.04, 0.01),
        0.8 / 0.008,
        1e-14
    );
    // Falling: tau = 0.04 / 0.8 = 0.05.
    assert_close!(
        activation_rate(0.2, 0.0, 0.01, 0.04, 0.01),
        -0.2 / 0.05,
        1e-14
    );
    // Activation below the minimum is raised to it first.
    assert_close!(
        activation_rate(0.0, 0.0, 0.01, 0.04, 0.01),
        -0.01 / (0.04 / 0.515),
        1e-14
    );
}

#[test]
fn fixed_width_pennation() {
    let p = FixedWidthPennation::new(0.1, 0.3, default_maximum_pennation_angle());
    assert_close!(p.height, 0.1 * 0.3f64.sin(), 1e-15);
    assert_close!(p.angle(0.1), 0.3, 1e-14);
    assert_close!(
        p.minimum_fiber_length,
        p.height / (1.0 - 0.01f64).sqrt(),
        1e-14
    );
    assert_close!(p.angle(p.minimum_fiber_length * 0.9), 0.1f64.acos(), 1e-15);
    for i in 0..100 {
        let l = p.minimum_fiber_length * 1.01 + i as f64 * 0.002;
        let a = p.angle(l);
        assert_close!(l * a.sin(), p.height, 1e-14);
        let (c, dc) = p.cos_and_deriv(l);
        assert_close!(c, a.cos(), 1e-14);
        assert_close!(dc, num_deriv(|x| p.cos_and_deriv(x).0, l, 1e-8), 1e-5);
        // Rigid tendon: the fiber's projection on the tendon is lmt - tl.
        let lmt = 0.3 + l;
        let lf = p.fiber_length(lmt, 0.25);
        assert_close!(lf * p.angle(lf).cos(), lmt - 0.25, 1e-13);
    }
    // Too short along the tendon: clamped to the minimum.
    assert_eq!(p.fiber_length(0.25, 0.25), p.minimum_fiber_length);
    // Unpennated: angle 0, minimum fiber length 0 (as in OpenSim).
    let q = FixedWidthPennation::new(0.1, 0.0, default_maximum_pennation_angle());
    assert_eq!(q.angle(0.05), 0.0);
    assert_eq!(q.minimum_fiber_length, 0.0);
    assert_eq!(q.fiber_velocity(1.0, -0.3, 0.0), -0.3);
}

#[test]
fn rigid_force_by_hand() {
    let p = gait_params();
    let m = Thelen::new(&p);
    let h = p.optimal_fiber_length * p.pennation_angle_at_optimal.sin();
    // Fiber at optimal length: tendon-wise projection l_opt cos(alpha_opt).
    let lmt = p.tendon_slack_length + p.optimal_fiber_length * p.pennation_angle_at_optimal.cos();
    assert_close!(
        m.rigid_max_active_force(lmt, 0.0),
        p.max_isometric_force * p.pennation_angle_at_optimal.cos(),
        1e-12
    );
    // Shortening at 0.2 m/s along the path: fiber speed 0.2 cos(alpha); a = 1 so
    // fv = (1 + v) / (1 - v/Af) with v in units of 10 l_opt / s.
    let v = -0.2 * p.pennation_angle_at_optimal.cos() / (10.0 * p.optimal_fiber_length);
    let fv = (1.0 + v) / (1.0 - v / p.af);
    assert_close!(
        m.rigid_max_active_force(lmt, -0.2),
        p.max_isometric_force * p.pennation_angle_at_optimal.cos() * fv,
        1e-12
    );
    let lf = 1.3 * p.optimal_fiber_length;
    let lmt2 = p.tendon_slack_length + (lf * lf - h * h).sqrt();
    let cos = (1.0 - (h / lf).powi(2)).sqrt();
    let fal = (-(0.3f64 * 0.3) / 0.5).exp();
    assert_close!(
        m.rigid_max_active_force(lmt2, 0.0),
        p.max_isometric_force * fal * cos,
        1e-12
    );
    let b = m.rigid_bounds(lmt2, 0.0, 0.5);
    assert_close!(b.f_max, 0.5 * p.max_isometric_force * fal * cos, 1e-12);
    assert_close!(b.f_min, 0.01 * b.f_max, 1e-12);
    // Shorter than the pennation model allows: no force.
    assert_eq!(m.rigid_max_active_force(p.tendon_slack_length, 0.0), 0.0);
    assert_eq!(m.rigid_max_active_force(0.0, 0.0), 0.0);
}

/// The equilibrium satisfies eq. 13 written out with the public curve functions.
#[test]
fn equilibrium_balances_forces() {
    let p = gait_params();
    let m = Thelen::new(&p);
    let fiso = p.max_isometric_force;
    for a in [0.01, 0.3, 1.0] {
        for i in 0..60 {
            let lmt = p.tendon_slack_length + (0.3 + i as f64 * 0.03) * p.optimal_fiber_length;
            for vel in [
                FiberVelocity::Zero,
                FiberVelocity::Given(-0.1),
                FiberVelocity::FiniteDifference {
                    prev_length: 0.05,
                    dt: 0.01,
                },
                FiberVelocity::StiffnessSplit(0.3),
                FiberVelocity::StiffnessSplit(-0.3),
            ] {
                let e = m.equilibrium(a, lmt, vel, 1.0);
                assert_eq!(
                    e.status,
                    EquilibriumStatus::Converged,
                    "a {a} lmt {lmt} {vel:?}"
                );
                let l = e.fiber_length;
                let v = match vel {
                    FiberVelocity::Zero => 0.0,
                    FiberVelocity::Given(v) => v,
                    FiberVelocity::FiniteDifference { prev_length, dt } => (l - prev_length) / dt,
                    // Checked against OpenSim's rule in `stiffness_split_is_opensims_rule`.
                    FiberVelocity::StiffnessSplit(_) => e.fiber_velocity,
                };
                assert_close!(e.fiber_velocity, v, 1e-12);
                let cos = e.pennation_angle.cos();
                let fvm = ForceVelocity::new(p.af, p.flen, 0.95)
                    .multiplier(a, v / (10.0 * p.optimal_fiber_length));
                let fm = a * active_force_length(l / p.optimal_fiber_length, 0.5) * fvm
                    + passive_force_length(l / p.optimal_fiber_length, 4.0, 0.6);
                let ft = TendonCurve::new(0.033).force((lmt - l * cos) / p.tendon_slack_length);
                assert!(
                    (fm * cos - ft).abs() < 1e-9,
                    "a {a} lmt {lmt}: {} vs {}",
                    fm * cos,
                    ft
                );
                assert_close!(e.tendon_force, fiso * ft, 1e-12);
            }
        }
    }
}

/// The split equilibrium is the fixed point of OpenSim's `initMuscleState` rule, written out
/// here from the public curves: a taut tendon lengthens at `K_m / (K_m + K_t)` of the path
/// speed (`K_m` the fiber stiffness along the tendon, force-velocity multiplier held), the
/// fiber at `(v_mt - v_t) cos(alpha)`; and the bounds depend on this instant only.
#[test]
fn stiffness_split_is_opensims_rule() {
    let p = gait_params();
    let m = Thelen::new(&p);
    let (ofl, tsl, vmax) = (
        p.optimal_fiber_length,
        p.tendon_slack_length,
        10.0 * p.optimal_fiber_length,
    );
    let fvc = ForceVelocity::new(p.af, p.flen, 0.95);
    let tendon = TendonCurve::new(0.033);
    let h = ofl * p.pennation_angle_at_optimal.sin();
    let mut checked = 0;
    for a in [0.01, 0.5, 1.0] {
        for i in 0..40 {
            let lmt = tsl + (0.5 + i as f64 * 0.025) * ofl;
            for vmt in [-0.5, -0.1, 0.02, 0.2, 0.6] {
                let e = m.equilibrium(a, lmt, FiberVelocity::StiffnessSplit(vmt), 1.0);
                assert!(e.tendon_force.is_finite());
                if e.status != EquilibriumStatus::Converged {
                    continue;
                }
                let l = e.fiber_length;
                let s = h / l;
                let cos = (1.0 - s * s).sqrt();
                let dcos = h * h / (l * l * l * cos);
                let ln = l / ofl;
                let fv = fvc.multiplier(a, e.fiber_velocity / vmax);
                let fal = active_force_length(ln, 0.5);
                let dfal = -2.0 * (ln - 1.0) / 0.5 * fal / ofl;
                let fpe = passive_force_length(ln, 4.0, 0.6);
                let dfpe = if ln > 1.0 {
                    4.0 / 0.6 * (4.0 * (ln - 1.0) / 0.6).exp() / (4f64.exp() - 1.0) / ofl
                } else {
                    0.0
                };
                let fm = a * fal * fv + fpe;
                let km = ((a * fv * dfal + dfpe) * cos + fm * dcos) * cos;
                let tl = lmt - l * cos;
                let x = tl / tsl - 1.0;
                let kt = if x > tendon.e_toe {
                    tendon.k_lin
                } else if x > 0.0 {
                    0.33 / (3f64.exp() - 1.0) * 3.0 / tendon.e_toe * (3.0 * x / tendon.e_toe).exp()
                } else {
                    0.0
                } / tsl;
                let vt = if tl > tsl { km / (km + kt) * vmt } else { vmt };
                let want = (vmt - vt) * cos;
                // A fiber that cannot keep up with the shortening settles with the tendon just
                // at its slack length, where the rule jumps (taut: the fiber shortens; slack:
                // it stands); either side is the same equilibrium, with no force.
                let at_slack = e.tendon_force < 1e-9 * p.max_isometric_force;
                assert!(
                    at_slack || (e.fiber_velocity - want).abs() <= 1e-9 * vmax,
                    "a {a} lmt {lmt} vmt {vmt}: fiber velocity {} vs OpenSim's rule {want}",
                    e.fiber_velocity
                );
                // Equilibrium at that velocity, and lengthening pulls harder than standing.
                let ft = tendon.force(tl / tsl);
                assert!((fm * cos - ft).abs() < 1e-9, "a {a} lmt {lmt} vmt {vmt}");
                let e0 = m.equilibrium(a, lmt, FiberVelocity::Zero, 1.0);
                if vmt > 0.0 {
                    assert!(e.tendon_force >= e0.tendon_force - 1e-9);
                } else {
                    assert!(e.tendon_force <= e0.tendon_force + 1e-9);
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 400, "only {checked} converged cases");
    // Zero speed is the static equilibrium, bit for bit.
    let lmt = tsl + ofl;
    assert_eq!(
        m.equilibrium(1.0, lmt, FiberVelocity::StiffnessSplit(0.0), 1.0),
        m.equilibrium(1.0, lmt, FiberVelocity::Zero, 1.0)
    );
}

#[test]
fn bounds_ordered_and_scaled() {
    let p = gait_params();
    let m = Thelen::new(&p);
    for i in 0..80 {
        let lmt = p.tendon_slack_length + (0.2 + i as f64 * 0.02) * p.optimal_fiber_length;
        let c = m.compliant_bounds(lmt, FiberVelocity::Zero, 1.0);
        assert!(0.0 <= c.f_min && c.f_min <= c.f_max, "lmt {lmt}: {c:?}");
        let c2 = m.compliant_bounds(lmt, FiberVelocity::Zero, 0.7);
        assert_close!(c2.f_max, 0.7 * c.f_max, 1e-9);
        assert_close!(c2.f_min, 0.7 * c.f_min, 1e-9);
        // Lengthening fibers pull harder than static ones, shortening ones less.
        let e0 = m.equilibrium(1.0, lmt, FiberVelocity::Zero, 1.0);
        let up = m.equilibrium(1.0, lmt, FiberVelocity::Given(0.05), 1.0);
        let down = m.equilibrium(1.0, lmt, FiberVelocity::Given(-0.05), 1.0);
        assert!(down.tendon_force <= e0.tendon_force && e0.tendon_force <= up.tendon_force);
        // With the previous fiber length equal to the static solution, the finite difference
        // sees (almost) no motion.
        let fd = m.equilibrium(
            1.0,
            lmt,
            FiberVelocity::FiniteDifference {
                prev_length: e0.fiber_length,
                dt: 0.01,
            },
            1.0,
        );
        assert_close!(fd.tendon_force, e0.tendon_force, 1e-9);
        // Recovering the fiber length from the tendon force (Komura's update of l_prev).
        if e0.tendon_force > 1e-6 {
            assert_close!(
                m.fiber_length_from_tendon_force(lmt, e0.tendon_force, 1.0),
                e0.fiber_length,
                1e-9
            );
        }
    }
}

#[test]
fn never_nan() {
    let p = gait_params();
    let m = Thelen::new(&p);
    let lens = [
        -1.0,
        0.0,
        1e-9,
        0.05,
        0.078,
        0.1,
        0.13,
        0.2,
        1.0,
        10.0,
        f64::INFINITY,
    ];
    for &lmt in &lens {
        for vel in [
            FiberVelocity::Zero,
            FiberVelocity::Given(-100.0),
            FiberVelocity::Given(100.0),
            FiberVelocity::FiniteDifference {
                prev_length: 0.0,
                dt: 1e-6,
            },
            FiberVelocity::FiniteDifference {
                prev_length: 1.0,
                dt: 1e-3,
            },
            FiberVelocity::StiffnessSplit(-100.0),
            FiberVelocity::StiffnessSplit(100.0),
            FiberVelocity::StiffnessSplit(f64::NAN),
        ] {
            for a in [0.0, 0.01, 1.0, 2.0] {
                let e = m.equilibrium(a, lmt, vel, 1.0);
                assert!(
                    e.tendon_force.is_finite() && e.fiber_length.is_finite(),
                    "{lmt} {vel:?} {a}: {e:?}"
                );
                assert!(e.tendon_force >= 0.0);
                if !lmt.is_finite() {
                    assert_eq!(e.status, EquilibriumStatus::InvalidInput);
                }
            }
        }
        for v in [-100.0, 0.0, 100.0] {
            let b = m.rigid_bounds(lmt, v, 1.0);
            assert!(
                b.f_min.is_finite() && b.f_max.is_finite() && b.f_max >= 0.0,
                "{lmt} {v}"
            );
        }
    }
}

// ------------------------------------------------------------------ OpenSim probes

const PROBE_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/muscle_data");

fn read_csv(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(format!("{PROBE_DIR}/{name}")).unwrap();
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (head, rows)
}

fn probe_muscles() -> HashMap<String, Thelen> {
    let (head, rows) = read_csv("muscle_probe_params.csv");
    let col = |r: &Vec<String>, n: &str| -> f64 {
        r[head.iter().position(|h| h == n).unwrap()]
            .parse()
            .unwrap()
    };
    rows.iter()
        .map(|r| {
            let p = ThelenParams {
                max_isometric_force: col(r, "max_isometric_force"),
                optimal_fiber_length: col(r, "optimal_fiber_length"),
                tendon_slack_length: col(r, "tendon_slack_length"),
                pennation_angle_at_optimal: col(r, "pennation_angle_at_optimal"),
                max_contraction_velocity: col(r, "max_contraction_velocity"),
                fmax_tendon_strain: col(r, "FmaxTendonStrain"),
                fmax_muscle_strain: col(r, "FmaxMuscleStrain"),
                kshape_active: col(r, "KshapeActive"),
                kshape_passive: col(r, "KshapePassive"),
                af: col(r, "Af"),
                flen: col(r, "Flen"),
                activation_time_constant: 0.015,
                deactivation_time_constant: 0.05,
                minimum_activation: 0.01,
            };
            (r[0].clone(), Thelen::new(&p))
        })
        .collect()
}

#[test]
fn matches_opensim_probes() {
    let muscles = probe_muscles();
    let (head, rows) = read_csv("muscle_probe.csv");
    let idx = |n: &str| head.iter().position(|h| h == n).unwrap();
    let num = |r: &Vec<String>, n: &str| -> f64 { r[idx(n)].parse().unwrap() };
    let mut counts: HashMap<&str, usize> = HashMap::new();
    let mut worst: HashMap<&str, f64> = HashMap::new();
    for r in &rows {
        let m = &muscles[&r[1]];
        let fiso = m.max_isometric_force;
        let kind = r[0].as_str();
        let mut check = |ours: f64, theirs: f64, abs_tol: f64, what: &str| {
            let e = (ours - theirs).abs();
            let w = worst.entry(kind).or_insert(0.0);
            *w = w.max(e / abs_tol);
            assert!(
                e <= abs_tol,
                "{kind} {what} {r:?}: ours {ours:.12e}, OpenSim {theirs:.12e}"
            );
        };
        match kind {
            "active" => {
                // OpenSim inverts f-v by Newton to 1e-6 in normalised velocity.
                let f =
                    m.active_fiber_force_along_tendon(num(r, "a"), num(r, "lce"), num(r, "vce"));
                check(f, num(r, "out1"), 1e-5 * fiso, "force");
            }
            "rigid" => {
                let f = m.rigid_max_active_force(num(r, "lmt"), num(r, "vmt"));
                check(f, num(r, "out1"), 1e-5 * fiso, "force");
            }
            "state" => {
                let (lmt, lce) = (num(r, "lmt"), num(r, "lce"));
                let ofl = m.optimal_fiber_length;
                let alpha = m.pennation.angle(lce);
                let tl = lmt - lce * alpha.cos();
                let fpe = m.passive.force(lce / ofl);
                let fse = m.tendon.force(tl / m.tendon_slack_length);
                check(fiso * fpe, num(r, "out1"), 1e-9 * fiso, "passive");
                check(fiso * fse, num(r, "out2"), 1e-9 * fiso, "tendon");
                check(alpha, num(r, "out3"), 1e-12, "pennation");
                check(tl, num(r, "out4"), 1e-12, "tendon length");
            }
            "equil" => {
                let e = m.equilibrium(num(r, "a"), num(r, "lmt"), FiberVelocity::Zero, 1.0);
                // OpenSim stops at a force error of 1e-8 F_iso.
                check(e.tendon_force, num(r, "out2"), 2e-8 * fiso, "tendon force");
                check(
                    e.fiber_length,
                    num(r, "out1"),
                    1e-6 * m.optimal_fiber_length,
                    "fiber length",
                );
            }
            _ => panic!("unknown row kind {kind}"),
        }
        *counts.entry(kind).or_insert(0) += 1;
    }
    eprintln!("probe rows {counts:?}; worst error / tolerance {worst:?}");
    for k in ["active", "rigid", "state", "equil"] {
        assert!(counts.get(k).copied().unwrap_or(0) > 10, "too few {k} rows");
    }
}
