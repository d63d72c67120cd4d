//! Dynamic capacity of the leg (Komura, Shinagawa and Kunii 1999, sections 5-8): the largest
//! joint torques, torques about a hip axis or in a ratio, angular accelerations, and foot
//! force and acceleration the muscles can produce at this step, each a linear program over
//! the muscle forces `f_min ≤ f ≤ f_max` (eq. 15).
//!
//! Use: build [`Capacity`] once from the [`Model`] (immutable), a [`CapacityWorkspace`] per
//! instance, and per step, after `model.evaluate(&mut ws, q, qd, qdd, &load)`:
//! 1. muscle force bounds into `cws.f_min`, `cws.f_max` (by [`Capacity::muscle_bounds`] or
//!    your own, e.g. with fatigue), then
//! 2. [`Capacity::compute`], which fills `cws.out` and returns a [`CapacityStatus`].
//!
//! Nothing allocates per step. Every LP goes through the bounded dual simplex in
//! [`simplex`], warm-started from its own basis of the previous step; Clarabel
//! (`solver::lp::maximise_linear`) is the reference it is tested against.
//!
//! Conventions: SI units; generalized forces in N m (the leg's coordinates are rotational);
//! coordinate order and signs as OpenSim's (`knee_angle_r` negative in flexion).

// Loops index several parallel per-coordinate arrays at once; ranges read clearer here.
#![allow(clippy::needless_range_loop)]

pub mod dynamics;

use crate::model::{ExternalLoad, Model, MuscleModels, Workspace, PELVIS_DOF};
use crate::muscle::FiberVelocity;
use crate::solver::generators::{self, SLOTS};
use crate::solver::simplex::{Basis, DualSimplex, Lp, SimplexSettings, MAX_ROWS};
use crate::solver::{SolveInfo, Status};
use dynamics::{cholesky, cholesky_solve, mass_matrix, point_jacobian, MassMatrix, MAX_LEG};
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
    /// Point on the foot (calcn frame, m) for the foot force and acceleration.
    pub foot_point: [f64; 3],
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

pub use myofmu_facts::{CAPACITY_LP_FAMILIES, FOOT_POINT_R};

/// [`FOOT_POINT_R`], mirrored for a left leg.
pub fn default_foot_point(model: &Model) -> [f64; 3] {
    myofmu_facts::default_foot_point(&model.side)
}

impl CapacitySettings {
    pub fn new(model: &Model) -> CapacitySettings {
        CapacitySettings {
            mode: CapacityMode::OthersFree,
            foot_point: default_foot_point(model),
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
    /// Largest normal force (N) the foot can press on the pad (`CapacityWorkspace::pad`),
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
    /// Generalized force (N m) of supports other than the foot load, set by the caller for
    /// the step (the seat under the thigh, as the static optimisation chose it): the muscles
    /// need only `tau_id − support` in every LP. Zero by default.
    pub support: [f64; MAX_LEG],
    /// The pad the foot presses, set by the caller for the step: its normal (ground, unit)
    /// and friction coefficient; `None`: no pad LP.
    pub pad: Option<([f64; 3], f64)>,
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

/// Box of an LP's scalar variable from a range the constraints already imply (so it never
/// cuts the optimum), widened so rounding cannot make it bind.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    let w = 1e-3 * (hi - lo).abs().max(lo.abs()).max(hi.abs()) + 1e-6;
    (lo - w, hi + w)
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
            support: [0.0; MAX_LEG],
            pad: None,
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

    /// All capacities of this step. `ws` must hold `model.evaluate(.., &load)` of the step;
    /// the bounds are `cws.f_min`, `cws.f_max`; `qdd` all coordinates' accelerations of the
    /// step (as given to `evaluate`). Allocates nothing.
    // The step's data come as separate borrows so the FMU can keep them in its own buffers.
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
        let (nl, nm) = (self.n_leg, self.n_muscles);
        assert!(
            ws.tau.len() == nl && ws.length.len() == nm && qdd.len() == nl + PELVIS_DOF,
            "workspace does not match the capacity model"
        );
        let mut st = CapacityStatus {
            feasible: true,
            ..Default::default()
        };
        let r = &ws.moment_arm;
        let qdd_leg = &qdd[PELVIS_DOF..];
        let locked = |k: usize| self.locked & 1 << k != 0;
        // The rows of every LP: the coordinates free to move.
        let mut free = [0usize; MAX_LEG];
        let mut nf = 0;
        for k in (0..nl).filter(|&k| !locked(k)) {
            free[nf] = k;
            nf += 1;
        }
        let free = &free[..nf];
        // What the muscles must produce: inverse dynamics less the supports' share (nothing
        // at a locked coordinate: its lock's).
        let mut tau = [0.0; MAX_LEG];
        for &k in free {
            tau[k] = ws.tau[k] - cws.support[k];
        }
        // Slots not solved this step (mode 0's closed forms) read `Unsolved`.
        cws.lp_info
            .iter_mut()
            .for_each(|i| *i = SolveInfo::default());
        cws.out.failed = [false; CAPACITY_LP_FAMILIES.len()];

        // Mode 0: each muscle at the bound its moment arm points to (closed form).
        for c in 0..nl {
            let (mut hi, mut lo) = (0.0, 0.0);
            for i in 0..nm {
                let (a, b) = (r[i * nl + c] * cws.f_max[i], r[i * nl + c] * cws.f_min[i]);
                hi += a.max(b);
                lo += a.min(b);
            }
            (cws.out.tau_max[c], cws.out.tau_min[c]) =
                if locked(c) { (0.0, 0.0) } else { (hi, lo) };
        }
        cws.recorded_ok = false;
        if let Some(Slot::TauMax(c) | Slot::TauMin(c)) = cws
            .record
            .filter(|_| settings.mode == CapacityMode::OthersFree)
        {
            let sign = if matches!(cws.record, Some(Slot::TauMax(_))) {
                1.0
            } else {
                -1.0
            };
            if c < nl {
                for i in 0..nm {
                    let up = sign * r[i * nl + c] * (cws.f_max[i] - cws.f_min[i]) > 0.0;
                    cws.recorded[i] = if up { cws.f_max[i] } else { cws.f_min[i] };
                }
                cws.recorded_ok = true;
            }
        }
        // Implied ranges of mode 0, kept for the LP variable boxes below.
        let mut tmax0 = [0.0; MAX_LEG];
        let mut tmin0 = [0.0; MAX_LEG];
        tmax0[..nl].copy_from_slice(&cws.out.tau_max);
        tmin0[..nl].copy_from_slice(&cws.out.tau_min);

        // Dynamics: M, h = tau_id − M qdd, tau_own (load removed), G = M⁻¹ R.
        mass_matrix(model, ws, &mut cws.mass);
        // A locked coordinate does not move: the free coordinates' dynamics are the block of
        // M on them (qdd = 0 there and the lock takes the rest), an identity block keeps M's
        // shape.
        for l in (0..nl).filter(|&l| locked(l)) {
            for j in 0..nl {
                cws.mass[l * nl + j] = 0.0;
                cws.mass[j * nl + l] = 0.0;
            }
            cws.mass[l * nl + l] = 1.0;
        }
        for k in 0..nl {
            let mq: f64 = (0..nl).map(|j| cws.mass[k * nl + j] * qdd_leg[j]).sum();
            cws.bias[k] = tau[k] - mq;
        }
        let foot_st = &ws.bodies[self.foot];
        let mut jv = [Vector3::zeros(); MAX_LEG];
        let mut jw = [Vector3::zeros(); MAX_LEG];
        cws.tau_own.copy_from_slice(&tau[..nl]);
        // The point whose Jacobian `jv`, `jw` hold: the foot LPs below reuse it when the load
        // is applied at the foot point itself (a pad).
        let mut jacobian_at = None;
        if *load != ExternalLoad::default() {
            let p = Vector3::from(load.point);
            point_jacobian(model, ws, self.foot, &p, &mut jv, &mut jw);
            self.drop_locked_columns(&mut jv, &mut jw);
            jacobian_at = Some(p);
            let (f, t) = (Vector3::from(load.force), Vector3::from(load.torque));
            for k in 0..nl {
                cws.tau_own[k] += jv[k].dot(&f) + jw[k].dot(&t);
            }
        }
        cws.chol = cws.mass;
        let mass_ok = cholesky(&mut cws.chol, nl);
        st.mass_matrix_failed = !mass_ok;
        if mass_ok {
            // G = M⁻¹ R through M⁻¹ itself: n_leg solves and a product, where a solve per
            // muscle (43 against 7) spent most of its time dividing.
            let mut minv = [0.0; MAX_LEG * MAX_LEG];
            for c in 0..nl {
                let mut e = [0.0; MAX_LEG];
                e[c] = 1.0;
                cholesky_solve(&cws.chol, nl, &mut e[..nl]);
                for k in 0..nl {
                    minv[k * nl + c] = e[k];
                }
            }
            for i in 0..nm {
                let ri = &r[i * nl..(i + 1) * nl];
                let g = &mut cws.g[i * nl..(i + 1) * nl];
                for k in 0..nl {
                    let row = &minv[k * nl..(k + 1) * nl];
                    g[k] = if locked(k) {
                        0.0
                    } else {
                        row.iter().zip(ri).map(|(a, b)| a * b).sum()
                    };
                }
            }
        }
        // Mode 0 accelerations: qdd = G f − M⁻¹ h, each muscle at its best bound.
        let mut minv_h = [0.0; MAX_LEG];
        minv_h[..nl].copy_from_slice(&cws.bias);
        let mut qmax0 = [0.0; MAX_LEG];
        let mut qmin0 = [0.0; MAX_LEG];
        if mass_ok {
            cholesky_solve(&cws.chol, nl, &mut minv_h[..nl]);
            for c in 0..nl {
                let (mut hi, mut lo) = (-minv_h[c], -minv_h[c]);
                for i in 0..nm {
                    let g = cws.g[i * nl + c];
                    let (a, b) = (g * cws.f_max[i], g * cws.f_min[i]);
                    hi += a.max(b);
                    lo += a.min(b);
                }
                qmax0[c] = hi;
                qmin0[c] = lo;
            }
        }
        cws.out.qdd_max[..nl].copy_from_slice(&qmax0[..nl]);
        cws.out.qdd_min[..nl].copy_from_slice(&qmin0[..nl]);
        if !mass_ok {
            st.feasible = false;
        }

        let sset = settings.simplex;
        // One simplex solve of slot's LP in `cws` (`same`: leading columns unchanged since
        // the previous LP, the polygon's), without the step's accounting.
        let solve = |cws: &mut CapacityWorkspace, slot: Slot, m: usize, n: usize, same: usize| {
            let lp = Lp {
                m,
                n,
                a: &cws.a[..m * n],
                b: &cws.b[..m],
                c: &cws.c[..n],
                lower: &cws.lower[..n],
                upper: &cws.upper[..n],
            };
            cws.simplex
                .solve_same_prefix(&lp, &mut cws.bases[slot.index(nl)], &sset, same)
        };
        // The step's accounting of a slot's solve (its outcome, the recorded forces).
        let account = |cws: &mut CapacityWorkspace,
                       st: &mut CapacityStatus,
                       slot: Slot,
                       info: SolveInfo|
         -> Option<f64> {
            let k = slot.index(nl);
            cws.lp_info[k] = info;
            st.iterations += info.iterations;
            st.warm_started += info.warm_started as u32;
            match info.status {
                Status::Solved => {
                    if cws.record == Some(slot) {
                        cws.recorded.copy_from_slice(&cws.simplex.x[..nm]);
                        cws.recorded_ok = true;
                    }
                    st.lp_solved += 1;
                    Some(info.objective)
                }
                Status::Infeasible => {
                    st.lp_infeasible += 1;
                    st.feasible = false;
                    cws.out.failed[slot.family()] = true;
                    None
                }
                _ => {
                    st.lp_failed += 1;
                    st.feasible = false;
                    cws.out.failed[slot.family()] = true;
                    None
                }
            }
        };
        let run_same = |cws: &mut CapacityWorkspace,
                        st: &mut CapacityStatus,
                        slot: Slot,
                        m: usize,
                        n: usize,
                        same: usize|
         -> Option<f64> {
            let info = solve(cws, slot, m, n, same);
            account(cws, st, slot, info)
        };
        let run = |cws: &mut CapacityWorkspace,
                   st: &mut CapacityStatus,
                   slot: Slot,
                   m: usize,
                   n: usize| run_same(cws, st, slot, m, n, 0);
        let skip = |cws: &mut CapacityWorkspace, st: &mut CapacityStatus, slot: Slot| {
            cws.lp_info[slot.index(nl)] = SolveInfo {
                status: Status::Infeasible,
                ..Default::default()
            };
            st.lp_infeasible += 1;
            st.feasible = false;
            cws.out.failed[slot.family()] = true;
        };
        // Muscle columns into rows `rows` of A (row-major selection, column-major storage)
        // and the muscle boxes; `extra` more columns follow, filled by the caller.
        let fill_muscles = |cws: &mut CapacityWorkspace, rows: &[usize], extra: usize| {
            let m = rows.len();
            for i in 0..nm {
                for (kk, &k) in rows.iter().enumerate() {
                    cws.a[i * m + kk] = r[i * nl + k];
                }
                cws.lower[i] = cws.f_min[i];
                cws.upper[i] = cws.f_max[i];
                cws.c[i] = 0.0;
            }
            for j in nm..nm + extra {
                cws.c[j] = 0.0;
            }
        };
        if settings.mode == CapacityMode::KeepTask {
            // Torque of c with the others at tau_id: rows k ≠ c.
            for &c in free {
                let mut rows = [0usize; MAX_LEG];
                let mut m = 0;
                for &k in free.iter().filter(|&&k| k != c) {
                    rows[m] = k;
                    cws.b[m] = tau[k];
                    m += 1;
                }
                for (sign, slot) in [(1.0, Slot::TauMax(c)), (-1.0, Slot::TauMin(c))] {
                    fill_muscles(cws, &rows[..m], 0);
                    for i in 0..nm {
                        cws.c[i] = sign * r[i * nl + c];
                    }
                    let v = run(cws, &mut st, slot, m, nm).map_or(0.0, |v| sign * v);
                    if sign > 0.0 {
                        cws.out.tau_max[c] = v;
                    } else {
                        cws.out.tau_min[c] = v;
                    }
                }
            }
            // Acceleration of c with the others at this step's: R f − M_c a = h + Σ M_j qdd_j.
            for &c in free {
                for (sign, slot) in [(1.0, Slot::QddMax(c)), (-1.0, Slot::QddMin(c))] {
                    if !mass_ok {
                        skip(cws, &mut st, slot);
                        continue;
                    }
                    fill_muscles(cws, free, 1);
                    for (kk, &k) in free.iter().enumerate() {
                        cws.a[nm * nf + kk] = -cws.mass[k * nl + c];
                        let other: f64 = (0..nl)
                            .filter(|&j| j != c)
                            .map(|j| cws.mass[k * nl + j] * qdd_leg[j])
                            .sum();
                        cws.b[kk] = cws.bias[k] + other;
                    }
                    let (lo, hi) = widen(qmin0[c], qmax0[c]);
                    cws.lower[nm] = lo;
                    cws.upper[nm] = hi;
                    cws.c[nm] = sign;
                    let v = run(cws, &mut st, slot, nf, nm + 1).map_or(0.0, |v| sign * v);
                    if sign > 0.0 {
                        cws.out.qdd_max[c] = v;
                    } else {
                        cws.out.qdd_min[c] = v;
                    }
                }
            }
        }

        // Scalar `s` times direction `g` must equal the muscles' generalized forces; its box
        // is where every s g_k lies within the mode-0 range of k.
        let scalar_box = |g: &[f64], lo0: &[f64], hi0: &[f64]| -> Option<(f64, f64)> {
            let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if gmax.is_nan() || gmax <= 0.0 {
                return None;
            }
            let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
            for k in 0..g.len() {
                if g[k].abs() > 1e-9 * gmax {
                    let (a, b) = (lo0[k] / g[k], hi0[k] / g[k]);
                    lo = lo.max(a.min(b));
                    hi = hi.min(a.max(b));
                }
            }
            (lo <= hi).then(|| widen(lo, hi))
        };

        // LP with one scalar column: R_rows f − s g_rows = b_rows, maximise s within `bx`.
        // Not `requested` (a zero axis, ratio or direction): 0, left `Unsolved`, and the step
        // stays feasible; requested with no box: infeasible.
        #[allow(clippy::too_many_arguments)]
        let scalar_lp = |cws: &mut CapacityWorkspace,
                         st: &mut CapacityStatus,
                         slot: Slot,
                         requested: bool,
                         rows: &[usize],
                         g: &[f64; MAX_LEG],
                         b: &[f64; MAX_LEG],
                         bx: Option<(f64, f64)>|
         -> f64 {
            if !requested {
                return 0.0;
            }
            let Some((lo, hi)) = bx else {
                skip(cws, st, slot);
                return 0.0;
            };
            let m = rows.len();
            fill_muscles(cws, rows, 1);
            for (kk, &k) in rows.iter().enumerate() {
                cws.a[nm * m + kk] = -g[k];
                cws.b[kk] = b[k];
            }
            cws.lower[nm] = lo;
            cws.upper[nm] = hi;
            cws.c[nm] = 1.0;
            run(cws, st, slot, m, nm + 1).unwrap_or(0.0)
        };

        // Moment s e about the hip centre: the hip coordinates' generalized forces are
        // w_k · e s (w_k the joint's partial angular velocities; no translation there).
        {
            let mut g = [0.0; MAX_LEG];
            let mut b = [0.0; MAX_LEG];
            let mut hip_rows = [0usize; MAX_LEG];
            let mut nh = 0;
            let e = Vector3::from(inputs.hip_axis);
            let en = e.norm();
            if en > 0.0 && en.is_finite() {
                let eg = ws.bodies[0].rot * (e / en);
                let hip = &ws.joints[self.femur];
                for k in 0..hip.n {
                    if hip.coord[k] >= PELVIS_DOF && !locked(hip.coord[k] - PELVIS_DOF) {
                        let c = hip.coord[k] - PELVIS_DOF;
                        g[c] = hip.w[k].dot(&eg);
                        hip_rows[nh] = c;
                        nh += 1;
                    }
                }
            }
            let keep = settings.mode == CapacityMode::KeepTask;
            for k in 0..nl {
                if keep && !hip_rows[..nh].contains(&k) {
                    b[k] = tau[k];
                }
            }
            let rows: &[usize] = if keep { free } else { &hip_rows[..nh] };
            let bx = if nh > 0 {
                scalar_box(&g[..nl], &tmin0[..nl], &tmax0[..nl])
            } else {
                None
            };
            let requested = nh > 0;
            cws.out.hip_axis_max_torque =
                scalar_lp(cws, &mut st, Slot::HipAxis, requested, rows, &g, &b, bx);
        }

        // Generalized forces N n over the free coordinates (eq. 24-27; a locked one's share
        // is its lock's).
        {
            let mut g = [0.0; MAX_LEG];
            let ok = inputs.torque_ratio.len() == nl;
            let nn = free_norm(&inputs.torque_ratio, free);
            let ok = ok && nn > 0.0 && nn.is_finite();
            if ok {
                for &k in free {
                    g[k] = inputs.torque_ratio[k] / nn;
                }
            }
            let bx = if ok {
                scalar_box(&g[..nl], &tmin0[..nl], &tmax0[..nl])
            } else {
                None
            };
            cws.out.torque_ratio_max = scalar_lp(
                cws,
                &mut st,
                Slot::TorqueRatio,
                ok,
                free,
                &g,
                &[0.0; MAX_LEG],
                bx,
            );
        }

        // Accelerations Θ n (eq. 30-31): R f − Θ M n = h.
        {
            let mut n = [0.0; MAX_LEG];
            let mut g = [0.0; MAX_LEG];
            let mut b = [0.0; MAX_LEG];
            let sized = inputs.acceleration_ratio.len() == nl;
            let nn = if sized {
                free_norm(&inputs.acceleration_ratio, free)
            } else {
                0.0
            };
            let ok = mass_ok && sized && nn > 0.0 && nn.is_finite();
            if ok {
                for &k in free {
                    n[k] = inputs.acceleration_ratio[k] / nn;
                }
                for k in 0..nl {
                    g[k] = (0..nl).map(|j| cws.mass[k * nl + j] * n[j]).sum();
                    b[k] = cws.bias[k];
                }
            }
            let bx = if ok {
                scalar_box(&n[..nl], &qmin0[..nl], &qmax0[..nl])
            } else {
                None
            };
            let requested = sized && nn > 0.0 && nn.is_finite();
            cws.out.qdd_ratio_max =
                scalar_lp(cws, &mut st, Slot::QddRatio, requested, free, &g, &b, bx);
        }

        // Foot: point p on the foot, direction d in ground.
        let d = Vector3::from(inputs.foot_direction);
        let dn = d.norm();
        let d_ok = dn > 0.0 && dn.is_finite();
        let d = if d_ok { d / dn } else { Vector3::zeros() };
        let rp = foot_st.rot * Vector3::from(settings.foot_point);
        let p = foot_st.pos + rp;
        if jacobian_at != Some(p) {
            point_jacobian(model, ws, self.foot, &p, &mut jv, &mut jw);
            self.drop_locked_columns(&mut jv, &mut jw);
        }
        cws.out.foot_singular = false;
        // Force F d on the surroundings: R f = tau_own + Jᵀ (F d) (eq. 37-40).
        {
            let mut g = [0.0; MAX_LEG];
            let mut b = [0.0; MAX_LEG];
            for k in 0..nl {
                g[k] = jv[k].dot(&d);
                b[k] = cws.tau_own[k];
            }
            let cap = settings.foot_force_cap.abs();
            let bx = (d_ok && cap.is_finite()).then_some((-cap, cap));
            let v = scalar_lp(cws, &mut st, Slot::FootForce, d_ok, free, &g, &b, bx);
            if d_ok && v.abs() >= cap * (1.0 - 1e-9) {
                cws.out.foot_singular = true;
            }
            cws.out.foot_max_force = v;
        }
        // Acceleration β d of the point, foot unloaded (eq. 32-36):
        // a_p + J M⁻¹ (R f − tau_own) = β d, three rows in ground.
        {
            let slot = Slot::FootAcceleration;
            let cap = settings.foot_acceleration_cap.abs();
            if !d_ok {
                cws.out.foot_max_acceleration = 0.0;
            } else if !(mass_ok && cap.is_finite()) {
                skip(cws, &mut st, slot);
                cws.out.foot_max_acceleration = 0.0;
            } else {
                let ap = foot_st.acc
                    + foot_st.alpha.cross(&rp)
                    + foot_st.omega.cross(&foot_st.omega.cross(&rp));
                let mut y = [0.0; MAX_LEG];
                y[..nl].copy_from_slice(&cws.tau_own);
                cholesky_solve(&cws.chol, nl, &mut y[..nl]);
                let mut jy = Vector3::zeros();
                for k in 0..nl {
                    jy += jv[k] * y[k];
                }
                // β = d · acc, so its range over the box bounds β (then capped).
                let (mut lo, mut hi) = (d.dot(&(ap - jy)), d.dot(&(ap - jy)));
                for i in 0..nm {
                    let mut h = Vector3::zeros();
                    for k in 0..nl {
                        h += jv[k] * cws.g[i * nl + k];
                    }
                    cws.a[i * 3..i * 3 + 3].copy_from_slice(h.as_slice());
                    cws.lower[i] = cws.f_min[i];
                    cws.upper[i] = cws.f_max[i];
                    cws.c[i] = 0.0;
                    let (u, l) = (d.dot(&h) * cws.f_max[i], d.dot(&h) * cws.f_min[i]);
                    hi += u.max(l);
                    lo += u.min(l);
                }
                cws.a[nm * 3..nm * 3 + 3].copy_from_slice((-d).as_slice());
                let rhs = jy - ap;
                cws.b[..3].copy_from_slice(rhs.as_slice());
                let (lo, hi) = widen(lo, hi);
                cws.lower[nm] = lo.max(-cap);
                cws.upper[nm] = hi.min(cap).max(lo.max(-cap));
                cws.c[nm] = 1.0;
                let v = run(cws, &mut st, slot, 3, nm + 1).unwrap_or(0.0);
                if v.abs() >= cap * (1.0 - 1e-9) {
                    cws.out.foot_singular = true;
                }
                cws.out.foot_max_acceleration = v;
            }
        }
        // Largest normal force on the pad: the foot force F = N n + T in the exact Coulomb
        // cone |T| ≤ μ N, the conic hull of the generators g(θ) = n + μ (cos θ s + sin θ l):
        // F = Σ β_k g(θ_k), N = Σ β_k; R f = tau_own + Jᵀ F. Column generation
        // (`solver::generators`): the LP over the slots' generators, then the generator of
        // largest reduced cost `1 + w·n + μ |(w·s, w·l)|` (w = Σ y_k J_k) in a free slot,
        // until none prices above PAD_CG_TOL: N is then within that fraction of the cone's
        // maximum. A step starts from the last step's generators and basis (the regular
        // octagon when cold), both saved with the FMU state: from one step to the next the
        // binding generators move little, and the rounds are few.
        cws.out.pad_max_force = 0.0;
        if let Some((normal, mu)) = cws.pad {
            let n = Vector3::from(normal);
            let cap = settings.foot_force_cap.abs();
            if n.norm() > 0.0 && cap.is_finite() {
                let z = ws.bodies[0].rot.column(2).into_owned();
                let (sag, lat) = pad_tangents(&n, &z);
                let mu = mu.max(0.0);
                // The generator's column: −Jᵀ g(θ) on the free rows, through J's rows along
                // n, s and l.
                let (mut jn, mut js, mut jl) = ([0.0; MAX_LEG], [0.0; MAX_LEG], [0.0; MAX_LEG]);
                for (kk, &k) in free.iter().enumerate() {
                    (jn[kk], js[kk], jl[kk]) = (jv[k].dot(&n), jv[k].dot(&sag), jv[k].dot(&lat));
                }
                let generator = |cws: &mut CapacityWorkspace, j: usize, theta: f64| {
                    let (c, s) = (mu * theta.cos(), mu * theta.sin());
                    for kk in 0..nf {
                        cws.a[(nm + j) * nf + kk] = -(jn[kk] + c * js[kk] + s * jl[kk]);
                    }
                    cws.pad_angles[j] = theta;
                };
                fill_muscles(cws, free, SLOTS);
                for (j, theta) in cws.pad_angles.into_iter().enumerate() {
                    generator(cws, j, theta);
                    cws.lower[nm + j] = 0.0;
                    cws.upper[nm + j] = cap;
                    cws.c[nm + j] = 1.0;
                }
                for (kk, &k) in free.iter().enumerate() {
                    cws.b[kk] = cws.tau_own[k];
                }
                let slot = Slot::PadForce;
                let mut info = solve(cws, slot, nf, nm + SLOTS, 0);
                let mut iterations = info.iterations;
                for _ in 0..generators::MAX_ROUNDS {
                    if info.status != Status::Solved {
                        break;
                    }
                    let y = cws.simplex.duals(nf);
                    let w = |r: &[f64; MAX_LEG]| -> f64 {
                        r[..nf].iter().zip(y).map(|(a, b)| a * b).sum()
                    };
                    let (theta, v) = generators::price(w(&js), w(&jl));
                    if 1.0 + w(&jn) + mu * v <= PAD_CG_TOL {
                        break;
                    }
                    let Some(j) =
                        generators::free_slot(&cws.bases[slot.index(nl)], &cws.simplex.x, nm)
                    else {
                        break;
                    };
                    generator(cws, j, theta);
                    info = solve(cws, slot, nf, nm + SLOTS, nm);
                    iterations += info.iterations;
                }
                info.iterations = iterations;
                let v = account(cws, &mut st, slot, info).unwrap_or(0.0);
                if v >= cap * (1.0 - 1e-9) {
                    cws.out.foot_singular = true;
                }
                cws.out.pad_max_force = v;
            }
        }
        // The sagittal force polygon: the foot-force LP along every polygon direction.
        cws.out.polygon.iter_mut().for_each(|v| *v = 0.0);
        if settings.polygon {
            let cap = settings.foot_force_cap.abs();
            let bx = cap.is_finite().then_some((-cap, cap));
            let rot = ws.bodies[0].rot;
            // One LP family: the muscle columns, their boxes and the rows' right-hand side
            // are filled once; each direction rewrites its scalar column only, and the
            // kernel keeps the muscle columns it copied for the first.
            fill_muscles(cws, free, 1);
            for (kk, &k) in free.iter().enumerate() {
                cws.b[kk] = cws.tau_own[k];
            }
            for k in 0..POLYGON_DIRECTIONS {
                let Some((lo, hi)) = bx else {
                    skip(cws, &mut st, Slot::Polygon(k));
                    continue;
                };
                let d = polygon_direction(&rot, k);
                for (kk, &c) in free.iter().enumerate() {
                    cws.a[nm * nf + kk] = -jv[c].dot(&d);
                }
                cws.lower[nm] = lo;
                cws.upper[nm] = hi;
                cws.c[nm] = 1.0;
                let same = if k == 0 { 0 } else { nm };
                let v = run_same(cws, &mut st, Slot::Polygon(k), nf, nm + 1, same);
                cws.out.polygon[k] = v.unwrap_or(0.0);
            }
        }
        st.foot_singular = cws.out.foot_singular;
        cws.out.capacity_feasible = st.feasible;
        st
    }
}

/// The norm of `v` over the coordinates `free`.
fn free_norm(v: &[f64], free: &[usize]) -> f64 {
    free.iter().map(|&k| v[k] * v[k]).sum::<f64>().sqrt()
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
