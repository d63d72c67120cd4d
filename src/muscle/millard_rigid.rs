//! `Millard2012EquilibriumMuscle` with a rigid tendon (`ignore_tendon_compliance`), as its
//! `calcMuscleLengthInfo`, `calcFiberVelocityInfo` and `calcMuscleDynamicsInfo` compute the
//! tendon force (opensim-core `OpenSim/Actuators/Millard2012EquilibriumMuscle.cpp`): the fiber
//! takes all of the path beyond the tendon slack length (fixed-width pennation), no shorter
//! than the muscle's minimum fiber length; force `F_iso (a f_L f_V + f_PE + beta v_N)`, never
//! compressive, along the tendon by the cosine of the pennation angle.
use super::millard::{MillardCurves, MillardParams};
use super::pennation::FixedWidthPennation;
use super::thelen::ForceBounds;

/// A Millard2012EquilibriumMuscle's curves, pennation and constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Millard {
    pub curves: MillardCurves,
    pub pennation: FixedWidthPennation,
    /// The shortest fiber (m): the active force-length curve's start or the pennation
    /// model's minimum, whichever is longer (`m_minimumFiberLength`).
    pub minimum_fiber_length: f64,
    pub max_isometric_force: f64,
    pub optimal_fiber_length: f64,
    pub tendon_slack_length: f64,
    /// `max_contraction_velocity * optimal_fiber_length` (m/s).
    pub max_fiber_velocity: f64,
    pub fiber_damping: f64,
    pub minimum_activation: f64,
}

/// SimTK::SignificantReal (machine epsilon to the 7/8).
fn significant_real() -> f64 {
    f64::EPSILON.powf(7.0 / 8.0)
}

impl Millard {
    /// The muscle of `p` (its curves as [`MillardCurves::new`] wires them).
    pub fn new(name: &str, p: &MillardParams) -> Result<Self, String> {
        let curves = MillardCurves::new(name, p)?;
        let pennation = FixedWidthPennation::new(
            p.optimal_fiber_length,
            p.pennation_angle_at_optimal,
            p.maximum_pennation_angle,
        );
        let min_active =
            p.active_force_length.min_norm_active_fiber_length * p.optimal_fiber_length;
        Ok(Millard {
            curves,
            pennation,
            minimum_fiber_length: significant_real()
                .max(min_active.max(pennation.minimum_fiber_length)),
            max_isometric_force: p.max_isometric_force,
            optimal_fiber_length: p.optimal_fiber_length,
            tendon_slack_length: p.tendon_slack_length,
            max_fiber_velocity: p.max_contraction_velocity * p.optimal_fiber_length,
            fiber_damping: p.fiber_damping,
            minimum_activation: p.minimum_activation,
        })
    }

    /// The tendon force (N) at activation `a` (clamped to [minimum_activation, 1]), path
    /// length `lmt` and lengthening speed `vmt`, the tendon rigid. Zero where the fiber is
    /// clamped at its minimum length and not lengthening (`isFiberStateClamped`); a slack
    /// path (tendon shorter than slack) gives the fiber no speed.
    pub fn rigid_tendon_force(&self, a: f64, lmt: f64, vmt: f64) -> f64 {
        let tsl = self.tendon_slack_length;
        let lce = self
            .pennation
            .fiber_length(lmt, tsl)
            .max(self.minimum_fiber_length);
        let cos = self.pennation.angle(lce).cos();
        let tl = self.pennation.tendon_length(cos, lce, lmt);
        let (dlce, dlce_n, fv) = if tl < tsl - significant_real() {
            (0.0, 0.0, 1.0)
        } else {
            let dlce = self.pennation.fiber_velocity(cos, vmt, 0.0);
            let dlce_n = dlce / self.max_fiber_velocity;
            (dlce, dlce_n, self.curves.force_velocity.value(dlce_n))
        };
        let min = self.minimum_fiber_length;
        if (lce <= min && dlce <= 0.0) || lce < min {
            return 0.0;
        }
        let lce_n = lce / self.optimal_fiber_length;
        let fal = self.curves.active_force_length.value(lce_n);
        let fpe = self.curves.fiber_force_length.value(lce_n);
        let fiso = self.max_isometric_force;
        let a = a.clamp(self.minimum_activation, 1.0);
        let active = fiso * (a * fal * fv);
        let passive = fiso * fpe + fiso * self.fiber_damping * dlce_n;
        let fm = (active + passive).max(0.0);
        // Through the normalised tendon force, as OpenSim (`fse = fmAT / fiso`), to round-off.
        fm * cos / fiso * fiso
    }

    /// The rigid-tendon force at minimum and full activation.
    pub fn rigid_bounds(&self, lmt: f64, vmt: f64) -> ForceBounds {
        ForceBounds {
            f_min: self.rigid_tendon_force(self.minimum_activation, lmt, vmt),
            f_max: self.rigid_tendon_force(1.0, lmt, vmt),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle(alpha: f64) -> Millard {
        let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        p.pennation_angle_at_optimal = alpha;
        p.ignore_tendon_compliance = true;
        Millard::new("m", &p).unwrap()
    }

    #[test]
    fn at_optimal_length_and_rest_the_full_force_is_fiso_along_the_tendon() {
        for alpha in [0.0, 0.3] {
            let m = muscle(alpha);
            let lmt = 0.2 + 0.1 * alpha.cos();
            let b = m.rigid_bounds(lmt, 0.0);
            assert!(
                (b.f_max - 1000.0 * alpha.cos()).abs() < 1e-9,
                "{alpha}: {b:?}"
            );
            assert!(
                (b.f_min - 10.0 * alpha.cos()).abs() < 1e-9,
                "{alpha}: {b:?}"
            );
        }
    }

    #[test]
    fn a_fiber_at_its_minimum_length_and_shortening_pulls_nothing() {
        let m = muscle(0.2);
        assert_eq!(m.rigid_tendon_force(1.0, 0.2, -0.1), 0.0);
        assert!(m.rigid_tendon_force(1.0, 0.29, -0.1) > 0.0);
        // Fast shortening: f_V down to 0 and the damping pulls the other way; no push.
        assert_eq!(m.rigid_tendon_force(1.0, 0.29, -3.0), 0.0);
    }
}
