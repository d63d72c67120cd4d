//! Capacity against OpenSim 4.6 (`geometry/gait2392_max_torque.csv`,
//! `gait2392_muscle_bounds.csv`: generic gait2392, 44 static postures, compliant tendon at
//! activation 1 and 0.01, zero velocity, other coordinates free), and the qualitative pattern
//! of Komura et al. 1999, Table 1 and Figures 8-9 (its four postures are the file's first four).
use crate::support::common;

use myofmu::capacity::{
    Capacity, CapacityInputs, CapacityMode, CapacitySettings, FiberVelocityScheme,
};
use myofmu::model::{ExternalLoad, Model, Workspace, PELVIS_DOF};

const LEG: [&str; 7] = [
    "hip_flexion_r",
    "hip_adduction_r",
    "hip_rotation_r",
    "knee_angle_r",
    "ankle_angle_r",
    "subtalar_angle_r",
    "mtp_angle_r",
];

struct Setup {
    model: Model,
    ws: Workspace,
    cap: Capacity,
}

fn setup() -> Setup {
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let ws = Workspace::new(&model);
    let cap = Capacity::new(&model);
    Setup { model, ws, cap }
}

fn posture(s: &mut Setup, leg: &[f64], speed: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = s.model.n_coordinates();
    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    q[PELVIS_DOF..].copy_from_slice(leg);
    qd[PELVIS_DOF..].copy_from_slice(speed);
    let qdd = vec![0.0; n];
    s.model
        .evaluate(&mut s.ws, &q, &qd, &qdd, &ExternalLoad::default());
    (q, qdd)
}

#[test]
fn static_bounds_and_max_torques_match_opensim() {
    let Some((torques, bounds)) = common::opensim_static_capacity() else {
        return;
    };
    let mut s = setup();
    let settings = CapacitySettings::new(&s.model);
    let inputs = CapacityInputs::new(&s.model);
    let mut cws = s.cap.workspace();
    let strength = vec![1.0; s.cap.n_muscles];
    let (mut worst_t, mut worst_f) = (0.0f64, 0.0f64);
    let mut row = 0;
    for k in 0..torques.rows.len() {
        let leg: Vec<f64> = LEG.iter().map(|c| torques.f(k, c)).collect();
        let (_, qdd) = posture(&mut s, &leg, &[0.0; 7]);
        s.cap
            .muscle_bounds(&s.ws, FiberVelocityScheme::Static, &strength, &mut cws);
        // Mode 0 torques are closed form; the other LPs (ratios, foot) may be infeasible at
        // some of these postures, which is not what this test is about.
        s.cap.compute(
            &s.model,
            &s.ws,
            &ExternalLoad::default(),
            &inputs,
            &settings,
            &qdd,
            &mut cws,
        );
        // Muscle bounds, by name.
        while row < bounds.rows.len() && bounds.f(row, "posture") as usize == k {
            let name = bounds.s(row, "muscle");
            let i = s.model.muscles.iter().position(|m| m.name == name).unwrap();
            for (ours, theirs) in [
                (cws.f_max[i], bounds.f(row, "fmax")),
                (cws.f_min[i], bounds.f(row, "fmin")),
            ] {
                let err = (ours - theirs).abs();
                assert!(
                    err <= 0.5f64.max(0.005 * theirs.abs()),
                    "posture {k} {name}: {ours} vs OpenSim {theirs}"
                );
                worst_f = worst_f.max(err / theirs.abs().max(100.0));
            }
            row += 1;
        }
        for (c, name) in LEG.iter().enumerate() {
            for (ours, theirs) in [
                (cws.out.tau_max[c], torques.f(k, &format!("max_{name}"))),
                (cws.out.tau_min[c], torques.f(k, &format!("min_{name}"))),
            ] {
                let err = (ours - theirs).abs();
                assert!(
                    err <= 1.0f64.max(0.01 * theirs.abs()),
                    "posture {k} {name}: {ours} vs OpenSim {theirs}"
                );
                worst_t = worst_t.max(err / theirs.abs().max(1.0));
            }
        }
    }
    eprintln!(
        "{} postures: worst torque error {:.2e} (relative, floor 1 N m), worst bound error \
         {worst_f:.2e} (relative, floor 100 N)",
        torques.rows.len(),
        worst_t
    );
}

/// Komura's Table 1 postures (hip flexion, adduction, rotation, knee flexion in degrees).
const KOMURA: [[f64; 4]; 4] = [
    [0.0, 0.0, 0.0, 0.0],
    [45.0, 0.0, 0.0, 0.0],
    [45.0, 0.0, 0.0, 90.0],
    [0.0, 45.0, 0.0, 0.0],
];

/// Komura Table 1 (N m), rows: axes (1,0,0) (−1,0,0) (0,1,0) (0,−1,0) (0,0,1) (0,0,−1) of
/// his pelvis frame; columns: postures 1-4.
const TABLE1: [[f64; 4]; 6] = [
    [159.053, 224.793, 172.332, 82.2737],
    [77.829, -8.9432, 94.4379, 48.1878],
    [22.0006, 105.011, 93.011, 38.3839],
    [52.1495, 36.74, 54.3624, 110.324],
    [137.633, 116.94, 109.84, 203.413],
    [103.745, 86.1093, 105.63, 20.8189],
];

/// Komura's axes in OpenSim's pelvis frame, by anatomy: his +x extension (OpenSim −z),
/// −x flexion (+z), +y internal rotation (+y), −y external (−y), +z abduction (−x),
/// −z adduction (+x).
const AXES: [([f64; 3], &str); 6] = [
    ([0.0, 0.0, -1.0], "extension"),
    ([0.0, 0.0, 1.0], "flexion"),
    ([0.0, 1.0, 0.0], "internal rotation"),
    ([0.0, -1.0, 0.0], "external rotation"),
    ([-1.0, 0.0, 0.0], "abduction"),
    ([1.0, 0.0, 0.0], "adduction"),
];

fn komura_leg(p: &[f64; 4]) -> [f64; 7] {
    let d = std::f64::consts::PI / 180.0;
    [p[0] * d, p[1] * d, p[2] * d, -p[3] * d, 0.0, 0.0, 0.0]
}

/// Hip moment about each of Komura's axes at his four postures (mode 0, static).
fn hip_axis_table(s: &mut Setup) -> [[f64; 4]; 6] {
    let settings = CapacitySettings::new(&s.model);
    let mut inputs = CapacityInputs::new(&s.model);
    let mut cws = s.cap.workspace();
    let strength = vec![1.0; s.cap.n_muscles];
    let mut out = [[0.0; 4]; 6];
    for (p, post) in KOMURA.iter().enumerate() {
        let (_, qdd) = posture(s, &komura_leg(post), &[0.0; 7]);
        s.cap
            .muscle_bounds(&s.ws, FiberVelocityScheme::Static, &strength, &mut cws);
        for (a, (axis, _)) in AXES.iter().enumerate() {
            inputs.hip_axis = *axis;
            let st = s.cap.compute(
                &s.model,
                &s.ws,
                &ExternalLoad::default(),
                &inputs,
                &settings,
                &qdd,
                &mut cws,
            );
            assert!(st.feasible);
            out[a][p] = cws.out.hip_axis_max_torque;
        }
    }
    out
}

#[test]
fn komura_table1_pattern() {
    let mut s = setup();
    let t = hip_axis_table(&mut s);
    eprintln!("hip moment about Komura's axes (N m): ours | Komura Table 1");
    for (a, (_, name)) in AXES.iter().enumerate() {
        eprintln!(
            "{name:>18}: {:8.1} {:8.1} {:8.1} {:8.1} | {:8.1} {:8.1} {:8.1} {:8.1}",
            t[a][0],
            t[a][1],
            t[a][2],
            t[a][3],
            TABLE1[a][0],
            TABLE1[a][1],
            TABLE1[a][2],
            TABLE1[a][3]
        );
    }
    let (ext, flex) = (0, 1);
    // Neutral: more extension than flexion (kicking backward is stronger).
    assert!(t[ext][0] > t[flex][0]);
    // Hip flexed 45°, knee straight: extension rises, flexion drops markedly (the stretched
    // hamstrings' passive force).
    assert!(t[ext][1] > t[ext][0]);
    assert!(t[flex][1] < 0.8 * t[flex][0]);
    // Knee flexed 90°: the hamstrings slacken and flexion recovers.
    assert!(t[flex][2] > 1.2 * t[flex][1]);
    // Adducted 45°: abduction exceeds adduction by far (Figure 10).
    assert!(t[4][3] > 2.0 * t[5][3]);
}

#[test]
fn hip_flexing_speed_shifts_capacity() {
    // Komura Figure 12: flexing at 1 rad/s, the flexors shorten (less force) and the
    // extensors lengthen (more force).
    let mut s = setup();
    let settings = CapacitySettings::new(&s.model);
    let inputs = CapacityInputs::new(&s.model);
    let mut cws = s.cap.workspace();
    let strength = vec![1.0; s.cap.n_muscles];
    let mut run = |speed: f64| {
        let mut v = [0.0; 7];
        v[0] = speed;
        let (_, qdd) = posture(&mut s, &[0.0; 7], &v);
        s.cap.muscle_bounds(
            &s.ws,
            FiberVelocityScheme::StiffnessSplit,
            &strength,
            &mut cws,
        );
        s.cap.compute(
            &s.model,
            &s.ws,
            &ExternalLoad::default(),
            &inputs,
            &settings,
            &qdd,
            &mut cws,
        );
        (cws.out.tau_max[0], cws.out.tau_min[0])
    };
    let (f0, e0) = run(0.0);
    let (f1, e1) = run(1.0);
    let (f2, e2) = run(-1.0);
    eprintln!(
        "hip flexion capacity (N m) at 0, +1, -1 rad/s: flexion {f0:.1} {f1:.1} {f2:.1}, \
         extension {e0:.1} {e1:.1} {e2:.1}"
    );
    assert!(
        f1 < f0 && e1 < e0,
        "flexing: less flexion, more extension (more negative)"
    );
    assert!(f2 > f0 && e2 > e0, "extending: the reverse");
    let _ = CapacityMode::OthersFree;
}
