//! The reliability of the new modes (issue 29): each of the seven findings of the fuzzing
//! campaign as a test that failed on the code it was found on.
//! 1. a serialized state whose size claims more than it holds is refused, reading nothing
//!    past the state (it crashed);
//! 2. a `model` that is no regular file (FIFO, device, folder), is too large or is no text is
//!    refused at once (a FIFO hung fmi2ExitInitializationMode, /dev/zero ran out of memory);
//! 3. outputs do not depend on when they were read (a read in initialization mode left the
//!    pad's settings out of every later step);
//! 4. a setter that returns fmi2Error changes nothing (fmi2SetString applied `model` after
//!    refusing an element before it);
//! 5. the pad pressed at the limit of its normal force degrades to reserves and a warning
//!    (the static optimisation returned fmi2Error);
//! 6. a zero direction that would drop a requested force, and a model whose side contradicts
//!    its names, are refused by name (they switched the force off without a word);
//! 7. the `model` parameter and stopTime are in the FMU state (a rollback lost them).
use std::ffi::{CStr, CString};
use std::time::Duration;

use crate::support::{common, fmi_support};
use fmi_support::*;
use fmi_sys::fmi2::{fmi2FMUstate, fmi2Status, fmi2String};
use myofmu::fmu::exports::*;

const H: f64 = 0.01;

fn set_strings(f: &Fmu, names: &[&str], values: &[Option<&str>]) -> fmi2Status {
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let owned: Vec<Option<CString>> = values
        .iter()
        .map(|v| v.map(|s| CString::new(s).unwrap()))
        .collect();
    let ptrs: Vec<fmi2String> = owned
        .iter()
        .map(|v| v.as_ref().map_or(std::ptr::null(), |c| c.as_ptr()))
        .collect();
    unsafe { fmi2SetString(f.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) }
}

fn get_string(f: &Fmu, name: &str) -> String {
    let mut p: fmi2String = std::ptr::null();
    assert_eq!(unsafe { fmi2GetString(f.c, &vr(name), 1, &mut p) }, OK);
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
}

fn tmp_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("myofmu_reliability_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Finding 1. The bytes end where a page the process may not read begins: reading one byte
/// past them is a segmentation fault, as it was for the size one byte too large.
#[test]
fn a_serialized_state_is_read_no_further_than_its_header_says() {
    let f = Fmu::new("envelope");
    f.init(0.0);
    for k in 0..3 {
        f.step_with_inputs(k as f64 * H, H);
    }
    let bytes = serialized_state(&f);
    let page = 4096usize;
    let pages = bytes.len().div_ceil(page) + 1;
    unsafe {
        let base = libc::mmap(
            std::ptr::null_mut(),
            pages * page,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
            -1,
            0,
        ) as *mut u8;
        assert_ne!(base as *mut libc::c_void, libc::MAP_FAILED);
        let guard = base.add((pages - 1) * page);
        assert_eq!(libc::mprotect(guard as *mut _, page, libc::PROT_NONE), 0);
        let at = guard.sub(bytes.len());
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), at, bytes.len());
        let mut t: fmi2FMUstate = std::ptr::null_mut();
        for extra in [1usize, 7, 4096, usize::MAX - bytes.len()] {
            assert_eq!(
                fmi2DeSerializeFMUstate(f.c, at as *const _, bytes.len() + extra, &mut t),
                ERROR,
                "size {} more",
                extra
            );
            assert!(t.is_null());
        }
        let m = last_message(f.env).unwrap();
        assert!(m.text.contains("too long"), "{m:?}");
        // A header that claims a longer payload than the size: truncated, nothing read past.
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, at as *const _, bytes.len() - 1, &mut t),
            ERROR
        );
        assert!(last_message(f.env).unwrap().text.contains("truncated"));
        // Shorter than the header itself.
        let tail = guard.sub(5);
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, tail as *const _, 5, &mut t),
            ERROR
        );
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, at as *const _, bytes.len(), &mut t),
            OK,
            "{:?}",
            f.messages()
        );
        assert_eq!(fmi2FreeFMUstate(f.c, &mut t), OK);
        libc::munmap(base as *mut _, pages * page);
    }
}

/// fmi2ExitInitializationMode with `model` = `path`, on a thread of its own: its status and
/// last message, or None if it had not returned within 20 s (it hangs).
fn exit_init_with_model(path: &str) -> Option<(fmi2Status, String)> {
    let path = path.to_string();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let f = Fmu::new("model_file");
        f.setup(0.0);
        assert_eq!(set_strings(&f, &["model"], &[Some(&path)]), OK);
        let s = unsafe { fmi2ExitInitializationMode(f.c) };
        let _ = tx.send((s, last_message(f.env).map(|m| m.text).unwrap_or_default()));
    });
    rx.recv_timeout(Duration::from_secs(20)).ok()
}

/// Finding 2.
#[test]
fn a_model_file_that_is_no_model_data_is_refused_at_once() {
    let dir = tmp_dir();
    let fifo = dir.join("leg.fifo");
    let _ = std::fs::remove_file(&fifo);
    let c = CString::new(fifo.to_str().unwrap()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let huge = dir.join("huge.json");
    let file = std::fs::File::create(&huge).unwrap();
    file.set_len(myofmu::fmu::model_file::MAX_MODEL_BYTES + 1)
        .unwrap();
    let latin1 = dir.join("latin1.json");
    std::fs::write(&latin1, b"{\"name\": \"Schl\xfcssel\"}").unwrap();
    let truncated = dir.join("truncated.json");
    let text = std::fs::read_to_string(common::data("gait2392_r.json")).unwrap();
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    let other_side = common::data("gait2392_l.json");
    for (path, says) in [
        (fifo.to_str().unwrap(), "not a regular file"),
        ("/dev/zero", "not a regular file"),
        ("/dev/urandom", "not a regular file"),
        (dir.to_str().unwrap(), "a folder"),
        (huge.to_str().unwrap(), "bytes model data may have"),
        (latin1.to_str().unwrap(), "not UTF-8"),
        (truncated.to_str().unwrap(), "model ="),
        (other_side.to_str().unwrap(), "does not fit"),
    ] {
        let (s, msg) = exit_init_with_model(path)
            .unwrap_or_else(|| panic!("model = {path}: fmi2ExitInitializationMode hangs"));
        assert_eq!(s, ERROR, "model = {path}: {msg}");
        assert!(msg.contains(says), "model = {path}: {msg}");
        assert!(
            msg.contains(path),
            "model = {path}: the message names it: {msg}"
        );
    }
}

/// The pad pressed from a seated posture, foot_load 1 (every parameter set in
/// initialization mode).
fn pad_fmu(name: &str) -> Fmu {
    let f = Fmu::new(name);
    f.setup(0.0);
    assert_eq!(
        f.set_integer(&[vr("foot_load"), vr("criterion")], &[1, 5]),
        OK
    );
    f.set("seat.max_force", 800.0);
    pad_inputs(&f, 0.0);
    f
}

fn pad_inputs(f: &Fmu, t: f64) {
    let a = (-15.0f64).to_radians();
    for (name, x) in [
        ("q.pelvis_tilt", -0.2),
        ("q.pelvis_ty", 0.4),
        ("q.hip_flexion_r", 1.9 + 0.1 * (5.0 * t).sin()),
        ("q.knee_angle_r", -1.0 - 0.2 * (5.0 * t).sin()),
        ("q.ankle_angle_r", -0.1),
        ("qd.hip_flexion_r", 0.5 * (5.0 * t).cos()),
        ("qd.knee_angle_r", -(5.0 * t).cos()),
        ("pad.normal.x", a.cos()),
        ("pad.normal.y", a.sin()),
        ("pad.normal_force", 150.0 + 50.0 * (3.0 * t).sin()),
    ] {
        f.set(name, x);
    }
}

fn run(f: &Fmu, k0: usize, k1: usize) -> Vec<Vec<u64>> {
    (k0..k1)
        .map(|k| {
            let t = k as f64 * H;
            pad_inputs(f, t);
            assert_eq!(f.do_step(t, H), OK, "{:?}", f.messages());
            bits(&f.outputs())
        })
        .collect()
}

/// Finding 3: a twin that reads its outputs in initialization mode, and between two settings
/// of the inputs of a step, gives the outputs of one that never does, bit for bit; so does a
/// state taken right after fmi2ExitInitializationMode.
#[test]
fn outputs_do_not_depend_on_when_they_are_read() {
    let quiet = pad_fmu("quiet");
    quiet.exit_init();
    let first = bits(&quiet.outputs());
    let quiet_steps = run(&quiet, 0, 12);

    let reader = pad_fmu("reader");
    let _ = reader.outputs(); // in initialization mode
    reader.exit_init();
    assert_eq!(bits(&reader.outputs()), first);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(reader.c, &mut s), OK) };
    let steps: Vec<Vec<u64>> = (0..12)
        .map(|k| {
            let t = k as f64 * H;
            // Other inputs first, read, then the step's own.
            pad_inputs(&reader, t + 0.3);
            let _ = reader.outputs();
            pad_inputs(&reader, t);
            assert_eq!(reader.do_step(t, H), OK);
            bits(&reader.outputs())
        })
        .collect();
    assert_eq!(steps, quiet_steps, "reading changed the outputs");
    unsafe { assert_eq!(fmi2SetFMUstate(reader.c, s), OK) };
    assert_eq!(bits(&reader.outputs()), first);
    assert_eq!(
        run(&reader, 0, 12),
        quiet_steps,
        "the state replays differently"
    );
    unsafe { assert_eq!(fmi2FreeFMUstate(reader.c, &mut s), OK) };
}

/// Finding 4, for every setter: the call that returns fmi2Error changes nothing, wherever in
/// its arrays the refused element stands.
#[test]
fn a_refused_set_changes_nothing() {
    let path = common::data("subject01_r.json").display().to_string();
    let f = Fmu::new("refused");
    f.setup(0.0);
    // A Real's value reference in a String call, before and after a good element.
    assert_eq!(
        set_strings(
            &f,
            &["fatigue_threshold", "model"],
            &[Some("x"), Some(&path)]
        ),
        ERROR
    );
    assert_eq!(
        set_strings(
            &f,
            &["model", "fatigue_threshold"],
            &[Some(&path), Some("x")]
        ),
        ERROR
    );
    // A NULL after a good element.
    assert_eq!(
        set_strings(&f, &["model", "model"], &[Some(&path), None]),
        ERROR
    );
    assert!(last_message(f.env)
        .unwrap()
        .text
        .contains("value[1] is NULL"));
    assert_eq!(get_string(&f, "model"), "");
    // Integers: a good value, then one out of range.
    let crit = [vr("criterion"), vr("tendon")];
    let mut before = [0; 2];
    unsafe { fmi2GetInteger(f.c, crit.as_ptr(), 2, before.as_mut_ptr()) };
    assert_eq!(f.set_integer(&crit, &[2, 7]), ERROR);
    let mut after = [0; 2];
    unsafe { fmi2GetInteger(f.c, crit.as_ptr(), 2, after.as_mut_ptr()) };
    assert_eq!(before, after);
    // Reals: a good parameter, then NaN.
    let before = f.real("fatigue_threshold");
    assert_eq!(
        f.set_real(
            &[vr("fatigue_threshold"), vr("q.knee_angle_r")],
            &[0.3, f64::NAN]
        ),
        ERROR
    );
    assert_eq!(f.real("fatigue_threshold"), before);
    f.exit_init();
    assert_eq!(get_string(&f, "model_hash"), myofmu::fmu::MODEL_HASH);
}

/// Finding 5: the foot_load 1 pad pressed with a normal force close to its limit, at the
/// postures the campaign met it: reserves, `feasible` false and a warning, for criteria 2
/// and 5 and every step.
#[test]
fn a_pad_pressed_at_its_limit_takes_reserves_and_warns() {
    for criterion in [2, 5] {
        let f = Fmu::with_defaults(&format!("limit_{criterion}"));
        f.setup(0.0);
        assert_eq!(
            f.set_integer(&[vr("foot_load"), vr("criterion")], &[1, criterion]),
            OK
        );
        pad_inputs(&f, 0.0);
        f.exit_init();
        for k in 0..40 {
            let t = k as f64 * H;
            pad_inputs(&f, t);
            f.set("pad.normal_force", 99_150.0 + 20.0 * k as f64);
            let s = f.do_step(t, H);
            assert!(
                s == OK || s == WARNING,
                "criterion {criterion}, step {k}: {s} {:?}",
                last_message(f.env)
            );
            assert!(!f.boolean("feasible"), "criterion {criterion}, step {k}");
            assert!(f.outputs().iter().all(|x| x.is_finite()));
        }
        assert!(f
            .messages()
            .iter()
            .any(|m| m.status == WARNING && m.text.contains("reserve")));
    }
}

/// Finding 6.
#[test]
fn a_zero_direction_that_would_drop_a_force_is_refused_by_name() {
    // The pad's normal: an output read and the step are refused naming it; a read or a step
    // that did not happen leaves the instance in the Error state, and the state before it
    // goes on.
    let f = pad_fmu("zero_pad");
    f.exit_init();
    let before = bits(&f.outputs());
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK) };
    let names_it = |f: &Fmu| {
        let m = last_message(f.env).unwrap().text;
        assert!(
            m.contains("pad.normal") && m.contains("pad.normal_force"),
            "{m}"
        );
    };
    for a in ["x", "y", "z"] {
        f.set(&format!("pad.normal.{a}"), 0.0);
    }
    assert_eq!(f.get_real(&[vr("tau.hip_flexion_r")]).0, ERROR);
    names_it(&f);
    unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
    assert_eq!(bits(&f.outputs()), before);
    for a in ["x", "y", "z"] {
        f.set(&format!("pad.normal.{a}"), 0.0);
    }
    assert_eq!(f.do_step(0.0, H), ERROR);
    names_it(&f);
    unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), OK) };
    assert_eq!(bits(&f.outputs()), before);
    assert_eq!(f.do_step(0.0, H), OK, "{:?}", f.messages());
    unsafe { assert_eq!(fmi2FreeFMUstate(f.c, &mut s), OK) };
    // With no force asked, a zero normal is fine.
    for a in ["x", "y", "z"] {
        f.set(&format!("pad.normal.{a}"), 0.0);
    }
    f.set("pad.normal_force", 0.0);
    assert_eq!(f.do_step(H, H), OK, "{:?}", f.messages());

    // The seat's normal: fmi2ExitInitializationMode fails naming it.
    let g = Fmu::new("zero_seat");
    g.setup(0.0);
    g.set("seat.max_force", 500.0);
    for a in ["x", "y", "z"] {
        g.set(&format!("seat.normal.{a}"), 0.0);
    }
    assert_eq!(unsafe { fmi2ExitInitializationMode(g.c) }, ERROR);
    assert!(last_message(g.env).unwrap().text.contains("seat.normal"));

    // A model whose side contradicts its names.
    let text = std::fs::read_to_string(common::data("gait2392_r.json")).unwrap();
    let wrong = text.replacen("\"side\": \"r\"", "\"side\": \"l\"", 1);
    assert_ne!(wrong, text, "the model data name their side");
    let p = tmp_dir().join("side_l_names_r.json");
    std::fs::write(&p, wrong).unwrap();
    let (s, msg) = exit_init_with_model(p.to_str().unwrap()).expect("returns");
    assert_eq!(s, ERROR);
    assert!(msg.contains("side"), "{msg}");
}

/// Finding 7: `model` set in initialization mode and stopTime come back with the state, in
/// memory after fmi2Reset and serialized into a fresh instance.
#[test]
fn the_model_parameter_and_stop_time_are_in_the_fmu_state() {
    let path = common::data("subject01_r.json").display().to_string();
    let text = std::fs::read_to_string(&path).unwrap();
    let f = Fmu::new("state_model");
    unsafe { assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 0.05), OK) };
    unsafe { assert_eq!(fmi2EnterInitializationMode(f.c), OK) };
    assert_eq!(set_strings(&f, &["model"], &[Some(&path)]), OK);
    let bytes = serialized_state(&f);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK);
        assert_eq!(fmi2Reset(f.c), OK);
        assert_eq!(fmi2SetFMUstate(f.c, s), OK);
    }
    assert_eq!(get_string(&f, "model"), path);
    f.exit_init();
    assert_eq!(
        get_string(&f, "model_hash"),
        myofmu::fmu::interface::model_hash(&text)
    );
    for k in 0..5 {
        assert_eq!(f.do_step(k as f64 * H, H), OK);
    }
    assert_eq!(
        f.do_step(0.05, H),
        ERROR,
        "stopTime came back with the state"
    );

    let g = Fmu::new("state_model_fresh");
    let mut t: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bytes.as_ptr() as *const _, bytes.len(), &mut t),
            OK,
            "{:?}",
            g.messages()
        );
        assert_eq!(fmi2SetFMUstate(g.c, t), OK);
    }
    assert_eq!(get_string(&g, "model"), path);
    g.exit_init();
    assert_eq!(
        get_string(&g, "model_hash"),
        myofmu::fmu::interface::model_hash(&text)
    );
    for k in 0..5 {
        assert_eq!(g.do_step(k as f64 * H, H), OK);
    }
    assert_eq!(g.do_step(0.05, H), ERROR);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), OK);
        assert_eq!(fmi2FreeFMUstate(g.c, &mut t), OK);
    }
}
