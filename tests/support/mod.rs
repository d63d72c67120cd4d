//! Support shared by every test binary (one copy each, through `#[path]` in its main.rs):
//! OpenSim reference data and tables (`common`), FMI calls through the rlib (`fmi_support`),
//! the per-thread counting allocator of the no-allocation tests (`alloc_counter`, which
//! installs itself as the binary's global allocator), and the solver checks (`solver_common`).
#![allow(dead_code)]
pub mod alloc_counter;
pub mod common;
pub mod contact_target;
pub mod fmi_support;
pub mod solver_common;
pub mod variadic_logger;
