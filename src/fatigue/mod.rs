//! Muscle fatigue: per-muscle remaining capacity (0..1) that scales each muscle's active force.
//!
//! Models ([`FatigueModel`]):
//! - 0 `None`: capacity 1.
//! - 1 `GiatPh`: intracellular pH of Giat et al., as in Komura et al. (1999) section 9
//!   ([`giat`]); capacity is the normalised force f_N(pH) of eq. 44, which multiplies the
//!   contractile force (eq. 45).
//! - 2 `ThreeCompartment`: Xia & Frey-Law (2008) with the rest multiplier of Looft et al.
//!   (2018) ([`three_compartment`]); capacity is 1 − MF.
//!
//! Built for an FMU: all state lives in one `Vec<f64>` ([`Fatigue::state`]) that can be copied
//! and restored bit for bit; [`Fatigue::advance`] allocates nothing, and its results do not
//! depend on how a run is cut into communication steps (Giat: exact solution over the step;
//! three-compartment: RK4 on a fixed internal sub-step of at most 1 ms).
//!
//! The drive is one activation (0..1) per muscle and step, held over the step; where it comes
//! from (static optimisation or maximal effort from the capacity LP) is the caller's choice.
//! Units SI (s).

pub mod giat;
/// The muscle groups are facts of the model (`myofmu-facts`), shared with the interface,
/// which names the `strength_scale.<group>` and three-compartment parameters after them and
/// starts them at their published defaults.
pub use myofmu_facts::groups;
pub mod three_compartment;

use std::fmt;

pub use giat::{GiatParams, KOMURA_THRESHOLD};
pub use groups::{group_of, Joint, MuscleGroup, ThreeCompartmentParams};
pub use three_compartment::Compartments;

/// Which fatigue model runs (the FMU's `fatigue_model` parameter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum FatigueModel {
    #[default]
    None = 0,
    GiatPh = 1,
    ThreeCompartment = 2,
}

crate::choices::integer_choices!(FatigueModel, "fatigue_model", "0 (none), 1 (Giat pH) or 2 (three-compartment)", {
    0 => None,
    1 => GiatPh,
    2 => ThreeCompartment,
});

impl FatigueModel {
    pub fn index(self) -> i64 {
        self as i64
    }
}

/// What the drive of the three-compartment model is a fraction of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DriveBasis {
    /// Of the fresh (unfatigued) maximum: target load TL = drive. Right for activations
    /// computed with unfatigued strength, and for maximal effort (drive 1).
    #[default]
    Fresh,
    /// Of the remaining capacity: TL = drive · (1 − MF), evaluated continuously inside the
    /// step. Right for activations from an optimisation that already used the fatigued
    /// strength, where activation a means force a · capacity · F_max.
    Remaining,
}

/// Rejected input; the instance is unchanged when one is returned.
#[derive(Clone, Debug, PartialEq)]
pub enum FatigueError {
    /// A slice had the wrong length.
    Length {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A step size that is negative or not finite.
    Step(f64),
    /// A NaN or infinite drive for the muscle with this index.
    Drive(usize),
    /// A muscle name gait2392 does not have.
    UnknownMuscle(String),
    /// An index past the muscles.
    Index(usize),
    /// A parameter or state value out of its domain.
    Invalid(&'static str),
    /// A three-compartment step longer than [`MAX_THREE_COMPARTMENT_STEP`].
    StepTooLong(f64),
}

/// Longest step (s) the three-compartment model takes in one call: its fixed sub-steps
/// (1 ms, what keeps results independent of the communication step) make the cost grow with
/// the step, so a longer one is refused (60 s: 6e4 sub-steps per muscle, tens of
/// milliseconds) rather than run for minutes; take several steps instead.
pub const MAX_THREE_COMPARTMENT_STEP: f64 = 60.0;

impl fmt::Display for FatigueError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FatigueError::Length {
                what,
                expected,
                got,
            } => write!(f, "fatigue: {what} has length {got}, expected {expected}"),
            FatigueError::Step(dt) => {
                write!(f, "fatigue: step size {dt} is not a finite value >= 0")
            }
            FatigueError::Drive(i) => write!(f, "fatigue: drive of muscle {i} is not finite"),
            FatigueError::StepTooLong(dt) => write!(
                f,
                "fatigue: a step of {dt:e} s is longer than the three-compartment model takes at once ({MAX_THREE_COMPARTMENT_STEP} s); take several steps"
            ),
            FatigueError::UnknownMuscle(m) => write!(f, "fatigue: unknown muscle {m:?}"),
            FatigueError::Index(i) => write!(f, "fatigue: no muscle {i}"),
            FatigueError::Invalid(what) => write!(f, "fatigue: invalid {what}"),
        }
    }
}

impl std::error::Error for FatigueError {}

/// Largest internal step of the three-compartment integration (s): 1 ms keeps RK4's error far
/// below 1e-6 for L = 10 s⁻¹, and communication steps that are whole milliseconds then all
/// integrate on the same grid.
pub const MAX_SUBSTEP: f64 = 1e-3;

/// Default rest threshold: gait2392's Thelen2003 `minimum_activation` (0.01). Activations do
/// not go below it, so a muscle held at its floor counts as resting (TL = 0 in Looft 2018).
pub const REST_THRESHOLD: f64 = 0.01;

/// Fatigue state and parameters of every muscle of one leg.
#[derive(Clone, Debug)]
pub struct Fatigue {
    model: FatigueModel,
    groups: Vec<MuscleGroup>,
    giat: Vec<GiatParams>,
    three: Vec<ThreeCompartmentParams>,
    strength: [f64; MuscleGroup::COUNT],
    fatigue_threshold: f64,
    rest_threshold: f64,
    basis: DriveBasis,
    max_substep: f64,
    /// `[pH; n] [MA; n] [MF; n] [MR; n]`, whatever the model (fixed size for FMU states).
    state: Vec<f64>,
}

impl Fatigue {
    /// An instance for the named gait2392 muscles (OpenSim names, e.g. `soleus_r`), at rest,
    /// with the published defaults.
    pub fn new<S: AsRef<str>>(muscles: &[S], model: FatigueModel) -> Result<Self, FatigueError> {
        let groups = muscles
            .iter()
            .map(|m| {
                group_of(m.as_ref()).ok_or_else(|| FatigueError::UnknownMuscle(m.as_ref().into()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self::with_groups(&groups, model))
    }

    /// An instance for muscles of the given groups, at rest, with the published defaults.
    pub fn with_groups(groups: &[MuscleGroup], model: FatigueModel) -> Self {
        let n = groups.len();
        let mut f = Fatigue {
            model,
            groups: groups.to_vec(),
            giat: vec![GiatParams::default(); n],
            three: groups
                .iter()
                .map(|g| g.three_compartment_defaults())
                .collect(),
            strength: [1.0; MuscleGroup::COUNT],
            fatigue_threshold: KOMURA_THRESHOLD,
            rest_threshold: REST_THRESHOLD,
            basis: DriveBasis::Fresh,
            max_substep: MAX_SUBSTEP,
            state: vec![0.0; 4 * n],
        };
        f.reset();
        f
    }

    pub fn n_muscles(&self) -> usize {
        self.groups.len()
    }

    pub fn model(&self) -> FatigueModel {
        self.model
    }

    /// Switches the model; the state is kept (each model has its own part of it).
    pub fn set_model(&mut self, model: FatigueModel) {
        self.model = model;
    }

    /// Every muscle to rest: pH at its resting value, MA = MF = 0, MR = 1.
    pub fn reset(&mut self) {
        let n = self.n_muscles();
        for i in 0..n {
            self.state[i] = self.giat[i].ph_rest();
            self.state[n + i] = Compartments::REST.active;
            self.state[2 * n + i] = Compartments::REST.fatigued;
            self.state[3 * n + i] = Compartments::REST.resting;
        }
    }

    /// Whether [`Fatigue::advance`] takes a step of `dt` seconds.
    pub fn check_step(&self, dt: f64) -> Result<(), FatigueError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(FatigueError::Step(dt));
        }
        if self.model == FatigueModel::ThreeCompartment && dt > MAX_THREE_COMPARTMENT_STEP {
            return Err(FatigueError::StepTooLong(dt));
        }
        Ok(())
    }

    /// Advances every muscle by `dt` seconds with `drive[i]` (activation, clamped to 0..1) held
    /// over the step, and writes each muscle's remaining capacity (0..1) to `capacity`.
    /// Allocates nothing. On error nothing changes.
    pub fn advance(
        &mut self,
        dt: f64,
        drive: &[f64],
        capacity: &mut [f64],
    ) -> Result<(), FatigueError> {
        let n = self.n_muscles();
        self.check_step(dt)?;
        check_len("drive", n, drive.len())?;
        check_len("capacity", n, capacity.len())?;
        if let Some(i) = drive.iter().position(|a| !a.is_finite()) {
            return Err(FatigueError::Drive(i));
        }
        match self.model {
            FatigueModel::None => {}
            FatigueModel::GiatPh => {
                for (i, &a) in drive.iter().enumerate() {
                    let fatigue = a.clamp(0.0, 1.0) > self.fatigue_threshold;
                    self.state[i] = self.giat[i].step(self.state[i], fatigue, dt);
                }
            }
            FatigueModel::ThreeCompartment => {
                // Same sub-step for every dt that is a whole number of max_substep (the
                // 1e-9 guards against dt/h rounding just above an integer).
                let k = ((dt / self.max_substep) - 1e-9).ceil().max(1.0);
                let h = dt / k;
                let k = k as usize;
                for (i, &a) in drive.iter().enumerate() {
                    let a = a.clamp(0.0, 1.0);
                    let rest = a <= self.rest_threshold;
                    let p = &self.three[i];
                    let mut x = self.compartments(i);
                    for _ in 0..k {
                        let tl = match self.basis {
                            DriveBasis::Fresh => a,
                            DriveBasis::Remaining => a * x.capacity(),
                        };
                        x = three_compartment::rk4(p, x, tl, rest, h);
                    }
                    self.state[n + i] = x.active;
                    self.state[2 * n + i] = x.fatigued;
                    self.state[3 * n + i] = x.resting;
                }
            }
        }
        self.capacity_into(capacity);
        Ok(())
    }

    /// Remaining capacity of muscle `i` (0..1) under the current model.
    pub fn capacity(&self, i: usize) -> f64 {
        let n = self.n_muscles();
        match self.model {
            FatigueModel::None => 1.0,
            FatigueModel::GiatPh => self.giat[i].f_norm(self.state[i]),
            FatigueModel::ThreeCompartment => 1.0 - self.state[2 * n + i],
        }
    }

    /// All capacities into `out` (length n; shorter slices get the first muscles).
    pub fn capacity_into(&self, out: &mut [f64]) {
        for (i, c) in out.iter_mut().enumerate().take(self.n_muscles()) {
            *c = self.capacity(i);
        }
    }

    /// The factor on muscle `i`'s active force: strength scale of its group × capacity.
    pub fn force_scale(&self, i: usize) -> f64 {
        self.strength[self.groups[i].index()] * self.capacity(i)
    }

    /// All force scales into `out`.
    pub fn force_scale_into(&self, out: &mut [f64]) {
        for (i, c) in out.iter_mut().enumerate().take(self.n_muscles()) {
            *c = self.force_scale(i);
        }
    }

    /// Intracellular pH of every muscle (Giat model; at rest under the other models).
    pub fn ph(&self) -> &[f64] {
        &self.state[..self.n_muscles()]
    }

    /// Compartments of muscle `i` (three-compartment model; at rest under the other models).
    pub fn compartments(&self, i: usize) -> Compartments {
        let n = self.n_muscles();
        Compartments {
            active: self.state[n + i],
            fatigued: self.state[2 * n + i],
            resting: self.state[3 * n + i],
        }
    }

    /// The whole state, `[pH; n] [MA; n] [MF; n] [MR; n]`, for FMU state saving.
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    pub fn state_len(&self) -> usize {
        self.state.len()
    }

    /// Restores a state from [`Fatigue::state`] bit for bit, after checking it: length 4n,
    /// finite, pH in (0, 14], compartments in [0, 1] summing to 1 within 1e-9.
    pub fn set_state(&mut self, s: &[f64]) -> Result<(), FatigueError> {
        let n = self.n_muscles();
        check_len("state", 4 * n, s.len())?;
        if s.iter().any(|v| !v.is_finite()) {
            return Err(FatigueError::Invalid("state: not finite"));
        }
        if s[..n].iter().any(|&ph| !(ph > 0.0 && ph <= 14.0)) {
            return Err(FatigueError::Invalid("state: pH outside (0, 14]"));
        }
        if s[n..].iter().any(|&m| !(0.0..=1.0).contains(&m)) {
            return Err(FatigueError::Invalid("state: compartment outside [0, 1]"));
        }
        if (0..n).any(|i| (s[n + i] + s[2 * n + i] + s[3 * n + i] - 1.0).abs() > 1e-9) {
            return Err(FatigueError::Invalid("state: MA + MF + MR != 1"));
        }
        self.state.copy_from_slice(s);
        Ok(())
    }

    pub fn group(&self, i: usize) -> MuscleGroup {
        self.groups[i]
    }

    pub fn groups(&self) -> &[MuscleGroup] {
        &self.groups
    }

    /// Strength scale of a group (training > 1, weakness < 1; default 1).
    pub fn strength_scale(&self, g: MuscleGroup) -> f64 {
        self.strength[g.index()]
    }

    pub fn set_strength_scale(&mut self, g: MuscleGroup, s: f64) -> Result<(), FatigueError> {
        if !(s.is_finite() && s >= 0.0) {
            return Err(FatigueError::Invalid("strength scale"));
        }
        self.strength[g.index()] = s;
        Ok(())
    }

    /// Activation above which a muscle is in the Giat fatigue phase (default 0.5).
    pub fn fatigue_threshold(&self) -> f64 {
        self.fatigue_threshold
    }

    pub fn set_fatigue_threshold(&mut self, t: f64) -> Result<(), FatigueError> {
        if !(0.0..=1.0).contains(&t) {
            return Err(FatigueError::Invalid("fatigue threshold"));
        }
        self.fatigue_threshold = t;
        Ok(())
    }

    /// Drive at or below which a three-compartment muscle rests (R_eff = r R).
    pub fn rest_threshold(&self) -> f64 {
        self.rest_threshold
    }

    pub fn set_rest_threshold(&mut self, t: f64) -> Result<(), FatigueError> {
        if !(0.0..=1.0).contains(&t) {
            return Err(FatigueError::Invalid("rest threshold"));
        }
        self.rest_threshold = t;
        Ok(())
    }

    pub fn drive_basis(&self) -> DriveBasis {
        self.basis
    }

    pub fn set_drive_basis(&mut self, b: DriveBasis) {
        self.basis = b;
    }

    /// Largest internal three-compartment step (s; default [`MAX_SUBSTEP`]).
    pub fn set_max_substep(&mut self, h: f64) -> Result<(), FatigueError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(FatigueError::Invalid("max substep"));
        }
        self.max_substep = h;
        Ok(())
    }

    pub fn giat_params(&self, i: usize) -> &GiatParams {
        &self.giat[i]
    }

    /// Overrides muscle `i`'s Giat constants. Its pH is not moved: call [`Fatigue::reset`]
    /// to start from the new resting pH.
    pub fn set_giat_params(&mut self, i: usize, p: GiatParams) -> Result<(), FatigueError> {
        if i >= self.n_muscles() {
            return Err(FatigueError::Index(i));
        }
        let v = [
            p.c1, p.c2, p.c3, p.c4, p.d1, p.d2, p.d3, p.d4, p.d5, p.d6, p.d7,
        ];
        if v.iter().any(|x| !x.is_finite())
            || p.c2 <= 0.0
            || p.d2 <= 0.0
            || p.c3 < 0.0
            || p.d3 < 0.0
            || p.f_ph(p.ph_rest()) <= 0.0
        {
            return Err(FatigueError::Invalid("Giat parameters"));
        }
        self.giat[i] = p;
        Ok(())
    }

    pub fn three_compartment_params(&self, i: usize) -> &ThreeCompartmentParams {
        &self.three[i]
    }

    /// Overrides muscle `i`'s three-compartment parameters (rates ≥ 0, finite).
    pub fn set_three_compartment_params(
        &mut self,
        i: usize,
        p: ThreeCompartmentParams,
    ) -> Result<(), FatigueError> {
        if i >= self.n_muscles() {
            return Err(FatigueError::Index(i));
        }
        let v = [
            p.fatigue_rate,
            p.recovery_rate,
            p.rest_multiplier,
            p.gain_develop,
            p.gain_relax,
        ];
        if v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(FatigueError::Invalid("three-compartment parameters"));
        }
        self.three[i] = p;
        Ok(())
    }
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), FatigueError> {
    if expected == got {
        Ok(())
    } else {
        Err(FatigueError::Length {
            what,
            expected,
            got,
        })
    }
}
