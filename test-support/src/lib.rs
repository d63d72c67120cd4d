//! Support shared by every test binary (the root package's `tests/<area>/` and `cli/tests/`):
//! OpenSim reference data and tables (`common`), FMI calls through the rlib (`fmi_support`,
//! `variadic_logger`), the foot-contact target (`contact_target`), the per-thread counting
//! allocator of the no-allocation tests (`alloc_counter`, installed in a test binary by
//! [`install_alloc_counter!`]), the solver checks (`solver_common`), the synthetic problems and
//! the random generator (`testgen`), the subject01 trial as benches and examples read it
//! (`trial`) and the benches' medians (`stats`).
//!
//! A test binary's main.rs names it `support` (`use myofmu_test_support as support;`), so
//! that the test files reach it as `crate::support::...`.
pub mod alloc_counter;
pub mod common;
pub mod contact_target;
pub mod fmi_support;
pub mod solver_common;
pub mod stats;
pub mod testgen;
pub mod trial;
pub mod variadic_logger;

#[cfg(test)]
install_alloc_counter!();
