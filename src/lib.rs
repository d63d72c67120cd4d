//! myofmu: a human-leg musculoskeletal model (Delp et al. 1990, OpenSim gait2392) as an
//! FMI 2.0 co-simulation FMU.
//!
//! Layers, each knowing nothing of the one above it:
//! - [`model`]: the leg (immutable, from data) and its per-instance [`model::Workspace`]:
//!   kinematics, muscle paths, moment arms, inverse dynamics. No FMI here.
//! - [`muscle`]: Thelen2003 Hill muscle curves and force bounds.
//! - [`fatigue`]: muscle fatigue (Giat pH, three-compartment) as per-muscle force capacity.
//! - [`solver`]: the optimisation kernels (static optimisation, linear programs).
//! - [`capacity`]: the leg's dynamic capacity (maximal torques, accelerations, foot force;
//!   Komura et al. 1999) as warm-started linear programs over the muscle force bounds.
//! - [`analysis`]: static optimisation (several criteria, rigid or compliant tendon) and the
//!   muscle forces' joint reactions.
//! - [`forward`]: the muscle-driven leg as an ODE (state, held inputs, state derivative) for
//!   forward simulation with [`solver::DormandPrince`]. No FMI here.
//! - [`leg`]: the step pipeline (geometry, inverse dynamics, bounds, static optimisation,
//!   capacity, fatigue) with explicit inputs, parameters, outputs and memory. No FMI here.
//! - [`fmi`]: generic FMI 2.0 co-simulation glue (state machine, logging, FMU state, C entry points).
//!   No biomechanics here.
//! - [`fmu`]: the bridge: myofmu's variable table and its mapping onto [`leg`].

pub mod analysis;
pub mod capacity;
mod choices;
pub mod fatigue;
pub mod fmi;
pub mod fmu;
pub mod forward;
pub mod leg;
pub mod model;
pub mod muscle;
pub mod solver;
