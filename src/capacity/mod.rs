//! Dynamic capacity of the leg (Komura, Shinagawa and Kunii 1999, sections 5-8): the largest
//! joint torques, torques about a hip axis or in a ratio, angular accelerations, and foot
//! force and acceleration the muscles can produce at this step, each a linear program over
//! the muscle forces `f_min ≤ f ≤ f_max` (eq. 15).
//!
//! Use: build [`Capacity`] once from the [`Model`] (immutable), a [`CapacityWorkspace`] per
//! instance, and per step, after `model.evaluate(&mut ws, q, qd, qdd, &load)`:
//! 1. muscle force bounds into `cws.f_min`, `cws.f_max` (by [`Capacity::muscle_bounds`], by
//!    [`Capacity::bounds_from`] a static optimisation's, or your own), then
//! 2. [`Capacity::compute`] (or [`Capacity::compute_with`] the [`Contacts`] of the step),
//!    which fills `cws.out` and returns a [`CapacityStatus`].
//!
//! Each LP family is a function: `joint` (torques, hip axis, torque ratio), `acceleration`
//! (the step's dynamics, accelerations, acceleration ratio) and `foot` (foot force and
//! acceleration, the pad, the polygon), on the machinery of `lp`.
//!
//! Nothing allocates per step. Every LP goes through the bounded dual simplex in
//! [`simplex`], warm-started from its own basis of the previous step; Clarabel
//! (`solver::lp::maximise_linear`) is the reference it is tested against.
//!
//! Conventions: SI units; generalized forces in N m (the leg's coordinates are rotational);
//! coordinate order and signs as OpenSim's (`knee_angle_r` negative in flexion).

// Loops index several parallel per-coordinate arrays at once; ranges read clearer here.
#![allow(clippy::needless_range_loop)]

mod acceleration;
mod foot;
mod joint;
mod lp;

use crate::model::foot_contact::default_foot_point;
use crate::model::mass_matrix::MassMatrix;
use crate::model::{ExternalLoad, Model, MuscleModels, Workspace, MAX_LEG, PELVIS_DOF};
use crate::muscle::FiberVelocity;
use crate::solver::generators::{self, SLOTS};
use crate::solver::simplex::{Basis, DualSimplex, SimplexSettings, MAX_ROWS};
use crate::solver::SolveInfo;
use lp::{Lps, Task};
use nalgebra::Vector3;

/// What the other coordinates do while one coordinate's capacity is maximised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CapacityMode {
    /// 0: free (a dynamometer holds them): the LP separates per muscle, closed form.
    #[default]
    OthersFree = 0,
    /// 1: they keep this step's inverse-dynamics torques (torque capacity) or accelerations
    /// (acceleration capacity): one LP per coordinate and direction.
    KeepTask = 1,
}

crate::choices::integer_choices!(CapacityMode, "capacity_mode", "0 (others free) or 1 (keep the task)", {
    0 => OthersFree,
    1 => KeepTask,
});

/// How [`Capacity::muscle_bounds`] sets the fiber velocity of the compliant equilibrium.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FiberVelocityScheme {
    /// Zero fiber velocity (isometric; OpenSim `equilibrateMuscles` with zero speeds).
    Static,
    /// The path lengthening speed shared between tendon and fiber by their stiffnesses, as
    /// OpenSim's `equilibrateMuscles` does at non-zero speeds
    /// ([`FiberVelocity::StiffnessSplit`]); no state, so a still leg has static bounds.
    #[default]
    StiffnessSplit,
}

/// Parameters of the capacity computation (fixed during a run).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CapacitySettings {
    pub mode: CapacityMode,
    /// Cap on the foot force (N): near a singular posture (straight knee) the LP is
    /// unbounded; the cap is reported with `foot_singular`.
    pub foot_force_cap: f64,
    /// Cap on the foot acceleration (m/s²), for the same reason.
    pub foot_acceleration_cap: f64,
    /// The force feasible polygon in the sagittal plane ([`POLYGON_DIRECTIONS`] foot-force
    /// LPs a step) is computed.
    pub polygon: bool,
    pub simplex: SimplexSettings,
}

/// Directions of the sagittal force polygon: every 10 degrees.
pub const POLYGON_DIRECTIONS: usize = myofmu_facts::POLYGON_DIRECTIONS;

/// The pad LP's column generation stops when no generator of the Coulomb cone has a reduced
/// cost above this (the objective's coefficient is 1): the largest normal force is then
/// within this fraction of the exact cone's.
pub const PAD_CG_TOL: f64 = 1e-6;

pub use myofmu_facts::CAPACITY_LP_FAMILIES;

impl CapacitySettings {
    pub fn new(_model: &Model) -> CapacitySettings {
        CapacitySettings {
            mode: CapacityMode::OthersFree,
            foot_force_cap: 1e4,
            foot_acceleration_cap: 1e4,
            polygon: false,
            simplex: SimplexSettings::default(),
        }
    }
}

/// Directions asked for at this step (inputs; normalised inside).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CapacityInputs {
    /// Axis of the hip moment, pelvis frame (OpenSim's: x forward, y up, z right; for the
    /// right hip +z is flexion, +x adduction, +y internal rotation).
    pub hip_axis: [f64; 3],
    /// Ratio of the leg's generalized forces (Komura eq. 24-27), one per leg coordinate.
    pub torque_ratio: Vec<f64>,
    /// Ratio of the leg's accelerations (eq. 30-31).
    pub acceleration_ratio: Vec<f64>,
    /// Direction (ground) of the force the foot exerts on its surroundings, and of the foot
    /// point's acceleration.
    pub foot_direction: [f64; 3],
}

impl CapacityInputs {
    pub fn new(model: &Model) -> CapacityInputs {
        let nl = model.n_leg();
        let mut e0 = vec![0.0; nl];
        e0[0] = 1.0;
        CapacityInputs {
            hip_axis: [0.0, 0.0, 1.0],
            torque_ratio: e0.clone(),
            acceleration_ratio: e0,
            foot_direction: [0.0, -1.0, 0.0],
        }
    }
}

/// Results of one step. An LP that is infeasible (or fails) gives 0 and clears
/// `capacity_feasible`; one not asked for (a zero hip axis, ratio or foot direction) gives 0
/// and leaves it alone.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CapacityOutputs {
    /// Largest generalized force of each leg coordinate in the positive and negative sense
    /// (N m). Passive muscle force can make both the same sign.
    pub tau_max: Vec<f64>,
    pub tau_min: Vec<f64>,
    /// Largest moment about `hip_axis` at the hip centre (N m), the moment exactly along it.
    pub hip_axis_max_torque: f64,
    /// Largest `N` with generalized forces `N n`, `n` the normalised `torque_ratio` (N m).
    pub torque_ratio_max: f64,
    /// Largest angular accelerations (rad/s²) in each sense.
    pub qdd_max: Vec<f64>,
    pub qdd_min: Vec<f64>,
    /// Largest `Θ` with accelerations `Θ n`, `n` the normalised `acceleration_ratio`.
    pub qdd_ratio_max: f64,
    /// Largest force (N) the foot point can exert along `foot_direction`.
    pub foot_max_force: f64,
    /// Largest acceleration (m/s²) of the foot point along `foot_direction`, foot unloaded.
    pub foot_max_acceleration: f64,
    /// Largest normal force (N) the foot can press on the pad (`Contacts::pad`),
    /// the tangential part free in the Coulomb cone; 0 without a pad.
    pub pad_max_force: f64,
    /// Largest foot force (N) along each polygon direction (`polygon_direction`); zeros
    /// unless `CapacitySettings::polygon`.
    pub polygon: Vec<f64>,
    pub capacity_feasible: bool,
    /// Per LP family ([`CAPACITY_LP_FAMILIES`], [`Slot::family`]): one of its LPs was
    /// infeasible or failed this step.
    pub failed: [bool; CAPACITY_LP_FAMILIES.len()],
    /// The foot force or acceleration reached its cap (singular posture).
    pub foot_singular: bool,
}

/// Summary of a step's LPs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CapacityStatus {
    pub feasible: bool,
    pub foot_singular: bool,
    /// LPs solved, found infeasible, and failed (iteration limit, invalid data).
    pub lp_solved: u32,
    pub lp_infeasible: u32,
    pub lp_failed: u32,
    pub iterations: u32,
    pub warm_started: u32,
    /// The mass matrix was not positive definite (accelerations reported as 0).
    pub mass_matrix_failed: bool,
}

/// The LPs of a step, in slot order (each keeps its own warm-start basis).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    TauMax(usize),
    TauMin(usize),
    QddMax(usize),
    QddMin(usize),
    HipAxis,
    TorqueRatio,
    QddRatio,
    FootForce,
    FootAcceleration,
    /// Largest normal force on the pad, the tangential part free in the Coulomb cone.
    PadForce,
    /// Largest foot force along direction k of the sagittal polygon.
    Polygon(usize),
}

impl Slot {
    pub fn index(self, n_leg: usize) -> usize {
        match self {
            Slot::TauMax(c) => c,
            Slot::TauMin(c) => n_leg + c,
            Slot::QddMax(c) => 2 * n_leg + c,
            Slot::QddMin(c) => 3 * n_leg + c,
            Slot::HipAxis => 4 * n_leg,
            Slot::TorqueRatio => 4 * n_leg + 1,
            Slot::QddRatio => 4 * n_leg + 2,
            Slot::FootForce => 4 * n_leg + 3,
            Slot::FootAcceleration => 4 * n_leg + 4,
            Slot::PadForce => 4 * n_leg + 5,
            Slot::Polygon(k) => 4 * n_leg + 6 + k,
        }
    }

    pub fn count(n_leg: usize) -> usize {
        4 * n_leg + 6 + POLYGON_DIRECTIONS
    }

    /// Its family's index in `CAPACITY_LP_FAMILIES` (the `capacity.failed.<family>` outputs).
    pub fn family(self) -> usize {
        match self {
            Slot::TauMax(_) | Slot::TauMin(_) => 0,
            Slot::QddMax(_) | Slot::QddMin(_) => 1,
            Slot::HipAxis => 2,
            Slot::TorqueRatio => 3,
            Slot::QddRatio => 4,
            Slot::FootForce => 5,
            Slot::FootAcceleration => 6,
            Slot::PadForce => 7,
            Slot::Polygon(_) => 8,
        }
    }

    /// The slot at position `k` of [`Slot::index`] (`None` past the last).
    pub fn from_index(k: usize, n_leg: usize) -> Option<Slot> {
        let n = n_leg;
        Some(match k {
            k if k < n => Slot::TauMax(k),
            k if k < 2 * n => Slot::TauMin(k - n),
            k if k < 3 * n => Slot::QddMax(k - 2 * n),
            k if k < 4 * n => Slot::QddMin(k - 3 * n),
            k if k >= 4 * n + 6 => {
                let p = k - 4 * n - 6;
                return (p < POLYGON_DIRECTIONS).then_some(Slot::Polygon(p));
            }
            k => [
                Slot::HipAxis,
                Slot::TorqueRatio,
                Slot::QddRatio,
                Slot::FootForce,
                Slot::FootAcceleration,
                Slot::PadForce,
            ]
            .get(k - 4 * n)
            .copied()?,
        })
    }
}

/// The immutable part: sizes, the hip, the foot, and each muscle's Thelen model.
#[derive(Clone, Debug)]
pub struct Capacity {
    pub n_leg: usize,
    pub n_muscles: usize,
    /// Body whose joint is the hip (femur) and the foot body (calcn).
    pub femur: usize,
    pub foot: usize,
    pub muscles: MuscleModels,
    /// The leg coordinates the model locks (bits): no degree of freedom to exert or
    /// accelerate. Every LP leaves their rows out (their locks carry any moment there), their
    /// accelerations are zero, and their `tau_*`/`qdd_*` read 0.
    pub locked: u64,
}

/// Per-instance scratch and results.
#[derive(Clone, Debug)]
pub struct CapacityWorkspace {
    /// Muscle force bounds (N) the next [`Capacity::compute`] uses.
    pub f_min: Vec<f64>,
    pub f_max: Vec<f64>,
    pub out: CapacityOutputs,
    /// Per LP slot ([`Slot::index`]): what the last solve did.
    pub lp_info: Vec<SolveInfo>,
    /// Leg mass matrix (row-major, `n_leg²`) of the last step, and the bias
    /// `h = tau_id − M qdd` (N m): `M qdd + h = R f`.
    pub mass: MassMatrix,
    pub bias: Vec<f64>,
    /// Generalized forces without the external load (N m): `tau_id` plus the load mapped
    /// back through the foot Jacobian.
    pub tau_own: Vec<f64>,
    chol: MassMatrix,
    /// `M⁻¹ R` per muscle (column-major `n_leg × n_muscles`).
    g: Vec<f64>,
    bases: Vec<Basis>,
    /// The pad LP's generator angles at the end of the last step: with its basis, the warm
    /// start of the column generation (a basis means little over other columns).
    pad_angles: [f64; SLOTS],
    simplex: DualSimplex,
    record: Option<Slot>,
    recorded: Vec<f64>,
    recorded_ok: bool,
    a: Vec<f64>,
    b: [f64; MAX_ROWS],
    c: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// Where the leg meets its surroundings this step besides the load on the foot, given by
/// the caller to [`Capacity::compute_with`]: the foot point, the supports' share, the pad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contacts {
    /// Point on the foot (calcn frame, m) for the foot force and acceleration
    /// (`crate::model::foot_contact::default_foot_point` by default).
    pub foot_point: [f64; 3],
    /// Generalized force (N m) of supports other than the foot load (the seat under the
    /// thigh, as the static optimisation chose it): the muscles need only
    /// `tau_id − support` in every LP.
    pub support: [f64; MAX_LEG],
    /// The pad the foot presses; `None`: no pad LP.
    pub pad: Option<PadContact>,
}

impl Contacts {
    /// At `foot_point`, with no support and no pad.
    pub fn at(foot_point: [f64; 3]) -> Contacts {
        Contacts {
            foot_point,
            support: [0.0; MAX_LEG],
            pad: None,
        }
    }
}

/// A pad the foot presses: its normal (ground, unit) and friction coefficient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadContact {
    pub normal: [f64; 3],
    pub friction: f64,
}

impl CapacityWorkspace {
    /// The warm-start bases of every LP slot: part of what decides the next step's results
    /// to the last bit, so an FMU state saves them ([`CapacityWorkspace::set_bases`]).
    pub fn bases(&self) -> &[Basis] {
        &self.bases
    }

    /// Restores bases from [`CapacityWorkspace::bases`] of a workspace of the same model.
    pub fn set_bases(&mut self, bases: &[Basis]) {
        for (to, from) in self.bases.iter_mut().zip(bases) {
            to.copy_from(from);
        }
    }

    /// The pad LP's generator angles (rad), saved with the bases: its slot's basis refers to
    /// these columns.
    pub fn pad_angles(&self) -> &[f64; SLOTS] {
        &self.pad_angles
    }

    /// Restores the angles of [`CapacityWorkspace::pad_angles`].
    pub fn set_pad_angles(&mut self, angles: &[f64; SLOTS]) {
        self.pad_angles = *angles;
    }

    /// Asks the next [`Capacity::compute`] to keep the muscle forces of one LP's solution
    /// (e.g. the maximal-torque LP of the joint a subject exerts, to drive fatigue).
    pub fn record(&mut self, slot: Option<Slot>) {
        self.record = slot;
    }

    /// The muscle forces (N) of the recorded LP's optimum at the last step, or `None` when
    /// nothing was recorded or that LP had no optimum.
    pub fn recorded(&self) -> Option<&[f64]> {
        self.recorded_ok.then_some(&self.recorded[..])
    }

    /// Forgets every warm start (the next step starts cold).
    pub fn reset_bases(&mut self) {
        self.bases.iter_mut().for_each(Basis::invalidate);
        self.pad_angles = generators::initial_angles();
    }
}

impl Capacity {
    pub fn new(model: &Model) -> Capacity {
        Self::with_muscles(model, model.thelen_models())
    }

    /// With muscle models already built from `model` (e.g. shared with the static optimisation).
    pub fn with_muscles(model: &Model, muscles: MuscleModels) -> Capacity {
        let n_leg = model.n_leg();
        assert_eq!(
            muscles.len(),
            model.muscles.len(),
            "one muscle model per muscle"
        );
        assert!(n_leg <= MAX_LEG.min(MAX_ROWS), "too many leg coordinates");
        let femur = model
            .joints
            .iter()
            .position(|j| j.parent == Some(0))
            .expect("a joint on the pelvis (hip)");
        Capacity {
            n_leg,
            n_muscles: model.muscles.len(),
            femur,
            foot: model.foot_body(),
            muscles,
            locked: model.locked_mask() >> PELVIS_DOF,
        }
    }

    /// Whether the model locks leg coordinate `k`.
    fn is_locked(&self, k: usize) -> bool {
        self.locked & 1 << k != 0
    }

    /// Zeroes the Jacobian columns of the locked coordinates: no load moves them.
    fn drop_locked_columns(
        &self,
        jv: &mut [Vector3<f64>; MAX_LEG],
        jw: &mut [Vector3<f64>; MAX_LEG],
    ) {
        for l in (0..self.n_leg).filter(|&l| self.locked & 1 << l != 0) {
            jv[l] = Vector3::zeros();
            jw[l] = Vector3::zeros();
        }
    }

    pub fn workspace(&self) -> CapacityWorkspace {
        let (nl, nm) = (self.n_leg, self.n_muscles);
        // The muscles and the LPs' extra columns (one scalar, or the pad's generators).
        let nv = nm + SLOTS;
        CapacityWorkspace {
            f_min: vec![0.0; nm],
            f_max: vec![0.0; nm],
            out: CapacityOutputs {
                tau_max: vec![0.0; nl],
                tau_min: vec![0.0; nl],
                qdd_max: vec![0.0; nl],
                qdd_min: vec![0.0; nl],
                polygon: vec![0.0; POLYGON_DIRECTIONS],
                ..Default::default()
            },
            lp_info: vec![SolveInfo::default(); Slot::count(nl)],
            mass: [0.0; MAX_LEG * MAX_LEG],
            bias: vec![0.0; nl],
            tau_own: vec![0.0; nl],
            chol: [0.0; MAX_LEG * MAX_LEG],
            g: vec![0.0; nl * nm],
            bases: vec![Basis::new(nv); Slot::count(nl)],
            pad_angles: generators::initial_angles(),
            simplex: DualSimplex::new(nv),
            record: None,
            recorded: vec![0.0; nm],
            recorded_ok: false,
            a: vec![0.0; MAX_ROWS * nv],
            b: [0.0; MAX_ROWS],
            c: vec![0.0; nv],
            lower: vec![0.0; nv],
            upper: vec![0.0; nv],
        }
    }

    /// Compliant-tendon force bounds (Komura eq. 14-15) at the muscle-tendon lengths and
    /// speeds in `ws`, at activation 1 and the minimum activation, scaled per muscle by
    /// `strength` (1 = fresh; fatigue below 1), into `cws.f_min`, `cws.f_max`.
    pub fn muscle_bounds(
        &self,
        ws: &Workspace,
        scheme: FiberVelocityScheme,
        strength: &[f64],
        cws: &mut CapacityWorkspace,
    ) {
        assert_eq!(strength.len(), self.n_muscles);
        for (i, m) in self.muscles.iter().enumerate() {
            let vel = match scheme {
                FiberVelocityScheme::Static => FiberVelocity::Zero,
                FiberVelocityScheme::StiffnessSplit => FiberVelocity::StiffnessSplit(ws.speed[i]),
            };
            let b = m.compliant_bounds(ws.length[i], vel, strength[i]);
            cws.f_min[i] = b.f_min;
            cws.f_max[i] = b.f_max;
        }
    }

    /// The force bounds of a static optimisation's muscles (its `fmin`, `fmax`) into
    /// `cws.f_min`, `cws.f_max`, so strength and fatigue act on both alike. `passive`: the
    /// muscles' strengths when those bounds leave the passive fiber force out (the rigid
    /// tendon, as OpenSim's), which the capacity keeps.
    pub fn bounds_from(
        &self,
        ws: &Workspace,
        f_min: &[f64],
        f_max: &[f64],
        passive: Option<&[f64]>,
        cws: &mut CapacityWorkspace,
    ) {
        for i in 0..self.n_muscles {
            let p = match passive {
                Some(strength) => strength[i] * self.muscles[i].rigid_passive_force(ws.length[i]),
                None => 0.0,
            };
            cws.f_min[i] = f_min[i] + p;
            cws.f_max[i] = f_max[i] + p;
        }
    }

    /// All capacities of this step at the model's default foot point, with no support but the
    /// load and no pad ([`Capacity::compute_with`]).
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &self,
        model: &Model,
        ws: &Workspace,
        load: &ExternalLoad,
        inputs: &CapacityInputs,
        settings: &CapacitySettings,
        qdd: &[f64],
        cws: &mut CapacityWorkspace,
    ) -> CapacityStatus {
        let contacts = Contacts::at(default_foot_point(model));
        self.compute_with(model, ws, load, &contacts, inputs, settings, qdd, cws)
    }

    /// All capacities of this step. `ws` must hold `model.evaluate(.., &load)` of the step;
    /// the bounds are `cws.f_min`, `cws.f_max`; `contacts` where else the leg meets its
    /// surroundings; `qdd`
    /// all coordinates' accelerations of the step (as given to `evaluate`). The LP families
    /// one after the other, on the dynamics of the step. Allocates nothing.
    // The step's data come as separate borrows so the FMU can keep them in its own buffers.
    #[allow(clippy::too_many_arguments)]
    pub fn compute_with(
        &self,
        model: &Model,
        ws: &Workspace,
        load: &ExternalLoad,
        contacts: &Contacts,
        inputs: &CapacityInputs,
        settings: &CapacitySettings,
        qdd: &[f64],
        cws: &mut CapacityWorkspace,
    ) -> CapacityStatus {
        let (nl, nm) = (self.n_leg, self.n_muscles);
        assert!(
            ws.tau.len() == nl && ws.length.len() == nm && qdd.len() == nl + PELVIS_DOF,
            "workspace does not match the capacity model"
        );
        let qdd_leg = &qdd[PELVIS_DOF..];
        let mut task = Task::new(self, ws, contacts);
        let mut lps = Lps {
            nl,
            nm,
            r: &ws.moment_arm,
            sset: settings.simplex,
            cws,
            st: CapacityStatus {
                feasible: true,
                ..Default::default()
            },
        };
        lps.clear();
        joint::closed_form_torques(self, &mut lps, &mut task, settings);
        let mut jac = acceleration::dynamics(self, model, ws, load, qdd_leg, &mut lps, &mut task);
        if settings.mode == CapacityMode::KeepTask {
            joint::keep_task_torques(&mut lps, &task);
            acceleration::keep_task_accelerations(&mut lps, &task, qdd_leg);
        }
        joint::hip_axis(self, &mut lps, &task, ws, inputs, settings);
        joint::torque_ratio(&mut lps, &task, inputs);
        acceleration::qdd_ratio(&mut lps, &task, inputs);
        let f = foot::foot(self, model, ws, inputs, &contacts.foot_point, &mut jac);
        lps.cws.out.foot_singular = false;
        foot::foot_force(&mut lps, &task, &f, &jac, settings);
        foot::foot_acceleration(self, &mut lps, &task, ws, &f, &jac, settings);
        foot::pad_force(&mut lps, &task, ws, &jac, contacts.pad, settings);
        foot::polygon(&mut lps, &task, ws, &jac, settings);
        lps.st.foot_singular = lps.cws.out.foot_singular;
        lps.cws.out.capacity_feasible = lps.st.feasible;
        lps.st
    }
}

/// Direction k of the sagittal force polygon (ground, unit), `pelvis` the pelvis rotation:
/// 10 k degrees from the pelvis' forward axis made horizontal, turning up about the pelvis
/// z axis (0 forward, 90 up, 270 down for an upright pelvis).
pub fn polygon_direction(pelvis: &nalgebra::Matrix3<f64>, k: usize) -> Vector3<f64> {
    let z = pelvis.column(2).into_owned();
    let x = pelvis.column(0).into_owned();
    let mut h = Vector3::new(x[0], 0.0, x[2]);
    if h.norm() < 1e-9 {
        h = Vector3::x();
    }
    // Forward in the sagittal plane (normal to z), then up in it.
    let f = (h - h.dot(&z) * z).normalize();
    let u = z.cross(&f);
    let a = (k as f64 * 360.0 / POLYGON_DIRECTIONS as f64).to_radians();
    a.cos() * f + a.sin() * u
}

/// Tangents of a pad with unit normal `n`, `z` the pelvis z axis: the lateral one along z
/// (made normal to n; ground x when n lies along z) and the sagittal one, `lat × n`.
pub fn pad_tangents(n: &Vector3<f64>, z: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let mut lat = z - z.dot(n) * n;
    if lat.norm() < 1e-9 {
        lat = Vector3::x() - Vector3::x().dot(n) * n;
    }
    let lat = lat.normalize();
    (lat.cross(n), lat)
}

#[cfg(test)]
mod tests {
    use super::Slot;

    #[test]
    fn slot_index_round_trips() {
        let n = 7;
        for k in 0..Slot::count(n) {
            let s = Slot::from_index(k, n).expect("a slot");
            assert_eq!(s.index(n), k, "{s:?}");
        }
        assert_eq!(Slot::from_index(Slot::count(n), n), None);
    }
}
