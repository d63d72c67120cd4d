//! The compliant tendon (`tendon` 1) through the FMI entry points over many steps: its force
//! bounds are the fiber-tendon equilibria at this step's lengths and speeds (OpenSim's
//! `equilibrateMuscles`), whatever came before. Held still for 20 steps at OpenSim's static
//! postures, along 20-step ramps that end at OpenSim's moving postures, at every step size,
//! and every capacity output on those bounds. A defect here once passed every one-step test:
//! the bounds of steps 2, 3, ... took their fiber velocity from the previous step's solved
//! fiber, and `tau_max.knee_angle_r` fell from 182 to 10 N m at a still posture.
use crate::support::common;
use crate::support::fmi_support;

use fmi_support::*;
use myofmu::model::Model;
use myofmu::muscle::Thelen;

const LEG: [&str; 7] = [
    "hip_flexion_r",
    "hip_adduction_r",
    "hip_rotation_r",
    "knee_angle_r",
    "ankle_angle_r",
    "subtalar_angle_r",
    "mtp_angle_r",
];

fn model() -> Model {
    Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap()
}

fn muscle_names() -> Vec<String> {
    model().muscles.iter().map(|m| m.name.clone()).collect()
}

/// A compliant-tendon instance, initialised at `q0` with speeds `qd` (a warning is allowed:
/// extreme postures can make a capacity LP infeasible).
fn instance(tendon: i32, q0: &[f64], qd: &[f64]) -> Fmu {
    let f = Fmu::new("compliant");
    assert_eq!(f.set_integer(&[vr("tendon")], &[tendon]), OK);
    f.setup(0.0);
    set_leg(&f, q0, qd);
    let s = unsafe { myofmu::fmu::exports::fmi2ExitInitializationMode(f.c) };
    assert!(s <= WARNING, "{:?}", f.messages());
    f
}

/// Sets the leg's q, qd and qdd = 0; a ramp's start may leave a coordinate's range, which
/// the FMU warns about once and uses as given.
fn set_leg(f: &Fmu, q: &[f64], qd: &[f64]) {
    for (k, c) in LEG.iter().enumerate() {
        let vrs = [
            vr(&format!("q.{c}")),
            vr(&format!("qd.{c}")),
            vr(&format!("qdd.{c}")),
        ];
        let s = f.set_real(&vrs, &[q[k], qd[k], 0.0]);
        assert!(s <= WARNING, "{c}: {:?}", f.messages());
    }
}

/// Steps along the constant-velocity ramp `q(t) = q_end - qd (T - t)` with `n` steps of `h`,
/// the last one at `T`, so the outputs read after it belong to `(q_end, qd)`.
fn ramp_to(f: &Fmu, q_end: &[f64], qd: &[f64], h: f64, n: usize) {
    let t_end = (n - 1) as f64 * h;
    for k in 0..n {
        let t = k as f64 * h;
        let q: Vec<f64> = q_end
            .iter()
            .zip(qd)
            .map(|(q, v)| q - v * (t_end - t))
            .collect();
        set_leg(f, &q, qd);
        let s = f.do_step(t, h);
        assert!(s <= WARNING, "step {k}: {:?}", f.messages());
    }
}

fn fmax(f: &Fmu, names: &[String]) -> Vec<f64> {
    names
        .iter()
        .map(|m| f.real(&format!("muscle.{m}.fmax")))
        .collect()
}

/// OpenSim's static postures (zero speeds), evaluated at fmi2ExitInitializationMode and then
/// held for 20 steps of 1 ms: at initialization and after every step, `fmax` is within
/// max(0.5 %, 0.5 N) of OpenSim's full-activation equilibrium and every `tau_max` / `tau_min`
/// within max(1 %, 1 N m) of OpenSim's maxima (its minimum-activation bounds enter them), and
/// every step gives the bounds of the first bit for bit.
#[test]
fn held_still_bounds_and_capacity_stay_opensims_at_every_step() {
    let Some((torques, bounds)) = common::opensim_static_capacity() else {
        return;
    };
    let names = muscle_names();
    let (mut worst_f, mut worst_t, mut checked) = (0.0f64, 0.0f64, 0);
    for k in 0..torques.rows.len() {
        let q: Vec<f64> = LEG.iter().map(|c| torques.f(k, c)).collect();
        let f = instance(1, &q, &[0.0; 7]);
        let theirs: Vec<(usize, f64)> = (0..bounds.rows.len())
            .filter(|&r| bounds.f(r, "posture") as usize == k)
            .map(|r| {
                let m = names
                    .iter()
                    .position(|n| n == bounds.s(r, "muscle"))
                    .unwrap();
                (m, bounds.f(r, "fmax"))
            })
            .collect();
        assert_eq!(theirs.len(), 43);
        let mut first: Option<Vec<u64>> = None;
        // Step 0 is the evaluation of fmi2ExitInitializationMode, 1..=20 those after steps.
        for step in 0..=20 {
            if step > 0 {
                let t = (step - 1) as f64 * 1e-3;
                assert!(f.do_step(t, 1e-3) <= WARNING, "{:?}", f.messages());
            }
            let ours = fmax(&f, &names);
            match &first {
                None => first = Some(bits(&ours)),
                Some(b) => assert_eq!(
                    &bits(&ours),
                    b,
                    "posture {k}: bounds changed at step {step}"
                ),
            }
            for &(m, th) in &theirs {
                let err = (ours[m] - th).abs();
                assert!(
                    err <= 0.5f64.max(0.005 * th),
                    "posture {k} step {step} {}: fmax {} vs OpenSim {th}",
                    names[m],
                    ours[m]
                );
                worst_f = worst_f.max(err / th.max(100.0));
            }
            for c in LEG {
                for (out, col) in [("tau_max", "max"), ("tau_min", "min")] {
                    let ours = f.real(&format!("{out}.{c}"));
                    let th = torques.f(k, &format!("{col}_{c}"));
                    let err = (ours - th).abs();
                    assert!(
                        err <= 1.0f64.max(0.01 * th.abs()),
                        "posture {k} step {step} {out}.{c}: {ours} vs OpenSim {th}"
                    );
                    worst_t = worst_t.max(err / th.abs().max(1.0));
                }
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 21 * torques.rows.len());
    eprintln!(
        "{checked} evaluations (initialization and 20 still steps) at {} postures: worst fmax error {worst_f:.2e} (relative, floor 100 N), worst tau_max/min {worst_t:.2e} (relative, floor 1 N m)",
        torques.rows.len()
    );
}

/// 20 steps of 1 ms along a constant-velocity ramp that ends at each of OpenSim's moving
/// postures (leg speeds up to 3 rad/s, generated now), then `fmax` within max(1 %, 1 N) of
/// OpenSim's `equilibrateMuscles` at activation 1 there. Rows where OpenSim's answer is no
/// equilibrium (its Newton stopped with the fiber at its minimum length) are counted apart.
#[test]
fn bounds_after_a_ramp_match_opensim_at_speed() {
    let Some(t) = common::opensim_moving_bounds("gait2392_thelen2003muscle.osim", 40, 31, 3.0)
    else {
        return;
    };
    let names = muscle_names();
    let muscles: Vec<Thelen> = model()
        .muscles
        .iter()
        .map(|m| Thelen::new(&m.params))
        .collect();
    let (mut worst, mut worst_at, mut n, mut artefacts) = (0.0f64, String::new(), 0, 0);
    let mut row = 0;
    while row < t.rows.len() {
        let k = t.f(row, "sample") as usize;
        let q: Vec<f64> = LEG.iter().map(|c| t.f(row, &format!("q_{c}"))).collect();
        let qd: Vec<f64> = LEG.iter().map(|c| t.f(row, &format!("qd_{c}"))).collect();
        let start: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q - v * 0.019).collect();
        let f = instance(1, &start, &qd);
        ramp_to(&f, &q, &qd, 1e-3, 20);
        let ours = fmax(&f, &names);
        while row < t.rows.len() && t.f(row, "sample") as usize == k {
            let m = names.iter().position(|x| x == t.s(row, "muscle")).unwrap();
            let th = t.f(row, "fmax");
            let err = (ours[m] - th).abs();
            let tol = 1.0f64.max(0.01 * th);
            if err > tol
                && common::opensim_not_in_equilibrium(&muscles[m], 1.0, t.f(row, "fiber_max"), th)
            {
                artefacts += 1;
            } else {
                if err / tol > worst {
                    worst = err / tol;
                    worst_at = format!(
                        "sample {k} {}: ours {:.3} N, OpenSim {th:.3} N",
                        names[m], ours[m]
                    );
                }
                n += 1;
            }
            row += 1;
        }
    }
    eprintln!("{n} moving bounds after 20-step ramps ({artefacts} OpenSim non-equilibria set apart): worst error {worst:.3} of max(1 %, 1 N) at {worst_at}");
    assert!(n > 1500, "only {n} bounds compared");
    assert!(artefacts * 1000 <= n);
    assert!(worst <= 1.0, "{worst_at}");
}

/// The bounds at a posture and speeds do not depend on the communication step size: ramps of
/// 1, 10 and 100 ms steps that end at the same (q, qd) give the same `fmax` within 1e-9
/// relative; so do a still leg at 1 and 100 ms. The rigid tendon too.
#[test]
fn bounds_do_not_depend_on_the_step_size() {
    let names = muscle_names();
    let q = [0.4, -0.1, 0.1, -0.8, 0.1, 0.0, 0.0];
    for tendon in [0, 1] {
        for qd in [[1.5, 0.5, -0.5, -2.5, 2.0, 0.0, 0.0], [0.0; 7]] {
            let mut runs = Vec::new();
            for h in [1e-3, 1e-2, 1e-1] {
                let start: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q - v * 4.0 * h).collect();
                let f = instance(tendon, &start, &qd);
                ramp_to(&f, &q, &qd, h, 5);
                runs.push(fmax(&f, &names));
            }
            for r in &runs[1..] {
                for (m, (a, b)) in runs[0].iter().zip(r).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-9 * a.abs().max(1.0),
                        "tendon {tendon} qd {qd:?} {}: {a} vs {b}",
                        names[m]
                    );
                }
            }
        }
    }
}

/// A compliant-tendon instance rolled back with FMU states replays its outputs bit for bit,
/// and stepping on after the rollback gives what stepping on without it gave.
#[test]
fn rollback_replays_compliant_steps() {
    use fmi_sys::fmi2::fmi2FMUstate;
    use myofmu::fmu::exports::{fmi2FreeFMUstate, fmi2GetFMUstate, fmi2SetFMUstate};
    let f = Fmu::new("rollback");
    assert_eq!(f.set_integer(&[vr("tendon"), vr("criterion")], &[1, 6]), OK);
    f.init(0.0);
    let h = 2e-3;
    for k in 0..30 {
        f.step_with_inputs(k as f64 * h, h);
    }
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut st) }, OK);
    let first: Vec<Vec<u64>> = (30..60)
        .map(|k| bits(&f.step_with_inputs(k as f64 * h, h)))
        .collect();
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st) }, OK);
    let again: Vec<Vec<u64>> = (30..60)
        .map(|k| bits(&f.step_with_inputs(k as f64 * h, h)))
        .collect();
    assert_eq!(first, again);
    unsafe { fmi2FreeFMUstate(f.c, &mut st) };
}
