//! A bounded-variable dual simplex for the capacity LPs:
//!
//! ```text
//!   maximise cᵀx   subject to   A x = b,   l ≤ x ≤ u      (A: m × n, m ≤ MAX_ROWS, l, u finite)
//! ```
//!
//! Why dual simplex: every variable is boxed, so any basis is dual feasible once each
//! nonbasic variable sits at the bound its reduced cost points to. The method can therefore
//! start from any nonsingular basis (last step's, or the all-artificial one) and only has to
//! repair primal feasibility, which is what changes between time steps (bounds and the
//! right-hand side). With m ≤ 8 the basis inverse is a dense m × m matrix; an iteration is a
//! few hundred flops.
//!
//! Details: one artificial column `e_k` with bounds `[0, 0]` per row gives the cold-start
//! basis and absorbs rank deficiency (an artificial still basic and nonzero at the end is a
//! row that cannot be satisfied: infeasible). Leaving row by dual steepest edge (exact
//! weights, cheap with an explicit inverse); entering column by the bound-flipping ("long
//! step") ratio test, which passes over breakpoints while the dual objective still improves;
//! ties broken by the largest pivot. The inverse is updated by eta steps and refactored on a
//! schedule and before optimality is accepted. A leaving row with no entering candidate is a
//! Farkas certificate: primal infeasible.

// Loops index several parallel arrays at once; ranges read clearer here.
#![allow(clippy::needless_range_loop)]

use super::{SolveInfo, Status};

/// Most equality rows the kernel takes.
pub const MAX_ROWS: usize = 8;

/// Kernel settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimplexSettings {
    pub max_iter: u32,
    /// Primal feasibility tolerance, relative to `1 + |bound|`.
    pub tol_primal: f64,
    /// Dual feasibility tolerance, relative to `1 + ‖c‖∞`.
    pub tol_dual: f64,
    /// Smallest pivot accepted, relative to the largest candidate in the row.
    pub tol_pivot: f64,
    /// Refactor the basis inverse after this many eta updates.
    pub refactor_every: u32,
    /// Start from the basis the same [`Basis`] slot ended with last time.
    pub warm_start: bool,
}

impl Default for SimplexSettings {
    fn default() -> Self {
        SimplexSettings {
            max_iter: 200,
            tol_primal: 1e-9,
            tol_dual: 1e-11,
            tol_pivot: 1e-9,
            refactor_every: 16,
            warm_start: true,
        }
    }
}

/// A basis to warm start from: basic variable per row and the bound each nonbasic variable
/// sits at. One per LP "slot" (each LP a step solves keeps its own).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Basis {
    m: usize,
    n: usize,
    basic: [usize; MAX_ROWS],
    at_upper: Vec<bool>,
    valid: bool,
}

impl Basis {
    /// Room for `n` structural variables (plus the artificials).
    pub fn new(n_max: usize) -> Basis {
        Basis {
            m: 0,
            n: 0,
            basic: [0; MAX_ROWS],
            at_upper: vec![false; n_max + MAX_ROWS],
            valid: false,
        }
    }

    /// `*self = other.clone()` without allocating (same capacity).
    pub fn copy_from(&mut self, other: &Basis) {
        self.m = other.m;
        self.n = other.n;
        self.basic = other.basic;
        self.valid = other.valid;
        if self.at_upper.len() == other.at_upper.len() {
            self.at_upper.copy_from_slice(&other.at_upper);
        } else {
            self.at_upper.clone_from(&other.at_upper);
        }
    }

    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Whether variable `j` is basic in this (valid) basis.
    pub fn is_basic(&self, j: usize) -> bool {
        self.valid && self.basic[..self.m].contains(&j)
    }

    /// Whether a basis read from elsewhere (a decoded FMU state) fits a slot of `like`'s
    /// capacity and names only variables it has.
    pub fn fits(&self, like: &Basis) -> bool {
        self.at_upper.len() == like.at_upper.len()
            && (!self.valid
                || (self.m <= MAX_ROWS
                    && self.n + self.m <= self.at_upper.len()
                    && self.basic[..self.m].iter().all(|&b| b < self.n + self.m)))
    }

    /// Appends the basis as bytes (for FMU states): the warm start decides the pivots, so a
    /// restored run repeats the saved one bit for bit only with the same bases.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.push(self.valid as u8);
        out.extend_from_slice(&(self.m as u32).to_le_bytes());
        out.extend_from_slice(&(self.n as u32).to_le_bytes());
        for b in self.basic {
            out.extend_from_slice(&(b as u32).to_le_bytes());
        }
        out.extend(self.at_upper.iter().map(|&u| u as u8));
    }

    /// Reads what [`Basis::encode`] wrote for a basis of the same capacity, advancing
    /// `bytes`; refuses indices out of range. `self` is unchanged on error.
    pub fn decode(&mut self, bytes: &mut &[u8]) -> Result<(), &'static str> {
        let nt = self.at_upper.len();
        let need = 1 + 4 * (2 + MAX_ROWS) + nt;
        if bytes.len() < need {
            return Err("simplex basis: truncated");
        }
        let u32_at = |k: usize| u32::from_le_bytes(bytes[k..k + 4].try_into().expect("4")) as usize;
        let valid = bytes[0] != 0;
        let (m, n) = (u32_at(1), u32_at(5));
        let mut basic = [0usize; MAX_ROWS];
        for (k, b) in basic.iter_mut().enumerate() {
            *b = u32_at(9 + 4 * k);
        }
        let flags = &bytes[9 + 4 * MAX_ROWS..need];
        if valid && (m > MAX_ROWS || n + m > nt || basic[..m].iter().any(|&b| b >= n + m)) {
            return Err("simplex basis: index out of range");
        }
        self.valid = valid;
        self.m = m;
        self.n = n;
        self.basic = basic;
        for (u, &f) in self.at_upper.iter_mut().zip(flags) {
            *u = f != 0;
        }
        *bytes = &bytes[need..];
        Ok(())
    }
}

/// The kernel's scratch, sized once for `n_max` structural variables.
#[derive(Clone, Debug)]
pub struct DualSimplex {
    n_max: usize,
    /// Rows and leading structural columns of the last solve now in `cols` (see
    /// [`DualSimplex::solve_same_prefix`]).
    last_m: usize,
    cols_ready: usize,
    /// Basis inverse by rows, zero-padded to MAX_ROWS so every dot product is fixed-width.
    binv: [[f64; MAX_ROWS]; MAX_ROWS],
    /// The columns of A (then the artificials), zero-padded.
    cols: Vec<[f64; MAX_ROWS]>,
    xb: [f64; MAX_ROWS],
    y: [f64; MAX_ROWS],
    rho: [f64; MAX_ROWS],
    col: [f64; MAX_ROWS],
    is_basic: Vec<bool>,
    d: Vec<f64>,
    alpha: Vec<f64>,
    cand: Vec<(f64, usize)>,
    /// Solution of the last solve (structural variables first).
    pub x: Vec<f64>,
}

/// Borrowed problem data; `a` column-major (column j at `a[j*m..(j+1)*m]`).
#[derive(Clone, Copy, Debug)]
pub struct Lp<'a> {
    pub m: usize,
    pub n: usize,
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub c: &'a [f64],
    pub lower: &'a [f64],
    pub upper: &'a [f64],
}

impl Lp<'_> {
    /// Shapes, finiteness and bounds; the first `checked` columns of `a` are known finite.
    fn valid(&self, checked: usize) -> bool {
        self.m <= MAX_ROWS
            && self.a.len() == self.m * self.n
            && self.b.len() == self.m
            && self.c.len() == self.n
            && self.lower.len() == self.n
            && self.upper.len() == self.n
            && finite_sum(&self.a[checked.min(self.n) * self.m..]).is_finite()
            && finite_sum(self.b).is_finite()
            && finite_sum(self.c).is_finite()
            && self
                .lower
                .iter()
                .zip(self.upper)
                .all(|(l, u)| l.is_finite() && u.is_finite() && l <= u)
    }
}

impl DualSimplex {
    pub fn new(n_max: usize) -> DualSimplex {
        let nt = n_max + MAX_ROWS;
        DualSimplex {
            n_max,
            last_m: 0,
            cols_ready: 0,
            binv: [[0.0; MAX_ROWS]; MAX_ROWS],
            cols: vec![[0.0; MAX_ROWS]; nt],
            xb: [0.0; MAX_ROWS],
            y: [0.0; MAX_ROWS],
            rho: [0.0; MAX_ROWS],
            col: [0.0; MAX_ROWS],
            is_basic: vec![false; nt],
            d: vec![0.0; nt],
            alpha: vec![0.0; nt],
            cand: Vec::with_capacity(nt),
            x: vec![0.0; nt],
        }
    }

    /// Row multipliers of the last optimal solve, in the maximisation sense: at the optimum
    /// `c_j − yᵀA_j > 0` only for variables at their upper bound, `< 0` only at the lower.
    pub fn duals(&self, m: usize) -> &[f64] {
        &self.y[..m]
    }

    /// Solves `lp`, warm-starting from and updating `basis`. Allocates nothing.
    pub fn solve(&mut self, lp: &Lp, basis: &mut Basis, s: &SimplexSettings) -> SolveInfo {
        self.solve_same_prefix(lp, basis, s, 0)
    }

    /// As [`DualSimplex::solve`], the caller promising that the first `same` columns of
    /// `lp.a` are those of the previous solve (same rows): they are neither copied nor
    /// checked again. A family of LPs that differ in one column (the force polygon's
    /// directions) spends most of a warm solve on that copy otherwise. A promise the kernel
    /// can see is wrong (other rows, more columns than it holds) is ignored.
    pub fn solve_same_prefix(
        &mut self,
        lp: &Lp,
        basis: &mut Basis,
        s: &SimplexSettings,
        same: usize,
    ) -> SolveInfo {
        let mut info = SolveInfo::default();
        let same = if lp.m == self.last_m {
            same.min(self.cols_ready).min(lp.n)
        } else {
            0
        };
        if !lp.valid(same) || lp.n > self.n_max || basis.at_upper.len() < lp.n + lp.m {
            info.status = Status::InvalidInput;
            self.cols_ready = 0;
            return info;
        }
        let (m, n) = (lp.m, lp.n);
        let nt = n + m;
        let cscale = 1.0 + lp.c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let tol_d = s.tol_dual * cscale;
        self.load_columns(lp, same);
        info.warm_started = self.start_basis(lp, basis, s);
        let mut since_factor = 0u32;
        loop {
            self.is_basic[..nt].iter_mut().for_each(|v| *v = false);
            for k in 0..m {
                self.is_basic[basis.basic[k]] = true;
            }
            self.prices(lp, basis, tol_d);
            self.primal(lp, basis);
            let Some((r, to_upper)) = self.leaving_row(lp, basis, s) else {
                if since_factor > 0 {
                    // Accept optimality only on a fresh factorisation.
                    if !self.factor(lp, basis) {
                        info.status = Status::MaxIterations;
                        return info;
                    }
                    since_factor = 0;
                    continue;
                }
                break;
            };
            if info.iterations >= s.max_iter {
                info.status = Status::MaxIterations;
                return info;
            }
            info.iterations += 1;

            let amax = self.ratio_candidates(lp, basis, r, to_upper, s);
            if self.cand.is_empty() {
                info.status = Status::Infeasible;
                return info;
            }
            let Some(q) = self.entering(lp, basis, (r, to_upper), amax, tol_d, s) else {
                info.status = Status::Infeasible;
                return info;
            };
            if !self.pivot(lp, basis, (r, to_upper), q) {
                if !self.factor(lp, basis) {
                    info.status = Status::MaxIterations;
                    return info;
                }
                since_factor = 0;
                continue;
            }
            since_factor += 1;
            if since_factor >= s.refactor_every {
                if !self.factor(lp, basis) {
                    info.status = Status::MaxIterations;
                    return info;
                }
                since_factor = 0;
            }
        }
        info.objective = self.optimal_point(lp, basis);
        info.status = Status::Solved;
        info
    }

    /// The structural columns from `same` on, then the artificials' identity, into `cols`
    /// (zero-padded); the multipliers reset.
    #[inline(always)]
    fn load_columns(&mut self, lp: &Lp, same: usize) {
        let (m, n) = (lp.m, lp.n);
        // Element-wise into place: a stack temporary copied whole stalls on store forwarding.
        for j in same..n {
            let src = &lp.a[j * m..j * m + m];
            let dst = &mut self.cols[j];
            for i in 0..MAX_ROWS {
                dst[i] = if i < m { src[i] } else { 0.0 };
            }
        }
        for k in 0..m {
            let mut c = [0.0; MAX_ROWS];
            c[k] = 1.0;
            self.cols[n + k] = c;
        }
        self.last_m = m;
        self.cols_ready = n;
        self.y = [0.0; MAX_ROWS];
    }

    /// The starting basis: the caller's, refactored, when warm and of this shape; else the
    /// all-artificial one (keeping the bound flags when the warm basis was only singular).
    /// True if warm-started.
    #[inline(always)]
    fn start_basis(&mut self, lp: &Lp, basis: &mut Basis, s: &SimplexSettings) -> bool {
        let (m, n) = (lp.m, lp.n);
        let nt = n + m;
        let warm = s.warm_start && basis.valid && basis.m == m && basis.n == n;
        let started = if !warm || !self.factor(lp, basis) {
            basis.m = m;
            basis.n = n;
            for k in 0..m {
                basis.basic[k] = n + k;
            }
            if !warm {
                basis.at_upper[..nt].iter_mut().for_each(|v| *v = false);
            }
            self.binv = [[0.0; MAX_ROWS]; MAX_ROWS];
            for k in 0..m {
                self.binv[k][k] = 1.0;
            }
            false
        } else {
            true
        };
        basis.valid = true;
        started
    }

    /// Leaving row: largest infeasibility² / ‖row of B⁻¹‖² (dual steepest edge), and whether
    /// its variable goes to its upper bound. `None` when the basis is primal feasible.
    #[inline(always)]
    fn leaving_row(&self, lp: &Lp, basis: &Basis, s: &SimplexSettings) -> Option<(usize, bool)> {
        let mut r = usize::MAX;
        let mut best = 0.0;
        let mut to_upper = false;
        for k in 0..lp.m {
            let j = basis.basic[k];
            let (l, u) = bounds(lp, j);
            let x = self.xb[k];
            let (viol, up) = if x < l - s.tol_primal * (1.0 + l.abs()) {
                (l - x, false)
            } else if x > u + s.tol_primal * (1.0 + u.abs()) {
                (x - u, true)
            } else {
                continue;
            };
            let w = dot8(&self.binv[k], &self.binv[k]);
            let score = viol * viol / w;
            if score > best {
                best = score;
                r = k;
                to_upper = up;
            }
        }
        (r != usize::MAX).then_some((r, to_upper))
    }

    /// Row r of B⁻¹ A over the nonbasic, non-fixed variables into `alpha`, and the
    /// candidates of the ratio test (ratio, variable) into `cand`, pivots below the
    /// tolerance dropped. sgn = +1: the leaving variable drops to its upper bound. Returns
    /// the largest |α| among the candidates.
    #[inline(always)]
    fn ratio_candidates(
        &mut self,
        lp: &Lp,
        basis: &Basis,
        r: usize,
        to_upper: bool,
        s: &SimplexSettings,
    ) -> f64 {
        let nt = lp.n + lp.m;
        self.rho = self.binv[r];
        let sgn = if to_upper { 1.0 } else { -1.0 };
        self.cand.clear();
        let mut amax = 0.0f64;
        for j in 0..nt {
            if self.is_basic[j] {
                continue;
            }
            let (l, u) = bounds(lp, j);
            if l == u {
                continue;
            }
            let a = dot8(&self.cols[j], &self.rho);
            self.alpha[j] = a;
            let sa = sgn * a;
            let ok = if basis.at_upper[j] {
                sa < 0.0
            } else {
                sa > 0.0
            };
            if ok {
                amax = amax.max(a.abs());
                let dj = if basis.at_upper[j] {
                    (-self.d[j]).max(0.0)
                } else {
                    self.d[j].max(0.0)
                };
                self.cand.push((dj / a.abs(), j));
            }
        }
        let ptol = s.tol_pivot * amax.max(1e-300);
        self.cand.retain(|&(_, j)| self.alpha[j].abs() >= ptol);
        amax
    }

    /// The entering variable by the bound-flipping ratio test, the candidates passed over
    /// flipped to their other bound. `None` if flipping every candidate still leaves the
    /// row infeasible: no x in the box satisfies it (Farkas).
    #[inline(always)]
    fn entering(
        &mut self,
        lp: &Lp,
        basis: &mut Basis,
        (r, to_upper): (usize, bool),
        amax: f64,
        tol_d: f64,
        s: &SimplexSettings,
    ) -> Option<usize> {
        // Bound-flipping ratio test: the dual objective's slope starts at the primal
        // infeasibility and drops by |α_j|(u_j − l_j) at each breakpoint passed.
        self.cand
            .sort_unstable_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
        let jb = basis.basic[r];
        let (lr, ur) = bounds(lp, jb);
        let mut slope = if to_upper {
            self.xb[r] - ur
        } else {
            lr - self.xb[r]
        };
        let mut k = 0;
        let nc = self.cand.len();
        while k < nc {
            let j = self.cand[k].1;
            let (l, u) = bounds(lp, j);
            let next = slope - self.alpha[j].abs() * (u - l);
            if next > 0.0 && k + 1 < nc {
                slope = next;
                k += 1;
            } else {
                break;
            }
        }
        if k + 1 == nc {
            let j = self.cand[k].1;
            let (l, u) = bounds(lp, j);
            if slope - self.alpha[j].abs() * (u - l) > s.tol_primal * (1.0 + lr.abs().max(ur.abs()))
            {
                return None;
            }
        }
        // Among breakpoints tied with the k-th (Harris-like window), take the largest pivot.
        let tk = self.cand[k].0;
        let window = tk + tol_d / amax.max(1e-300);
        let mut q = self.cand[k].1;
        for &(t, j) in self.cand.iter().skip(k + 1) {
            if t > window {
                break;
            }
            if self.alpha[j].abs() > self.alpha[q].abs() {
                q = j;
            }
        }
        for kk in 0..k {
            let j = self.cand[kk].1;
            basis.at_upper[j] = !basis.at_upper[j];
        }
        Some(q)
    }

    /// Variable `q` enters in row `r`: B⁻¹ A_q, the eta update of the inverse and the basis.
    /// False (nothing changed but `col`) if the pivot is too small to divide by.
    #[inline(always)]
    fn pivot(
        &mut self,
        lp: &Lp,
        basis: &mut Basis,
        (r, to_upper): (usize, bool),
        q: usize,
    ) -> bool {
        let m = lp.m;
        let jb = basis.basic[r];
        for i in 0..m {
            self.col[i] = dot8(&self.cols[q], &self.binv[i]);
        }
        let piv = self.col[r];
        if piv.abs() < 1e-12 {
            return false;
        }
        for c in 0..m {
            self.binv[r][c] /= piv;
        }
        for i in 0..m {
            if i != r && self.col[i] != 0.0 {
                let f = self.col[i];
                for c in 0..m {
                    self.binv[i][c] -= f * self.binv[r][c];
                }
            }
        }
        basis.at_upper[jb] = to_upper;
        basis.basic[r] = q;
        true
    }

    /// Optimal: x over the structural variables, the maximisation multipliers into `y`.
    /// Returns the objective cᵀx.
    #[inline(always)]
    fn optimal_point(&mut self, lp: &Lp, basis: &Basis) -> f64 {
        let (m, n) = (lp.m, lp.n);
        for j in 0..n {
            if !self.is_basic[j] {
                let (l, u) = bounds(lp, j);
                self.x[j] = if basis.at_upper[j] { u } else { l };
            }
        }
        for k in 0..m {
            let j = basis.basic[k];
            if j < n {
                let (l, u) = bounds(lp, j);
                self.x[j] = self.xb[k].clamp(l, u);
            }
        }
        // y was computed for minimising −cᵀx; report the maximisation multipliers.
        for v in &mut self.y[..m] {
            *v = -*v;
        }
        lp.c.iter().zip(&self.x[..n]).map(|(c, x)| c * x).sum()
    }

    /// Basis inverse by Gauss-Jordan with partial pivoting; false if (nearly) singular.
    /// Rows are zero-padded to MAX_ROWS so each row operation is fixed-width.
    fn factor(&mut self, lp: &Lp, basis: &Basis) -> bool {
        let m = lp.m;
        let mut b = [[0.0; MAX_ROWS]; MAX_ROWS];
        let mut inv = [[0.0; MAX_ROWS]; MAX_ROWS];
        let mut scale = 0.0f64;
        for k in 0..m {
            let col = &self.cols[basis.basic[k]];
            for i in 0..m {
                b[i][k] = col[i];
                scale = scale.max(col[i].abs());
            }
            inv[k][k] = 1.0;
        }
        for c in 0..m {
            let mut p = c;
            for i in c + 1..m {
                if b[i][c].abs() > b[p][c].abs() {
                    p = i;
                }
            }
            let pv = b[p][c];
            if pv.abs() <= 1e-11 * scale.max(1e-300) {
                return false;
            }
            b.swap(p, c);
            inv.swap(p, c);
            let r = 1.0 / pv;
            for k in 0..MAX_ROWS {
                b[c][k] *= r;
                inv[c][k] *= r;
            }
            let (bc, ic) = (b[c], inv[c]);
            for i in 0..m {
                let f = b[i][c];
                if i != c && f != 0.0 {
                    for k in 0..MAX_ROWS {
                        b[i][k] -= f * bc[k];
                        inv[i][k] -= f * ic[k];
                    }
                }
            }
        }
        self.binv = inv;
        true
    }

    /// Multipliers and reduced costs for minimising −cᵀx; nonbasic variables whose reduced
    /// cost clearly points to the other bound are moved there (keeps dual feasibility).
    fn prices(&mut self, lp: &Lp, basis: &mut Basis, tol_d: f64) {
        let (m, n) = (lp.m, lp.n);
        for i in 0..m {
            let mut v = 0.0;
            for k in 0..m {
                v += cost(lp, basis.basic[k]) * self.binv[k][i];
            }
            self.y[i] = v;
        }
        for j in 0..n + m {
            if self.is_basic[j] {
                continue;
            }
            let d = cost(lp, j) - dot8(&self.cols[j], &self.y);
            self.d[j] = d;
            if d > tol_d {
                basis.at_upper[j] = false;
            } else if d < -tol_d {
                basis.at_upper[j] = true;
            }
        }
    }

    /// Basic values from the nonbasic ones.
    fn primal(&mut self, lp: &Lp, basis: &Basis) {
        let (m, n) = (lp.m, lp.n);
        let mut rhs = [0.0; MAX_ROWS];
        rhs[..m].copy_from_slice(lp.b);
        let _ = m;
        for j in 0..n {
            if self.is_basic[j] {
                continue;
            }
            let x = if basis.at_upper[j] {
                lp.upper[j]
            } else {
                lp.lower[j]
            };
            if x != 0.0 {
                let a = &self.cols[j];
                for i in 0..MAX_ROWS {
                    rhs[i] -= a[i] * x;
                }
            }
        }
        for k in 0..m {
            self.xb[k] = dot8(&self.binv[k], &rhs);
        }
    }
}

#[inline(always)]
fn bounds(lp: &Lp, j: usize) -> (f64, f64) {
    if j < lp.n {
        (lp.lower[j], lp.upper[j])
    } else {
        (0.0, 0.0)
    }
}

/// Cost of variable j in the internal minimisation (−c).
#[inline(always)]
fn cost(lp: &Lp, j: usize) -> f64 {
    if j < lp.n {
        -lp.c[j]
    } else {
        0.0
    }
}

/// Sum of |v| over lanes: finite iff every entry is (short of overflow, which is as bad).
/// One vectorisable pass instead of a short-circuiting `all(is_finite)`.
fn finite_sum(v: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let mut it = v.chunks_exact(4);
    for c in &mut it {
        for i in 0..4 {
            s[i] += c[i].abs();
        }
    }
    let r: f64 = it.remainder().iter().map(|x| x.abs()).sum();
    (s[0] + s[1]) + (s[2] + s[3]) + r
}

/// Fixed-width dot product (the padding is zero), which the compiler unrolls.
#[inline(always)]
fn dot8(a: &[f64; MAX_ROWS], b: &[f64; MAX_ROWS]) -> f64 {
    let mut s = [0.0; 4];
    for i in 0..4 {
        s[i] = a[i] * b[i] + a[i + 4] * b[i + 4];
    }
    (s[0] + s[1]) + (s[2] + s[3])
}
