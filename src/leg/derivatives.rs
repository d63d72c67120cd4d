//! Joint speeds and accelerations estimated from sampled coordinates, for importers that give
//! only q (`derivatives` = 1): the parabola through the current sample and the last two
//! committed ones, so qd has no lag and qdd lags one step.

use serde::{Deserialize, Serialize};

/// Committed samples kept for the estimate.
pub const HISTORY: usize = 2;

/// Where the joint speeds and accelerations come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Derivatives {
    /// 0: the qd and qdd inputs.
    #[default]
    Inputs = 0,
    /// 1: estimated from the q samples ([`History`]).
    Estimated = 1,
}

crate::choices::integer_choices!(Derivatives, "derivatives", "0 (inputs) or 1 (estimated)", {
    0 => Inputs,
    1 => Estimated,
});

/// Committed q samples, newest first: `len` of them at times `t`, rows of `q`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct History {
    pub len: u32,
    pub t: [f64; HISTORY],
    pub q: Vec<f64>,
}

impl History {
    pub fn new(n_coordinates: usize) -> History {
        History {
            len: 0,
            t: [0.0; HISTORY],
            q: vec![0.0; HISTORY * n_coordinates],
        }
    }

    /// Adds the sample (t, q), newest first.
    pub fn commit(&mut self, t: f64, q: &[f64]) {
        let nc = q.len();
        self.t.copy_within(0..HISTORY - 1, 1);
        self.q.copy_within(0..(HISTORY - 1) * nc, nc);
        self.t[0] = t;
        self.q[..nc].copy_from_slice(q);
        self.len = (self.len + 1).min(HISTORY as u32);
    }

    /// qd and qdd at the current sample (t0, q) into `qd`, `qdd`: zero without history, a
    /// difference with one committed sample, the parabola through three with two.
    pub fn estimate(&self, t0: f64, q: &[f64], qd: &mut [f64], qdd: &mut [f64]) {
        let nc = q.len();
        // Only samples strictly before the current one (always so, as a step commits at t
        // and moves on to t + h; checked so that a bad state cannot divide by zero).
        let mut n = 0;
        let mut last = t0;
        for k in 0..(self.len as usize).min(HISTORY) {
            if self.t[k] < last {
                last = self.t[k];
                n += 1;
            } else {
                break;
            }
        }
        let h = &self.q;
        for c in 0..nc {
            (qd[c], qdd[c]) = match n {
                0 => (0.0, 0.0),
                1 => ((q[c] - h[c]) / (t0 - self.t[0]), 0.0),
                _ => {
                    let (h1, h2) = (t0 - self.t[0], self.t[0] - self.t[1]);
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
        }
    }

    /// Whether the counts fit (a decoded state).
    pub fn is_valid(&self, n_coordinates: usize) -> bool {
        self.len as usize <= HISTORY && self.q.len() == HISTORY * n_coordinates
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimate_is_exact_for_a_parabola() {
        let nc = 3;
        let mut h = History::new(nc);
        let f = |t: f64| 0.3 * t * t - 0.2 * t + 0.1;
        // Variable spacing: samples at 0.0, 0.1, 0.25, current at 0.3.
        for t in [0.0, 0.1, 0.25] {
            h.commit(t, &vec![f(t); nc]);
        }
        let (mut qd, mut qdd) = (vec![0.0; nc], vec![0.0; nc]);
        h.estimate(0.3, &vec![f(0.3); nc], &mut qd, &mut qdd);
        for c in 0..nc {
            assert!((qd[c] - (0.6 * 0.3 - 0.2)).abs() < 1e-12, "{}", qd[c]);
            assert!((qdd[c] - 0.6).abs() < 1e-10, "{}", qdd[c]);
        }
    }
}
