//! Twin instances of one drawn configuration (foot contact, the pad, the seat, the polygon,
//! fatigue, every criterion and tendon, the `model` parameter) stepped through the same
//! inputs. One of them also gets, at random moments, calls that must be refused (a NaN
//! among good values, a parameter or `model` set while stepping, a NULL string, an unknown
//! value reference, corrupted state bytes, a size longer than the bytes), reads of its
//! outputs (in initialization mode, and between other inputs and the step's own), and FMU
//! states taken and freed. The oracles:
//! - a refusal changes nothing: the twin that never got the call gives the same statuses and
//!   the same outputs, bit for bit, at every step that follows;
//! - outputs do not depend on when they are read: the same comparison, with the reads;
//! - a `model` that is no model data (a folder, a FIFO, a device, a huge or non-UTF-8 file,
//!   truncated JSON, the other side's leg, a side contradicting its names) fails
//!   fmi2ExitInitializationMode with a message that names it, within seconds.
use std::ffi::CString;
use std::path::PathBuf;
use std::time::Duration;

use crate::support::contact_target::{Target, POINT};
use crate::support::{common, fmi_support::*};
use crate::{no_panic, report, Rng};
use fmi_sys::fmi2::*;
use myofmu::fmu::exports::*;
use myofmu::fmu::interface::{Causality, Type};

#[derive(Clone, Debug)]
struct Config {
    ints: Vec<(&'static str, i32)>,
    seat: f64,
    reserve_tolerance: Option<f64>,
    model: Option<String>,
    /// The `model` is no model data: fmi2ExitInitializationMode must fail naming it.
    bad_model: bool,
}

/// The `model` values drawn: the built-in model, a scaled variant, and files that are no
/// model data of this FMU (made once per run).
struct Models {
    good: Vec<String>,
    bad: Vec<String>,
}

impl Models {
    fn new(rng: &mut Rng) -> Models {
        let dir = std::env::temp_dir().join(format!("myofmu_fuzz_twins_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = |n: &str| -> PathBuf { dir.join(n) };
        let s = |p: PathBuf| p.display().to_string();
        let text = std::fs::read_to_string(common::data("gait2392_r.json")).unwrap();
        let fifo = path("leg.fifo");
        let _ = std::fs::remove_file(&fifo);
        let c = CString::new(s(fifo.clone())).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let huge = path("huge.json");
        std::fs::File::create(&huge)
            .unwrap()
            .set_len(myofmu::fmu::model_file::MAX_MODEL_BYTES + 1 + rng.below(1000) as u64)
            .unwrap();
        let mut latin1 = text.clone().into_bytes();
        let at = rng.below(latin1.len());
        latin1[at] = 0xfc;
        std::fs::write(path("latin1.json"), latin1).unwrap();
        let cut = rng.below(text.len());
        std::fs::write(path("truncated.json"), &text[..cut]).unwrap();
        std::fs::write(
            path("side.json"),
            text.replacen("\"side\": \"r\"", "\"side\": \"l\"", 1),
        )
        .unwrap();
        Models {
            good: vec![s(common::data("subject01_r.json"))],
            bad: vec![
                s(dir.clone()),
                s(fifo),
                "/dev/zero".into(),
                "/dev/urandom".into(),
                s(huge),
                s(path("latin1.json")),
                s(path("truncated.json")),
                s(path("side.json")),
                s(path("missing.json")),
                s(common::data("gait2392_l.json")),
                "relative.json".into(),
            ],
        }
    }
}

fn draw(rng: &mut Rng, models: &Models) -> Config {
    let mut ints = vec![
        ("criterion", 1 + rng.below(6) as i32),
        ("tendon", rng.below(2) as i32),
        ("capacity_mode", rng.below(2) as i32),
        ("derivatives", rng.below(2) as i32),
        ("fatigue_model", rng.below(3) as i32),
        ("motion_input", rng.below(2) as i32),
        ("foot_load", rng.below(3) as i32),
        ("capacity_polygon", rng.chance(0.3) as i32),
    ];
    if rng.chance(0.3) {
        ints.push(("exertion", rng.below(3) as i32));
    }
    let (model, bad_model) = match rng.below(10) {
        0 => (Some(rng.pick(&models.bad).clone()), true),
        1 => (Some(rng.pick(&models.good).clone()), false),
        _ => (None, false),
    };
    Config {
        ints,
        seat: if rng.chance(0.4) {
            rng.range(100.0, 1500.0)
        } else {
            0.0
        },
        reserve_tolerance: rng.chance(0.5).then_some(1e6),
        model,
        bad_model,
    }
}

fn int(cfg: &Config, name: &str) -> i32 {
    cfg.ints.iter().find(|(n, _)| *n == name).map_or(0, |p| p.1)
}

/// The step's inputs: the joints or the contact target, and the pad.
fn inputs(cfg: &Config, tg: &mut Target, t: f64, pad: (f64, f64)) -> (Vec<u32>, Vec<f64>) {
    let (mut vrs, mut vals) = if int(cfg, "motion_input") == 1 {
        tg.inputs(t)
    } else {
        inputs_at(t)
    };
    if int(cfg, "foot_load") != 0 {
        let a = pad.0 + 0.1 * (3.0 * t).sin();
        for (name, x) in [
            ("pad.normal.x", a.cos()),
            ("pad.normal.y", a.sin()),
            ("pad.normal.z", 0.0),
            ("pad.normal_force", pad.1 * (1.0 + 0.2 * (2.0 * t).sin())),
            ("pad.friction", 0.6),
        ] {
            vrs.push(vr(name));
            vals.push(x.min(1e5));
        }
    }
    (vrs, vals)
}

/// An instance of `cfg` in initialization mode with its parameters and first inputs set.
fn start(cfg: &Config, name: &str, tg: &mut Target, pad: (f64, f64)) -> Fmu {
    let f = Fmu::with_defaults(name);
    f.setup(0.0);
    let (names, values): (Vec<u32>, Vec<i32>) = cfg.ints.iter().map(|(n, x)| (vr(n), *x)).unzip();
    assert_eq!(
        f.set_integer(&names, &values),
        OK,
        "{cfg:?}: {:?}",
        f.messages()
    );
    if let Some(r) = cfg.reserve_tolerance {
        f.set("reserve_tolerance", r);
    }
    f.set("seat.max_force", cfg.seat);
    for (k, a) in ["x", "y", "z"].iter().enumerate() {
        f.set(&format!("task.foot_point.{a}"), POINT[k]);
    }
    if let Some(m) = &cfg.model {
        let v = CString::new(m.as_str()).unwrap();
        let p: fmi2String = v.as_ptr();
        assert_eq!(unsafe { fmi2SetString(f.c, &vr("model"), 1, &p) }, OK);
    }
    let (v, x) = inputs(cfg, tg, 0.0, pad);
    assert!(f.set_real(&v, &x) <= WARNING);
    f
}

/// fmi2ExitInitializationMode on a thread of its own, so that a hang is a finding.
fn exit_init(f: Fmu) -> Result<(Fmu, fmi2Status), String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let s = unsafe { fmi2ExitInitializationMode(f.c) };
        let _ = tx.send((f, s));
    });
    rx.recv_timeout(Duration::from_secs(30))
        .map_err(|_| "fmi2ExitInitializationMode did not return within 30 s".to_string())
}

/// Every output of `f`, Reals and Booleans, as bits.
fn outputs(f: &Fmu) -> (fmi2Status, Vec<u64>) {
    let reals = output_vrs();
    let (s, v) = f.get_real(&reals);
    let bools: Vec<u32> = variables()
        .iter()
        .filter(|v| v.ty == Type::Boolean)
        .map(|v| v.vr)
        .collect();
    let mut b = vec![0; bools.len()];
    let sb = unsafe { fmi2GetBoolean(f.c, bools.as_ptr(), bools.len(), b.as_mut_ptr()) };
    let mut all = bits(&v);
    all.extend(b.iter().map(|x| *x as u64));
    (s.max(sb), all)
}

/// A call that must be refused, made on `a` while it steps. Returns what it was.
fn refused_call(
    rng: &mut Rng,
    a: &Fmu,
    good: &(Vec<u32>, Vec<f64>),
    bytes: &[u8],
) -> Option<String> {
    let (v, x) = good;
    let what = rng.below(8);
    let (s, name) = unsafe {
        match what {
            0 => {
                let mut x = x.clone();
                let i = rng.below(x.len());
                x[i] = if rng.chance(0.5) {
                    f64::NAN
                } else {
                    f64::INFINITY
                };
                (
                    a.set_real(v, &x),
                    "fmi2SetReal with a non-finite value among good ones",
                )
            }
            1 => {
                let params: Vec<u32> = variables()
                    .iter()
                    .filter(|v| v.ty == Type::Real && v.causality == Causality::Parameter)
                    .map(|v| v.vr)
                    .collect();
                let p = *rng.pick(&params);
                let (mut v, mut x) = (v.clone(), x.clone());
                let i = rng.below(v.len() + 1);
                v.insert(i, p);
                x.insert(i, 0.5);
                (
                    a.set_real(&v, &x),
                    "fmi2SetReal of a parameter while stepping",
                )
            }
            2 => {
                let v = [vr("criterion")];
                (
                    a.set_integer(&v, &[1 + rng.below(6) as i32]),
                    "fmi2SetInteger while stepping",
                )
            }
            3 => {
                let m = CString::new("x.json").unwrap();
                let p: fmi2String = m.as_ptr();
                (
                    fmi2SetString(a.c, &vr("model"), 1, &p),
                    "fmi2SetString of model while stepping",
                )
            }
            4 => {
                let m = CString::new("").unwrap();
                let p: [fmi2String; 2] = [m.as_ptr(), std::ptr::null()];
                let v = [vr("model"), vr("model")];
                (
                    fmi2SetString(a.c, v.as_ptr(), 2, p.as_ptr()),
                    "fmi2SetString with a NULL",
                )
            }
            5 => {
                let mut v = v.clone();
                let i = rng.below(v.len());
                v[i] = variables().len() as u32 + rng.below(100) as u32;
                (
                    a.set_real(&v, x),
                    "fmi2SetReal with an unknown value reference",
                )
            }
            6 => {
                let mut b = bytes.to_vec();
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
                let mut h: fmi2FMUstate = std::ptr::null_mut();
                let s = fmi2DeSerializeFMUstate(a.c, b.as_ptr() as *const _, b.len(), &mut h);
                if s == OK {
                    fmi2FreeFMUstate(a.c, &mut h);
                }
                (s, "fmi2DeSerializeFMUstate of a corrupted state")
            }
            _ => {
                let mut h: fmi2FMUstate = std::ptr::null_mut();
                let n = bytes.len() + 1 + rng.below(64);
                let mut b = bytes.to_vec();
                b.resize(n, 0);
                // The buffer holds n bytes; the state ends before them.
                let s = fmi2DeSerializeFMUstate(a.c, b.as_ptr() as *const _, n, &mut h);
                if s == OK {
                    fmi2FreeFMUstate(a.c, &mut h);
                }
                (s, "fmi2DeSerializeFMUstate with trailing bytes")
            }
        }
    };
    (s != ERROR).then(|| format!("{name} gave {s}, not fmi2Error"))
}

/// Sets `what`; a finding (with the instance's last messages) unless OK or Warning.
fn set_inputs(f: &Fmu, (v, x): &(Vec<u32>, Vec<f64>), what: &str) -> Option<String> {
    let s = f.set_real(v, x);
    (s > WARNING).then(|| {
        let last: Vec<String> = f
            .messages()
            .iter()
            .rev()
            .take(4)
            .map(|m| m.text.clone())
            .collect();
        format!("{what} gave {s}: {last:?}")
    })
}

/// One sequence: twins of one configuration over `steps` steps. A finding, if any.
fn sequence(rng: &mut Rng, models: &Models, steps: usize, n_steps: &mut usize) -> Option<String> {
    let cfg = draw(rng, models);
    let pad = (
        (rng.range(-30.0, 10.0)).to_radians(),
        if rng.chance(0.15) {
            rng.range(5e4, 9.5e4)
        } else {
            rng.range(0.0, 400.0)
        },
    );
    let mut tg = Target::new();
    let a = start(&cfg, "twin_a", &mut tg, pad);
    let b = start(&cfg, "twin_b", &mut tg, pad);
    if rng.chance(0.5) && cfg.model.is_none() {
        let _ = outputs(&a); // read in initialization mode
    }
    let (a, sa) = match exit_init(a) {
        Ok(r) => r,
        Err(e) => return Some(format!("{cfg:?}: {e}")),
    };
    let (b, sb) = match exit_init(b) {
        Ok(r) => r,
        Err(e) => return Some(format!("{cfg:?}: {e}")),
    };
    if cfg.bad_model {
        let m = last_message(a.env).map(|m| m.text).unwrap_or_default();
        let path = cfg.model.as_deref().unwrap();
        if sa != ERROR || !m.contains(path) {
            return Some(format!(
                "model = {path:?}: fmi2ExitInitializationMode gave {sa}: {m}"
            ));
        }
        return None;
    }
    if sa != sb || sa > WARNING {
        return Some(format!(
            "{cfg:?}: fmi2ExitInitializationMode gave {sa} and {sb}: {:?}",
            last_message(a.env)
        ));
    }
    if outputs(&a) != outputs(&b) {
        return Some(format!(
            "{cfg:?}: outputs differ after fmi2ExitInitializationMode"
        ));
    }
    let sizes = [1e-4, 1e-3, 5e-3, 1e-2, 2e-2];
    let mut t = 0.0;
    let mut bytes = serialized_state(&a);
    for k in 0..steps {
        let h = *rng.pick(&sizes);
        let good = inputs(&cfg, &mut tg, t, pad);
        // The twin that only steps.
        assert!(b.set_real(&good.0, &good.1) <= WARNING);
        let sb = b.do_step(t, h);
        // The one that also reads, is refused, and keeps states.
        for _ in 0..rng.below(4) {
            match rng.below(4) {
                0 => {
                    let _ = outputs(&a);
                }
                1 => {
                    let decoy = inputs(&cfg, &mut tg, t + rng.range(0.1, 1.0), pad);
                    if let Some(f) = set_inputs(&a, &decoy, "other inputs") {
                        return Some(format!("{cfg:?}, step {k}: {f}"));
                    }
                    let _ = outputs(&a);
                }
                2 => {
                    if let Some(f) = refused_call(rng, &a, &good, &bytes) {
                        return Some(format!("{cfg:?}, step {k}: {f}"));
                    }
                }
                _ => bytes = serialized_state(&a),
            }
        }
        if let Some(f) = set_inputs(&a, &good, "the step's inputs") {
            return Some(format!("{cfg:?}, step {k}: {f}"));
        }
        if rng.chance(0.3) {
            let _ = outputs(&a);
        }
        let sa = a.do_step(t, h);
        if sa != sb {
            return Some(format!(
                "{cfg:?}, step {k}: fmi2DoStep gave {sa} and, on the twin, {sb}: {:?} / {:?}",
                last_message(a.env),
                last_message(b.env)
            ));
        }
        if sa > WARNING {
            return None; // both failed alike (the statuses agree): the sequence ends
        }
        let (oa, ob) = (outputs(&a), outputs(&b));
        if oa.0 > WARNING
            || oa
                .1
                .iter()
                .zip(&output_vrs())
                .any(|(x, _)| !f64::from_bits(*x).is_finite())
        {
            return Some(format!(
                "{cfg:?}, step {k}: outputs not finite or not read ({})",
                oa.0
            ));
        }
        if oa != ob {
            let n = oa.1.iter().zip(&ob.1).filter(|(x, y)| x != y).count();
            let first =
                oa.1.iter()
                    .zip(&ob.1)
                    .position(|(x, y)| x != y)
                    .unwrap_or(0);
            let name = variables()
                .iter()
                .filter(|v| v.causality == Causality::Output && v.ty == Type::Real)
                .nth(first)
                .map_or("a Boolean".to_string(), |v| v.name.clone());
            return Some(format!(
                "{cfg:?}, step {k}: {n} outputs differ from the twin's, first {name}"
            ));
        }
        *n_steps += 1;
        t += h;
    }
    forget_messages(a.env);
    forget_messages(b.env);
    None
}

#[test]
fn twins_agree_whatever_one_of_them_was_refused_or_read() {
    let sequences = 16 * crate::scale();
    let mut rng = Rng::new(crate::seed() ^ 0x7417);
    let models = Models::new(&mut rng);
    let mut findings = Vec::new();
    let mut steps = 0;
    let t0 = std::time::Instant::now();
    for seq in 0..sequences {
        match no_panic("twins", || sequence(&mut rng, &models, 30, &mut steps)) {
            Ok(None) => {}
            Ok(Some(f)) | Err(f) => findings.push(format!("sequence {seq}: {f}")),
        }
    }
    report(
        "twins",
        &format!(
            "{sequences} pairs of twins, {steps} steps compared bit for bit, in {:.1} s",
            t0.elapsed().as_secs_f64()
        ),
        &findings,
    );
}
