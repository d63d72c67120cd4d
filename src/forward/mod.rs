//! The muscle-driven leg as an ODE (issue 32, point 3's building block): its state, the
//! inputs held over a communication step, and the state derivative that
//! [`crate::solver::DormandPrince`] integrates. No FMI here.
//!
//! A module of its own, above [`crate::model`] (skeleton, paths, the articulated-body
//! algorithm) and [`crate::muscle`] (Thelen 2003 states), which know nothing of each other,
//! and below [`crate::leg`] (the FMU's step pipeline), which will drive it.
//!
//! State `x = (q_leg, qd_leg, a, l_ce)`: the leg coordinates and speeds (model order), each
//! muscle's activation, and with a compliant tendon each fiber length ([`StateLayout`]).
//! Derivative `(qd_leg, qdd_leg, da/dt, dl_ce/dt)`: the accelerations by
//! [`Model::forward_dynamics_after_kinematics`] under the muscles' generalized forces
//! `tau_c = Σ_i r_ic F_i` (tendon force times moment arm `r = -dL/dq`, the sign of the
//! inverse dynamics and static optimisation: `ID(q, qd, qdd) = Σ r F`; summed from the
//! muscles' pulls on the bodies, [`Model::muscle_generalized_forces`], without forming the
//! moment arms), the activation rates
//! and fiber velocities of [`crate::muscle::derivatives`]. A rigid tendon's force is the
//! rigid-tendon Thelen force at the path's length and speed, `a F_active(1) + F_passive`
//! ([`Thelen::rigid_max_active_force`], as the static optimisation's, plus the passive fiber
//! force the compliant equilibrium also carries). Locked coordinates are held at their
//! default value, still. Fatigue scales the active force (`Inputs::active_scale`, as it
//! scales the static optimisation's active bounds), and an optional coordinate-limit force
//! ([`LimitForce`], OpenSim's law) adds to the generalized forces.
mod derivative;
mod limit;

pub use derivative::{initial_state, state_derivative, update_activation_rates, LegOde};
pub use limit::LimitForce;

use crate::model::{ExternalLoad, ForwardWorkspace, Model, Workspace, PELVIS_DOF};
use crate::muscle::{TendonModel, Thelen};
use std::ops::Range;

/// Where each part of the state lies in `x`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateLayout {
    pub n_leg: usize,
    pub n_muscles: usize,
    pub tendon: TendonModel,
}

impl StateLayout {
    pub fn new(model: &Model, tendon: TendonModel) -> StateLayout {
        StateLayout {
            n_leg: model.n_leg(),
            n_muscles: model.muscles.len(),
            tendon,
        }
    }
    pub fn q(&self) -> Range<usize> {
        0..self.n_leg
    }
    pub fn qd(&self) -> Range<usize> {
        self.n_leg..2 * self.n_leg
    }
    pub fn activation(&self) -> Range<usize> {
        2 * self.n_leg..2 * self.n_leg + self.n_muscles
    }
    /// Empty with a rigid tendon.
    pub fn fiber(&self) -> Range<usize> {
        let s = 2 * self.n_leg + self.n_muscles;
        match self.tendon {
            TendonModel::Rigid => s..s,
            TendonModel::Compliant => s..s + self.n_muscles,
        }
    }
    pub fn len(&self) -> usize {
        self.fiber().end
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The pelvis's motion over a step: at `t0` its six coordinates, speeds and accelerations,
/// the acceleration held (`q(t) = q0 + qd0 (t - t0) + qdd (t - t0)^2 / 2`). All zero:
/// the pelvis fixed at the origin pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PelvisMotion {
    pub t0: f64,
    pub q: [f64; PELVIS_DOF],
    pub qd: [f64; PELVIS_DOF],
    pub qdd: [f64; PELVIS_DOF],
}

impl PelvisMotion {
    /// Held still at `q`.
    pub fn fixed(q: [f64; PELVIS_DOF]) -> PelvisMotion {
        PelvisMotion {
            q,
            ..PelvisMotion::default()
        }
    }

    /// Coordinates and speeds at `t` into the first six entries of `q`, `qd`, `qdd`.
    pub fn at(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let s = t - self.t0;
        for k in 0..PELVIS_DOF {
            q[k] = self.q[k] + s * self.qd[k] + 0.5 * s * s * self.qdd[k];
            qd[k] = self.qd[k] + s * self.qdd[k];
            qdd[k] = self.qdd[k];
        }
    }
}

/// What the leg is driven by over a step, held: the excitations (model order), the pelvis
/// motion, the foot load (force at a point fixed in ground, free torque), and per muscle the
/// scale of its active force (what fatigue leaves of it: 1 fresh).
#[derive(Clone, Debug, PartialEq)]
pub struct Inputs {
    pub excitation: Vec<f64>,
    pub pelvis: PelvisMotion,
    pub load: ExternalLoad,
    pub active_scale: Vec<f64>,
}

impl Inputs {
    /// Every excitation `u`, the pelvis fixed at `pelvis`, no foot load.
    pub fn constant(model: &Model, u: f64, pelvis: [f64; PELVIS_DOF]) -> Inputs {
        Inputs {
            excitation: vec![u; model.muscles.len()],
            pelvis: PelvisMotion::fixed(pelvis),
            load: ExternalLoad::default(),
            active_scale: vec![1.0; model.muscles.len()],
        }
    }
}

/// The immutable part: the model, its muscles, the tendon choice and the coordinate-limit
/// force.
#[derive(Clone, Copy, Debug)]
pub struct MuscleDriven<'a> {
    pub model: &'a Model,
    pub muscles: &'a [Thelen],
    pub tendon: TendonModel,
    pub limit: LimitForce,
}

impl<'a> MuscleDriven<'a> {
    /// No coordinate-limit force.
    pub fn new(model: &'a Model, muscles: &'a [Thelen], tendon: TendonModel) -> MuscleDriven<'a> {
        MuscleDriven {
            model,
            muscles,
            tendon,
            limit: LimitForce::default(),
        }
    }

    pub fn layout(&self) -> StateLayout {
        StateLayout::new(self.model, self.tendon)
    }
}

/// Preallocated scratch of [`state_derivative`], one per instance; after a call it holds
/// that state's kinematics, muscle lengths and speeds (`ws.length`, `ws.speed`), forces and
/// accelerations. Not the moment arms nor the joint-reaction pulls: the derivative sums
/// `Σ r F` without forming them ([`Model::muscle_generalized_forces`]); whoever needs them
/// at that state calls [`Model::muscle_geometry`]`(&mut fws.ws, &fws.q, &fws.qd)` after it
/// (the kinematics are in place).
#[derive(Clone, Debug)]
pub struct ForwardLegWorkspace {
    pub ws: Workspace,
    pub aws: ForwardWorkspace,
    /// All coordinates (pelvis and leg): values, speeds, accelerations (leg 0 during the
    /// kinematics; the result after).
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// Generalized forces on the leg coordinates, the muscles' and the limit forces' (N m).
    pub tau: Vec<f64>,
    /// Of which the coordinate-limit forces (N m).
    pub limit_tau: Vec<f64>,
    /// Tendon force per muscle (N).
    pub force: Vec<f64>,
    pub(crate) qdd_leg: Vec<f64>,
}

impl ForwardLegWorkspace {
    pub fn new(model: &Model) -> ForwardLegWorkspace {
        let (nc, nl, nm) = (model.n_coordinates(), model.n_leg(), model.muscles.len());
        ForwardLegWorkspace {
            ws: Workspace::new(model),
            aws: ForwardWorkspace::new(model),
            q: vec![0.0; nc],
            qd: vec![0.0; nc],
            qdd: vec![0.0; nc],
            tau: vec![0.0; nl],
            limit_tau: vec![0.0; nl],
            force: vec![0.0; nm],
            qdd_leg: vec![0.0; nl],
        }
    }
}
