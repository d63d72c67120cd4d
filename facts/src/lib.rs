//! The facts of the leg model that the biomechanics (`myofmu::model`, `fatigue`, `capacity`,
//! `leg`) and the FMI interface (`myofmu-interface`, which names variables after them and
//! starts them at these values) both need.
//!
//! A crate below both so that the layers the imports draw are the ones the docs describe:
//! the biomechanics does not import the FMI interface, and the interface (a build-dependency
//! of the FMU, through build.rs) stays light: this crate depends on serde alone.

pub mod groups;

/// Number of pelvis coordinates that lead the model's coordinates (`myofmu::model` re-exports
/// it): the pelvis joint's three rotations and three translations.
pub const PELVIS_DOF: usize = 6;

/// Default point of the foot force and acceleration, calcn frame of a right leg (m): under the
/// ball of the foot, below the gait2392 mtp joint centre (0.1788, -0.002, 0.00108 in calcn_r)
/// by 2.3 cm, about the depth of the sole under the metatarsal heads.
pub const FOOT_POINT_R: [f64; 3] = [0.1788, -0.025, 0.00108];

/// Default point of the seat's push on the thigh, femur frame of a right leg (m): under the
/// middle of the thigh (half of gait2392's 0.40 m femur below the hip centre), 8 cm behind the
/// femur axis, about the depth of the back of the thigh; on the leg's midline (z = 0), so the
/// same for a left leg.
pub const SEAT_POINT_R: [f64; 3] = [-0.08, -0.20, 0.0];

/// [`FOOT_POINT_R`] for a leg of this side (`"r"` or `"l"`): z changes sign for a left leg.
pub fn default_foot_point(side: &str) -> [f64; 3] {
    let mut p = FOOT_POINT_R;
    if side == "l" {
        p[2] = -p[2];
    }
    p
}

/// Directions of the sagittal force polygon (every 10 degrees).
pub const POLYGON_DIRECTIONS: usize = 36;

/// The capacity LPs by family (the index of the `capacity.failed.<family>` outputs).
pub const CAPACITY_LP_FAMILIES: [&str; 9] = [
    "tau",
    "qdd",
    "hip_axis",
    "torque_ratio",
    "qdd_ratio",
    "foot_force",
    "foot_acceleration",
    "pad",
    "polygon",
];

/// The forward mode's defaults (`myofmu::leg` and the `forward_tolerance`, `limit_force.*`
/// parameters' start values): the integrator's tolerance, OpenSim's Manager accuracy in the
/// comparison with it; the coordinate-limit force's damping (0.1 N m s/deg) and transition
/// (2 degrees) when it is switched on, as OpenSim's example models use.
pub const FORWARD_TOLERANCE: f64 = 1e-9;
pub const LIMIT_DAMPING: f64 = 0.1 * 180.0 / std::f64::consts::PI;
pub const LIMIT_TRANSITION: f64 = 2.0 * std::f64::consts::PI / 180.0;
