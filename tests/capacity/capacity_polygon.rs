//! Writes the hip maximal-moment polygon (Komura et al. 1999, Figures 8-11) at the four
//! postures of Table 1 to `target/capacity_polygon.csv`: the maximal moment about axes every
//! 5° in three planes of the pelvis frame (OpenSim axes: x forward, y up, z right):
//! `sagittal` (axes in x-y: ab/adduction and rotation), `frontal` (y-z: rotation and
//! flexion/extension), `transverse` (x-z: ab/adduction and flexion/extension). Plot with
//! `.venv/bin/myofmu-plot-capacity-polygon target/capacity_polygon.csv`.
use crate::support::common;

use myofmu::capacity::{Capacity, CapacityInputs, CapacitySettings, FiberVelocityScheme};
use myofmu::model::{ExternalLoad, Model, Workspace, PELVIS_DOF};
use std::fmt::Write;

#[test]
fn write_hip_moment_polygons() {
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let cap = Capacity::new(&model);
    let mut cws = cap.workspace();
    let mut ws = Workspace::new(&model);
    let settings = CapacitySettings::new(&model);
    let mut inputs = CapacityInputs::new(&model);
    let strength = vec![1.0; cap.n_muscles];
    let n = model.n_coordinates();
    let d = std::f64::consts::PI / 180.0;
    let postures = [
        ("1: neutral", [0.0, 0.0, 0.0, 0.0]),
        ("2: hip flexed 45 knee straight", [45.0, 0.0, 0.0, 0.0]),
        ("3: hip flexed 45 knee flexed 90", [45.0, 0.0, 0.0, -90.0]),
        ("4: hip adducted 45", [0.0, 45.0, 0.0, 0.0]),
    ];
    let mut csv =
        String::from("posture,label,plane,angle_deg,axis_x,axis_y,axis_z,max_torque,u,v\n");
    for (p, (label, deg)) in postures.iter().enumerate() {
        let mut q = vec![0.0; n];
        for k in 0..4 {
            q[PELVIS_DOF + k] = deg[k] * d;
        }
        let z = vec![0.0; n];
        model.evaluate(&mut ws, &q, &z, &z, &ExternalLoad::default());
        cap.muscle_bounds(&ws, FiberVelocityScheme::Static, &strength, &mut cws);
        for plane in ["sagittal", "frontal", "transverse"] {
            for a in 0..72 {
                let t = (a * 5) as f64 * d;
                let (u, v) = (t.cos(), t.sin());
                let axis = match plane {
                    "sagittal" => [u, v, 0.0],
                    "frontal" => [0.0, v, u],
                    _ => [u, 0.0, v],
                };
                inputs.hip_axis = axis;
                cap.compute(
                    &model,
                    &ws,
                    &ExternalLoad::default(),
                    &inputs,
                    &settings,
                    &z,
                    &mut cws,
                );
                let m = cws.out.hip_axis_max_torque;
                assert!(m.is_finite());
                writeln!(
                    csv,
                    "{},{label},{plane},{},{},{},{},{m},{},{}",
                    p + 1,
                    a * 5,
                    axis[0],
                    axis[1],
                    axis[2],
                    m * u,
                    m * v
                )
                .unwrap();
            }
        }
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/capacity_polygon.csv");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    std::fs::write(&out, csv).unwrap();
    eprintln!("wrote {}", out.display());
}
