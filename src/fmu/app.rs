//! The slave the FMI glue drives: one leg model, its workspace, the inputs and the
//! serialisable [`State`].
//!
//! Outputs are a function of the inputs (direct feedthrough, no internal dynamics yet): they
//! are evaluated lazily when read after inputs changed, and at every fmi2DoStep from the
//! inputs set for its currentCommunicationPoint (zero-order hold).

use std::path::Path;

use super::interface::{self, Causality, Role, Spec, Type, Variable};
use crate::analysis::{Carry, Criterion, SoSettings, StaticOptimization, TendonMode};
use crate::capacity::simplex::Basis;
use crate::capacity::{
    Capacity, CapacityInputs, CapacityMode, CapacitySettings, CapacityWorkspace, Slot,
};
use crate::fatigue::{DriveBasis, Fatigue, FatigueModel, MuscleGroup};
use crate::fmi::{Logger, Phase, Slave, Status};
use crate::model::{ExternalLoad, Model, Workspace, PELVIS_DOF};

const _: () = assert!(PELVIS_DOF == interface::PELVIS_DOF);

/// Samples of q kept for the derivative estimate (`derivatives` = 1).
const HISTORY: usize = 2;

/// Everything that decides future outputs: what fmi2GetFMUstate saves. Later issues add
/// fields here (fatigue, previous activations, fiber lengths), to [`State::write`] and
/// [`State::read`], and bump [`STATE_VERSION`].
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub time: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub load: ExternalLoad,
    pub derivatives: i32,
    /// Committed q samples, newest first: `hist_len` of them at `hist_t`, rows of `hist_q`.
    pub hist_len: u32,
    pub hist_t: [f64; HISTORY],
    pub hist_q: Vec<f64>,
    /// Outputs of the last evaluation, and whether inputs changed since.
    pub tau: Vec<f64>,
    pub length: Vec<f64>,
    pub speed: Vec<f64>,
    pub moment_arm: Vec<f64>,
    pub dirty: bool,
    /// Static-optimisation parameters: criterion, tendon, then p, specific tension,
    /// reserve torque and tolerance.
    pub criterion: i32,
    pub tendon: i32,
    pub so_real: [f64; 4],
    /// Per-muscle strength scale (parameter).
    pub strength: Vec<f64>,
    /// Static-optimisation outputs.
    pub force: Vec<f64>,
    pub activation: Vec<f64>,
    pub fiber_length: Vec<f64>,
    pub fmax: Vec<f64>,
    pub reserve: Vec<f64>,
    pub feasible: bool,
    /// Reaction force and moment per leg joint, 3 components each.
    pub reaction_force: Vec<f64>,
    pub reaction_moment: Vec<f64>,
    /// The last committed step's activations and fiber lengths (criterion 6, compliant
    /// tendon) and the solver's multipliers (warm start), so a restored state repeats the
    /// following steps bit for bit.
    pub carry: Carry,
    pub so_lambda: Vec<f64>,
    pub so_warm: bool,
    /// Capacity parameters and task inputs.
    pub capacity_mode: i32,
    pub task_foot_point: [f64; 3],
    pub hip_axis: [f64; 3],
    pub torque_ratio: Vec<f64>,
    pub qdd_ratio: Vec<f64>,
    pub foot_direction: [f64; 3],
    /// Capacity outputs; `cap_scalar`: hip-axis torque, torque ratio, acceleration ratio,
    /// foot force, foot acceleration.
    pub tau_max: Vec<f64>,
    pub tau_min: Vec<f64>,
    pub qdd_max: Vec<f64>,
    pub qdd_min: Vec<f64>,
    pub cap_scalar: [f64; 5],
    pub foot_singular: bool,
    pub capacity_feasible: bool,
    /// The capacity LPs' warm-start bases. The running copy lives in the capacity workspace;
    /// this one is filled when a state is saved and put back when it is restored.
    pub cap_bases: Vec<Basis>,
    /// Fatigue parameters and the exertion input.
    pub fatigue_model: i32,
    pub exertion: i32,
    pub fatigue_threshold: f64,
    pub group_strength: [f64; MuscleGroup::COUNT],
    pub task_exertion: Vec<f64>,
    /// Per-muscle three-compartment F, R, r (rows of 3).
    pub three: Vec<f64>,
    /// Fatigue state (`Fatigue::state`: pH, MA, MF, MR per muscle) at the current time.
    pub fatigue_state: Vec<f64>,
    /// Fatigue outputs of the last evaluation, and the drive it leaves for the next step.
    pub fatigue: Vec<f64>,
    pub ph: Vec<f64>,
    pub drive: Vec<f64>,
    /// Time of the last evaluation (-inf before the first): fmi2DoStep re-evaluates when the
    /// time moved, since fatigue, criterion 6 and the compliant tendon change with time even
    /// under constant inputs.
    pub eval_time: f64,
}

const STATE_MAGIC: &[u8; 8] = b"MYOFMUST";
const STATE_VERSION: u32 = 4;

impl State {
    fn new(model: &Model, vars: &[Variable], cws: &CapacityWorkspace, fatigue: &Fatigue) -> State {
        let nc = model.n_coordinates();
        let nl = model.n_leg();
        let nm = model.muscles.len();
        let mut s = State {
            time: 0.0,
            q: vec![0.0; nc],
            qd: vec![0.0; nc],
            qdd: vec![0.0; nc],
            load: ExternalLoad::default(),
            derivatives: 0,
            hist_len: 0,
            hist_t: [0.0; HISTORY],
            hist_q: vec![0.0; HISTORY * nc],
            tau: vec![0.0; nl],
            length: vec![0.0; nm],
            speed: vec![0.0; nm],
            moment_arm: vec![0.0; nm * nl],
            dirty: true,
            criterion: 5,
            tendon: 0,
            so_real: [2.0, 25e4, 1.0, 1.0],
            strength: vec![1.0; nm],
            force: vec![0.0; nm],
            activation: vec![0.0; nm],
            fiber_length: vec![0.0; nm],
            fmax: vec![0.0; nm],
            reserve: vec![0.0; nl],
            feasible: true,
            reaction_force: vec![0.0; 3 * (model.joints.len() - 1)],
            reaction_moment: vec![0.0; 3 * (model.joints.len() - 1)],
            carry: Carry::new(nm),
            so_lambda: vec![0.0; nl],
            so_warm: false,
            capacity_mode: 0,
            task_foot_point: [0.0; 3],
            hip_axis: [0.0; 3],
            torque_ratio: vec![0.0; nl],
            qdd_ratio: vec![0.0; nl],
            foot_direction: [0.0; 3],
            tau_max: vec![0.0; nl],
            tau_min: vec![0.0; nl],
            qdd_max: vec![0.0; nl],
            qdd_min: vec![0.0; nl],
            cap_scalar: [0.0; 5],
            foot_singular: false,
            capacity_feasible: true,
            cap_bases: cws.bases().to_vec(),
            fatigue_model: 0,
            exertion: 0,
            fatigue_threshold: 0.5,
            group_strength: [1.0; MuscleGroup::COUNT],
            task_exertion: vec![0.0; nl],
            three: (0..nm)
                .flat_map(|i| {
                    let p = fatigue.three_compartment_params(i);
                    [p.fatigue_rate, p.recovery_rate, p.rest_multiplier]
                })
                .collect(),
            fatigue_state: fatigue.state().to_vec(),
            fatigue: vec![1.0; nm],
            ph: fatigue.ph().to_vec(),
            drive: vec![0.0; nm],
            eval_time: f64::NEG_INFINITY,
        };
        for v in vars {
            if let (Some(x), Some(slot)) = (v.start, s.input_mut(v.role)) {
                *slot = x;
            }
            let x = v.start.unwrap_or(0.0);
            match v.role {
                Role::Derivatives
                | Role::Criterion
                | Role::Tendon
                | Role::CapacityMode
                | Role::FatigueModel
                | Role::Exertion => *s.integer_mut(v.role).expect("integer") = x as i32,
                r => {
                    if let Some(slot) = s.param_mut(r) {
                        *slot = x;
                    }
                }
            }
        }
        s
    }

    fn input_mut(&mut self, role: Role) -> Option<&mut f64> {
        Some(match role {
            Role::Q(i) => &mut self.q[i],
            Role::Qd(i) => &mut self.qd[i],
            Role::Qdd(i) => &mut self.qdd[i],
            Role::FootForce(k) => &mut self.load.force[k],
            Role::FootPoint(k) => &mut self.load.point[k],
            Role::FootTorque(k) => &mut self.load.torque[k],
            Role::TaskHipAxis(k) => &mut self.hip_axis[k],
            Role::TaskTorqueRatio(l) => &mut self.torque_ratio[l],
            Role::TaskQddRatio(l) => &mut self.qdd_ratio[l],
            Role::TaskFootDirection(k) => &mut self.foot_direction[k],
            Role::TaskExertion(l) => &mut self.task_exertion[l],
            _ => return None,
        })
    }

    fn integer_mut(&mut self, role: Role) -> Option<&mut i32> {
        Some(match role {
            Role::Derivatives => &mut self.derivatives,
            Role::Criterion => &mut self.criterion,
            Role::Tendon => &mut self.tendon,
            Role::CapacityMode => &mut self.capacity_mode,
            Role::FatigueModel => &mut self.fatigue_model,
            Role::Exertion => &mut self.exertion,
            _ => return None,
        })
    }

    fn boolean(&self, role: Role) -> Option<bool> {
        Some(match role {
            Role::Feasible => self.feasible,
            Role::FootSingular => self.foot_singular,
            Role::CapacityFeasible => self.capacity_feasible,
            _ => return None,
        })
    }

    fn param_mut(&mut self, role: Role) -> Option<&mut f64> {
        Some(match role {
            Role::ActivationExponent => &mut self.so_real[0],
            Role::SpecificTension => &mut self.so_real[1],
            Role::ReserveTorque => &mut self.so_real[2],
            Role::ReserveTolerance => &mut self.so_real[3],
            Role::Strength(m) => &mut self.strength[m],
            Role::TaskFootPoint(k) => &mut self.task_foot_point[k],
            Role::FatigueThreshold => &mut self.fatigue_threshold,
            Role::GroupStrength(g) => &mut self.group_strength[g],
            Role::FatigueRate(m) => &mut self.three[3 * m],
            Role::RecoveryRate(m) => &mut self.three[3 * m + 1],
            Role::RestMultiplier(m) => &mut self.three[3 * m + 2],
            _ => return None,
        })
    }

    fn so_settings(&self) -> SoSettings {
        SoSettings {
            criterion: Criterion::from_code(self.criterion).unwrap_or(Criterion::SumActivationP),
            tendon: if self.tendon == 1 {
                TendonMode::Compliant
            } else {
                TendonMode::Rigid
            },
            activation_exponent: self.so_real[0],
            specific_tension: self.so_real[1],
            reserve_torque: self.so_real[2],
            reserve_tolerance: self.so_real[3],
        }
    }

    fn real(&self, role: Role, n_leg: usize) -> Option<f64> {
        Some(match role {
            Role::Q(i) => self.q[i],
            Role::Qd(i) => self.qd[i],
            Role::Qdd(i) => self.qdd[i],
            Role::FootForce(k) => self.load.force[k],
            Role::FootPoint(k) => self.load.point[k],
            Role::FootTorque(k) => self.load.torque[k],
            Role::Tau(l) => self.tau[l],
            Role::Length(m) => self.length[m],
            Role::Speed(m) => self.speed[m],
            Role::MomentArm { muscle, leg } => self.moment_arm[muscle * n_leg + leg],
            Role::ActivationExponent => self.so_real[0],
            Role::SpecificTension => self.so_real[1],
            Role::ReserveTorque => self.so_real[2],
            Role::ReserveTolerance => self.so_real[3],
            Role::Strength(m) => self.strength[m],
            Role::Force(m) => self.force[m],
            Role::Activation(m) => self.activation[m],
            Role::FiberLength(m) => self.fiber_length[m],
            Role::Fmax(m) => self.fmax[m],
            Role::Reserve(l) => self.reserve[l],
            Role::ReactionForce { joint, k } => self.reaction_force[3 * joint + k],
            Role::ReactionMoment { joint, k } => self.reaction_moment[3 * joint + k],
            Role::TaskFootPoint(k) => self.task_foot_point[k],
            Role::TaskHipAxis(k) => self.hip_axis[k],
            Role::TaskTorqueRatio(l) => self.torque_ratio[l],
            Role::TaskQddRatio(l) => self.qdd_ratio[l],
            Role::TaskFootDirection(k) => self.foot_direction[k],
            Role::TauMax(l) => self.tau_max[l],
            Role::TauMin(l) => self.tau_min[l],
            Role::HipAxisMaxTorque => self.cap_scalar[0],
            Role::TorqueRatioMax => self.cap_scalar[1],
            Role::QddMax(l) => self.qdd_max[l],
            Role::QddMin(l) => self.qdd_min[l],
            Role::QddRatioMax => self.cap_scalar[2],
            Role::FootMaxForce => self.cap_scalar[3],
            Role::FootMaxAcceleration => self.cap_scalar[4],
            Role::FatigueThreshold => self.fatigue_threshold,
            Role::GroupStrength(g) => self.group_strength[g],
            Role::TaskExertion(l) => self.task_exertion[l],
            Role::Fatigue(m) => self.fatigue[m],
            Role::Ph(m) => self.ph[m],
            Role::FatigueRate(m) => self.three[3 * m],
            Role::RecoveryRate(m) => self.three[3 * m + 1],
            Role::RestMultiplier(m) => self.three[3 * m + 2],
            Role::Derivatives
            | Role::Criterion
            | Role::Tendon
            | Role::Feasible
            | Role::CapacityMode
            | Role::FootSingular
            | Role::CapacityFeasible
            | Role::FatigueModel
            | Role::Exertion => return None,
        })
    }

    /// Layout (little-endian): magic, u32 version, u32 sizes (coordinates, leg coordinates,
    /// muscles), then the fields in declaration order, f64 as IEEE bit patterns so a round
    /// trip is exact.
    fn write(&self, out: &mut Vec<u8>) {
        let f = |out: &mut Vec<u8>, v: &[f64]| {
            for x in v {
                out.extend_from_slice(&x.to_bits().to_le_bytes());
            }
        };
        out.extend_from_slice(STATE_MAGIC);
        for n in [
            STATE_VERSION,
            self.q.len() as u32,
            self.tau.len() as u32,
            self.length.len() as u32,
        ] {
            out.extend_from_slice(&n.to_le_bytes());
        }
        f(out, &[self.time]);
        f(out, &self.q);
        f(out, &self.qd);
        f(out, &self.qdd);
        f(out, &self.load.force);
        f(out, &self.load.point);
        f(out, &self.load.torque);
        out.extend_from_slice(&self.derivatives.to_le_bytes());
        out.extend_from_slice(&self.hist_len.to_le_bytes());
        f(out, &self.hist_t);
        f(out, &self.hist_q);
        f(out, &self.tau);
        f(out, &self.length);
        f(out, &self.speed);
        f(out, &self.moment_arm);
        out.push(self.dirty as u8);
        out.extend_from_slice(&self.criterion.to_le_bytes());
        out.extend_from_slice(&self.tendon.to_le_bytes());
        f(out, &self.so_real);
        f(out, &self.strength);
        for v in [
            &self.force,
            &self.activation,
            &self.fiber_length,
            &self.fmax,
            &self.reserve,
        ] {
            f(out, v);
        }
        out.push(self.feasible as u8);
        f(out, &self.reaction_force);
        f(out, &self.reaction_moment);
        f(out, &self.carry.activation);
        out.push(self.carry.time.is_some() as u8);
        f(out, &[self.carry.time.unwrap_or(0.0)]);
        f(out, &self.so_lambda);
        out.push(self.so_warm as u8);
        out.extend_from_slice(&self.capacity_mode.to_le_bytes());
        f(out, &self.task_foot_point);
        f(out, &self.hip_axis);
        f(out, &self.torque_ratio);
        f(out, &self.qdd_ratio);
        f(out, &self.foot_direction);
        for v in [&self.tau_max, &self.tau_min, &self.qdd_max, &self.qdd_min] {
            f(out, v);
        }
        f(out, &self.cap_scalar);
        out.push(self.foot_singular as u8);
        out.push(self.capacity_feasible as u8);
        for b in &self.cap_bases {
            b.encode(out);
        }
        out.extend_from_slice(&self.fatigue_model.to_le_bytes());
        out.extend_from_slice(&self.exertion.to_le_bytes());
        f(out, &[self.fatigue_threshold]);
        f(out, &self.group_strength);
        f(out, &self.task_exertion);
        f(out, &self.three);
        for v in [&self.fatigue_state, &self.fatigue, &self.ph, &self.drive] {
            f(out, v);
        }
        f(out, &[self.eval_time]);
    }

    /// Reads what [`State::write`] wrote into `self`, whose sizes must match; `self` is
    /// unchanged on error.
    fn read(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = Reader(bytes);
        if r.take(8)? != STATE_MAGIC {
            return Err("FMU state payload: bad magic".into());
        }
        let version = r.u32()?;
        if version != STATE_VERSION {
            return Err(format!(
                "FMU state version {version}; this FMU reads version {STATE_VERSION}"
            ));
        }
        let sizes = [r.u32()?, r.u32()?, r.u32()?];
        let want = [
            self.q.len() as u32,
            self.tau.len() as u32,
            self.length.len() as u32,
        ];
        if sizes != want {
            return Err(format!(
                "FMU state is for a model with (coordinates, leg coordinates, muscles) = {sizes:?}, this one has {want:?}"
            ));
        }
        let mut s = self.clone();
        r.f64s(std::slice::from_mut(&mut s.time))?;
        r.f64s(&mut s.q)?;
        r.f64s(&mut s.qd)?;
        r.f64s(&mut s.qdd)?;
        r.f64s(&mut s.load.force)?;
        r.f64s(&mut s.load.point)?;
        r.f64s(&mut s.load.torque)?;
        s.derivatives = r.u32()? as i32;
        s.hist_len = r.u32()?;
        r.f64s(&mut s.hist_t)?;
        r.f64s(&mut s.hist_q)?;
        r.f64s(&mut s.tau)?;
        r.f64s(&mut s.length)?;
        r.f64s(&mut s.speed)?;
        r.f64s(&mut s.moment_arm)?;
        s.dirty = r.take(1)?[0] != 0;
        s.criterion = r.u32()? as i32;
        s.tendon = r.u32()? as i32;
        r.f64s(&mut s.so_real)?;
        r.f64s(&mut s.strength)?;
        for v in [
            &mut s.force,
            &mut s.activation,
            &mut s.fiber_length,
            &mut s.fmax,
            &mut s.reserve,
        ] {
            r.f64s(v)?;
        }
        s.feasible = r.take(1)?[0] != 0;
        r.f64s(&mut s.reaction_force)?;
        r.f64s(&mut s.reaction_moment)?;
        r.f64s(&mut s.carry.activation)?;
        let has = r.take(1)?[0] != 0;
        let mut t = [0.0];
        r.f64s(&mut t)?;
        s.carry.time = has.then_some(t[0]);
        r.f64s(&mut s.so_lambda)?;
        s.so_warm = r.take(1)?[0] != 0;
        s.capacity_mode = r.u32()? as i32;
        r.f64s(&mut s.task_foot_point)?;
        r.f64s(&mut s.hip_axis)?;
        r.f64s(&mut s.torque_ratio)?;
        r.f64s(&mut s.qdd_ratio)?;
        r.f64s(&mut s.foot_direction)?;
        for v in [
            &mut s.tau_max,
            &mut s.tau_min,
            &mut s.qdd_max,
            &mut s.qdd_min,
        ] {
            r.f64s(v)?;
        }
        r.f64s(&mut s.cap_scalar)?;
        s.foot_singular = r.take(1)?[0] != 0;
        s.capacity_feasible = r.take(1)?[0] != 0;
        for b in &mut s.cap_bases {
            b.decode(&mut r.0).map_err(|e| format!("FMU state: {e}"))?;
        }
        s.fatigue_model = r.u32()? as i32;
        s.exertion = r.u32()? as i32;
        r.f64s(std::slice::from_mut(&mut s.fatigue_threshold))?;
        r.f64s(&mut s.group_strength)?;
        r.f64s(&mut s.task_exertion)?;
        r.f64s(&mut s.three)?;
        for v in [
            &mut s.fatigue_state,
            &mut s.fatigue,
            &mut s.ph,
            &mut s.drive,
        ] {
            r.f64s(v)?;
        }
        r.f64s(std::slice::from_mut(&mut s.eval_time))?;
        if !(0..=1).contains(&s.capacity_mode)
            || !(0..=2).contains(&s.fatigue_model)
            || !(0..=1).contains(&s.exertion)
        {
            return Err("FMU state: corrupt (capacity_mode, fatigue_model or exertion)".into());
        }
        if !(1..=6).contains(&s.criterion) || !(0..=1).contains(&s.tendon) {
            return Err("FMU state: corrupt (criterion or tendon)".into());
        }
        if !r.0.is_empty() {
            return Err(format!("FMU state: {} trailing bytes", r.0.len()));
        }
        if s.hist_len as usize > HISTORY || !(0..=1).contains(&s.derivatives) {
            return Err("FMU state: corrupt (history length or derivatives)".into());
        }
        *self = s;
        Ok(())
    }
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err("FMU state payload is truncated".into());
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }

    fn f64s(&mut self, v: &mut [f64]) -> Result<(), String> {
        for x in v {
            *x = f64::from_bits(u64::from_le_bytes(self.take(8)?.try_into().expect("8")));
        }
        Ok(())
    }
}

pub struct LegApp {
    model: Model,
    ws: Workspace,
    vars: Vec<Variable>,
    st: State,
    /// The start values, for fmi2Reset.
    start: State,
    /// Per variable: already warned about a value outside its range.
    warned: Vec<bool>,
    /// Scratch for the estimated qd, qdd (`derivatives` = 1).
    est_qd: Vec<f64>,
    est_qdd: Vec<f64>,
    /// The accelerations the last evaluation used (inputs or estimate), for the capacity.
    qdd_used: Vec<f64>,
    so: StaticOptimization,
    cap: Capacity,
    cws: CapacityWorkspace,
    cap_inputs: CapacityInputs,
    cap_settings: CapacitySettings,
    fatigue: Fatigue,
    /// Per muscle: its group's index, and muscle × group strength scale of this step.
    group: Vec<usize>,
    strength_eff: Vec<f64>,
    /// Scratch for `Fatigue::advance`.
    fatigue_scratch: Vec<f64>,
}

impl LegApp {
    /// Builds the slave from model data (JSON text), which must be the data this FMU was
    /// built from (same GUID).
    pub fn from_model_json(text: &str, origin: &str) -> Result<LegApp, String> {
        let guid = interface::guid(text)?;
        if guid != super::GUID {
            return Err(format!(
                "{origin}: model data with GUID {guid}, but this FMU was built for {} (resources edited after packaging?)",
                super::GUID
            ));
        }
        let model = Model::from_json(text).map_err(|e| format!("{origin}: {e}"))?;
        let spec = Spec::from_model_json(text)?;
        let vars = interface::variables(&spec);
        let names: Vec<&str> = model.muscles.iter().map(|m| m.name.as_str()).collect();
        let fatigue = Fatigue::new(&names, FatigueModel::None).map_err(|e| {
            format!("{origin}: {e} (fatigue groups are defined for gait2392's muscles)")
        })?;
        let cap = Capacity::new(&model);
        let cws = cap.workspace();
        let st = State::new(&model, &vars, &cws, &fatigue);
        let nc = model.n_coordinates();
        let nm = model.muscles.len();
        Ok(LegApp {
            ws: Workspace::new(&model),
            warned: vec![false; vars.len()],
            start: st.clone(),
            st,
            vars,
            est_qd: vec![0.0; nc],
            est_qdd: vec![0.0; nc],
            qdd_used: vec![0.0; nc],
            so: StaticOptimization::new(&model),
            cap_inputs: CapacityInputs::new(&model),
            cap_settings: CapacitySettings::new(&model),
            cap,
            cws,
            group: (0..nm).map(|i| fatigue.group(i).index()).collect(),
            strength_eff: vec![1.0; nm],
            fatigue_scratch: vec![0.0; nm],
            fatigue,
            model,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    fn var(&self, vr: u32, ty: Type, func: &str, log: &Logger) -> Option<&Variable> {
        match self.vars.get(vr as usize) {
            Some(v) if v.ty == ty => Some(v),
            Some(v) => {
                log.error(&format!(
                    "{func}: value reference {vr} is {}, a {} variable",
                    v.name,
                    v.ty.as_str()
                ));
                None
            }
            None => {
                log.error(&format!("{func}: unknown value reference {vr}"));
                None
            }
        }
    }

    /// qd and qdd at the current sample (time, q) from the committed history: the parabola
    /// through the last three samples (see `interface::DERIVATIVES_DESCRIPTION`).
    fn estimate_derivatives(&mut self) {
        let nc = self.st.q.len();
        let t0 = self.st.time;
        // Only samples strictly before the current one (always so, as DoStep commits at t
        // and moves on to t + h; checked so a bad state cannot divide by zero).
        let mut n = 0;
        let mut last = t0;
        for k in 0..self.st.hist_len as usize {
            if self.st.hist_t[k] < last {
                last = self.st.hist_t[k];
                n += 1;
            } else {
                break;
            }
        }
        let (q, h) = (&self.st.q, &self.st.hist_q);
        for c in 0..nc {
            let (qd, qdd) = match n {
                0 => (0.0, 0.0),
                1 => ((q[c] - h[c]) / (t0 - self.st.hist_t[0]), 0.0),
                _ => {
                    let (h1, h2) = (
                        t0 - self.st.hist_t[0],
                        self.st.hist_t[0] - self.st.hist_t[1],
                    );
                    let (q0, q1, q2) = (q[c], h[c], h[nc + c]);
                    let a = q0 / (h1 * (h1 + h2));
                    let b = q1 / (h1 * h2);
                    let d = q2 / (h2 * (h1 + h2));
                    (
                        q0 * (2.0 * h1 + h2) / (h1 * (h1 + h2)) - q1 * (h1 + h2) / (h1 * h2)
                            + q2 * h1 / (h2 * (h1 + h2)),
                        2.0 * (a - b + d),
                    )
                }
            };
            self.est_qd[c] = qd;
            self.est_qdd[c] = qdd;
        }
    }

    /// Evaluates the model at the current inputs if they changed. Allocates nothing.
    fn evaluate(&mut self, func: &str, log: &Logger) -> Status {
        if !self.st.dirty {
            return Status::Ok;
        }
        let (qd, qdd) = if self.st.derivatives == 1 {
            self.estimate_derivatives();
            (&self.est_qd, &self.est_qdd)
        } else {
            (&self.st.qd, &self.st.qdd)
        };
        self.model
            .evaluate(&mut self.ws, &self.st.q, qd, qdd, &self.st.load);
        self.qdd_used.copy_from_slice(qdd);
        self.st.eval_time = self.st.time;
        // Fatigue of the current state: its capacity scales the active forces of this step.
        self.fatigue.capacity_into(&mut self.st.fatigue);
        self.st.ph.copy_from_slice(self.fatigue.ph());
        self.so.active_scale.copy_from_slice(&self.st.fatigue);
        for (m, k) in self.strength_eff.iter_mut().enumerate() {
            *k = self.st.strength[m] * self.st.group_strength[self.group[m]];
        }
        let outs: [(&[f64], &mut Vec<f64>); 4] = [
            (&self.ws.tau, &mut self.st.tau),
            (&self.ws.length, &mut self.st.length),
            (&self.ws.speed, &mut self.st.speed),
            (&self.ws.moment_arm, &mut self.st.moment_arm),
        ];
        for (from, to) in outs {
            to.copy_from_slice(from);
        }
        let s = self.solve_muscles(func, log);
        if s >= Status::Error {
            return s;
        }
        let s = s.max(self.solve_capacity(func, log));
        self.st.dirty = false;
        let n_leg = self.st.tau.len();
        if let Some(v) = self.vars.iter().find(|v| {
            v.causality == Causality::Output
                && self.st.real(v.role, n_leg).is_some_and(|x| !x.is_finite())
        }) {
            log.error(&format!(
                "{func}: the model gave {} = {} at time {}",
                v.name,
                self.st.real(v.role, n_leg).unwrap_or(f64::NAN),
                self.st.time
            ));
            return Status::Error;
        }
        s
    }

    /// Static optimisation and joint reactions for the evaluated step (after the model).
    fn solve_muscles(&mut self, func: &str, log: &Logger) -> Status {
        let settings = self.st.so_settings();
        let prev = self.st.carry.previous(self.st.time);
        let status = self.so.solve(
            &self.model,
            &self.ws,
            &settings,
            prev.as_ref(),
            &self.strength_eff,
        );
        if !status.is_solved() {
            log.error(&format!(
                "{func}: static optimisation failed at time {}: solver status {status:?} (criterion {})",
                self.st.time, self.st.criterion
            ));
            return Status::Error;
        }
        // Criterion 4 goes through Clarabel and leaves no multipliers to warm-start from.
        let lambda = self.so.warm_start();
        self.st.so_warm = lambda.len() == self.st.so_lambda.len();
        if self.st.so_warm {
            self.st.so_lambda.copy_from_slice(lambda);
        }
        self.model.joint_reactions(&mut self.ws, &self.so.force);
        let outs: [(&[f64], &mut Vec<f64>); 5] = [
            (&self.so.force, &mut self.st.force),
            (&self.so.activation, &mut self.st.activation),
            (&self.so.fiber_length, &mut self.st.fiber_length),
            (&self.so.fmax, &mut self.st.fmax),
            (&self.so.reserve, &mut self.st.reserve),
        ];
        for (from, to) in outs {
            to.copy_from_slice(from);
        }
        for j in 1..self.model.joints.len() {
            for k in 0..3 {
                self.st.reaction_force[3 * (j - 1) + k] = self.ws.reaction_force[j][k];
                self.st.reaction_moment[3 * (j - 1) + k] = self.ws.reaction_moment[j][k];
            }
        }
        let was = self.st.feasible;
        self.st.feasible = self.so.feasible;
        if was && !self.so.feasible {
            // Once per transition, naming the coordinates, not once per step.
            let tol = settings.reserve_tolerance;
            let mut msg = format!(
                "{func}: at time {} the muscles cannot produce the motion; reserves above reserve_tolerance = {tol} N.m at",
                self.st.time
            );
            for (c, r) in self.model.leg_coordinates().iter().zip(&self.so.reserve) {
                if r.abs() >= tol {
                    msg.push_str(&format!(" {} ({r:.3} N.m)", c.name));
                }
            }
            log.warning(&msg);
            return Status::Warning;
        }
        Status::Ok
    }

    /// The capacity LPs on the static optimisation's force bounds of this step (so strength
    /// and fatigue act on both alike), and the drive the next fatigue step takes.
    fn solve_capacity(&mut self, func: &str, log: &Logger) -> Status {
        let nm = self.model.muscles.len();
        let rigid = self.st.tendon == 0;
        for i in 0..nm {
            // The rigid-tendon SO leaves passive force out (as OpenSim's); capacity keeps it.
            let p = if rigid {
                self.strength_eff[i] * self.cap.muscles[i].rigid_passive_force(self.ws.length[i])
            } else {
                0.0
            };
            self.cws.f_min[i] = self.so.fmin[i] + p;
            self.cws.f_max[i] = self.so.fmax[i] + p;
        }
        let ci = &mut self.cap_inputs;
        ci.hip_axis = self.st.hip_axis;
        ci.torque_ratio.copy_from_slice(&self.st.torque_ratio);
        ci.acceleration_ratio.copy_from_slice(&self.st.qdd_ratio);
        ci.foot_direction = self.st.foot_direction;
        let settings = CapacitySettings {
            mode: if self.st.capacity_mode == 1 {
                CapacityMode::KeepTask
            } else {
                CapacityMode::OthersFree
            },
            foot_point: self.st.task_foot_point,
            ..self.cap_settings
        };
        // Maximal exertion: the coordinate with the largest |task.exertion|.
        let mut exert: Option<(usize, f64)> = None;
        if self.st.exertion == 1 {
            for (l, &e) in self.st.task_exertion.iter().enumerate() {
                if e != 0.0 && exert.is_none_or(|(_, b)| e.abs() > b.abs()) {
                    exert = Some((l, e));
                }
            }
        }
        self.cws.record(exert.map(|(l, e)| {
            if e > 0.0 {
                Slot::TauMax(l)
            } else {
                Slot::TauMin(l)
            }
        }));
        let status = self.cap.compute(
            &self.model,
            &self.ws,
            &self.st.load,
            &self.cap_inputs,
            &settings,
            &self.qdd_used,
            &mut self.cws,
        );
        let o = &self.cws.out;
        let st = &mut self.st;
        st.tau_max.copy_from_slice(&o.tau_max);
        st.tau_min.copy_from_slice(&o.tau_min);
        st.qdd_max.copy_from_slice(&o.qdd_max);
        st.qdd_min.copy_from_slice(&o.qdd_min);
        st.cap_scalar = [
            o.hip_axis_max_torque,
            o.torque_ratio_max,
            o.qdd_ratio_max,
            o.foot_max_force,
            o.foot_max_acceleration,
        ];
        // What drives fatigue over the coming step: the task's activations, or those of the
        // maximal-torque LP (back from its forces through the affine force model) times the
        // effort.
        match (st.exertion, exert, self.cws.recorded()) {
            (0, _, _) => st.drive.copy_from_slice(&st.activation),
            (_, Some((_, e)), Some(x)) => {
                for (i, d) in st.drive.iter_mut().enumerate() {
                    let amin = self.cap.muscles[i].minimum_activation;
                    let span = self.cws.f_max[i] - self.cws.f_min[i];
                    let u = if span > 0.0 {
                        ((x[i] - self.cws.f_min[i]) / span).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    *d = e.abs() * (amin + (1.0 - amin) * u);
                }
            }
            _ => st.drive.fill(0.0),
        }
        let (was_feasible, was_singular) = (st.capacity_feasible, st.foot_singular);
        st.capacity_feasible = status.feasible;
        st.foot_singular = status.foot_singular;
        let mut out = Status::Ok;
        if was_feasible && !status.feasible {
            let mut msg = format!(
                "{func}: at time {} a capacity LP has no solution; reported as 0 with capacity.feasible = false:",
                st.time
            );
            let legs = self.model.leg_coordinates();
            let nl = legs.len();
            for (k, info) in self.cws.lp_info.iter().enumerate() {
                if matches!(
                    info.status,
                    crate::capacity::simplex::LpStatus::Optimal
                        | crate::capacity::simplex::LpStatus::Unsolved
                ) {
                    continue;
                }
                let Some(slot) = Slot::from_index(k, nl) else {
                    continue;
                };
                let name = match slot {
                    Slot::TauMax(c) => format!("tau_max.{}", legs[c].name),
                    Slot::TauMin(c) => format!("tau_min.{}", legs[c].name),
                    Slot::QddMax(c) => format!("qdd_max.{}", legs[c].name),
                    Slot::QddMin(c) => format!("qdd_min.{}", legs[c].name),
                    Slot::HipAxis => "hip_axis.max_torque".into(),
                    Slot::TorqueRatio => "torque_ratio.max".into(),
                    Slot::QddRatio => "qdd_ratio.max".into(),
                    Slot::FootForce => "foot.max_force".into(),
                    Slot::FootAcceleration => "foot.max_acceleration".into(),
                };
                msg.push_str(&format!(" {name} ({:?})", info.status));
            }
            log.warning(&msg);
            out = Status::Warning;
        }
        if !was_singular && status.foot_singular {
            log.warning(&format!(
                "{func}: at time {} the foot force or acceleration LP is unbounded (singular posture, straight knee?): reported at its cap ({} N, {} m/s2) with foot.singular = true",
                st.time, settings.foot_force_cap, settings.foot_acceleration_cap
            ));
            out = Status::Warning;
        }
        out
    }

    /// Puts the fatigue parameters of the state into the fatigue model.
    fn configure_fatigue(&mut self) {
        let model = FatigueModel::from_index(self.st.fatigue_model as i64).unwrap_or_default();
        self.fatigue.set_model(model);
        // The three-compartment target load is a fraction of the fresh maximum: the SO's
        // activations are fractions of the fatigued one (their bounds carry the capacity), a
        // maximal effort e is e of the fresh maximum.
        self.fatigue.set_drive_basis(if self.st.exertion == 0 {
            DriveBasis::Remaining
        } else {
            DriveBasis::Fresh
        });
        // In range: the parameters' bounds are the model's.
        let _ = self
            .fatigue
            .set_fatigue_threshold(self.st.fatigue_threshold);
        for i in 0..self.fatigue.n_muscles() {
            let mut p = *self.fatigue.three_compartment_params(i);
            [p.fatigue_rate, p.recovery_rate, p.rest_multiplier] = [
                self.st.three[3 * i],
                self.st.three[3 * i + 1],
                self.st.three[3 * i + 2],
            ];
            let _ = self.fatigue.set_three_compartment_params(i, p);
        }
    }

    /// Adds the current sample (time, q) to the history, newest first.
    fn commit_sample(&mut self) {
        let nc = self.st.q.len();
        self.st.hist_t.copy_within(0..HISTORY - 1, 1);
        self.st.hist_q.copy_within(0..(HISTORY - 1) * nc, nc);
        self.st.hist_t[0] = self.st.time;
        self.st.hist_q[..nc].copy_from_slice(&self.st.q);
        self.st.hist_len = (self.st.hist_len + 1).min(HISTORY as u32);
    }
}

impl Slave for LegApp {
    type State = State;

    fn guid() -> &'static str {
        super::GUID
    }

    fn instantiate(resources: Option<&Path>, log: &Logger) -> Result<Self, String> {
        let Some(dir) = resources else {
            return LegApp::from_model_json(super::EMBEDDED_MODEL, "embedded model data");
        };
        let file = dir.join(super::MODEL_FILE);
        match std::fs::read_to_string(&file) {
            Ok(text) => LegApp::from_model_json(&text, &file.display().to_string()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                // The embedded copy is the same data (same GUID), so carry on with it.
                log.warning(&format!(
                    "fmi2Instantiate: {} not found; using the model data built into the binary",
                    file.display()
                ));
                LegApp::from_model_json(super::EMBEDDED_MODEL, "embedded model data")
            }
            Err(e) => Err(format!("{}: {e}", file.display())),
        }
    }

    fn reset(&mut self, _log: &Logger) -> Status {
        self.st.clone_from(&self.start);
        self.warned.fill(false);
        self.so.reset();
        self.cws.reset_bases();
        self.fatigue.reset();
        self.configure_fatigue();
        Status::Ok
    }

    fn setup_experiment(&mut self, start_time: f64, _stop: Option<f64>, log: &Logger) -> Status {
        if !start_time.is_finite() {
            log.error(&format!("fmi2SetupExperiment: startTime = {start_time}"));
            return Status::Error;
        }
        self.st.time = start_time;
        self.st.dirty = true;
        Status::Ok
    }

    fn exit_initialization_mode(&mut self, log: &Logger) -> Status {
        self.configure_fatigue();
        self.evaluate("fmi2ExitInitializationMode", log)
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Status {
        let now = self.st.time;
        if (t - now).abs() > 1e-9 * (1.0 + now.abs()) {
            log.error(&format!(
                "fmi2DoStep: currentCommunicationPoint {t} but the FMU is at time {now} (restore an FMU state to go back)"
            ));
            return Status::Error;
        }
        // Take the importer's clock, so that rounding in t + h does not accumulate.
        if t != now {
            self.st.time = t;
            self.st.dirty |= self.st.derivatives == 1;
        }
        // Time moved since the outputs were computed: fatigue and the previous-step terms
        // changed even if no input did.
        self.st.dirty |= self.st.eval_time != t;
        let s = self.evaluate("fmi2DoStep", log);
        if s >= Status::Error {
            return s;
        }
        self.commit_sample();
        // From the state, not the solver: after a restore they are the restored outputs.
        let st = &mut self.st;
        st.carry.activation.copy_from_slice(&st.activation);
        st.carry.time = Some(t);
        if self.fatigue.model() != FatigueModel::None {
            if let Err(e) = self
                .fatigue
                .advance(h, &self.st.drive, &mut self.fatigue_scratch)
            {
                log.error(&format!("fmi2DoStep: at time {t}: {e}"));
                return Status::Error;
            }
            self.st.fatigue_state.copy_from_slice(self.fatigue.state());
        }
        self.st.time = t + h;
        s
    }

    fn time(&self) -> f64 {
        self.st.time
    }

    fn get_real(&mut self, vr: &[u32], value: &mut [f64], log: &Logger) -> Status {
        for &r in vr {
            let Some(v) = self.var(r, Type::Real, "fmi2GetReal", log) else {
                return Status::Error;
            };
            if v.causality == Causality::Output && self.st.dirty {
                let s = self.evaluate("fmi2GetReal", log);
                if s >= Status::Error {
                    return s;
                }
            }
        }
        let n_leg = self.st.tau.len();
        for (&r, out) in vr.iter().zip(value) {
            *out = self
                .st
                .real(self.vars[r as usize].role, n_leg)
                .expect("Real role");
        }
        Status::Ok
    }

    fn set_real(&mut self, vr: &[u32], value: &[f64], phase: Phase, log: &Logger) -> Status {
        // Check everything first, so a refused call changes nothing.
        for (&r, &x) in vr.iter().zip(value) {
            let Some(v) = self.var(r, Type::Real, "fmi2SetReal", log) else {
                return Status::Error;
            };
            if v.causality == Causality::Output {
                log.error(&format!(
                    "fmi2SetReal: {} is an output, it cannot be set",
                    v.name
                ));
                return Status::Error;
            }
            if v.causality == Causality::Parameter {
                if phase == Phase::Stepping {
                    log.error(&format!(
                        "fmi2SetReal: {} is a fixed parameter: set it before fmi2ExitInitializationMode",
                        v.name
                    ));
                    return Status::Error;
                }
                if !(v.min..=v.max).contains(&x) {
                    log.error(&format!(
                        "fmi2SetReal: {} = {x} refused: allowed {}..={}",
                        v.name, v.min, v.max
                    ));
                    return Status::Error;
                }
            }
            if !x.is_finite() {
                log.error(&format!(
                    "fmi2SetReal: {} = {x} refused: inputs must be finite",
                    v.name
                ));
                return Status::Error;
            }
        }
        let mut status = Status::Ok;
        for (&r, &x) in vr.iter().zip(value) {
            let v = &self.vars[r as usize];
            let [lo, hi] = v.warn_range.unwrap_or([v.min, v.max]);
            if !(lo..=hi).contains(&x) && !self.warned[r as usize] {
                self.warned[r as usize] = true;
                log.warning(&format!(
                    "fmi2SetReal: {} = {x} is outside its range [{lo}, {hi}]; used as given (warned once per instance)",
                    v.name
                ));
                status = Status::Warning;
            }
            let role = v.role;
            match self.st.input_mut(role) {
                Some(slot) => *slot = x,
                None => *self.st.param_mut(role).expect("input or parameter role") = x,
            }
        }
        if !vr.is_empty() {
            self.st.dirty = true;
        }
        status
    }

    fn get_integer(&mut self, vr: &[u32], value: &mut [i32], log: &Logger) -> Status {
        for (&r, out) in vr.iter().zip(value) {
            let Some(v) = self.var(r, Type::Integer, "fmi2GetInteger", log) else {
                return Status::Error;
            };
            let role = v.role;
            *out = *self
                .st
                .integer_mut(role)
                .unwrap_or_else(|| unreachable!("Integer variable with role {role:?}"));
        }
        Status::Ok
    }

    fn set_integer(&mut self, vr: &[u32], value: &[i32], phase: Phase, log: &Logger) -> Status {
        for (&r, &x) in vr.iter().zip(value) {
            let Some(v) = self.var(r, Type::Integer, "fmi2SetInteger", log) else {
                return Status::Error;
            };
            if phase == Phase::Stepping {
                log.error(&format!(
                    "fmi2SetInteger: {} is a fixed parameter: set it before fmi2ExitInitializationMode",
                    v.name
                ));
                return Status::Error;
            }
            if !(v.min..=v.max).contains(&(x as f64)) {
                log.error(&format!(
                    "fmi2SetInteger: {} = {x} refused: allowed {}..={}",
                    v.name, v.min, v.max
                ));
                return Status::Error;
            }
        }
        for (&r, &x) in vr.iter().zip(value) {
            let role = self.vars[r as usize].role;
            *self
                .st
                .integer_mut(role)
                .unwrap_or_else(|| unreachable!("Integer variable with role {role:?}")) = x;
            self.st.dirty = true;
        }
        Status::Ok
    }

    fn get_boolean(&mut self, vr: &[u32], value: &mut [i32], log: &Logger) -> Status {
        for &r in vr {
            if self.var(r, Type::Boolean, "fmi2GetBoolean", log).is_none() {
                return Status::Error;
            }
        }
        if self.st.dirty {
            let s = self.evaluate("fmi2GetBoolean", log);
            if s >= Status::Error {
                return s;
            }
        }
        for (&r, out) in vr.iter().zip(value) {
            let role = self.vars[r as usize].role;
            *out = self
                .st
                .boolean(role)
                .unwrap_or_else(|| unreachable!("Boolean variable with role {role:?}"))
                as i32;
        }
        Status::Ok
    }

    fn new_state(&self) -> State {
        let mut s = self.st.clone();
        s.cap_bases.clone_from_slice(self.cws.bases());
        s
    }

    fn save_state(&self, into: &mut State) {
        into.clone_from(&self.st);
        into.cap_bases.clone_from_slice(self.cws.bases());
    }

    fn restore_state(&mut self, from: &State) {
        self.st.clone_from(from);
        self.cws.set_bases(&self.st.cap_bases);
        // Checked when deserialised; a state taken from this instance is valid.
        if self.fatigue.set_state(&self.st.fatigue_state).is_err() {
            self.fatigue.reset();
        }
        self.configure_fatigue();
        // The solver continues from the multipliers it had when the state was taken.
        if self.st.so_warm {
            let n = self.model.muscles.len() + self.model.n_leg();
            if self.so.set_warm_start(n, &self.st.so_lambda).is_err() {
                self.so.reset();
            }
        } else {
            self.so.reset();
        }
    }

    fn serialize_state(&self, state: &State, out: &mut Vec<u8>) {
        state.write(out);
    }

    fn deserialize_state(&self, bytes: &[u8], into: &mut State) -> Result<(), String> {
        let mut s = into.clone();
        s.read(bytes)?;
        self.fatigue
            .clone()
            .set_state(&s.fatigue_state)
            .map_err(|e| format!("FMU state: {e}"))?;
        *into = s;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn app() -> LegApp {
        LegApp::from_model_json(super::super::EMBEDDED_MODEL, "embedded").unwrap()
    }

    #[test]
    fn state_round_trips_every_field() {
        let a = app();
        let mut s = a.new_state();
        // Distinct values everywhere, including a NaN payload and -0.0, so a field the reader
        // skips or swaps shows.
        let mut k = 0.5;
        let mut next = || {
            k += 1.25;
            k
        };
        s.time = next();
        for v in [
            &mut s.q,
            &mut s.qd,
            &mut s.qdd,
            &mut s.hist_q,
            &mut s.tau,
            &mut s.length,
            &mut s.speed,
            &mut s.moment_arm,
            &mut s.torque_ratio,
            &mut s.tau_min,
            &mut s.qdd_max,
            &mut s.fatigue,
            &mut s.drive,
            &mut s.task_exertion,
        ] {
            v.iter_mut().for_each(|x| *x = next());
        }
        s.cap_scalar = [next(), next(), next(), next(), next()];
        s.fatigue_threshold = next();
        s.eval_time = next();
        s.capacity_mode = 1;
        s.fatigue_model = 2;
        s.foot_singular = true;
        s.load.force = [next(), -0.0, next()];
        s.load.point = [next(), next(), next()];
        s.load.torque = [next(), next(), next()];
        s.hist_t = [next(), next()];
        s.hist_len = 2;
        s.derivatives = 1;
        s.dirty = false;
        let mut bytes = Vec::new();
        s.write(&mut bytes);
        let mut t = a.new_state();
        t.read(&bytes).unwrap();
        assert_eq!(t, s);
        assert_eq!(t.load.force[1].to_bits(), (-0.0f64).to_bits());
        // Truncated or padded payloads are refused and leave the target alone.
        let before = t.clone();
        assert!(t.read(&bytes[..bytes.len() - 1]).is_err());
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(t.read(&longer).is_err());
        assert_eq!(t, before);
    }

    #[test]
    fn interface_constants_match_the_libraries() {
        let names: Vec<&str> = MuscleGroup::ALL.iter().map(|g| g.name()).collect();
        assert_eq!(names, interface::muscle_groups().collect::<Vec<_>>());
        assert_eq!(crate::capacity::FOOT_POINT_R, interface::FOOT_POINT_R);
    }

    #[test]
    fn derivative_estimate_is_exact_for_a_parabola() {
        let mut a = app();
        let nc = a.st.q.len();
        let f = |t: f64| 0.3 * t * t - 0.2 * t + 0.1;
        // Variable spacing: samples at 0.0, 0.1, 0.25, current at 0.3.
        for t in [0.0, 0.1, 0.25] {
            a.st.time = t;
            a.st.q.fill(f(t));
            a.commit_sample();
        }
        a.st.time = 0.3;
        a.st.q.fill(f(0.3));
        a.estimate_derivatives();
        for c in 0..nc {
            assert!(
                (a.est_qd[c] - (0.6 * 0.3 - 0.2)).abs() < 1e-12,
                "{}",
                a.est_qd[c]
            );
            assert!((a.est_qdd[c] - 0.6).abs() < 1e-10, "{}", a.est_qdd[c]);
        }
    }
}
