//! One Thelen2003 muscle-tendon unit, its rigid-tendon active force (what OpenSim's static
//! optimisation uses) and its compliant fiber-tendon equilibrium (Komura et al. 1999 eq. 13;
//! OpenSim's `equilibrateMuscles` at zero velocity), and the force bounds of eq. 14-15.

use super::curves::{
    active_force_length, active_force_length_and_deriv, ForceVelocity, PassiveCurve, TendonCurve,
};
use super::pennation::{default_maximum_pennation_angle, FixedWidthPennation};
use super::ThelenParams;

/// OpenSim's default `fv_linear_extrap_threshold`.
pub const DEFAULT_FV_LINEAR_EXTRAP_THRESHOLD: f64 = 0.95;

/// Newton iterations allowed in the equilibrium solve; each bisects when Newton misbehaves,
/// so 100 covers the ~50 halvings f64 allows on any bracket.
const MAX_ITER: u32 = 100;

/// Fixed-point sweeps allowed for [`FiberVelocity::StiffnessSplit`] (each a warm-started
/// Newton solve at the fiber velocity of the sweep before).
const MAX_SPLIT_SWEEPS: u32 = 60;

/// SimTK::SignificantReal, OpenSim's guard on the series stiffness `K_m + K_t` (N/m).
const SIGNIFICANT_REAL: f64 = 1.8189894035458565e-14;

/// How the tendon is treated when bounding muscle force.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TendonModel {
    /// Inextensible tendon, active force only, linear in activation (OpenSim static
    /// optimisation with `use_muscle_physiology`).
    Rigid,
    /// Elastic tendon in equilibrium with the fiber, passive force included.
    Compliant,
}

/// Fiber velocity assumed in the compliant equilibrium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FiberVelocity {
    /// Static: fiber velocity 0 (OpenSim `equilibrateMuscles` with zero speeds).
    Zero,
    /// A given fiber velocity (m/s, lengthening positive).
    Given(f64),
    /// Komura eq. 12: `v = (l_fiber - prev_length) / dt`, with the unknown fiber length: for
    /// following one fiber state in time (forward simulation), not for force bounds, where
    /// the previous state belongs to another activation.
    FiniteDifference { prev_length: f64, dt: f64 },
    /// The muscle-tendon lengthening speed `v_mt` (m/s) shared between tendon and fiber as
    /// OpenSim's `Thelen2003Muscle::initMuscleState` shares it (what `equilibrateMuscles`
    /// uses at non-zero speeds): two springs in series, so the taut tendon lengthens at
    /// `v_t = K_m / (K_m + K_t) v_mt` (`K_m` the fiber stiffness along the tendon, `K_t` the
    /// tendon's) and the fiber at `(v_mt - v_t) cos(alpha)`; a slack tendon takes all of it.
    /// The equilibrium is the fixed point where the fiber length, its velocity and the
    /// force-velocity multiplier agree. Depends only on this instant's length and speed.
    StiffnessSplit(f64),
}

/// How the equilibrium solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EquilibriumStatus {
    Converged,
    /// The fiber pushes harder than the tendon pulls even at its shortest (OpenSim's
    /// `Warning_FiberAtLowerBound`; includes a slack muscle-tendon unit): the fiber sits at the
    /// minimum length and the tendon force is what the tendon carries there (often 0).
    FiberAtLowerBound,
    /// Iteration limit reached; the result is the best bracketed estimate (finite).
    MaxIterations,
    /// Non-finite muscle-tendon length: all forces reported as 0.
    InvalidInput,
}

/// Fiber-tendon equilibrium of one muscle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibrium {
    /// Tendon force (N).
    pub tendon_force: f64,
    /// Fiber length (m).
    pub fiber_length: f64,
    /// Pennation angle (rad).
    pub pennation_angle: f64,
    /// Fiber velocity used (m/s).
    pub fiber_velocity: f64,
    /// Active and passive fiber forces along the fiber (N).
    pub active_fiber_force: f64,
    pub passive_fiber_force: f64,
    pub status: EquilibriumStatus,
    /// Newton/bisection steps taken.
    pub iterations: u32,
}

/// Fiber kinematics with an inextensible tendon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidFiber {
    /// Fiber length (m), at least the minimum fiber length.
    pub length: f64,
    /// Fiber velocity (m/s, lengthening positive).
    pub velocity: f64,
    pub cos_pennation: f64,
    /// False when the fiber would be shorter than the model allows: it then makes no force.
    pub valid: bool,
}

/// Lower and upper tendon force bounds (N), Komura eq. 14-15.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceBounds {
    pub f_min: f64,
    pub f_max: f64,
}

/// A Thelen2003 muscle with its curve constants precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thelen {
    pub max_isometric_force: f64,
    pub optimal_fiber_length: f64,
    pub tendon_slack_length: f64,
    /// `max_contraction_velocity * optimal_fiber_length` (m/s).
    pub max_fiber_velocity: f64,
    /// In optimal fiber lengths per second.
    pub max_contraction_velocity: f64,
    pub kshape_active: f64,
    pub passive: PassiveCurve,
    pub minimum_activation: f64,
    /// Activation and deactivation time constants (s).
    pub activation_time_constant: f64,
    pub deactivation_time_constant: f64,
    pub tendon: TendonCurve,
    pub force_velocity: ForceVelocity,
    pub pennation: FixedWidthPennation,
}

/// Normalised equilibrium error and its derivative, with the pieces the result needs.
struct Residual {
    g: f64,
    dg: f64,
    fse: f64,
    active: f64,
    passive: f64,
    v: f64,
    /// For OpenSim's velocity split: the fiber's stiffness along the tendon at this
    /// force-velocity multiplier (its own velocity dependence left out, as OpenSim's
    /// `calcDFmDlce`) and the tendon's, in F_iso per metre; tendon length and cos(alpha).
    km_along: f64,
    kt: f64,
    tl: f64,
    cos: f64,
}

impl Thelen {
    /// With OpenSim's defaults for the properties gait2392 leaves out
    /// (`fv_linear_extrap_threshold` 0.95, `maximum_pennation_angle` acos 0.1).
    pub fn new(p: &ThelenParams) -> Self {
        Self::with_options(
            p,
            DEFAULT_FV_LINEAR_EXTRAP_THRESHOLD,
            default_maximum_pennation_angle(),
        )
    }

    pub fn with_options(p: &ThelenParams, fv_threshold: f64, maximum_pennation_angle: f64) -> Self {
        Thelen {
            max_isometric_force: p.max_isometric_force,
            optimal_fiber_length: p.optimal_fiber_length,
            tendon_slack_length: p.tendon_slack_length,
            max_fiber_velocity: p.max_contraction_velocity * p.optimal_fiber_length,
            max_contraction_velocity: p.max_contraction_velocity,
            kshape_active: p.kshape_active,
            passive: PassiveCurve::new(p.kshape_passive, p.fmax_muscle_strain),
            minimum_activation: p.minimum_activation,
            activation_time_constant: p.activation_time_constant,
            deactivation_time_constant: p.deactivation_time_constant,
            tendon: TendonCurve::new(p.fmax_tendon_strain),
            force_velocity: ForceVelocity::new(p.af, p.flen, fv_threshold),
            pennation: FixedWidthPennation::new(
                p.optimal_fiber_length,
                p.pennation_angle_at_optimal,
                maximum_pennation_angle,
            ),
        }
    }

    /// Activation clamped to `[minimum_activation, 1]`, as OpenSim's activation model does.
    #[inline]
    pub fn clamp_activation(&self, a: f64) -> f64 {
        if a.is_nan() {
            self.minimum_activation
        } else {
            a.clamp(self.minimum_activation, 1.0)
        }
    }

    // ---------------------------------------------------------------- rigid tendon

    /// Fiber length, velocity and pennation with the tendon at its slack length, from the
    /// muscle-tendon length `lmt` (m) and lengthening speed `vmt` (m/s).
    pub fn rigid_fiber(&self, lmt: f64, vmt: f64) -> RigidFiber {
        let pm = &self.pennation;
        let length = pm.fiber_length(lmt, self.tendon_slack_length);
        let (cos, _) = pm.cos_and_deriv(length);
        RigidFiber {
            length,
            velocity: pm.fiber_velocity(cos, vmt, 0.0),
            cos_pennation: cos,
            // Non-finite inputs make no force rather than NaN or infinity.
            valid: length > pm.minimum_fiber_length && length.is_finite() && vmt.is_finite(),
        }
    }

    /// Active fiber force along the tendon (N) at activation `a`, fiber length `lce` (m) and
    /// fiber velocity `vce` (m/s): `F_iso a f_AL f_V cos(alpha)`; 0 below the minimum fiber
    /// length (OpenSim `calcActiveFiberForceAlongTendon`).
    pub fn active_fiber_force_along_tendon(&self, a: f64, lce: f64, vce: f64) -> f64 {
        let pm = &self.pennation;
        if lce <= pm.minimum_fiber_length {
            return 0.0;
        }
        let a = self.clamp_activation(a);
        let fal = active_force_length(lce / self.optimal_fiber_length, self.kshape_active);
        let fv = self
            .force_velocity
            .multiplier(a, vce / self.max_fiber_velocity);
        let (cos, _) = pm.cos_and_deriv(lce);
        self.max_isometric_force * a * fal * fv * cos
    }

    /// Full-activation active force along the tendon (N) with a rigid tendon at muscle-tendon
    /// length `lmt` and lengthening speed `vmt`: OpenSim's
    /// `calcInextensibleTendonActiveFiberForce(s, 1)`, the "optimal force" its static
    /// optimisation multiplies by activation.
    pub fn rigid_max_active_force(&self, lmt: f64, vmt: f64) -> f64 {
        let f = self.rigid_fiber(lmt, vmt);
        if f.valid {
            self.active_fiber_force_along_tendon(1.0, f.length, f.velocity)
        } else {
            0.0
        }
    }

    /// Passive fiber force along the tendon (N) with a rigid tendon at muscle-tendon length
    /// `lmt` (0 where the fiber would be shorter than the model allows).
    pub fn rigid_passive_force(&self, lmt: f64) -> f64 {
        let f = self.rigid_fiber(lmt, 0.0);
        if f.valid {
            self.max_isometric_force
                * self.passive.force(f.length / self.optimal_fiber_length)
                * f.cos_pennation
        } else {
            0.0
        }
    }

    /// The rigid-tendon force of a muscle at `scale` times full activation:
    /// `scale * rigid_max_active_force(lmt, vmt) + rigid_passive_force(lmt)`, bit for bit, the
    /// fiber's length and pennation computed once for both (the forward simulation's).
    pub fn rigid_force(&self, scale: f64, lmt: f64, vmt: f64) -> f64 {
        let f = self.rigid_fiber(lmt, vmt);
        let active = if f.valid {
            self.active_fiber_force_along_tendon(1.0, f.length, f.velocity)
        } else {
            0.0
        };
        // `rigid_fiber(lmt, 0.0).valid`: the length alone.
        let passive = if f.length > self.pennation.minimum_fiber_length && f.length.is_finite() {
            self.max_isometric_force
                * self.passive.force(f.length / self.optimal_fiber_length)
                * f.cos_pennation
        } else {
            0.0
        };
        scale * active + passive
    }

    /// Rigid-tendon bounds: activation times the full-activation active force, at
    /// `minimum_activation` and 1, scaled by `strength`.
    pub fn rigid_bounds(&self, lmt: f64, vmt: f64, strength: f64) -> ForceBounds {
        let f1 = strength * self.rigid_max_active_force(lmt, vmt);
        ForceBounds {
            f_min: self.minimum_activation * f1,
            f_max: f1,
        }
    }

    // ------------------------------------------------------------- compliant tendon

    /// `g = (k a f_AL f_V(a) + f_PE) cos(alpha) - f_SE` (units of F_iso) at fiber length
    /// `lce` and `dg/dlce`, `k` the active-force scale (fatigue). Velocity-dependent through
    /// `vel`.
    #[inline]
    fn residual(&self, a: f64, k: f64, lmt: f64, lce: f64, vel: FiberVelocity) -> Residual {
        let ofl = self.optimal_fiber_length;
        let tsl = self.tendon_slack_length;
        let lce_n = lce / ofl;
        let (cos, dcos) = self.pennation.cos_and_deriv(lce);
        let tl_n = (lmt - lce * cos) / tsl;
        let (fal, dfal) = active_force_length_and_deriv(lce_n, self.kshape_active);
        let dfal = dfal / ofl;
        let (fpe, dfpe) = self.passive.force_and_deriv(lce_n);
        let dfpe = dfpe / ofl;
        let (v, dv) = match vel {
            // The split is resolved to a given velocity before the residual is evaluated.
            FiberVelocity::Zero | FiberVelocity::StiffnessSplit(_) => (0.0, 0.0),
            FiberVelocity::Given(v) => (v, 0.0),
            FiberVelocity::FiniteDifference { prev_length, dt } => {
                ((lce - prev_length) / dt, 1.0 / dt)
            }
        };
        let (fv, dfv) = if v == 0.0 && dv == 0.0 {
            (1.0, 0.0)
        } else {
            let (fv, d) = self
                .force_velocity
                .multiplier_and_deriv(a, v / self.max_fiber_velocity);
            (fv, d * dv / self.max_fiber_velocity)
        };
        let (fse, dfse_dtl) = self.tendon.force_and_deriv(tl_n);
        // d tl / d lce = -(cos + lce dcos) = -1/cos on the unclamped branch.
        let dfse = dfse_dtl * -(cos + lce * dcos) / tsl;
        let ak = a * k;
        let fm = ak * fal * fv + fpe;
        let dfm = ak * (dfal * fv + fal * dfv) + dfpe;
        Residual {
            g: fm * cos - fse,
            dg: dfm * cos + fm * dcos - dfse,
            fse,
            active: ak * fal * fv,
            passive: fpe,
            v,
            km_along: ((ak * fv * dfal + dfpe) * cos + fm * dcos) * cos,
            kt: dfse_dtl / tsl,
            tl: tl_n * tsl,
            cos,
        }
    }

    fn equilibrium_result(
        &self,
        lce: f64,
        r: &Residual,
        status: EquilibriumStatus,
        iterations: u32,
        strength: f64,
    ) -> Equilibrium {
        let fiso = strength * self.max_isometric_force;
        Equilibrium {
            tendon_force: fiso * r.fse,
            fiber_length: lce,
            pennation_angle: self.pennation.angle(lce),
            fiber_velocity: r.v,
            active_fiber_force: fiso * r.active,
            passive_fiber_force: fiso * r.passive,
            status,
            iterations,
        }
    }

    /// Fiber-tendon equilibrium at activation `a` (clamped to `[minimum_activation, 1]`) and
    /// muscle-tendon length `lmt` (m): the fiber length where the fiber force along the tendon
    /// (active and passive) equals the tendon force. `strength` scales the maximum isometric
    /// force, which scales all forces and leaves the fiber length unchanged.
    ///
    /// The error `g(lce)` is negative at the minimum fiber length (else the fiber rests there,
    /// as in OpenSim) and non-negative where the tendon goes slack, so the root is bracketed;
    /// Newton's method from OpenSim's initial guess (tendon at 1.01 slack length) falls back to
    /// bisection whenever it leaves the bracket. Always finite.
    pub fn equilibrium(&self, a: f64, lmt: f64, vel: FiberVelocity, strength: f64) -> Equilibrium {
        self.equilibrium_scaled(a, lmt, vel, strength, 1.0)
    }

    /// [`Thelen::equilibrium`] with the active force scaled by `active_scale` (0..1: what
    /// fatigue leaves of the contractile force, Komura eq. 45; passive and tendon unchanged):
    /// the activation, after clamping, is multiplied by it.
    pub fn equilibrium_scaled(
        &self,
        a: f64,
        lmt: f64,
        vel: FiberVelocity,
        strength: f64,
        active_scale: f64,
    ) -> Equilibrium {
        self.equilibrium_warm(a, lmt, vel, strength, active_scale, None)
    }

    /// [`Thelen::equilibrium_scaled`] with Newton's method started at `guess` (m; the fiber
    /// length this bound converged to at the step before) instead of OpenSim's initial guess.
    /// A guess outside the fiber's range (NaN included), or one from which the velocity split
    /// does not settle along the Newton iterates, gives exactly the cold solve.
    ///
    /// With [`FiberVelocity::StiffnessSplit`] it finds the fixed point the previous one
    /// continues to, which on rare steps is not the one OpenSim's start reaches (the fiber
    /// length and its shared velocity can agree at two lengths): `examples/warm_bounds.rs`
    /// measures it (about 2 bounds in 10^5 along the walking trial, up to 2.5e-3 F0 apart), and
    /// it saves only a quarter of the iterations (the velocity's re-sharing converges linearly
    /// from any start), so the force bounds start cold. For following
    /// one fiber in time, where continuity is what is wanted.
    pub fn equilibrium_warm(
        &self,
        a: f64,
        lmt: f64,
        vel: FiberVelocity,
        strength: f64,
        active_scale: f64,
        guess: Option<f64>,
    ) -> Equilibrium {
        let k = if active_scale.is_nan() {
            1.0
        } else {
            active_scale.clamp(0.0, 1.0)
        };
        let a = self.clamp_activation(a);
        // A velocity that cannot be evaluated is taken as static.
        let vel = match vel {
            FiberVelocity::Given(v) | FiberVelocity::StiffnessSplit(v) if !v.is_finite() => {
                FiberVelocity::Zero
            }
            FiberVelocity::StiffnessSplit(0.0) => FiberVelocity::Zero,
            FiberVelocity::FiniteDifference { prev_length, dt }
                if !(prev_length.is_finite() && dt > 0.0 && dt.is_finite()) =>
            {
                FiberVelocity::Zero
            }
            v => v,
        };
        if !lmt.is_finite() {
            let lo = self.pennation.minimum_fiber_length;
            let mut e = self.equilibrium_result(
                lo,
                &self.residual(a, k, 0.0, lo, FiberVelocity::Zero),
                EquilibriumStatus::InvalidInput,
                0,
                strength,
            );
            e.tendon_force = 0.0;
            e.active_fiber_force = 0.0;
            e.passive_fiber_force = 0.0;
            return e;
        }
        let FiberVelocity::StiffnessSplit(vmt) = vel else {
            return self.solve(a, k, lmt, vel, guess, strength);
        };
        // The first velocity is OpenSim's: the split at its initial guess (tendon at 1.01 slack
        // lengths, force-velocity multiplier 1), so a fiber that cannot keep up with a fast
        // shortening starts (and, as in OpenSim, ends) with its tendon at the slack length.
        let tol_v = 1e-12 * self.max_fiber_velocity.abs().max(f64::MIN_POSITIVE);
        let pm = &self.pennation;
        let lce0 = pm.fiber_length(lmt, 1.01 * self.tendon_slack_length);
        let v0 =
            self.split_fiber_velocity(&self.residual(a, k, lmt, lce0, FiberVelocity::Zero), vmt);
        // Mostly the velocity settles along the Newton iterates themselves, as in OpenSim's
        // own loop (velocity re-shared after every step); taken only when it converges to
        // the fixed point inside the fiber's range.
        let (lo, hi) = (
            pm.minimum_fiber_length,
            pm.fiber_length(lmt, self.tendon_slack_length),
        );
        let mut spent = 0;
        if let Some(g) = guess.filter(|g| *g > lo && *g < hi) {
            let v =
                self.split_fiber_velocity(&self.residual(a, k, lmt, g, FiberVelocity::Zero), vmt);
            match self.split_newton(a, k, lmt, vmt, (g, v), (lo, hi), strength) {
                Ok(e) => return e,
                Err(it) => spent = it,
            }
        }
        let mut lce = lce0;
        if !(lce > lo && lce < hi) {
            lce = 0.5 * (lo + hi);
        }
        match self.split_newton(a, k, lmt, vmt, (lce, v0), (lo, hi), strength) {
            Ok(mut e) => {
                e.iterations += spent;
                return e;
            }
            Err(it) => spent += it,
        }
        // Otherwise sweeps: solve at a given fiber velocity (bracketed), share the speed by
        // the stiffnesses there, repeat from the last fiber length until the velocity settles.
        let mut v = v0;
        let mut e = self.solve(a, k, lmt, FiberVelocity::Given(v), None, strength);
        let mut iterations = spent + e.iterations;
        for _ in 0..MAX_SPLIT_SWEEPS {
            let at = self.residual(a, k, lmt, e.fiber_length, FiberVelocity::Given(v));
            let v_new = self.split_fiber_velocity(&at, vmt);
            if (v_new - v).abs() <= tol_v {
                break;
            }
            v = v_new;
            e = self.solve(
                a,
                k,
                lmt,
                FiberVelocity::Given(v),
                Some(e.fiber_length),
                strength,
            );
            iterations += e.iterations;
        }
        e.iterations = iterations;
        e
    }

    /// Newton's method on the fiber length with the velocity re-shared after every step, as
    /// OpenSim's own loop does, from `(lce, v)` inside `(lo, hi)`: the equilibrium when the
    /// velocity settles with the fiber length, else the iterations spent.
    #[allow(clippy::too_many_arguments)]
    fn split_newton(
        &self,
        a: f64,
        k: f64,
        lmt: f64,
        vmt: f64,
        (mut lce, mut v): (f64, f64),
        (lo, hi): (f64, f64),
        strength: f64,
    ) -> Result<Equilibrium, u32> {
        let tol_v = 1e-12 * self.max_fiber_velocity.abs().max(f64::MIN_POSITIVE);
        for it in 0..=30 {
            let r = self.residual(a, k, lmt, lce, FiberVelocity::Given(v));
            let v_new = self.split_fiber_velocity(&r, vmt);
            if r.g.abs() <= 1e-12 && (v_new - v).abs() <= tol_v {
                return Ok(self.equilibrium_result(
                    lce,
                    &r,
                    EquilibriumStatus::Converged,
                    it,
                    strength,
                ));
            }
            let newton = lce - r.g / r.dg;
            if !(r.dg > 0.0 && newton > lo && newton < hi) {
                return Err(it + 1);
            }
            (lce, v) = (newton, v_new);
        }
        Err(31)
    }

    /// Fiber velocity (m/s) by OpenSim's stiffness split ([`FiberVelocity::StiffnessSplit`])
    /// from the stiffnesses of residual `r` (its fiber length and force-velocity multiplier):
    /// a taut tendon lengthens at `K_m / (K_m + K_t)` of `vmt`, a slack one (or a singular
    /// series stiffness) at all of it, and the fiber at the rest times cos(alpha).
    fn split_fiber_velocity(&self, r: &Residual, vmt: f64) -> f64 {
        let sum = r.km_along + r.kt;
        let vt = if (sum * self.max_isometric_force).abs() > SIGNIFICANT_REAL
            && r.tl > self.tendon_slack_length
        {
            r.km_along / sum * vmt
        } else {
            vmt
        };
        self.pennation.fiber_velocity(r.cos, vmt, vt)
    }

    /// The bracketed Newton solve at a fixed velocity rule (not the split), from `guess` or
    /// OpenSim's initial guess.
    ///
    /// The error `g(lce)` is negative at the minimum fiber length (else the fiber rests there,
    /// as in OpenSim) and non-negative where the tendon goes slack, so the root is bracketed;
    /// Newton's method falls back to bisection whenever it leaves the bracket. Always finite.
    fn solve(
        &self,
        a: f64,
        k: f64,
        lmt: f64,
        vel: FiberVelocity,
        guess: Option<f64>,
        strength: f64,
    ) -> Equilibrium {
        let pm = &self.pennation;
        let tsl = self.tendon_slack_length;
        let mut lo = pm.minimum_fiber_length;
        let r_lo = self.residual(a, k, lmt, lo, vel);
        if r_lo.g >= 0.0 {
            return self.equilibrium_result(
                lo,
                &r_lo,
                EquilibriumStatus::FiberAtLowerBound,
                0,
                strength,
            );
        }
        // g(lo) < 0 needs a taut tendon at lo, so the slack fiber length exceeds lo.
        let mut hi = pm.fiber_length(lmt, tsl).max(lo);
        // Tolerance far below OpenSim's 1e-8 F_iso, so the answers agree to its tolerance.
        let tol = 1e-12;
        let mut lce = guess
            .filter(|g| *g > lo && *g < hi)
            .unwrap_or_else(|| pm.fiber_length(lmt, 1.01 * tsl));
        if !(lce > lo && lce < hi) {
            lce = 0.5 * (lo + hi);
        }
        let mut r = self.residual(a, k, lmt, lce, vel);
        for it in 1..=MAX_ITER {
            if r.g.abs() <= tol {
                return self.equilibrium_result(
                    lce,
                    &r,
                    EquilibriumStatus::Converged,
                    it - 1,
                    strength,
                );
            }
            if r.g < 0.0 {
                lo = lce;
            } else {
                hi = lce;
            }
            if hi - lo <= 4.0 * f64::EPSILON * hi {
                return self.equilibrium_result(
                    lce,
                    &r,
                    EquilibriumStatus::Converged,
                    it - 1,
                    strength,
                );
            }
            let newton = lce - r.g / r.dg;
            lce = if r.dg > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            r = self.residual(a, k, lmt, lce, vel);
        }
        self.equilibrium_result(
            lce,
            &r,
            EquilibriumStatus::MaxIterations,
            MAX_ITER,
            strength,
        )
    }

    /// Compliant bounds: tendon force in equilibrium at `minimum_activation` and at 1.
    pub fn compliant_bounds(&self, lmt: f64, vel: FiberVelocity, strength: f64) -> ForceBounds {
        ForceBounds {
            f_min: self
                .equilibrium(self.minimum_activation, lmt, vel, strength)
                .tendon_force,
            f_max: self.equilibrium(1.0, lmt, vel, strength).tendon_force,
        }
    }

    /// Fiber length (m) at which the tendon carries `tendon_force` (N) for muscle-tendon
    /// length `lmt`: how Komura et al. update the previous fiber length of eq. 12 once the
    /// muscle forces are known. A slack tendon (force <= 0) is taken at its slack length.
    pub fn fiber_length_from_tendon_force(
        &self,
        lmt: f64,
        tendon_force: f64,
        strength: f64,
    ) -> f64 {
        let f = tendon_force / (strength * self.max_isometric_force);
        let tl = self.tendon_slack_length * (1.0 + self.tendon.strain_at_force(f));
        self.pennation.fiber_length(lmt, tl)
    }
}

/// Force bounds of a set of muscles (N), without allocating.
///
/// `lmt`, `vmt`: muscle-tendon lengths (m) and lengthening speeds (m/s); `strength`: per-muscle
/// scale of the maximum isometric force. Rigid: `vmt` gives the fiber velocity. Compliant: the
/// equilibria at the minimum activation and 1 with `vmt` shared by OpenSim's stiffness rule
/// ([`FiberVelocity::StiffnessSplit`]; zero speeds give the static bounds).
pub fn bounds_into(
    muscles: &[Thelen],
    model: TendonModel,
    lmt: &[f64],
    vmt: &[f64],
    strength: &[f64],
    f_min: &mut [f64],
    f_max: &mut [f64],
) {
    let n = muscles.len();
    assert!(
        lmt.len() == n
            && vmt.len() == n
            && strength.len() == n
            && f_min.len() == n
            && f_max.len() == n
    );
    for i in 0..n {
        let m = &muscles[i];
        let b = match model {
            TendonModel::Rigid => m.rigid_bounds(lmt[i], vmt[i], strength[i]),
            TendonModel::Compliant => {
                m.compliant_bounds(lmt[i], FiberVelocity::StiffnessSplit(vmt[i]), strength[i])
            }
        };
        f_min[i] = b.f_min;
        f_max[i] = b.f_max;
    }
}
