//! The leg's mass matrix beside the inverse dynamics ([`super::dynamics`]), and its Cholesky
//! solve: what the acceleration and foot capacities (`crate::capacity`) need beyond the
//! inverse dynamics. From the kinematics already in the model [`Workspace`] (after
//! `Model::evaluate`), on fixed-size arrays: nothing allocates.

// Loops index several parallel arrays at once; ranges read clearer here.
#![allow(clippy::needless_range_loop)]
use super::kinematics::point_jacobian;
use super::{Model, Workspace, MAX_LEG};
use nalgebra::{Matrix3, Vector3};

/// Leg mass matrix, row-major `n_leg × n_leg` in `[f64; MAX_LEG²]`.
pub type MassMatrix = [f64; MAX_LEG * MAX_LEG];

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Mass matrix of the leg coordinates with the pelvis held: `M_ab = Σ_bodies m J_vaᵀ J_vb +
/// J_waᵀ I J_wb` (centre-of-mass Jacobians). Equals the difference of two inverse-dynamics
/// calls with accelerations `e_a` and 0 (tested), at a fraction of the cost.
pub fn mass_matrix(model: &Model, ws: &Workspace, out: &mut MassMatrix) {
    let nl = model.n_leg();
    out.iter_mut().for_each(|v| *v = 0.0);
    let mut jv = [Vector3::zeros(); MAX_LEG];
    let mut jw = [Vector3::zeros(); MAX_LEG];
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let st = &ws.bodies[b];
        let c = st.pos + st.rot * v3(&body.mass_center);
        point_jacobian(model, ws, b, &c, &mut jv, &mut jw);
        let [ixx, iyy, izz, ixy, ixz, iyz] = body.inertia;
        let i_b = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let i_g = st.rot * i_b * st.rot.transpose();
        let mut iw = [Vector3::zeros(); MAX_LEG];
        for a in 0..nl {
            iw[a] = i_g * jw[a];
        }
        for a in 0..nl {
            for bb in a..nl {
                let v = body.mass * jv[a].dot(&jv[bb]) + jw[a].dot(&iw[bb]);
                out[a * nl + bb] += v;
                if bb != a {
                    out[bb * nl + a] += v;
                }
            }
        }
    }
}

/// In-place Cholesky factor (lower triangle) of the row-major `n × n` matrix; false if not
/// positive definite.
pub fn cholesky(a: &mut MassMatrix, n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = x` in place with the factor from [`cholesky`].
pub fn cholesky_solve(l: &MassMatrix, n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}
