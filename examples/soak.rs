//! Soak: many communication steps of one instance through the FMI 2.0 C entry points, with
//! the resident set size, the heap and the step time watched.
//!
//!     cargo run --release --example soak [steps] [name=value ...] [log]
//!
//! `name=value` sets a parameter (`fatigue_model=2`, `tendon=1`, `derivatives=1`,
//! `model=data/subject01_r.json` to soak a model file loaded at run time, ...); `step=0.01`
//! the communication step (s); `warnings` gives the FMU a logger (printing the first five
//! messages, counting the others); `log` also switches every category on, `logCalls`
//! included: three messages formatted per step. `contact` feeds the foot-contact inputs
//! (`motion_input=1`) with the trial's own foot point and pitch (the model's forward
//! kinematics of each row, rates by central differences); `pad=N` feeds the pad inputs
//! (`foot_load=1` or 2) with a pedal 15 degrees below the horizontal pressed with N newtons,
//! +-30 % over a 1.2 s cycle.
//!
//! Defaults: 10^7 steps of 1 ms, the subject01 walking trial's inputs forth and back (1500
//! rows a pass; every tenth pass held still at one row), `fatigue_model` 1, the other parameters at
//! their start values (criterion 5, rigid tendon, the capacity LPs on). Prints, at 0, 10^3, 10^4, ... steps: the RSS (VmRSS), the
//! heap in use and the allocations made since the first step (a counting global allocator);
//! then the median, p99, p99.9 and max of fmi2SetReal + fmi2DoStep + fmi2GetReal per step.
use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::sync::atomic::{AtomicIsize, AtomicUsize, Ordering::Relaxed};
use std::time::Instant;

use fmi_sys::fmi2::*;
use myofmu::fmu::exports::*;
use myofmu::fmu::interface::Type;

use myofmu_test_support::trial;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
static LIVE: AtomicIsize = AtomicIsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Relaxed);
        LIVE.fetch_add(l.size() as isize, Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size() as isize, Relaxed);
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Relaxed);
        LIVE.fetch_add(n as isize - l.size() as isize, Relaxed);
        System.realloc(p, l, n)
    }
}

#[global_allocator]
static A: Counting = Counting;

/// A logger that counts the messages and prints the first few.
unsafe extern "C" fn drop_message(
    _env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    message: fmi2String,
) {
    // The first few, so that a soak shows what it was warned about.
    if MESSAGES.fetch_add(1, Relaxed) < 5 && !message.is_null() {
        eprintln!(
            "  message: {}",
            std::ffi::CStr::from_ptr(message).to_string_lossy()
        );
    }
}
static MESSAGES: AtomicUsize = AtomicUsize::new(0);

use myofmu_test_support::variadic_logger;

fn rss_kib() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Step times in 100 ns bins up to 50 ms (and the max beyond), allocated and touched before
/// the first step, so that filling it neither allocates nor grows the RSS.
struct Histogram {
    bins: Vec<u32>,
    n: u64,
    max_ns: u64,
}

impl Histogram {
    const BIN_NS: u64 = 100;
    fn new() -> Histogram {
        let mut bins = vec![1; 500_000];
        bins.fill(0);
        Histogram {
            bins,
            n: 0,
            max_ns: 0,
        }
    }
    fn add(&mut self, ns: u64) {
        let i = ((ns / Self::BIN_NS) as usize).min(self.bins.len() - 1);
        self.bins[i] += 1;
        self.n += 1;
        self.max_ns = self.max_ns.max(ns);
    }
    fn quantile_us(&self, p: f64) -> f64 {
        let target = (p * self.n as f64).ceil() as u64;
        let mut acc = 0;
        for (i, c) in self.bins.iter().enumerate() {
            acc += *c as u64;
            if acc >= target.max(1) {
                return (i as u64 * Self::BIN_NS) as f64 / 1e3;
            }
        }
        self.max_ns as f64 / 1e3
    }
}

/// The foot-contact inputs of every row, appended as columns: the `task.foot_point` (its
/// start value) and the foot pitch of the row's own posture, rates by central differences.
fn contact_columns(
    rows: &mut [Vec<f64>],
    in_vr: &mut Vec<u32>,
    in_col: &mut Vec<usize>,
    vars: &[myofmu::fmu::interface::Variable],
) {
    use myofmu::fmu::interface::Role;
    use myofmu::model::{foot_contact::foot_pitch, Model, Workspace};
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).expect("the built-in model");
    let mut ws = Workspace::new(&model);
    let nc = model.n_coordinates();
    let q_col: Vec<usize> = (0..nc)
        .map(|i| {
            let vr = vars.iter().find(|v| v.role == Role::Q(i)).unwrap().vr;
            in_col[in_vr.iter().position(|r| *r == vr).unwrap()]
        })
        .collect();
    let start = |n: &str| vars.iter().find(|v| v.name == n).unwrap().start.unwrap();
    let point = ["x", "y", "z"].map(|a| start(&format!("task.foot_point.{a}")));
    let calcn = model.foot_body();
    let z = vec![0.0; nc];
    let at: Vec<[f64; 4]> = rows
        .iter()
        .map(|r| {
            let q: Vec<f64> = q_col.iter().map(|&c| r[c]).collect();
            model.kinematics(&mut ws, &q, &z, &z);
            let p = model.point_in_ground(&ws, calcn, &point);
            let pitch = foot_pitch(&ws.bodies[calcn].rot, &ws.bodies[0].rot);
            [p[0], p[1], p[2], pitch]
        })
        .collect();
    let n = rows.len();
    let first = rows[0].len();
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let dt = |j: usize, k: usize| times[k] - times[j];
    // The second difference at an interior row m, of component k.
    let acc = |m: usize, k: usize| {
        (at[m + 1][k] - 2.0 * at[m][k] + at[m - 1][k]) / (0.5 * dt(m - 1, m + 1)).powi(2)
    };
    for (i, row) in rows.iter_mut().enumerate() {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        let (a2, b2) = (a.clamp(1, n - 2), b.clamp(1, n - 2));
        for (k, x) in at[i].iter().enumerate() {
            let v = (at[b][k] - at[a][k]) / dt(a, b);
            row.extend([*x, v, 0.5 * (acc(a2, k) + acc(b2, k))]);
        }
    }
    let names = [
        "contact.position.x",
        "contact.velocity.x",
        "contact.acceleration.x",
        "contact.position.y",
        "contact.velocity.y",
        "contact.acceleration.y",
        "contact.position.z",
        "contact.velocity.z",
        "contact.acceleration.z",
        "contact.pitch",
        "contact.pitch_rate",
        "contact.pitch_acceleration",
    ];
    feed(in_vr, in_col, vars, &names, first);
}

/// The inputs `names` fed from the columns that start at `first`.
fn feed(
    in_vr: &mut Vec<u32>,
    in_col: &mut Vec<usize>,
    vars: &[myofmu::fmu::interface::Variable],
    names: &[&str],
    first: usize,
) {
    for (k, name) in names.iter().enumerate() {
        let v = vars.iter().find(|v| v.name == *name);
        in_vr.push(v.unwrap_or_else(|| panic!("no input {name}")).vr);
        in_col.push(first + k);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args
        .get(1)
        .map_or(1e7, |s| s.parse::<f64>().expect("steps")) as u64;
    let log = args.iter().any(|a| a == "log");
    let warnings = log || args.iter().any(|a| a == "warnings");
    let mut config: Vec<(String, String)> = vec![("fatigue_model".into(), "1".into())];
    let mut h = 1e-3;
    for a in args.iter().skip(2).filter(|a| a.contains('=')) {
        let (n, v) = a.split_once('=').unwrap();
        if n == "step" {
            h = v.parse().expect("a step in seconds after step=");
            continue;
        }
        if n == "pad" {
            continue;
        }
        config.retain(|(m, _)| m != n);
        config.push((n.to_string(), v.to_string()));
    }
    let Some(trial::Trial {
        mut rows,
        mut in_vr,
        mut in_col,
        out_vr,
        vars,
    }) = trial::load()
    else {
        return;
    };
    if args.iter().any(|a| a == "contact") {
        contact_columns(&mut rows, &mut in_vr, &mut in_col, &vars);
    }
    if let Some(n) = args.iter().find_map(|a| a.strip_prefix("pad=")) {
        let n: f64 = n.parse().expect("a normal force in N after pad=");
        let a = (-15.0f64).to_radians();
        let first = rows[0].len();
        for r in rows.iter_mut() {
            let t = r[0];
            let f = n * (1.0 + 0.3 * (2.0 * std::f64::consts::PI * t / 1.2).sin());
            r.extend([a.cos(), a.sin(), 0.0, f]);
        }
        let names = [
            "pad.normal.x",
            "pad.normal.y",
            "pad.normal.z",
            "pad.normal_force",
        ];
        feed(&mut in_vr, &mut in_col, &vars, &names, first);
    }
    let guid = CString::new(myofmu::fmu::GUID).unwrap();
    let name = CString::new("soak").unwrap();
    let cb = myofmu_test_support::fmi_support::callbacks_with(if warnings {
        variadic_logger::variadic(drop_message)
    } else {
        None
    });
    let (mut walking, mut still) = (Histogram::new(), Histogram::new());
    let mut values = vec![0.0; in_vr.len()];
    let mut out = vec![0.0; out_vr.len()];
    let (mut warned, mut non_finite) = (0u64, 0u64);
    let start = Instant::now();
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            log as fmi2Boolean,
        );
        assert!(!c.is_null());
        for (n, x) in &config {
            let v = vars
                .iter()
                .find(|v| v.name == *n)
                .expect("a parameter of this name");
            let num = || x.parse::<f64>().expect("a number after =");
            let s = match v.ty {
                Type::Integer => fmi2SetInteger(c, &v.vr, 1, &(num() as i32)),
                Type::Real => fmi2SetReal(c, &v.vr, 1, &num()),
                Type::Boolean => fmi2SetBoolean(c, &v.vr, 1, &(num() as i32)),
                Type::String => {
                    let text = CString::new(x.as_str()).expect("no NUL");
                    fmi2SetString(c, &v.vr, 1, &text.as_ptr())
                }
            };
            assert_eq!(s, fmi2Status_fmi2OK, "{n}");
        }
        fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(c);
        assert_eq!(
            fmi2ExitInitializationMode(c),
            fmi2Status_fmi2OK,
            "fmi2ExitInitializationMode (a model file that does not fit?)"
        );
        let set: Vec<String> = config.iter().map(|(n, x)| format!("{n}={x}")).collect();
        println!(
            "soak: {steps} steps of {h} s, {}{}, {} inputs, {} outputs",
            set.join(" "),
            if log { ", logging every call" } else { "" },
            in_vr.len(),
            out_vr.len()
        );
        println!(
            "  {:>10}  {:>9}  {:>10}  {:>12}",
            "steps", "RSS KiB", "heap KiB", "allocations"
        );
        // Allocations of the FMU only: the report's own (reading /proc, printing) are counted
        // apart and taken off.
        let (mut fmu_allocs, mut mark, mut next_report) = (0, ALLOCS.load(Relaxed), 0u64);
        let report = |k: u64, fmu_allocs: &mut usize, mark: &mut usize| {
            *fmu_allocs += ALLOCS.load(Relaxed) - *mark;
            let (rss, live) = (rss_kib(), LIVE.load(Relaxed) as f64 / 1024.0);
            println!("  {k:>10}  {rss:>9}  {live:>10.1}  {fmu_allocs:>12}");
            *mark = ALLOCS.load(Relaxed);
        };
        for k in 0..steps {
            if k == next_report {
                report(k, &mut fmu_allocs, &mut mark);
                next_report = if k == 0 { 1000 } else { k * 10 };
            }
            let pass = k / rows.len() as u64;
            // Every tenth pass holds one row (standing still); the others walk.
            let is_still = pass % 10 == 9;
            // Forth and back through the trial, so that q has no jump (which would make the
            // estimated derivatives of `derivatives=1` explode at the wrap).
            let i = (k % rows.len() as u64) as usize;
            let row = if is_still {
                &rows[700]
            } else if pass.is_multiple_of(2) {
                &rows[i]
            } else {
                &rows[rows.len() - 1 - i]
            };
            for (v, &col) in values.iter_mut().zip(&in_col) {
                *v = row[col];
            }
            let t = k as f64 * h;
            let a = Instant::now();
            let s1 = fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), values.as_ptr());
            let s2 = fmi2DoStep(c, t, h, 1);
            let s3 = fmi2GetReal(c, out_vr.as_ptr(), out_vr.len(), out.as_mut_ptr());
            let ns = a.elapsed().as_nanos() as u64;
            if is_still {
                still.add(ns);
            } else {
                walking.add(ns);
            }
            assert!(
                s1 <= fmi2Status_fmi2Warning
                    && s2 <= fmi2Status_fmi2Warning
                    && s3 == fmi2Status_fmi2OK,
                "step {k}: {s1} {s2} {s3}"
            );
            warned += (s1 | s2 != 0) as u64;
            non_finite += out.iter().any(|x| !x.is_finite()) as u64;
        }
        report(steps, &mut fmu_allocs, &mut mark);
        fmi2FreeInstance(c);
    }
    for (what, hist) in [("walking", &walking), ("held still", &still)] {
        println!(
            "  step {what:<10} (SetReal + DoStep + GetReal, {} steps): median {:.1} us, p99 {:.1}, p99.9 {:.1}, max {:.1}",
            hist.n,
            hist.quantile_us(0.5),
            hist.quantile_us(0.99),
            hist.quantile_us(0.999),
            hist.max_ns as f64 / 1e3,
        );
    }
    println!(
        "  {warned} steps with fmi2Warning, {non_finite} with a non-finite output, {} messages logged; {:.0} s in all",
        MESSAGES.load(Relaxed),
        start.elapsed().as_secs_f64()
    );
}
