//! Random FMI call sequences through the exported C functions, against the standard's table.
use std::ffi::{c_char, CString};

use crate::support::fmi_support::*;
use crate::{no_panic, report, Rng};
use fmi_sys::fmi2::*;
use myofmu::fmu::exports::*;
use myofmu::fmu::interface::{Causality, Type, Variable};

const DISCARD: fmi2Status = fmi2Status_fmi2Discard;

/// The states a co-simulation slave without asynchronous steps can reach (FMI 2.0.4, 4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum F {
    GetTypesPlatform,
    SetDebugLogging,
    SetupExperiment,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetState,
    SetState,
    FreeState,
    SerializeState,
    DeSerializeState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

/// The standard's table, for the reachable states: may `f` be called in `s`?
fn allowed(f: F, s: S) -> bool {
    use S::*;
    match f {
        F::GetTypesPlatform | F::SetDebugLogging | F::Reset => true,
        F::GetState | F::SetState | F::FreeState | F::SerializeState | F::DeSerializeState => true,
        F::SetupExperiment | F::EnterInit => s == Instantiated,
        F::ExitInit => s == InitializationMode,
        F::Terminate | F::DoStep => s == StepComplete,
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => s != Instantiated,
        F::GetDirectionalDerivative => s != Instantiated,
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString | F::SetRealInputDerivatives => {
            matches!(s, Instantiated | InitializationMode | StepComplete)
        }
        F::GetRealOutputDerivatives => matches!(s, StepComplete | Terminated | Error),
        F::CancelStep => false, // StepInProgress only
        F::GetStatus => matches!(s, StepComplete | Terminated),
    }
}

const ALL: [F; 26] = [
    F::GetTypesPlatform,
    F::SetDebugLogging,
    F::SetupExperiment,
    F::EnterInit,
    F::ExitInit,
    F::Terminate,
    F::Reset,
    F::GetReal,
    F::GetInteger,
    F::GetBoolean,
    F::GetString,
    F::SetReal,
    F::SetInteger,
    F::SetBoolean,
    F::SetString,
    F::GetState,
    F::SetState,
    F::FreeState,
    F::SerializeState,
    F::DeSerializeState,
    F::GetDirectionalDerivative,
    F::SetRealInputDerivatives,
    F::GetRealOutputDerivatives,
    F::DoStep,
    F::CancelStep,
    F::GetStatus,
];

/// What the harness knows of one instance: the state and time the standard implies.
struct Oracle {
    env: usize,
    s: S,
    time: f64,
    /// Saved FMU states with the state and time they were taken in.
    saved: Vec<(fmi2FMUstate, S, f64)>,
    /// The last serialized state (for corrupting), with the state and time it was taken in.
    bytes: Vec<c_char>,
    bytes_state: (S, f64),
    /// The last calls, for the report of a finding.
    trail: Vec<String>,
}

struct Stats {
    calls: usize,
    ok: usize,
    warning: usize,
    error: usize,
    forbidden: usize,
    steps: usize,
}

fn of_type(ty: Type) -> Vec<&'static Variable> {
    variables().iter().filter(|v| v.ty == ty).collect()
}

/// A value for a variable: mostly within its declared range, sometimes anything.
fn value(rng: &mut Rng, v: &Variable) -> f64 {
    if rng.chance(0.03) {
        return rng.nasty();
    }
    let (lo, hi) = (v.min.max(-1e6), v.max.min(1e6));
    if rng.chance(0.03) {
        return hi + (hi - lo).abs().max(1.0); // beyond max
    }
    match (v.start, rng.chance(0.5)) {
        (Some(s), true) => s,
        _ => rng.range(lo.max(-10.0), hi.min(10.0)),
    }
}

/// Value references: mostly of the right type, sometimes unknown.
fn vrs(rng: &mut Rng, pool: &[&Variable], max: usize) -> (Vec<u32>, bool) {
    let n = 1 + rng.below(max);
    let mut bad = false;
    let v = (0..n)
        .map(|_| {
            if pool.is_empty() || rng.chance(0.02) {
                bad = true;
                variables().len() as u32 + rng.below(1000) as u32
            } else {
                rng.pick(pool).vr
            }
        })
        .collect();
    (v, bad)
}

/// One call. Returns a finding, if any.
fn call(rng: &mut Rng, c: fmi2Component, o: &mut Oracle, st: &mut Stats) -> Option<String> {
    // Half the calls move the instance on, so that sequences reach stepping and stay there.
    let f = if rng.chance(0.5) {
        *rng.pick(&ALL)
    } else {
        *rng.pick(match o.s {
            S::Instantiated => &[F::SetupExperiment, F::EnterInit, F::SetReal, F::SetInteger][..],
            S::InitializationMode => &[F::ExitInit, F::SetReal, F::GetReal][..],
            S::StepComplete => &[
                F::DoStep,
                F::DoStep,
                F::DoStep,
                F::SetReal,
                F::GetReal,
                F::GetState,
                F::SerializeState,
                F::DeSerializeState,
            ][..],
            S::Terminated => &[F::Reset, F::GetReal][..],
            S::Error => &[F::SetState, F::Reset, F::GetReal][..],
        })
    };
    let allowed_here = allowed(f, o.s);
    let before = o.s;
    let reals = of_type(Type::Real);
    let ints = of_type(Type::Integer);
    let bools = of_type(Type::Boolean);
    // What the call's arguments make of a failure: a refusal (nothing changes) or a failure
    // that leaves the instance in the Error state.
    let mut fails_to_error = false;
    let mut next = o.s;
    let mut finite: Vec<f64> = Vec::new();
    let seq_before = last_message(o.env).map(|m| m.seq);
    let status = unsafe {
        match f {
            F::GetTypesPlatform => {
                let p = fmi2GetTypesPlatform();
                if p.is_null() {
                    return Some("fmi2GetTypesPlatform gave NULL".into());
                }
                OK
            }
            F::SetDebugLogging => {
                let names = ["logStatusWarning", "logCalls", "logAll", "logNope"];
                let k = rng.below(3);
                let list: Vec<&str> = (0..k).map(|_| *rng.pick(&names)).collect();
                // Errors stay logged (the harness checks that each says why): only logCalls
                // is ever switched off.
                let on = if k > 0 && list.iter().all(|n| *n == "logCalls") {
                    rng.below(2) as i32
                } else {
                    1
                };
                let (_own, ptrs) = c_strings(&list);
                fmi2SetDebugLogging(c, on, ptrs.len(), ptrs.as_ptr())
            }
            F::SetupExperiment => {
                let t0 = if rng.chance(0.1) {
                    rng.nasty()
                } else {
                    rng.range(-1.0, 10.0)
                };
                let stop_defined = rng.chance(0.3);
                let stop = t0 + rng.range(-0.1, 2.0);
                let s = fmi2SetupExperiment(c, 0, 0.0, t0, stop_defined as i32, stop);
                if s == OK {
                    o.time = t0;
                }
                s
            }
            F::EnterInit => {
                fails_to_error = true;
                next = S::InitializationMode;
                fmi2EnterInitializationMode(c)
            }
            F::ExitInit => {
                fails_to_error = true;
                next = S::StepComplete;
                fmi2ExitInitializationMode(c)
            }
            F::Terminate => {
                fails_to_error = true;
                next = S::Terminated;
                fmi2Terminate(c)
            }
            F::Reset => {
                fails_to_error = true;
                next = S::Instantiated;
                let s = fmi2Reset(c);
                if s == OK {
                    o.time = 0.0;
                }
                s
            }
            F::GetReal => {
                let (v, bad) = vrs(rng, &reals, 40);
                fails_to_error = !bad;
                let mut x = vec![f64::NAN; v.len()];
                let s = fmi2GetReal(c, v.as_ptr(), v.len(), x.as_mut_ptr());
                finite = x;
                s
            }
            F::GetInteger => {
                let (v, bad) = vrs(rng, &ints, 5);
                fails_to_error = !bad;
                let mut x = vec![0; v.len()];
                fmi2GetInteger(c, v.as_ptr(), v.len(), x.as_mut_ptr())
            }
            F::GetBoolean => {
                let (v, bad) = vrs(rng, &bools, 5);
                fails_to_error = !bad;
                let mut x = vec![7; v.len()];
                let s = fmi2GetBoolean(c, v.as_ptr(), v.len(), x.as_mut_ptr());
                if s == OK && x.iter().any(|b| *b != 0 && *b != 1) {
                    return Some(format!("fmi2GetBoolean gave {x:?}"));
                }
                s
            }
            F::GetString => {
                let v = [rng.below(2000) as u32];
                let mut x: [fmi2String; 1] = [std::ptr::null()];
                fmi2GetString(c, v.as_ptr(), 1, x.as_mut_ptr())
            }
            F::SetReal => {
                let settable: Vec<&Variable> = reals
                    .iter()
                    .copied()
                    .filter(|v| v.causality != Causality::Output || rng.chance(0.05))
                    .collect();
                let (v, _) = vrs(rng, &settable, 30);
                let x: Vec<f64> = v
                    .iter()
                    .map(|r| {
                        variables()
                            .get(*r as usize)
                            .map_or(0.0, |var| value(rng, var))
                    })
                    .collect();
                fmi2SetReal(c, v.as_ptr(), v.len(), x.as_ptr())
            }
            F::SetInteger => {
                let (v, _) = vrs(rng, &ints, 3);
                let x: Vec<i32> = v
                    .iter()
                    .map(|r| match variables().get(*r as usize) {
                        Some(var) if rng.chance(0.9) => {
                            let (lo, hi) = (var.min.max(-5.0), var.max.min(5.0));
                            rng.range(lo, hi + 1.0).floor() as i32
                        }
                        _ => rng.next_u64() as i32,
                    })
                    .collect();
                fmi2SetInteger(c, v.as_ptr(), v.len(), x.as_ptr())
            }
            F::SetBoolean => {
                let (v, _) = vrs(rng, &bools, 3);
                let x = vec![1; v.len()];
                fmi2SetBoolean(c, v.as_ptr(), v.len(), x.as_ptr())
            }
            F::SetString => {
                let s = CString::new("x").unwrap();
                let p = [s.as_ptr()];
                fmi2SetString(c, [0u32].as_ptr(), 1, p.as_ptr())
            }
            F::GetState => {
                let mut h: fmi2FMUstate = std::ptr::null_mut();
                let s = fmi2GetFMUstate(c, &mut h);
                if s == OK {
                    if h.is_null() {
                        return Some("fmi2GetFMUstate OK with NULL".into());
                    }
                    o.saved.push((h, o.s, o.time));
                }
                s
            }
            F::SetState => {
                if o.saved.is_empty() || rng.chance(0.05) {
                    fmi2SetFMUstate(c, std::ptr::null_mut())
                } else {
                    let (h, s_saved, t_saved) = *rng.pick(&o.saved);
                    let s = fmi2SetFMUstate(c, h);
                    if s == OK {
                        next = s_saved;
                        o.time = t_saved;
                    }
                    s
                }
            }
            F::FreeState => {
                if o.saved.is_empty() {
                    let mut h: fmi2FMUstate = std::ptr::null_mut();
                    fmi2FreeFMUstate(c, &mut h)
                } else {
                    let k = rng.below(o.saved.len());
                    let (mut h, _, _) = o.saved.swap_remove(k);
                    let s = fmi2FreeFMUstate(c, &mut h);
                    if s != OK {
                        return Some(format!("fmi2FreeFMUstate of our own state gave {s}"));
                    }
                    s
                }
            }
            F::SerializeState => {
                if o.saved.is_empty() {
                    OK
                } else {
                    let (h, hs, ht) = *rng.pick(&o.saved);
                    let mut n = 0usize;
                    let s = fmi2SerializedFMUstateSize(c, h, &mut n);
                    if s != OK {
                        s
                    } else {
                        let mut b = vec![0 as c_char; n];
                        let s = fmi2SerializeFMUstate(c, h, b.as_mut_ptr(), n);
                        if s == OK {
                            o.bytes = b;
                            o.bytes_state = (hs, ht);
                        }
                        s
                    }
                }
            }
            F::DeSerializeState => {
                let mut b = o.bytes.clone();
                let corrupt = b.is_empty() || rng.chance(0.5);
                if corrupt && !b.is_empty() {
                    let i = rng.below(b.len());
                    b[i] ^= 1 << rng.below(8);
                }
                let mut h: fmi2FMUstate = std::ptr::null_mut();
                let s = fmi2DeSerializeFMUstate(c, b.as_ptr(), b.len(), &mut h);
                if s == OK {
                    if corrupt {
                        return Some("a corrupted serialized state was accepted".into());
                    }
                    o.saved.push((h, o.bytes_state.0, o.bytes_state.1));
                }
                s
            }
            F::GetDirectionalDerivative => {
                let (u, k, dk) = ([0u32], [0u32], [1.0]);
                let mut du = [0.0];
                fmi2GetDirectionalDerivative(
                    c,
                    u.as_ptr(),
                    1,
                    k.as_ptr(),
                    1,
                    dk.as_ptr(),
                    du.as_mut_ptr(),
                )
            }
            F::SetRealInputDerivatives => {
                let (v, order, x) = ([0u32], [1i32], [0.0]);
                fmi2SetRealInputDerivatives(c, v.as_ptr(), 1, order.as_ptr(), x.as_ptr())
            }
            F::GetRealOutputDerivatives => {
                let (v, order) = ([0u32], [1i32]);
                let mut x = [0.0];
                fmi2GetRealOutputDerivatives(c, v.as_ptr(), 1, order.as_ptr(), x.as_mut_ptr())
            }
            F::DoStep => {
                fails_to_error = true;
                next = S::StepComplete;
                let t = if rng.chance(0.05) {
                    o.time + 0.5
                } else {
                    o.time
                };
                let h = if rng.chance(0.05) {
                    rng.nasty()
                } else {
                    10f64.powf(rng.range(-5.0, 1.5))
                };
                let s = fmi2DoStep(c, t, h, 1);
                if s == OK || s == WARNING {
                    st.steps += 1;
                    o.time = t + h;
                }
                s
            }
            F::CancelStep => fmi2CancelStep(c),
            F::GetStatus => {
                let mut x = 0;
                fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut x)
            }
        }
    };
    st.calls += 1;
    if o.trail.len() == 8 {
        o.trail.remove(0);
    }
    o.trail.push(format!("{f:?} in {before:?}: {status}"));
    match status {
        OK => st.ok += 1,
        WARNING => st.warning += 1,
        _ => st.error += 1,
    }
    if !allowed_here {
        st.forbidden += 1;
        if status != ERROR {
            return Some(format!(
                "{f:?} in {before:?} (forbidden) gave {status}, not fmi2Error"
            ));
        }
        // GetTypesPlatform has no instance; every other refusal names the reason.
        let said = last_message(o.env).filter(|m| Some(m.seq) != seq_before && m.status == ERROR);
        if !said.is_some_and(|m| m.text.contains("illegal call sequence")) {
            return Some(format!(
                "{f:?} in {before:?} refused without saying it is out of sequence"
            ));
        }
        return None; // refused: nothing changes
    }
    match status {
        OK | WARNING => {
            o.s = next;
            if let Some(x) = finite.iter().find(|x| !x.is_finite()) {
                return Some(format!("{f:?} in {before:?} gave {x} with status {status}"));
            }
        }
        ERROR => {
            if fails_to_error {
                o.s = S::Error;
            }
            // Every error says why, and the FMU's own view of the state is the standard's.
            match last_message(o.env) {
                Some(m) if Some(m.seq) != seq_before && m.status == ERROR => {
                    if m.text.contains("illegal call sequence") || m.text.contains("internal error")
                    {
                        return Some(format!("{f:?} in {before:?}: {}", m.text));
                    }
                }
                _ => {
                    return Some(format!(
                        "{f:?} in {before:?} gave fmi2Error without a message"
                    ))
                }
            }
        }
        // fmi2Discard: "status not available" (FMI 2.0, 4.2.3), for the status getters only.
        DISCARD if f == F::GetStatus => {}
        other => return Some(format!("{f:?} gave status {other}")),
    }
    None
}

#[test]
fn random_call_sequences_follow_the_state_table() {
    let sequences = 25 * crate::scale();
    let mut rng = Rng::new(crate::seed());
    let mut st = Stats {
        calls: 0,
        ok: 0,
        warning: 0,
        error: 0,
        forbidden: 0,
        steps: 0,
    };
    let mut findings = Vec::new();
    let t0 = std::time::Instant::now();
    for seq in 0..sequences {
        let env = fresh_env();
        let c = instantiate_raw("fuzz", &guid(), None, env, false).expect("instantiate");
        let mut o = Oracle {
            env,
            s: S::Instantiated,
            time: 0.0,
            saved: Vec::new(),
            bytes: Vec::new(),
            bytes_state: (S::Instantiated, 0.0),
            trail: Vec::new(),
        };
        let n = 50 + rng.below(250);
        for _ in 0..n {
            let r = no_panic("call", || call(&mut rng, c, &mut o, &mut st));
            match r {
                Ok(None) => {}
                Ok(Some(f)) | Err(f) => {
                    findings.push(format!(
                        "sequence {seq}: {f} (after {})",
                        o.trail.join("; ")
                    ));
                    break;
                }
            }
        }
        unsafe {
            for (mut h, _, _) in o.saved.drain(..) {
                fmi2FreeFMUstate(c, &mut h);
            }
            fmi2FreeInstance(c);
        }
        forget_messages(env);
    }
    report(
        "calls",
        &format!(
            "{} calls in {sequences} sequences ({} fmi2OK, {} fmi2Warning, {} fmi2Error, {} of them forbidden by the state table; {} steps) in {:.1} s",
            st.calls,
            st.ok,
            st.warning,
            st.error,
            st.forbidden,
            st.steps,
            t0.elapsed().as_secs_f64()
        ),
        &findings,
    );
}
