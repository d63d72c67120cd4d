//! An error-controlled explicit Runge-Kutta integrator for the forward simulation: the
//! Dormand & Prince (1980) 5(4) pair (RK5(4)7M), first stage same as last (FSAL), the
//! fifth-order solution propagated, with the step-size control of Hairer, Nørsett & Wanner
//! (1993, *Solving ODEs I*, II.4: `DOPRI5`, its initial-step rule `hinit` included).
//!
//! Why not OpenSim's Runge-Kutta-Merson (SimTK `RungeKuttaMersonIntegrator`): Merson's pair
//! is fourth order in five evaluations and its error estimate is exact only for linear
//! problems (it overestimates on nonlinear ones, so steps are smaller than needed); DOPRI5
//! is fifth order in six evaluations per accepted step (the seventh is the next step's
//! first), and at the tight tolerances the comparison with OpenSim asks for (1e-9) the order
//! pays: fewer steps for the same error. Both converge to the same solution.
//!
//! [`DormandPrince::integrate`] advances `x` over one interval `[t0, t1]` (a communication
//! step) and ends exactly at `t1` (the last step is cut to it). Allocation-free after
//! [`DormandPrince::new`]; deterministic: the same state, interval and step hint give the
//! same bits (the step hint, [`DormandPrince::next_step`], is the only memory carried from
//! one call to the next, so whoever saves and restores the state saves it too).

/// The right-hand side `dx/dt = f(t, x)`.
pub trait OdeSystem {
    /// Writes `f(t, x)` into `dx`; false if it cannot be evaluated there (the step is then
    /// retried shorter, and the integration fails with [`OdeStatus::NumericalError`] if the
    /// step cannot shrink further).
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> bool;
}

impl<F: FnMut(f64, &[f64], &mut [f64]) -> bool> OdeSystem for F {
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> bool {
        self(t, x, dx)
    }
}

/// Outcome of [`DormandPrince::integrate`] (as the optimisation kernels' `Status`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OdeStatus {
    #[default]
    Unsolved,
    /// `x` is the solution at `t1`, each step's local error within the tolerances.
    Solved,
    /// `max_steps` steps (accepted and rejected) did not reach `t1`; `x` is at `info().t`.
    MaxSteps,
    /// The step fell below `min_step` with the error still too large; `x` is at `info().t`.
    StepTooSmall,
    /// The derivative could not be evaluated, or was not finite, at any step down to
    /// `min_step`; `x` is at `info().t`.
    NumericalError,
    /// Lengths, tolerances or interval are invalid; nothing was integrated.
    InvalidInput,
}

impl OdeStatus {
    pub fn is_solved(self) -> bool {
        self == OdeStatus::Solved
    }
}

/// Tolerances and limits. The error of a step is `max_i |e_i| / (atol + rtol max(|x_i|,
/// |x_i'|))` (the largest component's, so each state is held to its own tolerance); a step
/// is accepted when it is at most 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdeSettings {
    pub rtol: f64,
    pub atol: f64,
    /// Most steps (accepted and rejected) in one call.
    pub max_steps: u32,
    /// Smallest step (s) before [`OdeStatus::StepTooSmall`].
    pub min_step: f64,
    /// Largest step (s).
    pub max_step: f64,
}

impl Default for OdeSettings {
    fn default() -> Self {
        OdeSettings {
            rtol: 1e-9,
            atol: 1e-9,
            max_steps: 100_000,
            min_step: 1e-14,
            max_step: f64::INFINITY,
        }
    }
}

impl OdeSettings {
    pub fn validate(&self) -> Result<(), &'static str> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !(self.rtol >= 0.0 && self.atol >= 0.0 && (pos(self.rtol) || pos(self.atol))) {
            return Err("ode: rtol and atol non-negative, one of them positive");
        }
        if !(self.rtol.is_finite() && self.atol.is_finite()) {
            return Err("ode: tolerances finite");
        }
        if !(pos(self.min_step) && self.max_step > self.min_step && self.max_steps > 0) {
            return Err("ode: 0 < min_step < max_step, max_steps > 0");
        }
        Ok(())
    }
}

/// Counts of the last call.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OdeInfo {
    pub status: OdeStatus,
    /// Accepted and rejected steps.
    pub steps: u32,
    pub rejected: u32,
    /// Derivative evaluations.
    pub evaluations: u32,
    /// The time `x` is at.
    pub t: f64,
}

// Dormand & Prince (1980), Table 2 (Hairer et al. 1993, Table II.5.2).
const C: [f64; 6] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A2: [f64; 1] = [1.0 / 5.0];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
/// The fifth-order weights (row 7 of A: FSAL).
const A7: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// Fifth- minus fourth-order weights, stages 1..7.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Step-size control (Hairer et al. 1993, II.4, eq. 4.13): safety factor, bounds on the
/// ratio of successive steps.
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// Where a call's first stage `f(t0, x)` comes from.
#[derive(Clone, Copy)]
enum First<'a> {
    Evaluate,
    /// The caller's.
    Given(&'a [f64]),
    /// The last call's last stage (first same as last).
    Kept,
}

/// The integrator and its preallocated stages, sized for `n` states.
#[derive(Clone, Debug)]
pub struct DormandPrince {
    settings: OdeSettings,
    /// Stages k1..k7.
    k: [Vec<f64>; 7],
    /// Stage argument, then the new state.
    y: Vec<f64>,
    y1: Vec<f64>,
    next_step: f64,
    info: OdeInfo,
}

impl DormandPrince {
    pub fn new(n: usize, settings: OdeSettings) -> Result<DormandPrince, &'static str> {
        settings.validate()?;
        Ok(DormandPrince {
            settings,
            k: std::array::from_fn(|_| vec![0.0; n]),
            y: vec![0.0; n],
            y1: vec![0.0; n],
            next_step: 0.0,
            info: OdeInfo::default(),
        })
    }

    pub fn settings(&self) -> &OdeSettings {
        &self.settings
    }

    pub fn info(&self) -> OdeInfo {
        self.info
    }

    /// The step the next call starts with (s); 0: chosen by Hairer's rule (one evaluation).
    pub fn next_step(&self) -> f64 {
        self.next_step
    }

    /// Sets the step hint (restoring a saved state); 0 or less forgets it.
    pub fn set_next_step(&mut self, h: f64) {
        self.next_step = if h.is_finite() && h > 0.0 { h } else { 0.0 };
    }

    /// Advances `x` from `t0` to exactly `t1 > t0` under `sys`.
    pub fn integrate(
        &mut self,
        sys: &mut impl OdeSystem,
        t0: f64,
        t1: f64,
        x: &mut [f64],
    ) -> OdeStatus {
        self.run(sys, t0, t1, x, First::Evaluate)
    }

    /// As [`DormandPrince::integrate`], with `f0 = f(t0, x)` given: for a caller that has just
    /// evaluated it at this state under the same system (the FMU's evaluation of the instant
    /// before its step). Bit-identical to `integrate` when `f0` is that derivative; wrong
    /// otherwise, which is the caller's to rule out.
    pub fn integrate_from(
        &mut self,
        sys: &mut impl OdeSystem,
        t0: f64,
        t1: f64,
        x: &mut [f64],
        f0: &[f64],
    ) -> OdeStatus {
        self.run(sys, t0, t1, x, First::Given(f0))
    }

    /// As [`DormandPrince::integrate`], but the first derivative `f(t0, x)` is not evaluated
    /// again when the last call ended solved at `t0` with the same `x` (bit for bit): the
    /// last stage of that call's last step is `f` there (first same as last), so one
    /// evaluation per call is saved. Only for a caller who knows the system did not change at
    /// `t0`, e.g. the inputs held over the next communication step are those of the last;
    /// where they did change in a way the caller can patch (the muscle-driven leg: only the
    /// activation rates depend on the excitations), it patches
    /// [`DormandPrince::last_derivative_mut`] first. Otherwise (another state, another time,
    /// a failed last call) it is `integrate`. The result is bit-identical to `integrate`'s
    /// under an unchanged system (tests/solver/solver_ode.rs).
    pub fn integrate_continuing(
        &mut self,
        sys: &mut impl OdeSystem,
        t0: f64,
        t1: f64,
        x: &mut [f64],
    ) -> OdeStatus {
        let first = if self.continues_at(t0, x) {
            First::Kept
        } else {
            First::Evaluate
        };
        self.run(sys, t0, t1, x, first)
    }

    /// One call: its inputs checked, its first stage as `first` says, the steps to `t1`.
    fn run(
        &mut self,
        sys: &mut impl OdeSystem,
        t0: f64,
        t1: f64,
        x: &mut [f64],
        first: First,
    ) -> OdeStatus {
        self.info = OdeInfo {
            t: t0,
            ..OdeInfo::default()
        };
        let sized = match first {
            First::Given(f0) => f0.len() == x.len(),
            _ => true,
        };
        let status =
            if !(sized && x.len() == self.y.len() && t0.is_finite() && t1.is_finite() && t1 > t0) {
                OdeStatus::InvalidInput
            } else {
                let ready = match first {
                    First::Evaluate => self.eval(sys, t0, x, 0),
                    First::Given(f0) => {
                        self.k[0].copy_from_slice(f0);
                        true
                    }
                    First::Kept => true,
                };
                if ready {
                    self.steps(sys, t0, t1, x)
                } else {
                    OdeStatus::NumericalError
                }
            };
        self.info.status = status;
        status
    }

    /// Whether the last call ended solved at `t0` with the state `x`, so its last stage is
    /// `f(t0, x)`.
    fn continues_at(&self, t0: f64, x: &[f64]) -> bool {
        self.info.status == OdeStatus::Solved
            && self.info.t.to_bits() == t0.to_bits()
            && x.len() == self.y1.len()
            && x.iter()
                .zip(&self.y1)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }

    /// `f` at the end of the last solved call (its step's last stage), which
    /// [`DormandPrince::integrate_continuing`] starts from: for a caller to patch where the
    /// system changed at the communication point in a way it knows (components it can
    /// recompute alone). Meaningless after a call that did not end solved.
    pub fn last_derivative_mut(&mut self) -> &mut [f64] {
        &mut self.k[0]
    }

    /// The stepping loop from `t0` (with `k[0] = f(t0, x)`) to `t1`.
    fn steps(&mut self, sys: &mut impl OdeSystem, t0: f64, t1: f64, x: &mut [f64]) -> OdeStatus {
        let s = self.settings;
        let mut t = t0;
        let mut h = if self.next_step > 0.0 {
            self.next_step
        } else {
            match self.initial_step(sys, t0, t1, x) {
                Some(h) => h,
                None => return OdeStatus::NumericalError,
            }
        };
        let mut rejected_last = false;
        loop {
            if self.info.steps >= s.max_steps {
                return OdeStatus::MaxSteps;
            }
            h = h.clamp(s.min_step, s.max_step);
            // The last step ends exactly at t1; one a little short of it is stretched to
            // it rather than leaving a sliver (Hairer's 1.01 rule).
            let last = t + 1.01 * h >= t1;
            let hs = if last { t1 - t } else { h };
            self.info.steps += 1;
            // The last stage exactly at t1 (t + (t1 - t) may round off it), so it is the
            // f(t1, x) a next call starting at t1 would evaluate.
            let err = self.trial(sys, t, hs, if last { t1 } else { t + hs }, x);
            if err <= 1.0 {
                let fac = if err == 0.0 {
                    FAC_MAX
                } else {
                    (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX)
                };
                let fac = if rejected_last { fac.min(1.0) } else { fac };
                x.copy_from_slice(&self.y1);
                self.k.swap(0, 6);
                rejected_last = false;
                if last {
                    t = t1;
                    // Carry the step the controller wanted, not the one cut to t1.
                    self.next_step = if hs < h { h } else { hs * fac };
                    self.info.t = t;
                    return OdeStatus::Solved;
                }
                t += hs;
                self.info.t = t;
                h = hs * fac;
            } else {
                self.info.rejected += 1;
                rejected_last = true;
                if hs <= s.min_step {
                    return if err.is_finite() {
                        OdeStatus::StepTooSmall
                    } else {
                        OdeStatus::NumericalError
                    };
                }
                let fac = if err.is_finite() {
                    (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, 1.0)
                } else {
                    FAC_MIN
                };
                h = (hs * fac).max(s.min_step);
            }
        }
    }

    fn eval(&mut self, sys: &mut impl OdeSystem, t: f64, arg: &[f64], stage: usize) -> bool {
        self.info.evaluations += 1;
        sys.derivative(t, arg, &mut self.k[stage]) && self.k[stage].iter().all(|v| v.is_finite())
    }

    /// `y = x + h Σ_j a_j k_j`.
    fn stage_argument(&mut self, x: &[f64], h: f64, a: &[f64]) {
        for (i, (y, xi)) in self.y.iter_mut().zip(x).enumerate() {
            let mut s = 0.0;
            for (j, aj) in a.iter().enumerate() {
                s += aj * self.k[j][i];
            }
            *y = xi + h * s;
        }
    }

    /// One trial step of size `h` from `(t, x)` with `k[0]` known: the fifth-order solution
    /// into `y1`, `k[6] = f(t_end, y1)` (`t_end` = `t + h`, exactly the interval's end on
    /// the last step), and the scaled error norm (infinite if a stage failed).
    fn trial(&mut self, sys: &mut impl OdeSystem, t: f64, h: f64, t_end: f64, x: &[f64]) -> f64 {
        let rows: [&[f64]; 5] = [&A2, &A3, &A4, &A5, &A6];
        for (st, a) in rows.iter().enumerate() {
            self.stage_argument(x, h, a);
            let y = std::mem::take(&mut self.y);
            let ok = self.eval(sys, t + C[st] * h, &y, st + 1);
            self.y = y;
            if !ok {
                return f64::INFINITY;
            }
        }
        self.stage_argument(x, h, &A7);
        std::mem::swap(&mut self.y, &mut self.y1);
        let y1 = std::mem::take(&mut self.y1);
        let ok = self.eval(sys, t_end, &y1, 6);
        self.y1 = y1;
        if !ok {
            return f64::INFINITY;
        }
        let s = self.settings;
        let mut err: f64 = 0.0;
        for (i, (x0, x1)) in x.iter().zip(&self.y1).enumerate() {
            let mut e = 0.0;
            for (j, ej) in E.iter().enumerate() {
                e += ej * self.k[j][i];
            }
            let sc = s.atol + s.rtol * x0.abs().max(x1.abs());
            let r = (h * e).abs() / sc;
            // NaN-explicit: a NaN error is a failed step.
            err = if r.is_nan() {
                f64::INFINITY
            } else {
                err.max(r)
            };
        }
        err
    }

    /// Hairer et al. (1993, II.4, p. 169) initial step from `f(t0, x)` in `k[0]` and one
    /// explicit Euler step; None if the derivative fails there.
    fn initial_step(
        &mut self,
        sys: &mut impl OdeSystem,
        t0: f64,
        t1: f64,
        x: &[f64],
    ) -> Option<f64> {
        let s = self.settings;
        let n = x.len().max(1) as f64;
        let sc = |v: f64| s.atol + s.rtol * v.abs();
        let rms =
            |f: &dyn Fn(usize) -> f64| ((0..x.len()).map(|i| f(i) * f(i)).sum::<f64>() / n).sqrt();
        let d0 = rms(&|i| x[i] / sc(x[i]));
        let d1 = rms(&|i| self.k[0][i] / sc(x[i]));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(t1 - t0);
        for (y, (xi, k)) in self.y.iter_mut().zip(x.iter().zip(&self.k[0])) {
            *y = xi + h0 * k;
        }
        let y = std::mem::take(&mut self.y);
        let ok = self.eval(sys, t0 + h0, &y, 1);
        self.y = y;
        if !ok {
            return None;
        }
        let d2 = rms(&|i| (self.k[1][i] - self.k[0][i]) / sc(x[i])) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(0.2)
        };
        Some((100.0 * h0).min(h1))
    }
}
