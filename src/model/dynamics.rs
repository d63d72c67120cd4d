//! Inverse dynamics (recursive Newton-Euler) of the leg on its moving pelvis base.
//!
//! After [`Model::kinematics`], each body needs `m (a_c - g)` and `I alpha + w x I w`; the
//! external load (force at a point plus free torque, ground frame) acts on calcn. Summed over
//! the subtree beyond a joint, that spatial force is what the joint must transmit; its power
//! with the joint's partial velocities is the generalized force, as OpenSim's
//! InverseDynamicsSolver returns it.
use super::kinematics::v3;
use super::{ExternalLoad, Model, Workspace, PELVIS_DOF};
use nalgebra::{Matrix3, Vector3};

/// What one body's motion asks of the rest (Newton-Euler): its mass centre and inertia in
/// ground, and the force and the moment about the mass centre that give it its acceleration
/// against gravity, the foot load taken off on the foot.
pub(super) struct BodyWrench {
    pub c: Vector3<f64>,
    pub i_g: Matrix3<f64>,
    pub f: Vector3<f64>,
    pub n: Vector3<f64>,
}

impl Model {
    /// Name of the body the external foot load is applied to.
    pub fn foot_body(&self) -> usize {
        self.bodies
            .iter()
            .position(|b| b.name.strip_prefix("calcn_") == Some(self.side.as_str()))
            .unwrap_or(self.bodies.len() - 1)
    }

    /// Body `b`'s [`BodyWrench`] after the kinematics (`g` the gravity vector); shared by
    /// the inverse dynamics and the articulated-body bias so that both sum the same terms.
    #[inline(always)]
    pub(super) fn body_wrench(
        &self,
        ws: &Workspace,
        b: usize,
        g: &Vector3<f64>,
        load: &ExternalLoad,
    ) -> BodyWrench {
        let body = &self.bodies[b];
        let st = ws.bodies[b];
        let rc = st.rot * v3(&body.mass_center);
        let c = st.pos + rc;
        let a_c = st.acc + st.alpha.cross(&rc) + st.omega.cross(&st.omega.cross(&rc));
        let [ixx, iyy, izz, ixy, ixz, iyz] = body.inertia;
        let i_b = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let i_g = st.rot * i_b * st.rot.transpose();
        let mut f = body.mass * (a_c - g);
        let mut n = i_g * st.alpha + st.omega.cross(&(i_g * st.omega));
        if b == ws.foot {
            let fe = v3(&load.force);
            f -= fe;
            n -= (v3(&load.point) - c).cross(&fe) + v3(&load.torque);
        }
        BodyWrench { c, i_g, f, n }
    }

    /// Generalized forces at the leg coordinates into `ws.tau` (after kinematics).
    pub fn inverse_dynamics(&self, ws: &mut Workspace, load: &ExternalLoad) {
        let g = v3(&self.gravity);
        let nb = self.bodies.len();
        // Each body's subtree load accumulates as its children finish (children follow their
        // parent in the body list, so a reverse walk meets every child before its parent).
        ws.force.iter_mut().for_each(|f| *f = Vector3::zeros());
        ws.moment.iter_mut().for_each(|m| *m = Vector3::zeros());
        for b in (0..nb).rev() {
            let BodyWrench { c, f, n, .. } = self.body_wrench(ws, b, &g, load);
            let o = ws.joints[b].origin;
            ws.force[b] += f;
            ws.moment[b] += n + (c - o).cross(&f);
            if let Some(p) = self.joints[b].parent {
                let (fb, mb) = (ws.force[b], ws.moment[b]);
                ws.force[p] += fb;
                ws.moment[p] += mb + (o - ws.joints[p].origin).cross(&fb);
            }
        }
        ws.tau.iter_mut().for_each(|t| *t = 0.0);
        for b in 0..nb {
            let js = &ws.joints[b];
            for k in 0..js.n {
                let c = js.coord[k];
                if c >= PELVIS_DOF {
                    ws.tau[c - PELVIS_DOF] +=
                        js.w[k].dot(&ws.moment[b]) + js.v[k].dot(&ws.force[b]);
                }
            }
        }
    }

    /// Everything one step needs from the model core: kinematics, muscle geometry and
    /// inverse dynamics. Allocates nothing.
    pub fn evaluate(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        load: &ExternalLoad,
    ) {
        self.kinematics(ws, q, qd, qdd);
        self.muscle_geometry(ws, q, qd);
        self.inverse_dynamics(ws, load);
    }
}
