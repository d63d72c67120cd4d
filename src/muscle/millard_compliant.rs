//! `Millard2012EquilibriumMuscle` with a compliant tendon: the fiber length where fiber and
//! tendon carry the same force, as `computeFiberEquilibrium` finds it through
//! `estimateMuscleFiberState` (opensim-core `OpenSim/Actuators/Millard2012EquilibriumMuscle.cpp`):
//! a damped Newton iteration on the fiber length from the fiber at a tendon 1 % past slack,
//! halving the step until the force error falls, the fiber never shorter than its minimum
//! length. The tendon force is then `F_iso f_T(l_T / l_slack)`, what `getTendonForce` reports
//! once the fiber length is set, and the fiber velocity the one `calcFiberVelocityInfo` solves
//! from the damped force balance at that length.
//!
//! OpenSim 4.6's equilibrium is static whatever the path's speed: `computeFiberEquilibrium(s,
//! solveForVelocity)` passes a zero speed when `solveForVelocity` is false and, when it is
//! true, passes the flag itself as `estimateMuscleFiberState`'s `staticSolution`, so the
//! speed-sharing branch there (the path's lengthening speed split between tendon and fiber by
//! their stiffnesses, two linearised springs in series) is never reached from
//! `equilibrateMuscles` or `computeFiberEquilibrium` (checked on OpenSim 4.6 by
//! `myofmu_tools.opensim.millard_compliant`). [`Millard::compliant_equilibrium`] is what
//! OpenSim computes; [`Millard::shared_speed_equilibrium`] is that unreachable branch, for
//! bounds that should feel the speed.
use super::millard_rigid::Millard;
use super::thelen::{EquilibriumStatus, ForceBounds};

/// SimTK::SignificantReal (machine epsilon to the 7/8).
const SIGNIFICANT_REAL: f64 = 1.8189894035458565e-14;

/// SimTK::SqrtEps.
const SQRT_EPS: f64 = 1.4901161193847656e-8;

/// `computeFiberEquilibrium`'s iteration limit.
const MAX_ITER: u32 = 200;

/// The compliant-tendon equilibrium of one Millard muscle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MillardEquilibrium {
    /// Tendon force (N).
    pub tendon_force: f64,
    /// Fiber length (m).
    pub fiber_length: f64,
    /// Fiber velocity (m/s): in [`Millard::compliant_equilibrium`] OpenSim's state derivative
    /// at the solution (`getFiberVelocity`, [`Millard::compliant_fiber_velocity`]); in
    /// [`Millard::shared_speed_equilibrium`] the fiber's share of the path's speed (0 at the
    /// lower bound).
    pub fiber_velocity: f64,
    /// Converged, fiber at its lower bound (OpenSim warns), out of iterations (OpenSim throws
    /// `MuscleCannotEquilibrate`; the last iterate is returned) or a non-finite input.
    pub status: EquilibriumStatus,
}

/// SimTK::sign: -1, 0 or 1.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The iterate of `estimateMuscleFiberState`, its variables named as there; the methods are
/// its lambdas (`positionFunc`, `multipliersFunc`, `ferrFunc`, `partialsFunc`,
/// `velocityFunc`), each computing what OpenSim's does in the same order of operations.
struct Iterate<'a> {
    m: &'a Millard,
    a: f64,
    ml: f64,
    dml: f64,
    static_solution: bool,
    lce: f64,
    cosphi: f64,
    sinphi: f64,
    tl_n: f64,
    lce_n: f64,
    fal: f64,
    fpe: f64,
    fse: f64,
    fv: f64,
    dlce: f64,
    dlce_n: f64,
    fm: f64,
    ferr: f64,
    dfmat_dlce: f64,
    dfmat_dlceat: f64,
    dft_dtl: f64,
    dft_dlce: f64,
}

impl Iterate<'_> {
    fn position(&mut self) {
        let phi = self.m.pennation.angle(self.lce);
        self.cosphi = phi.cos();
        self.sinphi = phi.sin();
        let tl = self.ml - self.lce * self.cosphi;
        self.lce_n = self.lce / self.m.optimal_fiber_length;
        self.tl_n = tl / self.m.tendon_slack_length;
    }

    fn multipliers(&mut self) {
        let c = &self.m.curves;
        self.fal = c.active_force_length.value(self.lce_n);
        self.fpe = c.fiber_force_length.value(self.lce_n);
        self.fse = c.tendon_force_length.value(self.tl_n);
    }

    /// `calcFiberForce`.
    fn fiber_force(&self) -> f64 {
        let fiso = self.m.max_isometric_force;
        fiso * (self.a * self.fal * self.fv)
            + (fiso * self.fpe + fiso * self.m.fiber_damping * self.dlce_n)
    }

    fn error(&mut self) {
        self.fm = self.fiber_force();
        self.ferr = self.fm * self.cosphi - self.fse * self.m.max_isometric_force;
    }

    /// `calc_DPennationAngle_DfiberLength` of the fixed-width model (unclamped, as there).
    fn dphi_dlce(&self) -> f64 {
        let h_over_l = self.m.pennation.height / self.lce;
        (-h_over_l / self.lce) / (1.0 - h_over_l * h_over_l).sqrt()
    }

    fn partials(&mut self) {
        let (m, c) = (self.m, &self.m.curves);
        let fiso = m.max_isometric_force;
        let dlce_n_dlce = 1.0 / m.optimal_fiber_length;
        let dfpe = c.fiber_force_length.derivative(self.lce_n) * dlce_n_dlce;
        let dfal = c.active_force_length.derivative(self.lce_n) * dlce_n_dlce;
        let dfm_dlce = fiso * (self.a * dfal * self.fv + dfpe);
        let dphi = self.dphi_dlce();
        let (sinphi, cosphi) = (self.sinphi, self.cosphi);
        let dcosphi_dlce = -sinphi * dphi;
        self.dfmat_dlce = dfm_dlce * cosphi + self.fm * dcosphi_dlce;
        let dlceat_dlce = cosphi - self.lce * sinphi * dphi;
        self.dfmat_dlceat = self.dfmat_dlce * (1.0 / dlceat_dlce);
        self.dft_dtl = c.tendon_force_length.derivative(self.tl_n) * fiso / m.tendon_slack_length;
        let dtl_dlce = self.lce * sinphi * dphi - cosphi;
        self.dft_dlce = self.dft_dtl * dtl_dlce;
    }

    /// The speed sharing: `K_m dl_ceAT = K_t dl_T` with `dl_ceAT + dl_T = dl_MT`; all of it to
    /// the tendon (the fiber still) where the tendon is slack or the two stiffnesses cancel.
    fn velocity(&mut self) {
        if self.static_solution {
            return;
        }
        let (km, kt, dml) = (self.dfmat_dlceat, self.dft_dtl, self.dml);
        let dtl = if (km + kt).abs() > SIGNIFICANT_REAL && self.tl_n > 1.0 {
            km / (km + kt) * dml
        } else {
            dml
        };
        self.dlce = self.m.pennation.fiber_velocity(self.cosphi, dml, dtl);
        self.dlce_n = self.dlce / self.m.max_fiber_velocity;
        self.fv = self.m.curves.force_velocity.value(self.dlce_n);
    }

    /// One Newton step from `(lce_prev, ferr_prev)` along `-ferr / dferr_dlce`, halved until
    /// the error falls (or the step is below SqrtEps of the Newton one); a vanishing step
    /// nudges the fiber by SqrtEps the other way instead.
    fn step(&mut self, lce_prev: f64, ferr_prev: f64) {
        let dferr_dlce = self.dfmat_dlce - self.dft_dlce;
        let mut h = 1.0;
        while self.ferr.abs() >= ferr_prev.abs() {
            let delta = -h * ferr_prev / dferr_dlce;
            if delta.abs() > SIGNIFICANT_REAL {
                self.lce = lce_prev + delta;
            } else {
                self.lce = lce_prev - sign(delta) * SQRT_EPS;
                h = 0.0;
            }
            if self.lce < self.m.minimum_fiber_length {
                self.lce = self.m.minimum_fiber_length;
            }
            self.position();
            self.multipliers();
            self.error();
            if h <= SQRT_EPS {
                break;
            }
            h *= 0.5;
        }
    }
}

impl Millard {
    /// The tendon's force at fiber length `lce` in a path of length `lmt` (N).
    fn tendon_force_at(&self, lce: f64, lmt: f64) -> f64 {
        let cos = self.pennation.angle(lce).cos();
        let tl_n = self.pennation.tendon_length(cos, lce, lmt) / self.tendon_slack_length;
        self.curves.tendon_force_length.value(tl_n) * self.max_isometric_force
    }

    /// `estimateMuscleFiberState` at activation `a` (clamped to [minimum_activation, 1]),
    /// path length `lmt` and lengthening speed `vmt`, static (`vmt` unused) when
    /// `static_solution` or `|vmt|` < SignificantReal, with `computeFiberEquilibrium`'s
    /// tolerance (max(1e-8 F_iso, 10 SignificantReal) N) and 200 iterations; the fiber
    /// velocity that of the speed sharing.
    fn estimate_fiber_state(
        &self,
        a: f64,
        lmt: f64,
        vmt: f64,
        static_solution: bool,
    ) -> MillardEquilibrium {
        if !lmt.is_finite() || !vmt.is_finite() {
            return MillardEquilibrium {
                tendon_force: 0.0,
                fiber_length: self.minimum_fiber_length,
                fiber_velocity: 0.0,
                status: EquilibriumStatus::InvalidInput,
            };
        }
        let fiso = self.max_isometric_force;
        let tol = (1e-8 * fiso).max(SIGNIFICANT_REAL * 10.0);
        let lce0 = self
            .pennation
            .fiber_length(lmt, self.tendon_slack_length * 1.01)
            .max(self.minimum_fiber_length);
        let mut it = Iterate {
            m: self,
            a: a.clamp(self.minimum_activation, 1.0),
            ml: lmt,
            dml: vmt,
            static_solution: static_solution || vmt.abs() < SIGNIFICANT_REAL,
            lce: lce0,
            cosphi: 1.0,
            sinphi: 0.0,
            tl_n: 0.0,
            lce_n: 0.0,
            fal: 0.0,
            fpe: 0.0,
            fse: 0.0,
            fv: 1.0,
            dlce: 0.0,
            dlce_n: 0.0,
            fm: 0.0,
            ferr: f64::MAX,
            dfmat_dlce: 0.0,
            dfmat_dlceat: 0.0,
            dft_dtl: 0.0,
            dft_dlce: 0.0,
        };
        it.position();
        it.multipliers();
        it.fm = it.fiber_force();
        it.partials();
        it.velocity();
        it.error();
        it.partials();
        let mut iter = 0;
        while it.ferr.abs() > tol && iter < MAX_ITER {
            let (lce_prev, ferr_prev) = (it.lce, it.ferr);
            it.step(lce_prev, ferr_prev);
            it.partials();
            it.velocity();
            iter += 1;
        }
        if it.ferr.abs() < tol {
            return MillardEquilibrium {
                tendon_force: it.fse * fiso,
                fiber_length: it.lce.max(self.minimum_fiber_length),
                fiber_velocity: it.dlce,
                status: EquilibriumStatus::Converged,
            };
        }
        if it.lce <= self.minimum_fiber_length {
            let lce = self.minimum_fiber_length;
            return MillardEquilibrium {
                tendon_force: self.tendon_force_at(lce, lmt),
                fiber_length: lce,
                fiber_velocity: 0.0,
                status: EquilibriumStatus::FiberAtLowerBound,
            };
        }
        MillardEquilibrium {
            tendon_force: it.fse * fiso,
            fiber_length: it.lce,
            fiber_velocity: it.dlce,
            status: EquilibriumStatus::MaxIterations,
        }
    }

    /// The compliant-tendon equilibrium as OpenSim 4.6 computes it (`equilibrateMuscles`,
    /// `computeFiberEquilibrium` with either flag): static, at activation `a` (clamped to
    /// [minimum_activation, 1]) and path length `lmt`, with the fiber velocity of
    /// [`Millard::compliant_fiber_velocity`] there. Allocates nothing.
    pub fn compliant_equilibrium(&self, a: f64, lmt: f64) -> MillardEquilibrium {
        let mut e = self.estimate_fiber_state(a, lmt, 0.0, true);
        if e.status != EquilibriumStatus::InvalidInput {
            e.fiber_velocity = self.compliant_fiber_velocity(a, e.fiber_length, lmt);
        }
        e
    }

    /// The equilibrium with the path's lengthening speed `vmt` (m/s) shared between tendon
    /// and fiber by their stiffnesses at every iteration (`K_m dl_ceAT = K_t dl_T`, all of it
    /// to the tendon where the tendon is slack), the fiber velocity that share:
    /// `estimateMuscleFiberState` with `staticSolution` false, which OpenSim 4.6 never calls
    /// (see the module's note), so not compared with OpenSim. Static at zero speed. Where
    /// the solution straddles the tendon's slack length (the force-velocity multiplier jumps
    /// there) it can end at `MaxIterations`, where OpenSim would throw. Allocates nothing.
    pub fn shared_speed_equilibrium(&self, a: f64, lmt: f64, vmt: f64) -> MillardEquilibrium {
        self.estimate_fiber_state(a, lmt, vmt, false)
    }

    /// The fiber velocity (m/s) OpenSim's compliant `calcFiberVelocityInfo` solves at fiber
    /// length `lce` in a path of length `lmt` and activation `a` (clamped): with damping, the
    /// Newton iteration of `calcDampedNormFiberVelocity` on
    /// `F_iso (a f_L f_V(v) + f_PE + beta v) cos(phi) = F_iso f_T` from the inverse curve's
    /// guess; undamped, the inverse force-velocity curve. 0 where the fiber is clamped at its
    /// minimum length and not lengthening; NaN where the damped iteration fails (OpenSim
    /// throws).
    pub fn compliant_fiber_velocity(&self, a: f64, lce: f64, lmt: f64) -> f64 {
        let lce = lce.max(self.minimum_fiber_length);
        let c = &self.curves;
        let a = a.clamp(self.minimum_activation, 1.0);
        let lce_n = lce / self.optimal_fiber_length;
        let cos = self.pennation.angle(lce).cos();
        let tl_n = self.pennation.tendon_length(cos, lce, lmt) / self.tendon_slack_length;
        let (fal, fpe) = (
            c.active_force_length.value(lce_n),
            c.fiber_force_length.value(lce_n),
        );
        let fse = c.tendon_force_length.value(tl_n);
        let undamped_fv = |a: f64, fal: f64, cos: f64| (fse / cos - fpe) / (a * fal);
        let dlce_n = if self.fiber_damping < 0.001 {
            c.force_velocity_inverse.value(undamped_fv(a, fal, cos))
        } else {
            let fiso = self.max_isometric_force;
            let beta = self.fiber_damping;
            let tol = (1.0e-10 * fiso).max(SIGNIFICANT_REAL * 100.0);
            let guess = undamped_fv(a.max(0.01), fal.max(0.01), cos.max(0.01));
            let mut v = c.force_velocity_inverse.value(guess).clamp(-1.0, 1.0);
            let mut err: f64 = 1.0e10;
            let mut iter = 0;
            while err.abs() > tol && iter < 20 {
                let (fv, dfv) = c.force_velocity.value_and_derivative(v);
                let fm = fiso * (a * fal * fv) + (fiso * fpe + fiso * beta * v);
                err = fm * cos - fse * fiso;
                let derr = fiso * (a * fal * dfv + beta) * cos;
                if err.abs() > tol && derr.abs() > SIGNIFICANT_REAL {
                    v += -err / derr;
                } else if derr.abs() < SIGNIFICANT_REAL {
                    // OpenSim perturbs at random here; with beta > 0 derr cannot vanish.
                    return f64::NAN;
                }
                iter += 1;
            }
            if err.abs() > tol {
                return f64::NAN;
            }
            v
        };
        let dlce = dlce_n * self.max_fiber_velocity;
        let min = self.minimum_fiber_length;
        if (lce <= min && dlce <= 0.0) || lce < min {
            0.0
        } else {
            dlce
        }
    }

    /// The compliant-tendon force at minimum and at full activation, as OpenSim 4.6's
    /// equilibrium computes it: static, so independent of the path's speed.
    pub fn compliant_bounds(&self, lmt: f64) -> ForceBounds {
        let force = |a| self.estimate_fiber_state(a, lmt, 0.0, true).tendon_force;
        ForceBounds {
            f_min: force(self.minimum_activation),
            f_max: force(1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle::MillardParams;

    fn muscle(alpha: f64) -> Millard {
        let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        p.pennation_angle_at_optimal = alpha;
        Millard::new("m", &p).unwrap()
    }

    #[test]
    fn the_static_equilibrium_balances_fiber_and_tendon() {
        for alpha in [0.0, 0.3] {
            let m = muscle(alpha);
            for a in [0.0, 0.5, 1.0] {
                let lmt = 0.2 * 1.02 + 0.1 * alpha.cos();
                let e = m.compliant_equilibrium(a, lmt);
                assert_eq!(e.status, EquilibriumStatus::Converged, "{alpha} {a}");
                assert!(e.fiber_velocity.abs() < 1e-6, "{e:?}");
                assert!((e.tendon_force - m.tendon_force_at(e.fiber_length, lmt)).abs() < 1e-12);
                let lce_n = e.fiber_length / 0.1;
                let c = &m.curves;
                let fm = 1000.0
                    * (a.max(0.01) * c.active_force_length.value(lce_n)
                        + c.fiber_force_length.value(lce_n));
                let cos = m.pennation.angle(e.fiber_length).cos();
                assert!(
                    (fm * cos - e.tendon_force).abs() < 1e-5,
                    "{alpha} {a}: {e:?}"
                );
            }
        }
    }

    #[test]
    fn a_slack_path_leaves_the_fiber_at_its_minimum_length_or_the_tendon_slack() {
        let m = muscle(0.2);
        let e = m.compliant_equilibrium(1.0, 0.15);
        assert!(e.tendon_force.abs() < 1e-5, "{e:?}");
        let b = m.compliant_bounds(0.29);
        assert!(b.f_min < b.f_max, "{b:?}");
        let nan = m.compliant_equilibrium(1.0, f64::NAN);
        assert_eq!(nan.status, EquilibriumStatus::InvalidInput);
    }

    #[test]
    fn shortening_shares_the_speed_and_lowers_the_force() {
        let m = muscle(0.1);
        let lmt = 0.3;
        let still = m.compliant_equilibrium(1.0, lmt);
        assert_eq!(
            m.shared_speed_equilibrium(1.0, lmt, 0.0).fiber_length,
            still.fiber_length
        );
        let short = m.shared_speed_equilibrium(1.0, lmt, -0.2);
        assert_eq!(short.status, EquilibriumStatus::Converged);
        assert!(
            short.fiber_velocity < 0.0 && short.fiber_velocity > -0.2,
            "{short:?}"
        );
        assert!(
            short.tendon_force < still.tendon_force,
            "{short:?} {still:?}"
        );
    }
}
