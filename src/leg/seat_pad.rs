//! The seat under the thigh and the pad under the foot: their geometry for the static
//! optimisation (the columns, the bound, the largest force), the foot force a step chose on
//! the pad (or `FootLoad::MinTorque`'s least squares), and its direction.

use super::{Leg, Outputs, PadInputs, Params, Seat};
use crate::capacity::PadContact;
use crate::model::ExternalLoad;

impl Leg {
    /// The pad's frame at the foot point and the load of its normal push into `self.load`;
    /// its tangential columns and bound for the static optimisation, its normal and friction
    /// for the capacity LPs.
    pub(super) fn pad_geometry(&mut self, pad: &PadInputs, params: &Params) {
        use nalgebra::Vector3;
        let foot = self.model.foot_body();
        let b = &self.ws.bodies[foot];
        let p = b.pos + b.rot * Vector3::from(params.foot_point);
        let n = Vector3::from(pad.normal);
        let n = if n.norm() > 0.0 { n.normalize() } else { n };
        let z = self.ws.bodies[0].rot.column(2).into_owned();
        let (sag, lat) = crate::capacity::pad_tangents(&n, &z);
        self.pad_frame = [p, n, sag, lat];
        let normal = pad.normal_force.max(0.0);
        self.load = ExternalLoad {
            force: (-normal * n).into(),
            point: p.into(),
            torque: [0.0; 3],
        };
        let mut jv = [Vector3::zeros(); crate::model::MAX_LEG];
        let mut jw = jv;
        crate::model::kinematics::point_jacobian(&self.model, &self.ws, foot, &p, &mut jv, &mut jw);
        // The pad pushes the foot back with minus the foot's force: a tangential part u N t
        // of the foot's force asks the muscles for -J^T (u N t) less.
        for (k, t) in [sag, lat].iter().enumerate() {
            let mut column = std::mem::take(&mut self.pad_columns[k]);
            for (g, v) in column.iter_mut().zip(&jv) {
                *g = -normal * v.dot(t);
            }
            self.zero_locked(&mut column);
            self.pad_columns[k] = column;
        }
        // The exact Coulomb cone at this normal force: |u| <= mu, a disk of the kernel.
        self.pad_bound = if normal > 0.0 {
            pad.friction.max(0.0)
        } else {
            0.0
        };
        self.contacts.pad = Some(PadContact {
            normal: n.into(),
            friction: pad.friction,
        });
    }

    /// Zeroes the entries of the locked leg coordinates in a per-leg-coordinate vector: what
    /// the model's locks carry.
    pub(super) fn zero_locked(&self, v: &mut [f64]) {
        for (c, coord) in self.model.leg_coordinates().iter().enumerate() {
            if coord.locked {
                v[c] = 0.0;
            }
        }
    }

    /// Under `FootLoad::MinTorque`, before the static optimisation: the tangential fractions
    /// (and the seat's share) that minimise `|tau − C u − g s|²`, the torques the muscles must
    /// give, then the foot force as under `Chosen`. The static optimisation sees it fixed (its
    /// pad is off) and chooses the seat again with the muscles.
    pub(super) fn min_torque_pad(&mut self, out: &mut Outputs) {
        let b = self.pad_bound;
        let s_max = if self.support_max > 0.0 { 1.0 } else { 0.0 };
        for (v, g) in self.support_scaled.iter_mut().zip(&self.support_column) {
            *v = g * self.support_max;
        }
        // The torques the muscles must give: none at a locked coordinate (its lock's).
        let mut tau = [0.0; crate::model::MAX_LEG];
        let tau = &mut tau[..self.ws.tau.len()];
        tau.copy_from_slice(&self.ws.tau);
        self.zero_locked(tau);
        let [u_sag, u_lat, _] = crate::solver::box_lsq::disk_least_squares(
            [
                &self.pad_columns[0],
                &self.pad_columns[1],
                &self.support_scaled,
            ],
            tau,
            b,
            0.0,
            s_max,
        );
        self.pad_force(out, [u_sag, u_lat]);
    }

    /// After the static optimisation under `FootLoad::Chosen` (or `MinTorque`'s least
    /// squares): the foot force of the tangential fractions `[u_sag, u_lat]`, the load on the
    /// foot and the inverse dynamics with it (so the reactions, the capacity LPs and `tau`
    /// see it), and its direction.
    pub(super) fn pad_force(&mut self, out: &mut Outputs, [u_sag, u_lat]: [f64; 2]) {
        let [p, n, sag, lat] = self.pad_frame;
        let normal = -self
            .load
            .force
            .iter()
            .zip(n.iter())
            .map(|(f, n)| f * n)
            .sum::<f64>();
        let f = normal * (n + u_sag * sag + u_lat * lat);
        self.load = ExternalLoad {
            force: (-f).into(),
            point: p.into(),
            torque: [0.0; 3],
        };
        self.model.inverse_dynamics(&mut self.ws, &self.load);
        out.tau.copy_from_slice(&self.ws.tau);
        out.foot_force = f.into();
        let z = self.ws.bodies[0].rot.column(2).into_owned();
        (out.foot_force_angle, out.foot_force_lateral) = pad_direction(&f, &n, &z);
    }

    /// The seat's generalized force per newton (its column) and largest force for the static
    /// optimisation, and its body, ground point and unit normal; `None` (and no column)
    /// without a seat.
    pub(super) fn seat_geometry(
        &mut self,
        seat: &Seat,
    ) -> Option<(usize, nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)> {
        let normal = nalgebra::Vector3::from(seat.normal);
        let usable = seat.max_force > 0.0 && normal.norm() > 0.0;
        let Some(femur) = self.femur.filter(|_| usable) else {
            self.support_max = 0.0;
            return None;
        };
        let normal = normal.normalize();
        let b = &self.ws.bodies[femur];
        let point = b.pos + b.rot * nalgebra::Vector3::from(seat.point);
        let mut jv = [nalgebra::Vector3::zeros(); crate::model::MAX_LEG];
        let mut jw = jv;
        crate::model::kinematics::point_jacobian(
            &self.model,
            &self.ws,
            femur,
            &point,
            &mut jv,
            &mut jw,
        );
        for (g, v) in self.support_column.iter_mut().zip(&jv) {
            *g = v.dot(&normal);
        }
        let mut column = std::mem::take(&mut self.support_column);
        self.zero_locked(&mut column);
        self.support_column = column;
        self.support_max = seat.max_force;
        Some((femur, point, normal))
    }
}

/// The direction of a foot force `f` against the pad normal `n`, with `z` the pelvis z axis
/// (the normal of its sagittal plane): the signed angle from n to f in the sagittal plane
/// (both projected onto it; positive about +z, i.e. toes-up for a forward normal) and the
/// lateral deviation, the angle of f out of that plane less the normal's (positive along +z,
/// to the right of a right leg). Radians; 0 for a zero force.
pub fn pad_direction(
    f: &nalgebra::Vector3<f64>,
    n: &nalgebra::Vector3<f64>,
    z: &nalgebra::Vector3<f64>,
) -> (f64, f64) {
    if f.norm() == 0.0 || n.norm() == 0.0 {
        return (0.0, 0.0);
    }
    let fs = f - f.dot(z) * z;
    let ns = n - n.dot(z) * z;
    let angle = ns.cross(&fs).dot(z).atan2(ns.dot(&fs));
    let elevation = |v: &nalgebra::Vector3<f64>| (v.dot(z) / v.norm()).clamp(-1.0, 1.0).asin();
    (angle, elevation(f) - elevation(n))
}
