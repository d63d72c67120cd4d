//! Capacity outputs through the FMI entry points: equality with the library, the velocity effect (Komura 1999,
//! Figure 12), the infeasible and singular cases (0 or the cap, a flag, one warning), and FMU
//! states that replay the warm-started LPs bit for bit.
use crate::support::fmi_support;

use fmi_support::*;
use fmi_sys::fmi2::fmi2FMUstate;
use myofmu::capacity::{Slot, CAPACITY_LP_FAMILIES};
use myofmu::fmu::exports::*;
use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu::solver::Status as SolverStatus;

/// fmi2ExitInitializationMode, which evaluates: a warning (an infeasible ratio LP at an
/// extreme posture, a singular foot LP) is allowed.
fn exit_init(f: &Fmu) {
    let s = unsafe { fmi2ExitInitializationMode(f.c) };
    assert!(s <= WARNING, "{:?}", f.messages());
}

// OpenSim's maximal torques and bounds at its 44 static postures are checked through the FMU
// in `fmi_compliant::held_still_bounds_and_capacity_stay_opensims_at_every_step`, at
// initialization and after each of 20 steps.

/// The FMU's outputs equal the library's `Capacity::compute` on the same bounds (rigid
/// tendon: static optimisation bounds plus passive force), in both modes, along a motion.
#[test]
fn outputs_equal_the_library_in_both_modes() {
    use myofmu::analysis::{SoSettings, StaticOptimization};
    use myofmu::capacity::{Capacity, CapacityInputs, CapacityMode, CapacitySettings};
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let cap = Capacity::new(&model);
    let nm = model.muscles.len();
    for mode in [0, 1] {
        let f = Fmu::new("lib");
        assert_eq!(f.set_integer(&[vr("capacity_mode")], &[mode]), OK);
        f.init(0.0);
        let mut ws = Workspace::new(&model);
        let mut so = StaticOptimization::new(&model);
        let mut cws = cap.workspace();
        let mut settings = CapacitySettings::new(&model);
        settings.mode = CapacityMode::try_from(mode).unwrap();
        let mut inputs = CapacityInputs::new(&model);
        inputs.torque_ratio = vec![1.0, 0.2, 0.0, -0.5, 0.3, 0.0, 0.0];
        inputs.acceleration_ratio = vec![1.0, 0.0, 0.0, -1.0, 0.5, 0.0, 0.0];
        inputs.hip_axis = [0.3, 0.1, 1.0];
        for (l, c) in model.leg_coordinates().iter().enumerate() {
            f.set(
                &format!("task.torque_ratio.{}", c.name),
                inputs.torque_ratio[l],
            );
            f.set(
                &format!("task.qdd_ratio.{}", c.name),
                inputs.acceleration_ratio[l],
            );
        }
        for (k, a) in ["x", "y", "z"].iter().enumerate() {
            f.set(&format!("task.hip_axis.{a}"), inputs.hip_axis[k]);
        }
        let so_settings = SoSettings {
            reserve_tolerance: 1e6,
            ..SoSettings::default()
        };
        for k in 0..20 {
            let t = k as f64 * 0.01;
            let (vrs, vals) = inputs_at(t);
            assert_eq!(f.set_real(&vrs, &vals), OK);
            assert!(f.do_step(t, 0.01) <= WARNING);
            // The same inputs into the library.
            let n = model.n_coordinates();
            let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let mut load = ExternalLoad::default();
            for (r, v) in vrs.iter().zip(&vals) {
                use myofmu::fmu::interface::Role;
                match variables()[*r as usize].role {
                    Role::Q(i) => q[i] = *v,
                    Role::Qd(i) => qd[i] = *v,
                    Role::Qdd(i) => qdd[i] = *v,
                    Role::FootForce(j) => load.force[j] = *v,
                    Role::FootPoint(j) => load.point[j] = *v,
                    Role::FootTorque(j) => load.torque[j] = *v,
                    _ => {}
                }
            }
            model.evaluate(&mut ws, &q, &qd, &qdd, &load);
            so.solve(&model, &ws, &so_settings, None, &vec![1.0; nm]);
            for i in 0..nm {
                let p = cap.muscles[i].rigid_passive_force(ws.length[i]);
                cws.f_min[i] = so.fmin[i] + p;
                cws.f_max[i] = so.fmax[i] + p;
            }
            cap.compute(&model, &ws, &load, &inputs, &settings, &qdd, &mut cws);
            for (l, c) in model.leg_coordinates().iter().enumerate() {
                for (name, lib) in [
                    ("tau_max", cws.out.tau_max[l]),
                    ("tau_min", cws.out.tau_min[l]),
                    ("qdd_max", cws.out.qdd_max[l]),
                    ("qdd_min", cws.out.qdd_min[l]),
                ] {
                    let ours = f.real(&format!("{name}.{}", c.name));
                    assert!(
                        (ours - lib).abs() <= 1e-6 * (1.0 + lib.abs()),
                        "mode {mode} t {t} {name}.{}: FMU {ours} library {lib}",
                        c.name
                    );
                }
            }
            for (name, lib) in [
                ("hip_axis.max_torque", cws.out.hip_axis_max_torque),
                ("torque_ratio.max", cws.out.torque_ratio_max),
                ("qdd_ratio.max", cws.out.qdd_ratio_max),
                ("foot.max_force", cws.out.foot_max_force),
                ("foot.max_acceleration", cws.out.foot_max_acceleration),
            ] {
                let ours = f.real(name);
                assert!(
                    (ours - lib).abs() <= 1e-6 * (1.0 + lib.abs()),
                    "mode {mode} t {t} {name}: FMU {ours} library {lib}"
                );
            }
            assert_eq!(f.boolean("capacity.feasible"), cws.out.capacity_feasible);
            // Each family's flag is whether one of its LPs had no solution in the library.
            let mut failed = [false; CAPACITY_LP_FAMILIES.len()];
            for (k, info) in cws.lp_info.iter().enumerate() {
                if !matches!(info.status, SolverStatus::Solved | SolverStatus::Unsolved) {
                    failed[Slot::from_index(k, model.n_leg()).unwrap().family()] = true;
                }
            }
            for (family, want) in CAPACITY_LP_FAMILIES.iter().zip(failed) {
                assert_eq!(
                    f.boolean(&format!("capacity.failed.{family}")),
                    want,
                    "{family}"
                );
            }
            assert_eq!(f.boolean("capacity.feasible"), !failed.iter().any(|x| *x));
        }
    }
}

/// Komura Figure 12: a hip flexing at 1 rad/s has less flexion and more extension capacity
/// than at rest (force-velocity), with either tendon model.
#[test]
fn flexing_hip_loses_flexion_capacity() {
    let h = 0.01;
    for tendon in [0, 1] {
        let run = |speed: f64| -> (f64, f64) {
            let f = Fmu::new("v");
            assert_eq!(
                f.set_integer(&[vr("tendon"), vr("derivatives")], &[tendon, 1]),
                OK
            );
            f.init(0.0);
            // A ramp at `speed` through 0.3 rad (q only; derivatives = 1 estimates qd).
            for k in 0..=10 {
                let t = k as f64 * h;
                f.set("q.hip_flexion_r", 0.3 + speed * (t - 0.1));
                f.set("q.knee_angle_r", -0.5);
                assert!(f.do_step(t, h) <= WARNING, "{:?}", f.messages());
            }
            (
                f.real("tau_max.hip_flexion_r"),
                f.real("tau_min.hip_flexion_r"),
            )
        };
        let (flex0, ext0) = run(0.0);
        let (flex1, ext1) = run(1.0);
        eprintln!(
            "tendon {tendon}: hip flexion capacity at rest {flex0:.1} N m, at 1 rad/s flexing \
             {flex1:.1}; extension {ext0:.1} -> {ext1:.1} N m"
        );
        assert!(flex1 < 0.97 * flex0, "tendon {tendon}: {flex1} vs {flex0}");
        assert!(ext1 < 1.03 * ext0, "tendon {tendon}: {ext1} vs {ext0}");
    }
}

#[test]
fn infeasible_lps_give_zero_a_flag_and_one_warning() {
    let f = Fmu::new("inf");
    assert_eq!(f.set_integer(&[vr("capacity_mode")], &[1]), OK);
    f.init(0.0);
    // Far more hip acceleration than the muscles can give: with the others held at their
    // inverse-dynamics torques (mode 1), the torque LPs of the other coordinates have no
    // solution.
    f.set("qdd.hip_flexion_r", 3e3);
    assert!(!f.boolean("capacity.feasible"));
    for k in 0..3 {
        let t = k as f64 * 0.01;
        let s = f.do_step(t, 0.01);
        assert!(s <= WARNING, "{:?}", f.messages());
        assert!(!f.boolean("capacity.feasible"));
        let v = f.real("tau_max.knee_angle_r");
        assert_eq!(v, 0.0);
        // It says which: the torque LPs, not the pad's (no pad) nor the polygon's (off).
        assert!(f.boolean("capacity.failed.tau"));
        assert!(!f.boolean("capacity.failed.pad") && !f.boolean("capacity.failed.polygon"));
    }
    let outs = f.outputs();
    assert!(outs.iter().all(|v| v.is_finite()));
    let warnings: Vec<_> = f
        .messages()
        .into_iter()
        .filter(|m| m.text.contains("capacity LP has no solution"))
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].text.contains("tau_max.knee_angle_r"),
        "{:?}",
        warnings[0]
    );
    // Back to a feasible motion: the flag clears.
    f.set("qdd.hip_flexion_r", 0.0);
    assert_eq!(f.do_step(0.03, 0.01), OK);
    assert!(f.boolean("capacity.feasible"));
    for family in CAPACITY_LP_FAMILIES {
        assert!(!f.boolean(&format!("capacity.failed.{family}")), "{family}");
    }
}

#[test]
fn straight_leg_foot_force_is_capped_flagged_and_warned_once() {
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let mut ws = Workspace::new(&model);
    let z = vec![0.0; model.n_coordinates()];
    model.evaluate(&mut ws, &z, &z, &z, &ExternalLoad::default());
    // The ankle centre in calcn coordinates, pushed along the straight leg.
    let foot = model.foot_body();
    let talus = model.joints[foot].parent.unwrap();
    let ankle = ws.joints[talus].origin;
    let b = ws.bodies[foot];
    let local = b.rot.transpose() * (ankle - b.pos);
    let femur = model
        .joints
        .iter()
        .position(|j| j.parent == Some(0))
        .unwrap();
    let d = (ankle - ws.joints[femur].origin).normalize();
    let f = Fmu::new("sing");
    f.setup(0.0);
    for (k, a) in ["x", "y", "z"].iter().enumerate() {
        f.set(&format!("task.foot_point.{a}"), local[k]);
    }
    exit_init(&f);
    for (k, a) in ["x", "y", "z"].iter().enumerate() {
        f.set(&format!("task.foot_direction.{a}"), d[k]);
    }
    for k in 0..3 {
        assert!(f.do_step(k as f64 * 0.01, 0.01) <= WARNING);
        let v = f.real("foot.max_force");
        assert!(v.is_finite() && v <= 1e4, "{v}");
        assert!(f.boolean("foot.singular"));
    }
    let n = f
        .messages()
        .iter()
        .filter(|m| m.text.contains("singular posture"))
        .count();
    assert_eq!(n, 1, "{:?}", f.messages());
}

/// Rolling back to an FMU state replays the capacity outputs bit for bit in mode 1, whose
/// LPs warm-start from the bases of the previous step.
#[test]
fn state_rollback_replays_capacity_bit_for_bit() {
    let f = Fmu::new("roll");
    assert_eq!(
        f.set_integer(&[vr("capacity_mode"), vr("tendon")], &[1, 1]),
        OK
    );
    f.init(0.0);
    let h = 0.01;
    // A slow swing the muscles can carry, so the mode-1 LPs have solutions to replay.
    let step = |k: usize| -> Vec<u64> {
        let t = k as f64 * h;
        let (a, w) = (0.3, 2.0);
        f.set("q.hip_flexion_r", 0.3 + a * (w * t).sin());
        f.set("qd.hip_flexion_r", a * w * (w * t).cos());
        f.set("qdd.hip_flexion_r", -a * w * w * (w * t).sin());
        f.set("q.knee_angle_r", -0.6);
        assert_eq!(f.do_step(t, h), OK, "{:?}", f.messages());
        assert!(f.boolean("capacity.feasible"));
        bits(&f.outputs())
    };
    for k in 0..5 {
        step(k);
    }
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
    let first: Vec<Vec<u64>> = (5..15).map(step).collect();
    // Serialised and read back, into the same instance.
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(f.c, state, &mut size) },
        OK
    );
    let mut buf = vec![0 as std::os::raw::c_char; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, state, buf.as_mut_ptr(), size) },
        OK
    );
    let mut back: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(f.c, buf.as_ptr(), size, &mut back) },
        OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, back) }, OK);
    let second: Vec<Vec<u64>> = (5..15).map(step).collect();
    assert_eq!(first, second);
    // Warm starts were really used (else the test would not test the saved bases).
    assert!(first.windows(2).all(|w| w[0] != w[1]));
    unsafe {
        fmi2FreeFMUstate(f.c, &mut state);
        fmi2FreeFMUstate(f.c, &mut back);
    }
}
