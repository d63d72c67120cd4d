//! Hip, knee and ankle reaction forces on the subject01 walking trial under the six
//! recruitment criteria (the comparison of the recruitment-criteria paper, Figure 2). Writes
//! `target/criteria_reactions.csv`; `.venv/bin/myofmu-plot-criteria-reactions` plots it.
//! Run: `cargo run --release --example criteria_reactions` (needs ../shared).
use myofmu::analysis::{Carry, Criterion, SoSettings, StaticOptimization};
use myofmu::model::{Model, Workspace};
use myofmu_opensim::storage::{ExternalLoadSeries, Storage};
use myofmu_test_support::trial;
use std::fmt::Write;
use std::path::Path;

fn main() -> Result<(), String> {
    let root = env!("CARGO_MANIFEST_DIR");
    let shared = format!("{root}/../shared/reference/opensim/trial");
    let model = Model::load(Path::new(&format!("{root}/data/subject01_r.json")))?;
    // The trial's q, qd, qdd; the foot load rebuilt from the GRF file (the CSV's is zero).
    let rows = trial::frames(&model)
        .ok_or_else(|| format!("{}: absent or unreadable", trial::path().display()))?;
    let grf = Storage::read(Path::new(&format!("{shared}/subject01_walk1_grf.mot")))?;
    let foot = ExternalLoadSeries::new(
        &grf,
        "right_foot_force_v",
        "right_foot_force_p",
        "left_foot_torque_",
    )?;
    let bodies = ["femur_r", "tibia_r", "talus_r"].map(|b| model.body_index(b).unwrap());
    let mut ws = Workspace::new(&model);
    let ones = vec![1.0; model.muscles.len()];
    let mut sos: Vec<StaticOptimization> =
        (0..6).map(|_| StaticOptimization::new(&model)).collect();
    let mut carries: Vec<Carry> = (0..6).map(|_| Carry::new(model.muscles.len())).collect();
    let mut out = String::from("time");
    for c in 1..=6 {
        for j in ["hip", "knee", "ankle"] {
            write!(out, ",c{c}_{j}").unwrap();
        }
    }
    out.push('\n');
    // Every 5th frame (200 Hz) keeps the min-max LP's run short.
    for r in rows.iter().step_by(5) {
        let (q, qd, qdd, t) = (&r.q, &r.qd, &r.qdd, r.time);
        model.evaluate(&mut ws, q, qd, qdd, &foot.at(t));
        write!(out, "{t}").unwrap();
        for (k, (so, carry)) in sos.iter_mut().zip(&mut carries).enumerate() {
            let settings = SoSettings {
                criterion: Criterion::try_from(k as i32 + 1).unwrap(),
                ..Default::default()
            };
            let st = so.solve(&model, &ws, &settings, carry.previous(t).as_ref(), &ones);
            carry.commit(so, t);
            if !st.is_solved() {
                return Err(format!("criterion {} at t={t}: {st:?}", k + 1));
            }
            model.joint_reactions(&mut ws, &so.force);
            for b in bodies {
                write!(out, ",{:.3}", ws.reaction_force[b].norm()).unwrap();
            }
        }
        out.push('\n');
    }
    let path = format!("{root}/target/criteria_reactions.csv");
    std::fs::write(&path, out).map_err(|e| e.to_string())?;
    println!("wrote {path}");
    Ok(())
}
