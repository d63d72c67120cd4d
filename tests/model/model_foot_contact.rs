//! The foot-contact solver (`model::foot_contact`): postures that land the foot point on its
//! target, rates against finite differences of the solved posture, out-of-reach targets.
//! The check through OpenSim's own forward kinematics is tests/python/test_foot_contact.py.
use crate::support::common;
use myofmu::model::foot_contact::{foot_pitch, ContactSolution, REACH_TOLERANCE};
use myofmu::model::{ContactTarget, FootContact, Model, Start, Workspace};
use nalgebra::Vector3;

const POINT: [f64; 3] = [0.16, -0.02, 0.0];

fn model() -> Model {
    Model::load(&common::data("gait2392_r.json")).unwrap()
}

/// Point and pitch of the foot by forward kinematics alone (positions: no rates involved).
fn foot(m: &Model, ws: &mut Workspace, q: &[f64]) -> (Vector3<f64>, f64) {
    let z = vec![0.0; q.len()];
    m.kinematics(ws, q, &z, &z);
    let c = m.body_index("calcn_r").unwrap();
    let p = m.point_in_ground(ws, c, &POINT);
    (p, foot_pitch(&ws.bodies[c].rot, &ws.bodies[0].rot))
}

/// A solve from the seeds, the other coordinates at the motion's t = 0.
fn cold(
    m: &Model,
    fc: &mut FootContact,
    ws: &mut Workspace,
    tgt: &ContactTarget,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, ContactSolution) {
    let mut x = motion(0.0);
    let (mut qd, mut qdd) = (vec![0.0; 13], vec![0.0; 13]);
    let sol = fc.solve(m, ws, &POINT, tgt, Start::Seeds, &mut x, &mut qd, &mut qdd);
    (x, qd, qdd, sol)
}

/// A smooth motion: seated pelvis swaying and yawing, every coordinate on a sinusoid (the
/// solved ones in their ranges, knee flexed).
fn motion(t: f64) -> Vec<f64> {
    let s = |a: f64, w: f64, f: f64| a * (w * t + f).sin();
    vec![
        -0.2 + s(0.1, 2.0, 0.3), // pelvis_tilt
        s(0.05, 3.0, 0.1),       // pelvis_list
        s(0.2, 1.5, 0.7),        // pelvis_rotation
        0.1 + s(0.05, 2.5, 0.0), // pelvis_tx
        0.9 + s(0.03, 4.0, 1.0), // pelvis_ty
        s(0.02, 1.0, 0.2),       // pelvis_tz
        1.1 + s(0.3, 2.0, 0.0),  // hip_flexion_r
        s(0.1, 3.0, 0.5),        // hip_adduction_r
        s(0.15, 2.2, 0.3),       // hip_rotation_r
        -1.2 + s(0.4, 2.5, 0.9), // knee_angle_r
        s(0.2, 3.1, 0.2),        // ankle_angle_r
        s(0.1, 1.7, 0.4),        // subtalar_angle_r
        s(0.2, 2.9, 0.1),        // mtp_angle_r
    ]
}

/// `f` and its first two derivatives at t by five-point central differences.
fn derivs<F: FnMut(f64) -> Vec<f64>>(mut f: F, t: f64, h: f64) -> [Vec<f64>; 3] {
    let v: Vec<Vec<f64>> = [-2.0, -1.0, 0.0, 1.0, 2.0]
        .iter()
        .map(|k| f(t + k * h))
        .collect();
    let n = v[0].len();
    let d1 = (0..n)
        .map(|i| (v[0][i] - 8.0 * v[1][i] + 8.0 * v[3][i] - v[4][i]) / (12.0 * h))
        .collect();
    let d2 = (0..n)
        .map(|i| {
            (-v[0][i] + 16.0 * v[1][i] - 30.0 * v[2][i] + 16.0 * v[3][i] - v[4][i]) / (12.0 * h * h)
        })
        .collect();
    [v[2].clone(), d1, d2]
}

/// The target the motion gives at t: positions by forward kinematics, rates by differences of
/// them (independent of the kinematics' velocity code).
fn target(m: &Model, ws: &mut Workspace, t: f64) -> ContactTarget {
    let [p, pd, pdd] = derivs(
        |t| {
            let (p, th) = foot(m, ws, &motion(t));
            vec![p[0], p[1], p[2], th]
        },
        t,
        1e-3,
    );
    ContactTarget {
        position: [p[0], p[1], p[2]],
        velocity: [pd[0], pd[1], pd[2]],
        acceleration: [pdd[0], pdd[1], pdd[2]],
        pitch: p[3],
        pitch_rate: pd[3],
        pitch_acceleration: pdd[3],
    }
}

/// Along the moving motion, warm-started: the posture is the motion's (unique on the flexed
/// branch) to 1e-9, the point and pitch within 1e-9 of the target by forward kinematics, and
/// the speeds and accelerations are those of the motion (analytic-free: differences of it).
#[test]
fn solves_a_moving_motion_with_its_rates() {
    let m = model();
    let mut ws = Workspace::new(&m);
    let mut fk = Workspace::new(&m);
    let mut fc = FootContact::new(&m).unwrap();
    let unknowns = fc.unknowns();
    let (mut q, mut qd, mut qdd) = (vec![0.0; 13], vec![0.0; 13], vec![0.0; 13]);
    let mut worst = [0.0f64; 5];
    let mut iterations = 0;
    let n = 200;
    for k in 0..n {
        let t = 0.01 * k as f64;
        let [mq, mqd, mqdd] = derivs(motion, t, 1e-3);
        let tgt = target(&m, &mut fk, t);
        // The inputs of the other coordinates; the unknowns keep the last solution.
        for c in 0..13 {
            if !unknowns.contains(&c) || k == 0 {
                q[c] = mq[c];
            }
            qd[c] = mqd[c];
            qdd[c] = mqdd[c];
        }
        for &u in &unknowns {
            qd[u] = f64::NAN; // must be overwritten, never read
            qdd[u] = f64::NAN;
        }
        let sol = fc.solve(
            &m,
            &mut ws,
            &POINT,
            &tgt,
            if k > 0 { Start::Previous } else { Start::Seeds },
            &mut q,
            &mut qd,
            &mut qdd,
        );
        assert!(sol.reached, "t = {t}: {sol:?}");
        iterations += sol.iterations;
        let (p, th) = foot(&m, &mut fk, &q);
        let pe = (p - Vector3::from(tgt.position)).norm();
        let te = (th - tgt.pitch).abs();
        assert!(pe <= 1e-9 && te <= 1e-9, "t = {t}: {pe:e} m, {te:e} rad");
        assert!(sol.position_error <= REACH_TOLERANCE);
        for &u in &unknowns {
            worst[0] = worst[0].max((q[u] - mq[u]).abs());
            worst[1] = worst[1].max((qd[u] - mqd[u]).abs());
            worst[2] = worst[2].max((qdd[u] - mqdd[u]).abs());
        }
        worst[3] = worst[3].max(pe);
        worst[4] = worst[4].max(te);
    }
    eprintln!(
        "foot contact along the motion: q {:.1e} rad, qd {:.1e} rad/s, qdd {:.1e} rad/s2 from the motion; point {:.1e} m, pitch {:.1e} rad; {:.2} evaluations a step",
        worst[0], worst[1], worst[2], worst[3], worst[4], iterations as f64 / n as f64
    );
    assert!(worst[0] < 1e-9, "posture {:e}", worst[0]);
    // Target rates by differences with h = 1e-3: O(h^4) truncation.
    assert!(worst[1] < 1e-6, "speeds {:e}", worst[1]);
    assert!(worst[2] < 1e-4, "accelerations {:e}", worst[2]);
}

/// The rates are those of the solved posture: differences of the solutions at nearby times
/// (with exact target rates from the motion's own kinematics) match q' and q''.
#[test]
fn rates_are_finite_differences_of_the_solved_posture() {
    let m = model();
    let mut ws = Workspace::new(&m);
    let mut fk = Workspace::new(&m);
    let mut fc = FootContact::new(&m).unwrap();
    let unknowns = fc.unknowns();
    let mut solve_at = |t: f64| {
        let tgt = target(&m, &mut fk, t);
        let [_, mut qd, mut qdd] = derivs(motion, t, 1e-3);
        let mut q = motion(t);
        let sol = fc.solve(
            &m,
            &mut ws,
            &POINT,
            &tgt,
            Start::Previous,
            &mut q,
            &mut qd,
            &mut qdd,
        );
        assert!(sol.reached);
        (q, qd, qdd)
    };
    for t in [0.13, 0.71, 1.37] {
        let h = 1e-3;
        let (_, qd, qdd) = solve_at(t);
        let qs: Vec<Vec<f64>> = [-2.0, -1.0, 0.0, 1.0, 2.0]
            .iter()
            .map(|k| solve_at(t + k * h).0)
            .collect();
        for &u in &unknowns {
            let d1 = (qs[0][u] - 8.0 * qs[1][u] + 8.0 * qs[3][u] - qs[4][u]) / (12.0 * h);
            let d2 = (-qs[0][u] + 16.0 * qs[1][u] - 30.0 * qs[2][u] + 16.0 * qs[3][u] - qs[4][u])
                / (12.0 * h * h);
            assert!(
                (qd[u] - d1).abs() < 1e-6,
                "t {t} coordinate {u}: qd {} vs {d1}",
                qd[u]
            );
            assert!(
                (qdd[u] - d2).abs() < 1e-3,
                "t {t} coordinate {u}: qdd {} vs {d2}",
                qdd[u]
            );
        }
    }
}

/// Cold starts from the seeds find the flexed-branch posture of targets across the reachable
/// space; targets beyond reach give the closest posture within the bounds, flagged, finite,
/// in bounded work, and never a straight or hyperextended knee.
#[test]
fn cold_starts_and_targets_out_of_reach() {
    let m = model();
    let mut ws = Workspace::new(&m);
    let mut fk = Workspace::new(&m);
    let mut fc = FootContact::new(&m).unwrap();
    let unknowns = fc.unknowns();
    let mut s = 7u64;
    let mut rnd = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut reached = 0;
    let n = 300;
    for _ in 0..n {
        // A posture a person takes, sitting to standing (gait2392's ranges are wider, up to
        // 120 deg of hip adduction): hip flexion, adduction, knee, ankle.
        let mut q = motion(0.0);
        let box_ = [[-0.3, 2.0], [-0.4, 0.4], [-2.0, -0.2], [-0.7, 0.5]];
        for (k, &u) in unknowns.iter().enumerate() {
            q[u] = box_[k][0] + (box_[k][1] - box_[k][0]) * rnd();
        }
        let (p, th) = foot(&m, &mut fk, &q);
        let tgt = ContactTarget {
            position: [p[0], p[1], p[2]],
            pitch: th,
            ..Default::default()
        };
        let (x, qd, qdd, sol) = cold(&m, &mut fc, &mut ws, &tgt);
        if sol.reached {
            reached += 1;
            let (pp, tt) = foot(&m, &mut fk, &x);
            assert!((pp - p).norm() < 1e-9 && (tt - th).abs() < 1e-9);
        }
        assert!(x.iter().chain(&qd).chain(&qdd).all(|v| v.is_finite()));
    }
    eprintln!("cold starts: {reached} of {n} random reachable targets found");
    assert!(reached * 100 >= n * 99, "{reached} of {n}");

    // Far beyond reach, behind, above, inside the pelvis, and absurd (from the foot point at
    // the motion's start).
    let (start, _) = foot(&m, &mut fk, &motion(0.0));
    for (dx, dy, dz, pitch) in [
        (2.0, 0.0, 0.0, 0.3),
        (0.0, 1.5, 0.0, 0.0),
        (-1.0, -1.0, 0.3, 2.5),
        (0.0, -1.2, 0.0, 0.0),
        (1e3, -1e3, 1e3, 90.0),
    ] {
        let tgt = ContactTarget {
            position: [start[0] + dx, start[1] + dy, start[2] + dz],
            velocity: [1.0, -2.0, 0.5],
            acceleration: [10.0, 5.0, -3.0],
            pitch,
            pitch_rate: 1.0,
            pitch_acceleration: -4.0,
        };
        let (x, qd, qdd, sol) = cold(&m, &mut fc, &mut ws, &tgt);
        assert!(!sol.reached, "{tgt:?}");
        assert!(sol.position_error.is_finite() && sol.pitch_error.is_finite());
        assert!(x.iter().chain(&qd).chain(&qdd).all(|v| v.is_finite()));
        assert!(x[unknowns[2]] <= 0.0, "knee {}", x[unknowns[2]]);
        for &u in &unknowns {
            let r = m.coordinates[u].range;
            assert!((r[0]..=r[1]).contains(&x[u]));
        }
        eprintln!("out of reach: {} evaluations, {:?}", sol.iterations, sol);
        assert!(sol.iterations <= 200, "{}", sol.iterations);
    }
}

/// The foot point's Jacobian (used by the pad, the seat and the foot-force LPs) against
/// central differences of the model's own kinematics, at a seated posture with the hip
/// adducted and rotated and the knee deep in flexion.
#[test]
fn the_foot_point_jacobian_is_the_derivative_of_its_position() {
    use myofmu::model::kinematics::point_jacobian;
    use myofmu::model::{Workspace, MAX_LEG};
    use nalgebra::Vector3;
    let m = myofmu::model::Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let nc = m.n_coordinates();
    let mut q = vec![0.0; nc];
    for (name, v) in [
        ("pelvis_tilt", -0.127),
        ("pelvis_ty", 0.4),
        ("hip_flexion_r", 1.7987),
        ("hip_adduction_r", 0.0622),
        ("hip_rotation_r", -0.0477),
        ("knee_angle_r", -1.515),
        ("ankle_angle_r", 0.2679),
    ] {
        q[m.coordinate_index(name).unwrap()] = v;
    }
    let zeros = vec![0.0; nc];
    let local = Vector3::new(0.16, -0.02, 0.0);
    let foot = m.foot_body();
    let mut ws = Workspace::new(&m);
    let point = |ws: &mut Workspace, q: &[f64]| {
        m.kinematics(ws, q, &zeros, &zeros);
        let b = &ws.bodies[foot];
        b.pos + b.rot * local
    };
    let p = point(&mut ws, &q);
    let mut jv = [Vector3::zeros(); MAX_LEG];
    let mut jw = jv;
    point_jacobian(&m, &ws, foot, &p, &mut jv, &mut jw);
    let h = 1e-6;
    for (c, j) in jv.iter().enumerate().take(m.n_leg()) {
        let k = myofmu::model::PELVIS_DOF + c;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[k] += h;
        qm[k] -= h;
        let fd = (point(&mut ws, &qp) - point(&mut ws, &qm)) / (2.0 * h);
        assert!(
            (fd - j).norm() < 1e-8,
            "coordinate {c}: Jacobian {j:?}, differences {fd:?}"
        );
    }
}
