//! Muscle-tendon paths: length, lengthening speed and moment arms.
//!
//! The path is the polyline through its active points (a ConditionalPathPoint is active while
//! its coordinate lies in its range, widened by 1e-5 as OpenSim does). The moment arm about
//! coordinate q is `-dL/dq`, the derivative taken with the active set fixed and including the
//! motion of MovingPathPoints on their body: that is what OpenSim's MomentArmSolver returns
//! for these models (no constraints couple the leg coordinates). Outside its coordinate's
//! range a MovingPathPoint stays where the range ends, its derivative still the function's at
//! the coordinate, as OpenSim 4.6 has it.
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
                                    // OpenSim 4.6 (MovingPathPoint::getLocation) places the point at
                                    // its coordinate clamped to the coordinate's range, but takes its
                                    // derivative (getVelocity, getdPointdQ: the path's speed and
                                    // generalized forces) at the coordinate itself; the two differ
                                    // only outside the range.
                                    let [lo, hi] = self.coordinates[*c].range;
                                    s[k] = f.value(q[*c].clamp(lo, hi));
                                    ds[k] = (*c, f.eval(q[*c]).df);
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
