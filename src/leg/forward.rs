//! The forward mode of a step (`Dynamics::Forward`): the leg moves under its muscles. The
//! state (leg q, qd, activations, fibers: [`crate::forward`]) lives in [`Memory`]; an
//! evaluation reads the posture, speeds and accelerations from it (instead of the inputs) and
//! the muscle forces from its tendon forces (instead of the static optimisation); a commit
//! integrates it over the step (Dormand-Prince, error-controlled) under the inputs held.

use serde::{Deserialize, Serialize};

use super::{Inputs, Leg, Memory, Outputs, Params};
use crate::analysis::TendonMode;
use crate::forward::{
    initial_state, state_derivative, ForwardLegWorkspace, Inputs as Drive, LegOde, LimitForce,
    MuscleDriven, StateLayout,
};
use crate::model::{Model, PELVIS_DOF};
use crate::muscle::{TendonModel, Thelen};
use crate::solver::{DormandPrince, OdeSettings, OdeStatus};

/// Whether the motion is given or simulated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Dynamics {
    /// 0: the motion is the inputs' (or the foot contact's); muscle forces by static
    /// optimisation.
    #[default]
    Inverse = 0,
    /// 1: the leg moves under its muscles' excitations, gravity and the foot load; the
    /// pelvis follows the inputs.
    Forward = 1,
}

crate::choices::integer_choices!(Dynamics, "dynamics", "0 (inverse) or 1 (forward)", {
    0 => Inverse,
    1 => Forward,
});

/// The forward mode's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForwardParams {
    /// The integrator's relative and absolute tolerance per step.
    pub tolerance: f64,
    pub limit: LimitForce,
}

/// OpenSim's Manager accuracy in the comparison of issue 32 (`myofmu_facts`).
pub const DEFAULT_TOLERANCE: f64 = myofmu_facts::FORWARD_TOLERANCE;

impl Default for ForwardParams {
    fn default() -> Self {
        ForwardParams {
            tolerance: DEFAULT_TOLERANCE,
            limit: LimitForce::default(),
        }
    }
}

/// The simulated state a committed step leaves (part of [`Memory`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForwardMemory {
    /// `x = (q_leg, qd_leg, a, l_ce)`, sized for a compliant tendon (a rigid one leaves the
    /// fibers unused).
    pub x: Vec<f64>,
    /// The integrator's step for the next step (s; 0 none yet), so a restored state steps
    /// as the original did.
    pub next_step: f64,
    /// A step was committed: `x` is the simulation's. Until then every evaluation starts it
    /// afresh from the inputs (q, qd, excitations), so that what the master sets up to the
    /// first step is the initial state.
    pub started: bool,
}

impl ForwardMemory {
    pub fn new(model: &Model) -> ForwardMemory {
        ForwardMemory {
            x: vec![0.0; StateLayout::new(model, TendonModel::Compliant).len()],
            next_step: 0.0,
            started: false,
        }
    }
}

/// The forward mode's per-instance part of a [`Leg`]: its muscles (strength applied), the
/// derivative's workspace, one integrator per tendon model, the step's drive.
pub(super) struct ForwardPart {
    muscles: Vec<Thelen>,
    base: Vec<Thelen>,
    fws: ForwardLegWorkspace,
    rigid: DormandPrince,
    compliant: DormandPrince,
    drive: Drive,
    dx: Vec<f64>,
    /// The state, time and drive `dx` was evaluated at (by the evaluation of an instant), so
    /// that the step from that instant starts from it rather than evaluating it again.
    dx_x: Vec<f64>,
    dx_time: f64,
    dx_drive: Drive,
    dx_valid: bool,
}

fn integrator(model: &Model, tendon: TendonModel, tol: f64) -> DormandPrince {
    let n = StateLayout::new(model, tendon).len();
    let s = OdeSettings {
        rtol: tol,
        atol: tol,
        ..OdeSettings::default()
    };
    DormandPrince::new(n, s).expect("the tolerance parameter's range is valid")
}

fn tendon_model(p: &Params) -> TendonModel {
    match p.so.tendon {
        TendonMode::Rigid => TendonModel::Rigid,
        TendonMode::Compliant => TendonModel::Compliant,
    }
}

impl ForwardPart {
    pub(super) fn new(model: &Model) -> ForwardPart {
        let base = model.thelen_models().to_vec();
        let pelvis = std::array::from_fn(|k| model.coordinates[k].default_value);
        ForwardPart {
            muscles: base.clone(),
            base,
            fws: ForwardLegWorkspace::new(model),
            rigid: integrator(model, TendonModel::Rigid, DEFAULT_TOLERANCE),
            compliant: integrator(model, TendonModel::Compliant, DEFAULT_TOLERANCE),
            drive: Drive::constant(model, 0.01, pelvis),
            dx: vec![0.0; StateLayout::new(model, TendonModel::Compliant).len()],
            dx_x: vec![0.0; StateLayout::new(model, TendonModel::Compliant).len()],
            dx_time: f64::NAN,
            dx_drive: Drive::constant(model, 0.01, pelvis),
            dx_valid: false,
        }
    }

    /// The parameters of a run: the strengths scale each muscle's maximum isometric force;
    /// a new tolerance builds the integrators again (allocates: not on the stepping path).
    pub(super) fn configure(&mut self, model: &Model, params: &Params, strength: &[f64]) {
        self.dx_valid = false;
        for ((m, b), k) in self.muscles.iter_mut().zip(&self.base).zip(strength) {
            m.max_isometric_force = b.max_isometric_force * k;
        }
        let tol = params.forward.tolerance;
        if self.rigid.settings().rtol != tol {
            self.rigid = integrator(model, TendonModel::Rigid, tol);
            self.compliant = integrator(model, TendonModel::Compliant, tol);
        }
    }
}

fn driven<'a>(model: &'a Model, muscles: &'a [Thelen], params: &Params) -> MuscleDriven<'a> {
    MuscleDriven {
        model,
        muscles,
        tendon: tendon_model(params),
        limit: params.forward.limit,
    }
}

impl Leg {
    /// The drive of the step starting at `time`: the excitations, the pelvis from the inputs
    /// (its acceleration held), the foot load, what fatigue leaves of each active force.
    fn forward_drive(&mut self, time: f64, inputs: &Inputs, fatigue: &[f64]) {
        let d = &mut self.fwd.drive;
        // Below its minimum activation an excitation acts as it (OpenSim's Thelen2003Muscle
        // clamps the activation, not the excitation: an activation would decay below it).
        for ((e, u), m) in d
            .excitation
            .iter_mut()
            .zip(&inputs.excitation)
            .zip(&self.fwd.muscles)
        {
            *e = u.clamp(m.minimum_activation, 1.0);
        }
        d.pelvis.t0 = time;
        d.pelvis.q.copy_from_slice(&inputs.q[..PELVIS_DOF]);
        d.pelvis.qd.copy_from_slice(&inputs.qd[..PELVIS_DOF]);
        d.pelvis.qdd.copy_from_slice(&inputs.qdd[..PELVIS_DOF]);
        d.load = inputs.load;
        d.active_scale.copy_from_slice(fatigue);
    }

    /// The posture of a forward evaluation at `time`: the state (started afresh from the
    /// inputs before the first step), its derivative under the inputs, into `self.q`, `qd`,
    /// `qdd` and the leg outputs. The state's tendon forces are left in the forward
    /// workspace for [`Leg::forward_muscles`].
    pub(super) fn forward_motion(
        &mut self,
        time: f64,
        inputs: &Inputs,
        params: &Params,
        memory: &mut Memory,
        out: &mut Outputs,
    ) {
        self.fatigue.capacity_into(&mut out.fatigue);
        self.forward_drive(time, inputs, &out.fatigue);
        let sys = driven(&self.model, &self.fwd.muscles, params);
        let n = sys.layout().len();
        let fm = &mut memory.forward;
        if !fm.started {
            let nl = self.model.n_leg();
            let (q, qd) = (&inputs.q[PELVIS_DOF..], &inputs.qd[PELVIS_DOF..]);
            initial_state(
                &sys,
                &mut self.fwd.fws,
                &self.fwd.drive,
                time,
                &q[..nl],
                &qd[..nl],
                &mut fm.x[..n],
            );
        }
        // An error leaves non-finite accelerations, which the caller's check of the outputs
        // names.
        let ok = state_derivative(
            &sys,
            &mut self.fwd.fws,
            &self.fwd.drive,
            time,
            &fm.x[..n],
            &mut self.fwd.dx[..n],
        )
        .is_ok();
        let fp = &mut self.fwd;
        fp.dx_valid = ok;
        fp.dx_time = time;
        fp.dx_x[..n].copy_from_slice(&fm.x[..n]);
        // Field by field: a derived clone_from allocates.
        let (to, from) = (&mut fp.dx_drive, &fp.drive);
        to.excitation.copy_from_slice(&from.excitation);
        to.active_scale.copy_from_slice(&from.active_scale);
        to.pelvis = from.pelvis;
        to.load = from.load;
        let f = &self.fwd.fws;
        self.q.copy_from_slice(&f.q);
        self.qd.copy_from_slice(&f.qd);
        self.qdd.copy_from_slice(&f.qdd);
        out.leg_q.copy_from_slice(&self.q[PELVIS_DOF..]);
        out.leg_qd.copy_from_slice(&self.qd[PELVIS_DOF..]);
        out.leg_qdd.copy_from_slice(&self.qdd[PELVIS_DOF..]);
        out.locked_overridden = 0;
        out.contact_position_error = 0.0;
        out.contact_pitch_error = 0.0;
        out.out_of_reach = false;
    }

    /// The muscles of a forward evaluation (after the model's geometry and inverse dynamics at
    /// the state): the state's tendon forces, activations and fibers; the force bounds the
    /// capacity LPs take; the joint reactions under those forces; the limit forces as the
    /// reserves (what the muscles do not give).
    pub(super) fn forward_muscles(&mut self, params: &Params, memory: &Memory, out: &mut Outputs) {
        self.so
            .bounds(&self.ws, &params.so, &self.strength_eff, Some(&out.fatigue));
        let lay = StateLayout::new(&self.model, tendon_model(params));
        let f = &self.fwd.fws;
        let x = &memory.forward.x;
        out.force.copy_from_slice(&f.force);
        out.activation.copy_from_slice(&x[lay.activation()]);
        match lay.tendon {
            TendonModel::Compliant => out.fiber_length.copy_from_slice(&x[lay.fiber()]),
            TendonModel::Rigid => {
                for (i, th) in self.fwd.muscles.iter().enumerate() {
                    out.fiber_length[i] = th.rigid_fiber(self.ws.length[i], 0.0).length;
                }
            }
        }
        out.fmax.copy_from_slice(&self.so.fmax);
        out.reserve.copy_from_slice(&f.limit_tau);
        out.feasible = true;
        self.model.joint_reactions(&mut self.ws, &f.force);
        out.seat_force = 0.0;
        out.seat_force_vector = [0.0; 3];
        self.contacts.support = [0.0; crate::model::MAX_LEG];
        for j in 1..self.model.joints.len() {
            for k in 0..3 {
                out.reaction_force[3 * (j - 1) + k] = self.ws.reaction_force[j][k];
                out.reaction_moment[3 * (j - 1) + k] = self.ws.reaction_moment[j][k];
            }
        }
    }

    /// Integrates the state over `[time, time + h]` under the inputs held (the drive of the
    /// evaluation at `time`), from the step the integrator last chose.
    pub(super) fn forward_step(
        &mut self,
        time: f64,
        h: f64,
        inputs: &Inputs,
        params: &Params,
        out: &Outputs,
        memory: &mut Memory,
    ) -> OdeStatus {
        self.forward_drive(time, inputs, &out.fatigue);
        let fp = &mut self.fwd;
        let sys = driven(&self.model, &fp.muscles, params);
        let n = sys.layout().len();
        let ode = match sys.tendon {
            TendonModel::Rigid => &mut fp.rigid,
            TendonModel::Compliant => &mut fp.compliant,
        };
        let fm = &mut memory.forward;
        ode.set_next_step(fm.next_step);
        let mut f = LegOde {
            sys,
            fws: &mut fp.fws,
            inputs: &fp.drive,
            evaluations: 0,
        };
        // The evaluation of this instant left f(time, x) under this drive: start from it
        // (bit-identical to evaluating it again, one evaluation fewer a step).
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
        let status = if fp.dx_valid
            && fp.dx_time.to_bits() == time.to_bits()
            && same(&fp.dx_x[..n], &fm.x[..n])
            && fp.dx_drive == fp.drive
        {
            ode.integrate_from(&mut f, time, time + h, &mut fm.x[..n], &fp.dx[..n])
        } else {
            ode.integrate(&mut f, time, time + h, &mut fm.x[..n])
        };
        if status.is_solved() {
            fm.next_step = ode.next_step();
            fm.started = true;
        }
        status
    }
}

/// What the forward mode cannot do: the foot load is an input (a pad or seat chosen with
/// the muscle forces is the static optimisation's), the posture is the state's.
pub(super) fn check(params: &Params) -> Result<(), String> {
    if params.motion_input != super::MotionInput::Joints {
        return Err("dynamics = 1 (forward) takes the leg's posture from its simulated state: set motion_input = 0".into());
    }
    if params.foot_load != super::FootLoad::Inputs {
        return Err("dynamics = 1 (forward) takes the foot load from the foot.* inputs: set foot_load = 0 (a pad's force chosen by the leg is the static optimisation's)".into());
    }
    if params.seat.max_force > 0.0 {
        return Err(format!(
            "dynamics = 1 (forward) has no seat: seat.max_force = {} N must be 0 (a seat's push is chosen by the static optimisation)",
            params.seat.max_force
        ));
    }
    Ok(())
}
