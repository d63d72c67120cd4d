//! Muscle-tendon paths: length, lengthening speed and moment arms.
//!
//! The path is the polyline through its active points (a ConditionalPathPoint is active while
//! its coordinate lies in its range, widened by 1e-5 as OpenSim does). The moment arm about
//! coordinate q is `-dL/dq`, the derivative taken with the active set fixed and including the
//! motion of MovingPathPoints on their body: that is what OpenSim's MomentArmSolver returns
//! for these models (no constraints couple the leg coordinates).
use super::kinematics::v3;
use super::workspace::MAX_LEG;
use super::{Model, PathPoint, Workspace, PELVIS_DOF};
use nalgebra::Vector3;

/// Slack allowed at ConditionalPathPoint range ends (OpenSim's `isActive`).
pub const CONDITIONAL_RANGE_SLACK: f64 = 1e-5;

pub fn conditional_active(value: f64, range: [f64; 2]) -> bool {
    value >= range[0] - CONDITIONAL_RANGE_SLACK && value <= range[1] + CONDITIONAL_RANGE_SLACK
}

impl Model {
    /// Lengths, speeds and moment arms of every muscle (after [`Model::kinematics`]).
    pub fn muscle_geometry(&self, ws: &mut Workspace, q: &[f64], qd: &[f64]) {
        let nl = self.n_leg();
        for (mi, muscle) in self.muscles.iter().enumerate() {
            ws.points.clear();
            ws.point_body.clear();
            ws.point_jac.clear();
            for pp in &muscle.path {
                let (body, local, dlocal) = match pp {
                    PathPoint::Fixed { body, location } => (*body, v3(location), None),
                    PathPoint::Conditional {
                        body,
                        location,
                        coordinate,
                        range,
                    } => {
                        if !conditional_active(q[*coordinate], *range) {
                            continue;
                        }
                        (*body, v3(location), None)
                    }
                    PathPoint::Moving { body, location } => {
                        let mut s = Vector3::zeros();
                        let mut ds = [(usize::MAX, 0.0); 3];
                        for (k, (c, f)) in location.iter().enumerate() {
                            match c {
                                Some(c) => {
                                    let e = f.eval(q[*c]);
                                    s[k] = e.f;
                                    ds[k] = (*c, e.df);
                                }
                                None => s[k] = f.value(0.0),
                            }
                        }
                        (*body, s, Some(ds))
                    }
                };
                let b = &ws.bodies[body];
                let p = b.pos + b.rot * local;
                // dP/dq for the leg coordinates: joint partials along the chain up to the
                // pelvis. The pelvis moves every point rigidly, so its coordinates never
                // change a length and are left out.
                let mut jac = [Vector3::zeros(); MAX_LEG];
                let mut j = Some(body);
                while let Some(ji) = j.filter(|&ji| ji > 0) {
                    let js = &ws.joints[ji];
                    for k in 0..js.n {
                        jac[js.coord[k] - PELVIS_DOF] += js.v[k] + js.w[k].cross(&(p - js.origin));
                    }
                    j = self.joints[ji].parent;
                }
                if let Some(ds) = dlocal {
                    for (k, &(c, d)) in ds.iter().enumerate() {
                        if c != usize::MAX && c >= PELVIS_DOF {
                            jac[c - PELVIS_DOF] += d * b.rot.column(k);
                        }
                    }
                }
                ws.points.push(p);
                ws.point_body.push(body);
                ws.point_jac.push(jac);
            }
            let mut length = 0.0;
            ws.dldq.iter_mut().for_each(|d| *d = 0.0);
            for s in 0..ws.points.len().saturating_sub(1) {
                let seg = ws.points[s + 1] - ws.points[s];
                let l = seg.norm();
                length += l;
                if l > 0.0 {
                    let u = seg / l;
                    for (c, d) in ws.dldq.iter_mut().enumerate() {
                        *d += u.dot(&(ws.point_jac[s + 1][c] - ws.point_jac[s][c]));
                    }
                }
            }
            ws.length[mi] = length;
            self.record_pulls(ws, mi);
            ws.speed[mi] = ws
                .dldq
                .iter()
                .zip(&qd[PELVIS_DOF..])
                .map(|(d, v)| d * v)
                .sum();
            for c in 0..nl {
                ws.moment_arm[mi * nl + c] = -ws.dldq[c];
            }
        }
    }
}

/// The ground-frame derivative of a path point's location within its body with respect to
/// the leg coordinates its components follow (a MovingPathPoint's): up to three pairs
/// (leg coordinate index, dp/dq), `usize::MAX` where a component follows none.
type LocalMotion = [(usize, Vector3<f64>); 3];

const NO_MOTION: LocalMotion = [(usize::MAX, Vector3::new(0.0, 0.0, 0.0)); 3];

/// A path point's body, ground position and [`LocalMotion`]; None for a ConditionalPathPoint
/// out of its range (after [`Model::kinematics`]).
fn active_point(
    ws: &Workspace,
    pp: &PathPoint,
    q: &[f64],
) -> Option<(usize, Vector3<f64>, LocalMotion)> {
    let (body, local, motion) = match pp {
        PathPoint::Fixed { body, location } => (*body, v3(location), NO_MOTION),
        PathPoint::Conditional {
            body,
            location,
            coordinate,
            range,
        } => {
            if !conditional_active(q[*coordinate], *range) {
                return None;
            }
            (*body, v3(location), NO_MOTION)
        }
        PathPoint::Moving { body, location } => {
            let rot = &ws.bodies[*body].rot;
            let mut s = Vector3::zeros();
            let mut motion = NO_MOTION;
            for (k, (c, f)) in location.iter().enumerate() {
                match c {
                    Some(c) => {
                        let e = f.eval(q[*c]);
                        s[k] = e.f;
                        if *c >= PELVIS_DOF {
                            motion[k] = (*c - PELVIS_DOF, e.df * rot.column(k));
                        }
                    }
                    None => s[k] = f.value(0.0),
                }
            }
            (*body, s, motion)
        }
    };
    let b = &ws.bodies[body];
    Some((body, b.pos + b.rot * local, motion))
}

impl Model {
    /// Lengths, speeds and moment arms of every muscle, as [`Model::muscle_geometry`] but
    /// without the per-point Jacobians and the joint-reaction pulls (after
    /// [`Model::kinematics`]): what the forward simulation's state derivative needs, at a
    /// fraction of the cost. Same mathematics, `r = -dL/dq` with the active set fixed and the
    /// MovingPathPoints' motion on their bodies, summed another way: the unit tension pulls
    /// each active point along `g_p = u_p - u_(p-1)` (the unit vectors of the segments after
    /// and before it), so `r_c = Σ_p g_p · dp/dq_c`; the pulls are gathered per body as a
    /// force and a moment about the body's origin, and each gathered pull goes once up the
    /// chain through the joints above it (`v_k · F + w_k · M_o`). The lengths are bit-identical
    /// to `muscle_geometry`'s (the same sums); moment arms and speeds agree to rounding
    /// (tests/model/model_geometry.rs: within 1e-13 of each muscle's largest moment arm).
    /// `ws`'s joint-reaction pulls are left as they were.
    pub fn muscle_paths(&self, ws: &mut Workspace, q: &[f64], qd: &[f64]) {
        let nl = self.n_leg();
        for (mi, muscle) in self.muscles.iter().enumerate() {
            ws.points.clear();
            ws.point_body.clear();
            ws.point_motion.clear();
            for pp in &muscle.path {
                if let Some((body, p, motion)) = active_point(ws, pp, q) {
                    ws.points.push(p);
                    ws.point_body.push(body);
                    ws.point_motion.push(motion);
                }
            }
            let np = ws.points.len();
            let mut r = [0.0; MAX_LEG];
            ws.pulled.clear();
            let mut length = 0.0;
            let mut u_before = Vector3::zeros();
            for s in 0..np {
                let u = if s + 1 < np {
                    let seg = ws.points[s + 1] - ws.points[s];
                    let l = seg.norm();
                    length += l;
                    if l > 0.0 {
                        seg / l
                    } else {
                        Vector3::zeros()
                    }
                } else {
                    Vector3::zeros()
                };
                let g = u - u_before;
                u_before = u;
                for &(c, d) in &ws.point_motion[s] {
                    if c != usize::MAX {
                        r[c] += g.dot(&d);
                    }
                }
                // The pelvis's coordinates move every point rigidly: no pull through them.
                let b = ws.point_body[s];
                if b > 0 {
                    if !ws.pulled.contains(&b) {
                        ws.body_pull[b] = (Vector3::zeros(), Vector3::zeros());
                        ws.pulled.push(b);
                    }
                    let arm = ws.points[s] - ws.bodies[b].pos;
                    ws.body_pull[b].0 += g;
                    ws.body_pull[b].1 += arm.cross(&g);
                }
            }
            for &b in &ws.pulled {
                let (f, m) = ws.body_pull[b];
                let at = ws.bodies[b].pos;
                let mut j = Some(b);
                while let Some(ji) = j.filter(|&ji| ji > 0) {
                    let js = &ws.joints[ji];
                    // The moment about the joint's origin.
                    let mo = m + (at - js.origin).cross(&f);
                    for k in 0..js.n {
                        r[js.coord[k] - PELVIS_DOF] += js.v[k].dot(&f) + js.w[k].dot(&mo);
                    }
                    j = self.joints[ji].parent;
                }
            }
            ws.length[mi] = length;
            ws.speed[mi] = -r[..nl]
                .iter()
                .zip(&qd[PELVIS_DOF..])
                .map(|(r, v)| r * v)
                .sum::<f64>();
            ws.moment_arm[mi * nl..(mi + 1) * nl].copy_from_slice(&r[..nl]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::conditional_active;

    #[test]
    fn conditional_range_edges() {
        let r = [-2.61799, -1.21004];
        assert!(conditional_active(-1.21004, r));
        assert!(conditional_active(-1.21004 + 0.9e-5, r));
        assert!(!conditional_active(-1.21004 + 1.1e-5, r));
        assert!(conditional_active(-2.61799 - 0.9e-5, r));
        assert!(!conditional_active(-2.61799 - 1.1e-5, r));
        assert!(conditional_active(-1.5, r));
        assert!(!conditional_active(0.0, r));
    }
}
