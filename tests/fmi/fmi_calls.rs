//! Call sequence, instantiation and logging, through the exported C functions.
use crate::support::fmi_support;

use std::ffi::CStr;

use fmi_support::*;
use fmi_sys::fmi2::*;
use myofmu::fmu::exports::*;

#[test]
fn wrong_state_calls_fail_with_a_message_and_the_instance_lives_on() {
    let f = Fmu::new("wrong_state");
    let out = output_vrs();
    let mut x = 0.0;
    unsafe {
        // Instantiated: no stepping, no reading, no leaving a mode not entered, no terminating.
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.01, 0), ERROR);
        assert_eq!(fmi2GetReal(f.c, out.as_ptr(), 1, &mut x), ERROR);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
        assert_eq!(fmi2Terminate(f.c), ERROR);
        assert_eq!(fmi2CancelStep(f.c), ERROR);
        let mut st = 0;
        assert_eq!(
            fmi2GetStatus(f.c, fmi2StatusKind_fmi2DoStepStatus, &mut st),
            ERROR
        );
        f.setup(0.0);
        // Initialization mode: no second setup, no stepping yet.
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        assert_eq!(fmi2EnterInitializationMode(f.c), ERROR);
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.01, 0), ERROR);
        f.exit_init();
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.01, 0), OK);
        assert_eq!(fmi2Terminate(f.c), OK);
        // Terminated: no stepping and no inputs, but outputs can be read.
        assert_eq!(fmi2DoStep(f.c, 0.01, 0.01, 0), ERROR);
        assert_eq!(f.set_real(&[vr("q.knee_angle_r")], &[-0.5]), ERROR);
        assert_eq!(f.get_real(&out[..3]).0, OK);
        // And Reset brings it back.
        assert_eq!(fmi2Reset(f.c), OK);
    }
    f.init(0.0);
    assert_eq!(f.do_step(0.0, 0.01), OK);
    let m = f.messages();
    let illegal: Vec<_> = m
        .iter()
        .filter(|m| m.text.contains("illegal call sequence"))
        .collect();
    assert_eq!(illegal.len(), 11, "{m:#?}");
    assert!(illegal.iter().all(|m| m.status == ERROR
        && m.category == "logStatusError"
        && m.instance == "wrong_state"));
    assert!(illegal[0]
        .text
        .starts_with("fmi2DoStep: illegal call sequence"));
    assert!(illegal[0].text.contains("Instantiated"));
}

#[test]
fn null_instance_is_refused() {
    unsafe {
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2Reset(std::ptr::null_mut()), ERROR);
        fmi2FreeInstance(std::ptr::null_mut());
    }
}

#[test]
fn wrong_guid_type_or_name_gives_null_with_a_reason() {
    let env = fresh_env();
    let bad = std::ffi::CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    assert!(instantiate_raw("bad_guid", &bad, None, env, false).is_none());
    let m = messages(env);
    assert_eq!(m.len(), 1, "{m:?}");
    assert!(m[0].text.contains("GUID") && m[0].status == ERROR, "{m:?}");

    let env = fresh_env();
    assert!(instantiate_raw("", &guid(), None, env, false).is_none());
    assert!(messages(env)[0].text.contains("instanceName"));

    let env = fresh_env();
    let name = std::ffi::CString::new("me").unwrap();
    let cb = callbacks(env);
    let g = guid();
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2ModelExchange,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(messages(env)[0].text.contains("fmi2CoSimulation"));

    // No callbacks at all: nothing to report with, still NULL and no crash.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn null_logger_is_tolerated() {
    let name = std::ffi::CString::new("silent").unwrap();
    let g = guid();
    let cb = callbacks_with(None);
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            1,
        );
        assert!(!c.is_null());
        // Errors and warnings that would be logged.
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), ERROR);
        let v = [vr("q.knee_angle_r")];
        assert_eq!(fmi2SetReal(c, v.as_ptr(), 1, [f64::NAN].as_ptr()), ERROR);
        assert_eq!(fmi2SetReal(c, v.as_ptr(), 1, [2.5].as_ptr()), WARNING);
        fmi2FreeInstance(c);
    }
}

#[test]
fn component_environment_and_instance_name_come_back() {
    let env = fresh_env();
    let c = instantiate_raw("who%s_am_i", &guid(), None, env, false).unwrap();
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), ERROR);
        fmi2FreeInstance(c);
    }
    let m = messages(env);
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].env, env);
    // The name is not a format string: its % arrives as given.
    assert_eq!(m[0].instance, "who%s_am_i");
}

#[test]
fn debug_logging_categories() {
    let f = Fmu::new("debug_logging");
    let (_k, cats) = c_strings(&["logCalls"]);
    unsafe {
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, cats.as_ptr()), OK);
    }
    f.init(0.0);
    let calls: Vec<_> = f
        .messages()
        .into_iter()
        .filter(|m| m.category == "logCalls")
        .map(|m| m.text)
        .collect();
    assert_eq!(
        calls,
        [
            "fmi2SetupExperiment",
            "fmi2EnterInitializationMode",
            "fmi2ExitInitializationMode"
        ]
    );
    let (_k, bad) = c_strings(&["logNothing"]);
    unsafe {
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, bad.as_ptr()), ERROR);
        // All off: even errors are then silent.
        assert_eq!(fmi2SetDebugLogging(f.c, 0, 0, std::ptr::null()), OK);
    }
    let n = f.messages().len();
    assert_eq!(f.do_step(5.0, 0.1), ERROR);
    assert_eq!(f.messages().len(), n);
    assert!(f
        .messages()
        .iter()
        .any(|m| m.text.contains("logNothing") && m.status == ERROR));
}

#[test]
fn version_and_platform() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str(), Ok("2.0"));
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str(),
            Ok("default")
        );
    }
}

#[test]
fn resources_are_read_from_a_percent_encoded_file_uri() {
    let dir = std::env::temp_dir().join(format!("myofmu res {}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(myofmu::fmu::MODEL_FILE);
    std::fs::write(&file, myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let uri = format!("file://{}", dir.display()).replace(' ', "%20");
    for u in [uri.clone(), uri.replacen("file://", "file:", 1)] {
        let env = fresh_env();
        let c = instantiate_raw("res", &guid(), Some(&u), env, false);
        assert!(c.is_some(), "{u}: {:?}", messages(env));
        unsafe { fmi2FreeInstance(c.unwrap()) };
        assert!(messages(env).is_empty(), "{:?}", messages(env));
    }
    // Model data edited after packaging no longer matches the GUID.
    std::fs::write(
        &file,
        myofmu::fmu::EMBEDDED_MODEL.replacen("\"name\"", "\"name\" ", 1),
    )
    .unwrap();
    let env = fresh_env();
    assert!(instantiate_raw("res", &guid(), Some(&uri), env, false).is_none());
    assert!(
        messages(env)[0].text.contains("GUID"),
        "{:?}",
        messages(env)
    );
    // A directory without the file: the built-in copy (the same data) is used, with a warning.
    std::fs::remove_file(&file).unwrap();
    let env = fresh_env();
    let c = instantiate_raw("res", &guid(), Some(&uri), env, false).unwrap();
    unsafe { fmi2FreeInstance(c) };
    assert_eq!(messages(env)[0].status, WARNING);
    std::fs::remove_dir_all(&dir).unwrap();

    let env = fresh_env();
    assert!(instantiate_raw("res", &guid(), Some("http://x/y"), env, false).is_none());
    assert!(messages(env)[0].text.contains("fmuResourceLocation"));
}

#[test]
fn unsupported_optional_functions_say_why() {
    let f = Fmu::new("optional");
    f.init(0.0);
    let v = [vr("tau.knee_angle_r")];
    let mut x = [0.0];
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(
                f.c,
                v.as_ptr(),
                1,
                v.as_ptr(),
                1,
                x.as_ptr(),
                x.as_mut_ptr()
            ),
            ERROR
        );
        assert_eq!(
            fmi2GetRealOutputDerivatives(f.c, v.as_ptr(), 1, [1].as_ptr(), x.as_mut_ptr()),
            ERROR
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(f.c, v.as_ptr(), 1, [1].as_ptr(), x.as_ptr()),
            ERROR
        );
        let mut t = -1.0;
        assert_eq!(f.do_step(0.0, 0.25), OK);
        assert_eq!(
            fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            OK
        );
        assert_eq!(t, 0.25);
        let mut b = 7;
        assert_eq!(
            fmi2GetBooleanStatus(f.c, fmi2StatusKind_fmi2Terminated, &mut b),
            OK
        );
        assert_eq!(b, 0);
    }
    let m = f.messages();
    assert!(m[0].text.contains("providesDirectionalDerivative"), "{m:?}");
    assert!(m[1].text.contains("maxOutputDerivativeOrder"), "{m:?}");
    assert!(m[2].text.contains("canInterpolateInputs"), "{m:?}");
}
