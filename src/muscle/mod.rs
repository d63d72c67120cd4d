//! Hill-type muscle models: OpenSim's `Thelen2003Muscle` (curves, fixed-width pennation,
//! first-order activation), its rigid-tendon active force and compliant fiber-tendon
//! equilibrium, and the muscle force bounds of Komura et al. 1999 (eq. 13-15).
//!
//! Build a [`Thelen`] once per muscle from its [`ThelenParams`], then per step:
//! - rigid tendon (OpenSim static optimisation, `use_muscle_physiology`): force at activation
//!   `a` is `a * Thelen::rigid_max_active_force(lmt, vmt)`; bounds by `Thelen::rigid_bounds`.
//! - compliant tendon: `Thelen::equilibrium(a, lmt, vel, strength)`, bounds by
//!   `Thelen::compliant_bounds`, with [`FiberVelocity::StiffnessSplit`] of this instant's
//!   lengthening speed (OpenSim's `equilibrateMuscles` rule), or [`FiberVelocity::Zero`].
//! - a whole leg without allocating: [`bounds_into`].
//!
//! OpenSim's `Millard2012EquilibriumMuscle` (Rajagopal et al. 2016's muscles, issue 34): its
//! curves, [`MillardCurves`] from [`MillardParams`] ([`millard`], built by [`millard_curves`]
//! of [`bezier`] segments), its rigid-tendon force and bounds ([`Millard`]) and its compliant
//! tendon's fiber-tendon equilibrium and bounds ([`millard_compliant`]:
//! `Millard::compliant_equilibrium`, `Millard::compliant_bounds`, as OpenSim's
//! `computeFiberEquilibrium`).
pub mod bezier;
pub mod curves;
pub mod derivatives;
pub mod millard;
pub mod millard_compliant;
pub mod millard_curves;
pub mod millard_rigid;
pub mod params;
pub mod pennation;
pub mod thelen;

pub use derivatives::FiberRate;
pub use millard::{MillardCurves, MillardParams};
pub use millard_compliant::MillardEquilibrium;
pub use millard_rigid::Millard;
pub use params::ThelenParams;
pub use thelen::{
    bounds_into, Equilibrium, EquilibriumStatus, FiberVelocity, ForceBounds, RigidFiber,
    TendonModel, Thelen,
};
