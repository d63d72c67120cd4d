//! The `model` parameter: model data loaded at fmi2ExitInitializationMode (issue 14, point 1).
//! The FMU the tests link carries the generic gait2392 right leg; `data/subject01_r.json` is a
//! scaled variant of it (OpenSim's subject01), so it loads, and every output then is that
//! model's: checked against the library's own evaluation of the file, bit for bit, and
//! against the built-in model's outputs, which must differ. Files that do not fit are refused
//! at fmi2ExitInitializationMode with a message naming the first difference.
use crate::support::{common, fmi_support};

use fmi_support::*;
use fmi_sys::fmi2::{fmi2FMUstate, fmi2Status, fmi2String};
use myofmu::fmu::exports::*;
use myofmu::fmu::interface::Role;
use myofmu::model::{ExternalLoad, Model, Workspace};
use std::ffi::{CStr, CString};

const H: f64 = 0.01;

fn set_string(f: &Fmu, name: &str, value: &str) -> fmi2Status {
    let v = CString::new(value).unwrap();
    let p: fmi2String = v.as_ptr();
    unsafe { fmi2SetString(f.c, &vr(name), 1, &p) }
}

fn get_string(f: &Fmu, name: &str) -> String {
    let mut p: fmi2String = std::ptr::null();
    assert_eq!(unsafe { fmi2GetString(f.c, &vr(name), 1, &mut p) }, OK);
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
}

/// An instance with `model` set to `path` (None: left at its start value), initialised.
fn with_model(name: &str, path: Option<&str>) -> Fmu {
    let f = Fmu::new(name);
    if let Some(p) = path {
        assert_eq!(set_string(&f, "model", p), OK, "{:?}", f.messages());
    }
    f.init(0.0);
    f
}

fn tmp(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("myofmu_model_file_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn a_scaled_variant_loads_and_every_output_is_its_own() {
    let file = common::data("subject01_r.json");
    let path = file.display().to_string();
    let text = std::fs::read_to_string(&file).unwrap();
    let loaded = with_model("loaded", Some(&path));
    let builtin = with_model("builtin", None);
    assert_eq!(get_string(&loaded, "model"), path);
    assert_eq!(
        get_string(&loaded, "model_hash"),
        myofmu::fmu::interface::model_hash(&text)
    );
    assert_eq!(
        get_string(&builtin, "model_hash"),
        myofmu::fmu::interface::model_hash(myofmu::fmu::EMBEDDED_MODEL)
    );
    assert_ne!(
        get_string(&loaded, "model_hash"),
        get_string(&builtin, "model_hash")
    );
    // The library's own evaluation of the file: inverse dynamics and muscle lengths.
    let model = Model::load(&file).unwrap();
    let mut ws = Workspace::new(&model);
    let nc = model.n_coordinates();
    let (mut max_diff_builtin, mut n) = (0.0f64, 0);
    for k in 0..40 {
        let t = k as f64 * H;
        let (vrs, vals) = inputs_at(t);
        let (mut q, mut qd, mut qdd) = (vec![0.0; nc], vec![0.0; nc], vec![0.0; nc]);
        let mut load = ExternalLoad::default();
        for (&r, &x) in vrs.iter().zip(&vals) {
            match variables()[r as usize].role {
                Role::Q(i) => q[i] = x,
                Role::Qd(i) => qd[i] = x,
                Role::Qdd(i) => qdd[i] = x,
                Role::FootForce(j) => load.force[j] = x,
                Role::FootPoint(j) => load.point[j] = x,
                Role::FootTorque(j) => load.torque[j] = x,
                _ => {}
            }
        }
        model.evaluate(&mut ws, &q, &qd, &qdd, &load);
        let a = loaded.step_with_inputs(t, H);
        let b = builtin.step_with_inputs(t, H);
        let out = output_vrs();
        let at = |name: &str| out.iter().position(|&r| r == vr(name)).unwrap();
        for (l, c) in model.leg_coordinates().iter().enumerate() {
            let i = at(&format!("tau.{}", c.name));
            assert_eq!(a[i].to_bits(), ws.tau[l].to_bits(), "tau.{} at {t}", c.name);
            max_diff_builtin = max_diff_builtin.max((a[i] - b[i]).abs());
        }
        for (m, mu) in model.muscles.iter().enumerate() {
            let i = at(&format!("muscle.{}.length", mu.name));
            assert_eq!(
                a[i].to_bits(),
                ws.length[m].to_bits(),
                "muscle.{}.length",
                mu.name
            );
        }
        assert!(a.iter().all(|x| x.is_finite()));
        n += 1;
    }
    // subject01 is not the generic model: its torques differ (by newton metres).
    assert!(
        max_diff_builtin > 1.0,
        "the loaded model gave the built-in model's torques (largest difference {max_diff_builtin} N m over {n} steps)"
    );
}

#[test]
fn a_relative_path_starts_at_the_resources() {
    let text = std::fs::read_to_string(common::data("subject01_r.json")).unwrap();
    let abs = tmp("subject01_r.json", &text);
    let dir = std::path::Path::new(&abs).parent().unwrap();
    let uri = format!("file://{}", dir.display());
    let env = fresh_env();
    let c = instantiate_raw("relative", &guid(), Some(&uri), env, false).unwrap();
    let f = Fmu { c, env };
    assert_eq!(set_string(&f, "model", "subject01_r.json"), OK);
    f.init(0.0);
    assert_eq!(
        get_string(&f, "model_hash"),
        myofmu::fmu::interface::model_hash(&text)
    );
    // Without a resource location a relative path cannot be resolved: refused, and said so.
    let g = Fmu::new("no_resources");
    assert_eq!(set_string(&g, "model", "subject01_r.json"), OK);
    g.setup(0.0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(g.c) }, ERROR);
    let m = last_message(g.env).unwrap();
    assert!(m.text.contains("relative path"), "{}", m.text);
}

/// Model data that does not fit: the message names the first difference.
#[test]
fn files_that_do_not_fit_are_refused_by_name() {
    let base: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(common::data("subject01_r.json")).unwrap())
            .unwrap();
    let mut no_soleus = base.clone();
    no_soleus["muscles"]
        .as_array_mut()
        .unwrap()
        .retain(|m| m["name"] != "soleus_r");
    let mut knee_range = base.clone();
    for c in knee_range["coordinates"].as_array_mut().unwrap() {
        if c["name"] == "knee_angle_r" {
            c["range"][1] = serde_json::json!(0.5);
        }
    }
    let mut renamed = base.clone();
    renamed["muscles"][3]["name"] = serde_json::json!("my_muscle_r");
    let cases = [
        ("no_soleus.json", no_soleus.to_string(), "soleus_r"),
        ("knee_range.json", knee_range.to_string(), "q.knee_angle_r"),
        ("renamed.json", renamed.to_string(), "my_muscle_r"),
        ("not_json.json", "{ nope".to_string(), "not_json.json"),
    ];
    for (name, text, expect) in cases {
        let p = tmp(name, &text);
        let f = Fmu::new(name);
        assert_eq!(set_string(&f, "model", &p), OK);
        f.setup(0.0);
        assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, ERROR, "{name}");
        let m = last_message(f.env).unwrap();
        assert!(
            m.text.contains("fmi2ExitInitializationMode") && m.text.contains(expect),
            "{name}: {}",
            m.text
        );
    }
    let f = Fmu::new("missing");
    assert_eq!(set_string(&f, "model", "/nonexistent/leg.json"), OK);
    f.setup(0.0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, ERROR);
    assert!(last_message(f.env)
        .unwrap()
        .text
        .contains("/nonexistent/leg.json"));
}

#[test]
fn model_is_fixed_once_stepping_and_model_hash_is_an_output() {
    let f = with_model("fixed", None);
    assert_eq!(set_string(&f, "model", "/tmp/x.json"), ERROR);
    assert!(last_message(f.env).unwrap().text.contains("model"));
    assert_eq!(set_string(&f, "model_hash", "x"), ERROR);
    // A String value reference of a Real.
    let mut p: fmi2String = std::ptr::null();
    assert_eq!(
        unsafe { fmi2GetString(f.c, &vr("tau.knee_angle_r"), 1, &mut p) },
        ERROR
    );
}

/// fmi2Reset puts `model` back at its start value, and the built-in model with it.
#[test]
fn reset_returns_to_the_built_in_model() {
    let path = common::data("subject01_r.json").display().to_string();
    let f = with_model("reset", Some(&path));
    let builtin = with_model("reset_ref", None);
    let loaded_hash = get_string(&f, "model_hash");
    f.step_with_inputs(0.0, H);
    assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
    f.set_real(&[vr("reserve_tolerance")], &[1e6]);
    f.setup(0.0);
    assert_eq!(get_string(&f, "model"), "");
    f.exit_init();
    assert_ne!(get_string(&f, "model_hash"), loaded_hash);
    for k in 0..5 {
        let t = k as f64 * H;
        assert_eq!(
            bits(&f.step_with_inputs(t, H)),
            bits(&builtin.step_with_inputs(t, H))
        );
    }
}

/// A state carries the model it ran (the `model` parameter is in it): restored into an
/// instance running another model, in memory or serialized, it runs its own again and
/// replays bit for bit, and `model` and `model_hash` read as they did. Refused, changing
/// nothing, when the file now holds other model data.
#[test]
fn fmu_states_carry_their_model() {
    let path = common::data("subject01_r.json").display().to_string();
    let a = with_model("state_a", Some(&path));
    for k in 0..5 {
        a.step_with_inputs(k as f64 * H, H);
    }
    let hash = get_string(&a, "model_hash");
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    let buf = unsafe {
        assert_eq!(fmi2GetFMUstate(a.c, &mut s), OK);
        assert_eq!(fmi2SerializedFMUstateSize(a.c, s, &mut size), OK);
        let mut buf = vec![0 as std::ffi::c_char; size];
        assert_eq!(fmi2SerializeFMUstate(a.c, s, buf.as_mut_ptr(), size), OK);
        buf
    };
    let expected: Vec<_> = (5..12)
        .map(|k| bits(&a.step_with_inputs(k as f64 * H, H)))
        .collect();

    // Serialized, into an instance of the built-in model.
    let builtin = with_model("state_builtin", None);
    let mut t: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(builtin.c, buf.as_ptr(), size, &mut t),
            OK,
            "{:?}",
            builtin.messages()
        );
        assert_eq!(
            fmi2SetFMUstate(builtin.c, t),
            OK,
            "{:?}",
            builtin.messages()
        );
    }
    assert_eq!(get_string(&builtin, "model"), path);
    assert_eq!(get_string(&builtin, "model_hash"), hash);
    let got: Vec<_> = (5..12)
        .map(|k| bits(&builtin.step_with_inputs(k as f64 * H, H)))
        .collect();
    assert_eq!(got, expected);

    // In memory, into an instance that runs the built-in model.
    let other = with_model("state_other", None);
    unsafe { assert_eq!(fmi2SetFMUstate(other.c, s), OK) };
    let got: Vec<_> = (5..12)
        .map(|k| bits(&other.step_with_inputs(k as f64 * H, H)))
        .collect();
    assert_eq!(got, expected);

    // The file edited since: the state is refused and the instance runs on as it was.
    let copy = tmp("state_copy.json", &std::fs::read_to_string(&path).unwrap());
    let c = with_model("state_c", Some(&copy));
    for k in 0..3 {
        c.step_with_inputs(k as f64 * H, H);
    }
    let mut cs: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(fmi2GetFMUstate(c.c, &mut cs), OK) };
    let text = std::fs::read_to_string(&copy).unwrap();
    std::fs::write(&copy, text.replacen("\"name\"", "\"name\" ", 1)).unwrap();
    let d = with_model("state_d", None);
    let before = bits(&d.outputs());
    unsafe { assert_eq!(fmi2SetFMUstate(d.c, cs), ERROR) };
    assert!(
        last_message(d.env).unwrap().text.contains("model_hash"),
        "{:?}",
        d.messages()
    );
    assert_eq!(get_string(&d, "model"), "");
    assert_eq!(bits(&d.outputs()), before);
    unsafe {
        assert_eq!(fmi2FreeFMUstate(a.c, &mut s), OK);
        assert_eq!(fmi2FreeFMUstate(builtin.c, &mut t), OK);
        assert_eq!(fmi2FreeFMUstate(c.c, &mut cs), OK);
    }
}

/// A loaded model over a long run, as a stateful FMU must be tested: 3000 steps moving and
/// held still, with fatigue on and the speeds estimated from the q history (`derivatives`
/// 1, the state that carries over steps), every communication step size of a cycle (0.1 ms
/// to 40 ms), FMU states taken and restored in the middle. Every output stays finite and
/// every status OK or Warning; the replay after each rollback equals the first pass bit for
/// bit; and a twin instance that never rolled back gives the same outputs at the same
/// times, so a rollback leaves no trace.
#[test]
fn a_loaded_model_holds_over_long_runs_with_rollbacks_and_every_step_size() {
    let path = common::data("subject01_r.json").display().to_string();
    let start = |name: &str| {
        let f = Fmu::new(name);
        assert_eq!(set_string(&f, "model", &path), OK);
        assert_eq!(
            f.set_integer(&[vr("fatigue_model"), vr("derivatives")], &[1, 1]),
            OK
        );
        f.init(0.0);
        f
    };
    let (a, twin) = (start("long_a"), start("long_twin"));
    let sizes = [1e-3, 1e-4, 2.5e-3, 1e-2, 4e-2, 3.7e-3];
    // Moving for 1000 steps, held still for 1000 (the inputs of one instant), moving again.
    let input_time = |k: usize, t: f64| if (1000..2000).contains(&k) { 0.8 } else { t };
    let step = |f: &Fmu, k: usize, t: f64, h: f64| -> Vec<u64> {
        let (vrs, vals) = inputs_at(input_time(k, t));
        assert_eq!(f.set_real(&vrs, &vals), OK, "{:?}", f.messages());
        let s = f.do_step(t, h);
        assert!(
            s == OK || s == WARNING,
            "step {k} at {t}: {s} {:?}",
            f.messages()
        );
        let out = f.outputs();
        assert!(out.iter().all(|x| x.is_finite()), "step {k} at {t}");
        bits(&out)
    };
    let mut t = 0.0;
    let mut times = vec![];
    for k in 0..3000 {
        times.push((t, sizes[k % sizes.len()]));
        t += sizes[k % sizes.len()];
    }
    let mut rollbacks = 0;
    let mut k = 0;
    while k < 3000 {
        // Every 700 steps: a state, 150 steps, back to the state, the 150 steps again.
        if k % 700 == 350 && k + 150 <= 3000 {
            let mut s: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut s) }, OK);
            let first: Vec<_> = (k..k + 150)
                .map(|j| step(&a, j, times[j].0, times[j].1))
                .collect();
            assert_eq!(unsafe { fmi2SetFMUstate(a.c, s) }, OK);
            let again: Vec<_> = (k..k + 150)
                .map(|j| step(&a, j, times[j].0, times[j].1))
                .collect();
            assert_eq!(first, again, "replay after the rollback at step {k}");
            let twin_out: Vec<_> = (k..k + 150)
                .map(|j| step(&twin, j, times[j].0, times[j].1))
                .collect();
            assert_eq!(again, twin_out, "the twin, steps {k}..{}", k + 150);
            unsafe { fmi2FreeFMUstate(a.c, &mut s) };
            rollbacks += 1;
            k += 150;
            continue;
        }
        let (x, y) = (
            step(&a, k, times[k].0, times[k].1),
            step(&twin, k, times[k].0, times[k].1),
        );
        assert_eq!(x, y, "step {k}");
        k += 1;
    }
    assert_eq!(rollbacks, 4);
    assert_eq!(
        get_string(&a, "model_hash"),
        myofmu::fmu::interface::model_hash(
            &std::fs::read_to_string(common::data("subject01_r.json")).unwrap()
        )
    );
    // The muscles tired over the run (fatigue is really on in the loaded model).
    let soleus = a.real("muscle.soleus_r.fatigue");
    assert!(soleus < 1.0, "soleus capacity {soleus}");
}

/// A slave built for its own model data (`myofmu run`'s) runs those data and refuses the
/// `model` parameter, which swaps in variants of an FMU's built-in model; fmi2Reset keeps its
/// model instead of going back to the FMU's.
#[test]
fn a_slave_of_its_own_model_keeps_it() {
    use myofmu::fmi::{Logger, Phase, Slave, Status};
    use myofmu::fmu::LegApp;
    let text = std::fs::read_to_string(common::data("subject01_r.json")).unwrap();
    let log = Logger::to_sink("own", false, Box::new(|_, _| {}));
    let mut app = LegApp::for_model_json(&text, "subject01_r.json").unwrap();
    let vr = |app: &LegApp, name: &str| {
        app.variables()
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.vr)
            .unwrap()
    };
    assert_eq!(app.setup_experiment(0.0, None, &log), Status::Ok);
    assert!(app.exit_initialization_mode(&log) <= Status::Warning);
    let tau = vr(&app, "tau.knee_angle_r");
    let mut first = [0.0];
    assert_eq!(app.get_real(&[tau], &mut first, &log), Status::Ok);
    assert_eq!(app.reset(&log), Status::Ok);
    assert!(app.exit_initialization_mode(&log) <= Status::Warning);
    let mut again = [0.0];
    app.get_real(&[tau], &mut again, &log);
    assert_eq!(first, again);
    // The model's own torque: not the built-in model's at the same (default) inputs.
    let model = Model::from_json(&text).unwrap();
    let mut ws = Workspace::new(&model);
    let z = vec![0.0; model.n_coordinates()];
    let q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    model.evaluate(&mut ws, &q, &z, &z, &ExternalLoad::default());
    let k =
        model.coordinate_index("knee_angle_r").unwrap() - (model.n_coordinates() - model.n_leg());
    assert_eq!(first[0], ws.tau[k]);

    assert_eq!(app.reset(&log), Status::Ok);
    let path = CString::new(common::data("gait2392_r.json").to_str().unwrap()).unwrap();
    app.set_string(
        &[vr(&app, "model")],
        &[path.as_c_str()],
        Phase::Initialization,
        &log,
    );
    assert_eq!(app.exit_initialization_mode(&log), Status::Error);
}

/// A model that locks a coordinate: the FMU holds it at its locked value, still, whatever the
/// inputs say; the first step whose inputs disagree returns fmi2Warning with one message
/// naming the coordinate, the steps after it (still disagreeing) are fmi2OK; its capacity
/// outputs read 0; rolling back through an FMU state repeats the same outputs and no warning.
#[test]
fn a_locked_coordinate_is_held_and_said_once() {
    let mut model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let i = model.coordinate_index("subtalar_angle_r").unwrap();
    model.coordinates[i].locked = true;
    model.coordinates[i].default_value = 0.05;
    let path = tmp("locked_r.json", &model.to_json());
    let f = Fmu::new("locked");
    assert_eq!(set_string(&f, "model", &path), OK);
    f.setup(0.0);
    let (vrs, vals) = inputs_at(0.0);
    assert_eq!(f.set_real(&vrs, &vals), OK);
    // The inputs at the start already disagree: said once, when first evaluated.
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, WARNING);
    let said = f.messages();
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(
        said[0].text.contains("subtalar_angle_r") && said[0].text.contains("0.05 rad"),
        "{said:?}"
    );
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    let mut kept = vec![];
    for k in 0..20 {
        let t = k as f64 * H;
        let (vrs, vals) = inputs_at(t);
        assert_eq!(f.set_real(&vrs, &vals), OK);
        if k == 10 {
            assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
        }
        let before = f.messages().len();
        let status = f.do_step(t, H);
        let said: Vec<_> = f.messages()[before..].to_vec();
        // The first step commits the evaluation that warned (its status says so again);
        // none of them says it again.
        assert!(said.is_empty(), "step {k}: {said:?}");
        assert_eq!(status, if k == 0 { WARNING } else { OK }, "step {k}");
        assert_eq!(f.real("leg.q.subtalar_angle_r"), 0.05);
        assert_eq!(f.real("leg.qd.subtalar_angle_r"), 0.0);
        assert_eq!(f.real("tau_max.subtalar_angle_r"), 0.0);
        assert_eq!(f.real("reserve.subtalar_angle_r"), 0.0);
        assert!(f.real("tau_max.ankle_angle_r") > 1.0);
        if k >= 10 {
            kept.push(bits(&f.outputs()));
        }
    }
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, state) }, OK);
    for k in 10..20 {
        let t = k as f64 * H;
        let (vrs, vals) = inputs_at(t);
        assert_eq!(f.set_real(&vrs, &vals), OK);
        assert_eq!(f.do_step(t, H), OK, "{:?}", f.messages());
        assert_eq!(
            bits(&f.outputs()),
            kept[k - 10],
            "step {k} after the rollback"
        );
    }
    unsafe { fmi2FreeFMUstate(f.c, &mut state) };
}
