//! The step pipeline of one leg, with no FMI in it:
//!
//! ```text
//! q, qd, qdd, foot load ─► geometry (lengths, speeds, moment arms) ─► inverse dynamics tau
//!     ─► muscle force bounds (tendon model, strength, fatigue) ─► static optimisation
//!        (forces, activations, reserves) ─► joint reactions
//!     ─► capacity LPs on the same bounds (maximal torques, accelerations, foot force)
//!     ─► fatigue drive; on commit: the fatigue state advances over the step
//! ```
//!
//! Under `Dynamics::Forward` the posture, speeds and accelerations come from the simulated
//! state in the memory and its derivative under the excitations, and the muscle forces from
//! its tendon forces (no static optimisation); a commit integrates the state over the step
//! (`forward`).
//!
//! Pinocchio-style: the [`Model`] is immutable; a [`Leg`] holds it with every per-instance
//! workspace preallocated, and what a caller keeps between calls is explicit: [`Inputs`],
//! [`Params`] (fixed during a run), [`Outputs`] and [`Memory`] (what one step leaves to the
//! next). [`Leg::evaluate`] computes the outputs of one instant, [`Leg::commit`] moves the
//! memory over a step; neither allocates. The FMU bridge only maps variables onto these
//! types; examples, benches and tests call the same two functions.
//!
//! Here the types and the orchestration; the stages of a step in their modules: the posture
//! (`motion`), the static optimisation and the reactions (`muscles`), the seat and the pad
//! (`seat_pad`), the capacity LPs and the fatigue drive (`capacity`), the estimated
//! derivatives ([`derivatives`]).

mod capacity;
pub mod derivatives;
mod forward;
mod motion;
mod muscles;
mod seat_pad;

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::analysis::{Carry, Criterion, Shape, SoSettings, StaticOptimization};
use crate::capacity::{
    Capacity, CapacityInputs, CapacitySettings, CapacityWorkspace, Contacts, Slot,
};
use crate::fatigue::{
    DriveBasis, Fatigue, FatigueError, FatigueModel, MuscleGroup, ThreeCompartmentParams,
};
use crate::model::{ContactTarget, ExternalLoad, FootContact, Model, Workspace, PELVIS_DOF};
use crate::solver::generators;
use crate::solver::minmax::MinMaxWarm;
use crate::solver::simplex::Basis;
use crate::solver::Status as SolverStatus;
pub use derivatives::{Derivatives, History};
pub use forward::{
    Dynamics, ForwardMemory, ForwardParams, DEFAULT_TOLERANCE as DEFAULT_FORWARD_TOLERANCE,
};
pub use seat_pad::pad_direction;

/// What drives fatigue over a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Exertion {
    /// 0: the static optimisation's activations (the task).
    #[default]
    Task = 0,
    /// 1: maximal effort about the coordinate with the largest `|Inputs::exertion|`: the
    /// activations of that coordinate's maximal-torque LP, times the effort.
    Maximal = 1,
    /// 2: maximal acceleration along `task.qdd_ratio` (Komura et al. 1999, "Simulating
    /// exhaustive motion"): the activations of the `qdd_ratio.max` LP's optimum, full effort.
    Acceleration = 2,
}

crate::choices::integer_choices!(Exertion, "exertion", "0 (task), 1 (maximal torque) or 2 (maximal acceleration)", {
    0 => Task,
    1 => Maximal,
    2 => Acceleration,
});

/// Where the leg's posture comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotionInput {
    /// 0: every coordinate, speed and acceleration from `Inputs::q`, `qd`, `qdd`.
    #[default]
    Joints = 0,
    /// 1: hip flexion, hip adduction, knee and ankle solved from `Inputs::contact` (the foot
    /// point `Params::foot_point` on its target, the foot at its pitch); the pelvis
    /// and the other leg coordinates from the inputs (`crate::model::foot_contact`).
    FootContact = 1,
}

crate::choices::integer_choices!(MotionInput, "motion_input", "0 (joints) or 1 (foot contact)", {
    0 => Joints,
    1 => FootContact,
});

/// What changes from instant to instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// All coordinates (pelvis first), rad or m, and their speeds and accelerations.
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// The load on the foot (ground frame).
    pub load: ExternalLoad,
    /// Hip axis, torque and acceleration ratios, foot direction of the capacity LPs.
    pub capacity: CapacityInputs,
    /// Per leg coordinate: the effort of a maximal exertion (sign: direction).
    pub exertion: Vec<f64>,
    /// The foot's target under `MotionInput::FootContact`.
    pub contact: ContactTarget,
    /// The pad under `FootLoad::Chosen`.
    pub pad: PadInputs,
    /// Per muscle: its excitation under `Dynamics::Forward` (0..1, held over the step).
    pub excitation: Vec<f64>,
}

/// `pad.demand` when the leg can press nothing on the pad but is asked to.
pub const PAD_DEMAND_BEYOND: f64 = 1e3;

/// Where the foot load comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum FootLoad {
    /// 0: the `Inputs::load` as given.
    #[default]
    Inputs = 0,
    /// 1: the leg chooses its foot force on a pad (`Inputs::pad`): the normal part given, the
    /// tangential part within the Coulomb cone (`|F_t| ≤ μ N`, exactly: a disk at the given
    /// normal force) chosen with the muscle forces by the static optimisation's criterion
    /// (the minimal-activity direction of the pedal-force study, its eq. 10, under
    /// criterion 2).
    Chosen = 1,
    /// 2: as 1 (the same exact cone), the tangential part chosen instead to minimise the sum
    /// of squared joint torques the muscles must give (leg coordinates, N m; the seat's share chosen with it),
    /// the pedal-force study's Chapter 3 criterion; the static optimisation then shares those
    /// torques among the muscles under a fixed foot force.
    MinTorque = 2,
}

crate::choices::integer_choices!(FootLoad, "foot_load", "0 (inputs), 1 (chosen by the leg, the static optimisation's criterion) or 2 (chosen by the leg, minimal joint torques)", {
    0 => Inputs,
    1 => Chosen,
    2 => MinTorque,
});

/// The pad the foot presses under `FootLoad::Chosen`: its normal (ground, into the pad;
/// normalised when used), the normal force the foot presses with (N), Coulomb friction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PadInputs {
    pub normal: [f64; 3],
    pub normal_force: f64,
    pub friction: f64,
}

impl Default for PadInputs {
    fn default() -> Self {
        PadInputs {
            normal: [1.0, 0.0, 0.0],
            normal_force: 0.0,
            friction: 0.6,
        }
    }
}

/// A seat under the thigh: a pushing-only force on the femur at `point` (femur frame, m)
/// along `normal` (ground, normalised when used) of up to `max_force` newtons (0: no seat),
/// chosen with the muscle forces by the static optimisation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Seat {
    pub point: [f64; 3],
    pub normal: [f64; 3],
    pub max_force: f64,
}

impl Default for Seat {
    fn default() -> Self {
        Seat {
            point: myofmu_facts::SEAT_POINT_R,
            normal: [0.0, 1.0, 0.0],
            max_force: 0.0,
        }
    }
}

/// Fixed during a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub dynamics: Dynamics,
    pub forward: ForwardParams,
    pub motion_input: MotionInput,
    /// The point on the foot (calcn frame, m) the foot contact puts on its target, the pad
    /// acts at and the foot LPs push or accelerate.
    pub foot_point: [f64; 3],
    pub seat: Seat,
    pub foot_load: FootLoad,
    pub derivatives: Derivatives,
    pub so: SoSettings,
    pub capacity: CapacitySettings,
    /// Per-muscle scale of the maximum isometric force, and per muscle group.
    pub strength: Vec<f64>,
    pub group_strength: [f64; MuscleGroup::COUNT],
    pub fatigue_model: FatigueModel,
    pub exertion: Exertion,
    /// Giat: the pH below which a muscle tires, as a fraction of its activation.
    pub fatigue_threshold: f64,
    pub three_compartment: Vec<ThreeCompartmentParams>,
}

/// What one instant gives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// The leg coordinates, speeds and accelerations the step used (inputs, estimates or the
    /// foot-contact solution).
    pub leg_q: Vec<f64>,
    pub leg_qd: Vec<f64>,
    pub leg_qdd: Vec<f64>,
    /// Foot contact: distance of the point from its target (m), pitch error (rad), and whether
    /// the target was out of reach (the posture is then the closest one).
    pub contact_position_error: f64,
    pub contact_pitch_error: f64,
    pub out_of_reach: bool,
    /// The coordinates (bits, model order) the model locks whose inputs disagreed with the
    /// lock ([`Model::hold_locked`]): held all the same.
    pub locked_overridden: u64,
    /// The seat's push along its normal (N) and as a vector in ground.
    pub seat_force: f64,
    pub seat_force_vector: [f64; 3],
    /// The force the foot applies on the pad (ground, N; minus the load on the foot), its
    /// angle from the pad normal in the pelvis' sagittal plane and its lateral deviation from
    /// the normal (rad; see `Leg::pad_direction`). Zero under `FootLoad::Inputs`.
    pub foot_force: [f64; 3],
    pub foot_force_angle: f64,
    pub foot_force_lateral: f64,
    /// The largest normal force the leg can press on the pad now (N; capacity LP), and the
    /// demand as a fraction of it (0 without a pad; [`PAD_DEMAND_BEYOND`] when it can press
    /// nothing but is asked to).
    pub pad_max_force: f64,
    pub pad_demand: f64,
    /// The sagittal force polygon (`capacity::polygon_direction`; N).
    pub polygon: Vec<f64>,
    /// Inverse dynamics per leg coordinate; geometry per muscle (moment arms muscle-major).
    pub tau: Vec<f64>,
    pub length: Vec<f64>,
    pub speed: Vec<f64>,
    pub moment_arm: Vec<f64>,
    /// Static optimisation.
    pub force: Vec<f64>,
    pub activation: Vec<f64>,
    pub fiber_length: Vec<f64>,
    pub fmax: Vec<f64>,
    pub reserve: Vec<f64>,
    pub feasible: bool,
    /// Reaction force and moment per leg joint (3 components each, ground frame).
    pub reaction_force: Vec<f64>,
    pub reaction_moment: Vec<f64>,
    /// Capacity.
    pub tau_max: Vec<f64>,
    pub tau_min: Vec<f64>,
    pub qdd_max: Vec<f64>,
    pub qdd_min: Vec<f64>,
    pub hip_axis_max_torque: f64,
    pub torque_ratio_max: f64,
    pub qdd_ratio_max: f64,
    pub foot_max_force: f64,
    pub foot_max_acceleration: f64,
    pub foot_singular: bool,
    pub capacity_feasible: bool,
    /// Per LP family (`capacity::CAPACITY_LP_FAMILIES`): an LP of it had no solution.
    pub capacity_failed: [bool; crate::capacity::CAPACITY_LP_FAMILIES.len()],
    /// Fatigue: force capacity (1 fresh) and Giat pH per muscle.
    pub fatigue: Vec<f64>,
    pub ph: Vec<f64>,
    /// The foot point (`Params::foot_point`) in ground and its velocity (m, m/s).
    pub foot_position: [f64; 3],
    pub foot_velocity: [f64; 3],
}

/// What a committed step leaves to the next: kept by the caller (the FMU state) so that a
/// restored memory repeats the following steps bit for bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Memory {
    /// q samples for `Derivatives::Estimated`.
    pub history: History,
    /// The previous step's activations (criterion 6).
    pub carry: Carry,
    /// The static optimisation's multipliers (warm start) at the last commit (`so_warm`
    /// false before the first solve).
    pub so_lambda: Vec<f64>,
    pub so_warm: bool,
    /// The capacity LPs' warm-start bases at the last commit: every evaluation starts from
    /// them (the solvers' running copies are scratch).
    pub cap_bases: Vec<Basis>,
    /// The pad LP's generator angles with them (its column generation's warm start).
    pub cap_pad_angles: [f64; generators::SLOTS],
    /// Criterion 4's warm start (its level's basis and certificate), the same way.
    pub so_minmax: MinMaxWarm,
    /// Fatigue state (`Fatigue::state`) now, and the drive the evaluation leaves for the
    /// step that follows it.
    pub fatigue_state: Vec<f64>,
    pub drive: Vec<f64>,
    /// The leg coordinates, speeds and accelerations of the last committed step and its
    /// time: the foot-contact solver's warm start (extrapolated to the new time).
    pub contact_q: Vec<f64>,
    pub contact_qd: Vec<f64>,
    pub contact_qdd: Vec<f64>,
    pub contact_time: f64,
    pub contact_warm: bool,
    /// What the last committed step's outputs said, for the transitions a [`Report`] tells:
    /// held here, not taken from the outputs of whatever was evaluated last, so that an
    /// evaluation between two settings of the inputs leaves the report as it was.
    pub last: Flags,
    /// The simulated state under `Dynamics::Forward`.
    pub forward: ForwardMemory,
}

/// The outputs whose transitions are reported ([`Report`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Flags {
    pub feasible: bool,
    pub capacity_feasible: bool,
    pub foot_singular: bool,
    pub out_of_reach: bool,
    /// `Outputs::locked_overridden`.
    pub locked_overridden: u64,
}

impl Flags {
    /// As a fresh leg's outputs read.
    pub const FRESH: Flags = Flags {
        feasible: true,
        capacity_feasible: true,
        foot_singular: false,
        out_of_reach: false,
        locked_overridden: 0,
    };

    fn of(out: &Outputs) -> Flags {
        Flags {
            feasible: out.feasible,
            capacity_feasible: out.capacity_feasible,
            foot_singular: out.foot_singular,
            out_of_reach: out.out_of_reach,
            locked_overridden: out.locked_overridden,
        }
    }
}

/// Why an evaluation or a commit failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The static optimisation's solver did not solve (status, criterion).
    Solver {
        time: f64,
        status: SolverStatus,
        criterion: Criterion,
    },
    /// The fatigue model refused the step.
    Fatigue { time: f64, error: FatigueError },
    /// `MotionInput::FootContact` on a model without the coordinates or body it needs.
    FootContact { time: f64, reason: String },
    /// The forward simulation's integrator did not reach the end of the step.
    Forward {
        time: f64,
        h: f64,
        status: crate::solver::OdeStatus,
    },
    /// The inputs or parameters ask what the leg cannot do as asked ([`Leg::check`]);
    /// nothing was evaluated.
    Input { reason: String },
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::Solver {
                time,
                status,
                criterion,
            } => write!(
                f,
                "static optimisation failed at time {time}: solver status {status:?} (criterion {})",
                *criterion as i32
            ),
            StepError::Fatigue { time, error } => write!(f, "at time {time}: {error}"),
            StepError::FootContact { time, reason } => write!(f, "at time {time}: {reason}"),
            StepError::Forward { time, h, status } => write!(
                f,
                "the forward simulation of the step from {time} to {} failed: integrator status {status:?} (a state the muscles cannot equilibrate, or forward_tolerance too tight for max steps)",
                time + h
            ),
            StepError::Input { reason } => f.write_str(reason),
        }
    }
}

/// Transitions an evaluation reports (each once, when it happens, not every step).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Report {
    /// The muscles stopped being able to produce the motion (reserves above tolerance).
    pub became_infeasible: bool,
    /// A capacity LP stopped having a solution.
    pub capacity_became_infeasible: bool,
    /// The foot force or acceleration LP became unbounded.
    pub foot_became_singular: bool,
    /// The foot-contact target went out of reach.
    pub became_out_of_reach: bool,
    /// No solver converged on the static optimisation: the reserves carry the moments
    /// ([`crate::analysis::StaticOptimization::degraded`]); said at every such step.
    pub muscles_unsolved: bool,
    /// Locked coordinates (bits) whose inputs started to disagree with their locks.
    pub locked_overridden: u64,
}

impl Report {
    pub fn is_clean(&self) -> bool {
        *self == Report::default()
    }
}

/// One leg: the immutable model and its per-instance workspaces.
pub struct Leg {
    model: Model,
    ws: Workspace,
    so: StaticOptimization,
    cap: Capacity,
    cws: CapacityWorkspace,
    fatigue: Fatigue,
    /// Per muscle: its group's index, and muscle × group strength of this step.
    group: Vec<usize>,
    strength_eff: Vec<f64>,
    /// The foot-contact solver (or why this model has none).
    contact: Result<FootContact, String>,
    /// The femur the seat holds (`femur_<side>`), if the model has it.
    femur: Option<usize>,
    /// The foot load of this step (the input, or the pad's choice) and the pad's frame
    /// (point, normal, sagittal and lateral tangents; ground).
    load: ExternalLoad,
    pad_frame: [nalgebra::Vector3<f64>; 4],
    /// The seat's generalized force at full use (`FootLoad::MinTorque`'s third column).
    support_scaled: Vec<f64>,
    /// The seat of this step for the static optimisation: its generalized force per newton
    /// and largest force (N; 0: no seat).
    support_column: Vec<f64>,
    support_max: f64,
    /// The pad of this step: per tangential direction the generalized force per unit
    /// fraction of the normal force, and the radius of the friction disk.
    pad_columns: [Vec<f64>; 2],
    pad_bound: f64,
    /// The static optimisation's extra variables for this run (the seat's and the pad's).
    so_shape: Shape,
    /// The foot point, the seat's share and the pad, for the capacity LPs.
    contacts: Contacts,
    /// The coordinates, speeds and accelerations of this step (inputs, solved or estimated).
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    fatigue_scratch: Vec<f64>,
    /// The solvers hold the warm starts of the memory last committed or restored: the next
    /// evaluation need not copy them back (one evaluation per step, the usual case).
    warm_is_committed: bool,
    /// The forward mode's muscles, workspace and integrators.
    fwd: forward::ForwardPart,
}

impl Leg {
    /// Fails for a muscle of no fatigue group (`Model::fatigue_groups`).
    pub fn new(model: Model) -> Result<Leg, String> {
        let fatigue = Fatigue::with_groups(&model.fatigue_groups()?, FatigueModel::None);
        // One list of muscle models for both: their force bounds come from the same muscles.
        let muscles = model.thelen_models();
        let cap = Capacity::with_muscles(&model, muscles.clone());
        let nc = model.n_coordinates();
        let nm = model.muscles.len();
        Ok(Leg {
            ws: Workspace::new(&model),
            so: StaticOptimization::with_muscles(&model, muscles),
            cws: cap.workspace(),
            cap,
            group: (0..nm).map(|i| fatigue.group(i).index()).collect(),
            strength_eff: vec![1.0; nm],
            contact: FootContact::new(&model),
            femur: model.body_index(&format!("femur_{}", model.side)),
            load: ExternalLoad::default(),
            pad_frame: [nalgebra::Vector3::zeros(); 4],
            support_scaled: vec![0.0; model.n_leg()],
            support_column: vec![0.0; model.n_leg()],
            support_max: 0.0,
            pad_columns: [vec![0.0; model.n_leg()], vec![0.0; model.n_leg()]],
            pad_bound: 0.0,
            so_shape: Shape::default(),
            contacts: Contacts::at(crate::model::foot_contact::default_foot_point(&model)),
            q: vec![0.0; nc],
            qd: vec![0.0; nc],
            qdd: vec![0.0; nc],
            fatigue_scratch: vec![0.0; nm],
            // A fresh leg's solvers and a fresh memory hold no warm starts alike.
            warm_is_committed: true,
            fwd: forward::ForwardPart::new(&model),
            fatigue,
            model,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The static optimisation of the last evaluation (its problem and solution, e.g. to
    /// check them against an independent solver).
    pub fn static_optimization(&self) -> &StaticOptimization {
        &self.so
    }

    /// The capacity LPs' workspace of the last evaluation (their bounds and dynamics).
    pub fn capacity_workspace(&self) -> &CapacityWorkspace {
        &self.cws
    }

    /// The pad's tangential columns of the last evaluation (the generalized force per unit
    /// fraction of the normal force along the pad's sagittal and lateral tangents).
    pub fn pad_columns(&self) -> &[Vec<f64>; 2] {
        &self.pad_columns
    }

    /// Inputs at rest: zeros, capacity directions "not asked" (zero).
    pub fn inputs(&self) -> Inputs {
        let nc = self.model.n_coordinates();
        let mut capacity = CapacityInputs::new(&self.model);
        capacity.hip_axis = [0.0; 3];
        capacity.foot_direction = [0.0; 3];
        capacity.torque_ratio.fill(0.0);
        capacity.acceleration_ratio.fill(0.0);
        Inputs {
            q: vec![0.0; nc],
            qd: vec![0.0; nc],
            qdd: vec![0.0; nc],
            load: ExternalLoad::default(),
            capacity,
            exertion: vec![0.0; self.model.n_leg()],
            contact: ContactTarget::default(),
            pad: PadInputs::default(),
            excitation: self
                .model
                .thelen_models()
                .iter()
                .map(|m| m.minimum_activation)
                .collect(),
        }
    }

    /// The library defaults (OpenSim's criterion, rigid tendon, no fatigue, the groups'
    /// published three-compartment rates).
    pub fn params(&self) -> Params {
        let nm = self.model.muscles.len();
        Params {
            dynamics: Dynamics::Inverse,
            forward: ForwardParams::default(),
            motion_input: MotionInput::Joints,
            foot_point: crate::model::foot_contact::default_foot_point(&self.model),
            seat: Seat::default(),
            foot_load: FootLoad::Inputs,
            derivatives: Derivatives::Inputs,
            so: SoSettings::default(),
            capacity: CapacitySettings::new(&self.model),
            strength: vec![1.0; nm],
            group_strength: [1.0; MuscleGroup::COUNT],
            fatigue_model: FatigueModel::None,
            exertion: Exertion::Task,
            fatigue_threshold: self.fatigue.fatigue_threshold(),
            three_compartment: (0..nm)
                .map(|i| *self.fatigue.three_compartment_params(i))
                .collect(),
        }
    }

    pub fn outputs(&self) -> Outputs {
        let nl = self.model.n_leg();
        let nm = self.model.muscles.len();
        let nj = self.model.joints.len() - 1;
        Outputs {
            leg_q: vec![0.0; nl],
            leg_qd: vec![0.0; nl],
            leg_qdd: vec![0.0; nl],
            contact_position_error: 0.0,
            contact_pitch_error: 0.0,
            out_of_reach: false,
            locked_overridden: 0,
            seat_force: 0.0,
            seat_force_vector: [0.0; 3],
            foot_force: [0.0; 3],
            foot_force_angle: 0.0,
            foot_force_lateral: 0.0,
            pad_max_force: 0.0,
            pad_demand: 0.0,
            polygon: vec![0.0; crate::capacity::POLYGON_DIRECTIONS],
            tau: vec![0.0; nl],
            length: vec![0.0; nm],
            speed: vec![0.0; nm],
            moment_arm: vec![0.0; nm * nl],
            force: vec![0.0; nm],
            activation: vec![0.0; nm],
            fiber_length: vec![0.0; nm],
            fmax: vec![0.0; nm],
            reserve: vec![0.0; nl],
            feasible: true,
            reaction_force: vec![0.0; 3 * nj],
            reaction_moment: vec![0.0; 3 * nj],
            tau_max: vec![0.0; nl],
            tau_min: vec![0.0; nl],
            qdd_max: vec![0.0; nl],
            qdd_min: vec![0.0; nl],
            hip_axis_max_torque: 0.0,
            torque_ratio_max: 0.0,
            qdd_ratio_max: 0.0,
            foot_max_force: 0.0,
            foot_max_acceleration: 0.0,
            foot_singular: false,
            capacity_feasible: true,
            capacity_failed: [false; crate::capacity::CAPACITY_LP_FAMILIES.len()],
            fatigue: vec![1.0; nm],
            ph: self.fatigue.ph().to_vec(),
            foot_position: [0.0; 3],
            foot_velocity: [0.0; 3],
        }
    }

    /// The memory of a fresh leg (no step taken, muscles rested).
    pub fn memory(&self) -> Memory {
        let nm = self.model.muscles.len();
        Memory {
            history: History::new(self.model.n_coordinates()),
            carry: Carry::new(nm),
            so_lambda: vec![0.0; self.model.n_leg()],
            so_warm: false,
            cap_bases: self.cws.bases().to_vec(),
            cap_pad_angles: *self.cws.pad_angles(),
            so_minmax: self.so.minmax_warm().clone(),
            fatigue_state: self.fatigue.state().to_vec(),
            drive: vec![0.0; nm],
            contact_q: vec![0.0; self.model.n_leg()],
            contact_qd: vec![0.0; self.model.n_leg()],
            contact_qdd: vec![0.0; self.model.n_leg()],
            contact_time: 0.0,
            contact_warm: false,
            last: Flags::FRESH,
            forward: ForwardMemory::new(&self.model),
        }
    }

    /// Puts the fatigue parameters into the fatigue model (before the first evaluation and
    /// after a restore). Values outside the model's ranges keep the model's (the FMU's
    /// parameter bounds are those ranges).
    pub fn configure(&mut self, params: &Params) {
        self.fatigue.set_model(params.fatigue_model);
        // The three-compartment target load is a fraction of the fresh maximum: the SO's
        // activations are fractions of the fatigued one (their bounds carry the capacity), a
        // maximal effort e is e of the fresh maximum.
        self.fatigue.set_drive_basis(match params.exertion {
            Exertion::Task => DriveBasis::Remaining,
            Exertion::Maximal | Exertion::Acceleration => DriveBasis::Fresh,
        });
        let _ = self.fatigue.set_fatigue_threshold(params.fatigue_threshold);
        // The seat's presence fixes the static optimisation's shape (its warm start's too).
        let seat = &params.seat;
        let usable = self.femur.is_some()
            && seat.max_force > 0.0
            && nalgebra::Vector3::from(seat.normal).norm() > 0.0;
        self.so_shape = Shape::new(
            if usable { seat.max_force } else { 0.0 },
            params.foot_load == FootLoad::Chosen,
        );
        for (i, p) in params.three_compartment.iter().enumerate() {
            let _ = self.fatigue.set_three_compartment_params(i, *p);
        }
        for (m, k) in self.strength_eff.iter_mut().enumerate() {
            *k = params.strength[m] * params.group_strength[self.group[m]];
        }
        self.fwd.configure(&self.model, params, &self.strength_eff);
    }

    /// Forgets every warm start and rests the muscles.
    pub fn reset(&mut self) {
        self.so.reset();
        self.cws.reset_bases();
        self.fatigue.reset();
        // The next evaluation takes its warm starts from the (fresh) memory it is given.
        self.warm_is_committed = false;
    }

    /// Copies the solvers' warm starts into `memory` at the end of a committed step: the
    /// capacity LPs' bases and the static optimisation's multipliers.
    fn save(&self, memory: &mut Memory) {
        for (to, from) in memory.cap_bases.iter_mut().zip(self.cws.bases()) {
            to.copy_from(from);
        }
        memory.cap_pad_angles = *self.cws.pad_angles();
        memory.so_minmax.copy_from(self.so.minmax_warm());
        let lambda = self.so.warm_start();
        memory.so_warm = lambda.len() == memory.so_lambda.len();
        if memory.so_warm {
            memory.so_lambda.copy_from_slice(lambda);
        }
    }

    /// Puts the warm starts of `memory` (the last committed step's) back into the solvers
    /// before an evaluation, so that an evaluation depends on the committed memory and its
    /// inputs alone: not on an evaluation before it in the same step (outputs read between two
    /// changes of the inputs), nor on one that failed half-way.
    fn resume(&mut self, memory: &Memory) {
        self.warm_is_committed = true;
        self.cws.set_bases(&memory.cap_bases);
        self.cws.set_pad_angles(&memory.cap_pad_angles);
        if !memory.so_warm
            || self
                .so
                .set_warm_start(&memory.so_lambda, self.so_shape)
                .is_err()
        {
            self.so.reset();
        }
        self.so.set_minmax_warm(&memory.so_minmax);
    }

    /// Continues from `memory` (a restored state): warm starts and fatigue.
    pub fn restore(&mut self, params: &Params, memory: &Memory) {
        // Checked when decoded; a memory taken from this leg is valid.
        if self.fatigue.set_state(&memory.fatigue_state).is_err() {
            self.fatigue.reset();
        }
        self.configure(params);
        self.resume(memory);
    }

    /// Whether `memory` fits this leg and the fatigue model takes its state.
    pub fn check_memory(&self, memory: &Memory) -> Result<(), String> {
        let (nc, nl, nm) = (
            self.model.n_coordinates(),
            self.model.n_leg(),
            self.model.muscles.len(),
        );
        if !memory.history.is_valid(nc)
            || memory.carry.activation.len() != nm
            || memory.so_lambda.len() != nl
            || memory.cap_bases.len() != self.cws.bases().len()
            || !memory
                .cap_bases
                .iter()
                .zip(self.cws.bases())
                .all(|(b, like)| b.fits(like))
            || !memory.so_minmax.fits(self.so.minmax_warm())
            || memory.drive.len() != nm
            || memory.contact_q.len() != nl
            || memory.contact_qd.len() != nl
            || memory.contact_qdd.len() != nl
            || memory.forward.x.len() != ForwardMemory::new(&self.model).x.len()
            || !(memory.forward.next_step.is_finite() && memory.forward.next_step >= 0.0)
            || !memory.forward.x.iter().all(|x| x.is_finite())
        {
            return Err("memory does not fit this model".into());
        }
        self.fatigue
            .clone()
            .set_state(&memory.fatigue_state)
            .map_err(|e| e.to_string())
    }

    /// The outputs of instant `time` from `inputs`, with what the previous step left in
    /// `memory` (its activations; the multipliers and the drive are updated in it). `memory`
    /// is the one this leg last committed into, or was restored from ([`Leg::restore`]):
    /// the solvers start from its warm starts, and skip copying them when they still hold
    /// them.
    /// Allocates nothing.
    pub fn evaluate(
        &mut self,
        time: f64,
        inputs: &Inputs,
        params: &Params,
        memory: &mut Memory,
        out: &mut Outputs,
    ) -> Result<Report, StepError> {
        self.check(inputs, params)
            .map_err(|reason| StepError::Input { reason })?;
        let mut report = Report::default();
        if !self.warm_is_committed {
            self.resume(memory);
        }
        self.warm_is_committed = false;
        let forward = params.dynamics == Dynamics::Forward;
        if forward {
            self.forward_motion(time, inputs, params, memory, out);
        } else {
            self.motion(time, inputs, params, memory, out, &mut report)?;
        }
        self.load = inputs.load;
        // The foot-contact solve leaves the kinematics of its solution in the workspace,
        // unless the speeds were then estimated.
        let solved = params.motion_input == MotionInput::FootContact
            && params.derivatives == Derivatives::Inputs;
        if !solved {
            self.model
                .kinematics(&mut self.ws, &self.q, &self.qd, &self.qdd);
        }
        if params.foot_load != FootLoad::Inputs {
            // The pad's normal push is known: it goes into the inverse dynamics; the
            // tangential part is the static optimisation's to choose.
            self.pad_geometry(&inputs.pad, params);
        } else {
            self.contacts.pad = None;
        }
        self.model.muscle_geometry(&mut self.ws, &self.q, &self.qd);
        self.model.inverse_dynamics(&mut self.ws, &self.load);
        self.foot_point(params, out);
        // Fatigue of the current state: its capacity scales the active forces of this step.
        self.fatigue.capacity_into(&mut out.fatigue);
        out.ph.copy_from_slice(self.fatigue.ph());
        for (m, k) in self.strength_eff.iter_mut().enumerate() {
            *k = params.strength[m] * params.group_strength[self.group[m]];
        }
        for (from, to) in [
            (&self.ws.tau, &mut out.tau),
            (&self.ws.length, &mut out.length),
            (&self.ws.speed, &mut out.speed),
            (&self.ws.moment_arm, &mut out.moment_arm),
        ] {
            to.copy_from_slice(from);
        }
        if forward {
            self.forward_muscles(params, memory, out);
        } else {
            self.solve_muscles(time, params, memory, out, &mut report)?;
        }
        let status = self.solve_capacity(inputs, params, out);
        self.fatigue_drive(inputs, params, memory, out);
        report.capacity_became_infeasible = memory.last.capacity_feasible && !status.feasible;
        report.foot_became_singular = !memory.last.foot_singular && status.foot_singular;
        out.capacity_feasible = status.feasible;
        out.foot_singular = status.foot_singular;
        Ok(report)
    }

    /// The foot point's position and velocity in ground (after the kinematics).
    fn foot_point(&self, params: &Params, out: &mut Outputs) {
        let foot = self.model.foot_body();
        let b = &self.ws.bodies[foot];
        let p = self
            .model
            .point_in_ground(&self.ws, foot, &params.foot_point);
        let v = b.vel + b.omega.cross(&(p - b.pos));
        out.foot_position = [p[0], p[1], p[2]];
        out.foot_velocity = [v[0], v[1], v[2]];
    }

    /// Whether `inputs` and `params` ask something this leg can do as asked, before an
    /// evaluation ([`Leg::evaluate`] refuses them with [`StepError::Input`]): a direction of
    /// length zero would drop the force it carries (the pad's normal push, the seat's
    /// support) without a word. The message names the input.
    pub fn check(&self, inputs: &Inputs, params: &Params) -> Result<(), String> {
        let zero = |v: &[f64; 3]| v.iter().all(|x| *x == 0.0);
        if params.dynamics == Dynamics::Forward {
            forward::check(params)?;
        }
        let pad = &inputs.pad;
        if params.foot_load != FootLoad::Inputs && pad.normal_force > 0.0 && zero(&pad.normal) {
            return Err(format!(
                "pad.normal is the zero vector, so pad.normal_force = {} N has no direction to press in: give pad.normal a direction, or set pad.normal_force to 0",
                pad.normal_force
            ));
        }
        let seat = &params.seat;
        if seat.max_force > 0.0 {
            if zero(&seat.normal) {
                return Err(format!(
                    "seat.normal is the zero vector, so the seat (seat.max_force = {} N) has no direction to push in: give seat.normal a direction, or set seat.max_force to 0",
                    seat.max_force
                ));
            }
            if self.femur.is_none() {
                return Err(format!(
                    "seat.max_force = {} N, but model {:?} has no body femur_{} for the seat to hold",
                    seat.max_force,
                    self.model.name,
                    self.model.side
                ));
            }
        }
        Ok(())
    }

    /// Whether [`Leg::commit`] takes a step of `h` at `time` (checked before the evaluation,
    /// so a refused step changes nothing).
    pub fn check_step(&self, time: f64, h: f64) -> Result<(), StepError> {
        self.fatigue
            .check_step(h)
            .map_err(|error| StepError::Fatigue { time, error })
    }

    /// Commits the instant `time` just evaluated (outputs `out`) and moves over the step
    /// to `time + h`: the q sample, the activations, and the fatigue state under the drive
    /// the evaluation left.
    pub fn commit(
        &mut self,
        time: f64,
        h: f64,
        inputs: &Inputs,
        params: &Params,
        out: &Outputs,
        memory: &mut Memory,
    ) -> Result<(), StepError> {
        // The simulated state first: a failed integration leaves the rest as it was.
        if params.dynamics == Dynamics::Forward {
            let status = self.forward_step(time, h, inputs, params, out, memory);
            if !status.is_solved() {
                return Err(StepError::Forward { time, h, status });
            }
        }
        // The coordinates the step used: the pelvis from the inputs, the leg as evaluated.
        let nl = self.model.n_leg();
        self.q.copy_from_slice(&inputs.q);
        self.q[PELVIS_DOF..].copy_from_slice(&out.leg_q);
        memory.history.commit(time, &self.q);
        if params.motion_input == MotionInput::FootContact {
            memory.contact_q.copy_from_slice(&out.leg_q[..nl]);
            memory.contact_qd.copy_from_slice(&out.leg_qd);
            memory.contact_qdd.copy_from_slice(&out.leg_qdd);
            memory.contact_time = time;
            memory.contact_warm = true;
        }
        memory.carry.activation.copy_from_slice(&out.activation);
        memory.carry.time = Some(time);
        memory.last = Flags::of(out);
        self.save(memory);
        self.warm_is_committed = true;
        if self.fatigue.model() != FatigueModel::None {
            self.fatigue
                .advance(h, &memory.drive, &mut self.fatigue_scratch)
                .map_err(|error| StepError::Fatigue { time, error })?;
            memory.fatigue_state.copy_from_slice(self.fatigue.state());
        }
        Ok(())
    }

    /// The text of the transitions in `report` at `time`, one message per `emit` (for a log;
    /// written as it is read, so it allocates nothing). An output is named by `name`, given
    /// the field of `out` it is (the caller's names: the FMU's variable table).
    pub fn describe(
        &self,
        report: &Report,
        time: f64,
        params: &Params,
        out: &Outputs,
        name: impl Fn(&f64, &mut fmt::Formatter<'_>) -> fmt::Result,
        mut emit: impl FnMut(&dyn fmt::Display),
    ) {
        let legs = self.model.leg_coordinates();
        for (c, coord) in self.model.coordinates.iter().enumerate() {
            if report.locked_overridden & 1 << c != 0 {
                let unit = if coord.rotational { "rad" } else { "m" };
                emit(&format_args!(
                    "at time {time} the inputs of {} (q.{0}, qd.{0}, qdd.{0}) disagree with its lock: the model locks it at {} {unit}, and the leg holds it there with zero speed and acceleration, as OpenSim's StaticOptimization and JointReaction do (said again when the inputs next disagree after agreeing)",
                    coord.name, coord.default_value
                ));
            }
        }
        if report.became_infeasible {
            let tol = params.so.reserve_tolerance;
            let over = Listed(|f: &mut fmt::Formatter<'_>| {
                for (c, r) in legs.iter().zip(&out.reserve) {
                    if r.abs() >= tol {
                        write!(f, " {} ({r:.3} N.m)", c.name)?;
                    }
                }
                Ok(())
            });
            emit(&format_args!(
                "at time {time} the muscles cannot produce the motion; reserves above reserve_tolerance = {tol} N.m at{over}"
            ));
        }
        if report.muscles_unsolved {
            emit(&format_args!(
                "at time {time} no solver converged on the static optimisation (criterion {}); the muscles are at their least forces and the reserves carry the moments, and feasible is false",
                params.so.criterion as i32
            ));
        }
        if report.capacity_became_infeasible {
            let failed = Listed(|f: &mut fmt::Formatter<'_>| {
                for (k, info) in self.cws.lp_info.iter().enumerate() {
                    if matches!(info.status, SolverStatus::Solved | SolverStatus::Unsolved) {
                        continue;
                    }
                    let Some(slot) = Slot::from_index(k, legs.len()) else {
                        continue;
                    };
                    f.write_str(" ")?;
                    name(out.filled_by(slot), f)?;
                    write!(f, " ({:?})", info.status)?;
                }
                Ok(())
            });
            emit(&format_args!(
                "at time {time} a capacity LP has no solution; reported as 0 with capacity.feasible = false:{failed}"
            ));
        }
        if report.became_out_of_reach {
            emit(&format_args!(
                "at time {time} the foot contact target is out of reach (knee straight or a coordinate at its range): the closest posture is used, {:.6} m and {:.6} rad from the target, with contact.out_of_reach = true",
                out.contact_position_error, out.contact_pitch_error
            ));
        }
        if report.foot_became_singular {
            emit(&format_args!(
                "at time {time} the foot force or acceleration LP is unbounded (singular posture, straight knee?): reported at its cap ({} N, {} m/s2) with foot.singular = true",
                params.capacity.foot_force_cap, params.capacity.foot_acceleration_cap
            ));
        }
    }
}

impl Outputs {
    /// The output a capacity LP slot fills.
    pub fn filled_by(&self, slot: Slot) -> &f64 {
        match slot {
            Slot::TauMax(c) => &self.tau_max[c],
            Slot::TauMin(c) => &self.tau_min[c],
            Slot::QddMax(c) => &self.qdd_max[c],
            Slot::QddMin(c) => &self.qdd_min[c],
            Slot::HipAxis => &self.hip_axis_max_torque,
            Slot::TorqueRatio => &self.torque_ratio_max,
            Slot::QddRatio => &self.qdd_ratio_max,
            Slot::FootForce => &self.foot_max_force,
            Slot::FootAcceleration => &self.foot_max_acceleration,
            Slot::PadForce => &self.pad_max_force,
            Slot::Polygon(k) => &self.polygon[k],
        }
    }
}

/// A list written straight into the message (no String built): what `describe` reports.
struct Listed<F: Fn(&mut fmt::Formatter<'_>) -> fmt::Result>(F);

impl<F: Fn(&mut fmt::Formatter<'_>) -> fmt::Result> fmt::Display for Listed<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        (self.0)(f)
    }
}
