//! The min-max level of criterion 4, exactly and allocation-free:
//!
//! ```text
//!   t* = min t   subject to   A x = b,   l ≤ x ≤ u,   |x_i| ≤ t s_i
//! ```
//!
//! Why not one LP: the `|x_i| ≤ t s_i` rows (one or two per variable) would exceed the
//! bounded dual simplex's few rows. For a fixed level `t` the caps are bounds, so the problem
//! is a feasibility question over the box `B(t) = [max(l, −s t), min(u, s t)]` with only the
//! `m` equality rows; `t*` is the smallest `t` at which it is feasible.
//!
//! Method (a Newton iteration on the infeasibility, in the spirit of Dinkelbach 1967): at
//! level `t_k` the elastic LP `φ(t_k) = min ‖A x − b‖₁` over `B(t_k)` is solved by the warm
//! dual simplex ([`super::simplex`]). Its row multipliers `z` (|z| ≤ 1) give, by weak
//! duality, a lower bound of the infeasibility at every level,
//! `φ(t) ≥ ψ_z(t) = zᵀb − Σ_j max_{x_j ∈ B_j(t)} (a_jᵀz) x_j`, exact at `t_k`. `ψ_z` is
//! convex, nonincreasing and piecewise linear (a kink where a cap meets a bound), so its root
//! is found in one sorted sweep; it is never beyond `t*`. The levels rise monotonically to
//! `t*` and stop once the box is feasible; each basis is a vertex of the next LP's dual, so
//! a few warm pivots per level suffice (3-5 levels a step on the gait trial).
//!
//! A disk pair (the pad's tangential fractions, [`super::Disk`]; not capped) enters the
//! elastic LP as the convex hull of generators on its circle, one more row `Σ β_k + σ = 1`,
//! by column generation ([`super::generators`]) at every level until no generator prices
//! above `1e-12` of the right-hand side's scale: that bounds `φ`'s error by the same, and
//! `ψ_z` takes the disk's exact support function `r |A_pairᵀz|`, so the levels still never
//! pass `t*`. This needs `m + 1 ≤ MAX_ROWS` rows.
//!
//! The level alone does not fix `x` (the LP has many minimisers); [`MinMax::level`] returns
//! `t*` and writes the box `B(t*)` for the caller's tie-break (the static optimisation then
//! takes the least-squares point in it with its own dual kernel).

// Loops index the bounds, scales and columns of one variable at once; ranges read clearer.
#![allow(clippy::needless_range_loop)]

use super::dual::{Disk, Problem};
use super::generators::{self, SLOTS};
use super::settings::{SolveInfo, Status};
use super::simplex::{Basis, DualSimplex, Lp, SimplexSettings, MAX_ROWS};

/// Most level (Newton) iterations before giving up.
const MAX_LEVELS: u32 = 60;

/// Column generation stops when no generator of the disk prices above this, relative to
/// `1 + ‖b‖₁`: `φ` is then exact to the same.
const CG_TOL: f64 = 1e-12;

/// What [`MinMax::level`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MinMaxInfo {
    pub status: Status,
    /// `t*` (NaN unless solved).
    pub level: f64,
    /// Levels tried (LPs solved).
    pub levels: u32,
    /// Simplex pivots over all levels.
    pub pivots: u32,
}

/// What one solve leaves to warm-start the next (part of a caller's saved state: it decides
/// the pivots and the first level): the simplex basis, and the last certificate `z`, whose
/// `ψ_z` on the next step's data already bounds that step's level from below.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MinMaxWarm {
    pub basis: Basis,
    pub z: [f64; MAX_ROWS],
    pub z_valid: bool,
    /// The disk's generator angles (rad), which the basis refers to.
    pub angles: [f64; SLOTS],
}

impl MinMaxWarm {
    /// `*self = other.clone()` without allocating.
    pub fn copy_from(&mut self, other: &MinMaxWarm) {
        self.basis.copy_from(&other.basis);
        self.z = other.z;
        self.z_valid = other.z_valid;
        self.angles = other.angles;
    }

    /// Whether one read from elsewhere fits a solver like `like`'s and is finite.
    pub fn fits(&self, like: &MinMaxWarm) -> bool {
        self.basis.fits(&like.basis)
            && self.z.iter().all(|v| v.is_finite())
            && self.angles.iter().all(|v| v.is_finite())
    }
}

/// Scratch of the min-max level, sized once; keeps its warm start for the next step.
#[derive(Clone, Debug)]
pub struct MinMax {
    simplex: DualSimplex,
    warm: MinMaxWarm,
    settings: SimplexSettings,
    n_max: usize,
    /// The elastic LP: structural columns then `+e_k`, `−e_k` per row, then (with a disk)
    /// its generators and the convexity row's slack.
    a: Vec<f64>,
    b: [f64; MAX_ROWS],
    c: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// (level, slope lost there) of the kinks of `ψ_z` above the current level.
    kinks: Vec<(f64, f64)>,
}

impl MinMax {
    /// Room for `n_max` variables and `m ≤ MAX_ROWS` rows.
    pub fn new(n_max: usize, m: usize) -> MinMax {
        assert!(m <= MAX_ROWS, "at most {MAX_ROWS} rows");
        let nt = n_max + 2 * m + SLOTS + 1;
        MinMax {
            simplex: DualSimplex::new(nt),
            warm: MinMaxWarm {
                basis: Basis::new(nt),
                z: [0.0; MAX_ROWS],
                z_valid: false,
                angles: generators::initial_angles(),
            },
            settings: SimplexSettings::default(),
            n_max,
            a: vec![0.0; nt * MAX_ROWS],
            b: [0.0; MAX_ROWS],
            c: vec![0.0; nt],
            lower: vec![0.0; nt],
            upper: vec![0.0; nt],
            kinks: Vec::with_capacity(n_max),
        }
    }

    /// The warm start (part of a caller's saved state).
    pub fn warm(&self) -> &MinMaxWarm {
        &self.warm
    }

    pub fn set_warm(&mut self, warm: &MinMaxWarm) {
        self.warm.copy_from(warm);
    }

    /// Forgets the warm start.
    pub fn reset(&mut self) {
        self.warm.basis.invalidate();
        self.warm.z_valid = false;
        self.warm.angles = generators::initial_angles();
    }

    /// `t*` of `prob` with the scales `s` (`∞`: no cap; 0: `x_i = 0`), and the box `B(t*)`
    /// into `lo`, `hi`. Every variable needs a finite bound or a finite scale on each side.
    /// Infeasible when no level makes the box feasible. Allocates nothing.
    pub fn level(
        &mut self,
        s: &[f64],
        prob: &Problem,
        lo: &mut [f64],
        hi: &mut [f64],
    ) -> MinMaxInfo {
        let mut info = MinMaxInfo {
            level: f64::NAN,
            ..Default::default()
        };
        let (m, n) = (prob.m, prob.n);
        if prob.validate().is_err()
            || m > MAX_ROWS
            || n > self.n_max
            || s.len() != n
            || lo.len() != n
            || hi.len() != n
            || s.iter().any(|v| v.is_nan() || *v < 0.0)
        {
            info.status = Status::InvalidInput;
            return info;
        }
        let Some(mut t) = lowest_level(prob, s) else {
            info.status = Status::Infeasible;
            return info;
        };
        let disk = prob.disk;
        // With a disk: one more row, its convexity Σ β + σ = 1.
        let m1 = m + usize::from(disk.is_some());
        if m1 > MAX_ROWS {
            info.status = Status::InvalidInput;
            return info;
        }
        let ne = n + 2 * m;
        let shape = Elastic {
            m1,
            ne,
            // Generators from column `gen` on, then the convexity row's slack.
            gen: ne,
            nt: if disk.is_some() { ne + SLOTS + 1 } else { ne },
            bscale: 1.0 + prob.b.iter().map(|v| v.abs()).sum::<f64>(),
        };
        let bscale = shape.bscale;
        self.elastic_lp(prob, shape);
        // The last step's certificate bounds this step's level from below too (any z does:
        // ψ_z(t) > 0 means no point of B(t) meets the rows); from there the levels usually
        // need one LP or two.
        if self.warm.z_valid {
            let z = self.warm.z;
            if let Some(t1) = self.root(&z[..m], s, prob, t) {
                t = t.max(t1);
            }
        }
        let mut same = 0;
        loop {
            if info.levels >= MAX_LEVELS {
                info.status = Status::MaxIterations;
                return info;
            }
            info.levels += 1;
            if !self.box_at_level(s, prob, t, shape) {
                info.status = Status::InvalidInput;
                return info;
            }
            let r = self.solve_elastic(prob, shape, &mut same, &mut info);
            if !r.status.is_solved() {
                info.status = r.status;
                return info;
            }
            let x = &self.simplex.x;
            let phi: f64 = x[n..shape.ne].iter().sum();
            // Levels rise to t* from below, so stopping at a residual tolerance would report
            // a level below t* (by φ over ψ's slope); go on while the levels still rise.
            let done = phi <= 1e-14 * bscale;
            let next = if done {
                None
            } else {
                let mut z = [0.0; MAX_ROWS];
                // z = −y (y the maximisation multipliers): ψ_z(t) = φ(t).
                for (zk, yk) in z[..m].iter_mut().zip(self.simplex.duals(m1)) {
                    *zk = -yk;
                }
                self.warm.z = z;
                self.warm.z_valid = true;
                self.root(&z[..m], s, prob, t)
            };
            let stalled = next.is_some_and(|v| v <= t * (1.0 + 1e-15));
            if done || (stalled && phi <= self.settings.tol_primal * bscale) {
                info.status = Status::Solved;
                info.level = t;
                for i in 0..n {
                    (lo[i], hi[i]) = if Disk::holds_var(disk, i) {
                        (prob.lower[i], prob.upper[i])
                    } else {
                        (self.lower[i], self.upper[i])
                    };
                }
                return info;
            }
            let Some(next) = next else {
                info.status = Status::Infeasible;
                return info;
            };
            if stalled {
                // No progress while still infeasible beyond the tolerance.
                info.status = Status::NumericalError;
                return info;
            }
            t = next;
        }
    }

    /// The parts of the elastic LP that do not move with the level: the columns of the
    /// variables (zero for the disk pair, which lives in its generators), the elastic pairs
    /// ±e_k at cost −1, the rows' right side and, with a disk, its generators and the
    /// convexity row.
    #[inline(always)]
    fn elastic_lp(&mut self, prob: &Problem, e: Elastic) {
        let (m, n) = (prob.m, prob.n);
        let disk = prob.disk;
        let (m1, ne, gen, nt) = (e.m1, e.ne, e.gen, e.nt);
        for j in 0..n {
            let col = &mut self.a[j * m1..(j + 1) * m1];
            col.iter_mut().for_each(|v| *v = 0.0);
            if !Disk::holds_var(disk, j) {
                col[..m].copy_from_slice(prob.column(j));
            }
        }
        for k in 0..m {
            for (sign, j) in [(1.0, n + 2 * k), (-1.0, n + 2 * k + 1)] {
                let col = &mut self.a[j * m1..(j + 1) * m1];
                col.iter_mut().for_each(|v| *v = 0.0);
                col[k] = sign;
            }
        }
        self.b[..m].copy_from_slice(prob.b);
        self.c[..n].iter_mut().for_each(|v| *v = 0.0);
        self.c[n..ne].iter_mut().for_each(|v| *v = -1.0);
        self.lower[n..ne].iter_mut().for_each(|v| *v = 0.0);
        if let Some(d) = disk {
            self.b[m] = 1.0;
            for k in 0..SLOTS {
                self.generator(d, prob, m1, gen + k, self.warm.angles[k]);
            }
            let col = &mut self.a[(nt - 1) * m1..nt * m1];
            col.iter_mut().for_each(|v| *v = 0.0);
            col[m] = 1.0;
            self.c[gen..nt].iter_mut().for_each(|v| *v = 0.0);
            self.lower[gen..nt].iter_mut().for_each(|v| *v = 0.0);
            self.upper[gen..nt].iter_mut().for_each(|v| *v = 1.0);
        }
    }

    /// The box at level t into the LP's bounds, and the elastic columns' reach: they can
    /// absorb any residual of it. False if a variable's box is not finite.
    #[inline(always)]
    fn box_at_level(&mut self, s: &[f64], prob: &Problem, t: f64, e: Elastic) -> bool {
        let n = prob.n;
        let disk = prob.disk;
        let mut reach = e.bscale;
        for i in 0..n {
            let col = prob.column(i);
            let norm: f64 = col.iter().map(|v| v.abs()).sum();
            if let Some(d) = disk.filter(|_| Disk::holds_var(disk, i)) {
                // The pair lives in its generators.
                self.lower[i] = 0.0;
                self.upper[i] = 0.0;
                reach += norm * d.radius;
                continue;
            }
            let (l, u) = cap(prob.lower[i], prob.upper[i], s[i], t);
            if !(l.is_finite() && u.is_finite()) {
                return false;
            }
            self.lower[i] = l;
            self.upper[i] = u;
            reach += norm * l.abs().max(u.abs());
        }
        self.upper[n..e.ne].iter_mut().for_each(|v| *v = reach);
        true
    }

    /// The elastic LP at the current box, and while a generator of the disk prices above
    /// the tolerance, again with it (column generation). `same`: the leading columns the
    /// simplex already holds.
    #[inline(always)]
    fn solve_elastic(
        &mut self,
        prob: &Problem,
        e: Elastic,
        same: &mut usize,
        info: &mut MinMaxInfo,
    ) -> SolveInfo {
        let disk = prob.disk;
        let (m, m1, gen, nt) = (prob.m, e.m1, e.gen, e.nt);
        let mut rounds = 0;
        loop {
            let lp = Lp {
                m: m1,
                n: nt,
                a: &self.a[..nt * m1],
                b: &self.b[..m1],
                c: &self.c[..nt],
                lower: &self.lower[..nt],
                upper: &self.upper[..nt],
            };
            let mut r =
                self.simplex
                    .solve_same_prefix(&lp, &mut self.warm.basis, &self.settings, *same);
            *same = gen;
            info.pivots += r.iterations;
            if matches!(r.status, Status::MaxIterations | Status::NumericalError) && r.warm_started
            {
                // A warm basis can stall on this degenerate LP; the all-artificial start
                // is the simplex's own fallback.
                self.warm.basis.invalidate();
                r = self.simplex.solve_same_prefix(
                    &lp,
                    &mut self.warm.basis,
                    &self.settings,
                    *same,
                );
                info.pivots += r.iterations;
            }
            let Some(d) = disk.filter(|_| r.status.is_solved()) else {
                break r;
            };
            // Pricing: the generator θ has reduced cost −r (cos θ p + sin θ q) − y_m.
            let y = self.simplex.duals(m1);
            let dot = |j: usize| -> f64 { prob.column(j).iter().zip(y).map(|(a, b)| a * b).sum() };
            let (theta, v) = generators::price(-dot(d.first), -dot(d.first + 1));
            let gain = d.radius * v - y[m];
            rounds += 1;
            if gain <= CG_TOL * e.bscale || rounds > generators::MAX_ROUNDS {
                break r;
            }
            let Some(k) = generators::free_slot(&self.warm.basis, &self.simplex.x, gen) else {
                break r;
            };
            self.warm.angles[k] = theta;
            self.generator(d, prob, m1, gen + k, theta);
        }
    }

    /// Generator `θ` of the disk into column `j`: `r (cos θ a_f + sin θ a_{f+1})`, 1 in the
    /// convexity row.
    fn generator(&mut self, d: Disk, prob: &Problem, m1: usize, j: usize, theta: f64) {
        let (c, s) = (d.radius * theta.cos(), d.radius * theta.sin());
        let (af, ag) = (prob.column(d.first), prob.column(d.first + 1));
        let col = &mut self.a[j * m1..(j + 1) * m1];
        for k in 0..prob.m {
            col[k] = c * af[k] + s * ag[k];
        }
        col[prob.m] = 1.0;
    }

    /// The root of `ψ_z` above `t` (None: `ψ_z` stays positive, no level is feasible).
    fn root(&mut self, z: &[f64], s: &[f64], prob: &Problem, t: f64) -> Option<f64> {
        let mut psi: f64 = z.iter().zip(prob.b).map(|(a, b)| a * b).sum();
        let mut slope = 0.0;
        self.kinks.clear();
        let zdot = |j: usize| -> f64 { prob.column(j).iter().zip(z).map(|(a, b)| a * b).sum() };
        if let Some(d) = prob.disk {
            // The disk's exact support function (never capped: its scale is infinite).
            psi -= d.radius * zdot(d.first).hypot(zdot(d.first + 1));
        }
        for j in 0..prob.n {
            if Disk::holds_var(prob.disk, j) {
                continue;
            }
            let cj = zdot(j);
            let (l, u) = cap(prob.lower[j], prob.upper[j], s[j], t);
            psi -= if cj > 0.0 { cj * u } else { cj * l };
            // The end of the box that c_j pushes against moves with the level until it
            // meets the bound: from there the term is flat.
            let until = if cj > 0.0 {
                prob.upper[j] / s[j]
            } else if cj < 0.0 {
                -prob.lower[j] / s[j]
            } else {
                continue;
            };
            if s[j].is_finite() && until > t {
                let rate = cj.abs() * s[j];
                slope += rate;
                if until.is_finite() {
                    self.kinks.push((until, rate));
                }
            }
        }
        if psi <= 0.0 {
            return Some(t);
        }
        self.kinks.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut at = t;
        for &(k, rate) in &self.kinks {
            if slope > 0.0 && psi - slope * (k - at) <= 0.0 {
                return Some(at + psi / slope);
            }
            psi -= slope * (k - at);
            at = k;
            slope -= rate;
        }
        (slope > 1e-300).then(|| at + psi / slope)
    }
}

/// The elastic LP's shape beside the problem's `m × n`: `m1` rows (one more with a disk,
/// its convexity row), the elastic pairs up to column `ne`, the disk's generators from `gen`
/// and the convexity slack up to `nt`; `bscale` the size of the rows' right side.
#[derive(Clone, Copy)]
struct Elastic {
    m1: usize,
    ne: usize,
    gen: usize,
    nt: usize,
    bscale: f64,
}

/// Lowest level at which every box is non-empty: `l_i ≤ s_i t` and `−s_i t ≤ u_i`. `None`
/// if a variable of scale 0 needs a nonzero value (no level will do).
#[inline(always)]
fn lowest_level(prob: &Problem, s: &[f64]) -> Option<f64> {
    let mut t = 0.0f64;
    for i in 0..prob.n {
        let (l, u, si) = (prob.lower[i], prob.upper[i], s[i]);
        if si.is_finite() {
            let need = (l.max(-u)).max(0.0);
            if need > 0.0 {
                if si == 0.0 {
                    return None;
                }
                t = t.max(need / si);
            }
        }
    }
    Some(t)
}

/// The box of a variable at level `t`: `[max(l, −s t), min(u, s t)]`. At the level where
/// a cap meets the opposite bound (`t = l / s`) rounding can cross the two by an ulp: the
/// box is then that bound alone.
#[inline]
pub fn cap(l: f64, u: f64, s: f64, t: f64) -> (f64, f64) {
    if !s.is_finite() {
        return (l, u);
    }
    let (lo, hi) = (l.max(-s * t), u.min(s * t));
    if lo <= hi {
        (lo, hi)
    } else if hi < u {
        (lo, lo)
    } else {
        (hi, hi)
    }
}
