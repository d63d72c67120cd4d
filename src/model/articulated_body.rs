//! Forward dynamics of the leg on a prescribed (possibly moving) pelvis by Featherstone's
//! articulated-body algorithm (Featherstone 1983; 2008, ch. 7): the leg accelerations that
//! the applied generalized forces, gravity, the pelvis motion and the external foot load
//! give. Measured faster than the mass matrix with its Cholesky factor for these 7
//! coordinates ([`Model::forward_dynamics_by_mass_matrix`], its cross-check;
//! docs/forward_dynamics.md).
//!
//! Everything is in ground, spatial vectors about the hip's joint centre (moment or angular
//! part first; a point on the leg, so lever arms stay short wherever the pelvis is). The kinematics at leg `qdd = 0` give each body's acceleration `a0`, which holds
//! every velocity-product term, the knee's q-dependent translation included; the unknown part
//! is `x_b = a_b - a0_b = x_parent + S_b qdd_b` (0 on the pelvis), and each body needs
//! `I_b x_b + f0_b`, `f0_b` its inverse-dynamics force at `qdd = 0`. That is the algorithm
//! with no velocity-product term of its own and `f0` as the bias force.
//!
//! A body whose joint follows a coordinate of another joint (the patella of Rajagopal et al.
//! 2016 on its CoordinateCouplerConstraint, the knee's coordinate in its transforms) breaks the
//! tree the recursion needs; such a leg takes the composite-rigid-body route instead, from the
//! same bias (`M = Σ Jᵀ I J`, `h = Σ Jᵀ p`, each body's spatial Jacobian gathering every joint
//! between it and the pelvis, Featherstone 2008, ch. 6).
//!
//! A locked coordinate gets no equation: its column is left out of its joint's motion
//! subspace and its acceleration is 0 (the lock's reaction takes its generalized force). The
//! caller holds its value and speed ([`Model::hold_locked`]).
// Loops index several per-joint arrays at once; ranges read clearer here.
#![allow(clippy::needless_range_loop)]
use super::dynamics::BodyWrench;
use super::kinematics::v3;
use super::mass_matrix::{cholesky, cholesky_solve};
use super::{ExternalLoad, ForwardError, Model, Workspace, MAX_LEG, PELVIS_DOF};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Most coordinates one joint may have.
const J: usize = 6;

/// Preallocated scratch of [`Model::forward_dynamics`], one per instance.
#[derive(Clone, Debug)]
pub struct ForwardWorkspace {
    qdd: Vec<f64>,
    ia: Vec<Matrix6<f64>>,
    pa: Vec<Vector6<f64>>,
    x: Vec<Vector6<f64>>,
    /// Per body: its joint's free leg coordinates, their columns S and U = I^A S, D^-1 and
    /// `u = tau - S^T p^A`.
    n: Vec<usize>,
    coord: Vec<[usize; J]>,
    s: Vec<[Vector6<f64>; J]>,
    u: Vec<[Vector6<f64>; J]>,
    dinv: Vec<[[f64; J]; J]>,
    rhs: Vec<[f64; J]>,
    locked: u64,
    /// The point the spatial vectors are taken about (ground).
    origin: Vector3<f64>,
    /// Some joint follows another joint's coordinate: the composite-rigid-body route.
    coupled: bool,
}

impl ForwardWorkspace {
    pub fn new(model: &Model) -> ForwardWorkspace {
        let nb = model.bodies.len();
        ForwardWorkspace {
            qdd: vec![0.0; model.n_coordinates()],
            ia: vec![Matrix6::zeros(); nb],
            pa: vec![Vector6::zeros(); nb],
            x: vec![Vector6::zeros(); nb],
            n: vec![0; nb],
            coord: vec![[0; J]; nb],
            s: vec![[Vector6::zeros(); J]; nb],
            u: vec![[Vector6::zeros(); J]; nb],
            dinv: vec![[[0.0; J]; J]; nb],
            rhs: vec![[0.0; J]; nb],
            locked: model.locked_mask(),
            origin: Vector3::zeros(),
            coupled: model.has_coupled_joint(),
        }
    }
}

fn cross(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0)
}

/// Inverse of the symmetric positive definite `n × n` matrix `d` by Gauss-Jordan; false if
/// a pivot is not positive.
fn invert(d: &mut [[f64; J]; J], n: usize, inv: &mut [[f64; J]; J]) -> bool {
    *inv = [[0.0; J]; J];
    (0..n).for_each(|i| inv[i][i] = 1.0);
    for i in 0..n {
        let p = d[i][i];
        if p.is_nan() || p <= 0.0 {
            return false;
        }
        for j in 0..n {
            d[i][j] /= p;
            inv[i][j] /= p;
        }
        for r in (0..n).filter(|&r| r != i) {
            let f = d[r][i];
            for j in 0..n {
                d[r][j] -= f * d[i][j];
                inv[r][j] -= f * inv[i][j];
            }
        }
    }
    true
}

impl Model {
    /// Leg accelerations `qdd_leg` (rad/s^2, `n_leg()` long) at coordinates `q` and speeds `qd`
    /// (all coordinates, the model's order), the pelvis accelerating at `pelvis_qdd` (its six
    /// coordinates), the leg coordinates driven by the generalized forces `tau` (N m, `n_leg()`
    /// long: muscles, actuators, anything but gravity and `load`) and the foot loaded by `load`.
    ///
    /// Leaves in `ws` the kinematics of leg `qdd = 0` (run [`Model::evaluate`] with the result
    /// for inverse dynamics or reactions at this state). Allocates nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn forward_dynamics(
        &self,
        ws: &mut Workspace,
        aws: &mut ForwardWorkspace,
        q: &[f64],
        qd: &[f64],
        pelvis_qdd: &[f64],
        tau: &[f64],
        load: &ExternalLoad,
        qdd_leg: &mut [f64],
    ) -> Result<(), ForwardError> {
        self.kinematics_at_rest_leg(ws, &mut aws.qdd, q, qd, pelvis_qdd, tau, qdd_leg);
        self.forward_dynamics_after_kinematics(ws, aws, tau, load, qdd_leg)
    }

    /// [`Model::forward_dynamics`] with the kinematics of leg `qdd = 0` already in `ws`
    /// ([`Model::kinematics`] with the pelvis's accelerations and 0 on the leg): for a caller
    /// that needs them first (the muscle paths whose forces make `tau`), so that they are
    /// computed once.
    pub fn forward_dynamics_after_kinematics(
        &self,
        ws: &Workspace,
        aws: &mut ForwardWorkspace,
        tau: &[f64],
        load: &ExternalLoad,
        qdd_leg: &mut [f64],
    ) -> Result<(), ForwardError> {
        self.articulated_bias(ws, aws, load);
        if aws.coupled {
            return self.composite_forward(ws, aws, tau, qdd_leg);
        }
        let nb = self.bodies.len();
        // Leaves to root: articulated inertias and bias forces.
        for b in (1..nb).rev() {
            let js = &ws.joints[b];
            let mut n = 0;
            for k in 0..js.n {
                let c = js.coord[k];
                if c < PELVIS_DOF || aws.locked >> c & 1 == 1 {
                    continue;
                }
                let v = js.v[k] - js.w[k].cross(&(js.origin - aws.origin));
                aws.s[b][n] = Vector6::new(js.w[k].x, js.w[k].y, js.w[k].z, v.x, v.y, v.z);
                aws.coord[b][n] = c - PELVIS_DOF;
                n += 1;
            }
            aws.n[b] = n;
            let (ia, pa) = (aws.ia[b], aws.pa[b]);
            let mut d = [[0.0; J]; J];
            for i in 0..n {
                aws.u[b][i] = ia * aws.s[b][i];
                aws.rhs[b][i] = tau[aws.coord[b][i]] - aws.s[b][i].dot(&pa);
            }
            for i in 0..n {
                for j in 0..n {
                    d[i][j] = aws.s[b][i].dot(&aws.u[b][j]);
                }
            }
            if !invert(&mut d, n, &mut aws.dinv[b]) {
                qdd_leg.iter_mut().for_each(|a| *a = f64::NAN);
                return Err(ForwardError::MassMatrixNotPositiveDefinite);
            }
            let Some(p) = self.joints[b].parent.filter(|&p| p > 0) else {
                continue;
            };
            let (mut ia_p, mut pa_p) = (ia, pa);
            for i in 0..n {
                for j in 0..n {
                    let dij = aws.dinv[b][i][j];
                    ia_p -= dij * aws.u[b][i] * aws.u[b][j].transpose();
                    pa_p += dij * aws.rhs[b][j] * aws.u[b][i];
                }
            }
            aws.ia[p] += ia_p;
            aws.pa[p] += pa_p;
        }
        // Root to leaves: accelerations.
        for b in 1..nb {
            let xp = match self.joints[b].parent {
                Some(p) if p > 0 => aws.x[p],
                _ => Vector6::zeros(),
            };
            let mut x = xp;
            let n = aws.n[b];
            for i in 0..n {
                let a: f64 = (0..n)
                    .map(|j| aws.dinv[b][i][j] * (aws.rhs[b][j] - aws.u[b][j].dot(&xp)))
                    .sum();
                qdd_leg[aws.coord[b][i]] = a;
                x += a * aws.s[b][i];
            }
            aws.x[b] = x;
        }
        for (k, a) in qdd_leg.iter_mut().enumerate() {
            if aws.locked >> (PELVIS_DOF + k) & 1 == 1 {
                *a = 0.0;
            }
        }
        if qdd_leg.iter().any(|a| !a.is_finite()) {
            return Err(ForwardError::MassMatrixNotPositiveDefinite);
        }
        Ok(())
    }

    /// The accelerations from the leg's mass matrix and bias, both from the spatial inertias
    /// and bias forces [`Model::articulated_bias`] left in `aws`: for a leg with a coupled
    /// joint. Locked coordinates as in the mass-matrix route.
    fn composite_forward(
        &self,
        ws: &Workspace,
        aws: &mut ForwardWorkspace,
        tau: &[f64],
        qdd_leg: &mut [f64],
    ) -> Result<(), ForwardError> {
        let nl = self.n_leg();
        let mut m = [0.0; MAX_LEG * MAX_LEG];
        let mut h = [0.0; MAX_LEG];
        for b in 1..self.bodies.len() {
            let mut jac = [Vector6::zeros(); MAX_LEG];
            let mut j = Some(b);
            while let Some(ji) = j.filter(|&ji| ji > 0) {
                let js = &ws.joints[ji];
                for k in 0..js.n {
                    let c = js.coord[k];
                    if c < PELVIS_DOF {
                        continue;
                    }
                    let w = js.w[k];
                    let v = js.v[k] - w.cross(&(js.origin - aws.origin));
                    jac[c - PELVIS_DOF] += Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z);
                }
                j = self.joints[ji].parent;
            }
            for a in 0..nl {
                h[a] += jac[a].dot(&aws.pa[b]);
                let ij = aws.ia[b] * jac[a];
                for c in 0..nl {
                    m[c * nl + a] += jac[c].dot(&ij);
                }
            }
        }
        for k in 0..nl {
            if aws.locked >> (PELVIS_DOF + k) & 1 == 1 {
                for j in 0..nl {
                    m[k * nl + j] = 0.0;
                    m[j * nl + k] = 0.0;
                }
                m[k * nl + k] = 1.0;
                qdd_leg[k] = 0.0;
            } else {
                qdd_leg[k] = tau[k] - h[k];
            }
        }
        if !cholesky(&mut m, nl) || qdd_leg.iter().any(|a| !a.is_finite()) {
            qdd_leg.iter_mut().for_each(|a| *a = f64::NAN);
            return Err(ForwardError::MassMatrixNotPositiveDefinite);
        }
        cholesky_solve(&m, nl, qdd_leg);
        Ok(())
    }

    /// Each body's spatial inertia about the ground origin, and its inverse-dynamics force
    /// at leg `qdd = 0` (gravity and the foot load included), into `aws.ia`, `aws.pa`.
    fn articulated_bias(&self, ws: &Workspace, aws: &mut ForwardWorkspace, load: &ExternalLoad) {
        let g = v3(&self.gravity);
        let nb = self.bodies.len();
        aws.origin = if nb > 1 {
            ws.joints[1].origin
        } else {
            Vector3::zeros()
        };
        for b in 1..nb {
            let BodyWrench { c, i_g, f, n } = self.body_wrench(ws, b, &g, load);
            let m = self.bodies[b].mass;
            let c = c - aws.origin;
            let cx = cross(&c);
            let ia = &mut aws.ia[b];
            ia.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(i_g - m * cx * cx));
            ia.fixed_view_mut::<3, 3>(0, 3).copy_from(&(m * cx));
            ia.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-m * cx));
            ia.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(m * Matrix3::identity()));
            let mo = n + c.cross(&f);
            aws.pa[b] = Vector6::new(mo.x, mo.y, mo.z, f.x, f.y, f.z);
        }
    }
}
