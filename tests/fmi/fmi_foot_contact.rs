//! motion_input = 1 through the FMU: a long run on a moving target at every step size, the
//! posture's outputs equal to a joint-coordinate run of the same posture, one warning per
//! out-of-reach transition, and FMU-state rollbacks that replay bit for bit.
use crate::support::{contact_target, fmi_support};

use contact_target::{names, posture, Target, POINT};
use fmi_support::*;
use fmi_sys::fmi2::fmi2FMUstate;
use myofmu::fmu::exports::*;

fn contact_fmu(name: &str) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(f.set_integer(&[vr("motion_input")], &[1]), OK);
    for (k, a) in ["x", "y", "z"].iter().enumerate() {
        f.set(&format!("task.foot_point.{a}"), POINT[k]);
    }
    f
}

/// Steps of every size over a long run (held still, then moving): the foot is on its target
/// at every step, and a joint-coordinate instance fed the posture the contact instance
/// reports (`leg.q/qd/qdd`) gives the same torques, muscle forces and reactions.
#[test]
fn long_run_on_a_moving_target_matches_the_joint_coordinate_run() {
    let mut tg = Target::new();
    let f = contact_fmu("contact_long");
    let j = Fmu::new("joints_long");
    let (vrs, vals) = tg.inputs(0.0);
    f.setup(0.0);
    assert_eq!(f.set_real(&vrs, &vals), OK);
    f.exit_init();
    j.init(0.0);
    let sizes = [1e-3, 0.01, 0.0025, 0.05, 1e-4, 0.02];
    let compare: Vec<u32> = variables()
        .iter()
        .filter(|v| {
            v.name.starts_with("tau.")
                || v.name.starts_with("reaction.")
                || (v.name.starts_with("muscle.") && v.name.ends_with(".force"))
        })
        .map(|v| v.vr)
        .collect();
    let (mut t, mut k, mut worst_err, mut worst_diff) = (0.0, 0usize, 0.0f64, 0.0f64);
    while k < 600 {
        let h = sizes[k % sizes.len()];
        // The same target for the first 100 steps, then moving.
        let tm = if k < 100 { 0.0 } else { t };
        let (vrs, vals) = tg.inputs(tm);
        assert_eq!(f.set_real(&vrs, &vals), OK);
        assert_eq!(f.do_step(t, h), OK, "{:?}", f.messages());
        assert!(!f.boolean("contact.out_of_reach"));
        worst_err = worst_err.max(f.real("contact.position_error"));
        worst_err = worst_err.max(f.real("contact.pitch_error"));
        if k % 7 == 0 {
            // The same instant through joint coordinates.
            let mut jv = Vec::new();
            let mut jx = Vec::new();
            let q = posture(tm);
            let names = names();
            for (i, c) in names.iter().take(6).enumerate() {
                jv.push(vr(&format!("q.{c}")));
                jx.push(q[i]);
            }
            // The pelvis of `posture` is held still only in its q; its rates in the contact
            // run are the inputs' zeros, as here.
            for c in &names[6..] {
                for pre in ["q", "qd", "qdd"] {
                    jv.push(vr(&format!("{pre}.{c}")));
                    jx.push(f.real(&format!("leg.{pre}.{c}")));
                }
            }
            assert_eq!(j.set_real(&jv, &jx), OK);
            assert_eq!(j.do_step(t, h), OK, "{:?}", j.messages());
            let (_, a) = f.get_real(&compare);
            let (_, b) = j.get_real(&compare);
            for (x, y) in a.iter().zip(&b) {
                worst_diff = worst_diff.max((x - y).abs() / (1.0 + y.abs()));
            }
        } else {
            assert_eq!(j.do_step(t, h), OK);
        }
        t += h;
        k += 1;
    }
    eprintln!("600 steps of sizes {sizes:?}: contact error {worst_err:.1e}, joint-coordinate run differs by {worst_diff:.1e} (relative)");
    assert!(worst_err <= 1e-9, "{worst_err:e}");
    assert!(worst_diff <= 1e-9, "{worst_diff:e}");
}

/// Going out of reach logs one warning and makes that step fmi2Warning; staying out is
/// silent; coming back is silent and fmi2OK.
#[test]
fn out_of_reach_warns_once_per_transition() {
    let mut tg = Target::new();
    let f = contact_fmu("contact_reach");
    let (vrs, vals) = tg.inputs(0.0);
    f.setup(0.0);
    assert_eq!(f.set_real(&vrs, &vals), OK);
    f.exit_init();
    let x = vr("contact.position.x");
    let x0 = vals[vrs.iter().position(|&v| v == x).unwrap()];
    let mut statuses = Vec::new();
    for round in 0..2 {
        for k in 0..30 {
            let far = (10..20).contains(&k);
            assert_eq!(f.set_real(&[x], &[x0 + if far { 1.5 } else { 0.0 }]), OK);
            let t = (round * 30 + k) as f64 * 0.01;
            statuses.push(f.do_step(t, 0.01));
            assert_eq!(
                f.boolean("contact.out_of_reach"),
                far,
                "round {round} step {k}: {} m",
                f.real("contact.position_error")
            );
            assert!(f.outputs().iter().all(|v| v.is_finite()));
        }
    }
    let warnings: Vec<_> = f
        .messages()
        .into_iter()
        .filter(|m| m.text.contains("out of reach"))
        .collect();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings.iter().all(|m| m.status == WARNING));
    for (k, s) in statuses.iter().enumerate() {
        assert_eq!(*s, if k % 30 == 10 { WARNING } else { OK }, "step {k}");
    }
}

/// The solver's warm start is part of the FMU state: a rollback replays bit for bit, across
/// instances through the serialized state too.
#[test]
fn rollbacks_replay_bit_for_bit() {
    let mut tg = Target::new();
    let f = contact_fmu("contact_state");
    let (vrs, vals) = tg.inputs(0.0);
    f.setup(0.0);
    assert_eq!(f.set_real(&vrs, &vals), OK);
    f.exit_init();
    let run = |f: &Fmu, tg: &mut Target, k0: usize, k1: usize| -> Vec<Vec<u64>> {
        (k0..k1)
            .map(|k| {
                let t = k as f64 * 0.01;
                let (vrs, vals) = tg.inputs(t);
                assert_eq!(f.set_real(&vrs, &vals), OK);
                let s = f.do_step(t, 0.01);
                assert!(s == OK || s == WARNING, "{:?}", f.messages());
                bits(&f.outputs())
            })
            .collect()
    };
    run(&f, &mut tg, 0, 5);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK) };
    let first = run(&f, &mut tg, 5, 15);
    for _ in 0..3 {
        unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
        assert_eq!(run(&f, &mut tg, 5, 15), first);
    }
    // Another instance, a different history of its own, given the serialized state.
    let mut size = 0usize;
    let bytes = unsafe {
        assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut size), OK);
        let mut buf = vec![0 as std::ffi::c_char; size];
        assert_eq!(fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr(), size), OK);
        buf
    };
    let g = contact_fmu("contact_state_b");
    g.setup(0.0);
    assert_eq!(g.set_real(&vrs, &vals), OK);
    g.exit_init();
    run(&g, &mut tg, 0, 3);
    let mut s2: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), bytes.len(), &mut s2),
            OK
        );
        assert_eq!(fmi2SetFMUstate(g.c, s2), OK);
    }
    assert_eq!(run(&g, &mut tg, 5, 15), first);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), OK);
        assert_eq!(fmi2FreeFMUstate(g.c, &mut s2), OK);
    }
}

/// Solving the posture allocates nothing (the inputs are built before the count).
#[test]
fn stepping_on_a_contact_target_allocates_nothing() {
    use crate::support::alloc_counter::allocations;
    let mut tg = Target::new();
    let f = contact_fmu("contact_alloc");
    let (vrs, vals) = tg.inputs(0.0);
    f.setup(0.0);
    assert_eq!(f.set_real(&vrs, &vals), OK);
    f.exit_init();
    let steps: Vec<_> = (0..20).map(|k| tg.inputs(k as f64 * 0.01)).collect();
    let outs = output_vrs();
    let mut values = vec![0.0; outs.len()];
    let before = allocations();
    for (k, (vrs, vals)) in steps.iter().enumerate() {
        assert_eq!(f.set_real(vrs, vals), OK);
        assert_eq!(f.do_step(k as f64 * 0.01, 0.01), OK);
        let s = unsafe { fmi2GetReal(f.c, outs.as_ptr(), outs.len(), values.as_mut_ptr()) };
        assert_eq!(s, OK);
    }
    let n = allocations() - before;
    assert_eq!(n, 0, "{n} allocations in 20 steps");
}

/// The whole pedal interface at once: the posture from the contact target, the thigh on the
/// seat, the foot force chosen by the leg on the pad, the sagittal force polygon. The foot
/// presses with the demanded normal force, stepping allocates nothing, and a rollback
/// replays bit for bit.
#[test]
fn contact_seat_and_chosen_foot_force_together() {
    use crate::support::alloc_counter::allocations;
    let mut tg = Target::new();
    let f = contact_fmu("contact_pad");
    assert_eq!(
        f.set_integer(&[vr("foot_load"), vr("capacity_polygon")], &[1, 1]),
        OK
    );
    f.set("seat.max_force", 1000.0);
    let a = (-15.0f64).to_radians();
    let pad = |n: f64| -> (Vec<u32>, Vec<f64>) {
        (
            [
                "pad.normal.x",
                "pad.normal.y",
                "pad.normal.z",
                "pad.normal_force",
            ]
            .map(vr)
            .to_vec(),
            vec![a.cos(), a.sin(), 0.0, n],
        )
    };
    let (vrs, vals) = tg.inputs(0.0);
    f.setup(0.0);
    assert_eq!(f.set_real(&vrs, &vals), OK);
    f.exit_init();
    let steps: Vec<_> = (0..60)
        .map(|k| (tg.inputs(k as f64 * 0.01), pad(50.0 + 2.0 * k as f64)))
        .collect();
    let outs = output_vrs();
    let applied = [
        "foot.applied_force.x",
        "foot.applied_force.y",
        "foot.applied_force.z",
    ]
    .map(vr);
    let mut values = vec![0.0; outs.len()];
    let mut normal = vec![0.0; 60];
    let mut save: fmi2FMUstate = std::ptr::null_mut();
    let mut first = Vec::new();
    let mut n = 0;
    for (k, ((vrs, vals), (pv, px))) in steps.iter().enumerate() {
        if k == 30 {
            unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut save), OK) };
        }
        let before = allocations();
        assert_eq!(f.set_real(vrs, vals), OK);
        assert_eq!(f.set_real(pv, px), OK);
        assert_eq!(f.do_step(k as f64 * 0.01, 0.01), OK, "{:?}", f.messages());
        let s = unsafe { fmi2GetReal(f.c, outs.as_ptr(), outs.len(), values.as_mut_ptr()) };
        assert_eq!(s, OK);
        let mut fv = [0.0; 3];
        let s = unsafe { fmi2GetReal(f.c, applied.as_ptr(), 3, fv.as_mut_ptr()) };
        assert_eq!(s, OK);
        n += allocations() - before;
        normal[k] = fv[0] * a.cos() + fv[1] * a.sin();
        if k >= 30 {
            first.push(bits(&values));
        }
    }
    assert_eq!(n, 0, "{n} allocations in 60 steps");
    for (k, v) in normal.iter().enumerate() {
        assert!((v - (50.0 + 2.0 * k as f64)).abs() < 1e-9, "step {k}: {v}");
    }
    assert!(f.real("seat.normal_force") > 100.0);
    assert!(f.real("foot.polygon.deg300") != 0.0 && f.real("pad.max_normal_force") > 0.0);
    unsafe { assert_eq!(fmi2SetFMUstate(f.c, save), OK) };
    for (k, ((vrs, vals), (pv, px))) in steps.iter().enumerate().skip(30) {
        assert_eq!(f.set_real(vrs, vals), OK);
        assert_eq!(f.set_real(pv, px), OK);
        assert_eq!(f.do_step(k as f64 * 0.01, 0.01), OK);
        assert_eq!(bits(&f.outputs()), first[k - 30], "step {k}");
    }
    unsafe { assert_eq!(fmi2FreeFMUstate(f.c, &mut save), OK) };
}

/// A long run through every new mode at once, as a pedal model drives it: foot contact, the
/// seat, the foot force chosen (both ways: by the criterion and by minimal joint torques), the
/// polygon, and the three-compartment fatigue (a state that moves every step), under criterion
/// 5 and, with the foot force chosen, criterion 4. 2400 steps of
/// five sizes, held still and moving in turns; every 400 steps a span of 60 is run, rolled
/// back with the FMU state and run again, bit for bit; the foot presses the demand and stays
/// on its target, every output is finite, nothing is allocated.
#[test]
fn soak_every_pedal_mode_with_fatigue_and_rollbacks() {
    use crate::support::alloc_counter::allocations;
    let a = (-15.0f64).to_radians();
    let applied = [
        "foot.applied_force.x",
        "foot.applied_force.y",
        "foot.applied_force.z",
    ]
    .map(vr);
    let pad_vrs = [
        "pad.normal.x",
        "pad.normal.y",
        "pad.normal.z",
        "pad.normal_force",
    ]
    .map(vr);
    // Criterion 4 once more: its level's warm start (basis and certificate) is state too.
    for (foot_load, criterion) in [(1, 5), (2, 5), (1, 4)] {
        let mut tg = Target::new();
        let f = contact_fmu(&format!("soak_{foot_load}_{criterion}"));
        assert_eq!(
            f.set_integer(
                &[
                    vr("foot_load"),
                    vr("capacity_polygon"),
                    vr("fatigue_model"),
                    vr("criterion")
                ],
                &[foot_load, 1, 2, criterion]
            ),
            OK
        );
        f.set("seat.max_force", 1000.0);
        f.set("reserve_tolerance", 1e6);
        let (vrs, vals) = tg.inputs(0.0);
        f.setup(0.0);
        assert_eq!(f.set_real(&vrs, &vals), OK);
        f.exit_init();
        let outs = output_vrs();
        let err = vr("contact.position_error");
        let sizes = [1e-4, 1e-3, 2.5e-3, 5e-3, 1e-2];
        // The instants: held still for 100 steps, then moving for 100, in turns.
        let (mut t, mut moving_t) = (0.0f64, 0.0f64);
        let mut plan = Vec::new();
        for k in 0..2400 {
            let h = sizes[(k / 7) % sizes.len()];
            let moving = (k / 100) % 2 == 1;
            plan.push((t, moving_t, h));
            t += h;
            if moving {
                moving_t += h;
            }
        }
        let demand = |k: usize| 60.0 + 40.0 * (k as f64 * 0.01).sin().abs();
        // Made before the run, so the allocation count is the FMU's alone.
        let inputs: Vec<_> = plan.iter().map(|&(_, tm, _)| tg.inputs(tm)).collect();
        let mut values = vec![0.0; outs.len()];
        let step = |k: usize, values: &mut Vec<f64>| -> [f64; 3] {
            let (t, _, h) = plan[k];
            let (vrs, vals) = &inputs[k];
            assert_eq!(f.set_real(vrs, vals), OK);
            assert_eq!(
                f.set_real(&pad_vrs, &[a.cos(), a.sin(), 0.0, demand(k)]),
                OK
            );
            assert_eq!(f.do_step(t, h), OK, "step {k}: {:?}", f.messages());
            let s = unsafe { fmi2GetReal(f.c, outs.as_ptr(), outs.len(), values.as_mut_ptr()) };
            assert_eq!(s, OK);
            let mut fv = [0.0; 3];
            unsafe { assert_eq!(fmi2GetReal(f.c, applied.as_ptr(), 3, fv.as_mut_ptr()), OK) };
            fv
        };
        let mut allocated = 0;
        let mut k = 0;
        while k < plan.len() {
            if k % 400 == 200 && k + 60 <= plan.len() {
                let mut save: fmi2FMUstate = std::ptr::null_mut();
                unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut save), OK) };
                let first: Vec<_> = (k..k + 60)
                    .map(|j| {
                        step(j, &mut values);
                        bits(&values)
                    })
                    .collect();
                unsafe { assert_eq!(fmi2SetFMUstate(f.c, save), OK) };
                for (i, j) in (k..k + 60).enumerate() {
                    step(j, &mut values);
                    assert_eq!(
                        bits(&values),
                        first[i],
                        "foot_load {foot_load} criterion {criterion} step {j}"
                    );
                }
                unsafe { assert_eq!(fmi2FreeFMUstate(f.c, &mut save), OK) };
                k += 60;
                continue;
            }
            let before = allocations();
            let fv = step(k, &mut values);
            allocated += allocations() - before;
            let normal = fv[0] * a.cos() + fv[1] * a.sin();
            assert!(
                (normal - demand(k)).abs() < 1e-9,
                "foot_load {foot_load} step {k}: normal {normal}"
            );
            assert!(values.iter().all(|v| v.is_finite()), "step {k}");
            let mut e = 0.0;
            unsafe { assert_eq!(fmi2GetReal(f.c, &err, 1, &mut e), OK) };
            assert!(
                e < 1e-9,
                "foot_load {foot_load} step {k}: contact error {e}"
            );
            k += 1;
        }
        assert_eq!(
            allocated, 0,
            "foot_load {foot_load}: {allocated} allocations"
        );
        // The three-compartment model tired the muscles over the run.
        assert!(f.real("muscle.soleus_r.fatigue") < 1.0);
    }
}
