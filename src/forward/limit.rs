//! The coordinate-limit force of the forward simulation: OpenSim's `CoordinateLimitForce` law
//! (opensim-core, Simulation/Model/CoordinateLimitForce.cpp, Seth 2011), one for every free
//! leg coordinate at the model's range, off unless asked for (OpenSim's gait models define
//! none: a joint at its range limit feels nothing).
//!
//! Beyond the upper limit `q_up` the stiffness rises from 0 to `k` over `transition` as
//! Simbody's `Function::Step` (the quintic `10x³ − 15x⁴ + 6x⁵`), and so below the lower limit;
//! the force is `−k_up(q)(q − q_up) + k_low(q)(q_low − q) − c (k_up/k + k_low/k) qd`. In SI
//! units here (N m/rad, N m s/rad, rad for a rotational coordinate); OpenSim's file gives them
//! per degree (`upper_stiffness` 20 N m/deg is 1146 N m/rad).

use serde::{Deserialize, Serialize};

/// The law's parameters, the same for every leg coordinate and both limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitForce {
    /// Stiffness beyond the transition (N m/rad or N/m); 0: no limit force.
    pub stiffness: f64,
    /// Damping inside the limits' transition zones (N m s/rad or N s/m).
    pub damping: f64,
    /// Width of the stiffness's smooth rise beyond each limit (rad or m); positive.
    pub transition: f64,
}

impl Default for LimitForce {
    /// Off; when switched on, damping 0.1 N m s/deg and a 2 degree transition as OpenSim's
    /// example models use.
    fn default() -> Self {
        LimitForce {
            stiffness: 0.0,
            damping: myofmu_facts::LIMIT_DAMPING,
            transition: myofmu_facts::LIMIT_TRANSITION,
        }
    }
}

/// Simbody's `Function::Step(y0, y1, x0, x1)`: `y0` before `x0`, `y1` after `x1`, the quintic
/// step between.
fn step(y0: f64, y1: f64, x0: f64, x1: f64, x: f64) -> f64 {
    if x <= x0 {
        return y0;
    }
    if x >= x1 {
        return y1;
    }
    let u = (x - x0) / (x1 - x0);
    y0 + (y1 - y0) * u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
}

impl LimitForce {
    pub fn is_on(&self) -> bool {
        self.stiffness > 0.0
    }

    /// The generalized force at a coordinate of range `[lo, hi]` at `q`, `qd`.
    pub fn force(&self, lo: f64, hi: f64, q: f64, qd: f64) -> f64 {
        if !self.is_on() {
            return 0.0;
        }
        let (k, w) = (self.stiffness, self.transition);
        let k_up = step(0.0, k, hi, hi + w, q);
        let k_low = step(k, 0.0, lo - w, lo, q);
        let f_up = -k_up * (q - hi);
        let f_low = k_low * (lo - q);
        let f_damp = -self.damping * (k_up / k + k_low / k) * qd;
        f_up + f_low + f_damp
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_inside_the_range_full_stiffness_beyond_the_transition() {
        let l = LimitForce {
            stiffness: 100.0,
            damping: 2.0,
            transition: 0.1,
        };
        assert_eq!(l.force(-1.0, 1.0, 0.5, 3.0), 0.0);
        // Past the transition: the full spring and damper.
        let f = l.force(-1.0, 1.0, 1.3, 0.5);
        assert!((f - (-100.0 * 0.3 - 2.0 * 0.5)).abs() < 1e-12, "{f}");
        let f = l.force(-1.0, 1.0, -1.2, -0.5);
        assert!((f - (100.0 * 0.2 + 2.0 * 0.5)).abs() < 1e-12, "{f}");
        // Halfway into the transition the step is at one half.
        let f = l.force(-1.0, 1.0, 1.05, 0.0);
        assert!((f - (-50.0 * 0.05)).abs() < 1e-12, "{f}");
        // Off: nothing anywhere.
        assert_eq!(LimitForce::default().force(-1.0, 1.0, 3.0, 1.0), 0.0);
    }
}
