//! Forward dynamics of the leg on a prescribed (possibly moving) pelvis through its mass
//! matrix: the cross-check of the articulated-body algorithm ([`Model::forward_dynamics`]),
//! which is faster for these 7 coordinates (docs/forward_dynamics.md), and the route that
//! gives `M` and `h` to whoever needs them.
//!
//! `M(q) qdd = tau - h(q, qd)`, solved by Cholesky (the composite-rigid-body route,
//! Featherstone 2008, ch. 6): `h` is the inverse dynamics ([`Model::inverse_dynamics`]) at
//! leg `qdd = 0` with the pelvis acceleration given, so it holds gravity, the velocity
//! products, the pelvis's inertial coupling and the foot load; `M` is the leg's mass matrix
//! from the body Jacobians ([`super::mass_matrix::mass_matrix`]). gait2392's knee translates
//! with knee_angle (SimmSpline functions), so its motion subspace depends on `q`; the
//! velocity-product term this brings (`S'(q) qd^2`) is in the kinematics' acceleration at
//! `qdd = 0`, so the RNEA bias carries it without a term of its own (as it does for the
//! articulated-body pass, which starts from the same kinematics).
//!
//! A locked coordinate gets no equation: its acceleration is 0 and its row and column of
//! `M` are replaced by the identity (the lock's reaction takes its generalized force). The
//! caller holds its value and speed ([`Model::hold_locked`]).
use super::mass_matrix::{cholesky, cholesky_solve, mass_matrix, MassMatrix};
use super::{ExternalLoad, Model, Workspace, MAX_LEG, PELVIS_DOF};

/// Why forward dynamics gave no accelerations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForwardError {
    /// The leg's mass matrix (free block), or a joint's articulated inertia, is not positive
    /// definite, or a state is not finite: the accelerations are NaN.
    MassMatrixNotPositiveDefinite,
}

/// Preallocated scratch of [`Model::forward_dynamics_by_mass_matrix`], one per instance.
#[derive(Clone, Debug)]
pub struct MassMatrixWorkspace {
    /// All coordinates' accelerations of the bias pass: the pelvis's, then 0 on the leg.
    qdd: Vec<f64>,
    /// Leg mass matrix, then its Cholesky factor (row-major `n_leg × n_leg`).
    pub mass: MassMatrix,
    /// `h`: the leg generalized forces at leg `qdd = 0` (N m).
    pub bias: [f64; MAX_LEG],
    /// Locked leg coordinates (bit `k` for leg coordinate `k`).
    locked: u64,
}

impl MassMatrixWorkspace {
    pub fn new(model: &Model) -> MassMatrixWorkspace {
        MassMatrixWorkspace {
            qdd: vec![0.0; model.n_coordinates()],
            mass: [0.0; MAX_LEG * MAX_LEG],
            bias: [0.0; MAX_LEG],
            locked: model.locked_mask() >> PELVIS_DOF,
        }
    }
}

impl Model {
    /// The accelerations of [`Model::forward_dynamics`] (same arguments) through the mass
    /// matrix; leaves `M`'s Cholesky factor and `h` in `fws`, and in `ws` the kinematics and
    /// inverse dynamics of leg `qdd = 0`. Allocates nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn forward_dynamics_by_mass_matrix(
        &self,
        ws: &mut Workspace,
        fws: &mut MassMatrixWorkspace,
        q: &[f64],
        qd: &[f64],
        pelvis_qdd: &[f64],
        tau: &[f64],
        load: &ExternalLoad,
        qdd_leg: &mut [f64],
    ) -> Result<(), ForwardError> {
        let nl = self.n_leg();
        self.kinematics_at_rest_leg(ws, &mut fws.qdd, q, qd, pelvis_qdd, tau, qdd_leg);
        self.inverse_dynamics(ws, load);
        mass_matrix(self, ws, &mut fws.mass);
        let locked = |k: usize| fws.locked >> k & 1 == 1;
        for k in 0..nl {
            fws.bias[k] = ws.tau[k];
            qdd_leg[k] = if locked(k) { 0.0 } else { tau[k] - ws.tau[k] };
            if locked(k) {
                for j in 0..nl {
                    fws.mass[k * nl + j] = 0.0;
                    fws.mass[j * nl + k] = 0.0;
                }
                fws.mass[k * nl + k] = 1.0;
            }
        }
        if !cholesky(&mut fws.mass, nl) || qdd_leg.iter().any(|a| !a.is_finite()) {
            qdd_leg.iter_mut().for_each(|a| *a = f64::NAN);
            return Err(ForwardError::MassMatrixNotPositiveDefinite);
        }
        cholesky_solve(&fws.mass, nl, qdd_leg);
        Ok(())
    }
}

impl Model {
    /// The kinematics both forward-dynamics routes start from: the pelvis accelerating as
    /// given, the leg coordinates at `qdd = 0` (what is left of their motion, the velocity
    /// terms and the knee's q-dependent translation, is then in the bodies' accelerations).
    /// `qdd` is the caller's scratch of every coordinate.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn kinematics_at_rest_leg(
        &self,
        ws: &mut Workspace,
        qdd: &mut [f64],
        q: &[f64],
        qd: &[f64],
        pelvis_qdd: &[f64],
        tau: &[f64],
        qdd_leg: &[f64],
    ) {
        let nl = self.n_leg();
        assert!(
            pelvis_qdd.len() == PELVIS_DOF && tau.len() == nl && qdd_leg.len() == nl,
            "forward dynamics: pelvis_qdd has 6 entries, tau and qdd_leg n_leg"
        );
        qdd[..PELVIS_DOF].copy_from_slice(pelvis_qdd);
        qdd[PELVIS_DOF..].iter_mut().for_each(|a| *a = 0.0);
        self.kinematics(ws, q, qd, qdd);
    }
}
