//! The command line's conventions: help asked for (`--help`, `-h`, `help <command>`) is
//! printed on stdout with exit code 0, for `myofmu` and for each command; a usage error (no
//! command, an unknown one, a missing argument, a parameter without its value) is printed on
//! stderr with exit code 2 and nothing on stdout.

use crate::myofmu;

const COMMANDS: [&str; 5] = ["import", "scale", "run", "optimize", "describe"];

#[test]
fn help_is_on_stdout_with_exit_code_0() {
    for args in [&["--help"][..], &["-h"], &["help"]] {
        let (code, out, err) = myofmu(args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(out.contains("Usage: myofmu"), "{args:?}: {out}");
        for c in COMMANDS {
            assert!(out.contains(c), "{args:?} does not name {c}: {out}");
        }
        assert!(err.is_empty(), "{args:?}: {err}");
    }
    for c in COMMANDS {
        for args in [&[c, "--help"][..], &[c, "-h"], &["help", c]] {
            let (code, out, err) = myofmu(args);
            assert_eq!(code, 0, "{args:?}: {err}");
            assert!(
                out.contains(&format!("Usage: myofmu {c}")),
                "{args:?}: {out}"
            );
            assert!(err.is_empty(), "{args:?}: {err}");
        }
    }
    // Each command's help names its options; run's says how FMU parameters are given.
    let (_, out, _) = myofmu(&["scale", "--help"]);
    for o in ["--stature", "--mass", "--femur", "--output"] {
        assert!(out.contains(o), "scale --help does not name {o}: {out}");
    }
    let (_, out, _) = myofmu(&["run", "--help"]);
    for o in [
        "--loads",
        "--from",
        "--lowpass",
        "--<parameter> VALUE",
        "--criterion 5",
    ] {
        assert!(out.contains(o), "run --help does not name {o}: {out}");
    }
    // --help among run's other arguments is help, not an FMU parameter.
    let (code, out, _) = myofmu(&["run", "m.osim", "c.sto", "--criterion", "5", "--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("Usage: myofmu run"), "{out}");
}

#[test]
fn the_version_is_on_stdout_with_exit_code_0() {
    for flag in ["--version", "-V"] {
        let (code, out, err) = myofmu(&[flag]);
        assert_eq!(code, 0, "{err}");
        assert!(
            out.starts_with(&format!("myofmu {}", env!("CARGO_PKG_VERSION"))),
            "{out}"
        );
        assert!(out.contains("GUID {"), "{out}");
    }
}

#[test]
fn usage_errors_are_on_stderr_with_exit_code_2() {
    let cases: [(&[&str], &str); 8] = [
        (&[], "Usage: myofmu"),
        (&["bogus"], "bogus"),
        (&["--bogus"], "--bogus"),
        (&["import", "m.osim"], "--output"),
        (&["scale", "m.json", "-o"], "--output"),
        (
            &["scale", "m.json", "-o", "x.json", "--mass", "heavy"],
            "heavy",
        ),
        (&["run", "m.osim"], "coordinates"),
        (
            &["run", "m.osim", "c.sto", "--criterion"],
            "--criterion needs a value",
        ),
    ];
    for (args, says) in cases {
        let (code, out, err) = myofmu(args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(out.is_empty(), "{args:?} printed on stdout: {out}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    let (code, _, err) = myofmu(&["run", "m.osim", "c.sto", "--from", "soon"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("soon") && err.contains("not a number"),
        "{err}"
    );
    let (code, _, err) = myofmu(&["run", "m.osim", "c.sto", "--lowpass", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("-1 for none"), "{err}");
}

#[test]
fn a_failing_command_says_why_on_stderr_with_exit_code_2() {
    let missing = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("no_such_model.json");
    let (code, out, err) = myofmu(&["describe", missing.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(out.is_empty(), "{out}");
    assert!(
        err.starts_with("myofmu: ") && err.contains("no_such_model.json"),
        "{err}"
    );
}
