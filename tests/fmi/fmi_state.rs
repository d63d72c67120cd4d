//! FMU state: get/set and serialize/deserialize round trips give bit-identical outputs over
//! the following steps.
use crate::support::fmi_support;

use fmi_support::*;
use fmi_sys::fmi2::fmi2FMUstate;
use myofmu::fmu::exports::*;

const H: f64 = 0.01;

/// Outputs over steps k0..k1 of the trial inputs.
fn run(f: &Fmu, k0: usize, k1: usize) -> Vec<Vec<u64>> {
    (k0..k1)
        .map(|k| bits(&f.step_with_inputs(k as f64 * H, H)))
        .collect()
}

fn new_fmu(name: &str, derivatives: i32) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(f.set_integer(&[vr("derivatives")], &[derivatives]), OK);
    f.init(0.0);
    f
}

#[test]
fn get_and_set_fmu_state_replays_bit_identically() {
    for d in [0, 1] {
        let f = new_fmu("get_set", d);
        run(&f, 0, 5);
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK) };
        let first = run(&f, 5, 12);
        unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
        let again = run(&f, 5, 12);
        assert_eq!(first, again, "derivatives = {d}");
        // Saving into an existing state overwrites it.
        unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK) };
        let later = run(&f, 12, 15);
        unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
        assert_eq!(run(&f, 12, 15), later);
        unsafe { assert_eq!(fmi2FreeFMUstate(f.c, &mut s), OK) };
        assert!(s.is_null());
    }
}

#[test]
fn serialized_state_restores_in_another_instance_bit_identically() {
    // derivatives = 1, so the q history must travel with the state: the second instance has a
    // different history of its own, which would show in the outputs otherwise.
    let a = new_fmu("ser_a", 1);
    run(&a, 0, 6);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    let bytes = unsafe {
        assert_eq!(fmi2GetFMUstate(a.c, &mut s), OK);
        assert_eq!(fmi2SerializedFMUstateSize(a.c, s, &mut size), OK);
        let mut buf = vec![0 as std::ffi::c_char; size];
        assert_eq!(fmi2SerializeFMUstate(a.c, s, buf.as_mut_ptr(), size), OK);
        assert_eq!(
            fmi2SerializeFMUstate(a.c, s, buf.as_mut_ptr(), size - 1),
            ERROR
        );
        assert_eq!(fmi2FreeFMUstate(a.c, &mut s), OK);
        buf
    };
    let expected = run(&a, 6, 14);

    let b = new_fmu("ser_b", 1);
    for k in 0..4 {
        // A different movement, so that b's own history differs from a's.
        let (v, x) = inputs_at(k as f64 * H + 0.37);
        assert_eq!(b.set_real(&v, &x), OK);
        assert_eq!(b.do_step(k as f64 * H, H), OK);
    }
    let mut t: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), size, &mut t),
            OK
        );
        assert_eq!(fmi2SetFMUstate(b.c, t), OK);
        // Deserializing into an existing state reuses it.
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), size, &mut t),
            OK
        );
    }
    assert_eq!(run(&b, 6, 14), expected);
    unsafe { fmi2FreeFMUstate(b.c, &mut t) };
}

#[test]
fn corrupt_serialized_states_are_refused() {
    let f = new_fmu("corrupt", 0);
    run(&f, 0, 2);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    let mut buf = unsafe {
        fmi2GetFMUstate(f.c, &mut s);
        fmi2SerializedFMUstateSize(f.c, s, &mut size);
        let mut buf = vec![0 as std::ffi::c_char; size];
        fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr(), size);
        fmi2FreeFMUstate(f.c, &mut s);
        buf
    };
    let mut t: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), size - 1, &mut t),
            ERROR
        );
        buf[0] ^= 1;
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), size, &mut t),
            ERROR
        );
        buf[0] ^= 1;
        // The GUID inside.
        buf[20] ^= 1;
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), size, &mut t),
            ERROR
        );
        buf[20] ^= 1;
        // Any other bit: the machine state (bytes 12-15: Terminated instead of StepComplete
        // would restore an instance into a state it was not in), the payload, the checksum.
        for byte in [12, 13, size / 2, size - 10, size - 1] {
            for bit in [0, 2, 7] {
                buf[byte] ^= 1 << bit;
                assert_eq!(
                    fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), size, &mut t),
                    ERROR,
                    "byte {byte} bit {bit}"
                );
                buf[byte] ^= 1 << bit;
            }
        }
        assert_eq!(fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), size, &mut t), OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut t), OK);
        assert_eq!(fmi2SetFMUstate(f.c, std::ptr::null_mut()), ERROR);
    }
    let m = f.messages();
    assert!(m.iter().any(|m| m.text.contains("truncated")), "{m:?}");
    assert!(m.iter().any(|m| m.text.contains("magic")), "{m:?}");
    assert!(m.iter().any(|m| m.text.contains("GUID")), "{m:?}");
    assert!(m.iter().any(|m| m.text.contains("checksum")), "{m:?}");
}

#[test]
fn restoring_a_state_recovers_from_an_error() {
    let f = new_fmu("recover", 0);
    run(&f, 0, 3);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { fmi2GetFMUstate(f.c, &mut s) };
    let expected = run(&f, 3, 6);
    // A step from the wrong time puts the instance into the Error state...
    assert_eq!(f.do_step(42.0, H), ERROR);
    assert_eq!(f.do_step(0.06, H), ERROR);
    // ...and restoring the state taken while stepping resumes from there.
    unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
    assert_eq!(run(&f, 3, 6), expected);
    unsafe { fmi2FreeFMUstate(f.c, &mut s) };
}

/// Every criterion (criterion 4's simplex basis included) and both tendons: a state taken
/// from one instance, serialized and set into another that has run another motion (so its
/// warm starts differ), replays the first instance's next 30 steps bit for bit.
#[test]
fn every_criterion_replays_from_a_state_in_another_instance() {
    let setup = |name: &str, criterion: i32, tendon: i32| {
        let f = Fmu::new(name);
        assert_eq!(
            f.set_integer(&[vr("criterion"), vr("tendon")], &[criterion, tendon]),
            OK
        );
        f.init(0.0);
        f
    };
    for criterion in 1..=6 {
        for tendon in [0, 1] {
            let a = setup("replay_a", criterion, tendon);
            run(&a, 0, 8);
            let bytes = unsafe {
                let mut s: fmi2FMUstate = std::ptr::null_mut();
                let mut size = 0usize;
                assert_eq!(fmi2GetFMUstate(a.c, &mut s), OK);
                assert_eq!(fmi2SerializedFMUstateSize(a.c, s, &mut size), OK);
                let mut buf = vec![0 as std::ffi::c_char; size];
                assert_eq!(fmi2SerializeFMUstate(a.c, s, buf.as_mut_ptr(), size), OK);
                assert_eq!(fmi2FreeFMUstate(a.c, &mut s), OK);
                buf
            };
            let expected = run(&a, 8, 38);
            let b = setup("replay_b", criterion, tendon);
            for k in 0..6 {
                let (v, x) = inputs_at(k as f64 * H + 0.53);
                assert_eq!(b.set_real(&v, &x), OK);
                assert_eq!(b.do_step(k as f64 * H, H), OK);
            }
            unsafe {
                let mut t: fmi2FMUstate = std::ptr::null_mut();
                assert_eq!(
                    fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), bytes.len(), &mut t),
                    OK
                );
                assert_eq!(fmi2SetFMUstate(b.c, t), OK);
                assert_eq!(fmi2FreeFMUstate(b.c, &mut t), OK);
            }
            let got = run(&b, 8, 38);
            let first = got
                .iter()
                .zip(&expected)
                .enumerate()
                .find_map(|(k, (g, e))| g.iter().zip(e).position(|(x, y)| x != y).map(|i| (k, i)));
            assert_eq!(
                first, None,
                "criterion {criterion}, tendon {tendon}: first difference (step, output)"
            );
        }
    }
}
