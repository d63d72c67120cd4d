//! Cost of the foot-contact input (motion_input = 1, issue 12): the posture solve alone
//! (warm-started along a moving target at 1 kHz, from the seeds, and out of reach), and one
//! whole communication step through the FMI entry points with every output read, under
//! motion_input 0 (the solved posture given as joint coordinates) and 1 (the target given).
//!
//!     cargo bench --bench foot_contact
//!
//! Prints median, p90 and p99 in microseconds. Budget: the 50 us step.
use std::ffi::CString;
use std::hint::black_box;
use std::time::Instant;

use fmi_sys::fmi2::*;
use myofmu::fmu::exports::*;
use myofmu::fmu::interface::{self, Causality, Spec, Type};
use myofmu::model::{ContactTarget, FootContact, Model, Start, Workspace};

const POINT: [f64; 3] = [0.16, -0.02, 0.0];

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize] * 1e6
}

/// A seated driver's leg on sinusoids (a pedal stroke a second), seat still.
fn posture(t: f64) -> Vec<f64> {
    let s = |a: f64, w: f64, f: f64| a * (w * t + f).sin();
    let w = std::f64::consts::TAU;
    vec![
        -0.2,
        0.0,
        0.0,
        0.0,
        0.6,
        0.0,
        1.2 + s(0.2, w, 0.0),
        s(0.05, w, 0.5),
        0.0,
        -1.3 + s(0.3, w, 0.9),
        s(0.15, w, 0.2),
        0.0,
        0.0,
    ]
}

fn foot(m: &Model, ws: &mut Workspace, q: &[f64]) -> [f64; 4] {
    let z = vec![0.0; q.len()];
    m.kinematics(ws, q, &z, &z);
    let c = m.body_index("calcn_r").unwrap();
    let p = m.point_in_ground(ws, c, &POINT);
    let pitch = myofmu::model::foot_contact::foot_pitch(&ws.bodies[c].rot, &ws.bodies[0].rot);
    [p[0], p[1], p[2], pitch]
}

fn target(m: &Model, ws: &mut Workspace, t: f64) -> ContactTarget {
    let h = 1e-3;
    let v: Vec<[f64; 4]> = [-1.0, 0.0, 1.0]
        .iter()
        .map(|k| foot(m, ws, &posture(t + k * h)))
        .collect();
    let d1 = |i: usize| (v[2][i] - v[0][i]) / (2.0 * h);
    let d2 = |i: usize| (v[2][i] - 2.0 * v[1][i] + v[0][i]) / (h * h);
    ContactTarget {
        position: [v[1][0], v[1][1], v[1][2]],
        velocity: [d1(0), d1(1), d1(2)],
        acceleration: [d2(0), d2(1), d2(2)],
        pitch: v[1][3],
        pitch_rate: d1(3),
        pitch_acceleration: d2(3),
    }
}

fn main() {
    let text = myofmu::fmu::EMBEDDED_MODEL;
    let m = Model::from_json(text).unwrap();
    let mut ws = Workspace::new(&m);
    let mut fk = Workspace::new(&m);
    let n = 1500;
    let targets: Vec<ContactTarget> = (0..n)
        .map(|k| target(&m, &mut fk, k as f64 * 1e-3))
        .collect();
    let mut fc = FootContact::new(&m).unwrap();
    let (mut q, mut qd, mut qdd) = (posture(0.0), vec![0.0; 13], vec![0.0; 13]);

    let mut warm = Vec::new();
    let mut evals = 0;
    for pass in 0..5 {
        for (k, tg) in targets.iter().enumerate() {
            let start = if pass == 0 && k == 0 {
                Start::Seeds
            } else {
                Start::Previous
            };
            let a = Instant::now();
            // As the leg does: the last solution extrapolated over the step.
            for u in fc.unknowns() {
                q[u] += 1e-3 * (qd[u] + 0.5e-3 * qdd[u]);
            }
            let s = fc.solve(
                &m,
                &mut ws,
                &POINT,
                black_box(tg),
                start,
                &mut q,
                &mut qd,
                &mut qdd,
            );
            warm.push(a.elapsed().as_secs_f64());
            assert!(s.reached);
            evals += s.iterations;
        }
    }
    let mut cold = Vec::new();
    for tg in targets.iter().step_by(5) {
        let mut x = posture(0.0);
        let a = Instant::now();
        let s = fc.solve(
            &m,
            &mut ws,
            &POINT,
            tg,
            Start::Seeds,
            &mut x,
            &mut qd,
            &mut qdd,
        );
        cold.push(a.elapsed().as_secs_f64());
        assert!(s.reached);
    }
    let mut out = Vec::new();
    for tg in targets.iter().step_by(5) {
        let mut far = *tg;
        far.position[0] += 1.0;
        let a = Instant::now();
        let s = fc.solve(
            &m,
            &mut ws,
            &POINT,
            &far,
            Start::Previous,
            &mut q,
            &mut qd,
            &mut qdd,
        );
        out.push(a.elapsed().as_secs_f64());
        assert!(!s.reached);
    }
    println!("foot-contact posture and rates, {n} targets of a pedal stroke at 1 kHz:");
    println!(
        "  warm-started     median {:7.2} us  p90 {:7.2}  ({:.2} kinematics evaluations for the posture, plus 1 for the accelerations)",
        pct(&mut warm, 0.5),
        pct(&mut warm, 0.9),
        evals as f64 / (5 * n) as f64
    );
    println!(
        "  from the seeds   median {:7.2} us  p90 {:7.2}",
        pct(&mut cold, 0.5),
        pct(&mut cold, 0.9)
    );
    println!(
        "  out of reach     median {:7.2} us  p90 {:7.2}",
        pct(&mut out, 0.5),
        pct(&mut out, 0.9)
    );

    // Whole steps through the C entry points, every Real output read.
    let spec = Spec::from_model_json(text).unwrap();
    let vars = interface::variables(&spec);
    let vr = |name: &str| vars.iter().find(|v| v.name == name).unwrap().vr;
    let outs: Vec<u32> = vars
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == Type::Real)
        .map(|v| v.vr)
        .collect();
    let mut values = vec![0.0; outs.len()];
    // Where the applied foot force is among them (to count the steps where friction binds).
    let applied: Vec<usize> = ["x", "y", "z"]
        .map(|a| {
            let r = vr(&format!("foot.applied_force.{a}"));
            outs.iter().position(|&o| o == r).unwrap()
        })
        .to_vec();
    // The postures the contact solver finds, as joint inputs for the mode-0 run.
    let mut postures = Vec::new();
    let mut x = posture(0.0);
    for (k, tg) in targets.iter().enumerate() {
        let start = if k == 0 {
            Start::Seeds
        } else {
            Start::Previous
        };
        fc.solve(&m, &mut ws, &POINT, tg, start, &mut x, &mut qd, &mut qdd);
        postures.push((x.clone(), qd.clone(), qdd.clone()));
    }
    let names: Vec<String> = spec.coordinates.iter().map(|c| c.name.clone()).collect();
    let guid = CString::new(myofmu::fmu::GUID).unwrap();
    let cname = CString::new("foot_contact_bench").unwrap();
    let cb = myofmu_test_support::fmi_support::callbacks_with(None);
    // motion_input; then with the seat, the foot force chosen on a pad and the polygon.
    // MYOFMU_BENCH_CASE=mode,foot_load,polygon (e.g. 1,1,0) runs that case alone (for perf).
    let only = std::env::var("MYOFMU_BENCH_CASE").ok();
    for (mode, pad, polygon) in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (1, 2, 0), (1, 1, 1)] {
        if only
            .as_deref()
            .is_some_and(|o| o != format!("{mode},{pad},{polygon}"))
        {
            continue;
        }
        let mut in_vr: Vec<u32> = Vec::new();
        let mut rows: Vec<Vec<f64>> = Vec::new();
        if mode == 0 {
            for pre in ["q", "qd", "qdd"] {
                in_vr.extend(names.iter().map(|c| vr(&format!("{pre}.{c}"))));
            }
            for (q, qd, qdd) in &postures {
                rows.push(q.iter().chain(qd).chain(qdd).copied().collect());
            }
        } else {
            in_vr.extend(names[..6].iter().map(|c| vr(&format!("q.{c}"))));
            for pre in ["position", "velocity", "acceleration"] {
                in_vr.extend(
                    ["x", "y", "z"]
                        .iter()
                        .map(|a| vr(&format!("contact.{pre}.{a}"))),
                );
            }
            in_vr.extend(
                [
                    "contact.pitch",
                    "contact.pitch_rate",
                    "contact.pitch_acceleration",
                ]
                .map(vr),
            );
            for (tg, (q, _, _)) in targets.iter().zip(&postures) {
                let mut r = q[..6].to_vec();
                r.extend(
                    tg.position
                        .iter()
                        .chain(&tg.velocity)
                        .chain(&tg.acceleration),
                );
                r.extend([tg.pitch, tg.pitch_rate, tg.pitch_acceleration]);
                rows.push(r);
            }
        }
        let (mut set_t, mut step_t, mut get_t, mut all_t) = (vec![], vec![], vec![], vec![]);
        let mut binding = 0usize;
        for _ in 0..3 {
            unsafe {
                let c = fmi2Instantiate(
                    cname.as_ptr(),
                    fmi2Type_fmi2CoSimulation,
                    guid.as_ptr(),
                    std::ptr::null(),
                    &cb,
                    0,
                    0,
                );
                assert!(!c.is_null());
                for (name, v) in [
                    ("motion_input", mode),
                    ("foot_load", pad),
                    ("capacity_polygon", polygon),
                ] {
                    let r = vr(name);
                    assert_eq!(fmi2SetInteger(c, &r, 1, &v), fmi2Status_fmi2OK);
                }
                if pad > 0 {
                    let a = (-15.0f64).to_radians();
                    for (name, v) in [
                        ("seat.max_force", 1000.0),
                        ("pad.normal.x", a.cos()),
                        ("pad.normal.y", a.sin()),
                        ("pad.normal_force", 80.0),
                    ] {
                        let r = vr(name);
                        fmi2SetReal(c, &r, 1, &v);
                    }
                }
                for (k, a) in ["x", "y", "z"].iter().enumerate() {
                    let r = vr(&format!("task.foot_point.{a}"));
                    fmi2SetReal(c, &r, 1, &POINT[k]);
                }
                let r = vr("reserve_tolerance");
                fmi2SetReal(c, &r, 1, &1e6);
                fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
                fmi2EnterInitializationMode(c);
                fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), rows[0].as_ptr());
                fmi2ExitInitializationMode(c);
                for (k, row) in rows.iter().enumerate() {
                    let a = Instant::now();
                    let s1 = fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), row.as_ptr());
                    let b = Instant::now();
                    let s2 = fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1);
                    let d = Instant::now();
                    let s3 = fmi2GetReal(c, outs.as_ptr(), outs.len(), values.as_mut_ptr());
                    let e = Instant::now();
                    assert!(
                        s1 == fmi2Status_fmi2OK
                            && s2 <= fmi2Status_fmi2Warning
                            && s3 == fmi2Status_fmi2OK
                    );
                    if pad > 0 {
                        // |F_t| = mu N (mu = 0.6, the default): friction binds this step.
                        let a = (-15.0f64).to_radians();
                        let f: Vec<f64> = applied.iter().map(|&i| values[i]).collect();
                        let fn_ = f[0] * a.cos() + f[1] * a.sin();
                        let t = (f[0] - fn_ * a.cos())
                            .hypot(f[1] - fn_ * a.sin())
                            .hypot(f[2]);
                        binding += usize::from(t >= 0.6 * fn_.abs() * (1.0 - 1e-6));
                    }
                    set_t.push((b - a).as_secs_f64());
                    step_t.push((d - b).as_secs_f64());
                    get_t.push((e - d).as_secs_f64());
                    all_t.push((e - a).as_secs_f64());
                }
                fmi2FreeInstance(c);
            }
        }
        println!(
            "motion_input {mode}, foot_load {pad}{}, capacity_polygon {polygon}: {n} steps x 3, {} inputs set, all {} Real outputs read",
            if pad > 0 { " and the seat" } else { "" },
            in_vr.len(),
            outs.len()
        );
        if pad > 0 {
            println!(
                "  friction binds (|F_t| = mu N) at {:.0} % of the steps",
                100.0 * binding as f64 / all_t.len() as f64
            );
        }
        for (what, v) in [
            ("fmi2SetReal", &mut set_t),
            ("fmi2DoStep", &mut step_t),
            ("fmi2GetReal", &mut get_t),
            ("whole step", &mut all_t),
        ] {
            println!(
                "  {what:<12} median {:7.2} us  p90 {:7.2}  p99 {:7.2}",
                pct(v, 0.5),
                pct(v, 0.9),
                pct(v, 0.99)
            );
        }
    }
}
