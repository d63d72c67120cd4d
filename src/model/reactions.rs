//! Joint reaction loads, as OpenSim's JointReaction reports them: the force and moment that
//! each joint exerts on its child body, at the joint centre (the child frame's origin),
//! expressed in ground.
//!
//! Newton-Euler on the subtree beyond the joint: the joint supplies what the subtree's
//! inertia, gravity and the foot load need, less what the muscles crossing the joint pull.
//! A muscle segment wholly inside or outside the subtree adds nothing (its two ends pull
//! equal and opposite along one line). Generalized actuators (reserves) act through the
//! joint, so their torque stays in the reaction moment.
use super::workspace::MAX_LEG;
use super::{Model, Workspace};
use nalgebra::Vector3;

/// Per body, a bit per body whose subtree holds it (itself and its ancestors): made once in
/// `Workspace::new`, read for every muscle segment and joint of every step.
pub(crate) fn subtree_masks(m: &Model) -> Vec<u64> {
    (0..m.bodies.len())
        .map(|b| {
            let mut mask = 0u64;
            let mut at = Some(b);
            while let Some(a) = at {
                mask |= 1 << a;
                at = m.joints[a].parent;
            }
            mask
        })
        .collect()
}

/// Whether body `b` lies in the subtree that starts at body `root`.
fn in_subtree(ws: &Workspace, b: usize, root: usize) -> bool {
    ws.subtree[b] >> root & 1 == 1
}

impl Model {
    /// Records, per muscle and joint, the force and moment (about the joint centre) that a unit
    /// tension applies to the joint's subtree. Called by `muscle_geometry` with the muscle's
    /// active points and their bodies.
    pub(crate) fn record_pulls(&self, ws: &mut Workspace, muscle: usize) {
        let nb = self.bodies.len();
        for j in 0..nb {
            ws.pull_force[muscle * nb + j] = Vector3::zeros();
            ws.pull_moment[muscle * nb + j] = Vector3::zeros();
        }
        for s in 0..ws.points.len().saturating_sub(1) {
            let (p1, p2) = (ws.points[s], ws.points[s + 1]);
            let (b1, b2) = (ws.point_body[s], ws.point_body[s + 1]);
            if b1 == b2 {
                continue;
            }
            let seg = p2 - p1;
            let l = seg.norm();
            if l == 0.0 {
                continue;
            }
            let u = seg / l;
            for j in 1..nb {
                let o = ws.joints[j].origin;
                let (i1, i2) = (in_subtree(ws, b1, j), in_subtree(ws, b2, j));
                // The end inside the subtree is pulled toward the other end.
                let (p, f) = match (i1, i2) {
                    (true, false) => (p1, u),
                    (false, true) => (p2, -u),
                    _ => continue,
                };
                ws.pull_force[muscle * nb + j] += f;
                ws.pull_moment[muscle * nb + j] += (p - o).cross(&f);
            }
        }
    }

    /// Reaction loads at every joint (after `evaluate`) for the tendon forces `tension`
    /// (one per muscle): `ws.reaction_force[j]`, `ws.reaction_moment[j]` on body `j`.
    pub fn joint_reactions(&self, ws: &mut Workspace, tension: &[f64]) {
        let nb = self.bodies.len();
        assert_eq!(tension.len(), self.muscles.len());
        for j in 0..nb {
            let mut f = ws.force[j];
            let mut m = ws.moment[j];
            for (i, t) in tension.iter().enumerate() {
                f -= *t * ws.pull_force[i * nb + j];
                m -= *t * ws.pull_moment[i * nb + j];
            }
            ws.reaction_force[j] = f;
            ws.reaction_moment[j] = m;
        }
    }

    /// Adds an external force `force` on `body` at ground point `point` (after
    /// [`Model::joint_reactions`]): every joint whose subtree holds the body carries that
    /// much less.
    pub fn reactions_add_load(
        &self,
        ws: &mut Workspace,
        body: usize,
        point: &Vector3<f64>,
        force: &Vector3<f64>,
    ) {
        for j in 1..self.bodies.len() {
            if in_subtree(ws, body, j) {
                let o = ws.joints[j].origin;
                ws.reaction_force[j] -= force;
                ws.reaction_moment[j] -= (point - o).cross(force);
            }
        }
    }

    /// The generalized force the joints carry beyond the muscles' share: for each leg
    /// coordinate, the reaction projected on the joint's partial velocities (zero when the
    /// muscles alone balance inverse dynamics).
    pub fn reaction_generalized(&self, ws: &Workspace, out: &mut [f64; MAX_LEG]) {
        *out = [0.0; MAX_LEG];
        for (j, js) in ws.joints.iter().enumerate().skip(1) {
            for k in 0..js.n {
                let c = js.coord[k] - super::PELVIS_DOF;
                out[c] += js.w[k].dot(&ws.reaction_moment[j]) + js.v[k].dot(&ws.reaction_force[j]);
            }
        }
    }
}
