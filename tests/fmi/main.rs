//! Tests of src/fmi and src/fmu: the FMU through its exported C functions.
//! One binary per area of `src/` (as nalgebra's tests/lib.rs): each file below was a test
//! binary of its own; `cargo test --release --test fmi` runs them, `-- <file name>::` one.
use myofmu_test_support as support;
myofmu_test_support::install_alloc_counter!();

mod fmi_alloc;
mod fmi_calls;
mod fmi_capacity;
mod fmi_compliant;
mod fmi_dlopen;
mod fmi_fatigue;
mod fmi_foot_contact;
mod fmi_forward;
mod fmi_header;
mod fmi_interface;
mod fmi_model_file;
mod fmi_muscles;
mod fmi_reliability;
mod fmi_state;
mod fmi_threads;
mod fmi_values;
