//! The subject01 walking trial as FMU inputs, for the examples that drive the FMU through its
//! C entry points (`abi_table`, `soak`): each motion and foot-load input's value reference
//! and the trial column that feeds it, and the Real outputs.
use myofmu::fmu::interface::{variables, Causality, Role, Spec, Type, Variable};

pub struct Trial {
    /// Rows of `trial/subject01_walk1_inputs.csv` (time first).
    pub rows: Vec<Vec<f64>>,
    pub in_vr: Vec<u32>,
    pub in_col: Vec<usize>,
    pub out_vr: Vec<u32>,
    pub vars: Vec<Variable>,
}

/// The trial's header and rows; `None` (after saying so) when ../shared is not beside the
/// repository.
pub fn table() -> Option<(Vec<String>, Vec<Vec<f64>>)> {
    let csv = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/reference/opensim/trial/subject01_walk1_inputs.csv"
    );
    let Ok(text) = std::fs::read_to_string(csv) else {
        eprintln!("SKIPPED: {csv} is absent (../shared beside the repository)");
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
