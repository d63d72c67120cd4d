//! The foot LP families: the largest force and acceleration of the foot point along a
//! direction, the largest normal force on the pad (column generation over the Coulomb
//! cone), and the sagittal force polygon.

use nalgebra::Vector3;

use super::lp::{widen, Lps, Task};
use super::{
    pad_tangents, polygon_direction, Capacity, CapacityInputs, CapacitySettings, PadContact, Slot,
    PAD_CG_TOL, POLYGON_DIRECTIONS,
};
use crate::model::kinematics::point_jacobian;
use crate::model::mass_matrix::cholesky_solve;
use crate::model::{Model, Workspace, MAX_LEG};
use crate::solver::generators::{self, SLOTS};
use crate::solver::Status;

/// The foot Jacobian (linear and angular partial velocities of a point, locked columns
/// zeroed) and the ground point it is of.
pub(super) struct PointJacobian {
    pub jv: [Vector3<f64>; MAX_LEG],
    pub jw: [Vector3<f64>; MAX_LEG],
    pub at: Option<Vector3<f64>>,
}

/// The foot point of the foot LPs and their direction.
pub(super) struct Foot {
    /// The unit direction (zero when not asked) and whether it was asked.
    pub d: Vector3<f64>,
    pub d_ok: bool,
    /// The foot point relative to the foot body's origin, in ground.
    pub rp: Vector3<f64>,
}

/// Foot: point `foot_point` on the foot, direction d in ground; the Jacobian at the point
/// into `jac` (kept when the load's was at the same point).
pub(super) fn foot(
    cap: &Capacity,
    model: &Model,
    ws: &Workspace,
    inputs: &CapacityInputs,
    foot_point: &[f64; 3],
    jac: &mut PointJacobian,
) -> Foot {
    let foot_st = &ws.bodies[cap.foot];
    let d = Vector3::from(inputs.foot_direction);
    let dn = d.norm();
    let d_ok = dn > 0.0 && dn.is_finite();
    let d = if d_ok { d / dn } else { Vector3::zeros() };
    let rp = foot_st.rot * Vector3::from(*foot_point);
    let p = foot_st.pos + rp;
    if jac.at != Some(p) {
        point_jacobian(model, ws, cap.foot, &p, &mut jac.jv, &mut jac.jw);
        cap.drop_locked_columns(&mut jac.jv, &mut jac.jw);
    }
    Foot { d, d_ok, rp }
}

/// Force F d on the surroundings: R f = tau_own + Jᵀ (F d) (eq. 37-40).
pub(super) fn foot_force(
    lps: &mut Lps,
    task: &Task,
    foot: &Foot,
    jac: &PointJacobian,
    settings: &CapacitySettings,
) {
    let nl = lps.nl;
    let mut g = [0.0; MAX_LEG];
    let mut b = [0.0; MAX_LEG];
    for k in 0..nl {
        g[k] = jac.jv[k].dot(&foot.d);
        b[k] = lps.cws.tau_own[k];
    }
    let cap = settings.foot_force_cap.abs();
    let d_ok = foot.d_ok;
    let bx = (d_ok && cap.is_finite()).then_some((-cap, cap));
    let v = lps.scalar_lp(Slot::FootForce, d_ok, task.free(), &g, &b, bx);
    if d_ok && v.abs() >= cap * (1.0 - 1e-9) {
        lps.cws.out.foot_singular = true;
    }
    lps.cws.out.foot_max_force = v;
}

/// Acceleration β d of the point, foot unloaded (eq. 32-36):
/// a_p + J M⁻¹ (R f − tau_own) = β d, three rows in ground.
pub(super) fn foot_acceleration(
    cap_model: &Capacity,
    lps: &mut Lps,
    task: &Task,
    ws: &Workspace,
    foot: &Foot,
    jac: &PointJacobian,
    settings: &CapacitySettings,
) {
    let (nl, nm) = (lps.nl, lps.nm);
    let slot = Slot::FootAcceleration;
    let cap = settings.foot_acceleration_cap.abs();
    if !foot.d_ok {
        lps.cws.out.foot_max_acceleration = 0.0;
        return;
    }
    if !(task.mass_ok && cap.is_finite()) {
        lps.skip(slot);
        lps.cws.out.foot_max_acceleration = 0.0;
        return;
    }
    let (d, rp, jv) = (foot.d, foot.rp, &jac.jv);
    let foot_st = &ws.bodies[cap_model.foot];
    let cws = &mut *lps.cws;
    let ap =
        foot_st.acc + foot_st.alpha.cross(&rp) + foot_st.omega.cross(&foot_st.omega.cross(&rp));
    let mut y = [0.0; MAX_LEG];
    y[..nl].copy_from_slice(&cws.tau_own);
    cholesky_solve(&cws.chol, nl, &mut y[..nl]);
    let mut jy = Vector3::zeros();
    for k in 0..nl {
        jy += jv[k] * y[k];
    }
    // β = d · acc, so its range over the box bounds β (then capped).
    let (mut lo, mut hi) = (d.dot(&(ap - jy)), d.dot(&(ap - jy)));
    for i in 0..nm {
        let mut h = Vector3::zeros();
        for k in 0..nl {
            h += jv[k] * cws.g[i * nl + k];
        }
        cws.a[i * 3..i * 3 + 3].copy_from_slice(h.as_slice());
        cws.lower[i] = cws.f_min[i];
        cws.upper[i] = cws.f_max[i];
        cws.c[i] = 0.0;
        let (u, l) = (d.dot(&h) * cws.f_max[i], d.dot(&h) * cws.f_min[i]);
        hi += u.max(l);
        lo += u.min(l);
    }
    cws.a[nm * 3..nm * 3 + 3].copy_from_slice((-d).as_slice());
    let rhs = jy - ap;
    cws.b[..3].copy_from_slice(rhs.as_slice());
    let (lo, hi) = widen(lo, hi);
    cws.lower[nm] = lo.max(-cap);
    cws.upper[nm] = hi.min(cap).max(lo.max(-cap));
    cws.c[nm] = 1.0;
    let v = lps.run(slot, 3, nm + 1).unwrap_or(0.0);
    if v.abs() >= cap * (1.0 - 1e-9) {
        lps.cws.out.foot_singular = true;
    }
    lps.cws.out.foot_max_acceleration = v;
}

/// Largest normal force on the pad: the foot force F = N n + T in the exact Coulomb cone
/// |T| ≤ μ N, the conic hull of the generators g(θ) = n + μ (cos θ s + sin θ l):
/// F = Σ β_k g(θ_k), N = Σ β_k; R f = tau_own + Jᵀ F. Column generation
/// (`solver::generators`): the LP over the slots' generators, then the generator of largest
/// reduced cost `1 + w·n + μ |(w·s, w·l)|` (w = Σ y_k J_k) in a free slot, until none prices
/// above PAD_CG_TOL: N is then within that fraction of the cone's maximum. A step starts
/// from the last step's generators and basis (the regular octagon when cold), both saved
/// with the FMU state: from one step to the next the binding generators move little, and
/// the rounds are few.
pub(super) fn pad_force(
    lps: &mut Lps,
    task: &Task,
    ws: &Workspace,
    jac: &PointJacobian,
    pad: Option<PadContact>,
    settings: &CapacitySettings,
) {
    let (nl, nm) = (lps.nl, lps.nm);
    let (free, nf) = (task.free(), task.nf());
    lps.cws.out.pad_max_force = 0.0;
    let Some(PadContact {
        normal,
        friction: mu,
    }) = pad
    else {
        return;
    };
    let n = Vector3::from(normal);
    let cap = settings.foot_force_cap.abs();
    if !(n.norm() > 0.0 && cap.is_finite()) {
        return;
    }
    let jv = &jac.jv;
    let z = ws.bodies[0].rot.column(2).into_owned();
    let (sag, lat) = pad_tangents(&n, &z);
    let mu = mu.max(0.0);
    // The generator's column: −Jᵀ g(θ) on the free rows, through J's rows along n, s and l.
    let (mut jn, mut js, mut jl) = ([0.0; MAX_LEG], [0.0; MAX_LEG], [0.0; MAX_LEG]);
    for (kk, &k) in free.iter().enumerate() {
        (jn[kk], js[kk], jl[kk]) = (jv[k].dot(&n), jv[k].dot(&sag), jv[k].dot(&lat));
    }
    let generator = |lps: &mut Lps, j: usize, theta: f64| {
        let (c, s) = (mu * theta.cos(), mu * theta.sin());
        for kk in 0..nf {
            lps.cws.a[(nm + j) * nf + kk] = -(jn[kk] + c * js[kk] + s * jl[kk]);
        }
        lps.cws.pad_angles[j] = theta;
    };
    lps.fill_muscles(free, SLOTS);
    for (j, theta) in lps.cws.pad_angles.into_iter().enumerate() {
        generator(lps, j, theta);
        lps.cws.lower[nm + j] = 0.0;
        lps.cws.upper[nm + j] = cap;
        lps.cws.c[nm + j] = 1.0;
    }
    for (kk, &k) in free.iter().enumerate() {
        lps.cws.b[kk] = lps.cws.tau_own[k];
    }
    let slot = Slot::PadForce;
    let mut info = lps.solve(slot, nf, nm + SLOTS, 0);
    let mut iterations = info.iterations;
    for _ in 0..generators::MAX_ROUNDS {
        if info.status != Status::Solved {
            break;
        }
        let y = lps.cws.simplex.duals(nf);
        let w = |r: &[f64; MAX_LEG]| -> f64 { r[..nf].iter().zip(y).map(|(a, b)| a * b).sum() };
        let (theta, v) = generators::price(w(&js), w(&jl));
        if 1.0 + w(&jn) + mu * v <= PAD_CG_TOL {
            break;
        }
        let Some(j) = generators::free_slot(&lps.cws.bases[slot.index(nl)], &lps.cws.simplex.x, nm)
        else {
            break;
        };
        generator(lps, j, theta);
        info = lps.solve(slot, nf, nm + SLOTS, nm);
        iterations += info.iterations;
    }
    info.iterations = iterations;
    let v = lps.account(slot, info).unwrap_or(0.0);
    if v >= cap * (1.0 - 1e-9) {
        lps.cws.out.foot_singular = true;
    }
    lps.cws.out.pad_max_force = v;
}

/// The sagittal force polygon: the foot-force LP along every polygon direction.
pub(super) fn polygon(
    lps: &mut Lps,
    task: &Task,
    ws: &Workspace,
    jac: &PointJacobian,
    settings: &CapacitySettings,
) {
    let nm = lps.nm;
    let (free, nf) = (task.free(), task.nf());
    lps.cws.out.polygon.iter_mut().for_each(|v| *v = 0.0);
    if !settings.polygon {
        return;
    }
    let cap = settings.foot_force_cap.abs();
    let bx = cap.is_finite().then_some((-cap, cap));
    let rot = ws.bodies[0].rot;
    // One LP family: the muscle columns, their boxes and the rows' right-hand side are
    // filled once; each direction rewrites its scalar column only, and the kernel keeps the
    // muscle columns it copied for the first.
    lps.fill_muscles(free, 1);
    for (kk, &k) in free.iter().enumerate() {
        lps.cws.b[kk] = lps.cws.tau_own[k];
    }
    for k in 0..POLYGON_DIRECTIONS {
        let Some((lo, hi)) = bx else {
            lps.skip(Slot::Polygon(k));
            continue;
        };
        let d = polygon_direction(&rot, k);
        let cws = &mut *lps.cws;
        for (kk, &c) in free.iter().enumerate() {
            cws.a[nm * nf + kk] = -jac.jv[c].dot(&d);
        }
        cws.lower[nm] = lo;
        cws.upper[nm] = hi;
        cws.c[nm] = 1.0;
        let same = if k == 0 { 0 } else { nm };
        let v = lps.run_same(Slot::Polygon(k), nf, nm + 1, same);
        lps.cws.out.polygon[k] = v.unwrap_or(0.0);
    }
}
