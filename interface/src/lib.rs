//! myofmu's FMI interface: the variable table, the modelDescription.xml, the GUID and the
//! FMU's `documentation/` pages, all built from the model data alone, and the few facts of
//! the model they show.
//!
//! A crate of its own so that there is one copy: build.rs (a build-dependency) writes the XML
//! that goes into the FMU with it, and the library (`myofmu::fmu::interface` re-exports it)
//! dispatches value references with it at run time, so the XML and the running FMU cannot
//! disagree. It knows nothing of FMI's C API nor of the biomechanics' algorithms: what it
//! holds of the model is what the variables name or start from ([`PELVIS_DOF`],
//! [`FOOT_POINT_R`], the muscle [`groups`] with their published fatigue defaults).
//!
//! To add a variable (append it, so earlier value references stay):
//! 1. the quantity in the pipeline's types (`myofmu::leg`: `Inputs`, `Params` or `Outputs`),
//!    and where the pipeline reads or writes it;
//! 2. a [`Role`] here, pushed in [`variables`] with its description, unit and range;
//! 3. its dependencies in `Role::depends_on` (outputs);
//! 4. its place in the bridge (`myofmu/src/fmu/app.rs`: `real_slots!` for Real inputs and
//!    parameters, `State::real`, `integer`/`set_integer` or `boolean` for the others);
//! 5. if it carries state across steps, the `Memory` it lives in (the FMU state follows, with
//!    a bump of `STATE_VERSION` in `app.rs`);
//! 6. a test that sets or reads it through the FMU;
//! 7. regenerate `docs/variables.md` (`cargo run --release --bin myofmu -- describe`; a test
//!    fails while it is stale). The GUID follows by itself.

use std::fmt::Write as _;

/// The model's facts live below the interface and the biomechanics (`myofmu-facts`); the
/// interface names variables after them and re-exports them for build.rs and the bridge.
pub use myofmu_facts::{
    default_foot_point, groups, CAPACITY_LP_FAMILIES, FOOT_POINT_R, PELVIS_DOF,
    POLYGON_DIRECTIONS, SEAT_POINT_R,
};

pub const MODEL_IDENTIFIER: &str = "myofmu";
/// Enters the GUID: bump when the meaning of the variables changes without their names changing.
pub const INTERFACE_VERSION: &str = "myofmu-fmi2/2";

/// What build.rs and the bridge need to know of the model: names, ranges, kinds.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    pub model_name: String,
    /// "r" or "l" (mirrors the default foot point).
    pub side: String,
    pub coordinates: Vec<CoordSpec>,
    pub muscles: Vec<String>,
    /// Each muscle's fatigue group: the data's `fatigue_group` where it has one (the importer
    /// writes it for a muscle gait2392 does not name), else [`groups::group_of`] its name.
    pub muscle_groups: Vec<Option<groups::MuscleGroup>>,
    /// The leg's joints (after the pelvis joint), for the reaction outputs.
    pub joints: Vec<String>,
    /// Whom the model data credits (authors, licence), as the data file says.
    pub credits: String,
}

#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct CoordSpec {
    pub name: String,
    pub range: [f64; 2],
    pub default_value: f64,
    pub rotational: bool,
}

/// The part of the `myofmu-leg/1` model data the interface reads (serde ignores the rest; the
/// library's `Model` reads the whole file).
#[derive(serde::Deserialize)]
struct SpecData {
    name: String,
    side: String,
    coordinates: Vec<CoordSpec>,
    muscles: Vec<MuscleNamed>,
    joints: Vec<Named>,
    #[serde(default)]
    credits: String,
}

#[derive(serde::Deserialize)]
struct Named {
    name: String,
}

#[derive(serde::Deserialize)]
struct MuscleNamed {
    name: String,
    #[serde(default)]
    fatigue_group: Option<String>,
}

impl Spec {
    /// Reads the few fields it needs from model data in the `myofmu-leg/1` JSON format.
    pub fn from_model_json(text: &str) -> Result<Spec, String> {
        let data: SpecData = serde_json::from_str(text).map_err(|e| format!("model data: {e}"))?;
        let coordinates = data.coordinates;
        // A translational leg coordinate would make moment arms dimensionless and tau a force;
        // gait2392 has none, so the interface does not provide for one.
        if let Some(c) = coordinates.iter().skip(PELVIS_DOF).find(|c| !c.rotational) {
            return Err(format!(
                "model data: leg coordinate {} is translational; only rotational leg coordinates are supported",
                c.name
            ));
        }
        if coordinates.len() <= PELVIS_DOF {
            return Err(format!(
                "model data: {} coordinates, need the {PELVIS_DOF} pelvis ones and at least one leg coordinate",
                coordinates.len()
            ));
        }
        let muscle_groups = data
            .muscles
            .iter()
            .map(|m| match &m.fatigue_group {
                Some(g) => groups::MuscleGroup::from_name(g).map(Some).ok_or_else(|| {
                    format!(
                        "model data: muscle {}: no fatigue group {g:?} (the groups: {})",
                        m.name,
                        groups::MuscleGroup::names()
                    )
                }),
                None => Ok(groups::group_of(&m.name)),
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Spec {
            model_name: data.name,
            side: data.side,
            coordinates,
            muscle_groups,
            muscles: data.muscles.into_iter().map(|m| m.name).collect(),
            // The pelvis joint carries no reaction output.
            joints: data.joints.into_iter().skip(1).map(|j| j.name).collect(),
            credits: data.credits,
        })
    }

    pub fn n_leg(&self) -> usize {
        self.coordinates.len() - PELVIS_DOF
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
    /// Its start value is the empty string (the table's `start` is then `Some(0.0)`).
    String,
}

/// What a variable is to the bridge, so it dispatches on this rather than on names.
/// Coordinate indices are model coordinate indices; `leg` indices count from the first leg
/// coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Q(usize),
    Qd(usize),
    Qdd(usize),
    /// Components 0..3 of the foot load.
    FootForce(usize),
    FootPoint(usize),
    FootTorque(usize),
    /// 0: use the qd, qdd inputs; 1: estimate them from q.
    Derivatives,
    /// The model file loaded at fmi2ExitInitializationMode (empty: the built-in model), and
    /// the hash of the model data running.
    ModelFile,
    ModelHash,
    Tau(usize),
    Length(usize),
    Speed(usize),
    MomentArm {
        muscle: usize,
        leg: usize,
    },
    /// Static-optimisation parameters.
    Criterion,
    Tendon,
    ActivationExponent,
    SpecificTension,
    ReserveTorque,
    ReserveTolerance,
    /// Per-muscle strength scale (multiplies its maximum isometric force).
    Strength(usize),
    /// Static-optimisation outputs.
    Force(usize),
    Activation(usize),
    FiberLength(usize),
    Fmax(usize),
    Reserve(usize),
    Feasible,
    /// Reaction of leg joint `joint` (0 = the first joint after the pelvis) on its child.
    ReactionForce {
        joint: usize,
        k: usize,
    },
    ReactionMoment {
        joint: usize,
        k: usize,
    },
    /// Capacity (Komura et al. 1999 sections 5-8): parameters, task inputs, outputs.
    CapacityMode,
    TaskFootPoint(usize),
    TaskHipAxis(usize),
    TaskTorqueRatio(usize),
    TaskQddRatio(usize),
    TaskFootDirection(usize),
    TauMax(usize),
    TauMin(usize),
    HipAxisMaxTorque,
    TorqueRatioMax,
    QddMax(usize),
    QddMin(usize),
    QddRatioMax,
    FootMaxForce,
    FootMaxAcceleration,
    FootSingular,
    CapacityFeasible,
    /// `capacity.failed.<family>`, family `CAPACITY_LP_FAMILIES[k]`.
    CapacityFailed(usize),
    /// Fatigue (section 9): parameters, the exertion input, outputs.
    FatigueModel,
    FatigueThreshold,
    Exertion,
    GroupStrength(usize),
    TaskExertion(usize),
    Fatigue(usize),
    Ph(usize),
    /// Per-muscle three-compartment rates: F, R (1/s) and the rest multiplier r.
    FatigueRate(usize),
    /// How the FMU reports (section 10): the status of a result that is not all it should be.
    WarningStatus,
    RecoveryRate(usize),
    RestMultiplier(usize),
    /// Task-space motion (the pedal in the loop): where the posture comes from, the foot's
    /// target (components 0..3), and the posture used.
    MotionInput,
    ContactPosition(usize),
    ContactVelocity(usize),
    ContactAcceleration(usize),
    ContactPitch,
    ContactPitchRate,
    ContactPitchAcceleration,
    LegQ(usize),
    LegQd(usize),
    LegQdd(usize),
    ContactPositionError,
    ContactPitchError,
    OutOfReach,
    /// The seat under the thigh: parameters (point on the femur, normal in ground, largest
    /// force) and outputs (push along the normal, force vector).
    SeatPoint(usize),
    SeatNormal(usize),
    SeatMaxForce,
    SeatForce,
    SeatForceVector(usize),
    /// The foot force chosen by the leg (pedal in the loop, part 2): the mode, the pad
    /// inputs, the force applied and its direction.
    FootLoad,
    PadNormal(usize),
    PadNormalForce,
    PadFriction,
    FootForceApplied(usize),
    FootForceAngle,
    FootForceLateral,
    PadMaxForce,
    PadDemand,
    /// The sagittal force polygon: on or off, the largest foot force along direction k.
    CapacityPolygon,
    Polygon(usize),
}

/// Names of the muscle groups of the `strength_scale.<group>` parameters, in the order of
/// `fatigue::MuscleGroup::ALL`.
pub fn muscle_groups() -> impl Iterator<Item = &'static str> {
    groups::MuscleGroup::ALL.iter().map(|g| g.name())
}


/// Which inputs an output depends on (for ModelStructure).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Deps {
    leg_q: bool,
    leg_qd: bool,
    pelvis: bool,
    qdd: bool,
    foot: bool,
    /// The `derivatives` parameter (only an initial unknown's dependency).
    derivatives: bool,
    /// The capacity task inputs (`task.hip_axis`, ratios, foot direction).
    task: bool,
    /// The foot-contact target (`contact.*` inputs): everything the posture decides, since
    /// under motion_input = 1 the posture comes from them.
    contact: bool,
}

impl Role {
    /// `None` for inputs and parameters.
    fn depends_on(self) -> Option<Deps> {
        let none = Deps {
            leg_q: false,
            leg_qd: false,
            pelvis: false,
            qdd: false,
            foot: false,
            derivatives: false,
            task: false,
            contact: false,
        };
        let all = Deps {
            leg_q: true,
            leg_qd: true,
            pelvis: true,
            qdd: true,
            foot: true,
            derivatives: true,
            task: false,
            contact: true,
        };
        // Under motion_input = 1 the leg posture follows the pelvis and the contact target.
        let posture = Deps {
            leg_q: true,
            pelvis: true,
            contact: true,
            ..none
        };
        match self {
            // A path moves rigidly with the pelvis: its length ignores the pelvis coordinates
            // (under motion_input = 0; under 1 the pelvis moves the solved posture).
            Role::Length(_) | Role::MomentArm { .. } => Some(posture),
            // With derivatives = 1 the speed comes from q alone, still within these.
            Role::Speed(_) => Some(Deps {
                leg_qd: true,
                derivatives: true,
                ..posture
            }),
            Role::LegQ(_)
            | Role::ContactPositionError
            | Role::ContactPitchError
            | Role::OutOfReach => Some(posture),
            Role::LegQd(_) => Some(Deps {
                leg_qd: true,
                derivatives: true,
                ..posture
            }),
            Role::LegQdd(_) => Some(Deps { foot: false, ..all }),
            Role::Tau(_)
            | Role::Force(_)
            | Role::Activation(_)
            | Role::FiberLength(_)
            | Role::Fmax(_)
            | Role::Reserve(_)
            | Role::Feasible
            | Role::ReactionForce { .. }
            | Role::ReactionMoment { .. } => Some(all),
            // The task inputs enter only the LPs that use them; the per-coordinate torques and
            // accelerations do not depend on them.
            Role::TauMax(_) | Role::TauMin(_) | Role::QddMax(_) | Role::QddMin(_) => Some(all),
            Role::HipAxisMaxTorque
            | Role::TorqueRatioMax
            | Role::QddRatioMax
            | Role::FootMaxForce
            | Role::FootMaxAcceleration
            | Role::FootSingular
            | Role::CapacityFeasible
            | Role::CapacityFailed(_) => Some(Deps { task: true, ..all }),
            Role::SeatForce | Role::SeatForceVector(_) => Some(all),
            Role::FootForceApplied(_) | Role::FootForceAngle | Role::FootForceLateral => Some(all),
            Role::PadMaxForce | Role::PadDemand => Some(all),
            Role::Polygon(_) => Some(all),
            // Fatigue is a state: it changes across fmi2DoStep, not with this step's inputs.
            Role::Fatigue(_) | Role::Ph(_) => Some(none),
            // Fixed at fmi2ExitInitializationMode by the `model` parameter.
            Role::ModelHash => Some(none),
            _ => None,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub role: Role,
    pub causality: Causality,
    pub variability: Variability,
    pub ty: Type,
    /// Inputs and parameters only (outputs are calculated).
    pub start: Option<f64>,
    pub min: f64,
    pub max: f64,
    /// Real variables only.
    pub unit: Option<&'static str>,
    pub description: String,
    /// Values outside this range are used but warned about once (a coordinate's range).
    pub warn_range: Option<[f64; 2]>,
}

/// Units, as FMI 2.0 UnitDefinitions: name and SI base-unit exponents (kg, m, s, rad).
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("s", [0, 0, 1, 0]),
    ("m", [0, 1, 0, 0]),
    ("rad", [0, 0, 0, 1]),
    ("m/s", [0, 1, -1, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("m/s2", [0, 1, -2, 0]),
    ("rad/s2", [0, 0, -2, 1]),
    ("N", [1, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("Pa", [1, -1, -2, 0]),
    ("1/s", [0, 0, -1, 0]),
    ("1", [0, 0, 0, 0]),
];

/// Log categories the FMU declares (and accepts in fmi2SetDebugLogging), with descriptions.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusWarning",
        "Warnings, e.g. an input outside its coordinate's range (on by default)",
    ),
    (
        "logStatusError",
        "Errors: why a call returned fmi2Error (on by default)",
    ),
    ("logStatusFatal", "Fatal errors (on by default)"),
    ("logCalls", "Every FMI function call (debug)"),
    ("logAll", "All of the above"),
];

/// Bounds declared on variables: generous physical limits, not the model's coordinate ranges
/// (those only warn, see [`Variable::warn_range`]).
mod bounds {
    pub const PELVIS_ANGLE: f64 = 100.0; // rad: the pelvis may turn many times in a long trial
    pub const PELVIS_TRANSLATION: f64 = 1.0e4; // m
    pub const LEG_ANGLE: f64 = std::f64::consts::PI; // rad
    pub const LEG_TRANSLATION: f64 = 1.0; // m
    pub const ANGULAR_SPEED: f64 = 1.0e3; // rad/s
    pub const LINEAR_SPEED: f64 = 1.0e2; // m/s
    pub const ANGULAR_ACCELERATION: f64 = 1.0e5; // rad/s2
    pub const LINEAR_ACCELERATION: f64 = 1.0e4; // m/s2
    pub const FORCE: f64 = 1.0e5; // N
    pub const POINT: f64 = 1.0e4; // m
    pub const TORQUE: f64 = 1.0e5; // N.m
    pub const MUSCLE_LENGTH: f64 = 10.0; // m
    pub const MUSCLE_SPEED: f64 = 1.0e2; // m/s
    pub const MOMENT_ARM: f64 = 1.0; // m
}

/// The text of the `derivatives` parameter's description: the filter and its lag.
pub const DERIVATIVES_DESCRIPTION: &str =
    "Where qd and qdd come from. 0: the qd.* and qdd.* inputs. \
1: estimated from the q.* inputs sampled at the communication points (the inputs at each \
fmi2DoStep's currentCommunicationPoint), using the last three samples with their actual, possibly \
variable, spacing: qd is the slope at the newest sample of the parabola through the three \
(three-point backward difference: exact for quadratics, error O(h^2), no lag), qdd is that \
parabola's curvature (second divided difference: it estimates qdd at the middle sample, i.e. \
lags by one communication step, error O(h)). With two samples qd is the two-point difference \
and qdd 0; with one, both are 0. The qd.* and qdd.* inputs are then ignored. The sample history \
is part of the FMU state.";

/// Builds the variable table. Value references are the table positions, so adding
/// variables at the end keeps the existing ones.
pub fn variables(spec: &Spec) -> Vec<Variable> {
    let mut t = Table(Vec::new());
    let axis = ["x", "y", "z"];

    for (i, c) in spec.coordinates.iter().enumerate() {
        let pelvis = i < PELVIS_DOF;
        let (unit, bound) = match (c.rotational, pelvis) {
            (true, true) => ("rad", bounds::PELVIS_ANGLE),
            (true, false) => ("rad", bounds::LEG_ANGLE),
            (false, true) => ("m", bounds::PELVIS_TRANSLATION),
            (false, false) => ("m", bounds::LEG_TRANSLATION),
        };
        // Never narrower than the model's own range or default.
        let bound = [c.range[0], c.range[1], c.default_value]
            .iter()
            .fold(bound, |b, x| b.max(x.abs()));
        t.input(
            format!("q.{}", c.name),
            Role::Q(i),
            c.default_value,
            bound,
            unit,
            format!(
                "Coordinate {} ({unit}); model range [{}, {}]: a value outside is used as given, with one warning",
                c.name,
                c.range[0],
                c.range[1]
            ),
        )
        .warn_range = Some(c.range);
    }
    for (i, c) in spec.coordinates.iter().enumerate() {
        let (unit, bound) = if c.rotational {
            ("rad/s", bounds::ANGULAR_SPEED)
        } else {
            ("m/s", bounds::LINEAR_SPEED)
        };
        t.input(
            format!("qd.{}", c.name),
            Role::Qd(i),
            0.0,
            bound,
            unit,
            format!(
                "Speed of coordinate {} ({unit}); ignored when derivatives = 1",
                c.name
            ),
        );
    }
    for (i, c) in spec.coordinates.iter().enumerate() {
        let (unit, bound) = if c.rotational {
            ("rad/s2", bounds::ANGULAR_ACCELERATION)
        } else {
            ("m/s2", bounds::LINEAR_ACCELERATION)
        };
        t.input(
            format!("qdd.{}", c.name),
            Role::Qdd(i),
            0.0,
            bound,
            unit,
            format!(
                "Acceleration of coordinate {} ({unit}); ignored when derivatives = 1",
                c.name
            ),
        );
    }
    for (k, a) in axis.iter().enumerate() {
        t.input(
            format!("foot.force.{a}"),
            Role::FootForce(k),
            0.0,
            bounds::FORCE,
            "N",
            format!("External force on the foot (calcn), ground frame, {a} component (N)"),
        );
    }
    for (k, a) in axis.iter().enumerate() {
        t.input(
            format!("foot.point.{a}"),
            Role::FootPoint(k),
            0.0,
            bounds::POINT,
            "m",
            format!("Point of application of foot.force, ground frame, {a} component (m)"),
        );
    }
    for (k, a) in axis.iter().enumerate() {
        t.input(
            format!("foot.torque.{a}"),
            Role::FootTorque(k),
            0.0,
            bounds::TORQUE,
            "N.m",
            format!("External free torque on the foot (calcn), ground frame, {a} component (N.m)"),
        );
    }
    t.push(Variable {
        name: "derivatives".into(),
        vr: 0,
        role: Role::Derivatives,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Integer,
        start: Some(0.0),
        min: 0.0,
        max: 1.0,
        unit: None,
        description: DERIVATIVES_DESCRIPTION.into(),
        warn_range: None,
    });

    for (l, c) in spec.coordinates[PELVIS_DOF..].iter().enumerate() {
        t.output(
            format!("tau.{}", c.name),
            Role::Tau(l),
            bounds::TORQUE,
            "N.m",
            format!(
                "Inverse-dynamics joint moment at {} (N.m): what the muscles must provide (at a coordinate the model locks, what its lock and the muscles carry together)",
                c.name
            ),
        );
    }
    for (m, name) in spec.muscles.iter().enumerate() {
        t.output(
            format!("muscle.{name}.length"),
            Role::Length(m),
            bounds::MUSCLE_LENGTH,
            "m",
            format!("Muscle-tendon length of {name} (m)"),
        )
        .min = 0.0;
        t.output(
            format!("muscle.{name}.speed"),
            Role::Speed(m),
            bounds::MUSCLE_SPEED,
            "m/s",
            format!("Lengthening speed of {name}'s muscle-tendon unit (m/s)"),
        );
        for (l, c) in spec.coordinates[PELVIS_DOF..].iter().enumerate() {
            t.output(
                format!("muscle.{name}.moment_arm.{}", c.name),
                Role::MomentArm { muscle: m, leg: l },
                bounds::MOMENT_ARM,
                "m",
                format!("Moment arm of {name} about {} (m): -d(length)/dq", c.name),
            );
        }
    }
    static_optimization_variables(&mut t, spec);
    capacity_variables(&mut t, spec);
    fatigue_variables(&mut t, spec);
    int_param(
        &mut t,
        "warning_status",
        Role::WarningStatus,
        0.0,
        0.0,
        1.0,
        WARNING_STATUS_DESCRIPTION,
    );
    motion_variables(&mut t, spec);
    seat_variables(&mut t, spec);
    pad_variables(&mut t);
    polygon_variables(&mut t);
    t.push(Variable {
        name: "model".into(),
        vr: 0,
        role: Role::ModelFile,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::String,
        start: Some(0.0),
        min: 0.0,
        max: 0.0,
        unit: None,
        description: MODEL_FILE_DESCRIPTION.into(),
        warn_range: None,
    });
    t.push(Variable {
        name: "model_hash".into(),
        vr: 0,
        role: Role::ModelHash,
        causality: Causality::Output,
        variability: Variability::Discrete,
        ty: Type::String,
        start: None,
        min: 0.0,
        max: 0.0,
        unit: None,
        description: "The model data this instance runs: FNV-1a (64 bit, 16 hex digits) of its \
file's text, the built-in model's or the one `model` names (set at fmi2ExitInitializationMode)"
            .into(),
        warn_range: None,
    });
    capacity_failure_variables(&mut t);
    t.0
}

/// FNV-1a (64 bit) of model data, as the `model_hash` output shows it: which file a run used.
pub fn model_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

pub const MODEL_FILE_DESCRIPTION: &str = "A model file in the project's own format (myofmu-leg/1 \
JSON, as `myofmu import` writes it) to run instead of the built-in model, loaded at \
fmi2ExitInitializationMode: an absolute path, or one relative to the FMU's resources folder. Empty \
(the start value): the built-in model. It must have this FMU's coordinates (names, kinds, ranges), \
muscles and joints in the same order, as a scaled variant of the built-in model has; otherwise \
fmi2ExitInitializationMode fails with a message naming the first difference. The output \
`model_hash` says which data an instance runs";

pub const MOTION_INPUT_DESCRIPTION: &str = "Where the leg posture comes from. 0: every coordinate from the q.*, qd.*, qdd.* inputs. 1: foot contact (a pedal or a footrest): the pelvis (the seat) and hip_rotation, subtalar_angle, mtp_angle from their q.*, qd.*, qdd.* inputs; hip flexion, hip adduction, knee and ankle solved every step so that the foot point task.foot_point (calcn frame) is at contact.position and the foot at contact.pitch, with speeds and accelerations exactly from contact.velocity, contact.acceleration, contact.pitch_rate and contact.pitch_acceleration (q' = J^-1 p', q'' = J^-1 (p'' - J' q')). Newton on the forward kinematics, warm-started from the last step, knee flexed (knee_angle <= 0) and every coordinate within its model range; a target out of reach gets the closest posture, contact.out_of_reach = true and one warning. The qd.*, qdd.* inputs of the solved coordinates are ignored; with derivatives = 1 speeds and accelerations are estimated from the solved posture instead. leg.q.*, leg.qd.*, leg.qdd.* show what was used";

pub const SEAT_DESCRIPTION: &str = "Largest push of the seat under the thigh (N); 0: no seat \
(the default, as for walking). The seat pushes the femur at seat.point along seat.normal, never \
pulls; the static optimisation chooses its force with the muscle forces, the seat's full use \
priced at 1% of a muscle at full activation, so the seat carries what a resting thigh needs \
before any muscle does. The seat force enters the joint reactions and, as a load the muscles \
need not produce, the capacity LPs";

pub const FOOT_LOAD_DESCRIPTION: &str = "Where the foot load comes from. 0: the foot.* inputs. \
1: the leg chooses its foot force on a pad: it presses pad.normal_force newtons along pad.normal \
at the foot point task.foot_point, and the tangential part, within the exact Coulomb cone \
(|tangential force| <= pad.friction times the normal force, a second-order cone), is chosen with the muscle forces by the static optimisation's criterion (criterion \
2, sum (F/F0)^2, is the minimal muscular activity of the pedal-force study; every criterion \
works). The foot.* inputs are then ignored; tau, the reactions and the capacity LPs use the \
chosen force. foot.applied_force.* shows it. 2: as 1, the tangential part (and the seat's share) chosen instead to minimise the sum of squared joint torques the muscles must give over the leg coordinates (N m; the pedal-force study's minimal-torque criterion); the static optimisation then shares those torques among the muscles under that fixed foot force";


/// The force feasible polygon in the sagittal plane: the switch and one output a direction.
fn polygon_variables(t: &mut Table) {
    int_param(t, "capacity_polygon", Role::CapacityPolygon, 0.0, 0.0, 1.0,
        "1: compute foot.polygon.* every step, the force feasible polygon of the foot in the pelvis' sagittal plane (36 foot-force LPs; about 1 us each)");
    let step = 360 / POLYGON_DIRECTIONS;
    for k in 0..POLYGON_DIRECTIONS {
        let deg = k * step;
        t.output(format!("foot.polygon.deg{deg}"), Role::Polygon(k), bounds::FORCE, "N",
            format!("capacity_polygon = 1: largest force (N) the foot point task.foot_point can exert on its surroundings along the direction {deg} deg from the pelvis' forward axis made horizontal, turning up about the pelvis z axis (0 forward, 90 up, 180 back, 270 down), in the pelvis' sagittal plane; the leg's own gravity and accelerations carried, as foot.max_force; 0 when off"));
    }
}

/// The pad the leg presses when it chooses its foot force, and the force it chose.
fn pad_variables(t: &mut Table) {
    let axis = ["x", "y", "z"];
    int_param(
        t,
        "foot_load",
        Role::FootLoad,
        0.0,
        0.0,
        2.0,
        FOOT_LOAD_DESCRIPTION,
    );
    for (k, a) in axis.iter().enumerate() {
        t.input(format!("pad.normal.{a}"), Role::PadNormal(k), if k == 0 { 1.0 } else { 0.0 }, 1e3, "1",
            format!("foot_load = 1 or 2: direction the foot presses the pad (into the pad), ground frame, {a} component (normalised when used)"));
    }
    t.input(
        "pad.normal_force".into(),
        Role::PadNormalForce,
        0.0,
        bounds::FORCE,
        "N",
        "foot_load = 1 or 2: the force the foot presses along pad.normal (N, >= 0; below 0 counts as 0)"
            .into(),
    );
    t.input("pad.friction".into(), Role::PadFriction, 0.6, 10.0, "1",
        "foot_load = 1 or 2: Coulomb friction coefficient between sole and pad (>= 0; 0: the force along the normal)".into());
    for (k, a) in axis.iter().enumerate() {
        t.output(format!("foot.applied_force.{a}"), Role::FootForceApplied(k), bounds::FORCE, "N",
            format!("foot_load = 1 or 2: force of the foot on the pad, ground frame, {a} component (N): minus the load on the foot"));
    }
    t.output("foot.applied_force_angle".into(), Role::FootForceAngle, bounds::LEG_ANGLE, "rad",
        "foot_load = 1 or 2: angle from pad.normal to the applied force in the pelvis' sagittal plane (both projected onto it; rad, positive about the pelvis z axis)".into());
    t.output("foot.applied_force_lateral".into(), Role::FootForceLateral, bounds::LEG_ANGLE, "rad",
        "foot_load = 1 or 2: lateral deviation: the applied force's angle out of the sagittal plane less the normal's (rad, positive along the pelvis z axis)".into());
    t.output("pad.max_normal_force".into(), Role::PadMaxForce, bounds::FORCE, "N",
        "foot_load = 1 or 2: the largest normal force the leg can press on the pad at this posture, the tangential part free in the Coulomb cone |F_t| <= pad.friction N (N; an LP over the static optimisation's force bounds and the cone's generators by column generation, within 1e-6 of it, the leg's own dynamics carried)".into())
        .min = 0.0;
    t.output("pad.demand".into(), Role::PadDemand, 1e3, "1",
        "foot_load = 1 or 2: pad.normal_force as a fraction of pad.max_normal_force (above 1: the muscles cannot, reserves take the rest and feasible turns false; 1000 when the leg can press nothing)".into())
        .min = 0.0;
}

/// The seat under the thigh: where and how it pushes, and its force.
fn seat_variables(t: &mut Table, spec: &Spec) {
    let axis = ["x", "y", "z"];
    let femur = format!("femur_{}", spec.side);
    for (k, a) in axis.iter().enumerate() {
        real_param(t, &format!("seat.point.{a}"), Role::SeatPoint(k), SEAT_POINT_R[k], -1.0, 1.0, "m",
            &format!("Point of {femur} the seat pushes, {femur} frame, {a} component (m); default under the middle of the thigh"));
    }
    for (k, a) in axis.iter().enumerate() {
        real_param(t, &format!("seat.normal.{a}"), Role::SeatNormal(k), if k == 1 { 1.0 } else { 0.0 }, -1.0, 1.0, "1",
            &format!("Direction the seat pushes, ground frame, {a} component (normalised when used; default up)"));
    }
    real_param(
        t,
        "seat.max_force",
        Role::SeatMaxForce,
        0.0,
        0.0,
        1e4,
        "N",
        SEAT_DESCRIPTION,
    );
    t.output(
        "seat.normal_force".into(),
        Role::SeatForce,
        bounds::FORCE,
        "N",
        "Push of the seat on the thigh along seat.normal (N, >= 0)".into(),
    )
    .min = 0.0;
    for (k, a) in axis.iter().enumerate() {
        t.output(
            format!("seat.force.{a}"),
            Role::SeatForceVector(k),
            bounds::FORCE,
            "N",
            format!("Force of the seat on {femur}, ground frame, {a} component (N)"),
        );
    }
}

/// Task-space motion: the foot-contact target and the posture the step used.
fn motion_variables(t: &mut Table, spec: &Spec) {
    let axis = ["x", "y", "z"];
    int_param(
        t,
        "motion_input",
        Role::MotionInput,
        0.0,
        0.0,
        1.0,
        MOTION_INPUT_DESCRIPTION,
    );
    let foot = format!("calcn_{}", spec.side);
    for (k, a) in axis.iter().enumerate() {
        t.input(format!("contact.position.{a}"), Role::ContactPosition(k), 0.0, bounds::POINT, "m",
            format!("motion_input = 1: target of the foot point task.foot_point (on {foot}) in ground, {a} component (m)"));
    }
    for (k, a) in axis.iter().enumerate() {
        t.input(format!("contact.velocity.{a}"), Role::ContactVelocity(k), 0.0, bounds::LINEAR_SPEED, "m/s",
            format!("motion_input = 1: velocity of the contact target, ground frame, {a} component (m/s)"));
    }
    for (k, a) in axis.iter().enumerate() {
        t.input(format!("contact.acceleration.{a}"), Role::ContactAcceleration(k), 0.0, bounds::LINEAR_ACCELERATION, "m/s2",
            format!("motion_input = 1: acceleration of the contact target, ground frame, {a} component (m/s2)"));
    }
    t.input("contact.pitch".into(), Role::ContactPitch, 0.0, bounds::PELVIS_ANGLE, "rad",
        format!("motion_input = 1: foot pitch, the angle of the {foot} x axis above the horizontal in the vertical plane through the pelvis x axis (rad; toes up positive)"));
    t.input(
        "contact.pitch_rate".into(),
        Role::ContactPitchRate,
        0.0,
        bounds::ANGULAR_SPEED,
        "rad/s",
        "motion_input = 1: rate of contact.pitch (rad/s)".into(),
    );
    t.input(
        "contact.pitch_acceleration".into(),
        Role::ContactPitchAcceleration,
        0.0,
        bounds::ANGULAR_ACCELERATION,
        "rad/s2",
        "motion_input = 1: acceleration of contact.pitch (rad/s2)".into(),
    );
    let leg = &spec.coordinates[PELVIS_DOF..];
    type Used = (
        &'static str,
        fn(usize) -> Role,
        f64,
        &'static str,
        &'static str,
    );
    let used: [Used; 3] = [
        ("q", Role::LegQ, bounds::LEG_ANGLE, "rad", "Coordinate {c} the step used (rad): the q input, or solved under motion_input = 1; a coordinate the model locks is held at its default value"),
        ("qd", Role::LegQd, bounds::ANGULAR_SPEED, "rad/s", "Speed of {c} the step used (rad/s): input, solved or estimated (derivatives = 1); 0 for a coordinate the model locks"),
        ("qdd", Role::LegQdd, bounds::ANGULAR_ACCELERATION, "rad/s2", "Acceleration of {c} the step used (rad/s2): input, solved or estimated (derivatives = 1); 0 for a coordinate the model locks"),
    ];
    for (pre, role, bound, unit, text) in used {
        for (l, c) in leg.iter().enumerate() {
            t.output(
                format!("leg.{pre}.{}", c.name),
                role(l),
                bound,
                unit,
                text.replace("{c}", &c.name),
            );
        }
    }
    t.output("contact.position_error".into(), Role::ContactPositionError, bounds::POINT, "m",
        "motion_input = 1: distance of the foot point from contact.position at the posture used (m); 0 under motion_input = 0".into())
        .min = 0.0;
    t.output(
        "contact.pitch_error".into(),
        Role::ContactPitchError,
        bounds::PELVIS_ANGLE,
        "rad",
        "motion_input = 1: |foot pitch - contact.pitch| at the posture used (rad)".into(),
    )
    .min = 0.0;
    bool_output(t, "contact.out_of_reach", Role::OutOfReach,
        "motion_input = 1: the contact target cannot be reached with the knee flexed and every coordinate in its range; the posture is the closest one (point and pitch errors above 1e-10)");
}

#[allow(clippy::too_many_arguments)]
fn int_param(t: &mut Table, name: &str, role: Role, start: f64, min: f64, max: f64, d: &str) {
    t.push(Variable {
        name: name.into(),
        vr: 0,
        role,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Integer,
        start: Some(start),
        min,
        max,
        unit: None,
        description: d.into(),
        warn_range: None,
    });
}

#[allow(clippy::too_many_arguments)]
fn real_param(
    t: &mut Table,
    name: &str,
    role: Role,
    start: f64,
    min: f64,
    max: f64,
    unit: &'static str,
    d: &str,
) {
    t.push(Variable {
        name: name.into(),
        vr: 0,
        role,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Real,
        start: Some(start),
        min,
        max,
        unit: Some(unit),
        description: d.into(),
        warn_range: None,
    });
}

fn bool_output(t: &mut Table, name: &str, role: Role, d: &str) {
    t.push(Variable {
        name: name.into(),
        vr: 0,
        role,
        causality: Causality::Output,
        variability: Variability::Discrete,
        ty: Type::Boolean,
        start: None,
        min: 0.0,
        max: 1.0,
        unit: None,
        description: d.into(),
        warn_range: None,
    });
}

pub const CAPACITY_MODE_DESCRIPTION: &str = "What the other coordinates do while tau_max, tau_min, \
qdd_max and qdd_min of one coordinate are maximised: 0 free (a dynamometer test: every muscle at the \
force bound its moment arm points to); 1 they keep this step's inverse-dynamics torques (tau_*) or \
accelerations (qdd_*): how much more this joint can give while the task goes on (one LP each). The \
hip-axis and torque-ratio maxima use the same rule for the coordinates they leave out";

pub const CAPACITY_BOUNDS_NOTE: &str =
    "Muscle force bounds are the static optimisation's at this step \
(tendon parameter; current fiber velocities; strength and fatigue applied), with the passive fiber \
force added under tendon 0";

/// Parameters, task inputs and outputs of the capacity LPs, after the muscle-force ones.
fn capacity_variables(t: &mut Table, spec: &Spec) {
    let axis = ["x", "y", "z"];
    let leg = &spec.coordinates[PELVIS_DOF..];
    int_param(
        t,
        "capacity_mode",
        Role::CapacityMode,
        0.0,
        0.0,
        1.0,
        CAPACITY_MODE_DESCRIPTION,
    );
    let fp = default_foot_point(&spec.side);
    for (k, a) in axis.iter().enumerate() {
        real_param(t, &format!("task.foot_point.{a}"), Role::TaskFootPoint(k), fp[k], -1.0, 1.0, "m",
            &format!("Point of the foot force and acceleration (foot.max_force, foot.max_acceleration), calcn frame, {a} (m); default under the ball of the foot: gait2392's mtp joint centre lowered 2.3 cm"));
    }
    for (k, a) in axis.iter().enumerate() {
        t.input(format!("task.hip_axis.{a}"), Role::TaskHipAxis(k), if k == 2 { 1.0 } else { 0.0 }, 1e3, "1",
            format!("Axis of hip_axis.max_torque, pelvis frame (x forward, y up, z to the right), {a} component; normalised inside. Default z: flexion of a right hip; all zero: not computed (0)"));
    }
    for (l, c) in leg.iter().enumerate() {
        t.input(format!("task.torque_ratio.{}", c.name), Role::TaskTorqueRatio(l), 0.0, 1e3, "1",
            format!("Component of the joint-torque ratio of torque_ratio.max at {} (Komura eq. 24-27); the vector is normalised inside; all zero (default): torque_ratio.max is not computed (0)", c.name));
    }
    for (l, c) in leg.iter().enumerate() {
        t.input(format!("task.qdd_ratio.{}", c.name), Role::TaskQddRatio(l), 0.0, 1e3, "1",
            format!("Component of the acceleration ratio of qdd_ratio.max at {} (Komura eq. 30-31); normalised inside; all zero (default): qdd_ratio.max is not computed (0)", c.name));
    }
    for (k, a) in axis.iter().enumerate() {
        t.input(format!("task.foot_direction.{a}"), Role::TaskFootDirection(k), if k == 1 { -1.0 } else { 0.0 }, 1e3, "1",
            format!("Direction of the force the foot exerts on its surroundings (and of the foot acceleration), ground frame, {a} component; normalised inside. Default -y: pushing down; all zero: the foot outputs are not computed (0)"));
    }
    for (l, c) in leg.iter().enumerate() {
        t.output(format!("tau_max.{}", c.name), Role::TauMax(l), bounds::TORQUE, "N.m",
            format!("Largest generalized force the muscles can exert at {} in its positive sense (N.m), capacity_mode rule for the others; 0 for a coordinate the model locks (no degree of freedom: its lock carries any moment). {CAPACITY_BOUNDS_NOTE}", c.name));
        t.output(format!("tau_min.{}", c.name), Role::TauMin(l), bounds::TORQUE, "N.m",
            format!("Largest generalized force at {} in its negative sense, as a signed value (N.m, normally <= 0; passive force can make it positive)", c.name));
    }
    t.output("hip_axis.max_torque".into(), Role::HipAxisMaxTorque, bounds::TORQUE, "N.m",
        "Largest hip moment exactly along task.hip_axis (N.m), the other leg coordinates free (capacity_mode 0) or at their inverse-dynamics torques (1)".into());
    t.output("torque_ratio.max".into(), Role::TorqueRatioMax, bounds::TORQUE, "N.m",
        "Largest N with leg generalized forces N n, n = task.torque_ratio normalised (N.m), Komura eq. 24-27".into());
    for (l, c) in leg.iter().enumerate() {
        t.output(format!("qdd_max.{}", c.name), Role::QddMax(l), bounds::ANGULAR_ACCELERATION, "rad/s2",
            format!("Largest angular acceleration of {} in its positive sense (rad/s2) at this step's posture, speeds, gravity and foot.* load (Komura eq. 28-29); 0 for a coordinate the model locks", c.name));
        t.output(
            format!("qdd_min.{}", c.name),
            Role::QddMin(l),
            bounds::ANGULAR_ACCELERATION,
            "rad/s2",
            format!(
                "Largest angular acceleration of {} in its negative sense, signed (rad/s2)",
                c.name
            ),
        );
    }
    t.output("qdd_ratio.max".into(), Role::QddRatioMax, bounds::ANGULAR_ACCELERATION, "rad/s2",
        "Largest T with leg accelerations T n, n = task.qdd_ratio normalised (rad/s2), Komura eq. 30-31".into());
    t.output("foot.max_force".into(), Role::FootMaxForce, bounds::FORCE, "N",
        "Largest force F the foot can exert on its surroundings along task.foot_direction at task.foot_point while the muscles also carry the leg's own inverse dynamics (gravity and this step's accelerations, the foot.* load left out): R f = tau_own + J^T (F d) (N). Capped at 1e4 N near a straight knee (foot.singular)".into());
    t.output("foot.max_acceleration".into(), Role::FootMaxAcceleration, bounds::LINEAR_ACCELERATION, "m/s2",
        "Largest acceleration of task.foot_point along task.foot_direction, foot unloaded (m/s2), Komura eq. 32-36; capped at 1e4 m/s2 (foot.singular)".into());
    bool_output(t, "foot.singular", Role::FootSingular,
        "True when foot.max_force or foot.max_acceleration reached its cap: a singular posture (straight knee) where the LP is unbounded");
    bool_output(
        t,
        "capacity.feasible",
        Role::CapacityFeasible,
        "False when a capacity LP was infeasible or failed this step (its output is then 0); capacity.failed.* say which",
    );
}

/// Which capacity LPs had no solution, by family: after the rest (value references are
/// positions in the table, and later additions go at the end).
fn capacity_failure_variables(t: &mut Table) {
    for (k, (family, outputs)) in CAPACITY_LP_FAMILIES
        .iter()
        .zip(CAPACITY_LP_OUTPUTS)
        .enumerate()
    {
        bool_output(
            t,
            &format!("capacity.failed.{family}"),
            Role::CapacityFailed(k),
            &format!("True when an LP of {outputs} was infeasible or failed this step (reported as 0, capacity.feasible false); false when solved or not asked for"),
        );
    }
}

/// The outputs each capacity LP family ([`CAPACITY_LP_FAMILIES`]) gives.
const CAPACITY_LP_OUTPUTS: [&str; 9] = [
    "tau_max.* or tau_min.*",
    "qdd_max.* or qdd_min.*",
    "hip_axis.max_torque",
    "torque_ratio.max",
    "qdd_ratio.max",
    "foot.max_force",
    "foot.max_acceleration",
    "pad.max_normal_force",
    "foot.polygon.*",
];

pub const FATIGUE_MODEL_DESCRIPTION: &str = "Muscle fatigue: 0 none; 1 Giat et al. intracellular pH \
(Komura et al. 1999 eq. 41-45, Table 4): fatigue phase while the drive exceeds fatigue_threshold, \
recovery otherwise, advanced by the exact solution over each step; 2 three-compartment (Xia and \
Frey-Law 2008, rest multiplier of Looft et al. 2018), per-group published rates. Remaining capacity \
multiplies each muscle's active force, so fmax, the muscle forces and every capacity output";

pub const EXERTION_DESCRIPTION: &str =
    "What drives fatigue over each step: 0 the static-optimisation \
activations of the task; 1 maximal effort at the coordinate with the largest |task.exertion.*| in \
its sign's sense, with that magnitude: the muscles take the activations of that coordinate's \
maximal-torque LP (tau_max or tau_min, capacity_mode rule) times the magnitude; 2 maximal \
acceleration along task.qdd_ratio.* (Komura et al. 1999, exhaustive motion): the muscles take the \
activations of the qdd_ratio.max LP's optimum (none while that LP has no optimum or no ratio is \
given). The three-compartment target load is the drive as a fraction of the fresh maximum: \
activation times remaining capacity under 0, the effort under 1 and 2";

pub const WARNING_STATUS_DESCRIPTION: &str = "What a call returns when its result is computed \
but not all it should be (the muscles cannot produce the motion, a capacity LP has no solution, \
the foot is singular, an input outside its range, a direction set to zero). 0: fmi2Warning, as \
FMI 2.0 intends. 1: fmi2OK, for masters that take fmi2Warning from fmi2DoStep as a failed step \
(FMI++ repeats it); the message is logged all the same (logStatusWarning) and the outputs \
feasible and capacity.feasible say it.";

/// Parameters, the exertion input and outputs of muscle fatigue.
fn fatigue_variables(t: &mut Table, spec: &Spec) {
    int_param(
        t,
        "fatigue_model",
        Role::FatigueModel,
        0.0,
        0.0,
        2.0,
        FATIGUE_MODEL_DESCRIPTION,
    );
    real_param(t, "fatigue_threshold", Role::FatigueThreshold, 0.5, 0.0, 1.0, "1",
        "Giat model: a muscle whose drive (activation) exceeds this is in the fatigue phase, else recovering (0.5 as in Komura et al. 1999)");
    int_param(
        t,
        "exertion",
        Role::Exertion,
        0.0,
        0.0,
        2.0,
        EXERTION_DESCRIPTION,
    );
    for (g, name) in muscle_groups().enumerate() {
        real_param(t, &format!("strength_scale.{name}"), Role::GroupStrength(g), 1.0, 0.0, 10.0, "1",
            &format!("Strength scale of the {} (training above 1, weakness below): multiplies the maximum isometric force of each of its muscles, with muscle.*.strength_scale", name.replace('_', " ")));
    }
    for (l, c) in spec.coordinates[PELVIS_DOF..].iter().enumerate() {
        t.input(format!("task.exertion.{}", c.name), Role::TaskExertion(l), 0.0, 1.0, "1",
            format!("Effort at {} for exertion = 1: -1..1, sign the sense (tau_max or tau_min), magnitude the fraction of maximal effort", c.name));
    }
    for (m, name) in spec.muscles.iter().enumerate() {
        let v = t.output(format!("muscle.{name}.fatigue"), Role::Fatigue(m), 1.0, "1",
            format!("Remaining capacity of {name} (0..1): f_N(pH) (fatigue_model 1), 1 - MF (2), 1 (0); multiplies its active force"));
        v.min = 0.0;
        v.variability = Variability::Discrete;
    }
    for (m, name) in spec.muscles.iter().enumerate() {
        let v = t.output(
            format!("muscle.{name}.ph"),
            Role::Ph(m),
            14.0,
            "1",
            format!(
                "Intracellular pH of {name} (Giat model; the resting value under the other models)"
            ),
        );
        v.min = 0.0;
        v.variability = Variability::Discrete;
    }
    // Three-compartment rates per muscle, defaults from its group's joint (sources in
    // facts/src/groups.rs); a muscle of no group gets none (the FMU refuses it).
    for (m, name) in spec.muscles.iter().enumerate() {
        let Some(g) = spec.muscle_groups[m] else {
            continue;
        };
        let p = g.three_compartment_defaults();
        let joint = format!("{:?}", g.joint()).to_lowercase();
        real_param(t, &format!("muscle.{name}.fatigue_rate"), Role::FatigueRate(m), p.fatigue_rate, 0.0, 1.0, "1/s",
            &format!("Three-compartment fatigue rate F of {name} (1/s); default the {joint} value of Frey-Law, Looft and Heitsman 2012 ({} group)", g.name()));
        real_param(t, &format!("muscle.{name}.recovery_rate"), Role::RecoveryRate(m), p.recovery_rate, 0.0, 1.0, "1/s",
            &format!("Three-compartment recovery rate R of {name} (1/s); default the {joint} value of Frey-Law, Looft and Heitsman 2012"));
        real_param(t, &format!("muscle.{name}.rest_multiplier"), Role::RestMultiplier(m), p.rest_multiplier, 0.0, 100.0, "1",
            &format!("Three-compartment rest multiplier r of {name}: recovery is r R while resting; default 15 (Looft, Herkert and Frey-Law 2018)"));
    }
}

/// Parameters and outputs of the muscle-force solution (static optimisation and joint
/// reactions), after the model-core variables so their value references stay put.
fn static_optimization_variables(t: &mut Table, spec: &Spec) {
    let axis = ["x", "y", "z"];
    int_param(
        t,
        "criterion",
        Role::Criterion,
        5.0,
        1.0,
        6.0,
        CRITERION_DESCRIPTION,
    );
    int_param(t, "tendon", Role::Tendon, 0.0, 0.0, 1.0, TENDON_DESCRIPTION);
    real_param(t, "activation_exponent", Role::ActivationExponent, 2.0, 1.01, 10.0, "1",
        "Exponent p of criteria 5 and 6 (sum of activation^p); 2 is OpenSim's StaticOptimization default");
    real_param(t, "specific_tension", Role::SpecificTension, 25e4, 1e3, 1e7, "Pa",
        "Specific tension for criterion 3, A = max_isometric_force / specific_tension (Pa); 25 N/cm^2 as in Komura et al. 1999");
    real_param(t, "reserve_torque", Role::ReserveTorque, 1.0, 1e-6, 1e6, "N.m",
        "Optimal torque of the reserve actuator at each leg coordinate (N.m): reserves cost like the most expensive muscle at full activation when they give this torque");
    real_param(
        t,
        "reserve_tolerance",
        Role::ReserveTolerance,
        1.0,
        0.0,
        1e6,
        "N.m",
        "feasible is true while every reserve carries less than this (N.m)",
    );
    for (m, name) in spec.muscles.iter().enumerate() {
        real_param(
            t,
            &format!("muscle.{name}.strength_scale"),
            Role::Strength(m),
            1.0,
            0.0,
            10.0,
            "1",
            &format!("Strength scale of {name} (training, weakness): multiplies its maximum isometric force, so its force bounds and fmax"),
        );
    }
    for (m, name) in spec.muscles.iter().enumerate() {
        t.output(
            format!("muscle.{name}.force"),
            Role::Force(m),
            bounds::FORCE,
            "N",
            format!("Tendon force of {name} from static optimisation (N)"),
        );
        let a = t.output(
            format!("muscle.{name}.activation"),
            Role::Activation(m),
            1.0,
            "1",
            format!("Activation of {name} from static optimisation (0..1)"),
        );
        a.min = 0.0;
        t.output(format!("muscle.{name}.fiber_length"), Role::FiberLength(m), bounds::MUSCLE_LENGTH, "m",
            format!("Fiber length of {name} (m): rigid tendon at slack length (tendon 0) or in equilibrium with the solved force (tendon 1)"))
            .min = 0.0;
        t.output(format!("muscle.{name}.fmax"), Role::Fmax(m), bounds::FORCE, "N",
            format!("Largest tendon force {name} can give now (N): activation 1 at its current length and velocity, times strength"))
            .min = 0.0;
    }
    for (l, c) in spec.coordinates[PELVIS_DOF..].iter().enumerate() {
        t.output(
            format!("reserve.{}", c.name),
            Role::Reserve(l),
            bounds::TORQUE,
            "N.m",
            format!(
                "Reserve actuator torque at {} (N.m, 0 at a coordinate the model locks): what the muscles could not provide",
                c.name
            ),
        );
    }
    bool_output(
        t,
        "feasible",
        Role::Feasible,
        "True while every reserve stays below reserve_tolerance: the muscles alone can produce the motion",
    );
    for (j, jn) in spec.joints.iter().enumerate() {
        for (k, a) in axis.iter().enumerate() {
            t.output(format!("reaction.{jn}.force.{a}"), Role::ReactionForce { joint: j, k }, bounds::FORCE, "N",
                format!("Force of joint {jn} on its child body, ground frame, {a} component (N), as OpenSim's JointReaction"));
        }
        for (k, a) in axis.iter().enumerate() {
            t.output(format!("reaction.{jn}.moment.{a}"), Role::ReactionMoment { joint: j, k }, bounds::TORQUE, "N.m",
                format!("Moment of joint {jn} on its child body about the joint centre, ground frame, {a} component (N.m)"));
        }
    }
}

pub const CRITERION_DESCRIPTION: &str = "Muscle recruitment criterion of the static optimisation: \
1 sum F^2; 2 sum (F/F0)^2; 3 sum (F/A)^2 with A = F0/specific_tension; 4 min max F/F0 (the \
smallest level, then the least sum of squares among the forces within it, for uniqueness); \
5 sum a^p (p = activation_exponent; with tendon 0 and p = 2 this is OpenSim's \
StaticOptimization); 6 physiological: criterion 5 within the activations first-order \
activation dynamics can reach from the previous step's within the step";

pub const TENDON_DESCRIPTION: &str = "Tendon model: 0 rigid (force = activation x active fiber force at \
full activation at the current fiber length and velocity; passive fiber force left out, as OpenSim's \
StaticOptimization); 1 compliant (fiber-tendon equilibrium at this step's muscle-tendon length and \
speed, the speed shared between tendon and fiber by their stiffnesses as OpenSim's equilibrateMuscles \
does, passive force included; force linear in activation between the equilibria at minimum and \
full activation)";

struct Table(Vec<Variable>);

impl Table {
    fn push(&mut self, mut v: Variable) -> &mut Variable {
        v.vr = self.0.len() as u32;
        self.0.push(v);
        self.0.last_mut().unwrap()
    }

    fn input(
        &mut self,
        name: String,
        role: Role,
        start: f64,
        bound: f64,
        unit: &'static str,
        description: String,
    ) -> &mut Variable {
        self.push(Variable {
            name,
            vr: 0,
            role,
            causality: Causality::Input,
            variability: Variability::Continuous,
            ty: Type::Real,
            start: Some(start),
            min: -bound,
            max: bound,
            unit: Some(unit),
            description,
            warn_range: None,
        })
    }

    fn output(
        &mut self,
        name: String,
        role: Role,
        bound: f64,
        unit: &'static str,
        description: String,
    ) -> &mut Variable {
        self.push(Variable {
            name,
            vr: 0,
            role,
            causality: Causality::Output,
            variability: Variability::Continuous,
            ty: Type::Real,
            start: None,
            min: -bound,
            max: bound,
            unit: Some(unit),
            description,
            warn_range: None,
        })
    }
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Type {
    pub fn as_str(self) -> &'static str {
        match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
            Type::String => "String",
        }
    }
}

impl Variable {
    /// FMI 2.0 `initial`; `None` where the attribute must be left out (inputs).
    pub fn initial(&self) -> Option<&'static str> {
        match self.causality {
            Causality::Parameter => Some("exact"),
            Causality::Input => None,
            Causality::Output => Some("calculated"),
        }
    }
}

/// Formats a value the way the XML and the Markdown table show it.
pub fn fmt_value(ty: Type, v: f64) -> String {
    match ty {
        Type::Real => format!("{v:?}"),
        Type::Integer => format!("{}", v as i64),
        Type::Boolean => (if v != 0.0 { "true" } else { "false" }).to_string(),
        Type::String => String::new(),
    }
}

fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

pub const AUTHOR: &str = "the myofmu developers";
/// Who holds what: the software, and the model data it ships.
pub const COPYRIGHT: &str =
    "Software: the myofmu developers. Model data: derived from the OpenSim \
gait2392 model (Delp et al. 1990; Thelen, Seth, Anderson, Delp), Creative Commons Attribution 3.0 \
(CC BY 3.0): credit its authors wherever it goes";
pub const LICENSE: &str = "Software: MIT OR Apache-2.0. Model data (resources/*.json): CC BY 3.0, \
derived from OpenSim gait2392. Texts and attribution: documentation/index.html";

/// Degrees for the angular units (FMI 2.0 DisplayUnit, factor 180/pi): importers that honour
/// it show joint angles in degrees while the values stay SI.
pub fn display_unit(unit: &str) -> Option<&'static str> {
    match unit {
        "rad" => Some("deg"),
        "rad/s" => Some("deg/s"),
        "rad/s2" => Some("deg/s2"),
        _ => None,
    }
}

/// What the FMU computes, from the variables it has (so the text cannot go stale), with the
/// model's name and side.
pub fn description(spec: &Spec) -> String {
    let vars = variables(spec);
    let has = |f: &dyn Fn(&Role) -> bool| vars.iter().any(|v| f(&v.role));
    let side = if spec.side == "l" { "left" } else { "right" };
    let mut parts = vec!["inverse-dynamics joint torques, muscle lengths, speeds and moment arms"];
    if has(&|r| matches!(r, Role::Force(_))) {
        parts.push("muscle forces and activations by static optimisation (several criteria)");
    }
    if has(&|r| matches!(r, Role::ReactionForce { .. })) {
        parts.push("joint reaction forces");
    }
    if has(&|r| matches!(r, Role::TauMax(_))) {
        parts.push("maximal joint torques, accelerations and foot forces (Komura et al. 1999)");
    }
    if has(&|r| matches!(r, Role::Fatigue(_))) {
        parts.push("muscle fatigue and what it leaves of that capacity");
    }
    format!(
        "Human {side} leg musculoskeletal model {} ({} muscles; OpenSim gait2392, Delp et al. 1990): {}",
        spec.model_name,
        spec.muscles.len(),
        parts.join("; ")
    )
}

const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// The modelDescription.xml for this model data.
pub fn model_description(model_json: &str) -> Result<String, String> {
    let spec = Spec::from_model_json(model_json)?;
    let xml = model_description_with_guid(&spec, GUID_PLACEHOLDER);
    let guid = guid_of(model_json, &xml);
    Ok(xml.replacen(GUID_PLACEHOLDER, &guid, 1))
}

/// The GUID of the FMU built from this model data: a hash of the data and of the interface.
pub fn guid(model_json: &str) -> Result<String, String> {
    let spec = Spec::from_model_json(model_json)?;
    Ok(guid_of(
        model_json,
        &model_description_with_guid(&spec, GUID_PLACEHOLDER),
    ))
}

fn guid_of(model_json: &str, xml: &str) -> String {
    // FNV-1a, 64 bit, twice with different offsets: stable across Rust versions and platforms
    // (unlike std's hasher), and no dependency.
    let fnv = |offset: u64| {
        let mut h = offset;
        for part in [INTERFACE_VERSION, "\0", model_json, "\0", xml] {
            for b in part.bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        h
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x6c62_272e_07bb_0142));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

fn model_description_with_guid(spec: &Spec, guid: &str) -> String {
    let vars = variables(spec);
    let mut x = String::with_capacity(400 * vars.len() + 4096);
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{MODEL_IDENTIFIER}" guid="{guid}" description="{}" author="{AUTHOR}" version="{}" copyright="{}" license="{}" generationTool="myofmu build.rs ({INTERFACE_VERSION})" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        xml_escape(&description(spec)),
        env!("CARGO_PKG_VERSION"),
        xml_escape(COPYRIGHT),
        xml_escape(LICENSE),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );
    x.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, rad]) in UNITS {
        let mut base = String::new();
        for (k, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                let _ = write!(base, r#" {k}="{e}""#);
            }
        }
        let display = display_unit(name).map_or(String::new(), |d| {
            format!(
                r#"<DisplayUnit name="{d}" factor="{}"/>"#,
                180.0 / std::f64::consts::PI
            )
        });
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/>{display}</Unit>"#,
            xml_escape(name)
        );
    }
    x.push_str("  </UnitDefinitions>\n  <LogCategories>\n");
    for (name, d) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            xml_escape(d)
        );
    }
    x.push_str("  </LogCategories>\n");
    x.push_str(
        r#"  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.01"/>
  <ModelVariables>
"#,
    );
    for (i, v) in vars.iter().enumerate() {
        let _ = write!(
            x,
            r#"    <!-- {} --><ScalarVariable name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            i + 1,
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description),
            v.causality.as_str(),
            v.variability.as_str()
        );
        if let Some(init) = v.initial() {
            let _ = write!(x, r#" initial="{init}""#);
        }
        let _ = write!(x, "><{}", v.ty.as_str());
        if let Some(u) = v.unit {
            let _ = write!(x, r#" unit="{}""#, xml_escape(u));
            if let Some(d) = display_unit(u) {
                let _ = write!(x, r#" displayUnit="{d}""#);
            }
        }
        if !matches!(v.ty, Type::Boolean | Type::String) {
            let _ = write!(
                x,
                r#" min="{}" max="{}""#,
                fmt_value(v.ty, v.min),
                fmt_value(v.ty, v.max)
            );
        }
        if let Some(s) = v.start {
            let _ = write!(x, r#" start="{}""#, fmt_value(v.ty, s));
        }
        x.push_str("/></ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let index_of = |pred: &dyn Fn(&Role) -> bool| -> Vec<usize> {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| pred(&v.role))
            .map(|(i, _)| i + 1)
            .collect()
    };
    let leg = |i: usize| i >= PELVIS_DOF;
    let deps_of = |d: Deps, initial: bool| -> String {
        let ids = index_of(&|r: &Role| match *r {
            Role::Q(i) => (d.leg_q && leg(i)) || (d.pelvis && !leg(i)),
            Role::Qd(i) => (d.leg_qd && leg(i)) || (d.pelvis && !leg(i)),
            Role::Qdd(_) => d.qdd,
            Role::FootForce(_)
            | Role::FootPoint(_)
            | Role::FootTorque(_)
            | Role::PadNormal(_)
            | Role::PadNormalForce
            | Role::PadFriction => d.foot,
            Role::Derivatives => initial && d.derivatives,
            Role::TaskHipAxis(_)
            | Role::TaskTorqueRatio(_)
            | Role::TaskQddRatio(_)
            | Role::TaskFootDirection(_) => d.task,
            Role::ContactPosition(_)
            | Role::ContactVelocity(_)
            | Role::ContactAcceleration(_)
            | Role::ContactPitch
            | Role::ContactPitchRate
            | Role::ContactPitchAcceleration => d.contact,
            _ => false,
        });
        ids.iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    for initial in [false, true] {
        if initial {
            x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        }
        for (i, v) in vars.iter().enumerate() {
            let Some(d) = v.role.depends_on() else {
                continue;
            };
            if initial {
                // Right after initialization an output depends on the parameters too (the
                // criterion, the tendon model, every strength scale, ...): without a
                // `dependencies` attribute it depends on every known, which the FMI 2.0
                // schema takes to be the inputs and the `initial="exact"` variables.
                let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, i + 1);
            } else {
                let _ = writeln!(
                    x,
                    r#"      <Unknown index="{}" dependencies="{}"/>"#,
                    i + 1,
                    deps_of(d, initial)
                );
            }
        }
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// The variable table as Markdown (for `myofmu describe` and the README).
pub fn markdown_table(spec: &Spec) -> String {
    let mut s = String::from(
        "| name | vr | causality | variability | type | unit | start | min | max | description |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for v in variables(spec) {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            v.name,
            v.vr,
            v.causality.as_str(),
            v.variability.as_str(),
            v.ty.as_str(),
            v.unit.unwrap_or(""),
            v.start.map(|x| fmt_value(v.ty, x)).unwrap_or_default(),
            fmt_value(v.ty, v.min),
            fmt_value(v.ty, v.max),
            v.description.replace('|', "\\|")
        );
    }
    s
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `documentation/index.html` of the FMU: what it computes, how to drive it, units and signs,
/// licences and attribution, and every variable (the table of `docs/variables.md`), so that
/// an engineer who receives only the `.fmu` can read what each parameter means.
pub fn documentation_html(spec: &Spec, guid: &str) -> String {
    let mut h = String::with_capacity(600 * spec.muscles.len() * 8);
    let version = env!("CARGO_PKG_VERSION");
    let _ = write!(
        h,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>myofmu {version}: {name}</title>
<style>body{{font-family:sans-serif;max-width:80em;margin:1em auto;line-height:1.4}}
table{{border-collapse:collapse;font-size:85%}}td,th{{border:1px solid #bbb;padding:2px 4px;vertical-align:top}}
code{{background:#f3f3f3}}</style></head><body>
<h1>myofmu {version}</h1>
<p>{description}</p>
<p>FMI 2.0 co-simulation FMU, model identifier <code>{MODEL_IDENTIFIER}</code>, GUID <code>{guid}</code>,
interface {INTERFACE_VERSION}. Model data: <code>{name}</code> ({side} leg, {nm} muscles, {nc} coordinates).</p>
<h2>Driving it</h2>
<ul>
<li>Inputs every communication point: the coordinates <code>q.*</code> (the six pelvis coordinates
give the pelvis pose in ground), their speeds <code>qd.*</code> and accelerations <code>qdd.*</code>
(or <code>derivatives</code> = 1: estimated from the <code>q.*</code> samples), and the load on the
foot <code>foot.force.*</code>, <code>foot.point.*</code>, <code>foot.torque.*</code> (ground frame,
applied to calcn).</li>
<li>The model is algebraic: outputs read after setting inputs are those of the new inputs;
<code>fmi2DoStep(t, h)</code> evaluates the inputs set for <code>t</code> and moves time to
<code>t + h</code> (muscle fatigue and the activation limits of criterion 6 carry over steps).</li>
<li>Integer parameters (<code>criterion</code>, <code>tendon</code>, <code>capacity_mode</code>,
<code>fatigue_model</code>, <code>exertion</code>, <code>derivatives</code>,
<code>warning_status</code>) are set before <code>fmi2ExitInitializationMode</code>; their
descriptions below say what each value means.</li>
<li>Another subject: the String parameter <code>model</code> names a model file of the project's
own format (a scaled variant of this model: same coordinates, ranges, muscles and joints) to run
instead of the built-in data, loaded at <code>fmi2ExitInitializationMode</code>; the output
<code>model_hash</code> says which data an instance runs, and an FMU state stays with its
model.</li>
<li>fmi2Warning: the result is computed but not all it should be (the muscles cannot produce
the motion, a capacity LP has no solution, an input outside its coordinate's range); the
message says what. <code>warning_status</code> = 1 returns fmi2OK instead (the message is still
logged). fmi2Error: the call was refused (nothing changed) or failed (the instance is then in
the Error state: <code>fmi2Reset</code>, <code>fmi2SetFMUstate</code> or
<code>fmi2FreeInstance</code>).</li>
</ul>
<h2>Units and signs</h2>
<p>SI throughout: rad, m, N, N.m, s (angles are declared with a <code>deg</code> display unit, so
importers that honour it show degrees while values stay in radians). Coordinates, bodies and
muscles have their OpenSim names; signs are OpenSim's (<code>knee_angle_r</code> is negative in
flexion). Ground frame as OpenSim's: x forward, y up, z to the right. Moment arms are
-d(length)/dq; joint reactions are the forces and moments on the child body, in ground.</p>
<h2>Licences and attribution</h2>
<ul>
<li>Software (the binary and its sources): MIT OR Apache-2.0, at your option;
<a href="LICENSE-MIT.txt">LICENSE-MIT.txt</a>, <a href="LICENSE-APACHE.txt">LICENSE-APACHE.txt</a>.</li>
<li>Model data (<code>resources/*.json</code>): derived by myofmu's importer from the OpenSim
gait2392 model, distributed by OpenSim under the Creative Commons Attribution 3.0 licence
(<a href="https://creativecommons.org/licenses/by/3.0/">CC BY 3.0</a>): you may share and adapt it,
also commercially, if you credit its authors. Credit, as the data file gives it:
<blockquote>{credits}</blockquote>
See <a href="ATTRIBUTION.txt">ATTRIBUTION.txt</a>.</li>
</ul>
<h2>Variables</h2>
<table><tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>
"#,
        name = html_escape(&spec.model_name),
        description = html_escape(&description(spec)),
        side = if spec.side == "l" { "left" } else { "right" },
        nm = spec.muscles.len(),
        nc = spec.coordinates.len(),
        credits = html_escape(&spec.credits),
    );
    for v in variables(spec) {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            html_escape(&v.name),
            v.vr,
            v.causality.as_str(),
            v.variability.as_str(),
            v.ty.as_str(),
            v.unit.unwrap_or(""),
            v.start.map(|x| fmt_value(v.ty, x)).unwrap_or_default(),
            fmt_value(v.ty, v.min),
            fmt_value(v.ty, v.max),
            html_escape(&v.description)
        );
    }
    h.push_str("</table>\n</body></html>\n");
    h
}

/// `documentation/ATTRIBUTION.txt`: what is under which licence, and whom to credit.
pub fn attribution_text(spec: &Spec) -> String {
    format!(
        "myofmu {version}\n\n\
Software: Copyright (c) 2026 the myofmu developers, licensed under the MIT licence or the\n\
Apache License 2.0, at your option (LICENSE-MIT.txt, LICENSE-APACHE.txt).\n\n\
Model data ({name}, resources/*.json): derived by myofmu's own importer from the OpenSim\n\
gait2392 model, which OpenSim distributes under the Creative Commons Attribution 3.0\n\
licence (https://creativecommons.org/licenses/by/3.0/). Changes: converted to myofmu's JSON\n\
format, one leg kept (side {side}). Credit, as the model gives it:\n\n{credits}\n",
        version = env!("CARGO_PKG_VERSION"),
        name = spec.model_name,
        side = spec.side,
        credits = spec.credits,
    )
}
