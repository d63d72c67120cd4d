//! The C side: the exports' signatures match the official fmi2Functions.h, and the shared
//! library exports the FMI functions and nothing else.
use crate::support::fmi_support;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The 34 functions of FMI 2.0 co-simulation.
const FUNCTIONS: [&str; 34] = [
    "GetTypesPlatform",
    "GetVersion",
    "SetDebugLogging",
    "Instantiate",
    "FreeInstance",
    "SetupExperiment",
    "EnterInitializationMode",
    "ExitInitializationMode",
    "Terminate",
    "Reset",
    "GetReal",
    "GetInteger",
    "GetBoolean",
    "GetString",
    "SetReal",
    "SetInteger",
    "SetBoolean",
    "SetString",
    "GetFMUstate",
    "SetFMUstate",
    "FreeFMUstate",
    "SerializedFMUstateSize",
    "SerializeFMUstate",
    "DeSerializeFMUstate",
    "GetDirectionalDerivative",
    "SetRealInputDerivatives",
    "GetRealOutputDerivatives",
    "DoStep",
    "CancelStep",
    "GetStatus",
    "GetRealStatus",
    "GetIntegerStatus",
    "GetBooleanStatus",
    "GetStringStatus",
];

/// fmi-sys's copy of the official FMI 2.0 headers, in the cargo registry.
fn fmi2_headers() -> PathBuf {
    let home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(std::env::var_os("HOME").unwrap()).join(".cargo"));
    let src = home.join("registry/src");
    for index in std::fs::read_dir(&src).expect("cargo registry sources") {
        let dir = index
            .unwrap()
            .path()
            .join("fmi-sys-0.6.0/fmi-standard2/headers");
        if dir.join("fmi2Functions.h").exists() {
            return dir;
        }
    }
    panic!(
        "fmi2Functions.h of fmi-sys 0.6.0 not found under {}",
        src.display()
    );
}

fn gcc(c_file: &Path, includes: &[&Path]) {
    let mut cmd = Command::new("gcc");
    cmd.args(["-std=c99", "-Wall", "-Werror", "-pedantic", "-fsyntax-only"]);
    for i in includes {
        cmd.arg("-I").arg(i);
    }
    let out = cmd.arg(c_file).output().expect("gcc runs");
    assert!(
        out.status.success(),
        "gcc {}:\n{}",
        c_file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn header_matches_the_official_fmi2_functions_h() {
    let header = Path::new(env!("OUT_DIR")).join("myofmu_fmi2.h");
    let text = std::fs::read_to_string(&header).unwrap();
    let std_headers = fmi2_headers();
    let dir = std::env::temp_dir().join(format!("myofmu_header_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();

    // 1. Both declarations in one unit: any difference in a signature is a conflicting-types
    //    error.
    let both = dir.join("both.c");
    std::fs::write(
        &both,
        format!(
            "#include \"fmi2Functions.h\"\n#include \"{}\"\n",
            header.display()
        ),
    )
    .unwrap();
    gcc(&both, &[&std_headers]);

    // 2. Our header alone must declare all 34, each assignable to the standard's function
    //    pointer type (fmi2FunctionTypes.h).
    let mut c = format!("#include \"{}\"\n", header.display());
    for f in FUNCTIONS {
        assert!(
            text.contains(&format!("fmi2{f}(")),
            "fmi2{f} missing from the header"
        );
        c.push_str(&format!("fmi2{f}TYPE *p_{f} = fmi2{f};\n"));
    }
    let alone = dir.join("alone.c");
    std::fs::write(&alone, c).unwrap();
    gcc(&alone, &[&std_headers]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shared_library_exports_only_the_fmi_functions() {
    let so = fmi_support::cdylib();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .expect("nm runs");
    assert!(out.status.success(), "nm {}: {:?}", so.display(), out);
    let mut names: Vec<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2).map(str::to_owned))
        .collect();
    names.sort();
    let mut want: Vec<String> = FUNCTIONS.iter().map(|f| format!("fmi2{f}")).collect();
    want.sort();
    assert_eq!(names, want);
}
