//! Generic FMI 2.0 co-simulation glue. Knows nothing of biomechanics: it checks the call
//! sequence ([`state`]), talks to the importer's logger ([`logger`]), owns instances
//! ([`instance`]) and FMU-state snapshots ([`fmustate`]), and exports the C entry points
//! ([`exports`]), all on behalf of one [`Slave`] implementation chosen in `exports.rs`.

pub mod exports;
pub mod fmustate;
pub mod instance;
pub mod logger;
pub mod state;

use std::ffi::CStr;
use std::path::Path;

pub use logger::{Category, Logger};
pub use state::{Func, MachineState};

/// fmi2Status, ordered by severity so statuses can be combined with `max`.
///
/// `Refused` and `Error` both reach the importer as fmi2Error. `Refused` says the call was
/// turned down before it changed anything (an argument it cannot take: a NaN input, an
/// unknown value reference, a NULL array, a step past stopTime, bytes that are no FMU state of
/// this FMU), so the instance stays in its state and usable; after `Error` the instance is
/// in the Error state, where FMI 2.0 (section 2.1.3) allows only fmi2Reset, fmi2SetFMUstate,
/// fmi2FreeInstance and the getters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Refused,
    Error,
    Fatal,
}

impl Status {
    pub fn to_fmi2(self) -> fmi_sys::fmi2::fmi2Status {
        use fmi_sys::fmi2::*;
        match self {
            Status::Ok => fmi2Status_fmi2OK,
            Status::Warning => fmi2Status_fmi2Warning,
            Status::Discard => fmi2Status_fmi2Discard,
            Status::Refused | Status::Error => fmi2Status_fmi2Error,
            Status::Fatal => fmi2Status_fmi2Fatal,
        }
    }
}

/// When a value is being set: decides what may be set (fixed parameters only before the
/// end of initialization).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    Initialization,
    Stepping,
}

/// What a model provides to be run as an FMI 2.0 co-simulation slave. Every method that can
/// fail logs why through `log` and returns the status; the glue has already checked the call
/// sequence, pointers and lengths.
pub trait Slave: Sized {
    /// A snapshot of everything that determines future outputs (FMU state).
    type State;

    /// The GUID this binary implements (the modelDescription's).
    fn guid() -> &'static str;

    /// `resources`: the unpacked FMU's resources directory, if the importer gave one.
    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String>;
    /// Back to start values (fmi2Reset).
    fn reset(&mut self, log: &Logger) -> Status;
    fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>, log: &Logger)
        -> Status;
    fn exit_initialization_mode(&mut self, log: &Logger) -> Status;
    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Status;
    /// Time reached (fmi2LastSuccessfulTime).
    fn time(&self) -> f64;

    fn get_real(&mut self, vr: &[u32], value: &mut [f64], log: &Logger) -> Status;
    fn set_real(&mut self, vr: &[u32], value: &[f64], phase: Phase, log: &Logger) -> Status;
    fn get_integer(&mut self, vr: &[u32], value: &mut [i32], log: &Logger) -> Status;
    fn set_integer(&mut self, vr: &[u32], value: &[i32], phase: Phase, log: &Logger) -> Status;
    /// Booleans as fmi2Boolean (0 false, anything else true).
    fn get_boolean(&mut self, vr: &[u32], value: &mut [i32], log: &Logger) -> Status {
        unknown_vr("fmi2GetBoolean", vr, value.len(), log)
    }
    fn set_boolean(&mut self, vr: &[u32], value: &[i32], _phase: Phase, log: &Logger) -> Status {
        unknown_vr("fmi2SetBoolean", vr, value.len(), log)
    }
    /// The string must stay valid until the next call on the instance.
    fn get_string(&mut self, vr: u32, log: &Logger) -> Result<&CStr, Status> {
        unknown_vr("fmi2GetString", &[vr], 1, log);
        Err(Status::Refused)
    }
    /// All the strings of one fmi2SetString call: a refused call sets none of them.
    fn set_string(&mut self, vr: &[u32], value: &[&CStr], _phase: Phase, log: &Logger) -> Status {
        unknown_vr("fmi2SetString", vr, value.len(), log)
    }

    /// A snapshot of the current state (allocates; not on the stepping path).
    fn new_state(&self) -> Self::State;
    /// Overwrites `into` with the current state, reusing its memory.
    fn save_state(&self, into: &mut Self::State);
    /// Puts a state of this instance (or another of the same FMU) back; refused with the
    /// reason when it cannot belong to this instance.
    fn restore_state(&mut self, from: &Self::State) -> Result<(), String>;
    fn serialize_state(&self, state: &Self::State, out: &mut Vec<u8>);
    fn deserialize_state(&self, bytes: &[u8], into: &mut Self::State) -> Result<(), String>;
}

/// For types with no variables: any value reference is unknown.
pub fn unknown_vr(func: &str, vr: &[u32], n: usize, log: &Logger) -> Status {
    if n == 0 {
        return Status::Ok;
    }
    log.error(format_args!(
        "{func}: unknown value reference {} (this FMU has no variables of this type)",
        vr[0]
    ));
    Status::Refused
}
