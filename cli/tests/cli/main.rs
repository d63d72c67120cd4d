//! Tests of the `myofmu` command line (cli/): `myofmu run` on OpenSim's files, `myofmu import`.
use myofmu_test_support as support;
myofmu_test_support::install_alloc_counter!();

mod cli_help;
mod cli_import;
mod cli_optimize;
mod cli_run;
