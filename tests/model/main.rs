//! Tests of src/model: geometry, kinematics, inverse dynamics, reactions, the importers.
//! One binary per area of `src/` (as nalgebra's tests/lib.rs): each file below was a test
//! binary of its own; `cargo test --release --test model` runs them, `-- <file name>::` one.
use myofmu_test_support as support;
myofmu_test_support::install_alloc_counter!();

mod model_core;
mod model_foot_contact;
mod model_forward_dynamics;
mod model_forward_leg;
mod model_forward_opensim;
mod model_geometry;
mod model_import_legacy;
mod model_inverse_dynamics;
mod model_millard;
mod model_muscle_groups;
mod model_natural_spline;
mod model_no_alloc;
mod model_rajagopal;
mod model_reactions;
mod model_scale;
