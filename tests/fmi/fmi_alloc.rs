//! Stepping allocates nothing: fmi2SetReal, fmi2DoStep and fmi2GetReal in a loop, counted by
//! a global allocator (per thread, so other tests' threads do not count).
use crate::support::fmi_support;

use crate::support::alloc_counter;
use alloc_counter::allocations;
use fmi_support::*;

/// fmi2GetReal of `outs` into `values` (preallocated), through the C entry point.
fn read_outputs(f: &Fmu, outs: &[u32], values: &mut [f64]) {
    let s = unsafe {
        myofmu::fmu::exports::fmi2GetReal(f.c, outs.as_ptr(), outs.len(), values.as_mut_ptr())
    };
    assert_eq!(s, OK);
}

/// Allocations over 20 steps of the moving inputs of `inputs_at` (set, step, read every Real
/// output), the inputs prepared before counting.
fn allocations_in_20_steps(f: &Fmu) -> usize {
    let outs = output_vrs();
    let mut values = vec![0.0; outs.len()];
    let steps: Vec<_> = (0..20)
        .map(|k| (k as f64 * 0.01, inputs_at(k as f64 * 0.01)))
        .collect();
    let before = allocations();
    for (t, (vrs, vals)) in &steps {
        assert_eq!(f.set_real(vrs, vals), OK);
        assert_eq!(f.do_step(*t, 0.01), OK);
        read_outputs(f, &outs, &mut values);
    }
    allocations() - before
}

#[test]
fn stepping_allocates_nothing() {
    for d in [0, 1] {
        let f = Fmu::new("alloc");
        assert_eq!(f.set_integer(&[vr("derivatives")], &[d]), OK);
        f.init(0.0);
        let n = allocations_in_20_steps(&f);
        assert_eq!(n, 0, "derivatives = {d}: {n} allocations in 20 steps");
    }
}

#[test]
fn stepping_with_fatigue_and_capacity_allocates_nothing() {
    for (model, mode) in [(1, 0), (2, 1)] {
        let f = Fmu::new("alloc-fatigue");
        assert_eq!(
            f.set_integer(
                &[vr("fatigue_model"), vr("exertion"), vr("capacity_mode")],
                &[model, 1, mode]
            ),
            OK
        );
        f.init(0.0);
        let outs = output_vrs();
        let mut values = vec![0.0; outs.len()];
        let exert = [vr("task.exertion.hip_flexion_r")];
        let before = allocations();
        for k in 0..20 {
            assert_eq!(f.set_real(&exert, &[1.0]), OK);
            assert_eq!(f.do_step(k as f64 * 0.1, 0.1), OK, "{:?}", f.messages());
            read_outputs(&f, &outs, &mut values);
        }
        let n = allocations() - before;
        assert_eq!(
            n, 0,
            "fatigue_model {model}, capacity_mode {mode}: {n} allocations"
        );
        // The hold did tire the hip flexors (the loop did real work).
        assert!(f.real("muscle.iliacus_r.fatigue") < 0.99);
    }
}

static DELIVERED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// A logger that only counts (the capturing one of fmi_support allocates).
unsafe extern "C" fn count_message(
    _env: fmi_sys::fmi2::fmi2ComponentEnvironment,
    _instance: fmi_sys::fmi2::fmi2String,
    _status: fmi_sys::fmi2::fmi2Status,
    _category: fmi_sys::fmi2::fmi2String,
    message: fmi_sys::fmi2::fmi2String,
) {
    assert!(!message.is_null());
    DELIVERED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

/// Steps that warn (entering and leaving infeasibility), with every call logged, allocate
/// nothing: messages are formatted into the instance's buffer, and only when delivered.
#[test]
fn warning_and_logged_steps_allocate_nothing() {
    use fmi_sys::fmi2::*;
    use myofmu::fmu::exports::*;
    let logger = crate::support::variadic_logger::variadic(count_message);
    let cb = callbacks_with(logger);
    let name = std::ffi::CString::new("alloc-warn").unwrap();
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid().as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    let knee = vr("qdd.knee_angle_r");
    let outs = output_vrs();
    let mut values = vec![0.0; outs.len()];
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        // One long message first, so the buffer has reached its size.
        assert_eq!(fmi2SetReal(c, &knee, 1, &5e4), OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), WARNING);
        let before = allocations();
        let delivered = DELIVERED.load(std::sync::atomic::Ordering::Relaxed);
        let mut warned = 0;
        for k in 1..21 {
            let qdd = if k % 2 == 0 { 5e4 } else { 0.0 };
            assert_eq!(fmi2SetReal(c, &knee, 1, &qdd), OK);
            if fmi2DoStep(c, k as f64 * 0.01, 0.01, 1) == WARNING {
                warned += 1;
            }
            assert_eq!(
                fmi2GetReal(c, outs.as_ptr(), outs.len(), values.as_mut_ptr()),
                OK
            );
        }
        let n = allocations() - before;
        let logged = DELIVERED.load(std::sync::atomic::Ordering::Relaxed) - delivered;
        fmi2FreeInstance(c);
        assert_eq!(warned, 10, "every other step enters infeasibility");
        assert!(
            logged >= 60 + 10,
            "{logged} messages (3 calls a step, logCalls on, and the warnings)"
        );
        assert_eq!(n, 0, "{n} allocations in 20 steps that warned or logged");
    }
}

/// Every configuration steps without allocating: criteria 1-6 x rigid and compliant tendon x
/// both capacity modes, with the estimated derivatives in half of them.
#[test]
fn every_configuration_steps_without_allocating() {
    let outs = output_vrs();
    let mut values = vec![0.0; outs.len()];
    for criterion in [1, 2, 3, 4, 5, 6] {
        for tendon in [0, 1] {
            for mode in [0, 1] {
                let f = Fmu::new("alloc-config");
                let d = (criterion + tendon + mode) % 2;
                assert_eq!(
                    f.set_integer(
                        &[
                            vr("criterion"),
                            vr("tendon"),
                            vr("capacity_mode"),
                            vr("derivatives")
                        ],
                        &[criterion, tendon, mode, d]
                    ),
                    OK
                );
                f.init(0.0);
                let steps: Vec<_> = (0..12)
                    .map(|k| (k as f64 * 0.01, inputs_at(k as f64 * 0.01)))
                    .collect();
                // The first step sizes what grows once (warm starts, bases).
                let (vrs, vals) = &steps[0].1;
                assert_eq!(f.set_real(vrs, vals), OK);
                // A capacity LP without solution warns (and allocates nothing for it).
                let stepped = |s| s == OK || s == WARNING;
                assert!(stepped(f.do_step(0.0, 0.01)), "{:?}", f.messages().last());
                let n = allocations_in_steps(&f, &steps[1..], &outs, &mut values);
                assert_eq!(
                    n, 0,
                    "criterion {criterion}, tendon {tendon}, capacity_mode {mode}, derivatives {d}: {n} allocations in 11 steps"
                );
            }
        }
    }
}

/// Model data loaded through the `model` parameter allocate at fmi2ExitInitializationMode
/// only, as the built-in data do.
#[test]
fn a_loaded_model_steps_without_allocating() {
    let f = Fmu::new("alloc-model");
    let path = std::ffi::CString::new(
        crate::support::common::data("subject01_r.json")
            .display()
            .to_string(),
    )
    .unwrap();
    let p = path.as_ptr();
    assert_eq!(
        unsafe { myofmu::fmu::exports::fmi2SetString(f.c, &vr("model"), 1, &p) },
        OK
    );
    f.init(0.0);
    let n = allocations_in_20_steps(&f);
    assert_eq!(n, 0, "{n} allocations in 20 steps");
}

/// A step's time and its inputs (value references, values).
type Step = (f64, (Vec<u32>, Vec<f64>));

/// The allocations of `steps`, each set, stepped by 0.01 s (fmi2OK or fmi2Warning) and every
/// output read.
fn allocations_in_steps(f: &Fmu, steps: &[Step], outs: &[u32], values: &mut [f64]) -> usize {
    let stepped = |s| s == OK || s == WARNING;
    let before = allocations();
    for (t, (vrs, vals)) in steps {
        assert_eq!(f.set_real(vrs, vals), OK);
        assert!(stepped(f.do_step(*t, 0.01)), "{:?}", f.messages().last());
        read_outputs(f, outs, values);
    }
    allocations() - before
}

/// The foot force chosen on a pad (`foot_load` 1 under every criterion, and 2), friction
/// binding (the exact cone's disk in the kernel, its generators in the min-max level and the
/// pad LP): fmi2DoStep allocates nothing either.
#[test]
fn pad_steps_in_the_cone_allocate_nothing() {
    let outs = output_vrs();
    let mut values = vec![0.0; outs.len()];
    for (foot_load, criterion) in [(1, 1), (1, 2), (1, 3), (1, 4), (1, 5), (1, 6), (2, 2)] {
        let f = Fmu::new("alloc-pad");
        assert_eq!(
            f.set_integer(&[vr("foot_load"), vr("criterion")], &[foot_load, criterion]),
            OK
        );
        f.init(0.0);
        let a = (-15.0f64).to_radians();
        let pad = |t: f64| {
            let (mut vrs, mut vals) = inputs_at(t);
            for (name, v) in [
                ("pad.normal.x", a.cos()),
                ("pad.normal.y", a.sin()),
                ("pad.normal.z", 0.0),
                ("pad.normal_force", 50.0 + 1e3 * t),
                ("pad.friction", 0.3),
            ] {
                vrs.push(vr(name));
                vals.push(v);
            }
            (vrs, vals)
        };
        let stepped = |s| s == OK || s == WARNING;
        let (vrs, vals) = pad(0.0);
        assert_eq!(f.set_real(&vrs, &vals), OK);
        assert!(stepped(f.do_step(0.0, 0.01)), "{:?}", f.messages().last());
        let steps: Vec<_> = (1..12)
            .map(|k| (k as f64 * 0.01, pad(k as f64 * 0.01)))
            .collect();
        let n = allocations_in_steps(&f, &steps, &outs, &mut values);
        assert_eq!(
            n, 0,
            "foot_load {foot_load}, criterion {criterion}: {n} allocations"
        );
    }
}
