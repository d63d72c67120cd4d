//! Muscle-force outputs through the FMI entry points: equal to the library's static
//! optimisation, the infeasibility warning once per transition, and FMU-state round trips
//! that carry the previous step (criterion 6, compliant tendon) bit for bit.
use crate::support::fmi_support;

use fmi_support::*;
use fmi_sys::fmi2::fmi2FMUstate;
use myofmu::fmu::exports::*;

const H: f64 = 0.01;

fn with(name: &str, criterion: i32, tendon: i32) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(
        f.set_integer(&[vr("criterion"), vr("tendon")], &[criterion, tendon]),
        OK
    );
    f.init(0.0);
    f
}

fn run(f: &Fmu, k0: usize, k1: usize) -> Vec<Vec<u64>> {
    (k0..k1)
        .map(|k| bits(&f.step_with_inputs(k as f64 * H, H)))
        .collect()
}

#[test]
fn forces_equal_the_library_solution_and_balance_tau() {
    use myofmu::analysis::{SoSettings, StaticOptimization};
    use myofmu::model::{ExternalLoad, Model, Workspace};
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let f = Fmu::with_defaults("lib");
    f.init(0.0);
    // A gentle static posture the muscles can hold.
    let mut q = vec![0.0; model.n_coordinates()];
    for (name, v) in [
        ("hip_flexion_r", 0.4),
        ("knee_angle_r", -0.6),
        ("ankle_angle_r", 0.1),
    ] {
        let i = model.coordinate_index(name).unwrap();
        q[i] = v;
        assert_eq!(f.set_real(&[vr(&format!("q.{name}"))], &[v]), OK);
    }
    assert_eq!(f.do_step(0.0, H), OK);
    let mut ws = Workspace::new(&model);
    let z = vec![0.0; q.len()];
    model.evaluate(&mut ws, &q, &z, &z, &ExternalLoad::default());
    let mut so = StaticOptimization::new(&model);
    assert!(so
        .solve(
            &model,
            &ws,
            &SoSettings::default(),
            None,
            &vec![1.0; model.muscles.len()]
        )
        .is_solved());
    for (i, m) in model.muscles.iter().enumerate() {
        let (s, v) = f.get_real(&[
            vr(&format!("muscle.{}.force", m.name)),
            vr(&format!("muscle.{}.activation", m.name)),
        ]);
        assert_eq!(s, OK);
        assert!(
            (v[0] - so.force[i]).abs() < 1e-9 && (v[1] - so.activation[i]).abs() < 1e-12,
            "{}",
            m.name
        );
    }
    // Muscles plus reserves give tau at every leg coordinate.
    for (l, c) in model.leg_coordinates().iter().enumerate() {
        let (_, tau) = f.get_real(&[
            vr(&format!("tau.{}", c.name)),
            vr(&format!("reserve.{}", c.name)),
        ]);
        let mut sum = tau[1];
        for m in &model.muscles {
            let (_, v) = f.get_real(&[
                vr(&format!("muscle.{}.force", m.name)),
                vr(&format!("muscle.{}.moment_arm.{}", m.name, c.name)),
            ]);
            sum += v[0] * v[1];
        }
        assert!(
            (sum - tau[0]).abs() < 1e-6,
            "{}: {sum} vs {}",
            c.name,
            tau[0]
        );
        let _ = l;
    }
    let mut b = 0;
    assert_eq!(
        unsafe { fmi2GetBoolean(f.c, &vr("feasible"), 1, &mut b) },
        OK
    );
    assert_eq!(b, 1);
}

#[test]
fn infeasible_steps_warn_once_per_transition_naming_the_coordinate() {
    let f = Fmu::with_defaults("infeasible");
    f.init(0.0);
    let knee = vr("qdd.knee_angle_r");
    let mut warnings = 0;
    for (k, qdd) in [0.0, 5e4, 5e4, 5e4, 0.0, 5e4].iter().enumerate() {
        assert_eq!(f.set_real(&[knee], &[*qdd]), OK);
        let s = f.do_step(k as f64 * H, H);
        let mut b = 0;
        unsafe { fmi2GetBoolean(f.c, &vr("feasible"), 1, &mut b) };
        assert_eq!(b == 1, *qdd == 0.0, "step {k}");
        if s == WARNING {
            warnings += 1;
        } else {
            assert_eq!(s, OK);
        }
    }
    // Entering infeasibility twice: two warnings, not four.
    assert_eq!(warnings, 2);
    let msgs: Vec<_> = f
        .messages()
        .into_iter()
        .filter(|m| m.text.contains("cannot produce"))
        .collect();
    assert_eq!(msgs.len(), 2);
    assert!(msgs[0].text.contains("knee_angle_r"), "{}", msgs[0].text);
}

/// `warning_status` 1, for masters that take fmi2Warning from fmi2DoStep as a failed step:
/// the same steps return fmi2OK, the same messages are logged, `feasible` tells the story;
/// and so for fmi2SetReal's out-of-range warning.
#[test]
fn warning_status_1_reports_ok_and_logs_the_same() {
    let run = |status: i32| {
        let f = Fmu::with_defaults("warning_status");
        assert_eq!(f.set_integer(&[vr("warning_status")], &[status]), OK);
        f.init(0.0);
        let knee = vr("qdd.knee_angle_r");
        let mut statuses = Vec::new();
        let mut feasible = Vec::new();
        for (k, qdd) in [0.0, 5e4, 5e4, 0.0, 5e4].iter().enumerate() {
            assert_eq!(f.set_real(&[knee], &[*qdd]), OK);
            statuses.push(f.do_step(k as f64 * H, H));
            let mut b = 0;
            unsafe { fmi2GetBoolean(f.c, &vr("feasible"), 1, &mut b) };
            feasible.push(b);
        }
        // Outside the knee's range (within its limits): the once-only warning.
        statuses.push(f.set_real(&[vr("q.knee_angle_r")], &[0.5]));
        let warned: Vec<String> = f
            .messages()
            .into_iter()
            .filter(|m| m.status == WARNING && m.category == "logStatusWarning")
            .map(|m| m.text)
            .collect();
        (statuses, feasible, warned)
    };
    let (standard, feasible0, warned0) = run(0);
    let (lenient, feasible1, warned1) = run(1);
    assert_eq!(standard, [OK, WARNING, OK, OK, WARNING, WARNING]);
    assert_eq!(lenient, [OK; 6]);
    assert_eq!(feasible0, [1, 0, 0, 1, 0]);
    assert_eq!(feasible1, feasible0);
    assert_eq!(warned1, warned0);
    let count = |what: &str| warned0.iter().filter(|m| m.contains(what)).count();
    assert_eq!(count("cannot produce"), 2, "{warned0:#?}");
    assert_eq!(count("is outside its range"), 1, "{warned0:#?}");
}

#[test]
fn state_round_trips_carry_the_previous_step() {
    for (criterion, tendon) in [(6, 0), (5, 1), (1, 0), (4, 0)] {
        let f = with("carry", criterion, tendon);
        run(&f, 0, 4);
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK) };
        let first = run(&f, 4, 9);
        unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
        assert_eq!(
            run(&f, 4, 9),
            first,
            "criterion {criterion}, tendon {tendon}"
        );
        // Serialized into a fresh instance that has seen other steps.
        let mut size = 0usize;
        let buf = unsafe {
            assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut size), OK);
            let mut buf = vec![0 as std::ffi::c_char; size];
            assert_eq!(fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr(), size), OK);
            buf
        };
        let g = with("carry2", criterion, tendon);
        run(&g, 0, 2);
        let mut s2: fmi2FMUstate = std::ptr::null_mut();
        unsafe {
            assert_eq!(
                fmi2DeSerializeFMUstate(g.c, buf.as_ptr(), size, &mut s2),
                OK
            );
            assert_eq!(fmi2SetFMUstate(g.c, s2), OK);
        }
        assert_eq!(
            run(&g, 4, 9),
            first,
            "deserialized: criterion {criterion}, tendon {tendon}"
        );
    }
}

#[test]
fn criterion_6_depends_on_the_previous_step() {
    // The same inputs after a different history give different activations: the carry is
    // used, and it is what the state round trip above restores.
    let a = with("hist_a", 6, 0);
    let b = with("hist_b", 6, 0);
    run(&a, 0, 3);
    let knee = vr("qdd.knee_angle_r");
    assert_eq!(b.set_real(&[knee], &[200.0]), OK);
    assert_eq!(b.do_step(0.0, H), OK);
    let (vrs, vals) = inputs_at(0.0);
    assert_eq!(b.set_real(&vrs, &vals), OK);
    assert_eq!(b.do_step(H, H), OK);
    assert_eq!(b.do_step(2.0 * H, H), OK);
    assert_ne!(
        bits(&a.step_with_inputs(3.0 * H, H)),
        bits(&b.step_with_inputs(3.0 * H, H))
    );
}

#[test]
fn strength_scale_scales_the_force_bounds() {
    let read = |scale: f64| {
        let f = Fmu::new("strength");
        assert_eq!(
            f.set_real(&[vr("muscle.soleus_r.strength_scale")], &[scale]),
            OK
        );
        f.init(0.0);
        assert_eq!(f.do_step(0.0, H), OK);
        let (s, v) = f.get_real(&[vr("muscle.soleus_r.fmax"), vr("muscle.tib_ant_r.fmax")]);
        assert_eq!(s, OK);
        v
    };
    let (full, half) = (read(1.0), read(0.5));
    assert!(full[0] > 100.0);
    assert!(
        (half[0] - 0.5 * full[0]).abs() < 1e-9 * full[0],
        "{half:?} vs {full:?}"
    );
    assert_eq!(half[1], full[1]);
}
