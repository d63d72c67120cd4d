//! The leg: an immutable [`Model`] (read from the project's own JSON format, written by the
//! `.osim` importer of the `myofmu-opensim` crate, which the FMU does not contain) and a
//! preallocated per-instance [`Workspace`] that every evaluation writes into without
//! allocating (Pinocchio's Model/Data split).
//!
//! Conventions: SI units; OpenSim names for coordinates, bodies and muscles; the coordinate
//! order is the model's: the six pelvis coordinates first (`pelvis_tilt`, `pelvis_list`,
//! `pelvis_rotation`, `pelvis_tx`, `pelvis_ty`, `pelvis_tz`), then the seven leg coordinates
//! (`hip_flexion_r`, `hip_adduction_r`, `hip_rotation_r`, `knee_angle_r`, `ankle_angle_r`,
//! `subtalar_angle_r`, `mtp_angle_r`). Signs are OpenSim's (knee_angle negative in flexion in
//! gait2392, positive in Rajagopal et al. 2016). A joint's axis may follow a coordinate of
//! another joint (a coupler's dependent coordinate replaced by its function of the independent
//! one, [`Function::Coupled`]: Rajagopal's patella on the knee).

pub mod articulated_body;
pub mod dynamics;
pub mod foot_contact;
pub mod forward_dynamics;
pub mod functions;
pub mod kinematics;
pub mod mass_matrix;
mod muscle_groups;
pub mod path;
pub mod reactions;
mod workspace;
pub mod wrap;

use serde::{Deserialize, Serialize};

pub use articulated_body::ForwardWorkspace;
pub use foot_contact::{ContactSolution, ContactTarget, FootContact, Start};
pub use forward_dynamics::{ForwardError, MassMatrixWorkspace};
pub use functions::Function;
pub use workspace::{ExternalLoad, Workspace, MAX_LEG};

use crate::muscle::{Thelen, ThelenParams};

/// Each muscle's [`Thelen`] model, in model order, shared without copying.
pub type MuscleModels = std::sync::Arc<[Thelen]>;

/// Identifies the data format written under `data/`.
pub const FORMAT: &str = "myofmu-leg/1";

/// One leg with the pelvis as its (possibly moving) base.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Model {
    pub format: String,
    pub name: String,
    /// `"r"` or `"l"`.
    pub side: String,
    /// File the model was imported from (base name only).
    pub source: String,
    pub credits: String,
    /// Gravity in ground (m/s^2).
    pub gravity: [f64; 3],
    /// Bodies in chain order: `bodies[0]` is the pelvis; a parent always precedes its child.
    pub bodies: Vec<Body>,
    /// `joints[i]` moves `bodies[i]` relative to its parent (`joints[0]`: ground to pelvis).
    pub joints: Vec<Joint>,
    /// Pelvis coordinates (6) then leg coordinates, in joint order.
    pub coordinates: Vec<Coordinate>,
    pub muscles: Vec<Muscle>,
    /// Mass of the whole model the leg comes from (kg: every body of the .osim, the other leg
    /// and the torso included): what a subject's total mass scales against (`myofmu_opensim::scale`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whole_body_mass: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Body {
    pub name: String,
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub mass_center: [f64; 3],
    /// Inertia about the centre of mass in body axes: xx, yy, zz, xy, xz, yz (kg m^2).
    pub inertia: [f64; 6],
}

/// A rigid offset frame on a body: translation (m) and x-y-z body-fixed rotations (rad).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Offset {
    pub translation: [f64; 3],
    pub orientation: [f64; 3],
}

/// An OpenSim CustomJoint (a PinJoint is imported as one: its rotation about z, the rest 0).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Joint {
    pub name: String,
    /// Parent body index; `None` for ground.
    pub parent: Option<usize>,
    /// The frame F on the parent and the frame on the child that coincides with M.
    pub parent_offset: Offset,
    pub child_offset: Offset,
    /// rotation1..3 then translation1..3, as in the SpatialTransform.
    pub axes: [TransformAxis; 6],
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TransformAxis {
    /// Unit axis in the joint's parent frame F (rotations: see [`kinematics`]).
    pub axis: [f64; 3],
    /// Index into [`Model::coordinates`]; `None` for a constant axis.
    pub coordinate: Option<usize>,
    pub function: Function,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Coordinate {
    pub name: String,
    /// `[min, max]` (rad or m).
    pub range: [f64; 2],
    pub default_value: f64,
    /// Held at `default_value`, still ([`Model::hold_locked`]).
    pub locked: bool,
    /// Read and kept, with no effect on a step: OpenSim's tools set the coordinates of each
    /// frame without clamping them (clamping acts in its assembly and IK).
    pub clamped: bool,
    /// Rotational (rad) or translational (m).
    pub rotational: bool,
    /// Index of the joint it drives.
    pub joint: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Muscle {
    pub name: String,
    pub params: ThelenParams,
    pub path: Vec<PathPoint>,
    /// The fatigue group (`MuscleGroup::name`) of a muscle gait2392 does not name, as the
    /// importer chose it from the moment arms; absent for gait2392's own names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fatigue_group: Option<String>,
}

/// A point of a GeometryPath, attached to a body of the leg.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type")]
// Path points live in one Vec per muscle, read every step: inline beats boxing the big variant.
#[allow(clippy::large_enum_variant)]
pub enum PathPoint {
    /// OpenSim PathPoint.
    Fixed { body: usize, location: [f64; 3] },
    /// OpenSim ConditionalPathPoint: part of the path only while `coordinate` lies in `range`.
    Conditional {
        body: usize,
        location: [f64; 3],
        coordinate: usize,
        range: [f64; 2],
    },
    /// OpenSim MovingPathPoint: each location component a function of a coordinate.
    Moving {
        body: usize,
        /// x, y, z: (coordinate, function); a missing coordinate makes a constant component.
        location: [(Option<usize>, Function); 3],
    },
}

/// How far (rad or m, per second, per second squared) an input may be from a lock's held
/// value and still agree with it ([`Model::hold_locked`]).
pub const LOCK_TOLERANCE: f64 = 1e-9;

/// Number of pelvis coordinates that lead [`Model::coordinates`] (a fact of the model the
/// interface shares, `myofmu-facts`).
pub use myofmu_facts::PELVIS_DOF;

impl Model {
    /// Reads a model in the project's JSON format.
    pub fn from_json(text: &str) -> Result<Model, String> {
        let mut m: Model = serde_json::from_str(text).map_err(|e| format!("model data: {e}"))?;
        if m.format != FORMAT {
            return Err(format!(
                "model data: format {:?}, expected {FORMAT:?}",
                m.format
            ));
        }
        m.validate()?;
        // Spline coefficients are derived data, not stored.
        for j in &mut m.joints {
            for a in &mut j.axes {
                functions::rebuild(&mut a.function);
            }
        }
        for mu in &mut m.muscles {
            for p in &mut mu.path {
                if let PathPoint::Moving { location, .. } = p {
                    for (_, f) in location.iter_mut() {
                        functions::rebuild(f);
                    }
                }
            }
        }
        Ok(m)
    }

    /// The Thelen (2003) model of every muscle, built once and shared (read-only) by whatever
    /// needs it in one instance: the static optimisation and the capacity LPs take the same
    /// list, so their force bounds cannot come from differently built muscles.
    pub fn thelen_models(&self) -> MuscleModels {
        self.muscles
            .iter()
            .map(|m| Thelen::new(&m.params))
            .collect()
    }

    pub fn load(path: &std::path::Path) -> Result<Model, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Model::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("model serialises")
    }

    /// The leg coordinates (everything after the pelvis).
    pub fn leg_coordinates(&self) -> &[Coordinate] {
        &self.coordinates[PELVIS_DOF..]
    }

    pub fn n_coordinates(&self) -> usize {
        self.coordinates.len()
    }

    pub fn n_leg(&self) -> usize {
        self.coordinates.len() - PELVIS_DOF
    }

    /// Whether some joint's axis follows a coordinate of another joint (a coupler's
    /// dependent coordinate replaced by its function of the independent one, as the
    /// importer writes Rajagopal et al. 2016's patella).
    pub fn has_coupled_joint(&self) -> bool {
        self.joints.iter().enumerate().any(|(j, joint)| {
            joint
                .axes
                .iter()
                .any(|a| a.coordinate.is_some_and(|c| self.coordinates[c].joint != j))
        })
    }

    /// The coordinates the model locks, as bits (bit `c` for `coordinates[c]`).
    pub fn locked_mask(&self) -> u64 {
        self.coordinates
            .iter()
            .enumerate()
            .filter(|(_, c)| c.locked)
            .fold(0, |m, (i, _)| m | 1 << i)
    }

    /// Holds every locked coordinate at its default value with zero speed and acceleration,
    /// as OpenSim does: a Coordinate locked in the model is locked, when the system is built,
    /// at the value it then has (its default), and AnalyzeTool assembles every frame to that
    /// lock, so StaticOptimization and JointReaction see it there, still, whatever the motion
    /// file says. Returns the coordinates (bits) whose given value (and, with `rates`, speed
    /// or acceleration) was more than [`LOCK_TOLERANCE`] away from the held one.
    pub fn hold_locked(&self, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64], rates: bool) -> u64 {
        let mut overridden = 0;
        for (i, c) in self.coordinates.iter().enumerate() {
            if !c.locked {
                continue;
            }
            let off = |v: f64, held: f64| v.is_nan() || (v - held).abs() > LOCK_TOLERANCE;
            if off(q[i], c.default_value) || (rates && (off(qd[i], 0.0) || off(qdd[i], 0.0))) {
                overridden |= 1 << i;
            }
            (q[i], qd[i], qdd[i]) = (c.default_value, 0.0, 0.0);
        }
        overridden
    }

    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }

    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Structural checks, so a hand-edited data file fails early and clearly. The first
    /// failing check names the problem: sizes and side, the joint tree, the values' ranges,
    /// the muscle paths' indices, in that order.
    pub fn validate(&self) -> Result<(), String> {
        self.validate_sizes_and_side()?;
        self.validate_joint_tree()?;
        self.validate_values()?;
        self.validate_path_indices()
    }

    /// Bodies and joints paired, at most 64 bodies, a positive whole-body mass, the pelvis'
    /// coordinates and at most `MAX_LEG` more, and a side the names agree with.
    fn validate_sizes_and_side(&self) -> Result<(), String> {
        let nb = self.bodies.len();
        let nc = self.coordinates.len();
        if nb == 0 || self.joints.len() != nb {
            return Err(format!("{} bodies but {} joints", nb, self.joints.len()));
        }
        // The workspace keeps each body's ancestors as the bits of a u64.
        if nb > 64 {
            return Err(format!("{nb} bodies: at most 64 are supported"));
        }
        if let Some(w) = self
            .whole_body_mass
            .filter(|w| !(w.is_finite() && *w > 0.0))
        {
            return Err(format!("whole_body_mass {w}: it must be positive"));
        }
        if nc < PELVIS_DOF {
            return Err(format!(
                "{nc} coordinates; the pelvis alone has {PELVIS_DOF}"
            ));
        }
        // The side decides which femur the seat holds and which names the interface gives:
        // a left leg named as a right one would run with its seat silently off.
        let other = match self.side.as_str() {
            "r" => "l",
            "l" => "r",
            s => return Err(format!("side {s:?}: \"r\" or \"l\"")),
        };
        let sided = |suffix: &str| {
            self.bodies
                .iter()
                .map(|b| &b.name)
                .chain(self.coordinates.iter().map(|c| &c.name))
                .find(|n| n.ends_with(&format!("_{suffix}")))
        };
        if let (None, Some(name)) = (sided(&self.side), sided(other)) {
            return Err(format!(
                "side {:?}, but its bodies and coordinates are named for side {other:?} ({name}): \
                 set side to {other:?}, or import the other leg",
                self.side
            ));
        }
        if nc - PELVIS_DOF > MAX_LEG {
            return Err(format!(
                "{} leg coordinates: at most {MAX_LEG} are supported",
                nc - PELVIS_DOF
            ));
        }
        Ok(())
    }

    /// Each joint's parent precedes its body (ground only for the pelvis), and its axes'
    /// coordinates exist.
    fn validate_joint_tree(&self) -> Result<(), String> {
        let nc = self.coordinates.len();
        for (i, j) in self.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                if p >= i {
                    return Err(format!(
                        "joint {}: parent body {p} does not precede body {i}",
                        j.name
                    ));
                }
            } else if i != 0 {
                return Err(format!(
                    "joint {}: only the pelvis joint may have ground as parent",
                    j.name
                ));
            }
            for a in &j.axes {
                if a.coordinate.is_some_and(|c| c >= nc) {
                    return Err(format!("joint {}: coordinate index out of range", j.name));
                }
            }
        }
        Ok(())
    }

    /// Every number finite and within what any human leg could have (see [`finite`] and
    /// [`position`]), masses non-negative, coordinate ranges non-empty, functions valid.
    fn validate_values(&self) -> Result<(), String> {
        finite("gravity", &self.gravity)?;
        for b in &self.bodies {
            finite(
                &format!("body {}", b.name),
                &[&[b.mass][..], &b.inertia].concat(),
            )?;
            position(&format!("body {} mass_center", b.name), &b.mass_center)?;
            if b.mass < 0.0 {
                return Err(format!("body {}: negative mass {}", b.name, b.mass));
            }
        }
        for j in &self.joints {
            let o = [
                j.parent_offset.translation,
                j.parent_offset.orientation,
                j.child_offset.translation,
                j.child_offset.orientation,
            ]
            .concat();
            position(&format!("joint {}", j.name), &o)?;
            for a in &j.axes {
                finite(&format!("joint {} axis", j.name), &a.axis)?;
                a.function
                    .validate()
                    .map_err(|e| format!("joint {}: {e}", j.name))?;
            }
        }
        for c in &self.coordinates {
            finite(
                &format!("coordinate {}", c.name),
                &[c.range[0], c.range[1], c.default_value],
            )?;
            if c.range[0] > c.range[1] {
                return Err(format!(
                    "coordinate {}: range [{}, {}] is empty",
                    c.name, c.range[0], c.range[1]
                ));
            }
        }
        for m in &self.muscles {
            m.params
                .validate()
                .map_err(|e| format!("muscle {}: {e}", m.name))?;
            for p in &m.path {
                let at = format!("muscle {} path point", m.name);
                match p {
                    PathPoint::Fixed { location, .. } => position(&at, location)?,
                    PathPoint::Conditional {
                        location, range, ..
                    } => {
                        position(&at, location)?;
                        finite(&at, range)?
                    }
                    PathPoint::Moving { location, .. } => {
                        for (_, f) in location {
                            f.validate().map_err(|e| format!("{at}: {e}"))?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Each muscle has two path points or more, on bodies and coordinates that exist.
    fn validate_path_indices(&self) -> Result<(), String> {
        let (nb, nc) = (self.bodies.len(), self.coordinates.len());
        for m in &self.muscles {
            if m.path.len() < 2 {
                return Err(format!("muscle {}: fewer than two path points", m.name));
            }
            for p in &m.path {
                let (b, cs) = match p {
                    PathPoint::Fixed { body, .. } => (*body, vec![]),
                    PathPoint::Conditional {
                        body, coordinate, ..
                    } => (*body, vec![Some(*coordinate)]),
                    PathPoint::Moving { body, location } => {
                        (*body, location.iter().map(|l| l.0).collect())
                    }
                };
                if b >= nb || cs.iter().flatten().any(|&c| c >= nc) {
                    return Err(format!("muscle {}: path point index out of range", m.name));
                }
            }
        }
        Ok(())
    }
}

/// Finite, and within what any human leg could have (masses and inertias below 10^4):
/// beyond, squares of lengths overflow long before a muscle's equilibrium is solved.
fn finite(what: &str, v: &[f64]) -> Result<(), String> {
    v.iter()
        .all(|x| x.is_finite() && x.abs() <= 1e4)
        .then_some(())
        .ok_or_else(|| format!("{what}: a value is not finite or beyond 10^4"))
}

/// [`finite`], and a position within 100 m.
fn position(what: &str, v: &[f64]) -> Result<(), String> {
    finite(what, v)?;
    v.iter()
        .all(|x| x.abs() <= 100.0)
        .then_some(())
        .ok_or_else(|| format!("{what}: a position beyond 100 m"))
}
