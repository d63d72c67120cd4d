//! The forward mode through the C ABI (`dynamics = 1`, issue 32 point 3): the FMU's run is
//! the library's integration of the same state; the inverse dynamics of its own outputs
//! returns its muscles' generalized forces; communication steps of 1, 10 and 100 ms agree;
//! FMU states replay bit for bit (get/set and serialized); stepping allocates nothing; the
//! coordinate-limit force keeps a hanging leg near its ranges; fatigue runs on the simulated
//! activations; what the mode cannot do is refused by name.
use crate::support::alloc_counter::allocations;
use crate::support::fmi_support::*;
use myofmu::fmu::interface::Role;
use myofmu::forward::{initial_state, ForwardLegWorkspace, Inputs, LegOde, MuscleDriven};
use myofmu::model::{Model, PELVIS_DOF};
use myofmu::muscle::TendonModel;
use myofmu::solver::{DormandPrince, OdeSettings, OdeStatus};

fn leg_names() -> Vec<String> {
    spec().coordinates[PELVIS_DOF..]
        .iter()
        .map(|c| c.name.clone())
        .collect()
}

/// The mid-range posture at rest (the q, qd inputs of the leg), the pelvis at its defaults.
fn mid_range() -> Vec<f64> {
    spec().coordinates[PELVIS_DOF..]
        .iter()
        .map(|c| 0.5 * (c.range[0] + c.range[1]))
        .collect()
}

/// An instance in the forward mode with `tendon`, every excitation `u`, the leg at mid-range.
fn forward_fmu(name: &str, tendon: i32, u: f64) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(
        f.set_integer(&[vr("dynamics"), vr("tendon")], &[1, tendon]),
        OK
    );
    for (c, q) in leg_names().iter().zip(mid_range()) {
        f.set(&format!("q.{c}"), q);
    }
    for m in &spec().muscles {
        f.set(&format!("excitation.{m}"), u);
    }
    f
}

fn leg_state(f: &Fmu) -> (Vec<f64>, Vec<f64>) {
    let names = leg_names();
    let q = names
        .iter()
        .map(|c| f.real(&format!("leg.q.{c}")))
        .collect();
    let qd = names
        .iter()
        .map(|c| f.real(&format!("leg.qd.{c}")))
        .collect();
    (q, qd)
}

/// The same run by the library: the built-in model, its state started as the FMU starts it,
/// one integrator carried over the steps at the default tolerance.
fn library_run(tendon: TendonModel, u: f64, h: f64, steps: usize) -> Vec<f64> {
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let muscles = model.thelen_models().to_vec();
    let sys = MuscleDriven::new(&model, &muscles, tendon);
    let pelvis = std::array::from_fn(|k| model.coordinates[k].default_value);
    let inputs = Inputs::constant(&model, u, pelvis);
    let mut fws = ForwardLegWorkspace::new(&model);
    let n = sys.layout().len();
    let mut x = vec![0.0; n];
    let q = mid_range();
    initial_state(
        &sys,
        &mut fws,
        &inputs,
        0.0,
        &q,
        &vec![0.0; q.len()],
        &mut x,
    );
    let mut ode = DormandPrince::new(n, OdeSettings::default()).unwrap();
    for k in 0..steps {
        let mut f = LegOde {
            sys,
            fws: &mut fws,
            inputs: &inputs,
            evaluations: 0,
        };
        let t0 = k as f64 * h;
        assert_eq!(ode.integrate(&mut f, t0, t0 + h, &mut x), OdeStatus::Solved);
    }
    x
}

#[test]
fn the_fmu_integrates_as_the_library_does() {
    for (tendon, model) in [(0, TendonModel::Rigid), (1, TendonModel::Compliant)] {
        let f = forward_fmu("fwd_lib", tendon, 0.2);
        f.init(0.0);
        let h = 0.01;
        for k in 0..10 {
            assert_eq!(f.do_step(k as f64 * h, h), OK, "{:?}", f.messages());
        }
        let x = library_run(model, 0.2, h, 10);
        let (q, qd) = leg_state(&f);
        let nl = q.len();
        assert_eq!(bits(&q), bits(&x[..nl]), "tendon {tendon}: q");
        assert_eq!(bits(&qd), bits(&x[nl..2 * nl]), "tendon {tendon}: qd");
        for (i, m) in spec().muscles.iter().enumerate() {
            let a = f.real(&format!("muscle.{m}.activation"));
            assert_eq!(a.to_bits(), x[2 * nl + i].to_bits(), "{m} activation");
            if tendon == 1 {
                let l = f.real(&format!("muscle.{m}.fiber_length"));
                assert_eq!(l.to_bits(), x[2 * nl + spec().muscles.len() + i].to_bits());
            }
        }
        // It moved: the leg falls from rest.
        let moved = q
            .iter()
            .zip(mid_range())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(moved > 1e-3, "tendon {tendon}: moved {moved} rad in 0.1 s");
    }
}

/// The inverse dynamics the FMU reports at its own simulated state (`tau.*`: the state's q,
/// qd and forward-dynamics qdd) is what its muscles and limit forces apply,
/// `Σ r F + reserve`, from the outputs alone.
#[test]
fn inverse_dynamics_of_the_simulated_state_returns_the_muscle_forces() {
    for tendon in [0, 1] {
        let f = forward_fmu("fwd_id", tendon, 0.3);
        f.set("limit_force.stiffness", 500.0);
        f.set("foot.force.y", 150.0);
        f.set("foot.point.x", 0.3);
        f.init(0.0);
        let mut worst: f64 = 0.0;
        for k in 0..20 {
            assert_eq!(f.do_step(k as f64 * 0.01, 0.01), OK);
            for c in leg_names() {
                let tau = f.real(&format!("tau.{c}"));
                let mut sum = f.real(&format!("reserve.{c}"));
                let mut scale = tau.abs() + sum.abs();
                for m in &spec().muscles {
                    let t = f.real(&format!("muscle.{m}.force"))
                        * f.real(&format!("muscle.{m}.moment_arm.{c}"));
                    sum += t;
                    scale += t.abs();
                }
                worst = worst.max((tau - sum).abs() / scale.max(1.0));
            }
        }
        assert!(
            worst < 1e-9,
            "tendon {tendon}: |ID - Σ r F| / scale = {worst:e}"
        );
    }
}

/// End state after 0.2 s of constant excitations for communication steps of 1, 10 and
/// 100 ms: the largest differences from the 1 ms run (q, qd).
fn step_size_differences(tendon: i32, tolerance: f64) -> Vec<(f64, f64)> {
    let mut ends = Vec::new();
    for h in [0.001f64, 0.01, 0.1] {
        let f = forward_fmu("fwd_h", tendon, 0.05);
        f.set("forward_tolerance", tolerance);
        f.init(0.0);
        for k in 0..(0.2 / h).round() as usize {
            assert_eq!(f.do_step(k as f64 * h, h), OK);
        }
        ends.push(leg_state(&f));
    }
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    ends[1..]
        .iter()
        .map(|(q, qd)| (max_diff(q, &ends[0].0), max_diff(qd, &ends[0].1)))
        .collect()
}

/// A communication step's size changes the result by the integrator's error only: within the
/// accuracy asked of the forward mode at the default tolerance, and a hundredth of the
/// tolerance shrinks the differences at least five times (they are integration error, not a
/// dependence on the master's grid).
#[test]
fn communication_step_size_changes_only_the_integration_error() {
    for tendon in [0, 1] {
        let loose = step_size_differences(tendon, 1e-9);
        let tight = step_size_differences(tendon, 1e-11);
        for (h, ((dq, dqd), (tq, tqd))) in ["10", "100"].iter().zip(loose.iter().zip(&tight)) {
            eprintln!(
                "tendon {tendon}: {h} ms vs 1 ms: q {dq:.2e} rad, qd {dqd:.2e} rad/s at 1e-9; q {tq:.2e}, qd {tqd:.2e} at 1e-11"
            );
            assert!(
                *dq < 1e-6 && *dqd < 1e-4,
                "tendon {tendon}, {h} ms: q {dq:e}, qd {dqd:e}"
            );
            // A hundredth of the tolerance: at least 5 times smaller differences.
            assert!(
                tqd * 5.0 < *dqd && tq * 5.0 < *dq,
                "tendon {tendon}, {h} ms: q {tq:e}, qd {tqd:e} at 1e-11; q {dq:e}, qd {dqd:e} at 1e-9"
            );
        }
    }
}

fn excitations_at(t: f64) -> (Vec<u32>, Vec<f64>) {
    let mut vrs = Vec::new();
    let mut vals = Vec::new();
    for v in variables() {
        if let Role::Excitation(m) = v.role {
            vrs.push(v.vr);
            vals.push(0.3 + 0.25 * (9.0 * t + m as f64).sin());
        }
    }
    (vrs, vals)
}

fn run(f: &Fmu, k0: usize, k1: usize) -> Vec<Vec<u64>> {
    (k0..k1)
        .map(|k| {
            let t = k as f64 * 0.01;
            let (v, x) = excitations_at(t);
            assert_eq!(f.set_real(&v, &x), OK);
            assert_eq!(f.do_step(t, 0.01), OK, "{:?}", f.messages());
            bits(&f.outputs())
        })
        .collect()
}

#[test]
fn fmu_states_replay_the_simulation_bit_for_bit() {
    for tendon in [0, 1] {
        let a = forward_fmu("fwd_state_a", tendon, 0.1);
        a.init(0.0);
        run(&a, 0, 5);
        let mut s: fmi_sys::fmi2::fmi2FMUstate = std::ptr::null_mut();
        unsafe { assert_eq!(myofmu::fmu::exports::fmi2GetFMUstate(a.c, &mut s), OK) };
        let bytes = serialized_state(&a);
        let first = run(&a, 5, 12);
        unsafe { assert_eq!(myofmu::fmu::exports::fmi2SetFMUstate(a.c, s), OK) };
        assert_eq!(run(&a, 5, 12), first, "tendon {tendon}: rollback");
        unsafe { assert_eq!(myofmu::fmu::exports::fmi2FreeFMUstate(a.c, &mut s), OK) };
        // Another instance that ran something else restores the serialized state.
        let b = forward_fmu("fwd_state_b", tendon, 0.6);
        b.init(0.0);
        run(&b, 0, 3);
        let mut t: fmi_sys::fmi2::fmi2FMUstate = std::ptr::null_mut();
        unsafe {
            assert_eq!(
                myofmu::fmu::exports::fmi2DeSerializeFMUstate(
                    b.c,
                    bytes.as_ptr() as *const _,
                    bytes.len(),
                    &mut t
                ),
                OK
            );
            assert_eq!(myofmu::fmu::exports::fmi2SetFMUstate(b.c, t), OK);
            assert_eq!(myofmu::fmu::exports::fmi2FreeFMUstate(b.c, &mut t), OK);
        }
        assert_eq!(run(&b, 5, 12), first, "tendon {tendon}: serialized");
    }
}

#[test]
fn forward_stepping_allocates_nothing() {
    for tendon in [0, 1] {
        let f = forward_fmu("fwd_alloc", tendon, 0.1);
        f.init(0.0);
        run(&f, 0, 2);
        let outs = output_vrs();
        let mut values = vec![0.0; outs.len()];
        let inputs: Vec<_> = (2..12).map(|k| excitations_at(k as f64 * 0.01)).collect();
        let before = allocations();
        for (k, (v, x)) in inputs.iter().enumerate() {
            let t = (k + 2) as f64 * 0.01;
            assert_eq!(f.set_real(v, x), OK);
            assert_eq!(f.do_step(t, 0.01), OK);
            let s = unsafe {
                myofmu::fmu::exports::fmi2GetReal(
                    f.c,
                    outs.as_ptr(),
                    outs.len(),
                    values.as_mut_ptr(),
                )
            };
            assert_eq!(s, OK);
        }
        let n = allocations() - before;
        assert_eq!(n, 0, "tendon {tendon}: {n} allocations in 10 forward steps");
    }
}

/// Largest excursion beyond the model's ranges (rad) over `t_end` of a relaxed hanging leg.
fn largest_excursion(stiffness: f64, t_end: f64) -> f64 {
    let f = forward_fmu("fwd_limit", 0, 0.01);
    f.set("limit_force.stiffness", stiffness);
    // The capacity LPs at the postures of a fall may have no solution: said, not an error.
    assert_eq!(f.set_integer(&[vr("warning_status")], &[1]), OK);
    f.init(0.0);
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let coords = model.leg_coordinates();
    let mut worst: f64 = 0.0;
    let h = 0.01;
    for k in 0..(t_end / h) as usize {
        assert_eq!(f.do_step(k as f64 * h, h), OK, "{:?}", f.messages());
        let (q, _) = leg_state(&f);
        for (c, q) in coords.iter().zip(q) {
            if !c.locked {
                worst = worst.max(c.range[0] - q).max(q - c.range[1]);
            }
        }
    }
    worst
}

#[test]
fn the_limit_force_holds_a_hanging_leg_near_its_ranges() {
    let free = largest_excursion(0.0, 1.0);
    let held = largest_excursion(1146.0, 1.0);
    eprintln!(
        "beyond the ranges after 1 s hanging: {free:.3} rad free, {held:.4} rad with 20 N.m/deg"
    );
    assert!(
        free > 0.1,
        "without the limit force the leg leaves its ranges: {free}"
    );
    assert!(held < 0.05, "with it, stays within a few degrees: {held}");
}

#[test]
fn fatigue_follows_the_simulated_activations() {
    let f = forward_fmu("fwd_fatigue", 0, 1.0);
    assert_eq!(f.set_integer(&[vr("fatigue_model")], &[2]), OK);
    f.init(0.0);
    let m = &spec().muscles[0];
    let start = f.real(&format!("muscle.{m}.fatigue"));
    for k in 0..50 {
        assert_eq!(f.do_step(k as f64 * 0.01, 0.01), OK, "{:?}", f.messages());
    }
    let a = f.real(&format!("muscle.{m}.activation"));
    let end = f.real(&format!("muscle.{m}.fatigue"));
    assert!(a > 0.99, "excitation 1 activates fully: {a}");
    assert!(
        end < start,
        "{m}: fatigue {start} -> {end} under full activation"
    );
    // The capacity LPs run at the simulated state.
    let c = &leg_names()[3];
    assert!(f.real(&format!("tau_max.{c}")) > 0.0);
}

#[test]
fn what_the_forward_mode_cannot_do_is_refused_by_name() {
    let f = forward_fmu("fwd_refuse", 0, 0.1);
    assert_eq!(f.set_integer(&[vr("foot_load")], &[1]), OK);
    f.setup(0.0);
    let s = unsafe { myofmu::fmu::exports::fmi2ExitInitializationMode(f.c) };
    assert_eq!(s, ERROR);
    let said = f
        .messages()
        .iter()
        .any(|m| m.text.contains("foot_load = 0"));
    assert!(said, "{:?}", f.messages());

    let g = forward_fmu("fwd_nan", 0, 0.1);
    g.init(0.0);
    let name = format!("excitation.{}", spec().muscles[2]);
    assert_eq!(g.set_real(&[vr(&name)], &[f64::NAN]), ERROR);
    assert!(g.messages().iter().any(|m| m.text.contains(&name)));
}

/// A long run through the C ABI: 4 s of a leg held by a floor spring under its foot (the
/// test is the floor: its force from `foot.position` and `foot.velocity` each step, held over
/// the step, so soft enough for the steps: 20 kN/m), moving excitations, the limit force on,
/// communication steps drawn from 1 to 10 ms, and every
/// 40th step a rollback of 5 to 15 steps replayed: every output finite, every replay bit for
/// bit, the leg held near its ranges by the limit force.
#[test]
fn soak_a_leg_on_a_floor_spring_with_rollbacks_and_step_sizes() {
    use myofmu::fmu::exports::{fmi2FreeFMUstate, fmi2GetFMUstate, fmi2SetFMUstate};
    for tendon in [0, 1] {
        let f = forward_fmu("fwd_soak", tendon, 0.05);
        f.set("limit_force.stiffness", 1146.0);
        assert_eq!(f.set_integer(&[vr("warning_status")], &[1]), OK);
        f.init(0.0);
        let floor = f.real("foot.position.y") - 0.002;
        let mut rng = crate::support::testgen::Rng::new(20261225 + tendon as u64);
        let force_vrs = [
            vr("foot.force.y"),
            vr("foot.point.x"),
            vr("foot.point.y"),
            vr("foot.point.z"),
        ];
        // One step: the floor's force for the foot's state now, the excitations of time t.
        let step = |t: f64, h: f64| -> Vec<u64> {
            let (y, vy) = (f.real("foot.position.y"), f.real("foot.velocity.y"));
            let pen = floor - y;
            let n = if pen > 0.0 {
                (2e4 * pen - 300.0 * vy).max(0.0)
            } else {
                0.0
            };
            let p = ["x", "y", "z"].map(|a| f.real(&format!("foot.position.{a}")));
            assert_eq!(f.set_real(&force_vrs, &[n, p[0], p[1], p[2]]), OK);
            let (v, x) = excitations_at(t);
            assert_eq!(f.set_real(&v, &x), OK);
            assert_eq!(
                f.do_step(t, h),
                OK,
                "tendon {tendon} at {t}: {:?}",
                f.messages()
            );
            let out = f.outputs();
            assert!(out.iter().all(|x| x.is_finite()), "tendon {tendon} at {t}");
            bits(&out)
        };
        let mut t = 0.0;
        let mut k = 0;
        let mut worst: f64 = 0.0;
        let coords = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
        let coords = coords.leg_coordinates();
        while t < 4.0 {
            let h = [0.001, 0.002, 0.005, 0.01][rng.below(4)];
            if k % 40 == 39 {
                let n = 5 + rng.below(11);
                let hs: Vec<f64> = (0..n).map(|_| [0.001, 0.005, 0.01][rng.below(3)]).collect();
                let mut s: fmi_sys::fmi2::fmi2FMUstate = std::ptr::null_mut();
                unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK) };
                let mut tt = t;
                let first: Vec<_> = hs
                    .iter()
                    .map(|&h| {
                        let o = step(tt, h);
                        tt += h;
                        o
                    })
                    .collect();
                unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
                let mut tt = t;
                let again: Vec<_> = hs
                    .iter()
                    .map(|&h| {
                        let o = step(tt, h);
                        tt += h;
                        o
                    })
                    .collect();
                assert_eq!(first, again, "tendon {tendon}: replay at {t}");
                unsafe { assert_eq!(fmi2FreeFMUstate(f.c, &mut s), OK) };
                t = tt;
            } else {
                step(t, h);
                t += h;
            }
            k += 1;
            let (q, _) = leg_state(&f);
            for (c, q) in coords.iter().zip(q) {
                if !c.locked {
                    worst = worst.max((c.range[0] - q).max(q - c.range[1]));
                }
            }
        }
        eprintln!(
            "tendon {tendon}: {k} steps to {t:.3} s on the floor spring, at most {worst:.3} rad beyond a range"
        );
        // The limit force holds every coordinate within its transition (2 degrees) or so.
        assert!(worst < 0.1, "tendon {tendon}: {worst} rad beyond a range");
    }
}
