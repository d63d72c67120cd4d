//! Cost of one communication step through the FMI 2.0 C entry points (the rlib's exports, no
//! Python in the way): fmi2SetReal of the 48 motion and foot-load inputs, fmi2DoStep, and
//! fmi2GetReal of every Real output, on the subject01 walking trial at 1 kHz (1500 rows,
//! `passes` times), in the default configuration or the one given.
//!
//!     cargo run --release --example step_cost [passes] [criterion] [tendon] [capacity_mode]
//!
//! Prints the median, p90 and p99 of each call in microseconds.
use std::ffi::CString;
use std::time::Instant;

use fmi_sys::fmi2::*;
use myofmu::fmi::exports::*;

#[path = "support/trial.rs"]
mod trial;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize] * 1e6
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: i32| args.get(i).map_or(d, |s| s.parse().unwrap());
    let passes = arg(1, 3) as usize;
    let config = [
        ("criterion", arg(2, 5)),
        ("tendon", arg(3, 0)),
        ("capacity_mode", arg(4, 0)),
    ];
    let Some(trial::Trial {
        rows,
        in_vr,
        in_col,
        out_vr,
        vars,
    }) = trial::load()
    else {
        return;
    };
    let int_vr = |name: &str| vars.iter().find(|v| v.name == name).unwrap().vr;
    let guid = CString::new(myofmu::fmu::GUID).unwrap();
    let name = CString::new("step_cost").unwrap();
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let (mut set_t, mut step_t, mut get_t) = (Vec::new(), Vec::new(), Vec::new());
    let mut values = vec![0.0; in_vr.len()];
    let mut out = vec![0.0; out_vr.len()];
    let t0 = rows[0][0];
    for _ in 0..passes {
        unsafe {
            let c = fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            );
            assert!(!c.is_null());
            for (n, x) in config {
                let r = int_vr(n);
                assert_eq!(fmi2SetInteger(c, &r, 1, &x), fmi2Status_fmi2OK);
            }
            let r = int_vr("reserve_tolerance");
            fmi2SetReal(c, &r, 1, &1e6);
            fmi2SetupExperiment(c, 0, 0.0, t0, 0, 0.0);
            fmi2EnterInitializationMode(c);
            fmi2ExitInitializationMode(c);
            for row in &rows {
                for (v, &k) in values.iter_mut().zip(&in_col) {
                    *v = row[k];
                }
                let a = Instant::now();
                let s1 = fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), values.as_ptr());
                let b = Instant::now();
                let s2 = fmi2DoStep(c, row[0], 1e-3, 1);
                let d = Instant::now();
                let s3 = fmi2GetReal(c, out_vr.as_ptr(), out_vr.len(), out.as_mut_ptr());
                let e = Instant::now();
                assert!(
                    s1 <= fmi2Status_fmi2Warning
                        && s2 <= fmi2Status_fmi2Warning
                        && s3 == fmi2Status_fmi2OK
                );
                set_t.push((b - a).as_secs_f64());
                step_t.push((d - b).as_secs_f64());
                get_t.push((e - d).as_secs_f64());
            }
            fmi2FreeInstance(c);
        }
    }
    println!(
        "{} rows x {passes}, {} inputs, {} outputs, criterion {} tendon {} capacity_mode {}",
        rows.len(),
        in_vr.len(),
        out_vr.len(),
        config[0].1,
        config[1].1,
        config[2].1
    );
    for (what, v) in [
        ("fmi2SetReal", &mut set_t),
        ("fmi2DoStep", &mut step_t),
        ("fmi2GetReal", &mut get_t),
    ] {
        println!(
            "  {what:<12} median {:7.2} us  p90 {:7.2}  p99 {:7.2}",
            pct(v, 0.5),
            pct(v, 0.9),
            pct(v, 0.99)
        );
    }
}
