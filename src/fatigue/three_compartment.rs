//! Three-compartment controller model with rest recovery (3CC-r): Xia & Frey-Law (2008),
//! J Biomech 41:3046; rest multiplier from Looft, Herkert & Frey-Law (2018), J Biomech 77:16.
//!
//! Motor-unit fractions active MA, fatigued MF and resting MR (MA + MF + MR = 1):
//!   dMA/dt =  C − F MA
//!   dMF/dt =  F MA − R_eff MF
//!   dMR/dt = −C + R_eff MF
//! with R_eff = r R at rest (target load TL = 0) and R otherwise, and the controller
//!   C = L_D min(TL − MA, MR)  if MA < TL (recruit, limited by what rests)
//!   C = L_R (TL − MA)         if MA ≥ TL (relax)
//! C is continuous (the branches agree on their borders), so the right-hand side is
//! Lipschitz and RK4 with a fixed 1 ms sub-step converges.

pub use super::groups::ThreeCompartmentParams;

/// Compartments of one muscle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compartments {
    pub active: f64,
    pub fatigued: f64,
    pub resting: f64,
}

impl Compartments {
    pub const REST: Compartments = Compartments {
        active: 0.0,
        fatigued: 0.0,
        resting: 1.0,
    };

    /// Remaining capacity 1 − MF: the fraction of the fresh maximum that can still be exerted.
    pub fn capacity(&self) -> f64 {
        1.0 - self.fatigued
    }
}

// Free functions, not methods: the parameters are the facts crate's type (`myofmu-facts`; its
// defaults are the FMU's start values), and the orphan rule keeps inherent methods there.

/// Time derivatives (dMA, dMF) at target load `tl`; dMR = −dMA − dMF.
fn rates(p: &ThreeCompartmentParams, ma: f64, mf: f64, tl: f64, rest: bool) -> (f64, f64) {
    let mr = 1.0 - ma - mf;
    let c = if ma < tl {
        p.gain_develop * (tl - ma).min(mr)
    } else {
        p.gain_relax * (tl - ma)
    };
    let r = if rest {
        p.rest_multiplier * p.recovery_rate
    } else {
        p.recovery_rate
    };
    let fa = p.fatigue_rate * ma;
    (c - fa, fa - r * mf)
}

/// One classical RK4 step of length `h` at constant target load. Only MA and MF are
/// integrated; MR = 1 − MA − MF, so the sum is 1 to rounding by construction. The result
/// is kept inside the simplex (MA, MF, MR ≥ 0), which the exact flow never leaves.
pub fn rk4(
    p: &ThreeCompartmentParams,
    x: Compartments,
    tl: f64,
    rest: bool,
    h: f64,
) -> Compartments {
    let (a0, f0) = (x.active, x.fatigued);
    let (ka1, kf1) = rates(p, a0, f0, tl, rest);
    let (ka2, kf2) = rates(p, a0 + 0.5 * h * ka1, f0 + 0.5 * h * kf1, tl, rest);
    let (ka3, kf3) = rates(p, a0 + 0.5 * h * ka2, f0 + 0.5 * h * kf2, tl, rest);
    let (ka4, kf4) = rates(p, a0 + h * ka3, f0 + h * kf3, tl, rest);
    let mut ma = a0 + h / 6.0 * (ka1 + 2.0 * ka2 + 2.0 * ka3 + ka4);
    let mut mf = f0 + h / 6.0 * (kf1 + 2.0 * kf2 + 2.0 * kf3 + kf4);
    mf = mf.clamp(0.0, 1.0);
    ma = ma.clamp(0.0, 1.0 - mf);
    Compartments {
        active: ma,
        fatigued: mf,
        resting: 1.0 - ma - mf,
    }
}
