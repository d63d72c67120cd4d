//! The joint LP families: the largest torque of each coordinate (mode 0 in closed form, mode
//! 1 one LP per coordinate and sense), the moment about a hip axis, and generalized forces in
//! a ratio.

use nalgebra::Vector3;

use super::lp::{free_norm, scalar_box, Lps, Task};
use super::{Capacity, CapacityInputs, CapacityMode, CapacitySettings, Slot};
use crate::model::{Workspace, MAX_LEG, PELVIS_DOF};

/// Mode 0's torques: each muscle at the bound its moment arm points to (closed form); the
/// recorded LP's forces when it is one of them; the implied ranges kept in `task` for the
/// LP variable boxes.
pub(super) fn closed_form_torques(
    cap: &Capacity,
    lps: &mut Lps,
    task: &mut Task,
    settings: &CapacitySettings,
) {
    let (nl, nm, r) = (lps.nl, lps.nm, lps.r);
    let cws = &mut *lps.cws;
    for c in 0..nl {
        let (mut hi, mut lo) = (0.0, 0.0);
        for i in 0..nm {
            let (a, b) = (r[i * nl + c] * cws.f_max[i], r[i * nl + c] * cws.f_min[i]);
            hi += a.max(b);
            lo += a.min(b);
        }
        (cws.out.tau_max[c], cws.out.tau_min[c]) = if cap.is_locked(c) {
            (0.0, 0.0)
        } else {
            (hi, lo)
        };
    }
    cws.recorded_ok = false;
    if let Some(Slot::TauMax(c) | Slot::TauMin(c)) = cws
        .record
        .filter(|_| settings.mode == CapacityMode::OthersFree)
    {
        let sign = if matches!(cws.record, Some(Slot::TauMax(_))) {
            1.0
        } else {
            -1.0
        };
        if c < nl {
            for i in 0..nm {
                let up = sign * r[i * nl + c] * (cws.f_max[i] - cws.f_min[i]) > 0.0;
                cws.recorded[i] = if up { cws.f_max[i] } else { cws.f_min[i] };
            }
            cws.recorded_ok = true;
        }
    }
    task.tmax0[..nl].copy_from_slice(&cws.out.tau_max);
    task.tmin0[..nl].copy_from_slice(&cws.out.tau_min);
}

/// Mode 1's torques: of c with the others at tau_id (rows k ≠ c).
pub(super) fn keep_task_torques(lps: &mut Lps, task: &Task) {
    let (nl, nm, r) = (lps.nl, lps.nm, lps.r);
    let free = task.free();
    for &c in free {
        let mut rows = [0usize; MAX_LEG];
        let mut m = 0;
        for &k in free.iter().filter(|&&k| k != c) {
            rows[m] = k;
            lps.cws.b[m] = task.tau[k];
            m += 1;
        }
        for (sign, slot) in [(1.0, Slot::TauMax(c)), (-1.0, Slot::TauMin(c))] {
            lps.fill_muscles(&rows[..m], 0);
            for i in 0..nm {
                lps.cws.c[i] = sign * r[i * nl + c];
            }
            let v = lps.run(slot, m, nm).map_or(0.0, |v| sign * v);
            if sign > 0.0 {
                lps.cws.out.tau_max[c] = v;
            } else {
                lps.cws.out.tau_min[c] = v;
            }
        }
    }
}

/// Moment s e about the hip centre: the hip coordinates' generalized forces are w_k · e s
/// (w_k the joint's partial angular velocities; no translation there).
pub(super) fn hip_axis(
    cap: &Capacity,
    lps: &mut Lps,
    task: &Task,
    ws: &Workspace,
    inputs: &CapacityInputs,
    settings: &CapacitySettings,
) {
    let nl = lps.nl;
    let mut g = [0.0; MAX_LEG];
    let mut b = [0.0; MAX_LEG];
    let mut hip_rows = [0usize; MAX_LEG];
    let mut nh = 0;
    let e = Vector3::from(inputs.hip_axis);
    let en = e.norm();
    if en > 0.0 && en.is_finite() {
        let eg = ws.bodies[0].rot * (e / en);
        let hip = &ws.joints[cap.femur];
        for k in 0..hip.n {
            if hip.coord[k] >= PELVIS_DOF && !cap.is_locked(hip.coord[k] - PELVIS_DOF) {
                let c = hip.coord[k] - PELVIS_DOF;
                g[c] = hip.w[k].dot(&eg);
                hip_rows[nh] = c;
                nh += 1;
            }
        }
    }
    let keep = settings.mode == CapacityMode::KeepTask;
    for k in 0..nl {
        if keep && !hip_rows[..nh].contains(&k) {
            b[k] = task.tau[k];
        }
    }
    let rows: &[usize] = if keep { task.free() } else { &hip_rows[..nh] };
    let bx = if nh > 0 {
        scalar_box(&g[..nl], &task.tmin0[..nl], &task.tmax0[..nl])
    } else {
        None
    };
    let requested = nh > 0;
    lps.cws.out.hip_axis_max_torque = lps.scalar_lp(Slot::HipAxis, requested, rows, &g, &b, bx);
}

/// Generalized forces N n over the free coordinates (eq. 24-27; a locked one's share is its
/// lock's).
pub(super) fn torque_ratio(lps: &mut Lps, task: &Task, inputs: &CapacityInputs) {
    let nl = lps.nl;
    let free = task.free();
    let mut g = [0.0; MAX_LEG];
    let ok = inputs.torque_ratio.len() == nl;
    let nn = free_norm(&inputs.torque_ratio, free);
    let ok = ok && nn > 0.0 && nn.is_finite();
    if ok {
        for &k in free {
            g[k] = inputs.torque_ratio[k] / nn;
        }
    }
    let bx = if ok {
        scalar_box(&g[..nl], &task.tmin0[..nl], &task.tmax0[..nl])
    } else {
        None
    };
    lps.cws.out.torque_ratio_max =
        lps.scalar_lp(Slot::TorqueRatio, ok, free, &g, &[0.0; MAX_LEG], bx);
}
