//! The capacity LPs of a step on the static optimisation's force bounds, and the drive of
//! fatigue over the coming step (the task's activations, or those of a maximal LP).

use super::{Exertion, Inputs, Leg, Memory, Outputs, Params, PAD_DEMAND_BEYOND};
use crate::capacity::{CapacityStatus, Slot};

impl Leg {
    /// The capacity LPs on the static optimisation's force bounds of this step, so strength
    /// and fatigue act on both alike.
    pub(super) fn solve_capacity(
        &mut self,
        inputs: &Inputs,
        params: &Params,
        out: &mut Outputs,
    ) -> CapacityStatus {
        // The accelerations the model was evaluated with (inputs, solved or estimated).
        let qdd = &self.qdd;
        let rigid = params.so.tendon == crate::analysis::TendonMode::Rigid;
        // The rigid-tendon SO leaves passive force out (as OpenSim's); capacity keeps it.
        self.cap.bounds_from(
            &self.ws,
            &self.so.fmin,
            &self.so.fmax,
            rigid.then_some(&self.strength_eff[..]),
            &mut self.cws,
        );
        self.cws.record(match params.exertion {
            Exertion::Acceleration => Some(Slot::QddRatio),
            _ => maximal_exertion(inputs, params).map(|(l, e)| {
                if e > 0.0 {
                    Slot::TauMax(l)
                } else {
                    Slot::TauMin(l)
                }
            }),
        });
        self.contacts.foot_point = params.foot_point;
        let status = self.cap.compute_with(
            &self.model,
            &self.ws,
            &self.load,
            &self.contacts,
            &inputs.capacity,
            &params.capacity,
            qdd,
            &mut self.cws,
        );
        let o = &self.cws.out;
        out.tau_max.copy_from_slice(&o.tau_max);
        out.tau_min.copy_from_slice(&o.tau_min);
        out.qdd_max.copy_from_slice(&o.qdd_max);
        out.qdd_min.copy_from_slice(&o.qdd_min);
        out.hip_axis_max_torque = o.hip_axis_max_torque;
        out.torque_ratio_max = o.torque_ratio_max;
        out.qdd_ratio_max = o.qdd_ratio_max;
        out.foot_max_force = o.foot_max_force;
        out.foot_max_acceleration = o.foot_max_acceleration;
        out.pad_max_force = o.pad_max_force;
        out.polygon.copy_from_slice(&o.polygon);
        out.capacity_failed = o.failed;
        out.pad_demand = match self.contacts.pad {
            None => 0.0,
            Some(_) => {
                let demand = inputs.pad.normal_force.max(0.0);
                if o.pad_max_force > 0.0 {
                    demand / o.pad_max_force
                } else if demand > 0.0 {
                    PAD_DEMAND_BEYOND
                } else {
                    0.0
                }
            }
        };
        status
    }

    /// What drives fatigue over the coming step: the task's activations, or those of the
    /// maximal-torque LP (back from its forces through the affine force model) times the
    /// effort, or those of the maximal-acceleration LP. An LP without an optimum (or not
    /// asked for) drives nothing.
    pub(super) fn fatigue_drive(
        &self,
        inputs: &Inputs,
        params: &Params,
        memory: &mut Memory,
        out: &Outputs,
    ) {
        let drive = &mut memory.drive;
        let effort = match params.exertion {
            Exertion::Acceleration => Some((0, 1.0)),
            _ => maximal_exertion(inputs, params),
        };
        match (params.exertion, effort, self.cws.recorded()) {
            (Exertion::Task, _, _) => drive.copy_from_slice(&out.activation),
            (Exertion::Maximal | Exertion::Acceleration, Some((_, e)), Some(x)) => {
                for (i, d) in drive.iter_mut().enumerate() {
                    let amin = self.cap.muscles[i].minimum_activation;
                    let span = self.cws.f_max[i] - self.cws.f_min[i];
                    let u = if span > 0.0 {
                        ((x[i] - self.cws.f_min[i]) / span).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    *d = e.abs() * (amin + (1.0 - amin) * u);
                }
            }
            _ => drive.fill(0.0),
        }
    }
}

/// Maximal exertion: the leg coordinate with the largest `|exertion|` and its effort.
pub(super) fn maximal_exertion(inputs: &Inputs, params: &Params) -> Option<(usize, f64)> {
    if params.exertion != Exertion::Maximal {
        return None;
    }
    let mut best: Option<(usize, f64)> = None;
    for (l, &e) in inputs.exertion.iter().enumerate() {
        if e != 0.0 && best.is_none_or(|(_, b)| e.abs() > b.abs()) {
            best = Some((l, e));
        }
    }
    best
}
