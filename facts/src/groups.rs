//! Muscle → functional group mapping for gait2392 and the per-group defaults of the
//! three-compartment model, each number with its source.
//!
//! A muscle belongs to exactly one group, chosen by its principal action in the gait2392
//! model (Delp et al. 1990); biarticular muscles go with the joint whose fatigue data fit
//! them best (hamstrings and gastrocnemii with the knee and ankle respectively, rectus
//! femoris with the knee extensors, sartorius with the hip flexors). The same group is
//! used for the three-compartment defaults and for `strength_scale`.

use std::fmt;

/// Functional muscle groups of the leg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MuscleGroup {
    HipFlexors,
    HipExtensors,
    HipAbductors,
    HipAdductors,
    HipExternalRotators,
    KneeExtensors,
    KneeFlexors,
    AnklePlantarflexors,
    AnkleDorsiflexors,
}

impl MuscleGroup {
    /// All groups, in index order.
    pub const ALL: [MuscleGroup; 9] = [
        MuscleGroup::HipFlexors,
        MuscleGroup::HipExtensors,
        MuscleGroup::HipAbductors,
        MuscleGroup::HipAdductors,
        MuscleGroup::HipExternalRotators,
        MuscleGroup::KneeExtensors,
        MuscleGroup::KneeFlexors,
        MuscleGroup::AnklePlantarflexors,
        MuscleGroup::AnkleDorsiflexors,
    ];
    pub const COUNT: usize = Self::ALL.len();

    /// Position in [`MuscleGroup::ALL`] (stable: FMU parameter tables index by it).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Snake-case name, as used for FMU variable names.
    pub fn name(self) -> &'static str {
        match self {
            MuscleGroup::HipFlexors => "hip_flexors",
            MuscleGroup::HipExtensors => "hip_extensors",
            MuscleGroup::HipAbductors => "hip_abductors",
            MuscleGroup::HipAdductors => "hip_adductors",
            MuscleGroup::HipExternalRotators => "hip_external_rotators",
            MuscleGroup::KneeExtensors => "knee_extensors",
            MuscleGroup::KneeFlexors => "knee_flexors",
            MuscleGroup::AnklePlantarflexors => "ankle_plantarflexors",
            MuscleGroup::AnkleDorsiflexors => "ankle_dorsiflexors",
        }
    }

    /// Every group's name, for messages: "hip_flexors, hip_extensors, ...".
    pub fn names() -> String {
        Self::ALL.map(|g| g.name()).join(", ")
    }

    pub fn from_name(name: &str) -> Option<MuscleGroup> {
        Self::ALL.iter().copied().find(|g| g.name() == name)
    }

    /// The joint whose published fatigue parameters this group uses.
    pub fn joint(self) -> Joint {
        match self {
            MuscleGroup::HipFlexors
            | MuscleGroup::HipExtensors
            | MuscleGroup::HipAbductors
            | MuscleGroup::HipAdductors
            | MuscleGroup::HipExternalRotators => Joint::Hip,
            MuscleGroup::KneeExtensors | MuscleGroup::KneeFlexors => Joint::Knee,
            MuscleGroup::AnklePlantarflexors | MuscleGroup::AnkleDorsiflexors => Joint::Ankle,
        }
    }

    /// Default three-compartment parameters for the group (see [`Joint::defaults`]).
    pub fn three_compartment_defaults(self) -> ThreeCompartmentParams {
        self.joint().defaults()
    }
}

impl fmt::Display for MuscleGroup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Joint regions for which fatigue parameters are published (or substituted, for the hip).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Joint {
    Hip,
    Knee,
    Ankle,
}

/// Parameters of the three-compartment controller model with rest recovery (3CC-r).
/// Rates in 1/s.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThreeCompartmentParams {
    /// Fatigue rate F (MA → MF).
    pub fatigue_rate: f64,
    /// Recovery rate R (MF → MR) while loaded.
    pub recovery_rate: f64,
    /// Rest multiplier r: recovery is r R while the target load is zero (Looft et al. 2018).
    pub rest_multiplier: f64,
    /// Controller gain L_D while recruiting (MA < TL).
    pub gain_develop: f64,
    /// Controller gain L_R while relaxing (MA ≥ TL).
    pub gain_relax: f64,
}

/// Xia & Frey-Law (2008), J Biomech 41:3046, controller gains L_D = L_R = 10 s⁻¹.
pub const XIA_GAIN: f64 = 10.0;

/// Looft, Herkert & Frey-Law (2018), J Biomech 77:16: rest multiplier r = 15, reported optimal
/// for the ankle, knee and elbow (r = 30 for hand/grip), as summarised in the abstract of
/// Looft & Frey-Law (2020), J Biomech 106:109762.
pub const LOOFT_REST_MULTIPLIER: f64 = 15.0;

impl Joint {
    /// Joint-specific F and R of Frey-Law, Looft & Heitsman (2012), J Biomech 45:1803,
    /// Table 1 (sustained isometric intensity–endurance-time fits):
    /// - ankle: F = 0.00589, R = 0.00058 s⁻¹;
    /// - knee:  F = 0.01500, R = 0.00149 s⁻¹;
    /// - hip: Frey-Law 2012 has no hip fit (its joints are shoulder, elbow, hand/grip, trunk,
    ///   knee, ankle, after the meta-analysis of Frey-Law & Avin 2010, which has no hip
    ///   curve). We use the same paper's "general" fit over all joints, F = 0.00970,
    ///   R = 0.00091 s⁻¹: it lies between the knee and ankle fits and is the fit meant for
    ///   an unlisted region (Looft et al. 2018 use it with r = 15 as their default).
    ///
    /// Provenance: the ankle values are in the paper's abstract (which pairs the extremes as
    /// F 0.00589 ankle … 0.0182 shoulder, R 0.00058 ankle … 0.00168 shoulder); the knee and
    /// general values are from a secondary transcription of Table 1 (MyoSuite's fatigue
    /// validation notes), the knee ones also given in the project brief.
    ///
    /// r = 15 (Looft et al. 2018) and L_D = L_R = 10 (Xia & Frey-Law 2008) for all.
    pub fn defaults(self) -> ThreeCompartmentParams {
        let (f, r) = match self {
            Joint::Ankle => (0.00589, 0.00058),
            Joint::Knee => (0.01500, 0.00149),
            Joint::Hip => (0.00970, 0.00091),
        };
        ThreeCompartmentParams {
            fatigue_rate: f,
            recovery_rate: r,
            rest_multiplier: LOOFT_REST_MULTIPLIER,
            gain_develop: XIA_GAIN,
            gain_relax: XIA_GAIN,
        }
    }
}

/// The leg coordinates whose moment arms [`group_by_moment_arms`] reads, in its order (with the
/// model's side suffix, `_r` or `_l`).
pub const GROUP_COORDINATES: [&str; 5] = [
    "hip_flexion",
    "hip_adduction",
    "hip_rotation",
    "knee_angle",
    "ankle_angle",
];

/// The group of a muscle gait2392 does not name, from its moment arms (m) about
/// [`GROUP_COORDINATES`] at the model's default pose, with OpenSim's signs (hip flexion,
/// adduction and internal rotation, knee extension and ankle dorsiflexion positive): the
/// coordinate of the largest |moment arm|, and its sign. Internal rotators go with the
/// abductors (gluteus medius and minimus and TFL are both in gait2392). `None` when no arm
/// reaches 0.1 mm or one is not finite.
///
/// On gait2392's own muscles this gives the name table's group for 38 of 43; where it
/// differs the muscle acts on two joints or two hip axes and the table chose by the fatigue
/// data (`tests/model/model_muscle_groups.rs` counts them).
pub fn group_by_moment_arms(arms: &[f64; 5]) -> Option<MuscleGroup> {
    use MuscleGroup::*;
    if arms.iter().any(|a| !a.is_finite()) {
        return None;
    }
    let (k, &a) = arms
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))?;
    if a.abs() < 1e-4 {
        return None;
    }
    let positive = a > 0.0;
    Some(match (k, positive) {
        (0, true) => HipFlexors,
        (0, false) => HipExtensors,
        (1, true) => HipAdductors,
        (1, false) => HipAbductors,
        (2, true) => HipAbductors,
        (2, false) => HipExternalRotators,
        (3, true) => KneeExtensors,
        (3, false) => KneeFlexors,
        (4, true) => AnkleDorsiflexors,
        _ => AnklePlantarflexors,
    })
}

/// The group of a gait2392 muscle, by its OpenSim name (with or without the `_r`/`_l` side
/// suffix). `None` for a name gait2392 does not have.
pub fn group_of(muscle: &str) -> Option<MuscleGroup> {
    use MuscleGroup::*;
    let base = muscle
        .strip_suffix("_r")
        .or_else(|| muscle.strip_suffix("_l"))
        .unwrap_or(muscle);
    Some(match base {
        // Iliopsoas and sartorius flex the hip (sartorius also flexes the knee, weakly).
        "iliacus" | "psoas" | "sar" => HipFlexors,
        "glut_max1" | "glut_max2" | "glut_max3" => HipExtensors,
        // Gluteus medius/minimus and TFL: the superior-gluteal abductors.
        "glut_med1" | "glut_med2" | "glut_med3" | "glut_min1" | "glut_min2" | "glut_min3"
        | "tfl" => HipAbductors,
        "add_long" | "add_brev" | "add_mag1" | "add_mag2" | "add_mag3" | "pect" | "grac" => {
            HipAdductors
        }
        "quad_fem" | "gem" | "peri" => HipExternalRotators,
        "rect_fem" | "vas_med" | "vas_int" | "vas_lat" => KneeExtensors,
        // Hamstrings: hip extensors too, but their fatigue data are knee-flexion data.
        "semimem" | "semiten" | "bifemlh" | "bifemsh" => KneeFlexors,
        // Triceps surae and the deep/lateral plantarflexors.
        "med_gas" | "lat_gas" | "soleus" | "tib_post" | "flex_dig" | "flex_hal" | "per_brev"
        | "per_long" => AnklePlantarflexors,
        "tib_ant" | "per_tert" | "ext_dig" | "ext_hal" => AnkleDorsiflexors,
        _ => return None,
    })
}
