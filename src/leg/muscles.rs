//! The static optimisation of a step (with the seat and the pad), and the joint reactions
//! on its forces.

use super::{FootLoad, Leg, Memory, Outputs, Params, Report, StepError};
use crate::analysis::{Extras, Pad, Support};

impl Leg {
    /// Static optimisation and joint reactions (after the model).
    pub(super) fn solve_muscles(
        &mut self,
        time: f64,
        params: &Params,
        memory: &mut Memory,
        out: &mut Outputs,
        report: &mut Report,
    ) -> Result<(), StepError> {
        let seat = self.seat_geometry(&params.seat);
        if params.foot_load == FootLoad::MinTorque {
            self.min_torque_pad(out);
        }
        // The fatigue's capacity scales the active forces of this step.
        let extras = Extras {
            active_scale: Some(&out.fatigue),
            support: seat.map(|_| Support {
                column: &self.support_column,
                max: self.support_max,
            }),
            pad: (params.foot_load == FootLoad::Chosen).then_some(Pad {
                columns: [&self.pad_columns[0], &self.pad_columns[1]],
                bound: self.pad_bound,
            }),
        };
        let status = self.so.solve_with(
            &self.model,
            &self.ws,
            &params.so,
            memory.carry.previous(time).as_ref(),
            &self.strength_eff,
            &extras,
        );
        if !status.is_solved() {
            return Err(StepError::Solver {
                time,
                status,
                criterion: params.so.criterion,
            });
        }
        if params.foot_load == FootLoad::Chosen {
            self.pad_force(out, self.so.pad_tangential);
        }
        self.model.joint_reactions(&mut self.ws, &self.so.force);
        out.seat_force = self.so.support_force;
        out.seat_force_vector = [0.0; 3];
        self.contacts.support = [0.0; crate::model::MAX_LEG];
        if let Some((body, point, normal)) = seat {
            let f = normal * self.so.support_force;
            self.model
                .reactions_add_load(&mut self.ws, body, &point, &f);
            out.seat_force_vector = [f[0], f[1], f[2]];
            for (s, g) in self.contacts.support.iter_mut().zip(&self.support_column) {
                *s = g * self.so.support_force;
            }
        }
        for (from, to) in [
            (&self.so.force, &mut out.force),
            (&self.so.activation, &mut out.activation),
            (&self.so.fiber_length, &mut out.fiber_length),
            (&self.so.fmax, &mut out.fmax),
            (&self.so.reserve, &mut out.reserve),
        ] {
            to.copy_from_slice(from);
        }
        for j in 1..self.model.joints.len() {
            for k in 0..3 {
                out.reaction_force[3 * (j - 1) + k] = self.ws.reaction_force[j][k];
                out.reaction_moment[3 * (j - 1) + k] = self.ws.reaction_moment[j][k];
            }
        }
        report.muscles_unsolved = self.so.degraded;
        report.became_infeasible = memory.last.feasible && !self.so.feasible && !self.so.degraded;
        out.feasible = self.so.feasible;
        Ok(())
    }
}
