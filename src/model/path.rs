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
use super::{Function, Model, Muscle, PathPoint, Workspace, PELVIS_DOF};
use nalgebra::Vector3;

/// One component of a MovingPathPoint's location following coordinate `c` through `f`, and
/// its slope: OpenSim 4.6 (MovingPathPoint::getLocation) places the point at the coordinate
/// clamped to the coordinate's range, but takes the derivative (getVelocity, getdPointdQ: the
/// path's speed and generalized forces) at the coordinate itself; the two differ only outside
/// the range.
fn moving_component(model: &Model, c: usize, f: &Function, q: &[f64]) -> (f64, f64) {
    let [lo, hi] = model.coordinates[c].range;
    let x = q[c];
    if x >= lo && x <= hi {
        // Inside the range the clamp is `x` itself: one evaluation for both.
        let e = f.eval(x);
        (e.f, e.df)
    } else {
        (f.value(x.clamp(lo, hi)), f.eval(x).df)
    }
}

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
                                    let (v, dv) = moving_component(self, *c, f, q);
                                    s[k] = v;
                                    ds[k] = (*c, dv);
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
pub(crate) type LocalMotion = [(usize, Vector3<f64>); 3];

const NO_MOTION: LocalMotion = [(usize::MAX, Vector3::new(0.0, 0.0, 0.0)); 3];

/// A path point's body, ground position and [`LocalMotion`] (None for a point fixed on its
/// body); None for a ConditionalPathPoint out of its range (after [`Model::kinematics`]).
fn active_point(
    model: &Model,
    ws: &Workspace,
    pp: &PathPoint,
    q: &[f64],
) -> Option<(usize, Vector3<f64>, Option<LocalMotion>)> {
    let (body, local, motion) = match pp {
        PathPoint::Fixed { body, location } => (*body, v3(location), None),
        PathPoint::Conditional {
            body,
            location,
            coordinate,
            range,
        } => {
            if !conditional_active(q[*coordinate], *range) {
                return None;
            }
            (*body, v3(location), None)
        }
        PathPoint::Moving { body, location } => {
            let rot = &ws.bodies[*body].rot;
            let mut s = Vector3::zeros();
            let mut motion = NO_MOTION;
            for (k, (c, f)) in location.iter().enumerate() {
                match c {
                    Some(c) => {
                        let (v, dv) = moving_component(model, *c, f, q);
                        s[k] = v;
                        if *c >= PELVIS_DOF {
                            motion[k] = (*c - PELVIS_DOF, dv * rot.column(k));
                        }
                    }
                    None => s[k] = f.value(0.0),
                }
            }
            (*body, s, Some(motion))
        }
    };
    let b = &ws.bodies[body];
    Some((body, b.pos + b.rot * local, motion))
}

/// One muscle's path at the current kinematics: its length, the part of its lengthening speed
/// the bodies' rigid motion gives (`-Σ_p g_p · v_p`, summed per body as `-(v_b · F_b + ω_b ·
/// M_b)` from the body's pull), and the moment arms its MovingPathPoints' motion on their
/// bodies gives (`Σ_p g_p · dp/dq_c` over those); leaves in `ws.pulled` the bodies its points
/// lie on (the pelvis left out: its coordinates move every point rigidly) and in
/// `ws.body_pull` their unit-tension pulls, force and moment about each body's origin.
/// `g_p = u_p - u_(p-1)`, the unit vectors of the segments after and before point `p` (zero
/// past the ends and for a zero-length segment).
fn gather_pulls(
    model: &Model,
    ws: &mut Workspace,
    muscle: &Muscle,
    q: &[f64],
) -> (f64, f64, [f64; MAX_LEG]) {
    ws.points.clear();
    ws.point_body.clear();
    // Only the MovingPathPoints' motion is recorded, with the index of their point.
    ws.point_motion.clear();
    for pp in &muscle.path {
        if let Some((body, p, motion)) = active_point(model, ws, pp, q) {
            if let Some(motion) = motion {
                ws.point_motion.push((ws.points.len(), motion));
            }
            ws.points.push(p);
            ws.point_body.push(body);
        }
    }
    ws.pulled.clear();
    let np = ws.points.len();
    let (points, point_body) = (&ws.points[..np], &ws.point_body[..np]);
    let mut moving = [0.0; MAX_LEG];
    let mut length = 0.0;
    let mut u_before = Vector3::zeros();
    let mut next_motion = 0;
    // The pelvis's pull, for the rigid speed alone.
    let mut pelvis_pull = (Vector3::zeros(), Vector3::zeros());
    for s in 0..np {
        let u = if s + 1 < np {
            let seg = points[s + 1] - points[s];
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
        if let Some((at, motion)) = ws.point_motion.get(next_motion) {
            if *at == s {
                for &(c, d) in motion {
                    if c != usize::MAX {
                        moving[c] += g.dot(&d);
                    }
                }
                next_motion += 1;
            }
        }
        let b = point_body[s];
        let arm = points[s] - ws.bodies[b].pos;
        let pull = if b > 0 {
            if !ws.pulled.contains(&b) {
                ws.body_pull[b] = (Vector3::zeros(), Vector3::zeros());
                ws.pulled.push(b);
            }
            &mut ws.body_pull[b]
        } else {
            &mut pelvis_pull
        };
        pull.0 += g;
        pull.1 += arm.cross(&g);
    }
    // `-Σ_p g_p · (v_b + ω_b × arm_p)` of each body's points.
    let pelvis = &ws.bodies[0];
    let mut rigid_speed = -(pelvis.vel.dot(&pelvis_pull.0) + pelvis.omega.dot(&pelvis_pull.1));
    for &b in &ws.pulled {
        let (st, (f, m)) = (&ws.bodies[b], &ws.body_pull[b]);
        rigid_speed -= st.vel.dot(f) + st.omega.dot(m);
    }
    (length, rigid_speed, moving)
}

impl Model {
    /// Lengths, speeds and moment arms of every muscle, as [`Model::muscle_geometry`] but
    /// without the per-point Jacobians and the joint-reaction pulls (after
    /// [`Model::kinematics`]). Same mathematics, `r = -dL/dq` with the active set fixed and
    /// the MovingPathPoints' motion on their bodies, summed another way: the unit tension
    /// pulls each active point along `g_p = u_p - u_(p-1)` (the unit vectors of the segments
    /// after and before it), so `r_c = Σ_p g_p · dp/dq_c`; the pulls are gathered per body as
    /// a force and a moment about the body's origin, and each gathered pull goes once up the
    /// chain through the joints above it (`v_k · F + w_k · M_o`). The lengths are
    /// bit-identical to `muscle_geometry`'s (the same sums); moment arms and speeds agree to
    /// rounding (tests/model/model_geometry.rs). `ws`'s joint-reaction pulls are left as
    /// they were.
    pub fn muscle_paths(&self, ws: &mut Workspace, q: &[f64], qd: &[f64]) {
        let nl = self.n_leg();
        for (mi, muscle) in self.muscles.iter().enumerate() {
            let (length, _, mut r) = gather_pulls(self, ws, muscle, q);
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

    /// Lengths and speeds of every muscle and its unit-tension pulls on the bodies, for
    /// [`Model::muscle_generalized_forces`] (after [`Model::kinematics`]): the forward
    /// simulation's route, which never forms a moment arm. The speed is the points' motion
    /// along the path, `-Σ_p g_p · v_p` (the bodies' velocities and the MovingPathPoints'
    /// motion on them), the same `dL/dt` as `Σ_c (dL/dq_c) qd_c`. Moment arms and the
    /// joint-reaction pulls are left as they were.
    pub fn muscle_path_pulls(&self, ws: &mut Workspace, q: &[f64], qd: &[f64]) {
        let nl = self.n_leg();
        let mut at = 0;
        for (mi, muscle) in self.muscles.iter().enumerate() {
            let (length, rigid_speed, moving) = gather_pulls(self, ws, muscle, q);
            let moving_speed: f64 = moving[..nl]
                .iter()
                .zip(&qd[PELVIS_DOF..])
                .map(|(r, v)| r * v)
                .sum();
            ws.length[mi] = length;
            ws.speed[mi] = rigid_speed - moving_speed;
            ws.moving_arm[mi * nl..(mi + 1) * nl].copy_from_slice(&moving[..nl]);
            ws.has_moving[mi] = !ws.point_motion.is_empty();
            ws.pull_start[mi] = at;
            for &b in &ws.pulled {
                ws.pulls[at] = (b, ws.body_pull[b].0, ws.body_pull[b].1);
                at += 1;
            }
        }
        ws.pull_start[self.muscles.len()] = at;
    }

    /// The muscles' generalized forces on the leg coordinates, `tau_c = Σ_i r_ic F_i` for the
    /// tendon forces `tension` (one per muscle), from the pulls of
    /// [`Model::muscle_path_pulls`] without forming the moment arms: every muscle's pulls,
    /// scaled by its tension, are summed per body, the sums go from the leaves to the pelvis
    /// (each subtree's force and moment about its joint's origin), and each joint takes
    /// `v_k · F + w_k · M` of its subtree. Equal to `Σ_i r_ic F_i` with `muscle_geometry`'s
    /// moment arms to rounding (tests/model/model_geometry.rs).
    pub fn muscle_generalized_forces(&self, ws: &mut Workspace, tension: &[f64], tau: &mut [f64]) {
        let (nl, nb) = (self.n_leg(), self.bodies.len());
        assert!(tension.len() == self.muscles.len() && tau.len() == nl);
        tau.iter_mut().for_each(|t| *t = 0.0);
        ws.body_pull
            .iter_mut()
            .for_each(|p| *p = (Vector3::zeros(), Vector3::zeros()));
        for (mi, &f) in tension.iter().enumerate() {
            // Zero without a MovingPathPoint: nothing to add.
            if ws.has_moving[mi] {
                for (t, r) in tau.iter_mut().zip(&ws.moving_arm[mi * nl..(mi + 1) * nl]) {
                    *t += r * f;
                }
            }
            for &(b, pf, pm) in &ws.pulls[ws.pull_start[mi]..ws.pull_start[mi + 1]] {
                ws.body_pull[b].0 += f * pf;
                ws.body_pull[b].1 += f * pm;
            }
        }
        // A parent always precedes its child: from the leaves to the pelvis.
        for b in (1..nb).rev() {
            let (f, m) = ws.body_pull[b];
            let at = ws.bodies[b].pos;
            let js = &ws.joints[b];
            let mo = m + (at - js.origin).cross(&f);
            for k in 0..js.n {
                tau[js.coord[k] - PELVIS_DOF] += js.v[k].dot(&f) + js.w[k].dot(&mo);
            }
            if let Some(p) = self.joints[b].parent.filter(|&p| p > 0) {
                let to = ws.bodies[p].pos;
                ws.body_pull[p].0 += f;
                ws.body_pull[p].1 += m + (at - to).cross(&f);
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
