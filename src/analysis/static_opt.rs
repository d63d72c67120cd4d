//! Static optimisation: the muscle forces and reserve torques that reproduce this step's
//! inverse-dynamics torques, `R(q) F + r = tau`, within the muscles' force bounds, minimising
//! a recruitment criterion (Komura et al. 1999, Appendix 1; the criteria of Table 1 and the
//! physiological approach of section 4 of "Influence of muscle recruitment criteria on joint
//! reaction forces during human gait"; Crowninshield and Brand 1981 for sum a^p).
//!
//! Each muscle's tendon force is affine in its activation, `F = F0 + a S`:
//! - rigid tendon (`tendon` 0, OpenSim's StaticOptimization with muscle physiology):
//!   `F0 = 0`, `S` = the active fiber force at full activation at the current fiber length and
//!   velocity along the tendon; passive fiber force is left out, as OpenSim does;
//! - compliant tendon (`tendon` 1, Komura et al. 1999 eq. 13): the fiber-tendon equilibrium forces at
//!   minimum and full activation (passive force included) joined by a line in activation. Each
//!   equilibrium shares this step's lengthening speed between tendon and fiber by their
//!   stiffnesses, as OpenSim's `equilibrateMuscles` does (`FiberVelocity::StiffnessSplit`):
//!   the bounds depend on this step's lengths and speeds only, not on the step size or on
//!   the previous step's solution (whose fiber belongs to another activation).
//!
//! Criteria 1-4 optimise forces, 5-6 activations; every one is solved as a separable convex
//! problem with box bounds and one equality row per leg coordinate, by the warm-started dual
//! kernel ([`crate::solver::DualSolver`]). Criterion 4 (min-max, an LP with many minimisers)
//! is solved in two stages, as the tiny quadratic term of its definition implies: the
//! smallest level `t*` by [`crate::solver::minmax`] (warm dual simplex), then the
//! least-squares forces within the caps of that level by the dual kernel. Clarabel solving
//! the whole problem at once is the reference it is tested against.
//! Reserves: one ideal actuator per leg coordinate with optimal torque `reserve_torque`,
//! priced like the most expensive muscle at full activation, so they only carry what the
//! muscles cannot.
//!
//! A support (the seat under the thigh) is one more variable: a pushing-only force of up to
//! `max` newtons whose generalized force per newton is `column` (a [`Support`] the caller gives
//! the step in its [`Extras`]). Its variable is the fraction of `support_max` it uses, priced at
//! [`SUPPORT_PRICE`] of a reserve (of a muscle at full activation, or of the most expensive one
//! at full force): a passive structure carries what it can before any muscle does, and it
//! cannot push harder than the task needs without muscles pulling against it, which costs
//! more. Criterion 4 leaves it out of the max.
//!
//! A pad the foot presses (the foot force chosen by the leg, a [`Pad`] in the [`Extras`]) adds
//! two more: the tangential components of the foot force on the pad as fractions of the normal
//! force, held in the disk `|u| ≤ bound` (the exact Coulomb cone at the given normal force, a
//! [`crate::solver::Disk`] of the kernel) with `columns` their generalized forces per unit. The normal part is the caller's: it is in the inverse dynamics the rows meet. Their
//! price, [`PAD_PRICE`] of a reserve on `|u|²` (`|u|^p` under criteria 5 and 6), only makes
//! the problem strictly convex: the direction is the one the muscles find cheapest.
use crate::model::{Model, MuscleModels, Workspace, PELVIS_DOF};

/// Price of the support at full use relative to a muscle at full activation (see above).
pub const SUPPORT_PRICE: f64 = 1e-2;
/// Price of the pad's tangential fractions (a tangential force equal to the normal one)
/// relative to a muscle at full activation: small enough to leave the direction to the
/// muscles (10^4 times lower moves it by less than 1e-6 degree, tests/leg/leg_pad.rs), large
/// enough for the dual kernel's conditioning.
pub const PAD_PRICE: f64 = 1e-6;

/// How many times its iteration budget a solve that ran out of iterations gets once more,
/// from a cold start (a pad at 10^5 N takes about 90 Newton steps, twice the default budget).
pub const RETRY_ITERATIONS: u32 = 10;
use crate::muscle::curves::activation_rate;
use crate::muscle::thelen::{FiberVelocity, Thelen};
use crate::solver::minmax::{cap, MinMax, MinMaxInfo, MinMaxWarm};
use crate::solver::reference;
use crate::solver::{Disk, DualSolver, PowerCost, Problem, QuadraticCost, Settings, Status};

/// Criterion 4's caps are taken at `t* (1 + MINMAX_SLACK)`: at `t*` itself the box is only
/// just feasible (a face of zero width), which the dual kernel's multipliers would have to
/// reach at infinity. The slack lets a capped force exceed the level by `MINMAX_SLACK` of its
/// cap; at 1e-9 the kernel still ran out of iterations on compliant-tendon rows of the trial,
/// at 1e-6 it solves every row in about two iterations.
pub const MINMAX_SLACK: f64 = 1e-6;
/// The slack of the last retry, when the kernel does not converge at [`MINMAX_SLACK`].
pub const MINMAX_RETRY_SLACK: f64 = 1e-4;

/// Recruitment criterion (the FMU's `criterion` parameter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Criterion {
    /// 1: sum F^2.
    SumForce2 = 1,
    /// 2: sum (F/F0)^2, F0 the maximum isometric force.
    SumRelForce2 = 2,
    /// 3: sum (F/A)^2, A = F0 / specific tension (physiological cross-section).
    SumStress2 = 3,
    /// 4: min max F/F0 (plus a tiny quadratic term so the answer is unique).
    MinMax = 4,
    /// 5: sum a^p; with the rigid tendon and p = 2, OpenSim's criterion.
    SumActivationP = 5,
    /// 6: criterion 5 inside the activations first-order activation dynamics can reach from
    /// the previous step's within the step (the physiological approach of the gait
    /// recruitment-criteria study, section 4).
    Physiological = 6,
}

crate::choices::integer_choices!(Criterion, "criterion", "1 to 6", {
    1 => SumForce2,
    2 => SumRelForce2,
    3 => SumStress2,
    4 => MinMax,
    5 => SumActivationP,
    6 => Physiological,
});

crate::choices::integer_choices!(TendonMode, "tendon", "0 (rigid) or 1 (compliant)", {
    0 => Rigid,
    1 => Compliant,
});

impl Criterion {
    fn on_activation(self) -> bool {
        matches!(self, Criterion::SumActivationP | Criterion::Physiological)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum TendonMode {
    Rigid = 0,
    Compliant = 1,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SoSettings {
    pub criterion: Criterion,
    pub tendon: TendonMode,
    /// p of criterion 5 and 6.
    pub activation_exponent: f64,
    /// N/m^2 (criterion 3); Komura et al. 1999 use 25 N/cm^2.
    pub specific_tension: f64,
    /// Optimal torque of each reserve actuator (N m).
    pub reserve_torque: f64,
    /// A step is feasible when every reserve carries less than this (N m).
    pub reserve_tolerance: f64,
}

impl Default for SoSettings {
    fn default() -> Self {
        SoSettings {
            criterion: Criterion::SumActivationP,
            tendon: TendonMode::Rigid,
            activation_exponent: 2.0,
            specific_tension: 25e4,
            reserve_torque: 1.0,
            reserve_tolerance: 1.0,
        }
    }
}

/// Per-instance static-optimisation workspace and results. Sized once from the model;
/// [`StaticOptimization::solve`] allocates nothing.
#[derive(Clone, Debug)]
pub struct StaticOptimization {
    muscles: MuscleModels,
    solver: DualSolver,
    /// Criterion 4's level, and the box of that level with unit weights (its tie-break).
    minmax: MinMax,
    minmax_lower: Vec<f64>,
    minmax_upper: Vec<f64>,
    unit: Vec<f64>,
    /// Criterion 4's level this step (NaN under the other criteria), what finding it took,
    /// and the dual kernel's iterations for the forces within its caps.
    pub minmax_level: f64,
    pub minmax_info: MinMaxInfo,
    pub minmax_qp_iterations: u32,
    /// Problem data: `m` rows (leg coordinates), `n` = muscles + reserves, column-major.
    a: Vec<f64>,
    b: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    weights: Vec<f64>,
    scale: Vec<f64>,
    /// Affine force model per muscle: F = f0 + a s.
    f0: Vec<f64>,
    s: Vec<f64>,
    /// The extra variables of the last problem (or of the warm start put back), and the
    /// radius of its pad's disk.
    shape: Shape,
    pad_radius: f64,
    /// The support's force this step (N, pushing).
    pub support_force: f64,
    /// The pad's tangential fractions this step.
    pub pad_tangential: [f64; 2],
    /// Results.
    pub force: Vec<f64>,
    pub activation: Vec<f64>,
    pub fiber_length: Vec<f64>,
    pub fmin: Vec<f64>,
    pub fmax: Vec<f64>,
    pub reserve: Vec<f64>,
    pub feasible: bool,
    /// No solver converged this step: the muscles are where they cost least and the
    /// reserves carry the moments (not an optimum; `feasible` is false).
    pub degraded: bool,
    pub status: Status,
    pub iterations: u32,
    /// The leg coordinates the model locks (bits): their rows are the locks' (see `solve`).
    locked: u64,
}

/// A support for one step (the seat under the thigh): a pushing-only force of up to `max`
/// newtons (it takes part when `max` is positive and finite) whose generalized force per
/// newton at each leg coordinate is `column`.
#[derive(Clone, Copy, Debug)]
pub struct Support<'a> {
    pub column: &'a [f64],
    pub max: f64,
}

/// A pad the foot presses for one step: per tangential direction the generalized force per
/// unit fraction of the normal force, and the radius of the disk the two fractions lie in
/// (the friction coefficient; 0 without a normal force).
#[derive(Clone, Copy, Debug)]
pub struct Pad<'a> {
    pub columns: [&'a [f64]; 2],
    pub bound: f64,
}

/// What a caller adds to one step's problem besides the muscles and the reserves (none by
/// default). Borrowed for the solve only.
#[derive(Clone, Copy, Debug, Default)]
pub struct Extras<'a> {
    /// Per-muscle scale of the active (contractile) force only, 0..1: what fatigue leaves
    /// (Komura eq. 45). Passive and tendon forces keep `strength`. `None`: 1.
    pub active_scale: Option<&'a [f64]>,
    pub support: Option<Support<'a>>,
    /// Its presence is fixed for a run: it sets the problem's shape (see [`Shape`]).
    pub pad: Option<Pad<'a>>,
}

impl Extras<'_> {
    /// The extra variables these add.
    pub fn shape(&self) -> Shape {
        Shape::new(self.support.map_or(0.0, |s| s.max), self.pad.is_some())
    }
}

/// Which extra variables a problem has besides the muscles and reserves: its shape, and its
/// warm start's ([`StaticOptimization::set_warm_start`]). Fixed for a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Shape {
    pub support: bool,
    pub pad: bool,
}

impl Shape {
    /// A support of up to `support_max` newtons takes part when that is positive and finite
    /// (a variable fixed at 0 would leave an interior-point method no interior).
    pub fn new(support_max: f64, pad: bool) -> Shape {
        Shape {
            support: support_max > 0.0 && support_max.is_finite(),
            pad,
        }
    }
}

/// What the previous committed step leaves to this one (the caller keeps it, e.g. in the FMU
/// state, so re-solving a step is repeatable): its activations (criterion 6) and the time
/// since it.
#[derive(Clone, Copy, Debug)]
pub struct Previous<'a> {
    pub activation: &'a [f64],
    pub dt: f64,
}

impl StaticOptimization {
    pub fn new(model: &Model) -> StaticOptimization {
        Self::with_muscles(model, model.thelen_models())
    }

    /// With muscle models already built from `model` (e.g. shared with the capacity LPs).
    pub fn with_muscles(model: &Model, muscles: MuscleModels) -> StaticOptimization {
        let nm = model.muscles.len();
        assert_eq!(muscles.len(), nm, "one muscle model per muscle");
        let m = model.n_leg();
        // Muscles, one reserve per leg coordinate, the support, the pad's two.
        let n = nm + m + 3;
        StaticOptimization {
            muscles,
            solver: DualSolver::new(n, m, Settings::default()).expect("default settings are valid"),
            minmax: MinMax::new(n, m),
            minmax_lower: vec![0.0; n],
            minmax_upper: vec![0.0; n],
            unit: vec![1.0; n],
            minmax_level: f64::NAN,
            minmax_info: MinMaxInfo::default(),
            minmax_qp_iterations: 0,
            a: vec![0.0; m * n],
            b: vec![0.0; m],
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            weights: vec![0.0; n],
            scale: vec![0.0; n],
            f0: vec![0.0; nm],
            s: vec![0.0; nm],
            shape: Shape::default(),
            pad_radius: 0.0,
            support_force: 0.0,
            pad_tangential: [0.0; 2],
            force: vec![0.0; nm],
            activation: vec![0.0; nm],
            fiber_length: vec![0.0; nm],
            fmin: vec![0.0; nm],
            fmax: vec![0.0; nm],
            reserve: vec![0.0; m],
            feasible: true,
            degraded: false,
            status: Status::Unsolved,
            iterations: 0,
            locked: model.locked_mask() >> PELVIS_DOF,
        }
    }

    /// Forgets the warm start.
    pub fn reset(&mut self) {
        self.solver.reset();
        self.minmax.reset();
    }

    /// Force bounds at the current lengths and speeds (after `model.evaluate`), scaled per
    /// muscle by `strength` (strength scale times fatigue capacity) and their active part by
    /// `active_scale` (`None`: 1): fills `fmin`, `fmax` and the affine force model.
    pub fn bounds(
        &mut self,
        ws: &Workspace,
        settings: &SoSettings,
        strength: &[f64],
        active_scale: Option<&[f64]>,
    ) {
        for (i, th) in self.muscles.iter().enumerate() {
            let (lmt, vmt, k) = (ws.length[i], ws.speed[i], strength[i]);
            let ka = active_scale.map_or(1.0, |a| a[i]);
            let amin = th.minimum_activation;
            match settings.tendon {
                TendonMode::Rigid => {
                    let fa = k * ka * th.rigid_max_active_force(lmt, vmt);
                    (self.f0[i], self.s[i]) = (0.0, fa);
                    (self.fmin[i], self.fmax[i]) = (amin * fa, fa);
                }
                TendonMode::Compliant => {
                    let vel = FiberVelocity::StiffnessSplit(vmt);
                    let lo = th.equilibrium_scaled(amin, lmt, vel, k, ka).tendon_force;
                    let hi = th
                        .equilibrium_scaled(1.0, lmt, vel, k, ka)
                        .tendon_force
                        .max(lo);
                    let s = (hi - lo) / (1.0 - amin);
                    (self.f0[i], self.s[i]) = (lo - amin * s, s);
                    (self.fmin[i], self.fmax[i]) = (lo, hi);
                }
            }
        }
    }

    /// Solves one step after `model.evaluate` (`ws.tau` is the inverse dynamics to meet),
    /// with `strength` per muscle (strength scale times fatigue capacity) and what the previous
    /// step left (`None` on the first step): the muscles and the reserves alone.
    pub fn solve(
        &mut self,
        model: &Model,
        ws: &Workspace,
        settings: &SoSettings,
        prev: Option<&Previous>,
        strength: &[f64],
    ) -> Status {
        self.solve_with(model, ws, settings, prev, strength, &Extras::default())
    }

    /// [`StaticOptimization::solve`] with what the caller adds this step (`extras`: the
    /// fatigue's scale of the active forces, a support, a pad). Its phases: the force bounds,
    /// the problem's columns, the solve by the criterion's kernel, the referee and the
    /// degraded answer when the kernel does not converge, the solution read back.
    pub fn solve_with(
        &mut self,
        model: &Model,
        ws: &Workspace,
        settings: &SoSettings,
        prev: Option<&Previous>,
        strength: &[f64],
        extras: &Extras,
    ) -> Status {
        let nm = self.muscles.len();
        let m = model.n_leg();
        // The support's column only when there is one: a variable fixed at 0 would leave an
        // interior-point method no interior.
        self.shape = extras.shape();
        self.pad_radius = extras.pad.map_or(0.0, |p| {
            if p.bound.is_finite() {
                p.bound.max(0.0)
            } else {
                0.0
            }
        });
        let n = self.n_variables(nm, m);
        self.bounds(ws, settings, strength, extras.active_scale);
        let crit = settings.criterion;
        self.degraded = false;
        let wres = self.muscle_columns(model, ws, settings, prev);
        self.reserve_columns(nm, m, settings, wres);
        self.extra_columns(nm, m, extras, wres);
        self.drop_locked_rows(nm, m, n);
        let disk = self.pad_disk(nm, m);
        let mut status = if crit == Criterion::MinMax {
            self.solve_minmax(m, n, disk)
        } else {
            self.solve_weighted(m, n, disk, settings)
        };
        if status == Status::MaxIterations
            && (crit != Criterion::MinMax || self.minmax_info.status.is_solved())
        {
            status = self.solve_by_referee(m, n, disk, settings);
        }
        if status == Status::MaxIterations {
            status = self.degrade(nm, m, n, disk, settings);
        }
        self.status = status;
        if !status.is_solved() {
            return status;
        }
        self.read_solution(nm, m, ws, settings, strength, extras);
        status
    }

    /// The rows' right-hand side and the muscles' columns, boxes, weights and scales:
    /// `sum_i r_ic F_i + r_c = tau_c`, `F_i = f0_i + a_i s_i` (activation criteria) or `F_i`.
    /// Returns the reserves' weight (that of the most expensive muscle at full activation).
    fn muscle_columns(
        &mut self,
        model: &Model,
        ws: &Workspace,
        settings: &SoSettings,
        prev: Option<&Previous>,
    ) -> f64 {
        let nm = self.muscles.len();
        let m = model.n_leg();
        let crit = settings.criterion;
        let on_act = crit.on_activation();
        self.b.copy_from_slice(&ws.tau[..m]);
        let mut wmax: f64 = 0.0;
        for i in 0..nm {
            let th = &self.muscles[i];
            let col = &mut self.a[i * m..(i + 1) * m];
            for (c, v) in col.iter_mut().enumerate() {
                let r = ws.moment_arm(i, c);
                *v = if on_act { r * self.s[i] } else { r };
                if on_act {
                    self.b[c] -= r * self.f0[i];
                }
            }
            let f_iso = th.max_isometric_force;
            let (lo, hi, w) = if on_act {
                let (mut lo, mut hi) = (th.minimum_activation, 1.0);
                if let Some(p) = prev.filter(|p| crit == Criterion::Physiological && p.dt > 0.0) {
                    (lo, hi) = reachable(
                        th,
                        p.activation[i],
                        p.dt,
                        model.muscles[i].params.activation_time_constant,
                        model.muscles[i].params.deactivation_time_constant,
                    );
                }
                (lo, hi, 1.0)
            } else {
                let w = match crit {
                    Criterion::SumForce2 => 1.0,
                    Criterion::SumRelForce2 => 1.0 / (f_iso * f_iso),
                    Criterion::SumStress2 => (settings.specific_tension / f_iso).powi(2),
                    _ => 1.0 / (f_iso * f_iso),
                };
                (self.fmin[i], self.fmax[i], w)
            };
            self.lower[i] = lo;
            self.upper[i] = hi.max(lo);
            self.weights[i] = w;
            self.scale[i] = f_iso;
            wmax = wmax.max(if on_act {
                w
            } else {
                w * self.fmax[i] * self.fmax[i]
            });
        }
        if on_act || wmax == 0.0 {
            1.0
        } else {
            wmax
        }
    }

    /// One reserve per leg coordinate, free, at weight `wres`.
    fn reserve_columns(&mut self, nm: usize, m: usize, settings: &SoSettings, wres: f64) {
        for c in 0..m {
            let j = nm + c;
            let col = &mut self.a[j * m..(j + 1) * m];
            col.iter_mut().for_each(|v| *v = 0.0);
            col[c] = settings.reserve_torque;
            self.lower[j] = f64::NEG_INFINITY;
            self.upper[j] = f64::INFINITY;
            self.weights[j] = wres;
            // Min-max: a reserve at its optimal torque counts like a muscle at its maximum
            // isometric force (a smaller scale makes Clarabel fail on large demands).
            self.scale[j] = 1.0;
        }
    }

    /// The support's column (its fraction of `max`) and the pad's two, when they take part.
    fn extra_columns(&mut self, nm: usize, m: usize, extras: &Extras, wres: f64) {
        if let (true, Some(support)) = (self.shape.support, extras.support) {
            let j = nm + m;
            let col = &mut self.a[j * m..(j + 1) * m];
            for (v, g) in col.iter_mut().zip(support.column) {
                *v = g * support.max;
            }
            self.lower[j] = 0.0;
            self.upper[j] = 1.0;
            self.weights[j] = SUPPORT_PRICE * wres;
            self.scale[j] = f64::INFINITY;
        }
        if let (Some(d), Some(pad)) = (self.pad_disk(nm, m), extras.pad) {
            for (k, column) in pad.columns.iter().enumerate() {
                let j = d.first + k;
                self.a[j * m..(j + 1) * m].copy_from_slice(column);
                // The disk's bounding box: the kernel holds the pair in the disk itself.
                self.lower[j] = -d.radius;
                self.upper[j] = d.radius;
                self.weights[j] = PAD_PRICE * wres;
                self.scale[j] = f64::INFINITY;
            }
        }
    }

    /// A locked coordinate's moment is its lock's to carry: OpenSim's StaticOptimization
    /// asks the muscles for the accelerations of unconstrained coordinates only. Its row
    /// keeps its reserve alone with nothing to meet (the reserve is 0), so the problem's
    /// shape and the warm starts stay those of the model.
    fn drop_locked_rows(&mut self, nm: usize, m: usize, n: usize) {
        for c in (0..m).filter(|c| self.locked & 1 << c != 0) {
            self.b[c] = 0.0;
            for j in (0..n).filter(|&j| j != nm + c) {
                self.a[j * m + c] = 0.0;
            }
        }
    }

    /// Criterion 4: the level, then the least-squares forces within its caps (min t + ε Σ x²,
    /// ε tiny: t* first, then the tie-break; every variable weighs alike, as in the Clarabel
    /// form it is tested against).
    fn solve_minmax(&mut self, m: usize, n: usize, disk: Option<Disk>) -> Status {
        let prob = Problem::new(
            m,
            n,
            &self.a[..m * n],
            &self.b,
            &self.lower[..n],
            &self.upper[..n],
        )
        .with_disk(disk);
        let info = self.minmax.level(
            &self.scale[..n],
            &prob,
            &mut self.minmax_lower[..n],
            &mut self.minmax_upper[..n],
        );
        self.minmax_level = info.level;
        self.minmax_info = info;
        self.minmax_qp_iterations = 0;
        if !info.status.is_solved() {
            self.iterations = info.pivots;
            return info.status;
        }
        let cost = QuadraticCost::new(&self.unit[..n]);
        let (mut status, mut iterations) = (Status::Unsolved, 0);
        // Warm at the slack, then cold (multipliers from far away, another criterion's
        // or a level whose caps bind other muscles, can stall in this thin box), then
        // cold in a box 100 times wider, where the kernel converges at once (a pedal
        // soak had a step that only that solved).
        for (k, slack) in [MINMAX_SLACK, MINMAX_SLACK, MINMAX_RETRY_SLACK]
            .into_iter()
            .enumerate()
        {
            if k > 0 {
                self.solver.reset();
            }
            let t = info.level * (1.0 + slack);
            for j in 0..n {
                (self.minmax_lower[j], self.minmax_upper[j]) =
                    cap(self.lower[j], self.upper[j], self.scale[j], t);
            }
            let capped = Problem::new(
                m,
                n,
                &self.a[..m * n],
                &self.b,
                &self.minmax_lower[..n],
                &self.minmax_upper[..n],
            )
            .with_disk(disk);
            status = self.solver.solve(&capped, &cost);
            iterations += self.solver.info().iterations;
            if status.is_solved() {
                break;
            }
        }
        self.iterations = info.pivots + iterations;
        self.minmax_qp_iterations = iterations;
        status
    }

    /// Criteria 1-3, 5, 6: the weighted separable cost by the dual kernel, once more from a
    /// cold start with a larger budget when it runs out of iterations.
    fn solve_weighted(
        &mut self,
        m: usize,
        n: usize,
        disk: Option<Disk>,
        settings: &SoSettings,
    ) -> Status {
        self.minmax_level = f64::NAN;
        let on_act = settings.criterion.on_activation();
        let prob = Problem::new(
            m,
            n,
            &self.a[..m * n],
            &self.b,
            &self.lower[..n],
            &self.upper[..n],
        )
        .with_disk(disk);
        let (weights, power) = (
            &self.weights[..n],
            (on_act && settings.activation_exponent != 2.0).then_some(settings.activation_exponent),
        );
        let mut status = solve_separable(&mut self.solver, &prob, weights, power);
        self.iterations = self.solver.info().iterations;
        if status == Status::MaxIterations {
            // A demand far beyond the muscles (a pad pressed near 10^5 N: every N m on the
            // reserves) starts the Newton steps far from the optimum, where they are
            // damped: their count grows past the budget meant for a step near the last
            // one. Once more from a cold start with RETRY_ITERATIONS times the budget.
            let budget = *self.solver.settings();
            let more = Settings {
                max_iter: budget.max_iter * RETRY_ITERATIONS,
                ..budget
            };
            self.solver.reset();
            self.solver
                .set_settings(more)
                .expect("a larger budget is valid");
            status = solve_separable(&mut self.solver, &prob, weights, power);
            self.iterations += self.solver.info().iterations;
            self.solver
                .set_settings(budget)
                .expect("the settings it had");
        }
        status
    }

    /// When the kernel still has not converged: a pad variable inside its box whose column
    /// (the normal force times the foot's Jacobian, 10^4 N m) is priced at PAD_PRICE puts
    /// curvatures 10^14 apart into the dual, where Newton's steps stall. The referee solves
    /// the same problem (criterion 4: the last capped one), scaled (Clarabel, interior point:
    /// 10-20 iterations). This path allocates; the twin fuzzing met it on about 12 of 7000
    /// steps, all of far-off demands.
    fn solve_by_referee(
        &mut self,
        m: usize,
        n: usize,
        disk: Option<Disk>,
        settings: &SoSettings,
    ) -> Status {
        let crit = settings.criterion;
        let (lo, hi, w, power) = if crit == Criterion::MinMax {
            (
                &self.minmax_lower[..n],
                &self.minmax_upper[..n],
                &self.unit[..n],
                2.0,
            )
        } else {
            let p = if crit.on_activation() {
                settings.activation_exponent
            } else {
                2.0
            };
            (&self.lower[..n], &self.upper[..n], &self.weights[..n], p)
        };
        let p = Problem::new(m, n, &self.a[..m * n], &self.b, lo, hi).with_disk(disk);
        let r = reference::solve_scaled_reference(&p, w, power);
        if !r.status.is_solved() {
            return Status::MaxIterations;
        }
        self.solver.adopt(&p, &r.x, &r.lambda);
        self.iterations += r.iterations;
        Status::Solved
    }

    /// Neither solved: the step still has an answer, the one an infeasible demand gets, said
    /// as such (`degraded`): every muscle and the pad where it costs least, the reserves
    /// carrying the moments exactly. The fuzzing met this on a few steps in 10^4 of demands
    /// of 8e4 N m, far beyond any leg.
    fn degrade(
        &mut self,
        nm: usize,
        m: usize,
        n: usize,
        disk: Option<Disk>,
        settings: &SoSettings,
    ) -> Status {
        let mut x: Vec<f64> = (0..n)
            .map(|j| 0.0f64.clamp(self.lower[j], self.upper[j]))
            .collect();
        for c in 0..m {
            let pushed: f64 = (0..n)
                .filter(|&j| !(nm..nm + m).contains(&j))
                .map(|j| self.a[j * m + c] * x[j])
                .sum();
            x[nm + c] = (self.b[c] - pushed) / settings.reserve_torque;
        }
        let prob = Problem::new(
            m,
            n,
            &self.a[..m * n],
            &self.b,
            &self.lower[..n],
            &self.upper[..n],
        )
        .with_disk(disk);
        self.solver.adopt(&prob, &x, &vec![0.0; m]);
        self.degraded = true;
        Status::Solved
    }

    /// Forces, activations, fiber lengths, the support's force, the pad's fractions and the
    /// reserves from the solver's solution; whether the reserves stayed within tolerance.
    fn read_solution(
        &mut self,
        nm: usize,
        m: usize,
        ws: &Workspace,
        settings: &SoSettings,
        strength: &[f64],
        extras: &Extras,
    ) {
        let on_act = settings.criterion.on_activation();
        let x = self.solver.x();
        self.feasible = true;
        for i in 0..nm {
            let th = &self.muscles[i];
            let (f, a) = if on_act {
                (self.f0[i] + x[i] * self.s[i], x[i])
            } else {
                let a = if self.s[i] > 0.0 {
                    (x[i] - self.f0[i]) / self.s[i]
                } else {
                    th.minimum_activation
                };
                (x[i], a)
            };
            self.force[i] = f;
            self.activation[i] = a.clamp(th.minimum_activation, 1.0);
            self.fiber_length[i] = match settings.tendon {
                TendonMode::Rigid => th.rigid_fiber(ws.length[i], 0.0).length,
                TendonMode::Compliant => {
                    th.fiber_length_from_tendon_force(ws.length[i], f, strength[i])
                }
            };
        }
        let (has_support, has_pad) = (self.shape.support, self.shape.pad);
        self.support_force = match extras.support {
            Some(support) if has_support => x[nm + m].max(0.0) * support.max,
            _ => 0.0,
        };
        self.pad_tangential = if has_pad {
            let j0 = nm + m + usize::from(has_support);
            [x[j0], x[j0 + 1]]
        } else {
            [0.0; 2]
        };
        for c in 0..m {
            self.reserve[c] = x[nm + c] * settings.reserve_torque;
            if self.reserve[c].abs() >= settings.reserve_tolerance {
                self.feasible = false;
            }
        }
        self.feasible &= !self.degraded;
    }

    /// The last problem solved (rows, columns, bounds) and its weights, for checking the
    /// kernel against an independent solver.
    pub fn last_problem(&self, model: &Model) -> (Problem<'_>, &[f64]) {
        let m = model.n_leg();
        let n = self.n_variables(self.muscles.len(), m);
        (
            Problem::new(
                m,
                n,
                &self.a[..m * n],
                &self.b,
                &self.lower[..n],
                &self.upper[..n],
            )
            .with_disk(self.pad_disk(self.muscles.len(), m)),
            &self.weights[..n],
        )
    }

    /// The pad's pair and its friction disk (`None` without a pad).
    fn pad_disk(&self, nm: usize, m: usize) -> Option<Disk> {
        self.has_pad().then(|| Disk {
            first: nm + m + usize::from(self.has_support()),
            radius: self.pad_radius,
        })
    }

    /// The last solution in the solver's variables (activations or forces, then reserves
    /// over `reserve_torque`, then the support's fraction of its `max`, then the pad's
    /// tangential fractions).
    pub fn last_x(&self) -> &[f64] {
        self.solver.x()
    }

    /// The multipliers that warm-start the next solve (part of the FMU state, so a restored
    /// state repeats the same iterations bit for bit).
    pub fn warm_start(&self) -> &[f64] {
        self.solver.lambda()
    }

    /// Whether the support took part in the last problem (or the warm start put back).
    pub fn has_support(&self) -> bool {
        self.shape.support
    }

    /// Whether the pad took part in the last problem (or the warm start put back).
    pub fn has_pad(&self) -> bool {
        self.shape.pad
    }

    /// Variables of this step's problem: muscles, reserves, the support and the pad's.
    fn n_variables(&self, nm: usize, m: usize) -> usize {
        nm + m + usize::from(self.has_support()) + 2 * usize::from(self.has_pad())
    }

    /// Criterion 4's warm start (with [`StaticOptimization::warm_start`], what a restored
    /// state needs to repeat the following steps bit for bit).
    pub fn minmax_warm(&self) -> &MinMaxWarm {
        self.minmax.warm()
    }

    pub fn set_minmax_warm(&mut self, warm: &MinMaxWarm) {
        self.minmax.set_warm(warm);
    }

    /// Puts multipliers of [`StaticOptimization::warm_start`] back, for problems of `shape`
    /// (the extras the next solves will have).
    pub fn set_warm_start(&mut self, lambda: &[f64], shape: Shape) -> Result<(), &'static str> {
        self.shape = shape;
        let n = self.n_variables(self.muscles.len(), lambda.len());
        self.solver.set_lambda(n, lambda)
    }
}

/// The quadratic criterion (`power` None) or the activation power of `weights` on `prob`.
fn solve_separable(
    solver: &mut DualSolver,
    prob: &Problem,
    weights: &[f64],
    power: Option<f64>,
) -> Status {
    match power {
        Some(p) => solver.solve(prob, &PowerCost::new(weights, p)),
        None => solver.solve(prob, &QuadraticCost::new(weights)),
    }
}

/// Activation range first-order activation dynamics can reach within `dt` from `a0` with
/// full (1) or no (0) excitation: RK4 on OpenSim's activation-dependent time constants.
fn reachable(th: &Thelen, a0: f64, dt: f64, tau_a: f64, tau_d: f64) -> (f64, f64) {
    let amin = th.minimum_activation;
    let a0 = a0.clamp(amin, 1.0);
    let steps = ((dt / 1e-3).ceil() as usize).clamp(1, 1000);
    let h = dt / steps as f64;
    let run = |u: f64| {
        let f = |a: f64| activation_rate(a, u, tau_a, tau_d, amin);
        let mut a = a0;
        for _ in 0..steps {
            let k1 = f(a);
            let k2 = f(a + 0.5 * h * k1);
            let k3 = f(a + 0.5 * h * k2);
            let k4 = f(a + h * k3);
            a = (a + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)).clamp(amin, 1.0);
        }
        a
    };
    (run(0.0), run(1.0))
}

/// The previous step's activations, kept by the caller between steps (criterion 6).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Carry {
    pub activation: Vec<f64>,
    /// Time of the step they come from; `None` before the first step.
    pub time: Option<f64>,
}

impl Carry {
    pub fn new(n_muscles: usize) -> Carry {
        Carry {
            activation: vec![0.0; n_muscles],
            time: None,
        }
    }

    /// What a step at time `t` sees of the previous one.
    pub fn previous(&self, t: f64) -> Option<Previous<'_>> {
        self.time.map(|t0| Previous {
            activation: &self.activation,
            dt: t - t0,
        })
    }

    /// Records a solved step at time `t` as the previous one for the next.
    pub fn commit(&mut self, so: &StaticOptimization, t: f64) {
        self.activation.copy_from_slice(&so.activation);
        self.time = Some(t);
    }

    pub fn clear(&mut self) {
        self.time = None;
    }
}
