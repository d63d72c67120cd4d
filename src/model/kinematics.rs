//! Forward kinematics of the leg chain: body poses, velocities and accelerations in ground,
//! and each joint's partial velocities (its columns of the Jacobian).
//!
//! A CustomJoint moves its child frame M relative to the parent frame F as Simbody's
//! FunctionBased mobilizer does: `R_FM = R(a1, f1) R(a2, f2) R(a3, f3)`, each rotation
//! axis given in the frame left by the rotations before it (a body-fixed sequence), and
//! `p_FM = f4 t1 + f5 t2 + f6 t3` with the translation axes fixed in F. Every function
//! depends on at most one coordinate, whose speed is its generalized speed (u = qdot).
use super::functions::Eval;
use super::workspace::{BodyState, JointState};
use super::{Model, Offset, Workspace, MAX_LEG, PELVIS_DOF};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

pub(crate) fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Rotation of an offset frame: x-y-z body-fixed angles, as OpenSim's PhysicalOffsetFrame.
pub(crate) fn offset_rotation(o: &Offset) -> Matrix3<f64> {
    let [a, b, c] = o.orientation;
    let r = Rotation3::from_axis_angle(&Vector3::x_axis(), a)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), c);
    r.into_inner()
}

/// One transform axis evaluated at the current coordinate state: displacement and its
/// first two time derivatives, and the partial of the rate with respect to the speed.
#[derive(Clone, Copy, Default)]
struct AxisMotion {
    s: f64,
    sd: f64,
    sdd: f64,
    /// d(sd)/d(qd) of the axis's coordinate.
    ds: f64,
}

fn axis_motion(e: Eval, qd: f64, qdd: f64) -> AxisMotion {
    AxisMotion {
        s: e.f,
        sd: e.df * qd,
        sdd: e.ddf * qd * qd + e.df * qdd,
        ds: e.df,
    }
}

impl Model {
    /// Fills `ws.bodies` and `ws.joints` from coordinates, speeds and accelerations
    /// (each of length `n_coordinates()`, in the model's coordinate order).
    pub fn kinematics(&self, ws: &mut Workspace, q: &[f64], qd: &[f64], qdd: &[f64]) {
        let nc = self.n_coordinates();
        assert!(
            q.len() == nc && qd.len() == nc && qdd.len() == nc,
            "coordinate vectors"
        );
        for (j, joint) in self.joints.iter().enumerate() {
            let mut m = [AxisMotion::default(); 6];
            for (mi, ax) in m.iter_mut().zip(&joint.axes) {
                *mi = match ax.coordinate {
                    Some(c) => axis_motion(ax.function.eval(q[c]), qd[c], qdd[c]),
                    None => AxisMotion {
                        s: ax.function.value(0.0),
                        ..Default::default()
                    },
                };
            }
            // Rotation axes u_i in F after the rotations before them; angular velocity and
            // acceleration of M in F.
            let mut r_fm = Matrix3::identity();
            let mut u = [Vector3::zeros(); 3];
            let mut w_rel = Vector3::zeros();
            let mut wd_rel = Vector3::zeros();
            for i in 0..3 {
                let a = v3(&joint.axes[i].axis);
                u[i] = r_fm * a;
                // d(u_i)/dt = (angular velocity so far) x u_i.
                wd_rel += m[i].sdd * u[i] + m[i].sd * w_rel.cross(&u[i]);
                w_rel += m[i].sd * u[i];
                if m[i].s != 0.0 {
                    r_fm *=
                        Rotation3::from_axis_angle(&Unit::new_unchecked(a), m[i].s).into_inner();
                }
            }
            let mut p = Vector3::zeros();
            let mut pd = Vector3::zeros();
            let mut pdd = Vector3::zeros();
            for i in 0..3 {
                let t = v3(&joint.axes[3 + i].axis);
                p += m[3 + i].s * t;
                pd += m[3 + i].sd * t;
                pdd += m[3 + i].sdd * t;
            }

            // Parent frame F in ground.
            let parent = match joint.parent {
                Some(pb) => ws.bodies[pb],
                None => BodyState::default(),
            };
            // The offset frames' rotations are constant: made once, in `Workspace::new`.
            let (r_parent, r_child_t) = ws.offsets[j];
            let r_f = parent.rot * r_parent;
            let r = parent.rot * v3(&joint.parent_offset.translation);
            let o_f = parent.pos + r;
            let v_f = parent.vel + parent.omega.cross(&r);
            let a_f =
                parent.acc + parent.alpha.cross(&r) + parent.omega.cross(&parent.omega.cross(&r));

            // M origin and the child's rotation.
            let w_g = r_f * w_rel;
            let r2 = r_f * p;
            let pd_g = r_f * pd;
            let o_m = o_f + r2;
            let v_m = v_f + parent.omega.cross(&r2) + pd_g;
            let a_m = a_f
                + parent.alpha.cross(&r2)
                + parent.omega.cross(&parent.omega.cross(&r2))
                + 2.0 * parent.omega.cross(&pd_g)
                + r_f * pdd;
            let omega = parent.omega + w_g;
            let alpha = parent.alpha + parent.omega.cross(&w_g) + r_f * wd_rel;
            let rot = r_f * r_fm * r_child_t;
            let d = -(rot * v3(&joint.child_offset.translation));
            ws.bodies[j] = BodyState {
                rot,
                pos: o_m + d,
                omega,
                alpha,
                vel: v_m + omega.cross(&d),
                acc: a_m + alpha.cross(&d) + omega.cross(&omega.cross(&d)),
            };

            // Partial velocities of M (angular, and of its origin) per coordinate.
            let js = &mut ws.joints[j];
            *js = JointState {
                origin: o_m,
                ..Default::default()
            };
            for (i, ax) in joint.axes.iter().enumerate() {
                let Some(c) = ax.coordinate else { continue };
                let k = match js.coord[..js.n].iter().position(|&x| x == c) {
                    Some(k) => k,
                    None => {
                        js.coord[js.n] = c;
                        js.n += 1;
                        js.n - 1
                    }
                };
                if i < 3 {
                    js.w[k] += m[i].ds * (r_f * u[i]);
                } else {
                    js.v[k] += m[i].ds * (r_f * v3(&ax.axis));
                }
            }
        }
    }

    /// Ground position of a point given in a body's frame (after [`Model::kinematics`]).
    pub fn point_in_ground(&self, ws: &Workspace, body: usize, p: &[f64; 3]) -> Vector3<f64> {
        let b = &ws.bodies[body];
        b.pos + b.rot * v3(p)
    }
}

/// Linear and angular partial velocities (ground) of a point fixed on `body`, currently at
/// `p` (ground), with respect to each leg coordinate's speed: the walk up the chain to the
/// pelvis that `path.rs` uses for path points.
pub fn point_jacobian(
    model: &Model,
    ws: &Workspace,
    body: usize,
    p: &Vector3<f64>,
    jv: &mut [Vector3<f64>; MAX_LEG],
    jw: &mut [Vector3<f64>; MAX_LEG],
) {
    jv.iter_mut().for_each(|v| *v = Vector3::zeros());
    jw.iter_mut().for_each(|v| *v = Vector3::zeros());
    let mut j = Some(body);
    while let Some(ji) = j.filter(|&ji| ji > 0) {
        let js = &ws.joints[ji];
        for k in 0..js.n {
            if js.coord[k] >= PELVIS_DOF {
                let c = js.coord[k] - PELVIS_DOF;
                jv[c] += js.v[k] + js.w[k].cross(&(p - js.origin));
                jw[c] += js.w[k];
            }
        }
        j = model.joints[ji].parent;
    }
}
