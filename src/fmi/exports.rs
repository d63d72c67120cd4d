// The 34 C entry points of FMI 2.0 co-simulation, written against a slave type `S` that this
// file does not name: `export_fmi2!(SlaveType)` (src/fmi/mod.rs), invoked by the bridge,
// compiles this file inside a module where `type S = SlaveType`. Each entry point goes
// through `instance::call` (pointer, allowed state, call logging, panics) and forwards to the
// `Slave` S.
//
// A plain file of plain functions (no inner attributes or `//!` docs: `include!` takes items
// only), not a macro body, so that cbindgen (build.rs) reads the signatures as they are and
// writes a header that a test compiles against the official fmi2Functions.h. Signatures use
// fmi-sys's C type names for that.

use std::ffi::{c_char, CStr};

use fmi_sys::fmi2::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer,
    fmi2Real, fmi2Status, fmi2StatusKind, fmi2StatusKind_fmi2LastSuccessfulTime,
    fmi2StatusKind_fmi2Terminated, fmi2String, fmi2Type, fmi2ValueReference,
};

use crate::fmi::fmustate::{Envelope, Snapshot};
use crate::fmi::instance::{self, c_str, call, Instance};
use crate::fmi::{Func, Logger, MachineState, Phase, Slave, Status};

/// A C array argument as a slice; `None` (after logging) if NULL with a non-zero length.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str, inst: &Instance<S>) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        inst.log
            .error(format_args!("{what} is NULL but its length is {n}"));
        None
    } else {
        // SAFETY: the importer passes n valid elements (FMI 2.0).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    what: &str,
    inst: &Instance<S>,
) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        inst.log
            .error(format_args!("{what} is NULL but its length is {n}"));
        None
    } else {
        // SAFETY: as for slice().
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi_sys::fmi2::fmi2TypesPlatform.as_ptr() as *const c_char
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi_sys::fmi2::fmi2Version.as_ptr() as *const c_char
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::SetDebugLogging, |inst| {
            let Some(cats) = slice(categories, nCategories, "categories[]", inst) else {
                return Status::Refused;
            };
            let mut names = Vec::with_capacity(cats.len());
            for &p in cats {
                match c_str(p) {
                    Some(s) => names.push(s),
                    None => {
                        inst.log
                            .error("fmi2SetDebugLogging: a category is NULL or not UTF-8");
                        return Status::Refused;
                    }
                }
            }
            match inst.log.set_debug_logging(loggingOn != 0, &names) {
                Ok(()) => Status::Ok,
                Err(e) => {
                    inst.log.error(format_args!("fmi2SetDebugLogging: {e}"));
                    Status::Refused
                }
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    unsafe {
        instance::instantiate::<S>(
            instanceName,
            fmuType,
            fmuGUID,
            fmuResourceLocation,
            functions,
            loggingOn != 0,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    unsafe { instance::free_instance::<S>(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::SetupExperiment, |inst| {
            let stop = (stopTimeDefined != 0).then_some(stopTime);
            inst.slave.setup_experiment(startTime, stop, &inst.log)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::EnterInitializationMode, |inst| {
            inst.state = MachineState::InitializationMode;
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::ExitInitializationMode, |inst| {
            let s = inst.slave.exit_initialization_mode(&inst.log);
            inst.state = if s >= Status::Error {
                MachineState::Error
            } else {
                MachineState::StepComplete
            };
            s
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::Terminate, |inst| {
            inst.state = MachineState::Terminated;
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::Reset, |inst| {
            let s = inst.slave.reset(&inst.log);
            inst.state = if s >= Status::Error {
                MachineState::Error
            } else {
                MachineState::Instantiated
            };
            s
        })
    }
}

/// fmi2Get{Real,Integer,Boolean}, written out below (not by a macro) so cbindgen sees them.
unsafe fn get_values<T>(
    c: fmi2Component,
    func: Func,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    get: fn(&mut S, &[u32], &mut [T], &Logger) -> Status,
) -> fmi2Status {
    unsafe {
        call::<S>(c, func, |inst| {
            let (Some(vr), Some(value)) = (
                slice(vr, nvr, "vr[]", inst),
                slice_mut(value, nvr, "value[]", inst),
            ) else {
                return Status::Refused;
            };
            get(&mut inst.slave, vr, value, &inst.log)
        })
    }
}

type Setter<T> = fn(&mut S, &[u32], &[T], Phase, &Logger) -> Status;

unsafe fn set_values<T>(
    c: fmi2Component,
    func: Func,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    set: Setter<T>,
) -> fmi2Status {
    unsafe {
        call::<S>(c, func, |inst| {
            let (Some(vr), Some(value)) = (
                slice(vr, nvr, "vr[]", inst),
                slice(value, nvr, "value[]", inst),
            ) else {
                return Status::Refused;
            };
            let phase = inst.phase();
            set(&mut inst.slave, vr, value, phase, &inst.log)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { get_values(c, Func::GetReal, vr, nvr, value, S::get_real) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { get_values(c, Func::GetInteger, vr, nvr, value, S::get_integer) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { get_values(c, Func::GetBoolean, vr, nvr, value, S::get_boolean) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe { set_values(c, Func::SetReal, vr, nvr, value, S::set_real) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe { set_values(c, Func::SetInteger, vr, nvr, value, S::set_integer) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe { set_values(c, Func::SetBoolean, vr, nvr, value, S::set_boolean) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetString, |inst| {
            let (Some(vr), Some(value)) = (
                slice(vr, nvr, "vr[]", inst),
                slice_mut(value, nvr, "value[]", inst),
            ) else {
                return Status::Refused;
            };
            for (r, v) in vr.iter().zip(value.iter_mut()) {
                match inst.slave.get_string(*r, &inst.log) {
                    Ok(s) => *v = s.as_ptr(),
                    Err(s) => return s,
                }
            }
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::SetString, |inst| {
            let (Some(vr), Some(value)) = (
                slice(vr, nvr, "vr[]", inst),
                slice(value, nvr, "value[]", inst),
            ) else {
                return Status::Refused;
            };
            let phase = inst.phase();
            // Every element is looked at before the slave sets any.
            let mut strings = Vec::with_capacity(value.len());
            for (i, &v) in value.iter().enumerate() {
                if v.is_null() {
                    inst.log
                        .error(format_args!("fmi2SetString: value[{i}] is NULL"));
                    return Status::Refused;
                }
                strings.push(CStr::from_ptr(v));
            }
            inst.slave.set_string(vr, &strings, phase, &inst.log)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetFMUstate, |inst| {
            let Some(out) = FMUstate.as_mut() else {
                inst.log.error("fmi2GetFMUstate: FMUstate is NULL");
                return Status::Refused;
            };
            if out.is_null() {
                *out = Snapshot::<S>::into_raw(Snapshot::new(inst.state, inst.slave.new_state()));
            } else {
                let Some(snap) = Snapshot::<S>::from_raw_mut(*out) else {
                    inst.log
                        .error("fmi2GetFMUstate: *FMUstate is not an FMU state of this FMU");
                    return Status::Refused;
                };
                snap.machine = inst.state;
                inst.slave.save_state(&mut snap.state);
            }
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::SetFMUstate, |inst| {
            let Some(snap) = Snapshot::<S>::from_raw_mut(FMUstate) else {
                inst.log
                    .error("fmi2SetFMUstate: FMUstate is NULL or not an FMU state of this FMU");
                return Status::Refused;
            };
            if let Err(e) = inst.slave.restore_state(&snap.state) {
                inst.log.error(format_args!("fmi2SetFMUstate: {e}"));
                return Status::Refused;
            }
            inst.state = snap.machine;
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::FreeFMUstate, |inst| {
            let Some(p) = FMUstate.as_mut() else {
                inst.log.error("fmi2FreeFMUstate: FMUstate is NULL");
                return Status::Refused;
            };
            if p.is_null() {
                return Status::Ok;
            }
            if !Snapshot::<S>::free(*p) {
                inst.log
                    .error("fmi2FreeFMUstate: *FMUstate is not an FMU state of this FMU");
                return Status::Refused;
            }
            *p = std::ptr::null_mut();
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::SerializedFMUstateSize, |inst| {
            let (Some(snap), Some(size)) = (Snapshot::<S>::from_raw_mut(FMUstate), size.as_mut())
            else {
                inst.log
                    .error("fmi2SerializedFMUstateSize: FMUstate or size is NULL or invalid");
                return Status::Refused;
            };
            *size = snap.serialize(&inst.slave).len();
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::SerializeFMUstate, |inst| {
            let Some(snap) = Snapshot::<S>::from_raw_mut(FMUstate) else {
                inst.log.error(
                    "fmi2SerializeFMUstate: FMUstate is NULL or not an FMU state of this FMU",
                );
                return Status::Refused;
            };
            let bytes = snap.serialize(&inst.slave);
            if bytes.len() != size {
                inst.log.error(format_args!(
                    "fmi2SerializeFMUstate: size is {size}, fmi2SerializedFMUstateSize gives {}",
                    bytes.len()
                ));
                return Status::Refused;
            }
            let Some(out) = slice_mut(serializedState as *mut u8, size, "serializedState[]", inst)
            else {
                return Status::Refused;
            };
            out.copy_from_slice(&bytes);
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::DeSerializeFMUstate, |inst| {
            let fail = |e: String| {
                inst.log.error(format_args!("fmi2DeSerializeFMUstate: {e}"));
                Status::Refused
            };
            if serializedState.is_null() || FMUstate.is_null() {
                return fail("serializedState or FMUstate is NULL".into());
            }
            // Only as many bytes as the envelope's header vouches for are looked at: `size`
            // may claim more than the importer's buffer holds.
            let p = serializedState as *const u8;
            let mut n = 0;
            let whole = loop {
                match Snapshot::<S>::envelope_len(std::slice::from_raw_parts(p, n)) {
                    Err(e) => return fail(e),
                    Ok(Envelope::Len(len)) => break len,
                    Ok(Envelope::Need(k)) if k <= size => n = k,
                    Ok(Envelope::Need(_)) => {
                        return fail(format!("serialized FMU state is truncated ({size} bytes)"))
                    }
                }
            };
            if whole != size {
                let what = if size < whole {
                    "truncated"
                } else {
                    "too long"
                };
                return fail(format!(
                    "serialized FMU state is {what}: size is {size} bytes, its header says {whole}"
                ));
            }
            let (Some(bytes), Some(out)) =
                (slice(p, size, "serializedState[]", inst), FMUstate.as_mut())
            else {
                return Status::Refused;
            };
            if out.is_null() {
                let mut state = inst.slave.new_state();
                match Snapshot::<S>::deserialize(&inst.slave, bytes, &mut state) {
                    Ok(m) => *out = Snapshot::<S>::into_raw(Snapshot::new(m, state)),
                    Err(e) => return fail(e),
                }
            } else {
                let Some(snap) = Snapshot::<S>::from_raw_mut(*out) else {
                    return fail("*FMUstate is not an FMU state of this FMU".into());
                };
                match Snapshot::<S>::deserialize(&inst.slave, bytes, &mut snap.state) {
                    Ok(m) => snap.machine = m,
                    Err(e) => return fail(e),
                }
            }
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetDirectionalDerivative, |inst| {
            inst.log.error(
                "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=\"false\")",
            );
            Status::Refused
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::SetRealInputDerivatives, |inst| {
            inst.log.error(
                "fmi2SetRealInputDerivatives: not supported: inputs are held constant over a step (canInterpolateInputs=\"false\")",
            );
            Status::Refused
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetRealOutputDerivatives, |inst| {
            inst.log.error(
                "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=\"0\")",
            );
            Status::Refused
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::DoStep, |inst| {
            let (t, h) = (currentCommunicationPoint, communicationStepSize);
            let s = if !(h > 0.0 && h.is_finite() && t.is_finite()) {
                inst.log.error(format_args!(
                    "fmi2DoStep: need a finite currentCommunicationPoint and communicationStepSize > 0, got {t} and {h}"
                ));
                Status::Refused
            } else {
                inst.slave.do_step(t, h, &inst.log)
            };
            // A step that did not happen leaves the instance in the Error state, even when
            // nothing changed (a wrong communication point, a step past stopTime): the master
            // and the FMU no longer agree on the time; fmi2SetFMUstate or fmi2Reset go on.
            if s >= Status::Refused {
                inst.state = MachineState::Error;
            }
            s
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // Steps are synchronous, so the state check always refuses this (no StepInProgress).
    unsafe { call::<S>(c, Func::CancelStep, |_| Status::Refused) }
}

/// The status kinds that only make sense after fmi2Pending or fmi2Discard, never returned here.
fn no_such_status(inst: &Instance<S>, func: &str, s: fmi2StatusKind) -> Status {
    inst.log.error(format_args!(
        "{func}: status kind {s} is not available: fmi2DoStep never returns fmi2Pending or fmi2Discard"
    ));
    Status::Discard
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetStatus, |inst| {
            no_such_status(inst, "fmi2GetStatus", s)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetRealStatus, |inst| {
            if s != fmi2StatusKind_fmi2LastSuccessfulTime {
                return no_such_status(inst, "fmi2GetRealStatus", s);
            }
            let Some(v) = value.as_mut() else {
                inst.log.error("fmi2GetRealStatus: value is NULL");
                return Status::Refused;
            };
            *v = inst.slave.time();
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetIntegerStatus, |inst| {
            no_such_status(inst, "fmi2GetIntegerStatus", s)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetBooleanStatus, |inst| {
            if s != fmi2StatusKind_fmi2Terminated {
                return no_such_status(inst, "fmi2GetBooleanStatus", s);
            }
            let Some(v) = value.as_mut() else {
                inst.log.error("fmi2GetBooleanStatus: value is NULL");
                return Status::Refused;
            };
            // The slave never asks to end the simulation.
            *v = 0;
            Status::Ok
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call::<S>(c, Func::GetStringStatus, |inst| {
            no_such_status(inst, "fmi2GetStringStatus", s)
        })
    }
}
