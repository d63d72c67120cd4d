//! The leg's posture of an instant: the inputs, or the foot-contact solution warm-started
//! from the last committed step; speeds and accelerations estimated from the q history.

use super::{Derivatives, Inputs, Leg, Memory, MotionInput, Outputs, Params, Report, StepError};
use crate::model::{Start, PELVIS_DOF};

impl Leg {
    /// The coordinates, speeds and accelerations of this instant into `self.q`, `qd`, `qdd`
    /// and the leg outputs: the inputs, or the foot-contact solution (warm-started from the
    /// last committed step); speeds and accelerations estimated from the q history under
    /// `Derivatives::Estimated`.
    pub(super) fn motion(
        &mut self,
        time: f64,
        inputs: &Inputs,
        params: &Params,
        memory: &mut Memory,
        out: &mut Outputs,
        report: &mut Report,
    ) -> Result<(), StepError> {
        self.q.copy_from_slice(&inputs.q);
        self.qd.copy_from_slice(&inputs.qd);
        self.qdd.copy_from_slice(&inputs.qdd);
        // Locked coordinates held before anything sees the posture (the foot-contact solve
        // keeps them as it keeps every coordinate it does not solve for).
        let estimated = params.derivatives == Derivatives::Estimated;
        out.locked_overridden =
            self.model
                .hold_locked(&mut self.q, &mut self.qd, &mut self.qdd, !estimated);
        report.locked_overridden = out.locked_overridden & !memory.last.locked_overridden;
        let was_out = memory.last.out_of_reach;
        if params.motion_input == MotionInput::FootContact {
            let contact = self
                .contact
                .as_mut()
                .map_err(|reason| StepError::FootContact {
                    time,
                    reason: reason.clone(),
                })?;
            if memory.contact_warm {
                // Second-order extrapolation over a short step: one Newton step then lands
                // on the solution (the error left is O(dt^3)).
                let dt = time - memory.contact_time;
                let dt = if dt > 0.0 && dt <= 0.05 { dt } else { 0.0 };
                for u in contact.unknowns() {
                    let l = u - PELVIS_DOF;
                    self.q[u] = memory.contact_q[l]
                        + dt * (memory.contact_qd[l] + 0.5 * dt * memory.contact_qdd[l]);
                }
            }
            let sol = contact.solve(
                &self.model,
                &mut self.ws,
                &params.foot_point,
                &inputs.contact,
                if memory.contact_warm {
                    Start::Previous
                } else {
                    Start::Seeds
                },
                &mut self.q,
                &mut self.qd,
                &mut self.qdd,
            );
            out.contact_position_error = sol.position_error;
            out.contact_pitch_error = sol.pitch_error;
            out.out_of_reach = !sol.reached;
        } else {
            out.contact_position_error = 0.0;
            out.contact_pitch_error = 0.0;
            out.out_of_reach = false;
        }
        report.became_out_of_reach = out.out_of_reach && !was_out;
        if estimated {
            memory
                .history
                .estimate(time, &self.q, &mut self.qd, &mut self.qdd);
            // The estimate of a held coordinate is zero up to rounding: exactly zero.
            self.model
                .hold_locked(&mut self.q, &mut self.qd, &mut self.qdd, false);
        }
        out.leg_q.copy_from_slice(&self.q[PELVIS_DOF..]);
        out.leg_qd.copy_from_slice(&self.qd[PELVIS_DOF..]);
        out.leg_qdd.copy_from_slice(&self.qdd[PELVIS_DOF..]);
        Ok(())
    }
}
