//! Joint reactions from OpenSim's own static-optimization muscle forces against OpenSim's
//! JointReaction on the subject01 trial: isolates the reaction computation from the
//! optimisation (the 2%-of-peak RMS criterion, and the moments reported).
use crate::support::common;
use myofmu::model::{Model, Workspace};

#[test]
fn reactions_from_opensim_forces_match_joint_reaction() {
    let (Some(inp), Some(so), Some(jr)) = (
        common::reference("trial/subject01_walk1_inputs.csv"),
        common::reference("results/subject01_StaticOptimization_force.sto"),
        common::reference("results/subject01_rleg_JointReaction_ReactionLoads.sto"),
    ) else {
        return;
    };
    let Some(foot) = common::FootLoad::load() else {
        return;
    };
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let t = common::read_csv(&inp);
    let so = common::read_sto(&so);
    let jr = common::read_sto(&jr);
    let mut ws = Workspace::new(&model);
    let joints = [
        ("hip_r", "femur_r"),
        ("knee_r", "tibia_r"),
        ("ankle_r", "talus_r"),
    ];
    let mut sq = [[0.0; 2]; 3];
    let mut peak = [[0.0f64; 2]; 3];
    let mut n = 0;
    for r in 0..jr.rows.len() {
        let time = jr.f(r, "time");
        let row = ((time - 0.5) * 1000.0).round() as usize;
        if row >= t.rows.len() {
            continue;
        }
        assert!((so.f(r, "time") - time).abs() < 1e-9);
        let col = |s: &str| -> Vec<f64> {
            model
                .coordinates
                .iter()
                .map(|c| t.f(row, &format!("{}{s}", c.name)))
                .collect()
        };
        model.evaluate(&mut ws, &col(""), &col("_u"), &col("_udot"), &foot.at(time));
        let tension: Vec<f64> = model.muscles.iter().map(|m| so.f(r, &m.name)).collect();
        model.joint_reactions(&mut ws, &tension);
        for (k, (jn, body)) in joints.iter().enumerate() {
            let b = model.body_index(body).unwrap();
            for (w, v) in [("f", ws.reaction_force[b]), ("m", ws.reaction_moment[b])]
                .iter()
                .enumerate()
                .map(|(w, x)| (w, x.1))
            {
                let tag = ["f", "m"][w];
                let refv = [0, 1, 2].map(|i| {
                    jr.f(
                        r,
                        &format!("{jn}_on_{body}_in_ground_{tag}{}", ["x", "y", "z"][i]),
                    )
                });
                let e: f64 = (0..3).map(|i| (v[i] - refv[i]).powi(2)).sum();
                sq[k][w] += e;
                peak[k][w] = peak[k][w].max(refv.iter().map(|x| x * x).sum::<f64>().sqrt());
            }
        }
        n += 1;
    }
    assert!(n >= 150);
    for (k, (jn, _)) in joints.iter().enumerate() {
        let rms_f = (sq[k][0] / n as f64).sqrt();
        let rms_m = (sq[k][1] / n as f64).sqrt();
        eprintln!(
            "{jn}: force RMS error {rms_f:.3e} N (peak {:.0} N, {:.4}%), moment RMS error {rms_m:.3e} N m (peak {:.2} N m)",
            peak[k][0],
            100.0 * rms_f / peak[k][0],
            peak[k][1]
        );
        // The issue asks 2% of peak for the full pipeline; with OpenSim's own forces the
        // reaction computation alone must do far better.
        assert!(rms_f <= 1e-3 * peak[k][0], "{jn} force");
    }
}
