//! Tests of the `myofmu` command line (cli/): `myofmu run` on OpenSim's files, `myofmu import`.
use myofmu_test_support as support;
myofmu_test_support::install_alloc_counter!();

/// `myofmu args`: (exit code, stdout, stderr).
pub fn myofmu(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_myofmu"))
        .args(args)
        .output()
        .expect("the myofmu binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

mod cli_help;
mod cli_import;
mod cli_optimize;
mod cli_run;
