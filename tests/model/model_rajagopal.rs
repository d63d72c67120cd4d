//! Rajagopal et al. (2016) and its high-flexion revision (Lai, Uhlrich et al. 2023), issue 34:
//! the skeleton of either leg against OpenSim 4.6 on the same files (PinJoints, the knee's
//! CustomJoint with its axes as the file orders them, the patella on its
//! CoordinateCouplerConstraint), at random postures a third of which are in deep flexion.
use crate::support::common;
use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu_opensim::osim;

const MODELS: [&str; 2] = ["Rajagopal2016.osim", "RajagopalLaiUhlrich2023.osim"];

fn skeleton(file: &str, side: &str) -> Option<Model> {
    let path = common::reference(&format!("models/{file}"))?;
    let text = std::fs::read_to_string(path).unwrap();
    Some(osim::import_skeleton_str(&text, side, file).unwrap_or_else(|e| panic!("{file}: {e}")))
}

#[test]
fn rajagopal_skeletons_import_with_the_patella_coupled_to_the_knee() {
    for file in MODELS {
        for side in ["r", "l"] {
            let Some(m) = skeleton(file, side) else {
                return;
            };
            let names: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
            let s = |n: &str| format!("{n}_{side}");
            assert_eq!(
                names,
                [
                    "pelvis".into(),
                    s("femur"),
                    s("tibia"),
                    s("patella"),
                    s("talus"),
                    s("calcn"),
                    s("toes")
                ],
                "{file}"
            );
            let coords: Vec<&str> = m
                .leg_coordinates()
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            assert_eq!(
                coords,
                [
                    "hip_flexion",
                    "hip_adduction",
                    "hip_rotation",
                    "knee_angle",
                    "ankle_angle",
                    "subtalar_angle",
                    "mtp_angle"
                ]
                .map(s),
                "{file}: the patella's coordinate is no coordinate of the model"
            );
            let knee = m.coordinate_index(&s("knee_angle")).unwrap();
            let patella = &m.joints[m.body_index(&s("patella")).unwrap()];
            assert!(
                patella.axes.iter().any(|a| a.coordinate == Some(knee)),
                "{file}"
            );
            for c in ["subtalar_angle", "mtp_angle"] {
                assert!(
                    m.coordinates[m.coordinate_index(&s(c)).unwrap()].locked,
                    "{file} {c}"
                );
            }
            // The JSON round trip keeps the coupled functions.
            let back = Model::from_json(&m.to_json()).unwrap();
            assert_eq!(back.to_json(), m.to_json());
        }
    }
}

/// The whole import refuses the muscles it cannot read yet, naming the class and a muscle.
#[test]
fn rajagopal_muscles_are_refused_naming_the_class() {
    for file in MODELS {
        let Some(path) = common::reference(&format!("models/{file}")) else {
            return;
        };
        let e = osim::import_file(&path, "r").unwrap_err();
        assert!(
            e.contains("Millard2012EquilibriumMuscle") && e.contains("_r"),
            "{e}"
        );
    }
}

/// Every body's pose in ground against OpenSim's `getTransformInGround` (the dependent
/// coordinate set to its coupler's value, locked coordinates unlocked so their joints move),
/// 60 postures of each leg of each model, within 1e-12 m and 1e-12 in the rotation.
#[test]
fn rajagopal_body_poses_match_opensim() {
    for file in MODELS {
        for side in ["r", "l"] {
            let Some(m) = skeleton(file, side) else {
                return;
            };
            let Some(t) = common::opensim_csv("opensim.body_poses", file, &[side, "60", "34"])
            else {
                return;
            };
            let mut ws = Workspace::new(&m);
            let nc = m.n_coordinates();
            let zero = vec![0.0; nc];
            let (mut worst_p, mut worst_r, mut deep) = (0.0f64, 0.0f64, 0);
            for row in 0..t.rows.len() {
                let q: Vec<f64> = m
                    .coordinates
                    .iter()
                    .map(|c| t.f(row, &format!("q_{}", c.name)))
                    .collect();
                m.kinematics(&mut ws, &q, &zero, &zero);
                let b = m.body_index(t.s(row, "body")).unwrap();
                let st = &ws.bodies[b];
                for (i, a) in ["px", "py", "pz"].iter().enumerate() {
                    worst_p = worst_p.max((st.pos[i] - t.f(row, a)).abs());
                }
                for i in 0..3 {
                    for j in 0..3 {
                        worst_r =
                            worst_r.max((st.rot[(i, j)] - t.f(row, &format!("r{i}{j}"))).abs());
                    }
                }
                let knee = t.f(row, &format!("q_knee_angle_{side}"));
                let hip = t.f(row, &format!("q_hip_flexion_{side}"));
                if b == 0 && knee > std::f64::consts::FRAC_PI_2 && hip > std::f64::consts::FRAC_PI_3
                {
                    deep += 1;
                }
            }
            eprintln!("{file} {side}: worst body position error {worst_p:.1e} m, rotation {worst_r:.1e}, {deep} deep-flexion postures");
            assert!(deep >= 15, "{file} {side}: {deep} deep-flexion postures");
            assert!(
                worst_p < 1e-12 && worst_r < 1e-12,
                "{file} {side}: {worst_p:e} m, {worst_r:e}"
            );
        }
    }
}

/// The inverse dynamics treats the patella as moving with the knee: its generalized forces
/// are the power of the body forces with the partial velocities (finite differences of the
/// kinetic and potential energy would say the same); here, that a static posture's torques
/// equal minus the gravity potential's slope, patella included.
#[test]
fn rajagopal_gravity_torques_are_the_potential_slope() {
    for file in MODELS {
        let Some(m) = skeleton(file, "r") else { return };
        let mut ws = Workspace::new(&m);
        let nc = m.n_coordinates();
        let zero = vec![0.0; nc];
        let mut q = vec![0.0; nc];
        q[4] = 0.94;
        for (k, v) in [1.2, -0.2, 0.3, 1.9, 0.3, 0.1, -0.2].iter().enumerate() {
            q[6 + k] = *v;
        }
        let potential = |ws: &mut Workspace, q: &[f64]| -> f64 {
            m.kinematics(ws, q, &zero, &zero);
            let g = nalgebra::Vector3::from(m.gravity);
            (1..m.bodies.len())
                .map(|b| {
                    let c = m.point_in_ground(ws, b, &m.bodies[b].mass_center);
                    -m.bodies[b].mass * g.dot(&c)
                })
                .sum()
        };
        m.evaluate(&mut ws, &q, &zero, &zero, &ExternalLoad::default());
        let tau = ws.tau.clone();
        for k in 0..m.n_leg() {
            let h = 1e-6;
            let (mut a, mut b) = (q.clone(), q.clone());
            a[6 + k] += h;
            b[6 + k] -= h;
            let slope = (potential(&mut ws, &a) - potential(&mut ws, &b)) / (2.0 * h);
            assert!(
                (tau[k] - slope).abs() < 1e-6,
                "{file} coordinate {k}: {} vs {slope}",
                tau[k]
            );
        }
    }
}

/// Forward dynamics with the patella coupled to the knee: the articulated-body entry point
/// (which takes the composite-rigid-body route for such a leg) agrees with the mass-matrix
/// route, and the inverse dynamics of its accelerations gives back the torques applied,
/// at moving postures in deep flexion with a moving pelvis; the locked joints stay still.
#[test]
fn rajagopal_forward_dynamics_inverts_the_inverse_dynamics() {
    use myofmu::model::{ForwardWorkspace, MassMatrixWorkspace, PELVIS_DOF};
    for file in MODELS {
        let Some(m) = skeleton(file, "r") else { return };
        assert!(m.has_coupled_joint());
        let (mut ws, mut aws, mut mws) = (
            Workspace::new(&m),
            ForwardWorkspace::new(&m),
            MassMatrixWorkspace::new(&m),
        );
        let nc = m.n_coordinates();
        let nl = m.n_leg();
        let load = ExternalLoad {
            force: [10.0, 300.0, -20.0],
            point: [0.1, 0.0, 0.1],
            torque: [1.0, 2.0, 3.0],
        };
        for (s, (knee, hip)) in [(0.2, 0.1), (1.8, 1.2), (2.0, 1.9)].into_iter().enumerate() {
            let mut q = vec![0.0; nc];
            let mut qd = vec![0.0; nc];
            q[..6].copy_from_slice(&[0.1, -0.05, 0.2, 0.3, 0.9, -0.1]);
            q[6..].copy_from_slice(&[hip, -0.1, 0.2, knee, 0.2, 0.0, 0.0]);
            for (k, v) in qd.iter_mut().enumerate() {
                *v = 0.3 * ((k + s) as f64).sin();
            }
            m.hold_locked(&mut q, &mut qd, &mut vec![0.0; nc], false);
            let pelvis_qdd = [0.5, -0.2, 0.1, 1.0, -2.0, 0.5];
            let tau: Vec<f64> = (0..nl).map(|k| 20.0 * (k as f64 + 0.5).cos()).collect();
            let (mut a, mut b) = (vec![0.0; nl], vec![0.0; nl]);
            m.forward_dynamics(&mut ws, &mut aws, &q, &qd, &pelvis_qdd, &tau, &load, &mut a)
                .unwrap();
            m.forward_dynamics_by_mass_matrix(
                &mut ws,
                &mut mws,
                &q,
                &qd,
                &pelvis_qdd,
                &tau,
                &load,
                &mut b,
            )
            .unwrap();
            let mut qdd = pelvis_qdd.to_vec();
            qdd.extend(&a);
            m.evaluate(&mut ws, &q, &qd, &qdd, &load);
            for k in 0..nl {
                let locked = m.coordinates[PELVIS_DOF + k].locked;
                assert!(
                    (a[k] - b[k]).abs() < 1e-9 * (1.0 + b[k].abs()),
                    "{file} {k}: {} vs {}",
                    a[k],
                    b[k]
                );
                if locked {
                    assert_eq!(a[k], 0.0);
                } else {
                    assert!(
                        (ws.tau[k] - tau[k]).abs() < 1e-8,
                        "{file} {k}: {} vs {}",
                        ws.tau[k],
                        tau[k]
                    );
                }
            }
        }
    }
}

/// Worst inverse-dynamics error (relative to 1 + |tau|) and where, of one leg against OpenSim's
/// InverseDynamicsSolver at 30 postures with speeds up to 2 rad/s times `speed`.
fn inverse_dynamics_against_opensim(file: &str, side: &str, speed: &str) -> Option<(f64, String)> {
    let m = skeleton(file, side)?;
    let t = common::opensim_csv(
        "opensim.coupled_inverse_dynamics",
        file,
        &[side, "30", "34", speed],
    )?;
    let mut ws = Workspace::new(&m);
    let knee = format!("knee_angle_{side}");
    let beta = format!("{knee}_beta");
    let patella = &m.joints[m.body_index(&format!("patella_{side}")).unwrap()];
    let myofmu::model::Function::Coupled { coupler, .. } = &patella.axes[0].function else {
        panic!("{file}: the patella's first axis is not coupled");
    };
    let (mut worst, mut at) = (0.0f64, String::new());
    for row in 0..t.rows.len() {
        let get = |p: &str| -> Vec<f64> {
            m.coordinates
                .iter()
                .map(|c| t.f(row, &format!("{p}_{}", c.name)))
                .collect()
        };
        let (q, qd, qdd) = (get("q"), get("qd"), get("qdd"));
        m.evaluate(&mut ws, &q, &qd, &qdd, &ExternalLoad::default());
        for (k, c) in m.leg_coordinates().iter().enumerate() {
            let mut theirs = t.f(row, &format!("tau_{}", c.name));
            if c.name == knee {
                theirs += coupler.eval(t.f(row, &format!("q_{knee}"))).df
                    * t.f(row, &format!("tau_{beta}"));
            }
            let e = (ws.tau[k] - theirs).abs() / (1.0 + theirs.abs());
            if e > worst {
                (worst, at) = (
                    e,
                    format!("{} at sample {row}: {} vs {theirs} N m", c.name, ws.tau[k]),
                );
            }
        }
    }
    eprintln!("{file} {side}, speed x{speed}: worst inverse-dynamics error {worst:.1e} (relative to 1 + |tau|; {at})");
    Some((worst, at))
}

/// The inverse dynamics against OpenSim's InverseDynamicsSolver (its InverseDynamicsTool's
/// residuals, which ignore constraints and so give the patella's coordinate a generalized
/// force of its own): ours, with the patella moving with the knee, is OpenSim's knee torque
/// plus the coupler's slope times the patella's (the virtual work of the coupled motion);
/// the other coordinates' are OpenSim's. At rest (gravity, accelerations, a moving pelvis's
/// included) to 1e-12. With speeds, OpenSim's velocity-product terms of the knee depart from
/// the exact ones (Simbody's FunctionBased mobilizer: its body accelerations at `udot = 0` are
/// not the time derivative of its own body velocities where rotation axes follow splines of the
/// coordinate; docs/rajagopal.md): ours are exact (the gravity-potential test, the forward
/// dynamics' inverse), and the departure is measured and held to what it is.
#[test]
fn rajagopal_inverse_dynamics_matches_opensim_with_the_patella_on_the_knee() {
    for file in MODELS {
        for side in ["r", "l"] {
            let Some((rest, at)) = inverse_dynamics_against_opensim(file, side, "0") else {
                return;
            };
            assert!(rest < 1e-12, "{file} {side} at rest: {rest:e} ({at})");
            let Some((moving, at)) = inverse_dynamics_against_opensim(file, side, "1") else {
                return;
            };
            assert!(moving < 3e-2, "{file} {side} moving: {moving:e} ({at})");
        }
    }
}

/// Muscle-tendon lengths over OpenSim's WrapCylinders (`myofmu::model::wrap`) against
/// OpenSim's `getLength`, and moment arms (-dL/dq, central differences of step 1e-6 rad on
/// both sides) against the slope of OpenSim's length, for every muscle of the right leg at
/// 50 postures a third of which are in deep flexion: lengths within 0.05 mm, moment arms
/// within 0.05 mm where no wrap is engaged and 0.1 mm where one is.
#[test]
fn rajagopal_wrapped_lengths_and_moment_arms_match_opensim() {
    for file in MODELS {
        let Some(path) = common::reference(&format!("models/{file}")) else {
            return;
        };
        let text = std::fs::read_to_string(path).unwrap();
        let (m, paths) = osim::import_paths_str(&text, "r", file).unwrap();
        assert_eq!(paths.len(), 40, "{file}");
        let Some(t) = common::opensim_csv("opensim.path_lengths", file, &["r", "50", "34"]) else {
            return;
        };
        let mut ws = Workspace::new(&m);
        let nc = m.n_coordinates();
        let zero = vec![0.0; nc];
        let free: Vec<(usize, String)> = m
            .coordinates
            .iter()
            .enumerate()
            .skip(6)
            .filter(|(_, c)| !c.locked)
            .map(|(i, c)| (i, c.name.clone()))
            .collect();
        let (mut worst_l, mut worst_plain, mut worst_wrapped) = (0.0f64, 0.0f64, 0.0f64);
        let mut where_l = String::new();
        let mut where_ma = String::new();
        let mut rows_engaged = [0; 3];
        for row in 0..t.rows.len() {
            let mut q = vec![0.0; nc];
            for (i, c) in &free {
                q[*i] = t.f(row, &format!("q_{c}"));
            }
            let name = t.s(row, "muscle");
            let p = paths.iter().find(|p| p.name == name).unwrap();
            let mut length = |q: &[f64]| {
                m.kinematics(&mut ws, q, &zero, &zero);
                m.wrapped_path_length(&ws, p)
            };
            let (l, engaged) = length(&q);
            rows_engaged[engaged.min(2)] += 1;
            let e = (l - t.f(row, "length")).abs();
            if e > worst_l {
                worst_l = e;
                where_l = format!("{name} at sample {row} ({engaged} wraps)");
            }
            for (i, c) in &free {
                let h = 1e-6;
                let (mut a, mut b) = (q.clone(), q.clone());
                a[*i] += h;
                b[*i] -= h;
                let ours = -(length(&a).0 - length(&b).0) / (2.0 * h);
                let e = (ours - t.f(row, &format!("ma_{c}"))).abs();
                let worst = if engaged > 0 {
                    &mut worst_wrapped
                } else {
                    &mut worst_plain
                };
                if e > *worst {
                    *worst = e;
                    where_ma = format!("{name} about {c} at sample {row} ({engaged} wraps)");
                }
            }
        }
        eprintln!(
            "{file}: worst length error {worst_l:.1e} m ({where_l}); moment arm {worst_plain:.1e} m \
             without wrap, {worst_wrapped:.1e} m with (worst of both: {where_ma}); \
             muscle-postures with 0, 1, 2 wraps engaged: {rows_engaged:?}"
        );
        assert!(
            worst_l < 5e-5 && worst_plain < 5e-5 && worst_wrapped < 1e-4,
            "{file}"
        );
    }
}
