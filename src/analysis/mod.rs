//! What the leg does at each step, built on the model core, the muscle model and the solver:
//! static optimisation (muscle forces, reserves) and, through the model, joint reactions.
pub mod static_opt;

pub use static_opt::{
    Carry, Criterion, Extras, Pad, Previous, Shape, SoSettings, StaticOptimization, Support,
    TendonMode,
};
