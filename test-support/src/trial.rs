//! The subject01 walking trial (`../shared/reference/opensim/trial/subject01_walk1_inputs.csv`:
//! time, then per coordinate `c`, `c_u`, `c_udot`, and the foot load), as the benches and
//! examples read it: as motion frames of a model ([`frames`]), as a plain table ([`table`]),
//! or as FMU inputs with their value references ([`load`]).
use myofmu::fmu::interface::{variables, Causality, Role, Spec, Type, Variable};
use myofmu::model::Model;
use myofmu_opensim::storage::{read_motion_csv, MotionFrame};
use std::path::PathBuf;

/// The trial's CSV file (present when ../shared is beside the repository).
pub fn path() -> PathBuf {
    crate::common::root().join("../shared/reference/opensim/trial/subject01_walk1_inputs.csv")
}

/// The trial's q, qd, qdd per row for `model`'s coordinates; `None` (silently: each caller
/// says what it does instead) when ../shared is absent.
pub fn frames(model: &Model) -> Option<Vec<MotionFrame>> {
    read_motion_csv(&path(), model).ok()
}

/// The trial's header and rows; `None` (after saying so) when ../shared is absent.
pub fn table() -> Option<(Vec<String>, Vec<Vec<f64>>)> {
    let csv = path();
    let Ok(text) = std::fs::read_to_string(&csv) else {
        eprintln!(
            "SKIPPED: {} is absent (../shared beside the repository)",
            csv.display()
        );
        return None;
    };
    let mut lines = text.lines();
    let head = lines.next()?.split(',').map(String::from).collect();
    let rows = lines
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    Some((head, rows))
}

/// The trial as FMU inputs of the built-in model's interface.
pub struct Trial {
    /// Rows of the trial (time first).
    pub rows: Vec<Vec<f64>>,
    /// Each motion and foot-load input's value reference, and the column that feeds it.
    pub in_vr: Vec<u32>,
    pub in_col: Vec<usize>,
    /// The Real outputs.
    pub out_vr: Vec<u32>,
    pub vars: Vec<Variable>,
}

/// The trial against the built-in model's interface; `None` when ../shared is absent.
pub fn load() -> Option<Trial> {
    let (head, rows) = table()?;
    let spec = Spec::from_model_json(myofmu::fmu::EMBEDDED_MODEL).expect("the built-in model");
    let vars = variables(&spec);
    let mut inputs: Vec<(u32, usize)> = Vec::new();
    for v in &vars {
        let col = match v.role {
            Role::Q(i) => spec.coordinates[i].name.clone(),
            Role::Qd(i) => format!("{}_u", spec.coordinates[i].name),
            Role::Qdd(i) => format!("{}_udot", spec.coordinates[i].name),
            Role::FootForce(k) => format!("foot_force_{}", ["x", "y", "z"][k]),
            Role::FootPoint(k) => format!("foot_point_{}", ["x", "y", "z"][k]),
            Role::FootTorque(k) => format!("foot_torque_{}", ["x", "y", "z"][k]),
            _ => continue,
        };
        let at = head.iter().position(|h| *h == col).expect("a trial column");
        inputs.push((v.vr, at));
    }
    let (in_vr, in_col) = inputs.into_iter().unzip();
    let out_vr = vars
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == Type::Real)
        .map(|v| v.vr)
        .collect();
    Some(Trial {
        rows,
        in_vr,
        in_col,
        out_vr,
        vars,
    })
}
