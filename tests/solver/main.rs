//! Tests of src/solver: the dual Newton kernel and the LPs against Clarabel.
//! One binary per area of `src/` (as nalgebra's tests/lib.rs): each file below was a test
//! binary of its own; `cargo test --release --test solver` runs them, `-- <file name>::` one.
use myofmu_test_support as support;
myofmu_test_support::install_alloc_counter!();

mod solver_alloc;
mod solver_box_lsq;
mod solver_disk;
mod solver_lp;
mod solver_minmax;
mod solver_ode;
mod solver_power;
mod solver_qp;
mod solver_stalled;
