//! Least squares in three variables inside a box: minimise `|b − C x|²` over `lo ≤ x ≤ hi`,
//! C with three columns of any length. The minimal-joint-torque foot force (`foot_load` 2:
//! the pedal-force study's Chapter 3 criterion) is this problem in the two tangential
//! fractions of the foot force and the seat's share.
//!
//! Exact and allocation-free: a convex quadratic's minimum over a box is the unconstrained
//! minimum over one of its 27 faces (each variable free, at its lower or at its upper bound)
//! that lies in the box; every face is tried and the best feasible one kept. Clarabel is the
//! reference it is tested against (tests/solver/solver_box_lsq.rs).
use nalgebra::{Matrix3, Vector3};

/// The minimiser of `|b − C x|²` over `lo ≤ x ≤ hi` (`columns[k]` is C's column k, each as
/// long as `b`). A direction the residual does not see (a zero column) stays at the value in
/// the box nearest zero; bounds with `lo > hi` are read as `lo = hi = lo`.
pub fn box_least_squares(columns: [&[f64]; 3], b: &[f64], lo: [f64; 3], hi: [f64; 3]) -> [f64; 3] {
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, c)| a * c).sum::<f64>();
    let mut h = Matrix3::zeros();
    let mut g = Vector3::zeros();
    for i in 0..3 {
        g[i] = dot(columns[i], b);
        for j in 0..3 {
            h[(i, j)] = dot(columns[i], columns[j]);
        }
    }
    // A relative 1e-12 of ridge: a direction the residual does not see stays at zero (not at
    // whichever bound a face tried first), and every face's system is regular.
    let ridge = 1e-12 * h.diagonal().amax().max(f64::MIN_POSITIVE);
    for k in 0..3 {
        h[(k, k)] += ridge;
    }
    let hi = [hi[0].max(lo[0]), hi[1].max(lo[1]), hi[2].max(lo[2])];
    // |b − Cx|² − |b|² = xᵀHx − 2gᵀx: compared between faces without forming the residual.
    let objective = |x: &Vector3<f64>| x.dot(&(h * x)) - 2.0 * g.dot(x);
    let clamp = |v: f64, k: usize| v.clamp(lo[k], hi[k]);
    let mut best = Vector3::new(clamp(0.0, 0), clamp(0.0, 1), clamp(0.0, 2));
    let mut best_value = objective(&best);
    for face in 0..27usize {
        // State of variable k: 0 free, 1 at its lower bound, 2 at its upper bound.
        let state = [face % 3, (face / 3) % 3, face / 9];
        let mut m = Matrix3::identity();
        let mut rhs = Vector3::zeros();
        for k in 0..3 {
            match state[k] {
                1 => rhs[k] = lo[k],
                2 => rhs[k] = hi[k],
                _ => {}
            }
        }
        for k in 0..3 {
            if state[k] == 0 {
                // Stationary in x_k with the fixed ones at their bounds.
                for j in 0..3 {
                    m[(k, j)] = if state[j] == 0 { h[(k, j)] } else { 0.0 };
                }
                rhs[k] = g[k]
                    - (0..3)
                        .filter(|&j| state[j] != 0)
                        .map(|j| h[(k, j)] * rhs[j])
                        .sum::<f64>();
            }
        }
        let Some(x) = m.lu().solve(&rhs) else {
            continue;
        };
        let inside = (0..3).all(|k| {
            let tol = 1e-12 * (1.0 + lo[k].abs().max(hi[k].abs()));
            x[k] >= lo[k] - tol && x[k] <= hi[k] + tol
        });
        if !inside {
            continue;
        }
        let x = Vector3::new(clamp(x[0], 0), clamp(x[1], 1), clamp(x[2], 2));
        let value = objective(&x);
        if value < best_value {
            best_value = value;
            best = x;
        }
    }
    [best[0], best[1], best[2]]
}
