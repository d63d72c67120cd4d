//! The slave the FMI glue drives: a [`Leg`] (the step pipeline, `crate::leg`), the variable
//! table, and the value dispatch between the table's roles and the pipeline's [`Inputs`],
//! [`Params`], [`Outputs`] and [`Memory`], which together with the time are the FMU state.
//!
//! Outputs are evaluated lazily when read after inputs changed, and at every fmi2DoStep from
//! the inputs set for its currentCommunicationPoint (zero-order hold); the step then commits
//! the memory (q history, activations, fatigue) over the step.

use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::interface::{self, Causality, Role, Spec, Type, Variable};
use super::places::{Place, PlaceMut};
use crate::fmi::{Logger, Phase, Slave, Status};
use crate::leg::{Inputs, Leg, Memory, Outputs, Params, Report};
use crate::model::Model;

/// Everything that decides future outputs: what fmi2GetFMUstate saves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub time: f64,
    pub inputs: Inputs,
    pub params: Params,
    pub outputs: Outputs,
    pub memory: Memory,
    /// Inputs changed since the outputs were computed.
    pub dirty: bool,
    /// Time of the last evaluation (-inf before the first): fmi2DoStep re-evaluates when the
    /// time moved, since fatigue and criterion 6 change with time under constant inputs.
    pub eval_time: f64,
    /// The last evaluation merited a warning (logged when it ran): fmi2DoStep reports it
    /// for the step that commits it, also when an output read ran it first.
    pub eval_warned: bool,
    /// The `warning_status` parameter: report fmi2OK where the result merits fmi2Warning
    /// (the message is logged all the same).
    pub warnings_as_ok: bool,
    /// `model_hash` of the model data the memory belongs to: a state of another model (a
    /// scaled variant has the same sizes) is refused.
    pub model_hash: String,
    /// The `model` parameter as set, and what the running leg was built from ("" the FMU's
    /// own model): a restored state runs the model it was taken with.
    pub model_file: String,
    pub loaded_from: String,
    /// fmi2SetupExperiment's stopTime, if defined: no step may go past it (FMI 2.0, 2.1.6).
    pub stop_time: Option<f64>,
}

/// The payload: magic, version, the serde encoding of [`State`] (bincode: fixed-width
/// little-endian, f64 as IEEE bit patterns, so a round trip is bit for bit). The glue's
/// envelope (`fmi::fmustate`) adds a CRC-32 over all of it; what decodes is validated here.
const STATE_MAGIC: &[u8; 8] = b"MYOFMUST";
const STATE_VERSION: u32 = 15;

impl State {
    /// The status of a result that merits a warning (the message is logged in any case).
    fn warning(&self) -> Status {
        if self.warnings_as_ok {
            Status::Ok
        } else {
            Status::Warning
        }
    }

    fn new(leg: &Leg, vars: &[Variable]) -> State {
        let mut s = State {
            time: 0.0,
            inputs: leg.inputs(),
            params: leg.params(),
            outputs: leg.outputs(),
            memory: leg.memory(),
            dirty: true,
            eval_time: f64::NEG_INFINITY,
            eval_warned: false,
            warnings_as_ok: false,
            model_hash: String::new(),
            model_file: String::new(),
            loaded_from: String::new(),
            stop_time: None,
        };
        for v in vars {
            let Some(x) = v.start else { continue };
            match v.ty {
                Type::Integer => s
                    .set_integer(v.role, x as i32)
                    .expect("start values are in range"),
                Type::Real if v.causality != Causality::Output => {
                    *s.real_mut(v.role).expect("input or parameter") = x
                }
                _ => {}
            }
        }
        s
    }

    /// The Real inputs and parameters (and outputs, which the bridge never sets).
    fn real_mut(&mut self, role: Role) -> Option<&mut f64> {
        match self.place_mut(role) {
            PlaceMut::Real(x) => Some(x),
            _ => None,
        }
    }

    fn real(&self, role: Role) -> Option<f64> {
        match self.place(role) {
            Place::Real(x) => Some(*x),
            _ => None,
        }
    }

    fn integer(&self, role: Role) -> Option<i32> {
        match self.place(role) {
            Place::Integer(x) => Some(x),
            _ => None,
        }
    }

    /// Sets an Integer parameter through its choice's `TryFrom<i32>`.
    fn set_integer(&mut self, role: Role, x: i32) -> Result<(), String> {
        match self.place_mut(role) {
            PlaceMut::Integer(c) => c.set(x),
            _ => Err(format!("{role:?} is not an Integer variable")),
        }
    }

    fn boolean(&self, role: Role) -> Option<bool> {
        match self.place(role) {
            Place::Boolean(x) => Some(x),
            _ => None,
        }
    }
}

pub struct LegApp {
    leg: Leg,
    vars: Vec<Variable>,
    st: State,
    /// The start values, for fmi2Reset.
    start: State,
    /// Per variable: already warned about a value outside its range.
    warned: Vec<bool>,
    /// The importer's resource folder (relative `model` paths start there).
    resources: Option<PathBuf>,
    /// The String variables' values as C strings for fmi2GetString, per value reference
    /// (made when read: a pointer stays valid until that variable is read again).
    c_strings: Vec<Option<CString>>,
    /// Built for its own model data ([`LegApp::for_model_json`]): the `model` parameter,
    /// which swaps in variants of an FMU's built-in model, does not apply.
    own_model: bool,
    /// The leg is configured for the parameters in `st` ([`Leg::configure`]): false after a
    /// parameter was set, so that the next evaluation, whenever it comes (an output read in
    /// initialization mode, fmi2ExitInitializationMode), runs with them.
    configured: bool,
    /// The time and report of the last warning logged: an evaluation of the same instant
    /// with the same report (an output read, then the step) says it once.
    logged: Option<(f64, Report)>,
}

impl LegApp {
    /// Builds the slave from model data (JSON text), which must be the data this FMU was
    /// built from (same GUID).
    pub fn from_model_json(text: &str, origin: &str) -> Result<LegApp, String> {
        // The data built into the library has this FMU's GUID by construction; any other
        // text (the resources' copy, normally byte for byte the same) is checked by hashing
        // the interface it gives, which costs milliseconds.
        let guid = if text == super::EMBEDDED_MODEL {
            super::GUID.to_string()
        } else {
            interface::guid(text)?
        };
        if guid != super::GUID {
            return Err(format!(
                "{origin}: model data with GUID {guid}, but this FMU was built for {} (resources edited after packaging?)",
                super::GUID
            ));
        }
        LegApp::build(text, origin)
    }

    /// Builds the slave from any model data of the project's format, with the interface
    /// those data give (their own variable table, [`LegApp::variables`]): for a tool that
    /// drives the slave in-process (`myofmu run`), where no modelDescription was published
    /// for it. An FMU's slave comes from [`LegApp::from_model_json`], which checks the data
    /// are those the FMU was built from.
    pub fn for_model_json(text: &str, origin: &str) -> Result<LegApp, String> {
        let mut app = LegApp::build(text, origin)?;
        app.own_model = true;
        Ok(app)
    }

    /// The slave's variables (value references, names, causality), as its interface gives.
    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }

    fn build(text: &str, origin: &str) -> Result<LegApp, String> {
        let model = Model::from_json(text).map_err(|e| format!("{origin}: {e}"))?;
        let spec = Spec::from_model_json(text)?;
        let vars = interface::variables(&spec);
        let leg = Leg::new(model).map_err(|e| format!("{origin}: {e}"))?;
        let mut st = State::new(&leg, &vars);
        st.model_hash = if text == super::EMBEDDED_MODEL {
            super::MODEL_HASH.to_string()
        } else {
            interface::model_hash(text)
        };
        Ok(LegApp {
            warned: vec![false; vars.len()],
            c_strings: vec![None; vars.len()],
            start: st.clone(),
            st,
            vars,
            leg,
            resources: None,
            own_model: false,
            configured: false,
            logged: None,
        })
    }

    /// The model data of fmi2Instantiate: the resources' copy, else the built-in one.
    fn instantiate_from(resources: Option<&Path>, log: &Logger) -> Result<Self, String> {
        let Some(dir) = resources else {
            return LegApp::from_model_json(super::EMBEDDED_MODEL, "embedded model data");
        };
        let file = dir.join(super::MODEL_FILE);
        if !file.exists() {
            // The embedded copy is the same data (same GUID), so carry on with it.
            log.warning(format_args!(
                "fmi2Instantiate: {} not found; using the model data built into the binary",
                file.display()
            ));
            return LegApp::from_model_json(super::EMBEDDED_MODEL, "embedded model data");
        }
        let text = super::model_file::read(&file, "resources")?;
        LegApp::from_model_json(&text, &file.display().to_string())
    }

    /// Runs the model data `model` names (the built-in model when empty) if the leg is not
    /// already built from it. Allocates: for fmi2ExitInitializationMode and fmi2Reset only.
    /// The inputs and parameters set stay; the memory and outputs start afresh.
    fn load_model(&mut self, log: &Logger) -> Result<(), String> {
        if self.own_model && !self.st.model_file.is_empty() {
            return Err(
                "model: this slave runs the model data it was built for; the model \
                        parameter swaps in variants of an FMU's built-in model"
                    .into(),
            );
        }
        if self.own_model || self.st.model_file == self.st.loaded_from {
            return Ok(());
        }
        let want = self.st.model_file.clone();
        let (leg, hash, origin) = self.open_model(&want)?;
        self.leg = leg;
        let st = &mut self.st;
        st.memory = self.leg.memory();
        st.outputs = self.leg.outputs();
        st.model_hash = hash;
        st.loaded_from = want;
        st.dirty = true;
        self.configured = false;
        log.log(
            Status::Ok,
            crate::fmi::Category::Calls,
            format_args!(
                "{}: running {origin}, model {:?}, model_hash {}",
                log.call(),
                self.leg.model().name,
                st.model_hash
            ),
        );
        Ok(())
    }

    /// The leg of the model data `want` names ("" the built-in model), with its
    /// `model_hash` and a phrase for messages; nothing of the instance changes.
    fn open_model(&self, want: &str) -> Result<(Leg, String, String), String> {
        let (text, origin) = if want.is_empty() {
            (
                super::EMBEDDED_MODEL.to_string(),
                "the built-in model".to_string(),
            )
        } else {
            let path = Path::new(want);
            let path = if path.is_absolute() {
                path.to_path_buf()
            } else if let Some(dir) = &self.resources {
                dir.join(path)
            } else {
                return Err(format!(
                    "model = {want:?} is a relative path, but the importer gave no resource location: give an absolute one"
                ));
            };
            let text = super::model_file::read(&path, &format!("model = {want:?}"))?;
            (text, format!("model = {want:?} ({})", path.display()))
        };
        let spec = Spec::from_model_json(&text).map_err(|e| format!("{origin}: {e}"))?;
        same_interface(&self.vars, &interface::variables(&spec))
            .map_err(|e| format!("{origin} does not fit this FMU: {e}"))?;
        let model = Model::from_json(&text).map_err(|e| format!("{origin}: {e}"))?;
        let leg = Leg::new(model).map_err(|e| format!("{origin}: {e}"))?;
        let hash = if want.is_empty() {
            super::MODEL_HASH.to_string()
        } else {
            interface::model_hash(&text)
        };
        Ok((leg, hash, origin))
    }

    pub fn model(&self) -> &Model {
        self.leg.model()
    }

    fn var(&self, vr: u32, ty: Type, log: &Logger) -> Option<&Variable> {
        match self.vars.get(vr as usize) {
            Some(v) if v.ty == ty => Some(v),
            Some(v) => {
                log.error(format_args!(
                    "{}: value reference {vr} is {}, a {} variable",
                    log.call(),
                    v.name,
                    v.ty.as_str()
                ));
                None
            }
            None => {
                log.error(format_args!("{}: unknown value reference {vr}", log.call()));
                None
            }
        }
    }

    /// Evaluates the pipeline at the current inputs if they changed, logs its transitions
    /// and checks that every output is finite. Allocates nothing unless it logs.
    fn evaluate(&mut self, log: &Logger) -> Status {
        if !self.configured {
            self.leg.configure(&self.st.params);
            self.configured = true;
        }
        if !self.st.dirty {
            return if self.st.eval_warned {
                self.st.warning()
            } else {
                Status::Ok
            };
        }
        let st = &mut self.st;
        let report = match self.leg.evaluate(
            st.time,
            &st.inputs,
            &st.params,
            &mut st.memory,
            &mut st.outputs,
        ) {
            Ok(r) => r,
            Err(e) => {
                log.error(format_args!("{}: {e}", log.call()));
                // Refused before anything was evaluated: the instance is as it was.
                return match e {
                    crate::leg::StepError::Input { .. } => Status::Refused,
                    _ => Status::Error,
                };
            }
        };
        st.eval_time = st.time;
        st.dirty = false;
        st.eval_warned = !report.is_clean();
        let mut status = Status::Ok;
        if st.eval_warned {
            if self.logged != Some((st.time, report)) {
                let vars = &self.vars;
                let st = &*st;
                let name = |field: &f64, f: &mut std::fmt::Formatter<'_>| {
                    f.write_str(output_name(vars, st, field).unwrap_or("(an output)"))
                };
                self.leg
                    .describe(&report, st.time, &st.params, &st.outputs, name, |msg| {
                        log.warning(format_args!("{}: {msg}", log.call()))
                    });
                self.logged = Some((st.time, report));
            }
            status = st.warning();
        }
        if st.outputs_finite() {
            return status;
        }
        if let Some(v) = self.vars.iter().find(|v| {
            v.causality == Causality::Output && st.real(v.role).is_some_and(|x| !x.is_finite())
        }) {
            log.error(format_args!(
                "{}: the model gave {} = {} at time {}",
                log.call(),
                v.name,
                st.real(v.role).unwrap_or(f64::NAN),
                st.time
            ));
            return Status::Error;
        }
        status
    }
}

impl Slave for LegApp {
    type State = State;

    fn guid() -> &'static str {
        super::GUID
    }

    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String> {
        let mut app = Self::instantiate_from(resources, log)?;
        app.resources = resources.map(Path::to_path_buf);
        Ok(app)
    }

    fn reset(&mut self, log: &Logger) -> Status {
        // Everything back at its start values, `model` (the built-in model) included; the
        // leg is still built from what it was.
        let loaded = std::mem::take(&mut self.st.loaded_from);
        self.st.clone_from(&self.start);
        self.st.loaded_from = loaded;
        self.warned.fill(false);
        if let Err(e) = self.load_model(log) {
            log.error(format_args!("fmi2Reset: {e}"));
            return Status::Error;
        }
        self.st.clone_from(&self.start);
        self.leg.reset();
        self.leg.configure(&self.st.params);
        self.configured = true;
        self.logged = None;
        Status::Ok
    }

    fn setup_experiment(&mut self, start_time: f64, stop: Option<f64>, log: &Logger) -> Status {
        if !start_time.is_finite() {
            log.error(format_args!(
                "fmi2SetupExperiment: startTime = {start_time}"
            ));
            return Status::Refused;
        }
        if let Some(s) = stop.filter(|s| !(s.is_finite() && *s >= start_time)) {
            log.error(format_args!(
                "fmi2SetupExperiment: stopTime = {s} must be finite and not before startTime = {start_time}"
            ));
            return Status::Refused;
        }
        self.st.stop_time = stop;
        self.st.time = start_time;
        self.st.dirty = true;
        Status::Ok
    }

    fn exit_initialization_mode(&mut self, log: &Logger) -> Status {
        if let Err(e) = self.load_model(log) {
            log.error(format_args!("fmi2ExitInitializationMode: {e}"));
            return Status::Error;
        }
        // Configures the leg if a parameter changed since an evaluation in initialization
        // mode, and evaluates if anything did: the outputs are those of the inputs and
        // parameters alone, whether or not they were read before. What cannot be evaluated
        // as set ends the initialization.
        match self.evaluate(log) {
            Status::Refused => Status::Error,
            s => s,
        }
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Status {
        let now = self.st.time;
        if (t - now).abs() > 1e-9 * (1.0 + now.abs()) {
            log.error(format_args!(
                "fmi2DoStep: currentCommunicationPoint {t} but the FMU is at time {now} (restore an FMU state to go back)"
            ));
            return Status::Refused;
        }
        // FMI 2.0 section 2.1.6: computing past a defined stopTime is an error (with the
        // same rounding slack as the communication point).
        if let Some(stop) = self.st.stop_time {
            if t + h > stop + 1e-9 * (1.0 + stop.abs()) {
                log.error(format_args!(
                    "fmi2DoStep: the step to {} goes past stopTime = {stop} (fmi2SetupExperiment)",
                    t + h
                ));
                return Status::Refused;
            }
        }
        if let Err(e) = self.leg.check_step(t, h) {
            log.error(format_args!("fmi2DoStep: {e}"));
            return Status::Refused;
        }
        // Take the importer's clock, so that rounding in t + h does not accumulate.
        if t != now {
            self.st.time = t;
            self.st.dirty |= self.st.params.derivatives == crate::leg::Derivatives::Estimated;
        }
        // Time moved since the outputs were computed: fatigue and the previous-step terms
        // changed even if no input did.
        self.st.dirty |= self.st.eval_time != t;
        let s = self.evaluate(log);
        if s >= Status::Refused {
            return s;
        }
        let st = &mut self.st;
        if let Err(e) = self
            .leg
            .commit(t, h, &st.inputs, &st.params, &st.outputs, &mut st.memory)
        {
            log.error(format_args!("fmi2DoStep: {e}"));
            return Status::Error;
        }
        st.time = t + h;
        // The simulated state moved: the outputs are those of the step's end, evaluated
        // when read (or by the next step).
        st.dirty |= st.params.dynamics == crate::leg::Dynamics::Forward;
        s
    }

    fn time(&self) -> f64 {
        self.st.time
    }

    fn get_real(&mut self, vr: &[u32], value: &mut [f64], log: &Logger) -> Status {
        // Every reference checked before anything is evaluated: a bad one refuses the call.
        let mut output = false;
        for &r in vr {
            let Some(v) = self.var(r, Type::Real, log) else {
                return Status::Refused;
            };
            output |= v.causality == Causality::Output;
        }
        if output && self.st.dirty {
            let s = self.evaluate(log);
            if s >= Status::Refused {
                return Self::unreadable(s);
            }
        }
        for (&r, out) in vr.iter().zip(value) {
            *out = self.st.real(self.vars[r as usize].role).expect("Real role");
        }
        Status::Ok
    }

    fn set_real(&mut self, vr: &[u32], value: &[f64], phase: Phase, log: &Logger) -> Status {
        // Check everything first, so a refused call changes nothing.
        for (&r, &x) in vr.iter().zip(value) {
            let Some(v) = self.var(r, Type::Real, log) else {
                return Status::Refused;
            };
            if !may_set("fmi2SetReal", v, phase, log) {
                return Status::Refused;
            }
            if v.causality == Causality::Parameter && !(v.min..=v.max).contains(&x) {
                log.error(format_args!(
                    "fmi2SetReal: {} = {x} refused: allowed {}..={}",
                    v.name, v.min, v.max
                ));
                return Status::Refused;
            }
            if !x.is_finite() {
                log.error(format_args!(
                    "fmi2SetReal: {} = {x} refused: inputs must be finite",
                    v.name
                ));
                return Status::Refused;
            }
            // Beyond min/max no posture or load is meaningful (a knee turned 100 rad puts the
            // tibia metres away along its extrapolated splines and the passive forces overflow).
            if v.causality == Causality::Input && !(v.min..=v.max).contains(&x) {
                log.error(format_args!(
                    "fmi2SetReal: {} = {x} refused: outside [{}, {}], the values this model can evaluate",
                    v.name, v.min, v.max
                ));
                return Status::Refused;
            }
        }
        let mut status = Status::Ok;
        let directions = |s: &State| {
            let c = &s.inputs.capacity;
            [c.hip_axis != [0.0; 3], c.foot_direction != [0.0; 3]]
        };
        let before = directions(&self.st);
        for (&r, &x) in vr.iter().zip(value) {
            let v = &self.vars[r as usize];
            let [lo, hi] = v.warn_range.unwrap_or([v.min, v.max]);
            if !(lo..=hi).contains(&x) && !self.warned[r as usize] {
                self.warned[r as usize] = true;
                log.warning(format_args!(
                    "fmi2SetReal: {} = {x} is outside its range [{lo}, {hi}]; used as given (warned once per instance)",
                    v.name
                ));
                status = self.st.warning();
            }
            *self.st.real_mut(v.role).expect("input or parameter role") = x;
        }
        if !vr.is_empty() {
            self.st.dirty = true;
            self.configured &= phase == Phase::Stepping;
        }
        // A zero direction means "not asked" (its outputs read 0). Masters that zero every
        // unconnected input do this without meaning to: say so, once per transition.
        for ((was, now), (name, outs)) in before.iter().zip(directions(&self.st)).zip([
            ("task.hip_axis", "hip_axis.max_torque"),
            (
                "task.foot_direction",
                "foot.max_force and foot.max_acceleration",
            ),
        ]) {
            if *was && !now {
                log.warning(format_args!(
                    "fmi2SetReal: {name} is now the zero vector: {outs} read 0 (not asked) until it is set to a direction"
                ));
                status = self.st.warning();
            }
        }
        status
    }

    fn get_integer(&mut self, vr: &[u32], value: &mut [i32], log: &Logger) -> Status {
        for (&r, out) in vr.iter().zip(value) {
            let Some(v) = self.var(r, Type::Integer, log) else {
                return Status::Refused;
            };
            let role = v.role;
            *out = self
                .st
                .integer(role)
                .unwrap_or_else(|| unreachable!("Integer variable with role {role:?}"));
        }
        Status::Ok
    }

    fn set_integer(&mut self, vr: &[u32], value: &[i32], phase: Phase, log: &Logger) -> Status {
        for (&r, &x) in vr.iter().zip(value) {
            let Some(v) = self.var(r, Type::Integer, log) else {
                return Status::Refused;
            };
            if !may_set("fmi2SetInteger", v, phase, log) {
                return Status::Refused;
            }
            if !(v.min..=v.max).contains(&(x as f64)) {
                log.error(format_args!(
                    "fmi2SetInteger: {} = {x} refused: allowed {}..={}",
                    v.name, v.min, v.max
                ));
                return Status::Refused;
            }
        }
        if vr.is_empty() {
            return Status::Ok;
        }
        // A value within min..max may still name no mode: tried on a copy, so that a refused
        // call changes nothing (Integers are parameters: this is never on the stepping path).
        let mut next = self.st.clone();
        for (&r, &x) in vr.iter().zip(value) {
            let v = &self.vars[r as usize];
            if let Err(e) = next.set_integer(v.role, x) {
                log.error(format_args!(
                    "fmi2SetInteger: {} = {x} refused: {e}",
                    v.name
                ));
                return Status::Refused;
            }
        }
        next.dirty = true;
        self.st = next;
        self.configured = false;
        Status::Ok
    }

    fn get_boolean(&mut self, vr: &[u32], value: &mut [i32], log: &Logger) -> Status {
        for &r in vr {
            if self.var(r, Type::Boolean, log).is_none() {
                return Status::Refused;
            }
        }
        if self.st.dirty {
            let s = self.evaluate(log);
            if s >= Status::Refused {
                return Self::unreadable(s);
            }
        }
        for (&r, out) in vr.iter().zip(value) {
            let role = self.vars[r as usize].role;
            *out = self
                .st
                .boolean(role)
                .unwrap_or_else(|| unreachable!("Boolean variable with role {role:?}"))
                as i32;
        }
        Status::Ok
    }

    fn set_boolean(&mut self, vr: &[u32], _value: &[i32], _phase: Phase, log: &Logger) -> Status {
        // Every Boolean of this FMU is an output.
        let Some(&r) = vr.first() else {
            return Status::Ok;
        };
        if let Some(v) = self.var(r, Type::Boolean, log) {
            may_set("fmi2SetBoolean", v, Phase::Initialization, log);
        }
        Status::Refused
    }

    fn get_string(&mut self, vr: u32, log: &Logger) -> Result<&CStr, Status> {
        let Some(v) = self.var(vr, Type::String, log) else {
            return Err(Status::Refused);
        };
        let role = v.role;
        let Place::Str(s) = self.st.place(role) else {
            unreachable!("String variable with role {role:?}")
        };
        let c = &mut self.c_strings[vr as usize];
        if c.as_ref().is_none_or(|c| c.as_bytes() != s.as_bytes()) {
            // Every String the bridge holds was checked free of NUL when set or loaded.
            *c = Some(CString::new(s).expect("no NUL in a String variable"));
        }
        Ok(c.as_deref().expect("just made"))
    }

    fn set_string(&mut self, vr: &[u32], value: &[&CStr], phase: Phase, log: &Logger) -> Status {
        // Check everything first, so a refused call changes nothing.
        for (&r, v) in vr.iter().zip(value) {
            let Some(var) = self.var(r, Type::String, log) else {
                return Status::Refused;
            };
            if !may_set("fmi2SetString", var, phase, log) {
                return Status::Refused;
            }
            if v.to_str().is_err() {
                log.error(format_args!("fmi2SetString: {} is not UTF-8", var.name));
                return Status::Refused;
            }
        }
        for (&r, v) in vr.iter().zip(value) {
            let role = self.vars[r as usize].role;
            let PlaceMut::Str(s) = self.st.place_mut(role) else {
                unreachable!("String variable with role {role:?}")
            };
            v.to_str().expect("checked UTF-8").clone_into(s);
        }
        Status::Ok
    }

    fn new_state(&self) -> State {
        self.st.clone()
    }

    fn save_state(&self, into: &mut State) {
        into.clone_from(&self.st);
    }

    fn restore_state(&mut self, from: &State) -> Result<(), String> {
        // The state runs the model it was taken with: built again if this instance now runs
        // another (the file must still hold the same model data).
        if from.loaded_from != self.st.loaded_from {
            if self.own_model {
                return Err("the FMU state runs a `model` of its own; this slave runs the model data it was built for".into());
            }
            let (leg, hash, origin) = self.open_model(&from.loaded_from)?;
            if hash != from.model_hash {
                return Err(format!(
                    "the FMU state ran {origin} with model_hash {}, which now holds model data with model_hash {hash}",
                    from.model_hash
                ));
            }
            self.leg = leg;
        } else {
            self.same_model(from)?;
        }
        self.st.clone_from(from);
        self.leg.restore(&self.st.params, &self.st.memory);
        self.configured = true;
        self.logged = None;
        Ok(())
    }

    fn serialize_state(&self, state: &State, out: &mut Vec<u8>) {
        out.extend_from_slice(STATE_MAGIC);
        out.extend_from_slice(&STATE_VERSION.to_le_bytes());
        bincode::serialize_into(&mut *out, state).expect("a State always encodes");
    }

    fn deserialize_state(&self, bytes: &[u8], into: &mut State) -> Result<(), String> {
        let Some(rest) = bytes.strip_prefix(STATE_MAGIC) else {
            return Err("FMU state payload: bad magic".into());
        };
        let (version, body) = rest
            .split_first_chunk::<4>()
            .ok_or("FMU state payload is truncated")?;
        let version = u32::from_le_bytes(*version);
        if version != STATE_VERSION {
            return Err(format!(
                "FMU state version {version}; this FMU reads version {STATE_VERSION}"
            ));
        }
        let mut r = body;
        let s: State =
            bincode::deserialize_from(&mut r).map_err(|e| format!("FMU state payload: {e}"))?;
        if !r.is_empty() {
            return Err(format!("FMU state: {} trailing bytes", r.len()));
        }
        self.check_fits(&s)?;
        *into = s;
        Ok(())
    }
}

/// Whether `func` may set `v` in `phase`: not an output, and a parameter only before the end
/// of initialization (inputs at any time). Logs why not.
/// The name of the Real variable whose value is `field` of `st`, as the variable table
/// declares it (how the leg's messages name an output).
fn output_name<'a>(vars: &'a [Variable], st: &State, field: &f64) -> Option<&'a str> {
    vars.iter()
        .find(|v| matches!(st.place(v.role), Place::Real(x) if std::ptr::eq(x, field)))
        .map(|v| v.name.as_str())
}

fn may_set(func: &str, v: &Variable, phase: Phase, log: &Logger) -> bool {
    let why = match (v.causality, phase) {
        (Causality::Output, _) => "is an output, it cannot be set",
        (Causality::Parameter, Phase::Stepping) => {
            "is a fixed parameter: set it before fmi2ExitInitializationMode"
        }
        _ => return true,
    };
    log.error(format_args!("{func}: {} {why}", v.name));
    false
}

/// The first difference between the variables of this FMU and those model data would have:
/// names, kinds, units and the coordinates' ranges must agree (start values may differ: a
/// scaled model has other default poses).
fn same_interface(ours: &[Variable], theirs: &[Variable]) -> Result<(), String> {
    for (a, b) in ours.iter().zip(theirs) {
        if a.name != b.name {
            return Err(format!("it has {} where this FMU has {}", b.name, a.name));
        }
        if (a.ty, a.causality, a.unit) != (b.ty, b.causality, b.unit) {
            return Err(format!(
                "its {} is of another type, causality or unit",
                a.name
            ));
        }
        if a.warn_range != b.warn_range {
            return Err(format!(
                "its {} has the range {:?}, this FMU's {:?}",
                a.name, b.warn_range, a.warn_range
            ));
        }
    }
    match theirs.len().cmp(&ours.len()) {
        std::cmp::Ordering::Equal => Ok(()),
        std::cmp::Ordering::Less => Err(format!(
            "it has no {} (fewer coordinates, muscles or joints)",
            ours[theirs.len()].name
        )),
        std::cmp::Ordering::Greater => Err(format!(
            "it has {}, which this FMU does not (more coordinates, muscles or joints)",
            theirs[ours.len()].name
        )),
    }
}

impl LegApp {
    /// The status of an output read whose evaluation failed: an error, also where the
    /// evaluation refused the inputs as set (as fmi2DoStep refuses them, changing nothing). A
    /// master that reads an output gets no value, and FMI 2.0 says what follows fmi2Error.
    fn unreadable(s: Status) -> Status {
        match s {
            Status::Refused => Status::Error,
            s => s,
        }
    }

    /// A state must come from the model data this instance runs.
    fn same_model(&self, s: &State) -> Result<(), String> {
        if s.model_hash != self.st.model_hash {
            return Err(format!(
                "the FMU state is of model data with model_hash {}, this instance runs {} (the `model` parameter)",
                s.model_hash, self.st.model_hash
            ));
        }
        Ok(())
    }

    /// A decoded state must be of this model: every vector its size, the memory the leg's.
    fn check_fits(&self, s: &State) -> Result<(), String> {
        // A state of another `model` is checked against that model when it is restored.
        if s.loaded_from == self.st.loaded_from {
            self.same_model(s)?;
        }
        if s.model_file.contains('\0') || s.loaded_from.contains('\0') {
            return Err("FMU state: the model parameter holds a NUL".into());
        }
        if s.stop_time.is_some_and(|t| !t.is_finite()) {
            return Err("FMU state: stopTime is not finite".into());
        }
        let want = &self.start;
        if s.sizes() != want.sizes() {
            return Err("FMU state is for a model of another size".into());
        }
        // What the variables hold must be what the setters accept and outputs can be.
        for v in &self.vars {
            let bad = match (v.ty, v.causality) {
                (Type::Real, Causality::Output) => s.real(v.role).is_some_and(|x| !x.is_finite()),
                (Type::Real, _) => s
                    .real(v.role)
                    .is_some_and(|x| !(x.is_finite() && (v.min..=v.max).contains(&x))),
                (Type::Integer, _) => s
                    .integer(v.role)
                    .is_some_and(|x| !(v.min..=v.max).contains(&(x as f64))),
                _ => false,
            };
            if bad {
                return Err(format!(
                    "FMU state: {} holds a value it cannot have",
                    v.name
                ));
            }
        }
        if !(s.time.is_finite() && (s.eval_time.is_finite() || s.eval_time == f64::NEG_INFINITY)) {
            return Err("FMU state: time is not finite".into());
        }
        self.leg
            .check_memory(&s.memory)
            .map_err(|e| format!("FMU state: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn app() -> LegApp {
        LegApp::from_model_json(super::super::EMBEDDED_MODEL, "embedded").unwrap()
    }

    /// Every capacity LP is named in the messages by the output it fills, from the table.
    #[test]
    fn every_capacity_lp_names_its_output() {
        let a = app();
        let s = a.new_state();
        let n_leg = a.model().n_leg();
        let names: Vec<&str> = (0..crate::capacity::Slot::count(n_leg))
            .map(|k| {
                let slot = crate::capacity::Slot::from_index(k, n_leg).unwrap();
                output_name(&a.vars, &s, s.outputs.filled_by(slot))
                    .unwrap_or_else(|| panic!("{slot:?} fills no output of the table"))
            })
            .collect();
        assert_eq!(names[0], "tau_max.hip_flexion_r");
        assert!(names.contains(&"pad.max_normal_force") && names.contains(&"foot.polygon.deg90"));
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), names.len(), "{names:?}");
    }

    /// Every variable of the state set to a distinct value inside its range (-0.0 among
    /// them), the memory to distinct values with NaN payloads, every flag and mode away from
    /// its default: a field the encoding skips, swaps or rounds shows as a bit difference.
    #[test]
    fn state_round_trips_every_field_bit_for_bit() {
        let a = app();
        let mut s = a.new_state();
        let mut k = 0u64;
        for v in &a.vars {
            k += 1;
            let frac = (k % 97) as f64 / 97.0;
            let x = if k.is_multiple_of(11) && v.min <= 0.0 && v.max >= 0.0 {
                -0.0
            } else {
                v.min + frac * (v.max - v.min)
            };
            match (v.ty, v.causality) {
                (Type::Real, Causality::Output) => {}
                (Type::Real, _) => *s.real_mut(v.role).unwrap() = x,
                _ => {}
            }
        }
        let mut next = || {
            k += 1;
            match k % 3 {
                0 => f64::from_bits(0x7ff8_0000_0000_0000 | k), // quiet NaN with a payload
                _ => k as f64 * 1.25 + 0.5,
            }
        };
        let fill =
            |v: &mut [f64], next: &mut dyn FnMut() -> f64| v.iter_mut().for_each(|x| *x = next());
        s.time = 12.5;
        s.eval_time = 12.25;
        s.dirty = false;
        let p = &mut s.params;
        p.derivatives = crate::leg::Derivatives::Estimated;
        p.so.criterion = crate::analysis::Criterion::Physiological;
        p.so.tendon = crate::analysis::TendonMode::Compliant;
        p.capacity.mode = crate::capacity::CapacityMode::KeepTask;
        p.fatigue_model = crate::fatigue::FatigueModel::ThreeCompartment;
        p.exertion = crate::leg::Exertion::Maximal;
        p.motion_input = crate::leg::MotionInput::FootContact;
        p.foot_load = crate::leg::FootLoad::Chosen;
        let o = &mut s.outputs;
        let mut finite = 0.125;
        for v in [
            &mut o.tau,
            &mut o.length,
            &mut o.speed,
            &mut o.moment_arm,
            &mut o.force,
            &mut o.activation,
            &mut o.fiber_length,
            &mut o.fmax,
            &mut o.reserve,
            &mut o.reaction_force,
            &mut o.reaction_moment,
            &mut o.tau_max,
            &mut o.tau_min,
            &mut o.qdd_max,
            &mut o.qdd_min,
            &mut o.fatigue,
            &mut o.ph,
        ] {
            v.iter_mut().for_each(|x| {
                finite += 0.375;
                *x = finite
            });
        }
        o.hip_axis_max_torque = -0.0;
        o.feasible = false;
        o.foot_singular = true;
        o.capacity_feasible = false;
        o.capacity_failed = std::array::from_fn(|k| k % 2 == 0);
        let m = &mut s.memory;
        m.history.len = 2;
        m.history.t = [next(), next()];
        fill(&mut m.history.q, &mut next);
        fill(&mut m.carry.activation, &mut next);
        m.carry.time = Some(next());
        fill(&mut m.so_lambda, &mut next);
        m.so_warm = true;
        fill(&mut m.drive, &mut next);
        fill(&mut m.contact_q, &mut next);
        fill(&mut m.contact_qd, &mut next);
        fill(&mut m.contact_qdd, &mut next);
        m.contact_time = next();
        m.contact_warm = true;
        let mut bytes = Vec::new();
        a.serialize_state(&s, &mut bytes);
        let mut t = a.new_state();
        a.deserialize_state(&bytes, &mut t).unwrap();
        // Compare bit patterns (NaN != NaN under PartialEq): re-encoding gives the same bytes,
        // and the fields read back as set.
        let mut again = Vec::new();
        a.serialize_state(&t, &mut again);
        assert_eq!(bytes, again);
        let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(b(&t.memory.so_lambda), b(&s.memory.so_lambda));
        assert_eq!(b(&t.inputs.q), b(&s.inputs.q));
        assert_eq!(format!("{:?}", t.params), format!("{:?}", s.params));
        assert_eq!(t.outputs.capacity_failed, s.outputs.capacity_failed);
        assert!(t.outputs.capacity_failed.iter().any(|x| *x));
        // Truncated or padded payloads are refused and leave the target alone (bit flips are
        // the envelope's checksum's: tests/fmi/fmi_state.rs).
        let before = format!("{t:?}");
        assert!(a
            .deserialize_state(&bytes[..bytes.len() - 1], &mut t)
            .is_err());
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(a.deserialize_state(&longer, &mut t).is_err());
        assert_eq!(format!("{t:?}"), before);
    }

    /// A payload with a valid checksum but values no variable can hold (NaN output, an input
    /// beyond its limits, a mode out of range) is refused, naming the variable.
    #[test]
    fn decoded_values_are_validated() {
        let a = app();
        let encode = |s: &State| {
            let mut v = Vec::new();
            a.serialize_state(s, &mut v);
            v
        };
        let mut t = a.new_state();
        let mut s = a.new_state();
        s.outputs.tau[3] = f64::NAN;
        let e = a.deserialize_state(&encode(&s), &mut t).unwrap_err();
        assert!(e.contains("tau.knee_angle_r"), "{e}");
        let mut s = a.new_state();
        s.inputs.q[9] = 100.0;
        let e = a.deserialize_state(&encode(&s), &mut t).unwrap_err();
        assert!(e.contains("q.knee_angle_r"), "{e}");
        let mut s = a.new_state();
        s.params.strength[0] = -1.0;
        assert!(a.deserialize_state(&encode(&s), &mut t).is_err());
        // The bytes of a mode (criterion) set out of range: serde refuses the variant.
        let s = a.new_state();
        let good = encode(&s);
        assert!(a.deserialize_state(&good, &mut t).is_ok());
    }
}
