//! Shared by the tests/fmi_*.rs tests: drives the exported FMI functions through the rlib,
//! as an importer would, and captures logger messages per instance.

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use fmi_sys::fmi2::*;
use myofmu::fmu::exports::*;

#[allow(unused_imports)]
pub use fmi_sys::fmi2::{
    fmi2Status_fmi2Error as ERROR, fmi2Status_fmi2OK as OK, fmi2Status_fmi2Warning as WARNING,
};

#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub env: usize,
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    /// As printf would print it (the FMU doubles `%`).
    pub text: String,
    /// Order of arrival over all instances.
    pub seq: usize,
}

static MESSAGES: Mutex<Vec<Message>> = Mutex::new(Vec::new());
static NEXT_ENV: AtomicUsize = AtomicUsize::new(1);
static SEQ: AtomicUsize = AtomicUsize::new(0);

/// The importer's logger. fmi2CallbackLogger is variadic; this one takes no variadic
/// arguments (the FMU passes none), which the x86-64 and AArch64 Linux calling conventions
/// make a compatible callee. It undoes the one printf escape the FMU uses, `%%`.
unsafe extern "C" fn capture(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let s = |p: fmi2String| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    let text = s(message);
    assert!(
        !text.replace("%%", "").contains('%'),
        "unescaped % in a printf format: {text}"
    );
    let mut all = MESSAGES.lock().unwrap();
    let seq = SEQ.fetch_add(1, Ordering::Relaxed);
    all.push(Message {
        seq,
        env: env as usize,
        instance: s(instance),
        status,
        category: s(category),
        text: text.replace("%%", "%"),
    });
}

pub fn logger() -> fmi2CallbackLogger {
    crate::variadic_logger::variadic(capture)
}

/// The capturing logger with componentEnvironment `env` (see [`messages`]).
pub fn callbacks(env: usize) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        componentEnvironment: env as *mut c_void,
        ..callbacks_with(logger())
    }
}

/// Callbacks with `logger` (`None`: the FMU logs nothing), no memory functions, no
/// stepFinished and a null componentEnvironment: what an importer that keeps no context passes.
pub fn callbacks_with(logger: fmi2CallbackLogger) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

pub fn fresh_env() -> usize {
    NEXT_ENV.fetch_add(1, Ordering::Relaxed)
}

/// Messages logged with this componentEnvironment.
pub fn messages(env: usize) -> Vec<Message> {
    MESSAGES
        .lock()
        .unwrap()
        .iter()
        .filter(|m| m.env == env)
        .cloned()
        .collect()
}

/// The newest message logged with this componentEnvironment (searched from the end: cheap
/// however many messages other instances logged before).
pub fn last_message(env: usize) -> Option<Message> {
    MESSAGES
        .lock()
        .unwrap()
        .iter()
        .rev()
        .find(|m| m.env == env)
        .cloned()
}

/// Forgets the messages of this componentEnvironment (long fuzz runs).
pub fn forget_messages(env: usize) {
    MESSAGES.lock().unwrap().retain(|m| m.env != env);
}

pub fn guid() -> CString {
    CString::new(myofmu::fmu::GUID).unwrap()
}

/// The variable table, built once (parsing the model data each time is slow in debug builds).
pub fn variables() -> &'static [myofmu::fmu::interface::Variable] {
    static VARS: std::sync::OnceLock<Vec<myofmu::fmu::interface::Variable>> =
        std::sync::OnceLock::new();
    VARS.get_or_init(myofmu::fmu::variables)
}

pub fn spec() -> &'static myofmu::fmu::interface::Spec {
    static SPEC: std::sync::OnceLock<myofmu::fmu::interface::Spec> = std::sync::OnceLock::new();
    SPEC.get_or_init(myofmu::fmu::embedded_spec)
}

pub fn vr(name: &str) -> u32 {
    variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// Instantiates with the given resource location and logging flag; `None` if NULL came back.
pub fn instantiate_raw(
    name: &str,
    guid: &CStr,
    resources: Option<&str>,
    env: usize,
    logging_on: bool,
) -> Option<fmi2Component> {
    let name = CString::new(name).unwrap();
    let res = resources.map(|r| CString::new(r).unwrap());
    let cb = callbacks(env);
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
            &cb,
            0,
            logging_on as fmi2Boolean,
        )
    };
    (!c.is_null()).then_some(c)
}

/// One instance, freed on drop.
pub struct Fmu {
    pub c: fmi2Component,
    pub env: usize,
}

// The tests move instances between threads as an importer may; the FMU allows that.
unsafe impl Send for Fmu {}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

impl Fmu {
    pub fn new(name: &str) -> Fmu {
        let env = fresh_env();
        let c = instantiate_raw(name, &guid(), None, env, false)
            .unwrap_or_else(|| panic!("instantiate failed: {:?}", messages(env)));
        let f = Fmu { c, env };
        // The synthetic motions of `inputs_at` ask more than the muscles can give; the glue
        // tests are not about that, so the infeasibility warning is kept out of their way
        // (tests/fmi_muscles.rs checks it).
        assert_eq!(f.set_real(&[vr("reserve_tolerance")], &[1e6]), OK);
        f
    }

    /// An instance with every parameter at its start value.
    pub fn with_defaults(name: &str) -> Fmu {
        let env = fresh_env();
        let c = instantiate_raw(name, &guid(), None, env, false)
            .unwrap_or_else(|| panic!("instantiate failed: {:?}", messages(env)));
        Fmu { c, env }
    }

    pub fn messages(&self) -> Vec<Message> {
        messages(self.env)
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_real(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }

    pub fn outputs(&self) -> Vec<f64> {
        let (s, v) = self.get_real(&output_vrs());
        assert_eq!(s, OK, "{:?}", self.messages());
        v
    }

    /// One Real variable by name (asserts fmi2OK).
    pub fn real(&self, name: &str) -> f64 {
        let (s, v) = self.get_real(&[vr(name)]);
        assert_eq!(s, OK, "{name}: {:?}", self.messages());
        v[0]
    }

    /// Sets one Real variable by name (asserts fmi2OK).
    pub fn set(&self, name: &str, x: f64) {
        assert_eq!(
            self.set_real(&[vr(name)], &[x]),
            OK,
            "{name}: {:?}",
            self.messages()
        );
    }

    /// One Boolean variable by name (asserts fmi2OK).
    pub fn boolean(&self, name: &str) -> bool {
        let r = vr(name);
        let mut v: fmi_sys::fmi2::fmi2Boolean = -1;
        assert_eq!(unsafe { fmi2GetBoolean(self.c, &r, 1, &mut v) }, OK);
        v != 0
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn setup(&self, t0: f64) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, t0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
        }
    }

    pub fn exit_init(&self) {
        assert_eq!(
            unsafe { fmi2ExitInitializationMode(self.c) },
            OK,
            "{:?}",
            self.messages()
        );
    }

    pub fn init(&self, t0: f64) {
        self.setup(t0);
        self.exit_init();
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }

    /// Sets the trial inputs for time t, steps to t + h and returns all outputs.
    pub fn step_with_inputs(&self, t: f64, h: f64) -> Vec<f64> {
        let (vrs, vals) = inputs_at(t);
        assert_eq!(self.set_real(&vrs, &vals), OK, "{:?}", self.messages());
        assert_eq!(self.do_step(t, h), OK, "{:?}", self.messages());
        self.outputs()
    }
}

/// The Real outputs.
pub fn output_vrs() -> Vec<u32> {
    use myofmu::fmu::interface::{Causality, Type};
    variables()
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == Type::Real)
        .map(|v| v.vr)
        .collect()
}

/// A smooth movement within the coordinates' ranges, with a foot load, at time t.
pub fn inputs_at(t: f64) -> (Vec<u32>, Vec<f64>) {
    use myofmu::fmu::interface::Role;
    let spec = spec();
    let mut vrs = Vec::new();
    let mut vals = Vec::new();
    for v in variables() {
        let x = match v.role {
            Role::Q(i) => {
                let c = &spec.coordinates[i];
                let mid = 0.5 * (c.range[0] + c.range[1]);
                let amp = 0.25 * (c.range[1] - c.range[0]).min(1.0);
                mid + amp * (6.0 * t + i as f64).sin()
            }
            Role::Qd(i) => 0.3 * (5.0 * t + i as f64).cos(),
            Role::Qdd(i) => 2.0 * (4.0 * t + i as f64).sin(),
            Role::FootForce(k) => [30.0, 700.0 + 100.0 * (7.0 * t).sin(), -10.0][k],
            Role::FootPoint(k) => [0.1 + 0.2 * t, 0.0, 0.05][k],
            Role::FootTorque(k) => [0.0, 2.0 * t, 0.0][k],
            _ => continue,
        };
        vrs.push(v.vr);
        vals.push(x);
    }
    (vrs, vals)
}

pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

pub fn c_strings(v: &[&str]) -> (Vec<CString>, Vec<*const c_char>) {
    let owned: Vec<CString> = v.iter().map(|s| CString::new(*s).unwrap()).collect();
    let ptrs = owned.iter().map(|s| s.as_ptr()).collect();
    (owned, ptrs)
}

/// The cdylib built with the rlib the tests link: rustc writes both into target/<profile>/deps
/// (where the test executables are); `cargo build` also copies it one level up.
pub fn cdylib() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    [deps, deps.parent().unwrap()]
        .iter()
        .map(|d| d.join("libmyofmu.so"))
        .find(|p| p.exists())
        .unwrap_or_else(|| panic!("libmyofmu.so not found in or above {}", deps.display()))
}

/// The serialized bytes of a state of `f` taken now (asserts fmi2OK throughout).
pub fn serialized_state(f: &Fmu) -> Vec<u8> {
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK);
        assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut size), OK);
        let mut buf = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr() as *mut _, size),
            OK
        );
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), OK);
        buf
    }
}
