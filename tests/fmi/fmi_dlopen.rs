//! The shared library as an importer loads it (dlopen): it runs, and gives what the rlib gives.
use crate::support::fmi_support;

use std::ffi::CString;

use fmi_support::*;
use fmi_sys::fmi2::{fmi2Type_fmi2CoSimulation, Fmi2Binding};

#[test]
fn dlopened_library_steps_like_the_rlib() {
    let so = cdylib();
    let lib = unsafe { Fmi2Binding::new(&so) }.unwrap_or_else(|e| panic!("{}: {e}", so.display()));
    let env = fresh_env();
    let cb = callbacks(env);
    let name = CString::new("dl").unwrap();
    let g = guid();
    let outs = output_vrs();
    let reference = Fmu::new("dl_reference");
    reference.init(0.0);
    unsafe {
        let c = lib.fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null(), "{:?}", messages(env));
        // As Fmu::new does for the reference: these motions are beyond the muscles.
        let tol = vr("reserve_tolerance");
        assert_eq!(lib.fmi2SetReal(c, &tol, 1, &1e6), OK);
        assert_eq!(lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(lib.fmi2EnterInitializationMode(c), OK);
        assert_eq!(lib.fmi2ExitInitializationMode(c), OK);
        for k in 0..10 {
            let t = k as f64 * 0.01;
            let (vrs, vals) = inputs_at(t);
            assert_eq!(
                lib.fmi2SetReal(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                OK
            );
            assert_eq!(lib.fmi2DoStep(c, t, 0.01, 1), OK);
            let mut v = vec![0.0; outs.len()];
            assert_eq!(
                lib.fmi2GetReal(c, outs.as_ptr(), outs.len(), v.as_mut_ptr()),
                OK
            );
            assert_eq!(
                bits(&v),
                bits(&reference.step_with_inputs(t, 0.01)),
                "step {k}"
            );
        }
        // Errors are reported through the logger from the loaded copy too.
        assert_eq!(lib.fmi2DoStep(c, 99.0, 0.01, 0), ERROR);
        assert_eq!(lib.fmi2Terminate(c), ERROR);
        lib.fmi2FreeInstance(c);
    }
    let m = messages(env);
    assert!(
        m.iter()
            .any(|m| m.text.contains("currentCommunicationPoint")),
        "{m:?}"
    );
    assert!(
        m.iter()
            .any(|m| m.text.contains("fmi2Terminate: illegal call sequence")),
        "{m:?}"
    );
}
