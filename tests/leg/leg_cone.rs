//! The exact Coulomb cone (issue 28 part 3): under `foot_load` 1 and 2 the tangential foot
//! force lies in the disk |F_t| <= mu N, on its circle where friction binds, and Clarabel's
//! second-order cone program on the same convex problem gives the same answer: direction
//! within 0.1 degree, forces within 0.1 % or 0.1 N, the largest normal force within 0.1 %.
//! The references are written here from the problem's data (not through the crate's
//! reference module), with the disk of the inputs' friction; at mu = 0.3 the four-face
//! pyramid the leg used before gives visibly different answers (asserted below).
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
use myofmu::analysis::Criterion;
use myofmu::capacity::pad_tangents;
use myofmu::leg::{pad_direction, FootLoad, Inputs, Leg, Outputs, Params};
use myofmu::solver::Problem;
use nalgebra::Vector3;

use crate::leg_pad::{leg, pressing};

fn pedal_normal() -> Vector3<f64> {
    crate::leg_pad::pedal_normal().into()
}

const FOOT_POINT: [f64; 3] = [0.16, -0.02, 0.0];

fn run(
    leg: &mut Leg,
    foot_load: FootLoad,
    criterion: Criterion,
    inputs: &Inputs,
) -> (Params, Outputs) {
    let mut params = leg.params();
    params.foot_load = foot_load;
    params.so.criterion = criterion;
    params.foot_point = FOOT_POINT;
    leg.configure(&params);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    leg.evaluate(0.0, inputs, &params, &mut mem, &mut out)
        .unwrap();
    (params, out)
}

/// Clarabel: `min Σ w_i x_i² (+ t)` subject to `A x = b`, the boxes of every variable but the
/// pad's (capped at `|x_i| ≤ t s_i` where `caps` gives scales: `t` a variable, minimised
/// alone, when `weights` is None; fixed at `level` otherwise), and `(mu, x_p, x_p+1)` in the
/// second-order cone, the pad's cost `w_p |x_pad|²`. Returns x and t.
fn clarabel(
    prob: &Problem,
    weights: Option<&[f64]>,
    caps: Option<(&[f64], f64)>,
    pad: usize,
    mu: f64,
) -> (Vec<f64>, f64) {
    let (m, n) = (prob.m, prob.n);
    let nv = n + 1; // x, t
    let (mut ri, mut ci, mut v, mut rhs) = (vec![], vec![], vec![], vec![]);
    let mut push = |r: usize, c: usize, x: f64| {
        ri.push(r);
        ci.push(c);
        v.push(x);
    };
    for j in 0..n {
        for (k, &a) in prob.column(j).iter().enumerate() {
            push(k, j, a);
        }
    }
    rhs.extend_from_slice(prob.b);
    // With weights, t is fixed at the caps' level; without, t ≥ 0 is minimised.
    let qp = weights.is_some();
    if qp {
        push(m, n, 1.0);
        rhs.push(caps.map_or(0.0, |c| c.1));
    }
    let zero = m + qp as usize;
    let mut row = zero;
    if !qp {
        push(row, n, -1.0);
        rhs.push(0.0);
        row += 1;
    }
    for j in (0..n).filter(|&j| j != pad && j != pad + 1) {
        for (sign, bound) in [(1.0, prob.upper[j]), (-1.0, -prob.lower[j])] {
            if bound.is_finite() {
                push(row, j, sign);
                rhs.push(bound);
                row += 1;
            }
        }
        if let Some((s, _)) = caps.filter(|c| c.0[j].is_finite()) {
            for sign in [1.0, -1.0] {
                push(row, j, sign);
                push(row, n, -s[j]);
                rhs.push(0.0);
                row += 1;
            }
        }
    }
    let mut cones = vec![
        SupportedConeT::ZeroConeT(zero),
        SupportedConeT::NonnegativeConeT(row - zero),
    ];
    push(row + 1, pad, -1.0);
    push(row + 2, pad + 1, -1.0);
    rhs.extend([mu, 0.0, 0.0]);
    cones.push(SupportedConeT::SecondOrderConeT(3));
    row += 3;
    let a = CscMatrix::new_from_triplets(row, nv, ri, ci, v);
    let mut q = vec![0.0; nv];
    let p = match weights {
        Some(w) => {
            let wmax = w.iter().cloned().fold(0.0, f64::max);
            let d: Vec<f64> = (0..n)
                .map(|j| 2.0 * w[if j == pad + 1 { pad } else { j }] / wmax)
                .collect();
            CscMatrix::new_from_triplets(nv, nv, (0..n).collect(), (0..n).collect(), d)
        }
        None => {
            q[n] = 1.0;
            CscMatrix::new_from_triplets(nv, nv, vec![], vec![], vec![])
        }
    };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-11)
        .tol_gap_rel(1e-11)
        .tol_feas(1e-11)
        .max_iter(200)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings).unwrap();
    solver.solve();
    let sol = &solver.solution;
    assert!(
        matches!(
            sol.status,
            clarabel::solver::SolverStatus::Solved | clarabel::solver::SolverStatus::AlmostSolved
        ),
        "{:?}",
        sol.status
    );
    (sol.x[..n].to_vec(), sol.x[n])
}

/// The foot force of tangential fractions `u` and its direction (sagittal, lateral; rad).
fn foot_force(inputs: &Inputs, u: [f64; 2]) -> (Vector3<f64>, f64, f64) {
    let n = pedal_normal();
    let z = Vector3::z();
    let (sag, lat) = pad_tangents(&n, &z);
    let f = inputs.pad.normal_force * (n + u[0] * sag + u[1] * lat);
    let (a, l) = pad_direction(&f, &n, &z);
    (f, a, l)
}

#[test]
fn every_criterion_chooses_the_foot_force_clarabels_cone_program_chooses() {
    let mut l = leg();
    let mut binding = 0;
    for mu in [0.6, 0.3] {
        let inputs = pressing(&l, 150.0, mu);
        for c in 1..=6 {
            let crit = Criterion::try_from(c).unwrap();
            let (_, out) = run(&mut l, FootLoad::Chosen, crit, &inputs);
            let so = l.static_optimization();
            let (prob, w) = so.last_problem(l.model());
            let pad = prob.n - 2;
            let x = so.last_x().to_vec();
            let u = [x[pad], x[pad + 1]];
            let f = Vector3::from(out.foot_force);
            let n = pedal_normal();
            let normal = f.dot(&n);
            let tangential = (f - normal * n).norm();
            assert!(
                (normal - 150.0).abs() < 1e-9,
                "criterion {c}: normal {normal}"
            );
            assert!(
                tangential <= mu * normal * (1.0 + 1e-9),
                "criterion {c}, mu {mu}: |F_t| {tangential} > mu N {}",
                mu * normal
            );
            // Clarabel on the same convex problem: criterion 4 as the leg solves it, its
            // level then the least-squares forces within the caps of that level.
            let reference = if crit == Criterion::MinMax {
                let m = l.model();
                let scale: Vec<f64> = (0..prob.n)
                    .map(|j| match j {
                        j if j < m.muscles.len() => m.muscles[j].params.max_isometric_force,
                        j if j < m.muscles.len() + m.n_leg() => 1.0,
                        _ => f64::INFINITY,
                    })
                    .collect();
                let (_, level) = clarabel(&prob, None, Some((&scale, 0.0)), pad, mu);
                let rel = (level - so.minmax_level).abs() / level;
                assert!(rel < 1e-6, "level {} vs Clarabel {level}", so.minmax_level);
                let t = level * (1.0 + myofmu::analysis::static_opt::MINMAX_SLACK);
                clarabel(&prob, Some(&vec![1.0; prob.n]), Some((&scale, t)), pad, mu).0
            } else {
                clarabel(&prob, Some(w), None, pad, mu).0
            };
            let (fr, ar, lr) = foot_force(&inputs, [reference[pad], reference[pad + 1]]);
            let dir = (ar - out.foot_force_angle)
                .abs()
                .max((lr - out.foot_force_lateral).abs())
                .to_degrees();
            let df = (fr - f).norm();
            // The muscles' forces (activations times their largest force under 5 and 6).
            let on_act = c >= 5;
            let mut worst_force = 0.0f64;
            for i in 0..so.force.len() {
                let (fk, fc) = if on_act {
                    (x[i] * so.fmax[i], reference[i] * so.fmax[i])
                } else {
                    (x[i], reference[i])
                };
                assert!(
                    (fk - fc).abs() <= 0.1f64.max(1e-3 * fc.abs()),
                    "criterion {c}, mu {mu}, muscle {i}: {fk} N vs Clarabel {fc} N"
                );
                worst_force = worst_force.max((fk - fc).abs());
            }
            let on_circle = (u[0].hypot(u[1]) - mu).abs() <= 1e-9 * mu;
            binding += on_circle as u32;
            eprintln!(
                "mu {mu}, criterion {c}: u = ({:.5}, {:.5}), |u| {:.5}{}, {:.2} deg sagittal; Clarabel: direction {dir:.1e} deg apart, foot force {df:.1e} N, muscles {worst_force:.1e} N",
                u[0],
                u[1],
                u[0].hypot(u[1]),
                if on_circle { " (on the circle)" } else { "" },
                out.foot_force_angle.to_degrees()
            );
            assert!(dir < 0.1, "criterion {c}, mu {mu}: {dir} deg");
            assert!(df <= 0.1f64.max(1e-3 * f.norm()), "criterion {c}: {df} N");
            if mu == 0.3 {
                // Friction binds here: the force is on the circle, not on a pyramid face
                // (|u_sag| = mu / sqrt 2 = 0.212, 5 degrees less steep).
                assert!(on_circle, "criterion {c}: |u| {} < mu", u[0].hypot(u[1]));
                assert!(u[0].abs() > 1.2 * mu / 2f64.sqrt(), "criterion {c}: {u:?}");
            }
        }
    }
    assert!(binding >= 6, "friction bound in {binding} cases");
}

/// `foot_load` 2: the force of minimal joint torques within the disk, against Clarabel's
/// `min |tau - C u|²` over `|u| <= mu` on the same columns.
#[test]
fn minimal_joint_torques_choose_clarabels_force_in_the_cone() {
    let mut l = leg();
    for mu in [0.6, 0.3] {
        let inputs = pressing(&l, 150.0, mu);
        let (_, out) = run(
            &mut l,
            FootLoad::MinTorque,
            Criterion::SumRelForce2,
            &inputs,
        );
        let n = pedal_normal();
        let f = Vector3::from(out.foot_force);
        let (sag, lat) = pad_tangents(&n, &Vector3::z());
        let u = [
            (f - 150.0 * n).dot(&sag) / 150.0,
            (f - 150.0 * n).dot(&lat) / 150.0,
        ];
        assert!(u[0].hypot(u[1]) <= mu * (1.0 + 1e-12), "{u:?}");
        // The torques before the foot's tangential force: tau + C u (the columns push
        // back, see Leg::pad_geometry).
        let cols = l.pad_columns();
        let nl = cols[0].len();
        let b: Vec<f64> = (0..nl)
            .map(|k| out.tau[k] + cols[0][k] * u[0] + cols[1][k] * u[1])
            .collect();
        // min |b − C u|²: the normal equations' 2 × 2 system as Clarabel's QP.
        let h = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(a, c)| a * c).sum::<f64>();
        let hm = [
            [h(&cols[0], &cols[0]), h(&cols[0], &cols[1])],
            [h(&cols[1], &cols[0]), h(&cols[1], &cols[1])],
        ];
        let g = [h(&cols[0], &b), h(&cols[1], &b)];
        let p = CscMatrix::new_from_triplets(
            2,
            2,
            vec![0, 0, 1],
            vec![0, 1, 1],
            vec![2.0 * hm[0][0], 2.0 * hm[0][1], 2.0 * hm[1][1]],
        );
        let q = [-2.0 * g[0], -2.0 * g[1]];
        let a = CscMatrix::new_from_triplets(3, 2, vec![1, 2], vec![0, 1], vec![-1.0, -1.0]);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .build()
            .unwrap();
        let cones = [SupportedConeT::SecondOrderConeT(3)];
        let mut solver = DefaultSolver::new(&p, &q, &a, &[mu, 0.0, 0.0], &cones, settings).unwrap();
        solver.solve();
        let r = [solver.solution.x[0], solver.solution.x[1]];
        let (fr, ar, lr) = foot_force(&inputs, r);
        let dir = (ar - out.foot_force_angle)
            .abs()
            .max((lr - out.foot_force_lateral).abs())
            .to_degrees();
        eprintln!(
            "minimal joint torques, mu {mu}: u = ({:.5}, {:.5}), |u| {:.5}; Clarabel ({:.5}, {:.5}): {dir:.1e} deg, {:.1e} N apart",
            u[0], u[1], u[0].hypot(u[1]), r[0], r[1], (fr - f).norm()
        );
        assert!(dir < 0.1 && (fr - f).norm() <= 0.1f64.max(1e-3 * f.norm()));
        if mu == 0.3 {
            assert!((u[0].hypot(u[1]) - mu).abs() < 1e-9 && u[0].abs() > 1.2 * mu / 2f64.sqrt());
        }
    }
}

/// `pad.max_normal_force` is the exact cone's: Clarabel's SOCP `max N` subject to
/// `R f - J^T (N n + T) = tau_own`, muscles in their bounds, `|T| <= mu N`, within 0.1 % (it
/// agrees far closer); and `pad.demand` is the demand over it.
#[test]
fn the_largest_normal_force_is_the_exact_cones() {
    use myofmu::model::kinematics::point_jacobian;
    use myofmu::model::{Workspace, MAX_LEG};
    let mut l = leg();
    let mut differs = 0;
    for (mu, hip, knee, pitch) in [
        (0.6, 1.9, -1.0, -15.0),
        (0.3, 1.9, -1.0, -15.0),
        (0.6, 1.9, -1.0, -60.0),
        (0.6, 1.5, -1.2, -15.0),
        (0.6, 1.9, -0.3, -30.0),
        (0.6, 1.2, -0.3, 0.0),
        (0.3, 1.5, -1.2, -15.0),
    ] {
        let mut probe = pressing(&l, 10.0, mu);
        let a = f64::to_radians(pitch);
        probe.pad.normal = [a.cos(), a.sin(), 0.0];
        let m = l.model();
        probe.q[m.coordinate_index("hip_flexion_r").unwrap()] = hip;
        probe.q[m.coordinate_index("knee_angle_r").unwrap()] = knee;
        let (_, out) = run(&mut l, FootLoad::Chosen, Criterion::SumActivationP, &probe);
        let max = out.pad_max_force;
        assert!((out.pad_demand - 10.0 / max).abs() < 1e-12);
        let cws = l.capacity_workspace();
        let m = l.model();
        let (nl, nm) = (m.n_leg(), m.muscles.len());
        let mut ws = Workspace::new(m);
        m.kinematics(&mut ws, &probe.q, &probe.qd, &probe.qdd);
        let foot = m.body_index("calcn_r").unwrap();
        let p = m.point_in_ground(&ws, foot, &FOOT_POINT);
        let mut jv = [Vector3::zeros(); MAX_LEG];
        let mut jw = jv;
        point_jacobian(m, &ws, foot, &p, &mut jv, &mut jw);
        let n = Vector3::from(probe.pad.normal);
        let (sag, lat) = pad_tangents(&n, &ws.bodies[0].rot.column(2).into_owned());
        // Variables: f (nm), N, T_s, T_l. Rows: R f − Jᵀ(N n + T_s s + T_l l) = tau_own.
        let nv = nm + 3;
        let (mut ri, mut ci, mut v) = (vec![], vec![], vec![]);
        for (k, jk) in jv.iter().enumerate().take(nl) {
            for i in 0..nm {
                ri.push(k);
                ci.push(i);
                v.push(out.moment_arm[i * nl + k]);
            }
            for (j, d) in [n, sag, lat].iter().enumerate() {
                ri.push(k);
                ci.push(nm + j);
                v.push(-jk.dot(d));
            }
        }
        let mut rhs: Vec<f64> = cws.tau_own.clone();
        let mut row = nl;
        for i in 0..nm {
            for (sign, bound) in [(1.0, cws.f_max[i]), (-1.0, -cws.f_min[i])] {
                ri.push(row);
                ci.push(i);
                v.push(sign);
                rhs.push(bound);
                row += 1;
            }
        }
        // Max N with (mu N, T_s, T_l) in the second-order cone, or (for the record) in the
        // four-face pyramid |T_s|, |T_l| <= mu/sqrt2 N the leg used before.
        let solve = |cone: bool| {
            let (mut ri, mut ci, mut v, mut rhs) = (ri.clone(), ci.clone(), v.clone(), rhs.clone());
            let mut cones = vec![SupportedConeT::ZeroConeT(nl)];
            let rows = if cone {
                for (j, x) in [(0, -mu), (1, -1.0), (2, -1.0)] {
                    ri.push(row + j);
                    ci.push(nm + j);
                    v.push(x);
                }
                rhs.extend([0.0; 3]);
                cones.push(SupportedConeT::NonnegativeConeT(2 * nm));
                cones.push(SupportedConeT::SecondOrderConeT(3));
                row + 3
            } else {
                let e = mu / 2f64.sqrt();
                for (k, (j, sign)) in [(1, 1.0), (1, -1.0), (2, 1.0), (2, -1.0)]
                    .iter()
                    .enumerate()
                {
                    // ±T_j − e N ≤ 0
                    ri.extend([row + k, row + k]);
                    ci.extend([nm + j, nm]);
                    v.extend([*sign, -e]);
                    rhs.push(0.0);
                }
                cones.push(SupportedConeT::NonnegativeConeT(2 * nm + 4));
                row + 4
            };
            let a = CscMatrix::new_from_triplets(rows, nv, ri, ci, v);
            let mut q = vec![0.0; nv];
            q[nm] = -1.0;
            let pm = CscMatrix::new_from_triplets(nv, nv, vec![], vec![], vec![]);
            let settings = DefaultSettingsBuilder::default()
                .verbose(false)
                .tol_gap_abs(1e-10)
                .tol_gap_rel(1e-11)
                .tol_feas(1e-11)
                .build()
                .unwrap();
            let mut solver = DefaultSolver::new(&pm, &q, &a, &rhs, &cones, settings).unwrap();
            solver.solve();
            solver.solution.x[nm]
        };
        let (reference, pyramid) = (solve(true), solve(false));
        differs += ((reference - pyramid).abs() > 0.01 * reference) as u32;
        eprintln!(
            "mu {mu}, hip {hip}, knee {knee}, pad pitched {pitch} deg: largest normal force {max:.4} N, Clarabel's cone {reference:.4} N ({:.1e} apart); the pyramid's {pyramid:.4} N",
            (max - reference).abs() / reference
        );
        // The column generation stops within PAD_CG_TOL of the cone's maximum (relative).
        assert!(
            (max - reference).abs() <= (myofmu::capacity::PAD_CG_TOL + 1e-9) * reference,
            "{max} vs Clarabel {reference}"
        );
    }
    // Where friction limits the largest force, the pyramid would have been 1 % or more off.
    assert!(differs >= 2, "{differs}");
}
