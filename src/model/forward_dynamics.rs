//! Forward dynamics of the leg on a prescribed (possibly moving) pelvis: the leg
//! accelerations that the applied generalized forces, gravity, the pelvis motion and the
//! external foot load give.
//!
//! `M(q) qdd = tau - h(q, qd)`, solved by Cholesky (the composite-rigid-body route,
//! Featherstone 2008, ch. 6): `h` is the inverse dynamics ([`Model::inverse_dynamics`]) at
//! leg `qdd = 0` with the pelvis acceleration given, so it holds gravity, the velocity
//! products, the pelvis's inertial coupling and the foot load; `M` is the leg's mass matrix
//! from the body Jacobians (`capacity::dynamics::mass_matrix`). gait2392's knee translates
//! with knee_angle (SimmSpline functions), so its motion subspace depends on `q`; the
//! velocity-product term this brings (`S'(q) qd^2`) is in the kinematics' acceleration at
//! `qdd = 0`, so the RNEA bias carries it without a term of its own, where an
//! articulated-body pass would need it derived per joint. For 7 coordinates the mass matrix
//! and its factor are a small part of one evaluation (docs/forward_dynamics.md measures it);
//! Featherstone (2008, sec. 10.3) puts the crossing with the articulated-body algorithm near
//! 9 bodies for unbranched chains.
//!
//! A locked coordinate gets no equation: its acceleration is 0 and its row and column of
//! `M` are replaced by the identity (the lock's reaction takes its generalized force). The
//! caller holds its value and speed ([`Model::hold_locked`]).
use super::{ExternalLoad, Model, Workspace, MAX_LEG, PELVIS_DOF};
use crate::capacity::dynamics::{cholesky, cholesky_solve, mass_matrix, MassMatrix};

/// Why [`Model::forward_dynamics`] gave no accelerations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForwardError {
    /// The leg's mass matrix (free block) is not positive definite, or a state is not
    /// finite: the accelerations are left as NaN.
    MassMatrixNotPositiveDefinite,
}

/// Preallocated scratch of [`Model::forward_dynamics`], one per instance.
#[derive(Clone, Debug)]
pub struct ForwardWorkspace {
    /// All coordinates' accelerations of the bias pass: the pelvis's, then 0 on the leg.
    qdd: Vec<f64>,
    /// Leg mass matrix, then its Cholesky factor (row-major `n_leg × n_leg`).
    pub mass: MassMatrix,
    /// `h`: the leg generalized forces at leg `qdd = 0` (N m).
    pub bias: [f64; MAX_LEG],
    /// Locked leg coordinates (bit `k` for leg coordinate `k`).
    locked: u64,
}

impl ForwardWorkspace {
    pub fn new(model: &Model) -> ForwardWorkspace {
        ForwardWorkspace {
            qdd: vec![0.0; model.n_coordinates()],
            mass: [0.0; MAX_LEG * MAX_LEG],
            bias: [0.0; MAX_LEG],
            locked: model.locked_mask() >> PELVIS_DOF,
        }
    }
}

impl Model {
    /// Leg accelerations `qdd_leg` (rad/s^2, `n_leg()` long) at coordinates `q` and speeds `qd`
    /// (all coordinates, the model's order), the pelvis accelerating at `pelvis_qdd` (its six
    /// coordinates), the leg coordinates driven by the generalized forces `tau` (N m, `n_leg()`
    /// long: muscles, actuators, anything but gravity and `load`) and the foot loaded by `load`.
    ///
    /// Leaves in `ws` the kinematics and inverse dynamics of leg `qdd = 0` (run
    /// [`Model::evaluate`] with the result for reactions at this state). Allocates nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn forward_dynamics(
        &self,
        ws: &mut Workspace,
        fws: &mut ForwardWorkspace,
        q: &[f64],
        qd: &[f64],
        pelvis_qdd: &[f64],
        tau: &[f64],
        load: &ExternalLoad,
        qdd_leg: &mut [f64],
    ) -> Result<(), ForwardError> {
        let nl = self.n_leg();
        assert!(
            pelvis_qdd.len() == PELVIS_DOF && tau.len() == nl && qdd_leg.len() == nl,
            "forward_dynamics: pelvis_qdd has 6 entries, tau and qdd_leg n_leg"
        );
        fws.qdd[..PELVIS_DOF].copy_from_slice(pelvis_qdd);
        fws.qdd[PELVIS_DOF..].iter_mut().for_each(|a| *a = 0.0);
        self.kinematics(ws, q, qd, &fws.qdd);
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
