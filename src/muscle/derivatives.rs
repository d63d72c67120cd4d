//! The state derivatives of a Thelen2003 muscle (Thelen 2003, as OpenSim 4.6 codes it in
//! `Thelen2003Muscle::calcFiberVelocityInfo` and `MuscleFirstOrderActivationDynamicModel`):
//! the activation rate and, with a compliant tendon, the fiber velocity that keeps the fiber
//! in force equilibrium with the tendon (the force-velocity relation inverted, with its linear
//! extrapolation). Written in OpenSim's order of operations, so that the two agree to
//! rounding; allocation-free.
use super::curves::activation_rate;
use super::thelen::Thelen;
use super::FiberVelocity;

/// The fiber-length state's derivative and what comes with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiberRate {
    /// d(fiber length)/dt (m/s, lengthening positive): the state's derivative.
    pub fiber_velocity: f64,
    /// The same in max_contraction_velocity optimal fiber lengths per second.
    pub normalized_velocity: f64,
    /// Tendon force (N): what the muscle applies to the skeleton.
    pub tendon_force: f64,
    /// The fiber at its minimum length and pushed shorter: held there (velocity 0), as
    /// OpenSim's `isFiberStateClamped`.
    pub clamped: bool,
}

impl Thelen {
    /// d(activation)/dt at activation `a` and excitation `u` (OpenSim 4.6
    /// `MuscleFirstOrderActivationDynamicModel::calcDerivative`): `a` clamped to
    /// `[minimum_activation, 1]`, time constant `tau_act (0.5 + 1.5 a)` when `u > a`, else
    /// `tau_deact / (0.5 + 1.5 a)`. The excitation is not clamped (OpenSim 4.6 does not).
    pub fn activation_rate(&self, a: f64, u: f64) -> f64 {
        activation_rate(
            a,
            u,
            self.activation_time_constant,
            self.deactivation_time_constant,
            self.minimum_activation,
        )
    }

    /// Fiber velocity of a compliant-tendon muscle at activation `a`, fiber length `lce` (the
    /// state, m) and muscle-tendon length `lmt` (m), as OpenSim 4.6's `calcFiberVelocityInfo`:
    /// activation clamped, fiber length clamped to its minimum; the tendon force `fse` at the
    /// tendon's length gives the active fiber force `a f_AL f_V = fse / cos(alpha) - f_PE`,
    /// and the force-velocity curve, inverted ([`Thelen::normalized_fiber_velocity`]), its
    /// velocity. A fiber at its minimum length that would shorten is held.
    pub fn fiber_rate(&self, a: f64, lce: f64, lmt: f64) -> FiberRate {
        let a = self.clamp_activation(a);
        let pm = &self.pennation;
        let l = pm.clamp_fiber_length(lce);
        let phi = pm.angle(l);
        let cos = phi.cos();
        let tl = pm.tendon_length(cos, l, lmt);
        let fse = self.tendon.force(tl / self.tendon_slack_length);
        let ln = l / self.optimal_fiber_length;
        let fal = super::curves::active_force_length(ln, self.kshape_active);
        let fpe = self.passive.force(ln);
        let afalfv = fse / cos - fpe;
        let dlce_n = self.normalized_fiber_velocity(a, fal, afalfv);
        let clamped = lce <= pm.minimum_fiber_length && dlce_n <= 0.0;
        let (dlce_n, dlce) = if clamped {
            (0.0, 0.0)
        } else {
            (
                dlce_n,
                dlce_n * self.max_contraction_velocity * self.optimal_fiber_length,
            )
        };
        FiberRate {
            fiber_velocity: dlce,
            normalized_velocity: dlce_n,
            tendon_force: fse * self.max_isometric_force,
            clamped,
        }
    }

    /// Thelen's (2003) eq. 6-7 solved for the normalised fiber velocity at activation `a`,
    /// active force-length multiplier `fal` and active fiber force `fm = a fal fv` (units of
    /// F_iso), as OpenSim's `calcdlceN`: concentric `b = a fal + fm / Af`, eccentric
    /// `b = (2 + 2/Af)(a fal Flen - fm) / (Flen - 1)`, `v = (0.25 + 0.75 a)(fm - a fal) / b`,
    /// continued linearly (value and slope at the end points) below `fm = 0` and above
    /// `fv_linear_extrap_threshold · a fal Flen`.
    pub fn normalized_fiber_velocity(&self, a: f64, fal: f64, fm: f64) -> f64 {
        let fv = &self.force_velocity;
        let (af, flen) = (fv.af, fv.flen);
        let afl = a * fal;
        let asy_e = afl * flen;
        let k = 0.25 + 0.75 * a;
        let ecc = |f: f64| ((2.0 + 2.0 / af) * (afl * flen - f)) / (flen - 1.0);
        if fm > 0.0 && fm < asy_e * fv.threshold {
            let b = if fm <= afl { afl + fm / af } else { ecc(fm) };
            return k * (fm - afl) / b;
        }
        let (fm0, b, db) = if fm <= 0.0 {
            (0.0, afl + 0.0 / af, 1.0 / af)
        } else {
            let fm0 = fv.threshold * asy_e;
            // OpenSim's `(2 + 2/Af)(-1)`: the same number.
            (fm0, ecc(fm0), -(2.0 + 2.0 / af) / (flen - 1.0))
        };
        let v0 = k * (fm0 - afl) / b;
        let slope = k * 1.0 / b - (k * (fm0 - afl) / (b * b)) * db;
        v0 + slope * (fm - fm0)
    }

    /// The fiber length at which a compliant muscle starts (m): OpenSim's
    /// `equilibrateMuscles` (`Thelen2003Muscle::initMuscleState`) at activation `a`,
    /// muscle-tendon length `lmt` and lengthening speed `vmt`, the speed shared between
    /// tendon and fiber by their stiffnesses ([`FiberVelocity::StiffnessSplit`]).
    pub fn equilibrium_fiber_length(&self, a: f64, lmt: f64, vmt: f64) -> f64 {
        self.equilibrium(a, lmt, FiberVelocity::StiffnessSplit(vmt), 1.0)
            .fiber_length
    }
}
