//! The bridge between the leg model and the FMI glue: the variable table ([`interface`], the
//! `myofmu-interface` crate that build.rs also uses), the slave that steps the model ([`app`])
//! and the FMI C entry points instantiated for it ([`exports`]).

pub mod app;
pub mod model_file;
mod places;
pub use myofmu_interface as interface;

pub use app::LegApp;

crate::fmi::export_fmi2!(LegApp);

/// The GUID of this build (computed by build.rs from the model data and the interface).
pub const GUID: &str = env!("MYOFMU_GUID");
/// `model_hash` of the built-in model data (build.rs), so no instance hashes it again.
pub const MODEL_HASH: &str = env!("MYOFMU_MODEL_HASH");
/// Base name of the model data file, as packaged under the FMU's `resources/`.
pub const MODEL_FILE: &str = env!("MYOFMU_MODEL_FILE");
/// The model data chosen at build time (`data/gait2392_r.json` or `$MYOFMU_MODEL`), used when
/// the importer gives no resource location.
pub const EMBEDDED_MODEL: &str = include_str!(env!("MYOFMU_MODEL_PATH"));

/// The interface of the embedded model.
pub fn embedded_spec() -> interface::Spec {
    interface::Spec::from_model_json(EMBEDDED_MODEL).expect("build.rs checked the model data")
}

/// The variable table of the embedded model: names, value references, units...
pub fn variables() -> Vec<interface::Variable> {
    interface::variables(&embedded_spec())
}

/// Value reference of a variable of the embedded model, by name.
pub fn value_reference(name: &str) -> Option<u32> {
    variables().iter().find(|v| v.name == name).map(|v| v.vr)
}
