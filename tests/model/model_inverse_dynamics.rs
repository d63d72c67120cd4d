//! Inverse dynamics of the subject01 right leg on the walking trial against OpenSim's
//! InverseDynamicsTool: RMS <= 0.1 N m and max <= 0.5 N m per coordinate over 1500 rows.
use crate::support::common;
use myofmu::model::{ExternalLoad, Model, Workspace};

/// q, qd, qdd and the foot load of one trial row.
pub type Frame = (Vec<f64>, Vec<f64>, Vec<f64>, ExternalLoad);

/// Reads the ready FMU inputs: q, qd, qdd (model order) and the foot load, per row.
pub fn trial_inputs(model: &Model, t: &common::Table) -> Vec<Frame> {
    (0..t.rows.len())
        .map(|r| {
            let col = |suffix: &str| -> Vec<f64> {
                model
                    .coordinates
                    .iter()
                    .map(|c| t.f(r, &format!("{}{suffix}", c.name)))
                    .collect()
            };
            let v = |p: &str| {
                [
                    t.f(r, &format!("{p}_x")),
                    t.f(r, &format!("{p}_y")),
                    t.f(r, &format!("{p}_z")),
                ]
            };
            let load = ExternalLoad {
                force: v("foot_force"),
                point: v("foot_point"),
                torque: v("foot_torque"),
            };
            (col(""), col("_u"), col("_udot"), load)
        })
        .collect()
}

#[test]
fn subject01_walk_matches_opensim() {
    let (Some(inp), Some(id)) = (
        common::reference("trial/subject01_walk1_inputs.csv"),
        common::reference("results/subject01_walk1_inverse_dynamics.sto"),
    ) else {
        return;
    };
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let t = common::read_csv(&inp);
    let r = common::read_sto(&id);
    assert_eq!(t.rows.len(), 1500);
    assert_eq!(r.rows.len(), 1500);
    let Some(foot) = common::FootLoad::load() else {
        return;
    };
    let mut ws = Workspace::new(&model);
    let nl = model.n_leg();
    let mut sq = vec![0.0; nl];
    let mut mx = vec![0.0f64; nl];
    for (row, (q, qd, qdd, _)) in trial_inputs(&model, &t).iter().enumerate() {
        let load = &foot.at(t.f(row, "time"));
        assert!((t.f(row, "time") - r.f(row, "time")).abs() < 1e-9);
        model.evaluate(&mut ws, q, qd, qdd, load);
        for (k, c) in model.leg_coordinates().iter().enumerate() {
            let e = ws.tau[k] - r.f(row, &format!("{}_moment", c.name));
            sq[k] += e * e;
            mx[k] = mx[k].max(e.abs());
        }
    }
    let mut ok = true;
    for (k, c) in model.leg_coordinates().iter().enumerate() {
        let rms = (sq[k] / 1500.0).sqrt();
        eprintln!("{:18} RMS {:.2e} N m  max {:.2e} N m", c.name, rms, mx[k]);
        ok &= rms <= 0.1 && mx[k] <= 0.5;
    }
    assert!(ok, "inverse dynamics outside tolerance");
}
