//! Tests of src/analysis: static optimisation and joint reactions against OpenSim.
//! One binary per area of `src/` (as nalgebra's tests/lib.rs): each file below was a test
//! binary of its own; `cargo test --release --test analysis` runs them, `-- <file name>::` one.
#[path = "../support/mod.rs"]
mod support;

mod muscle_static_optimization;
mod so_opensim;
