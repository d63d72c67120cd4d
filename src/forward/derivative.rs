//! The state derivative of the muscle-driven leg, and its initial state (see the module
//! documentation for the state and the signs).
use super::{ForwardLegWorkspace, Inputs, MuscleDriven};
use crate::model::{ForwardError, PELVIS_DOF};
use crate::muscle::TendonModel;
use crate::solver::OdeSystem;

/// Kinematics of the state (pelvis from `inputs` at `t`, leg from `x`, locked coordinates
/// held) at leg `qdd = 0`, and the muscle paths (lengths, speeds and pulls: no moment arms).
fn geometry(sys: &MuscleDriven, fws: &mut ForwardLegWorkspace, inputs: &Inputs, t: f64, x: &[f64]) {
    let (m, lay) = (sys.model, sys.layout());
    inputs.pelvis.at(t, &mut fws.q, &mut fws.qd, &mut fws.qdd);
    fws.q[PELVIS_DOF..].copy_from_slice(&x[lay.q()]);
    fws.qd[PELVIS_DOF..].copy_from_slice(&x[lay.qd()]);
    fws.qdd[PELVIS_DOF..].iter_mut().for_each(|v| *v = 0.0);
    m.hold_locked(&mut fws.q, &mut fws.qd, &mut fws.qdd, false);
    fws.qdd[..PELVIS_DOF].copy_from_slice(&inputs.pelvis.qdd);
    m.kinematics(&mut fws.ws, &fws.q, &fws.qd, &fws.qdd);
    m.muscle_path_pulls(&mut fws.ws, &fws.q, &fws.qd);
}

/// `dx = f(t, x)` under `inputs` (held over the step; the pelvis moving as they say).
/// Leaves in `fws` the state's tendon forces, generalized forces and accelerations
/// (`fws.qdd`). Allocates nothing.
pub fn state_derivative(
    sys: &MuscleDriven,
    fws: &mut ForwardLegWorkspace,
    inputs: &Inputs,
    t: f64,
    x: &[f64],
    dx: &mut [f64],
) -> Result<(), ForwardError> {
    let (m, lay) = (sys.model, sys.layout());
    assert!(
        x.len() == lay.len() && dx.len() == lay.len() && inputs.excitation.len() == lay.n_muscles,
        "forward state: x and dx of StateLayout::len, one excitation per muscle"
    );
    geometry(sys, fws, inputs, t, x);
    let (acts, fib) = (lay.activation(), lay.fiber());
    for (i, th) in sys.muscles.iter().enumerate() {
        let (lmt, vmt) = (fws.ws.length[i], fws.ws.speed[i]);
        let a = x[acts.start + i];
        dx[acts.start + i] = th.activation_rate(a, inputs.excitation[i]);
        // Fatigue leaves `k` of the active force: at a given activation, as a lower one.
        let k = inputs.active_scale[i];
        fws.force[i] = match sys.tendon {
            TendonModel::Rigid => th.rigid_force(k * th.clamp_activation(a), lmt, vmt),
            TendonModel::Compliant => {
                let a = if k == 1.0 {
                    a
                } else {
                    k * th.clamp_activation(a)
                };
                let r = th.fiber_rate(a, x[fib.start + i], lmt);
                dx[fib.start + i] = r.fiber_velocity;
                r.tendon_force
            }
        };
    }
    let nl = lay.n_leg;
    m.muscle_generalized_forces(&mut fws.ws, &fws.force, &mut fws.tau);
    for (c, tau) in fws.tau.iter_mut().enumerate() {
        let co = &m.coordinates[PELVIS_DOF + c];
        fws.limit_tau[c] = if co.locked {
            0.0
        } else {
            let (q, qd) = (fws.q[PELVIS_DOF + c], fws.qd[PELVIS_DOF + c]);
            sys.limit.force(co.range[0], co.range[1], q, qd)
        };
        *tau += fws.limit_tau[c];
    }
    let res = m.forward_dynamics_after_kinematics(
        &fws.ws,
        &mut fws.aws,
        &fws.tau,
        &inputs.load,
        &mut fws.qdd_leg,
    );
    fws.qdd[PELVIS_DOF..].copy_from_slice(&fws.qdd_leg);
    for k in 0..nl {
        let held = m.coordinates[PELVIS_DOF + k].locked;
        dx[k] = if held { 0.0 } else { fws.qd[PELVIS_DOF + k] };
        dx[nl + k] = fws.qdd_leg[k];
    }
    res
}

/// Rewrites the activation rates of `dx = f(t, x)` for the excitations of `inputs`, the rest
/// left: the excitations enter the derivative there only (the forces follow the
/// activations, which are states). For a master's new excitations at a communication point
/// where the pelvis motion and the foot load stay as they were: patching
/// [`crate::solver::DormandPrince::last_derivative_mut`] with it, then
/// [`crate::solver::DormandPrince::integrate_continuing`], gives the bits of a fresh
/// `integrate` one evaluation cheaper. Allocates nothing.
pub fn update_activation_rates(sys: &MuscleDriven, inputs: &Inputs, x: &[f64], dx: &mut [f64]) {
    let acts = sys.layout().activation();
    for (i, th) in sys.muscles.iter().enumerate() {
        dx[acts.start + i] = th.activation_rate(x[acts.start + i], inputs.excitation[i]);
    }
}

/// The state at the start: leg coordinates `q_leg` and speeds `qd_leg` (locked ones held),
/// activations equal to the excitations (clamped to `[minimum_activation, 1]`), and with a
/// compliant tendon each fiber at OpenSim's equilibrium (`equilibrateMuscles`) at that
/// activation, length and lengthening speed. Allocates nothing.
pub fn initial_state(
    sys: &MuscleDriven,
    fws: &mut ForwardLegWorkspace,
    inputs: &Inputs,
    t: f64,
    q_leg: &[f64],
    qd_leg: &[f64],
    x: &mut [f64],
) {
    let lay = sys.layout();
    x[lay.q()].copy_from_slice(q_leg);
    x[lay.qd()].copy_from_slice(qd_leg);
    geometry(sys, fws, inputs, t, x);
    // The held values of locked coordinates.
    x[lay.q()].copy_from_slice(&fws.q[PELVIS_DOF..]);
    x[lay.qd()].copy_from_slice(&fws.qd[PELVIS_DOF..]);
    let (acts, fib) = (lay.activation(), lay.fiber());
    for (i, th) in sys.muscles.iter().enumerate() {
        let a = th.clamp_activation(inputs.excitation[i]);
        x[acts.start + i] = a;
        if sys.tendon == TendonModel::Compliant {
            let (lmt, vmt) = (fws.ws.length[i], fws.ws.speed[i]);
            x[fib.start + i] = th.equilibrium_fiber_length(a, lmt, vmt);
        }
    }
}

/// [`state_derivative`] as an [`OdeSystem`] for the integrator: the model, the workspace and
/// the step's inputs, borrowed for the step. Counts its evaluations.
pub struct LegOde<'a> {
    pub sys: MuscleDriven<'a>,
    pub fws: &'a mut ForwardLegWorkspace,
    pub inputs: &'a Inputs,
    pub evaluations: u64,
}

impl OdeSystem for LegOde<'_> {
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> bool {
        self.evaluations += 1;
        state_derivative(&self.sys, self.fws, self.inputs, t, x, dx).is_ok()
    }
}
