//! Stepping allocates nothing: fmi2SetReal, fmi2DoStep and fmi2GetReal in a loop, counted by
//! a global allocator (per thread, so other tests' threads do not count).
use crate::support::fmi_support;

use crate::support::alloc_counter;
use alloc_counter::allocations;
use fmi_support::*;

#[test]
fn stepping_allocates_nothing() {
    for d in [0, 1] {
        let f = Fmu::new("alloc");
        assert_eq!(f.set_integer(&[vr("derivatives")], &[d]), OK);
        f.init(0.0);
        let outs = output_vrs();
        let mut values = vec![0.0; outs.len()];
        let steps: Vec<_> = (0..20)
            .map(|k| (k as f64 * 0.01, inputs_at(k as f64 * 0.01)))
            .collect();
        let before = allocations();
        for (t, (vrs, vals)) in &steps {
            assert_eq!(f.set_real(vrs, vals), OK);
            assert_eq!(f.do_step(*t, 0.01), OK);
            let s = unsafe {
                myofmu::fmi::exports::fmi2GetReal(
                    f.c,
                    outs.as_ptr(),
                    outs.len(),
                    values.as_mut_ptr(),
                )
            };
            assert_eq!(s, OK);
        }
        let n = allocations() - before;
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
            let s = unsafe {
                myofmu::fmi::exports::fmi2GetReal(
                    f.c,
                    outs.as_ptr(),
                    outs.len(),
                    values.as_mut_ptr(),
                )
            };
            assert_eq!(s, OK);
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
