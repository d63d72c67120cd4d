//! Fatigue through the FMI entry points: holding maximal hip flexion for 60 s (Komura et al.
//! 1999, Figure 19) lowers tau_max.hip_flexion_r monotonically; the result does not depend on
//! the communication step (1, 10, 100 ms) for either model; fatigue scales fmax and the group
//! strength scales act; FMU-state rollback replays bit for bit and fmi2Reset restores rest.
use crate::support::fmi_support;

use fmi_support::*;
use fmi_sys::fmi2::fmi2FMUstate;
use myofmu::fatigue::{Fatigue, FatigueModel};
use myofmu::fmu::exports::*;

fn muscles() -> Vec<String> {
    spec().muscles.clone()
}

/// Neutral posture, maximal hip flexion effort, the given fatigue model.
fn holding(model: i32) -> Fmu {
    let f = Fmu::new("hold");
    assert_eq!(
        f.set_integer(&[vr("fatigue_model"), vr("exertion")], &[model, 1]),
        OK
    );
    f.init(0.0);
    f.set("task.exertion.hip_flexion_r", 1.0);
    f
}

/// Steps from 0 to `t_end` with step `h`, calling `each(time, fmu)` after every step with the
/// outputs at the new time (an input set again makes the FMU evaluate there).
fn run(f: &Fmu, h: f64, t_end: f64, mut each: impl FnMut(f64, &Fmu)) {
    let n = (t_end / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        assert_eq!(f.do_step(t, h), OK, "{:?}", f.messages());
        f.set("task.exertion.hip_flexion_r", 1.0);
        each((k + 1) as f64 * h, f);
    }
}

#[test]
fn holding_maximal_hip_flexion_lowers_tau_max_monotonically() {
    for model in [1, 2] {
        let f = holding(model);
        let tau0 = f.real("tau_max.hip_flexion_r");
        let fmax0 = f.real("muscle.iliacus_r.fmax");
        let mut last = tau0;
        let mut at = vec![(0.0, tau0)];
        run(&f, 0.1, 60.0, |t, f| {
            let v = f.real("tau_max.hip_flexion_r");
            assert!(
                v <= last + 1e-9,
                "model {model}: rose at t = {t}: {last} -> {v}"
            );
            last = v;
            if (t - 30.0).abs() < 1e-6 || (t - 60.0).abs() < 1e-6 {
                at.push((t, v));
            }
        });
        assert!(last < 0.9 * tau0, "model {model}: {tau0} -> {last}");
        // The agonist's fmax shrinks by exactly its remaining capacity (rigid tendon: active
        // force only, no passive force in fmax).
        let c = f.real("muscle.iliacus_r.fatigue");
        let fmax = f.real("muscle.iliacus_r.fmax");
        assert!(c < 0.95, "model {model}: iliacus capacity {c}");
        assert!(
            (fmax - c * fmax0).abs() <= 1e-9 * fmax0,
            "model {model}: fmax {fmax} vs {c} x {fmax0}"
        );
        // The antagonists (negative hip flexion moment arm) sit at minimum activation (0.01):
        // below the Giat threshold they recover, i.e. stay fresh; the three-compartment model
        // still drives MA to 0.01 and tires them a little (0.4% in 60 s).
        let mut antagonists = 0;
        for m in muscles() {
            if f.real(&format!("muscle.{m}.moment_arm.hip_flexion_r")) < 0.0 {
                let c = f.real(&format!("muscle.{m}.fatigue"));
                assert!(c > 0.99, "model {model}: antagonist {m} at {c}");
                if model == 1 {
                    assert_eq!(c, 1.0, "antagonist {m}");
                }
                antagonists += 1;
            }
        }
        assert!(antagonists >= 5);
        eprintln!(
            "fatigue_model {model}: tau_max.hip_flexion_r {}",
            at.iter()
                .map(|(t, v)| format!("{v:.1} N m at {t:.0} s"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}

#[test]
fn giat_outputs_follow_the_library_model() {
    // The FMU's pH and capacity of a maximally driven muscle equal the library's Giat model
    // driven at 1 (itself checked against eq. 41-45 in tests/fatigue_giat.rs).
    let names = muscles();
    let i = names.iter().position(|m| m == "iliacus_r").unwrap();
    let mut lib = Fatigue::new(&names, FatigueModel::GiatPh).unwrap();
    let mut cap = vec![0.0; names.len()];
    let mut drive = vec![0.01; names.len()];
    drive[i] = 1.0;
    let f = holding(1);
    let mut checked = 0;
    run(&f, 0.5, 60.0, |t, f| {
        lib.advance(0.5, &drive, &mut cap).unwrap();
        if [10.0, 30.0, 60.0].iter().any(|x| (t - x).abs() < 1e-9) {
            let (ph, c) = (
                f.real("muscle.iliacus_r.ph"),
                f.real("muscle.iliacus_r.fatigue"),
            );
            assert!((ph - lib.ph()[i]).abs() < 1e-12, "t {t}: pH {ph}");
            assert!((c - cap[i]).abs() < 1e-12, "t {t}: capacity {c}");
            checked += 1;
        }
    });
    assert_eq!(checked, 3);
}

#[test]
fn fatigue_at_60_s_does_not_depend_on_the_step_size() {
    let names = muscles();
    for model in [1, 2] {
        let mut finals: Vec<(f64, Vec<f64>)> = Vec::new();
        for h in [0.001, 0.01, 0.1] {
            let f = holding(model);
            run(&f, h, 60.0, |_, _| {});
            let mut v = Vec::new();
            for m in &names {
                v.push(f.real(&format!("muscle.{m}.fatigue")));
                v.push(f.real(&format!("muscle.{m}.ph")));
            }
            v.push(f.real("tau_max.hip_flexion_r"));
            finals.push((h, v));
        }
        let base = &finals[0].1;
        for (h, v) in &finals[1..] {
            let worst = v
                .iter()
                .zip(base)
                .map(|(a, b)| (a - b).abs() / b.abs().max(1e-12))
                .fold(0.0f64, f64::max);
            eprintln!(
                "fatigue_model {model}: step {h} s vs 1 ms, worst relative difference of the \
                 fatigue, pH and tau_max outputs at 60 s: {worst:.2e}"
            );
            assert!(worst < 5e-3, "model {model}, step {h}: {worst}");
        }
    }
}

#[test]
fn group_strength_scales_the_group() {
    let f = Fmu::new("weak");
    f.set("strength_scale.hip_flexors", 0.5);
    f.init(0.0);
    let weak = (
        f.real("muscle.iliacus_r.fmax"),
        f.real("tau_max.hip_flexion_r"),
        f.real("muscle.glut_max1_r.fmax"),
    );
    let g = Fmu::new("fresh");
    g.init(0.0);
    let fresh = (
        g.real("muscle.iliacus_r.fmax"),
        g.real("tau_max.hip_flexion_r"),
        g.real("muscle.glut_max1_r.fmax"),
    );
    assert!((weak.0 - 0.5 * fresh.0).abs() < 1e-9 * fresh.0);
    assert!(weak.1 < 0.9 * fresh.1, "{weak:?} {fresh:?}");
    assert_eq!(weak.2, fresh.2);
}

#[test]
fn rollback_replays_fatigue_bit_for_bit_and_reset_restores_rest() {
    for model in [1, 2] {
        let f = holding(model);
        run(&f, 0.1, 5.0, |_, _| {});
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
        // From 5 s to 10 s.
        let steps = |f: &Fmu| -> Vec<Vec<u64>> {
            (50..100)
                .map(|k| {
                    let t = k as f64 * 0.1;
                    assert_eq!(f.do_step(t, 0.1), OK);
                    f.set("task.exertion.hip_flexion_r", 1.0);
                    bits(&f.outputs())
                })
                .collect()
        };
        let first = steps(&f);
        assert_eq!(unsafe { fmi2SetFMUstate(f.c, state) }, OK);
        let second = steps(&f);
        assert_eq!(first, second, "model {model}");
        // Serialised, into a fresh instance of the same FMU.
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
        let g = holding(model);
        let mut back: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            unsafe { fmi2DeSerializeFMUstate(g.c, buf.as_ptr(), size, &mut back) },
            OK
        );
        assert_eq!(unsafe { fmi2SetFMUstate(g.c, back) }, OK);
        assert_eq!(steps(&g), first, "model {model}, deserialised");
        unsafe {
            fmi2FreeFMUstate(f.c, &mut state);
            fmi2FreeFMUstate(g.c, &mut back);
        }
        // Reset: every muscle fresh again.
        assert!(f.real("muscle.iliacus_r.fatigue") < 1.0);
        assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
        assert_eq!(
            f.set_integer(&[vr("fatigue_model"), vr("exertion")], &[model, 1]),
            OK
        );
        f.init(0.0);
        for m in muscles() {
            assert_eq!(f.real(&format!("muscle.{m}.fatigue")), 1.0, "{m}");
        }
    }
}

#[test]
fn three_compartment_rates_are_per_muscle_parameters() {
    // Defaults are the group's published values; an override acts on that muscle only.
    let f = Fmu::new("rates");
    assert_eq!(
        f.set_integer(&[vr("fatigue_model"), vr("exertion")], &[2, 1]),
        OK
    );
    f.setup(0.0);
    assert_eq!(f.real("muscle.iliacus_r.fatigue_rate"), 0.0097);
    assert_eq!(f.real("muscle.vas_lat_r.fatigue_rate"), 0.015);
    assert_eq!(f.real("muscle.soleus_r.recovery_rate"), 0.00058);
    assert_eq!(f.real("muscle.psoas_r.rest_multiplier"), 15.0);
    f.set("muscle.iliacus_r.fatigue_rate", 0.0);
    f.exit_init();
    f.set("task.exertion.hip_flexion_r", 1.0);
    run(&f, 0.1, 20.0, |_, _| {});
    assert_eq!(f.real("muscle.iliacus_r.fatigue"), 1.0);
    assert!(f.real("muscle.psoas_r.fatigue") < 0.95);
}

#[test]
fn task_activations_drive_the_three_compartment_model_as_fresh_fractions() {
    // exertion 0: a held posture under a foot load, the static-optimisation activations
    // drive fatigue. The library model, fed the FMU's activation outputs of each step with
    // the target load a x (1 - MF) (activations are fractions of the fatigued maximum),
    // must give the FMU's fatigue outputs.
    let names = muscles();
    let f = Fmu::new("task");
    assert_eq!(f.set_integer(&[vr("fatigue_model")], &[2]), OK);
    f.init(0.0);
    let mut lib = Fatigue::new(&names, FatigueModel::ThreeCompartment).unwrap();
    lib.set_drive_basis(myofmu::fatigue::DriveBasis::Remaining);
    let mut cap = vec![0.0; names.len()];
    let act: Vec<u32> = names
        .iter()
        .map(|m| vr(&format!("muscle.{m}.activation")))
        .collect();
    let fat: Vec<u32> = names
        .iter()
        .map(|m| vr(&format!("muscle.{m}.fatigue")))
        .collect();
    let h = 0.05;
    for k in 0..200 {
        // Knee flexed, a 400 N push on the foot: the knee extensors work hard.
        f.set("q.knee_angle_r", -0.8);
        f.set("q.hip_flexion_r", 0.6);
        f.set("foot.force.x", -400.0);
        let (_, a) = f.get_real(&act);
        let (_, c) = f.get_real(&fat);
        let worst = c
            .iter()
            .zip(&cap)
            .map(|(x, y)| {
                if k == 0 {
                    (x - 1.0).abs()
                } else {
                    (x - y).abs()
                }
            })
            .fold(0.0f64, f64::max);
        assert!(worst < 1e-12, "step {k}: {worst}");
        assert!(f.do_step(k as f64 * h, h) <= WARNING);
        lib.advance(h, &a, &mut cap).unwrap();
    }
    let vas = names.iter().position(|m| m == "vas_int_r").unwrap();
    assert!(cap[vas] < 0.99, "vas_int_r capacity {}", cap[vas]);
}

/// Every fmi2DoStep returns in bounded time: with the three-compartment model a step longer
/// than `MAX_THREE_COMPARTMENT_STEP` is refused with a message (nothing changes), one of that
/// length is taken; the other models take any finite step at once.
#[test]
fn long_steps_are_bounded() {
    use myofmu::fatigue::MAX_THREE_COMPARTMENT_STEP;
    for (model, huge_ok) in [(0, true), (1, true), (2, false)] {
        let f = Fmu::new("long");
        assert_eq!(f.set_integer(&[vr("fatigue_model")], &[model]), OK);
        f.init(0.0);
        let t0 = std::time::Instant::now();
        let n = f.messages().len();
        let s = f.do_step(0.0, 1e300);
        assert!(
            t0.elapsed().as_secs_f64() < 5.0,
            "model {model}: {:?}",
            t0.elapsed()
        );
        if huge_ok {
            assert!(s <= WARNING, "model {model}: {:?}", f.messages());
        } else {
            assert_eq!(s, ERROR);
            assert!(f.messages()[n..]
                .iter()
                .any(|m| m.text.contains("take several steps")));
            // A failed step leaves the instance in the error state (FMI 2.0); a step of the
            // longest length is taken, in bounded time.
            let g = Fmu::new("longest");
            assert_eq!(g.set_integer(&[vr("fatigue_model")], &[model]), OK);
            g.init(0.0);
            let t1 = std::time::Instant::now();
            assert_eq!(
                g.do_step(0.0, MAX_THREE_COMPARTMENT_STEP),
                OK,
                "{:?}",
                g.messages()
            );
            eprintln!(
                "three-compartment step of {MAX_THREE_COMPARTMENT_STEP} s: {:?}",
                t1.elapsed()
            );
            assert!(g.outputs().iter().all(|x| x.is_finite()));
        }
    }
}

/// exertion 2: held at the neutral posture trying to accelerate the hip into flexion at its
/// utmost (task.qdd_ratio along hip flexion), the muscles of that LP's optimum tire, so
/// qdd_ratio.max falls step after step; the hip flexors tire, the extensors (at their minimum
/// in that optimum) stay fresh under Giat's threshold. Without a ratio nothing drives fatigue.
#[test]
fn maximal_acceleration_drives_fatigue_under_exertion_2() {
    let f = Fmu::new("accel");
    assert_eq!(
        f.set_integer(&[vr("fatigue_model"), vr("exertion")], &[1, 2]),
        OK
    );
    f.init(0.0);
    f.set("task.qdd_ratio.hip_flexion_r", 1.0);
    let a0 = f.real("qdd_ratio.max");
    assert!(a0 > 0.0, "{a0}");
    let mut last = a0;
    for k in 0..300 {
        assert_eq!(f.do_step(k as f64 * 0.1, 0.1), OK, "{:?}", f.messages());
        f.set("task.qdd_ratio.hip_flexion_r", 1.0);
        let a = f.real("qdd_ratio.max");
        assert!(a <= last + 1e-9 * a0, "rose at step {k}: {last} -> {a}");
        last = a;
    }
    assert!(last < 0.9 * a0, "{a0} -> {last}");
    assert!(f.real("muscle.iliacus_r.fatigue") < 0.95);
    assert_eq!(f.real("muscle.glut_max1_r.fatigue"), 1.0);
    eprintln!("exertion 2: qdd_ratio.max {a0:.1} -> {last:.1} rad/s^2 in 30 s");

    let g = Fmu::new("accel-none");
    assert_eq!(
        g.set_integer(&[vr("fatigue_model"), vr("exertion")], &[1, 2]),
        OK
    );
    g.init(0.0);
    for k in 0..50 {
        assert_eq!(g.do_step(k as f64 * 0.1, 0.1), OK);
    }
    for m in muscles() {
        assert_eq!(g.real(&format!("muscle.{m}.fatigue")), 1.0, "{m}");
    }
    // And 3 is no exertion.
    let h = Fmu::new("accel-bad");
    assert_eq!(h.set_integer(&[vr("exertion")], &[3]), ERROR);
}
