//! Per-instance mutable data, sized once from the model: evaluations write here and allocate
//! nothing.
use super::Model;
use nalgebra::{Matrix3, Vector3};

/// An external load on the foot (calcn), in the ground frame, as OpenSim's ExternalForce:
/// a force applied at a point plus a free torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExternalLoad {
    pub force: [f64; 3],
    pub point: [f64; 3],
    pub torque: [f64; 3],
}

/// Kinematic state of one body in ground.
#[derive(Clone, Copy, Debug)]
pub struct BodyState {
    /// Rotation body -> ground and origin position.
    pub rot: Matrix3<f64>,
    pub pos: Vector3<f64>,
    /// Angular velocity and acceleration (ground frame).
    pub omega: Vector3<f64>,
    pub alpha: Vector3<f64>,
    /// Velocity and acceleration of the body origin.
    pub vel: Vector3<f64>,
    pub acc: Vector3<f64>,
}

impl Default for BodyState {
    fn default() -> Self {
        BodyState {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
            omega: Vector3::zeros(),
            alpha: Vector3::zeros(),
            vel: Vector3::zeros(),
            acc: Vector3::zeros(),
        }
    }
}

/// What a joint's coordinates do to its child, in ground: for each coordinate k of the joint,
/// the partial angular velocity `w[k]` and the partial velocity `v[k]` of the M frame's origin
/// `origin` (the derivative of the child's motion with respect to that coordinate's speed).
#[derive(Clone, Copy, Debug, Default)]
pub struct JointState {
    pub origin: Vector3<f64>,
    pub n: usize,
    pub coord: [usize; 6],
    pub w: [Vector3<f64>; 6],
    pub v: [Vector3<f64>; 6],
}

/// Most leg coordinates a model may have (the Delp leg has seven).
pub const MAX_LEG: usize = 10;

#[derive(Clone, Debug)]
pub struct Workspace {
    /// Inverse-dynamics generalized force at each leg coordinate (N m or N).
    pub tau: Vec<f64>,
    /// Muscle-tendon length (m) and its rate (m/s), per muscle.
    pub length: Vec<f64>,
    pub speed: Vec<f64>,
    /// Moment arm (m) of muscle i about leg coordinate c at `i * n_leg + c`.
    pub moment_arm: Vec<f64>,
    /// Joint reaction force and moment (about the joint centre) on body j, in ground, after
    /// `joint_reactions`.
    pub reaction_force: Vec<Vector3<f64>>,
    pub reaction_moment: Vec<Vector3<f64>>,
    pub bodies: Vec<BodyState>,
    pub joints: Vec<JointState>,
    /// Scratch: active path points of the muscle being evaluated, and their ground Jacobians.
    pub(crate) points: Vec<Vector3<f64>>,
    pub(crate) point_body: Vec<usize>,
    /// Per muscle and joint: force and moment on the joint's subtree per newton of tension.
    pub(crate) pull_force: Vec<Vector3<f64>>,
    pub(crate) pull_moment: Vec<Vector3<f64>>,
    pub(crate) point_jac: Vec<[Vector3<f64>; MAX_LEG]>,
    /// Scratch of `muscle_paths`: the motion on its body of each active MovingPathPoint (with
    /// the index of its point among the active ones), the bodies the muscle's active points lie on, and per body the pull (force, moment
    /// about its origin) of a unit tension.
    pub(crate) point_motion: Vec<(usize, super::path::LocalMotion)>,
    pub(crate) pulled: Vec<usize>,
    pub(crate) body_pull: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// `muscle_path_pulls`' record for `muscle_generalized_forces`: per muscle its pulls
    /// (body, force, moment about the body's origin, per newton) at
    /// `pulls[pull_start[i]..pull_start[i + 1]]`, and the moment arms of its
    /// MovingPathPoints' motion on their bodies (`i * n_leg + c`).
    pub(crate) pulls: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
    pub(crate) pull_start: Vec<usize>,
    pub(crate) moving_arm: Vec<f64>,
    /// Whether muscle `i` has an active MovingPathPoint (else its `moving_arm` is zero).
    pub(crate) has_moving: Vec<bool>,
    pub(crate) dldq: Vec<f64>,
    /// Scratch for inverse dynamics: force and moment (about the joint's M origin) each body's
    /// subtree needs.
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) moment: Vec<Vector3<f64>>,
    /// The body the foot load acts on (found once, by name).
    pub(crate) foot: usize,
    /// Per joint: the rotation of its parent offset frame and the transpose of its child
    /// offset frame's (constant, so made once here rather than from angles every step).
    pub(crate) offsets: Vec<(Matrix3<f64>, Matrix3<f64>)>,
    /// Per body: the bodies whose subtree holds it, as bits (`reactions::subtree_masks`).
    pub(crate) subtree: Vec<u64>,
}

impl Workspace {
    pub fn new(model: &Model) -> Workspace {
        let nm = model.muscles.len();
        let nl = model.n_leg();
        let nb = model.bodies.len();
        let maxp = model
            .muscles
            .iter()
            .map(|m| m.path.len())
            .max()
            .unwrap_or(0);
        assert!(nl <= MAX_LEG, "at most {MAX_LEG} leg coordinates");
        Workspace {
            tau: vec![0.0; nl],
            length: vec![0.0; nm],
            speed: vec![0.0; nm],
            moment_arm: vec![0.0; nm * nl],
            reaction_force: vec![Vector3::zeros(); nb],
            reaction_moment: vec![Vector3::zeros(); nb],
            bodies: vec![BodyState::default(); nb],
            joints: vec![JointState::default(); nb],
            points: Vec::with_capacity(maxp),
            point_body: Vec::with_capacity(maxp),
            pull_force: vec![Vector3::zeros(); nm * nb],
            pull_moment: vec![Vector3::zeros(); nm * nb],
            point_jac: Vec::with_capacity(maxp),
            point_motion: Vec::with_capacity(maxp),
            pulled: Vec::with_capacity(maxp),
            body_pull: vec![(Vector3::zeros(), Vector3::zeros()); nb],
            pulls: vec![
                (0, Vector3::zeros(), Vector3::zeros());
                model.muscles.iter().map(|m| m.path.len()).sum()
            ],
            pull_start: vec![0; nm + 1],
            moving_arm: vec![0.0; nm * nl],
            has_moving: vec![false; nm],
            dldq: vec![0.0; nl],
            force: vec![Vector3::zeros(); nb],
            moment: vec![Vector3::zeros(); nb],
            foot: model.foot_body(),
            offsets: model
                .joints
                .iter()
                .map(|j| {
                    (
                        super::kinematics::offset_rotation(&j.parent_offset),
                        super::kinematics::offset_rotation(&j.child_offset).transpose(),
                    )
                })
                .collect(),
            subtree: super::reactions::subtree_masks(model),
        }
    }

    /// Moment arm of muscle `i` about leg coordinate `c` (0-based among the leg coordinates).
    pub fn moment_arm(&self, i: usize, c: usize) -> f64 {
        self.moment_arm[i * self.tau.len() + c]
    }
}
