//! Optimal control of the muscle-driven leg (Komura et al., paper 002): states and controls
//! of the leg's own forward dynamics ([`myofmu::forward`], the FMU's forward mode) transcribed
//! by direct collocation into a sparse nonlinear program that IPOPT solves
//! ([`myofmu_nlp`]).
//!
//! - [`FreeLeg`]: the leg with a few coordinates free, the rest held, and its Jacobian.
//! - [`collocation`]: Hermite–Simpson direct collocation of any such ODE as a sparse NLP.
//! - [`kick`]: the time-optimal kick (paper 002's experiment on paper 000's start).
//! - [`repeat`]: optimal kicks again and again, the fatigue carried from kick to kick.
//! - [`press`]: the minimal-effort press of the clutch pedal (issue 33, point 6).
pub mod collocation;
pub mod dynamics;
pub mod kick;
pub mod press;
pub mod repeat;

pub use dynamics::{FreeLeg, LegError};
/// The solver's words, for callers that do not depend on it.
pub use myofmu_nlp::{OptionValue, Status};
