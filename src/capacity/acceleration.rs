//! The step's dynamics (mass matrix, bias, the torques without the load, `M⁻¹ R`) and the
//! acceleration LP families: the largest accelerations of each coordinate (mode 0 in closed
//! form, mode 1 one LP per coordinate and sense) and accelerations in a ratio.

use nalgebra::Vector3;

use super::foot::PointJacobian;
use super::lp::{free_norm, scalar_box, widen, Lps, Task};
use super::{Capacity, CapacityInputs, Slot};
use crate::model::kinematics::point_jacobian;
use crate::model::mass_matrix::{cholesky, cholesky_solve, mass_matrix};
use crate::model::{ExternalLoad, Model, Workspace, MAX_LEG};

/// Dynamics: M, h = tau_id − M qdd, tau_own (load removed), G = M⁻¹ R; then mode 0's
/// accelerations `qdd = G f − M⁻¹ h`, each muscle at its best bound (their ranges kept in
/// `task`). Returns the Jacobian of the load's point, if it computed one.
pub(super) fn dynamics(
    cap: &Capacity,
    model: &Model,
    ws: &Workspace,
    load: &ExternalLoad,
    qdd_leg: &[f64],
    lps: &mut Lps,
    task: &mut Task,
) -> PointJacobian {
    let (nl, nm, r) = (lps.nl, lps.nm, lps.r);
    let cws = &mut *lps.cws;
    mass_matrix(model, ws, &mut cws.mass);
    // A locked coordinate does not move: the free coordinates' dynamics are the block of
    // M on them (qdd = 0 there and the lock takes the rest), an identity block keeps M's
    // shape.
    for l in (0..nl).filter(|&l| cap.is_locked(l)) {
        for j in 0..nl {
            cws.mass[l * nl + j] = 0.0;
            cws.mass[j * nl + l] = 0.0;
        }
        cws.mass[l * nl + l] = 1.0;
    }
    for k in 0..nl {
        let mq: f64 = (0..nl).map(|j| cws.mass[k * nl + j] * qdd_leg[j]).sum();
        cws.bias[k] = task.tau[k] - mq;
    }
    let mut jac = PointJacobian {
        jv: [Vector3::zeros(); MAX_LEG],
        jw: [Vector3::zeros(); MAX_LEG],
        at: None,
    };
    cws.tau_own.copy_from_slice(&task.tau[..nl]);
    // The point whose Jacobian `jac` holds: the foot LPs reuse it when the load is applied
    // at the foot point itself (a pad).
    if *load != ExternalLoad::default() {
        let p = Vector3::from(load.point);
        point_jacobian(model, ws, cap.foot, &p, &mut jac.jv, &mut jac.jw);
        cap.drop_locked_columns(&mut jac.jv, &mut jac.jw);
        jac.at = Some(p);
        let (f, t) = (Vector3::from(load.force), Vector3::from(load.torque));
        for k in 0..nl {
            cws.tau_own[k] += jac.jv[k].dot(&f) + jac.jw[k].dot(&t);
        }
    }
    cws.chol = cws.mass;
    let mass_ok = cholesky(&mut cws.chol, nl);
    task.mass_ok = mass_ok;
    lps.st.mass_matrix_failed = !mass_ok;
    if mass_ok {
        // G = M⁻¹ R through M⁻¹ itself: n_leg solves and a product, where a solve per
        // muscle (43 against 7) spent most of its time dividing.
        let mut minv = [0.0; MAX_LEG * MAX_LEG];
        for c in 0..nl {
            let mut e = [0.0; MAX_LEG];
            e[c] = 1.0;
            cholesky_solve(&cws.chol, nl, &mut e[..nl]);
            for k in 0..nl {
                minv[k * nl + c] = e[k];
            }
        }
        for i in 0..nm {
            let ri = &r[i * nl..(i + 1) * nl];
            let g = &mut cws.g[i * nl..(i + 1) * nl];
            for k in 0..nl {
                let row = &minv[k * nl..(k + 1) * nl];
                g[k] = if cap.is_locked(k) {
                    0.0
                } else {
                    row.iter().zip(ri).map(|(a, b)| a * b).sum()
                };
            }
        }
    }
    // Mode 0 accelerations: qdd = G f − M⁻¹ h, each muscle at its best bound.
    let mut minv_h = [0.0; MAX_LEG];
    minv_h[..nl].copy_from_slice(&cws.bias);
    if mass_ok {
        cholesky_solve(&cws.chol, nl, &mut minv_h[..nl]);
        for c in 0..nl {
            let (mut hi, mut lo) = (-minv_h[c], -minv_h[c]);
            for i in 0..nm {
                let g = cws.g[i * nl + c];
                let (a, b) = (g * cws.f_max[i], g * cws.f_min[i]);
                hi += a.max(b);
                lo += a.min(b);
            }
            task.qmax0[c] = hi;
            task.qmin0[c] = lo;
        }
    }
    cws.out.qdd_max[..nl].copy_from_slice(&task.qmax0[..nl]);
    cws.out.qdd_min[..nl].copy_from_slice(&task.qmin0[..nl]);
    if !mass_ok {
        lps.st.feasible = false;
    }
    jac
}

/// Mode 1's accelerations: of c with the others at this step's,
/// `R f − M_c a = h + Σ M_j qdd_j`.
pub(super) fn keep_task_accelerations(lps: &mut Lps, task: &Task, qdd_leg: &[f64]) {
    let (nl, nm) = (lps.nl, lps.nm);
    let (free, nf) = (task.free(), task.nf());
    for &c in free {
        for (sign, slot) in [(1.0, Slot::QddMax(c)), (-1.0, Slot::QddMin(c))] {
            if !task.mass_ok {
                lps.skip(slot);
                continue;
            }
            lps.fill_muscles(free, 1);
            let cws = &mut *lps.cws;
            for (kk, &k) in free.iter().enumerate() {
                cws.a[nm * nf + kk] = -cws.mass[k * nl + c];
                let other: f64 = (0..nl)
                    .filter(|&j| j != c)
                    .map(|j| cws.mass[k * nl + j] * qdd_leg[j])
                    .sum();
                cws.b[kk] = cws.bias[k] + other;
            }
            let (lo, hi) = widen(task.qmin0[c], task.qmax0[c]);
            cws.lower[nm] = lo;
            cws.upper[nm] = hi;
            cws.c[nm] = sign;
            let v = lps.run(slot, nf, nm + 1).map_or(0.0, |v| sign * v);
            if sign > 0.0 {
                lps.cws.out.qdd_max[c] = v;
            } else {
                lps.cws.out.qdd_min[c] = v;
            }
        }
    }
}

/// Accelerations Θ n (eq. 30-31): R f − Θ M n = h.
pub(super) fn qdd_ratio(lps: &mut Lps, task: &Task, inputs: &CapacityInputs) {
    let nl = lps.nl;
    let free = task.free();
    let mut n = [0.0; MAX_LEG];
    let mut g = [0.0; MAX_LEG];
    let mut b = [0.0; MAX_LEG];
    let sized = inputs.acceleration_ratio.len() == nl;
    let nn = if sized {
        free_norm(&inputs.acceleration_ratio, free)
    } else {
        0.0
    };
    let ok = task.mass_ok && sized && nn > 0.0 && nn.is_finite();
    if ok {
        for &k in free {
            n[k] = inputs.acceleration_ratio[k] / nn;
        }
        let cws = &*lps.cws;
        for k in 0..nl {
            g[k] = (0..nl).map(|j| cws.mass[k * nl + j] * n[j]).sum();
            b[k] = cws.bias[k];
        }
    }
    let bx = if ok {
        scalar_box(&n[..nl], &task.qmin0[..nl], &task.qmax0[..nl])
    } else {
        None
    };
    let requested = sized && nn > 0.0 && nn.is_finite();
    lps.cws.out.qdd_ratio_max = lps.scalar_lp(Slot::QddRatio, requested, free, &g, &b, bx);
}
