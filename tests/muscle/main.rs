//! Tests of src/muscle: Thelen2003 curves, equilibria and force bounds.
//! One binary per area of `src/` (as nalgebra's tests/lib.rs): each file below was a test
//! binary of its own; `cargo test --release --test muscle` runs them, `-- <file name>::` one.
use myofmu_test_support as support;
myofmu_test_support::install_alloc_counter!();

mod muscle_bounds;
mod muscle_curves;
mod muscle_derivatives;
