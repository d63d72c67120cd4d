//! Inputs, parameters and outputs: refusal of non-finite inputs, the once-only range warning,
//! fmi2Reset, the derivative filter.
use crate::support::fmi_support;

use fmi_support::*;
use myofmu::fmu::exports::*;

#[test]
fn nan_and_infinite_inputs_are_refused_naming_the_variable() {
    let f = Fmu::new("nan");
    f.init(0.0);
    let knee = vr("q.knee_angle_r");
    assert_eq!(f.set_real(&[knee], &[-0.4]), OK);
    for (name, bad) in [
        ("q.knee_angle_r", f64::NAN),
        ("foot.force.y", f64::INFINITY),
        ("qdd.pelvis_ty", f64::NEG_INFINITY),
    ] {
        let n = f.messages().len();
        // With a good value first: a refused call must change nothing.
        assert_eq!(f.set_real(&[knee, vr(name)], &[-0.9, bad]), ERROR);
        let m = &f.messages()[n..];
        assert_eq!(m.len(), 1, "{m:?}");
        assert_eq!(m[0].status, ERROR);
        assert!(m[0].text.contains(name), "{m:?}");
        assert!(m[0].text.contains("finite"), "{m:?}");
    }
    assert_eq!(f.get_real(&[knee]), (OK, vec![-0.4]));
    // The instance goes on.
    assert_eq!(f.do_step(0.0, 0.01), OK);
}

#[test]
fn out_of_range_input_warns_once_and_is_used() {
    let f = Fmu::new("range");
    f.init(0.0);
    let knee = vr("q.knee_angle_r");
    let tau = vr("tau.knee_angle_r");
    let out_of_range = 0.5; // gait2392's knee_angle_r range ends at 0.1745
    assert_eq!(f.set_real(&[knee], &[out_of_range]), WARNING);
    assert_eq!(f.set_real(&[knee], &[out_of_range + 0.1]), OK);
    assert_eq!(f.do_step(0.0, 0.01), OK);
    assert_eq!(f.set_real(&[knee], &[out_of_range]), OK);
    assert_eq!(f.do_step(0.01, 0.01), OK);
    let warnings: Vec<_> = f
        .messages()
        .into_iter()
        .filter(|m| m.status == WARNING)
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].text.contains("q.knee_angle_r"));
    assert_eq!(warnings[0].category, "logStatusWarning");
    // Used as given: the value reads back and the outputs differ from the clamped value's.
    assert_eq!(f.get_real(&[knee]), (OK, vec![out_of_range]));
    let (_, t_out) = f.get_real(&[tau]);
    assert_eq!(f.set_real(&[knee], &[0.1745]), OK);
    let (_, t_in) = f.get_real(&[tau]);
    assert_ne!(t_out, t_in);
    // After a reset the instance warns again.
    unsafe { assert_eq!(fmi2Reset(f.c), OK) };
    assert_eq!(f.set_real(&[knee], &[out_of_range]), WARNING);
}

#[test]
fn reset_restores_start_values() {
    let fresh = Fmu::new("reset_fresh");
    fresh.init(0.0);
    let start_in = fresh.get_real(&inputs_at(0.0).0).1;
    let start_out = fresh.outputs();

    let f = Fmu::new("reset");
    f.set_integer(&[vr("derivatives")], &[1]);
    f.init(0.0);
    for k in 0..5 {
        f.step_with_inputs(k as f64 * 0.01, 0.01);
    }
    assert_ne!(bits(&f.outputs()), bits(&start_out));
    unsafe { assert_eq!(fmi2Reset(f.c), OK) };
    f.init(0.0);
    assert_eq!(bits(&f.get_real(&inputs_at(0.0).0).1), bits(&start_in));
    assert_eq!(bits(&f.outputs()), bits(&start_out));
    let mut d = [7];
    let dv = [vr("derivatives")];
    unsafe { fmi2GetInteger(f.c, dv.as_ptr(), 1, d.as_mut_ptr()) };
    assert_eq!(d, [0]);
    // Start values are those of the modelDescription.
    for v in variables() {
        if let (Some(s), myofmu::fmu::interface::Type::Real) = (v.start, v.ty) {
            assert_eq!(f.get_real(&[v.vr]).1[0], s, "{}", v.name);
        }
    }
}

#[test]
fn outputs_and_fixed_parameters_cannot_be_set_at_the_wrong_time() {
    let f = Fmu::new("settable");
    assert_eq!(f.set_integer(&[vr("derivatives")], &[2]), ERROR);
    assert_eq!(f.set_integer(&[vr("derivatives")], &[1]), OK);
    f.init(0.0);
    assert_eq!(f.set_integer(&[vr("derivatives")], &[0]), ERROR);
    assert_eq!(f.set_real(&[vr("tau.hip_flexion_r")], &[1.0]), ERROR);
    assert_eq!(f.set_real(&[999_999], &[1.0]), ERROR);
    assert_eq!(f.get_real(&[vr("derivatives")]).0, ERROR);
    let m = f.messages();
    assert!(
        m.iter().any(|m| m.text.contains("fixed parameter")),
        "{m:?}"
    );
    assert!(
        m.iter()
            .any(|m| m.text.contains("tau.hip_flexion_r is an output")),
        "{m:?}"
    );
    assert!(
        m.iter()
            .any(|m| m.text.contains("unknown value reference 999999")),
        "{m:?}"
    );
}

#[test]
fn outputs_follow_inputs_without_a_step() {
    // Direct feedthrough: an importer solving an algebraic loop reads outputs after setting
    // inputs, without stepping.
    let f = Fmu::new("feedthrough");
    f.init(0.0);
    let (vrs, vals) = inputs_at(0.3);
    let before = f.outputs();
    assert_eq!(f.set_real(&vrs, &vals), OK);
    let after = f.outputs();
    assert_ne!(bits(&before), bits(&after));
    assert_eq!(f.do_step(0.0, 0.01), OK);
    assert_eq!(bits(&f.outputs()), bits(&after));
}

#[test]
fn estimated_derivatives_match_exact_ones_on_a_parabola() {
    // derivatives = 1 on q(t) quadratic in t must reproduce qd and qdd exactly (after the
    // first two samples), so outputs equal those computed from the exact qd, qdd inputs.
    use myofmu::fmu::interface::Role;
    let vars = variables();
    let q_vrs: Vec<(u32, u32, u32, usize)> = vars
        .iter()
        .filter_map(|v| match v.role {
            Role::Q(i) => Some((
                v.vr,
                vars.iter().find(|w| w.role == Role::Qd(i)).unwrap().vr,
                vars.iter().find(|w| w.role == Role::Qdd(i)).unwrap().vr,
                i,
            )),
            _ => None,
        })
        .collect();
    let traj = |i: usize, t: f64| {
        let r = spec().coordinates[i].range;
        let (a, b, c) = (0.2 + 0.01 * i as f64, -0.3, 0.5 * (r[0] + r[1]));
        (a * t * t + b * t + c, 2.0 * a * t + b, 2.0 * a)
    };
    let est = Fmu::new("est");
    assert_eq!(est.set_integer(&[vr("derivatives")], &[1]), OK);
    est.init(0.0);
    let exact = Fmu::new("exact");
    exact.init(0.0);
    // Variable step sizes.
    let mut t = 0.0;
    for (k, h) in [0.01, 0.02, 0.005, 0.01, 0.03, 0.01]
        .into_iter()
        .enumerate()
    {
        let mut v = Vec::new();
        let mut x = Vec::new();
        for &(q, qd, qdd, i) in &q_vrs {
            let (a, b, c) = traj(i, t);
            v.extend([q, qd, qdd]);
            x.extend([a, b, c]);
        }
        assert_eq!(est.set_real(&v, &x), OK);
        assert_eq!(exact.set_real(&v, &x), OK);
        assert_eq!(est.do_step(t, h), OK);
        assert_eq!(exact.do_step(t, h), OK);
        let (a, b) = (est.outputs(), exact.outputs());
        if k >= 2 {
            for (j, (a, b)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
                    "step {k}, output {j}: {a} vs {b}"
                );
            }
        } else {
            assert_ne!(
                bits(&a),
                bits(&b),
                "step {k}: no history yet, estimates differ"
            );
        }
        t += h;
    }
}

/// Inputs beyond their declared min/max are refused naming the variable, the instance keeps
/// its values and steps on; at the declared limits themselves every output stays finite
/// (a knee turned 100 rad once gave tau_max = NaN and a failed step).
#[test]
fn inputs_beyond_their_declared_limits_are_refused_and_the_limits_evaluate() {
    use myofmu::fmu::interface::{Causality, Role};
    let f = Fmu::new("limits");
    f.init(0.0);
    let knee = vr("q.knee_angle_r");
    assert_eq!(f.set_real(&[knee], &[-0.4]), OK);
    for bad in [100.0, -100.0] {
        let n = f.messages().len();
        assert_eq!(f.set_real(&[knee], &[bad]), ERROR);
        let m = &f.messages()[n..];
        assert!(
            m.len() == 1 && m[0].text.contains("q.knee_angle_r") && m[0].text.contains("outside"),
            "{m:?}"
        );
    }
    assert_eq!(f.get_real(&[knee]), (OK, vec![-0.4]));
    assert_eq!(f.do_step(0.0, 0.01), OK);
    // Every leg coordinate at each of its declared limits, one at a time, held for 3 steps.
    for v in variables()
        .iter()
        .filter(|v| v.causality == Causality::Input)
    {
        let Role::Q(i) = v.role else { continue };
        if i < 6 {
            continue;
        }
        for x in [v.min, v.max] {
            let g = Fmu::new("limit");
            g.init(0.0);
            assert!(g.set_real(&[v.vr], &[x]) <= WARNING, "{}", v.name);
            for k in 0..3 {
                let s = g.do_step(k as f64 * 0.01, 0.01);
                assert!(
                    s <= WARNING,
                    "{} = {x}: step {k}: {:?}",
                    v.name,
                    g.messages()
                );
            }
            assert!(
                g.outputs().iter().all(|y| y.is_finite()),
                "{} = {x}",
                v.name
            );
        }
    }
}

/// A defined stopTime bounds the steps (FMI 2.0 section 2.1.6): a step up to it is fine, one
/// past it is fmi2Error; a stopTime before startTime is refused.
#[test]
fn steps_past_stop_time_are_errors() {
    let f = Fmu::new("stop");
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 0.01), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
    }
    f.exit_init();
    assert_eq!(f.do_step(0.0, 0.005), OK);
    assert_eq!(f.do_step(0.005, 0.005), OK);
    let n = f.messages().len();
    assert_eq!(f.do_step(0.01, 0.01), ERROR);
    assert!(f.messages()[n..]
        .iter()
        .any(|m| m.text.contains("stopTime")));
    let g = Fmu::new("stop2");
    unsafe { assert_eq!(fmi2SetupExperiment(g.c, 0, 0.0, 1.0, 1, 0.5), ERROR) };
}

/// Setting a Boolean output says that it is an output (not "no variables of this type").
#[test]
fn setting_a_boolean_output_names_it_as_an_output() {
    let f = Fmu::new("bool");
    f.init(0.0);
    let r = vr("feasible");
    let n = f.messages().len();
    assert_eq!(unsafe { fmi2SetBoolean(f.c, &r, 1, &1) }, ERROR);
    let m = &f.messages()[n..];
    assert!(
        m.len() == 1 && m[0].text.contains("feasible is an output"),
        "{m:?}"
    );
}

/// A master that zeroes every unconnected input turns the default hip axis and foot
/// direction into "not asked": one warning names each, and their outputs read 0.
#[test]
fn zeroing_a_default_direction_is_warned() {
    let f = Fmu::new("zero");
    f.setup(0.0);
    let axis: Vec<u32> = ["x", "y", "z"]
        .iter()
        .map(|a| vr(&format!("task.hip_axis.{a}")))
        .collect();
    let dir: Vec<u32> = ["x", "y", "z"]
        .iter()
        .map(|a| vr(&format!("task.foot_direction.{a}")))
        .collect();
    let n = f.messages().len();
    assert_eq!(f.set_real(&axis, &[0.0; 3]), WARNING);
    assert_eq!(f.set_real(&dir[..2], &[0.0; 2]), WARNING);
    let m: Vec<_> = f.messages()[n..].iter().map(|m| m.text.clone()).collect();
    assert_eq!(m.len(), 2, "{m:?}");
    assert!(
        m[0].contains("task.hip_axis") && m[1].contains("task.foot_direction"),
        "{m:?}"
    );
    // Zero again: no new warning; a direction again, then zero: warned again.
    assert_eq!(f.set_real(&axis, &[0.0; 3]), OK);
    f.exit_init();
    assert_eq!(f.real("hip_axis.max_torque"), 0.0);
    assert_eq!(f.set_real(&axis[2..], &[1.0]), OK);
    assert_eq!(f.set_real(&axis[2..], &[0.0]), WARNING);
}

/// A refused call leaves the instance exactly as it was: the next steps equal, bit for bit,
/// those of an instance that never received it.
#[test]
fn a_refused_call_changes_nothing() {
    let (a, b) = (Fmu::new("refused"), Fmu::new("clean"));
    a.init(0.0);
    b.init(0.0);
    for k in 0..5 {
        let t = k as f64 * 0.01;
        if k == 2 {
            let (vrs, mut vals) = inputs_at(t);
            vals[3] = f64::NAN;
            assert_eq!(a.set_real(&vrs, &vals), ERROR);
            assert_eq!(a.set_real(&[vr("q.knee_angle_r")], &[100.0]), ERROR);
            assert_eq!(a.set_real(&[9999], &[0.0]), ERROR);
        }
        assert_eq!(
            bits(&a.step_with_inputs(t, 0.01)),
            bits(&b.step_with_inputs(t, 0.01)),
            "step {k}"
        );
    }
}
