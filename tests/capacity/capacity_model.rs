#![allow(clippy::needless_range_loop)] // index-heavy numerical checks read clearer with indices
//! Every capacity LP on random moving states (random postures, speeds, accelerations, foot
//! loads, strengths) against an independent solution: the test rebuilds each problem from
//! the model alone (mass matrix from inverse-dynamics differences, the unloaded torques from
//! a second inverse dynamics, the foot Jacobian by central differences of the point's
//! position), in a different formulation where one exists (accelerations as free
//! variables with `M qdd + h = R f`, the hip moment as a free 3-vector), and solves it with
//! Clarabel (`solver::lp::maximise_linear`). Also the mass matrix itself.
use crate::support::common;

use crate::support::testgen::Rng;
use myofmu::capacity::{
    Capacity, CapacityInputs, CapacityMode, CapacitySettings, CapacityWorkspace, Contacts,
    FiberVelocityScheme, Slot,
};
use myofmu::model::foot_contact::default_foot_point;
use myofmu::model::{ExternalLoad, Model, Workspace, PELVIS_DOF};
use myofmu::solver::lp::maximise_linear;
use myofmu::solver::reference::reference_settings;
use myofmu::solver::{Problem, Status};
use nalgebra::Vector3;

// "Free" variables get a box far outside any reachable value; Clarabel is steadier with it.
const FREE: f64 = 1e8;

struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    load: ExternalLoad,
}

fn random_state(model: &Model, rng: &mut Rng) -> State {
    let n = model.n_coordinates();
    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    for (k, c) in model.coordinates.iter().enumerate() {
        if k < PELVIS_DOF {
            q[k] = if k < 3 {
                rng.range(-0.2, 0.2)
            } else {
                rng.range(-0.1, 0.1)
            };
            qd[k] = rng.range(-0.5, 0.5);
            qdd[k] = rng.range(-2.0, 2.0);
        } else {
            let [lo, hi] = c.range;
            let w = hi - lo;
            q[k] = rng.range(lo + 0.3 * w, hi - 0.3 * w);
            qd[k] = rng.range(-1.0, 1.0);
            qdd[k] = rng.range(-4.0, 4.0);
        }
    }
    // A load like a ground reaction: near the foot, mostly upward.
    let mut ws = Workspace::new(model);
    model.kinematics(&mut ws, &q, &qd, &qdd);
    let heel = model.point_in_ground(&ws, model.foot_body(), &[0.1, -0.02, 0.0]);
    let load = if rng.uniform() < 0.5 {
        ExternalLoad {
            force: [
                rng.range(-60.0, 60.0),
                rng.range(0.0, 300.0),
                rng.range(-30.0, 30.0),
            ],
            point: [
                heel.x + rng.range(-0.05, 0.05),
                heel.y + rng.range(-0.01, 0.01),
                heel.z + rng.range(-0.02, 0.02),
            ],
            torque: [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ],
        }
    } else {
        ExternalLoad::default()
    };
    State { q, qd, qdd, load }
}

/// Independent problem data for one state.
struct Indep {
    r: Vec<f64>,
    tau: Vec<f64>,
    mass: Vec<f64>,
    h: Vec<f64>,
    tau_own: Vec<f64>,
    jac: Vec<Vector3<f64>>,
    ap: Vector3<f64>,
    w_hip: Vec<Vector3<f64>>,
    /// M⁻¹ R (column-major per muscle), M⁻¹ h, M⁻¹ tau_own, by nalgebra's LU inverse.
    g: Vec<f64>,
    minv_h: Vec<f64>,
    minv_own: Vec<f64>,
    pelvis_rot: nalgebra::Matrix3<f64>,
}

fn independent(model: &Model, st: &State, foot_point: &[f64; 3]) -> Indep {
    let nl = model.n_leg();
    let mut ws = Workspace::new(model);
    model.evaluate(&mut ws, &st.q, &st.qd, &st.qdd, &st.load);
    let tau = ws.tau.clone();
    let r = ws.moment_arm.clone();
    let foot = model.foot_body();
    let b = ws.bodies[foot];
    let rp = b.rot * Vector3::from(*foot_point);
    let ap = b.acc + b.alpha.cross(&rp) + b.omega.cross(&b.omega.cross(&rp));
    let femur = model
        .joints
        .iter()
        .position(|j| j.parent == Some(0))
        .unwrap();
    let js = ws.joints[femur];
    let w_hip = (0..js.n).map(|k| js.w[k]).collect();
    let pelvis_rot = ws.bodies[0].rot;
    let id = |qdd: &[f64], load: &ExternalLoad| {
        let mut w = Workspace::new(model);
        model.evaluate(&mut w, &st.q, &st.qd, qdd, load);
        w.tau.clone()
    };
    let mut q0 = st.qdd.clone();
    q0[PELVIS_DOF..].iter_mut().for_each(|v| *v = 0.0);
    let t0 = id(&q0, &st.load);
    let mut mass = vec![0.0; nl * nl];
    for a in 0..nl {
        let mut qa = q0.clone();
        qa[PELVIS_DOF + a] = 1.0;
        let ta = id(&qa, &st.load);
        for k in 0..nl {
            mass[k * nl + a] = ta[k] - t0[k];
        }
    }
    let tau_own = id(&st.qdd, &ExternalLoad::default());
    let h: Vec<f64> = (0..nl)
        .map(|k| {
            tau[k]
                - (0..nl)
                    .map(|j| mass[k * nl + j] * st.qdd[PELVIS_DOF + j])
                    .sum::<f64>()
        })
        .collect();
    let mut jac = vec![Vector3::zeros(); nl];
    let d = 1e-6;
    for c in 0..nl {
        let mut p = [Vector3::zeros(); 2];
        for (s, sign) in [1.0, -1.0].iter().enumerate() {
            let mut q = st.q.clone();
            q[PELVIS_DOF + c] += sign * d;
            let mut w = Workspace::new(model);
            model.kinematics(&mut w, &q, &st.qd, &st.qdd);
            p[s] = model.point_in_ground(&w, foot, foot_point);
        }
        jac[c] = (p[0] - p[1]) / (2.0 * d);
    }
    let minv = nalgebra::DMatrix::from_row_slice(nl, nl, &mass)
        .try_inverse()
        .unwrap();
    let mut g = vec![0.0; r.len()];
    for i in 0..r.len() / nl {
        let col = &minv * nalgebra::DVector::from_column_slice(&r[i * nl..(i + 1) * nl]);
        g[i * nl..(i + 1) * nl].copy_from_slice(col.as_slice());
    }
    let minv_h = (&minv * nalgebra::DVector::from_column_slice(&h))
        .as_slice()
        .to_vec();
    let minv_own = (&minv * nalgebra::DVector::from_column_slice(&tau_own))
        .as_slice()
        .to_vec();
    Indep {
        g,
        minv_h,
        minv_own,
        r,
        tau,
        mass,
        h,
        tau_own,
        jac,
        ap,
        w_hip,
        pelvis_rot,
    }
}

/// A column-major LP assembled row by row: `rows[k]` is (coefficients over all variables, rhs).
struct Builder {
    nv: usize,
    rows: Vec<(Vec<f64>, f64)>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    c: Vec<f64>,
}

impl Builder {
    fn new(nm: usize, extra: usize, cws: &CapacityWorkspace) -> Builder {
        let nv = nm + extra;
        let mut lower = vec![-FREE; nv];
        let mut upper = vec![FREE; nv];
        lower[..nm].copy_from_slice(&cws.f_min);
        upper[..nm].copy_from_slice(&cws.f_max);
        Builder {
            nv,
            rows: Vec::new(),
            lower,
            upper,
            c: vec![0.0; nv],
        }
    }
    fn row(&mut self, coef: Vec<f64>, rhs: f64) {
        assert_eq!(coef.len(), self.nv);
        self.rows.push((coef, rhs));
    }
    /// (status, maximum).
    fn solve(&self) -> (Status, f64) {
        let m = self.rows.len();
        let mut a = vec![0.0; m * self.nv];
        for (k, (coef, _)) in self.rows.iter().enumerate() {
            for j in 0..self.nv {
                a[j * m + k] = coef[j];
            }
        }
        let b: Vec<f64> = self.rows.iter().map(|r| r.1).collect();
        let p = Problem::new(m, self.nv, &a, &b, &self.lower, &self.upper);
        let s = maximise_linear(&self.c, &p, reference_settings());
        (s.status, s.objective)
    }
}

fn check(name: &str, ours: f64, status: Status, reference: (Status, f64), stats: &mut Stats) {
    match (status, reference.0) {
        (Status::Solved, s) if s.is_solved() => {
            let err = (ours - reference.1).abs();
            let tol = 1e-5 * (1.0 + reference.1.abs());
            assert!(err <= tol, "{name}: ours {ours} Clarabel {}", reference.1);
            stats.worst = stats.worst.max(err / (1.0 + reference.1.abs()));
            stats.solved += 1;
        }
        (Status::Infeasible, Status::Infeasible) => {
            assert_eq!(ours, 0.0);
            stats.infeasible += 1;
            let kind: String = name
                .split_whitespace()
                .skip(2)
                .filter(|w| w.parse::<f64>().is_err())
                .collect::<Vec<_>>()
                .join(" ");
            *stats.kinds.entry(kind).or_default() += 1;
        }
        (a, b) => panic!(
            "{name}: ours {a:?} ({ours}) Clarabel {b:?} ({})",
            reference.1
        ),
    }
}

#[derive(Default)]
struct Stats {
    kinds: std::collections::BTreeMap<String, usize>,
    solved: usize,
    infeasible: usize,
    worst: f64,
}

#[test]
fn every_lp_matches_an_independent_clarabel_solution() {
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let (nl, nm) = (model.n_leg(), model.muscles.len());
    let cap = Capacity::new(&model);
    let mut cws = cap.workspace();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(2024);
    let mut stats = Stats::default();
    let mut settings = CapacitySettings::new(&model);
    let mut inputs = CapacityInputs::new(&model);
    for trial in 0..24 {
        let st = random_state(&model, &mut rng);
        model.evaluate(&mut ws, &st.q, &st.qd, &st.qdd, &st.load);
        let strength: Vec<f64> = (0..nm).map(|_| rng.range(0.6, 1.0)).collect();
        cap.muscle_bounds(
            &ws,
            FiberVelocityScheme::StiffnessSplit,
            &strength,
            &mut cws,
        );
        let ax = Vector3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        inputs.hip_axis = ax.into();
        for v in inputs.torque_ratio.iter_mut() {
            *v = rng.range(-1.0, 1.0);
        }
        for v in inputs.acceleration_ratio.iter_mut() {
            *v = rng.range(-1.0, 1.0);
        }
        inputs.foot_direction = [
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        ];
        let ind = independent(&model, &st, &default_foot_point(&model));
        let r = |i: usize, k: usize| ind.r[i * nl + k];
        let qdd_in = &st.qdd[PELVIS_DOF..];

        for mode in [CapacityMode::OthersFree, CapacityMode::KeepTask] {
            settings.mode = mode;
            let keep = mode == CapacityMode::KeepTask;
            cap.compute(&model, &ws, &st.load, &inputs, &settings, &st.qdd, &mut cws);
            let status = |s: Slot| cws.lp_info[s.index(nl)].status;
            let out = cws.out.clone();

            // Accelerations of c: mode 0 in closed form from G = M⁻¹R (nalgebra's inverse of
            // the difference-built M); mode 1 as the LP R f − M_c a = h + Σ_{j≠c} M_j qdd_j.
            for c in 0..nl {
                for sign in [1.0, -1.0] {
                    let (ours, slot) = if sign > 0.0 {
                        (out.qdd_max[c], Slot::QddMax(c))
                    } else {
                        (out.qdd_min[c], Slot::QddMin(c))
                    };
                    let reference = if keep {
                        let mut bld = Builder::new(nm, 1, &cws);
                        for k in 0..nl {
                            let mut coef: Vec<f64> = (0..nm).map(|i| r(i, k)).collect();
                            coef.push(-ind.mass[k * nl + c]);
                            let other: f64 = (0..nl)
                                .filter(|&j| j != c)
                                .map(|j| ind.mass[k * nl + j] * qdd_in[j])
                                .sum();
                            bld.row(coef, ind.h[k] + other);
                        }
                        bld.c[nm] = sign;
                        let (s, v) = bld.solve();
                        (s, sign * v)
                    } else {
                        let mut v = -sign * ind.minv_h[c];
                        for i in 0..nm {
                            let g = sign * ind.g[i * nl + c];
                            v += (g * cws.f_max[i]).max(g * cws.f_min[i]);
                        }
                        (Status::Solved, sign * v)
                    };
                    let lp = if keep { status(slot) } else { Status::Solved };
                    check(
                        &format!("trial {trial} {mode:?} qdd {c} {sign}"),
                        ours,
                        lp,
                        reference,
                        &mut stats,
                    );
                }
            }
            // Torques of c with the others at tau_id (mode 1).
            if keep {
                for c in 0..nl {
                    for sign in [1.0, -1.0] {
                        let mut bld = Builder::new(nm, 0, &cws);
                        for k in (0..nl).filter(|&k| k != c) {
                            bld.row((0..nm).map(|i| r(i, k)).collect(), ind.tau[k]);
                        }
                        for i in 0..nm {
                            bld.c[i] = sign * r(i, c);
                        }
                        let (s, v) = bld.solve();
                        let (ours, slot) = if sign > 0.0 {
                            (out.tau_max[c], Slot::TauMax(c))
                        } else {
                            (out.tau_min[c], Slot::TauMin(c))
                        };
                        check(
                            &format!("trial {trial} tau {c} {sign}"),
                            ours,
                            status(slot),
                            (s, sign * v),
                            &mut stats,
                        );
                    }
                }
            }
            // Hip moment: variables f, M (3), s; hip rows R_k f = w_k · M, M = s e.
            {
                let mut bld = Builder::new(nm, 4, &cws);
                let e = ind.pelvis_rot * ax.normalize();
                for (k, w) in ind.w_hip.iter().enumerate() {
                    let mut coef = vec![0.0; nm + 4];
                    for i in 0..nm {
                        coef[i] = r(i, k);
                    }
                    for a in 0..3 {
                        coef[nm + a] = -w[a];
                    }
                    bld.row(coef, 0.0);
                }
                for a in 0..3 {
                    let mut coef = vec![0.0; nm + 4];
                    coef[nm + a] = 1.0;
                    coef[nm + 3] = -e[a];
                    bld.row(coef, 0.0);
                }
                if keep {
                    for k in 3..nl {
                        let mut coef = vec![0.0; nm + 4];
                        for i in 0..nm {
                            coef[i] = r(i, k);
                        }
                        bld.row(coef, ind.tau[k]);
                    }
                }
                bld.c[nm + 3] = 1.0;
                check(
                    &format!("trial {trial} {mode:?} hip axis"),
                    out.hip_axis_max_torque,
                    status(Slot::HipAxis),
                    bld.solve(),
                    &mut stats,
                );
            }
            // Torque ratio: R f = N n.
            {
                let nn: f64 = inputs
                    .torque_ratio
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt();
                let mut bld = Builder::new(nm, 1, &cws);
                for k in 0..nl {
                    let mut coef: Vec<f64> = (0..nm).map(|i| r(i, k)).collect();
                    coef.push(-inputs.torque_ratio[k] / nn);
                    bld.row(coef, 0.0);
                }
                bld.c[nm] = 1.0;
                check(
                    &format!("trial {trial} torque ratio"),
                    out.torque_ratio_max,
                    status(Slot::TorqueRatio),
                    bld.solve(),
                    &mut stats,
                );
            }
            // Acceleration ratio: R f − Θ M n = h.
            {
                let na = &inputs.acceleration_ratio;
                let nn: f64 = na.iter().map(|v| v * v).sum::<f64>().sqrt();
                let mut bld = Builder::new(nm, 1, &cws);
                for k in 0..nl {
                    let mut coef: Vec<f64> = (0..nm).map(|i| r(i, k)).collect();
                    coef.push(
                        -(0..nl)
                            .map(|j| ind.mass[k * nl + j] * na[j] / nn)
                            .sum::<f64>(),
                    );
                    bld.row(coef, ind.h[k]);
                }
                bld.c[nm] = 1.0;
                check(
                    &format!("trial {trial} qdd ratio"),
                    out.qdd_ratio_max,
                    status(Slot::QddRatio),
                    bld.solve(),
                    &mut stats,
                );
            }
            // Foot force: R f = tau_own + Jᵀ d F, |F| ≤ cap.
            let d = Vector3::from(inputs.foot_direction).normalize();
            {
                let mut bld = Builder::new(nm, 1, &cws);
                for k in 0..nl {
                    let mut coef: Vec<f64> = (0..nm).map(|i| r(i, k)).collect();
                    coef.push(-ind.jac[k].dot(&d));
                    bld.row(coef, ind.tau_own[k]);
                }
                bld.lower[nm] = -settings.foot_force_cap;
                bld.upper[nm] = settings.foot_force_cap;
                bld.c[nm] = 1.0;
                check(
                    &format!("trial {trial} foot force"),
                    out.foot_max_force,
                    status(Slot::FootForce),
                    bld.solve(),
                    &mut stats,
                );
            }
            // Foot acceleration, foot unloaded: a_p + J M⁻¹ (R f − tau_own) = β d.
            {
                let mut bld = Builder::new(nm, 1, &cws);
                for a in 0..3 {
                    let mut coef: Vec<f64> = (0..nm)
                        .map(|i| (0..nl).map(|k| ind.jac[k][a] * ind.g[i * nl + k]).sum())
                        .collect();
                    coef.push(-d[a]);
                    let rhs = (0..nl)
                        .map(|k| ind.jac[k][a] * ind.minv_own[k])
                        .sum::<f64>()
                        - ind.ap[a];
                    bld.row(coef, rhs);
                }
                bld.lower[nm] = -settings.foot_acceleration_cap;
                bld.upper[nm] = settings.foot_acceleration_cap;
                bld.c[nm] = 1.0;
                check(
                    &format!("trial {trial} foot acceleration"),
                    out.foot_max_acceleration,
                    status(Slot::FootAcceleration),
                    bld.solve(),
                    &mut stats,
                );
            }
        }
    }
    eprintln!(
        "{} LPs agree with Clarabel (worst relative difference {:.2e}), {} infeasible in both",
        stats.solved, stats.worst, stats.infeasible
    );
    eprintln!("infeasible by kind: {:?}", stats.kinds);
}

#[test]
fn mass_matrix_matches_inverse_dynamics() {
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let nl = model.n_leg();
    let cap = Capacity::new(&model);
    let mut cws = cap.workspace();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(9);
    let settings = CapacitySettings::new(&model);
    let inputs = CapacityInputs::new(&model);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let st = random_state(&model, &mut rng);
        model.evaluate(&mut ws, &st.q, &st.qd, &st.qdd, &st.load);
        cap.muscle_bounds(
            &ws,
            FiberVelocityScheme::Static,
            &vec![1.0; cap.n_muscles],
            &mut cws,
        );
        cap.compute(&model, &ws, &st.load, &inputs, &settings, &st.qdd, &mut cws);
        let ind = independent(&model, &st, &default_foot_point(&model));
        let scale = ind.mass.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for k in 0..nl * nl {
            worst = worst.max((cws.mass[k] - ind.mass[k]).abs() / scale);
        }
        for k in 0..nl {
            assert!((cws.tau_own[k] - ind.tau_own[k]).abs() < 1e-9 * (1.0 + ind.tau_own[k].abs()));
        }
    }
    eprintln!("mass matrix vs inverse-dynamics differences: worst {worst:.2e} of max |M|");
    assert!(worst < 1e-10);
}

#[test]
fn straight_leg_foot_force_is_capped_and_flagged() {
    // Komura's singular case: a point at the ankle centre, the knee straight, pushing along
    // the leg: Jᵀd nearly vanishes and the force LP runs to the cap.
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let cap = Capacity::new(&model);
    let mut cws = cap.workspace();
    let mut ws = Workspace::new(&model);
    let mut settings = CapacitySettings::new(&model);
    let mut inputs = CapacityInputs::new(&model);
    let n = model.n_coordinates();
    let z = vec![0.0; n];
    let load = ExternalLoad::default();
    model.evaluate(&mut ws, &z, &z, &z, &load);
    cap.muscle_bounds(
        &ws,
        FiberVelocityScheme::Static,
        &vec![1.0; cap.n_muscles],
        &mut cws,
    );
    let foot = model.foot_body();
    let talus = model.joints[foot].parent.unwrap();
    let ankle = ws.joints[talus].origin;
    let b = ws.bodies[foot];
    let local = b.rot.transpose() * (ankle - b.pos);
    let at_ankle = Contacts::at(local.into());
    let hip = ws.joints[cap.femur].origin;
    inputs.foot_direction = (ankle - hip).normalize().into();
    cap.compute_with(
        &model, &ws, &load, &at_ankle, &inputs, &settings, &z, &mut cws,
    );
    eprintln!(
        "ankle centre, straight leg, along the leg: foot force {} N (singular {})",
        cws.out.foot_max_force, cws.out.foot_singular
    );
    assert!(cws.out.foot_max_force.is_finite());
    assert!(cws.out.foot_max_force <= settings.foot_force_cap);
    assert!(cws.out.foot_singular);
    // A small cap is reached and flagged wherever the leg can push at all.
    settings.foot_force_cap = 50.0;
    let at_foot = Contacts::at(myofmu::model::foot_contact::FOOT_POINT_R);
    inputs.foot_direction = [0.0, -1.0, 0.0];
    cap.compute_with(
        &model, &ws, &load, &at_foot, &inputs, &settings, &z, &mut cws,
    );
    assert_eq!(cws.out.foot_max_force, 50.0);
    assert!(cws.out.foot_singular);
}
