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
//! Every variable is declared once, in the table of [`for_each_variable!`] (module
//! [`table`], which says how to add one): this crate expands it into [`Role`] and
//! [`variables`], the bridge into its value dispatch.

use std::fmt::Write as _;

pub mod table;
pub use table::{dep, variables, Deps, Kind, Role};

/// The model's facts live below the interface and the biomechanics (`myofmu-facts`); the
/// interface names variables after them and re-exports them for build.rs and the bridge.
pub use myofmu_facts::{
    default_foot_point, groups, CAPACITY_LP_FAMILIES, FOOT_POINT_R, FORWARD_TOLERANCE,
    LIMIT_DAMPING, LIMIT_TRANSITION, PELVIS_DOF, POLYGON_DIRECTIONS, SEAT_POINT_R,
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

/// Names of the muscle groups of the `strength_scale.<group>` parameters, in the order of
/// `fatigue::MuscleGroup::ALL`.
pub fn muscle_groups() -> impl Iterator<Item = &'static str> {
    groups::MuscleGroup::ALL.iter().map(|g| g.name())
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
    /// Outputs: the input classes it depends on (ModelStructure); `None` for the others.
    pub deps: Option<Deps>,
    /// Inputs: the class its dependents name ([`table::dep`]; `NONE`: none names it).
    pub class: Deps,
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
    ("N.m/rad", [1, 2, -2, -1]),
    ("N.m.s/rad", [1, 2, -1, -1]),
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
pub(crate) mod bounds {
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

pub const CAPACITY_MODE_DESCRIPTION: &str = "What the other coordinates do while tau_max, tau_min, \
qdd_max and qdd_min of one coordinate are maximised: 0 free (a dynamometer test: every muscle at the \
force bound its moment arm points to); 1 they keep this step's inverse-dynamics torques (tau_*) or \
accelerations (qdd_*): how much more this joint can give while the task goes on (one LP each). The \
hip-axis and torque-ratio maxima use the same rule for the coordinates they leave out";

pub const CAPACITY_BOUNDS_NOTE: &str =
    "Muscle force bounds are the static optimisation's at this step \
(tendon parameter; current fiber velocities; strength and fatigue applied), with the passive fiber \
force added under tendon 0";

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

pub const CRITERION_DESCRIPTION: &str = "Muscle recruitment criterion of the static optimisation: \
1 sum F^2; 2 sum (F/F0)^2; 3 sum (F/A)^2 with A = F0/specific_tension; 4 min max F/F0 (the \
smallest level, then the least sum of squares among the forces within it, for uniqueness); \
5 sum a^p (p = activation_exponent; with tendon 0 and p = 2 this is OpenSim's \
StaticOptimization); 6 physiological: criterion 5 within the activations first-order \
activation dynamics can reach from the previous step's within the step";

pub const DYNAMICS_DESCRIPTION: &str = "What moves the leg: 0 inverse (the motion is the q, qd, qdd inputs or \
the foot contact's; muscle forces by static optimisation); 1 forward (the leg's coordinates, speeds, \
activations and, with tendon = 1, fiber lengths are states, integrated over each communication step \
under the excitation.* inputs, gravity, the foot.* load and the pelvis of the q, qd, qdd inputs (its \
acceleration held over the step); leg.q, leg.qd, leg.qdd and the muscle outputs are those of the \
state at the end of the step; q.* and qd.* of the leg are its initial state, read until the first \
step). Forward needs motion_input = 0, foot_load = 0 and no seat";

pub const TENDON_DESCRIPTION: &str = "Tendon model: 0 rigid (force = activation x active fiber force at \
full activation at the current fiber length and velocity; passive fiber force left out, as OpenSim's \
StaticOptimization); 1 compliant (fiber-tendon equilibrium at this step's muscle-tendon length and \
speed, the speed shared between tendon and fiber by their stiffnesses as OpenSim's equilibrateMuscles \
does, passive force included; force linear in activation between the equilibria at minimum and \
full activation)";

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
    // An output's dependencies: the inputs of the classes it depends on (the table's rows).
    let deps_of = |d: Deps| -> String {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Input && v.class.meets(d))
            .map(|(i, _)| (i + 1).to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    for initial in [false, true] {
        if initial {
            x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        }
        for (i, v) in vars.iter().enumerate() {
            let Some(d) = v.deps else {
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
                    deps_of(d)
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
