//! Tests of src/leg: the step pipeline outside the FMU.
//! One binary per area of `src/`; `cargo test --release --test leg` runs it.
#[path = "../support/mod.rs"]
mod support;

mod leg_memory;
mod leg_pad;
mod leg_seat;
