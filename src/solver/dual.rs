//! The static-optimisation kernel: an exact dual (semismooth) Newton method on the equality
//! multipliers of
//!
//! ```text
//!   minimise Σ f_i(x_i)   subject to   A x = b,   l ≤ x ≤ u
//! ```
//!
//! with `f_i` separable and strictly convex (`w_i x_i²` in the main case).
//!
//! For multipliers `λ` the Lagrangian minimiser is explicit per variable,
//! `x_i(λ) = argmin_{l_i ≤ x ≤ u_i} f_i(x) − (a_iᵀλ) x` (a clamp for the quadratic), so the dual
//! `g(λ) = min_x f(x) − λᵀ(A x − b)` is concave and piecewise smooth with gradient `b − A x(λ)`
//! and generalised Hessian `−A D Aᵀ`, `D_i = ∂x_i/∂s_i` (0 where clamped). Each step solves the
//! m×m system `(A D Aᵀ + μI) Δλ = b − A x(λ)` and takes an exact line search along `Δλ`: the
//! root of the monotone slope `ψ(t)`, found in one sorted sweep of the kinks for quadratics
//! and by a bracketed root finder (O(n) per trial) otherwise. With m = 7, n = 50 a step is
//! ~2000 flops, and from the previous step's multipliers the active set is usually right or
//! nearly so: warm quadratic solves take about two steps.
//!
//! Because `x(λ)` is an exact Lagrangian minimiser over the box, stationarity, bounds and
//! complementarity hold at every iterate; the only KKT error is `‖A x − b‖`, which is what
//! the tolerances bound. (The returned `x` is usually the polished `x + D·Aᵀdλ`, which equals
//! `x(λ + dλ)` up to rounding relative to `|a||λ|`; see the polish comment in `solve_inner`.) If `b` is outside `A·box`, the dual is unbounded along some `d` with
//! `bᵀd > σ_box(Aᵀd)` (Farkas); that quantity is evaluated whenever a full step still ascends
//! strongly, and at the iteration limit, so infeasibility is reported with a certificate.

use super::cost::SeparableCost;
use super::settings::{Settings, SolveInfo, Status};

/// One problem instance, borrowed. `a` is column-major `m × n` (column `i` is
/// `a[i*m..(i+1)*m]`, the layout of `nalgebra::DMatrix::as_slice`), so each variable's column
/// is contiguous: every kernel pass walks `A` by columns.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    pub m: usize,
    pub n: usize,
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub lower: &'a [f64],
    pub upper: &'a [f64],
    /// A pair of variables held in a disk instead of their boxes (the Coulomb cone of a pad).
    pub disk: Option<Disk>,
}

/// Variables `first` and `first + 1` lie in the disk `x_f² + x_{f+1}² ≤ radius²` (a
/// second-order cone at a fixed normal force), and their cost is the isotropic
/// `f_first(|x|)`, `|x|` the Euclidean norm of the pair (for the quadratic `w x²` that is
/// `w x_f² + w x_{f+1}²`; variable `first + 1`'s own cost is not used). Their boxes must
/// contain the disk: the kernel uses the disk, while box-only consumers (the infeasibility
/// test of the rows' ranges, the level's caps) see the box, a relaxation.
///
/// With an isotropic cost the Lagrangian minimiser over the disk is the radial projection of
/// the unconstrained one, `x = ρ(|g|) g/|g|` with `ρ` the scalar minimiser of
/// `f_first(ρ) − |g| ρ` on `[0, radius]`, `g` the pair's `Aᵀλ`; its Jacobian is
/// `ρ' ĝĝᵀ + (ρ/|g|)(I − ĝĝᵀ)`, a 2 × 2 block of `D` (Facchinei and Pang 2003, ch. 4, for
/// the projection's generalised Jacobian).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    pub first: usize,
    pub radius: f64,
}

impl Disk {
    /// Whether variable `i` is one of the pair of `d`.
    #[inline(always)]
    pub fn holds_var(d: Option<Disk>, i: usize) -> bool {
        d.is_some_and(|d| i == d.first || i == d.first + 1)
    }
}

impl<'a> Problem<'a> {
    pub fn new(
        m: usize,
        n: usize,
        a: &'a [f64],
        b: &'a [f64],
        lower: &'a [f64],
        upper: &'a [f64],
    ) -> Self {
        Problem {
            m,
            n,
            a,
            b,
            lower,
            upper,
            disk: None,
        }
    }

    /// The same problem with the pair `disk` held in its disk.
    pub fn with_disk(self, disk: Option<Disk>) -> Self {
        Problem { disk, ..self }
    }

    #[inline(always)]
    pub fn column(&self, i: usize) -> &'a [f64] {
        &self.a[i * self.m..(i + 1) * self.m]
    }

    /// Dimensions, NaNs and `l ≤ u`. Infinite bounds are allowed.
    pub fn validate(&self) -> Result<(), &'static str> {
        if self.a.len() != self.m * self.n
            || self.b.len() != self.m
            || self.lower.len() != self.n
            || self.upper.len() != self.n
        {
            return Err("dimension mismatch");
        }
        if !self.a.iter().chain(self.b).all(|v| v.is_finite()) {
            return Err("A and b must be finite");
        }
        for (l, u) in self.lower.iter().zip(self.upper) {
            if l.is_nan() || u.is_nan() || l > u || *l == f64::INFINITY || *u == f64::NEG_INFINITY {
                return Err("bounds must satisfy l <= u");
            }
        }
        if let Some(d) = self.disk {
            let (f, r) = (d.first, d.radius);
            if f + 1 >= self.n || !(r.is_finite() && r >= 0.0) {
                return Err("the disk needs two variables and a finite radius >= 0");
            }
            if (f..f + 2).any(|i| self.lower[i] > -r || self.upper[i] < r) {
                return Err("the disk's variables need boxes that contain it");
            }
        }
        Ok(())
    }
}

/// Preallocated kernel workspace. Construct once for the largest shape; [`DualSolver::solve`]
/// then allocates nothing and keeps the multipliers for the next call's warm start.
#[derive(Clone, Debug)]
pub struct DualSolver {
    settings: Settings,
    n_cap: usize,
    m_cap: usize,
    /// Shape of the last solve; a warm start is only meaningful for the same shape.
    shape: Option<(usize, usize)>,
    lambda: Vec<f64>,
    dlambda: Vec<f64>,
    r: Vec<f64>,
    row_abs: Vec<f64>,
    h: Vec<f64>,
    hf: Vec<f64>,
    s: Vec<f64>,
    c: Vec<f64>,
    x: Vec<f64>,
    dxds: Vec<f64>,
    /// Slope-change events along the ray for the exact line search: (t, Δ slope).
    events: Vec<(f64, f64)>,
    /// Polished trial point and its residual.
    xp: Vec<f64>,
    rp: Vec<f64>,
    /// The disk pair's block of `D`: (J11, J12, J22).
    disk_j: [f64; 3],
    info: SolveInfo,
}

impl DualSolver {
    /// Workspace for problems with up to `n` variables and `m` equality rows; refuses
    /// invalid `settings` (as Clarabel's settings builder does).
    pub fn new(n: usize, m: usize, settings: Settings) -> Result<Self, &'static str> {
        settings.validate()?;
        Ok(DualSolver {
            settings,
            n_cap: n,
            m_cap: m,
            shape: None,
            lambda: vec![0.0; m],
            dlambda: vec![0.0; m],
            r: vec![0.0; m],
            row_abs: vec![0.0; m],
            h: vec![0.0; m * m],
            hf: vec![0.0; m * m],
            s: vec![0.0; n],
            c: vec![0.0; n],
            x: vec![0.0; n],
            dxds: vec![0.0; n],
            events: Vec::with_capacity(2 * n),
            xp: vec![0.0; n],
            rp: vec![0.0; m],
            disk_j: [0.0; 3],
            info: SolveInfo::default(),
        })
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn set_settings(&mut self, settings: Settings) -> Result<(), &'static str> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Primal solution of the last solve (length `n` of that problem).
    pub fn x(&self) -> &[f64] {
        let n = self.shape.map_or(0, |s| s.0);
        &self.x[..n]
    }

    /// Equality multipliers of the last solve: `∇f(x) = Aᵀλ` on the free variables.
    pub fn lambda(&self) -> &[f64] {
        let m = self.shape.map_or(0, |s| s.1);
        &self.lambda[..m]
    }

    pub fn info(&self) -> &SolveInfo {
        &self.info
    }

    /// Forget the multipliers: the next solve starts cold from `λ = 0`.
    pub fn reset(&mut self) {
        self.shape = None;
        self.lambda.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Seed the multipliers for the next solve of an `n × m`-shaped problem (e.g. restored
    /// from an FMU state).
    pub fn set_lambda(&mut self, n: usize, lambda: &[f64]) -> Result<(), &'static str> {
        if n > self.n_cap || lambda.len() > self.m_cap {
            return Err("shape exceeds workspace capacity");
        }
        self.lambda[..lambda.len()].copy_from_slice(lambda);
        self.shape = Some((n, lambda.len()));
        Ok(())
    }

    /// Takes `x` and `lambda` as the solution of `prob` found by another solver (the
    /// referee, where this one stalled): [`Self::x`] and [`Self::lambda`] read them, and the
    /// next solve starts from `lambda`.
    pub fn adopt(&mut self, prob: &Problem, x: &[f64], lambda: &[f64]) {
        let (n, m) = (prob.n, prob.m);
        assert!(n <= self.n_cap && m <= self.m_cap && x.len() == n && lambda.len() == m);
        self.x[..n].copy_from_slice(x);
        self.lambda[..m].copy_from_slice(lambda);
        self.shape = Some((n, m));
        self.info.status = Status::Solved;
    }

    /// Solves `min Σ f_i(x_i) s.t. A x = b, l ≤ x ≤ u`; results in [`Self::x`],
    /// [`Self::lambda`], [`Self::info`].
    pub fn solve<C: SeparableCost>(&mut self, prob: &Problem, cost: &C) -> Status {
        let status = self.solve_inner(prob, cost);
        self.info.status = status;
        status
    }

    /// The Newton iteration on the multipliers; each phase is a method below, named for what
    /// it computes. The phases are called once per iteration and inlined, so the compiled
    /// loop is the one the single function was.
    fn solve_inner<C: SeparableCost>(&mut self, prob: &Problem, cost: &C) -> Status {
        let (n, m) = (prob.n, prob.m);
        if let Err(status) = self.start(prob, cost) {
            return status;
        }
        let st = self.settings;
        let (lo, hi) = (prob.lower, prob.upper);
        let b = prob.b;
        let disk = prob.disk;
        let b_inf = b.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        let mut rows_checked = false;
        // Previous step: full and exact along its ray (active set kept), and its residual.
        let mut prev_exact = false;
        let mut res_prev = f64::INFINITY;

        let mut iter = 0u32;
        loop {
            let (res, scale) = self.lagrangian_minimiser(prob, cost, b_inf);
            self.info.primal_residual = res;
            self.info.iterations = iter;
            if !res.is_finite() {
                return Status::NumericalError;
            }
            let tol = st.tol_feas_abs + st.tol_feas_rel * scale;
            if res <= tol {
                self.info.objective = objective(cost, &self.x[..n], disk);
                return Status::Solved;
            }
            if iter >= st.max_iter {
                self.info.objective = objective(cost, &self.x[..n], disk);
                // The multipliers themselves approximate the ray of an unbounded dual.
                let cert = certificate(prob, &self.lambda[..m], &self.s[..n], st, b_inf);
                if cert || (!rows_checked && row_ranges_exclude_b(prob, st, b_inf)) {
                    return Status::Infeasible;
                }
                return Status::MaxIterations;
            }

            self.assemble_hessian(prob);
            if !self.newton_direction(m) {
                return Status::NumericalError;
            }
            let bd = self.ray_slopes(prob);
            let dl = &self.dlambda[..m];
            let (s, c) = (&self.s[..n], &self.c[..n]);
            // ψ(t) = d/dt g(λ + t dλ) = bᵀdλ − cᵀx(s + t c), nonincreasing in t.
            let psi0 = dot(&self.r[..m], dl);

            let (psi1, dpsi1) = psi(cost, s, c, lo, hi, disk, bd, 1.0);
            self.info.linesearch_evals += 1;
            let exact = psi1.abs() <= LS_TOL * psi0;
            // Primal polish. Near the solution, x(λ) carries the rounding of s = Aᵀλ, a
            // cancellation of terms ~|a||λ|, so ‖A x(λ) − b‖ floors at ~ε|a|²|λ|/w (≈1e-9
            // N m with strong muscles and large reserve torques). The first-order update
            // x + D·Aᵀdλ avoids that cancellation. It is accepted only if it is x(λ + dλ) up to
            // that rounding (same active set, and for curved costs a negligible second-order
            // term), so KKT holds at (x_p, λ + dλ), and if it meets the tolerance. Tried only
            // when the full step is exact along its ray (ψ(1) ≈ 0: for the quadratic, the
            // active set holds, so x_p is the solution and the solve ends one pass early), or
            // once the iteration has stalled at the floor.
            if (exact || (iter > 0 && (prev_exact || res >= 0.25 * res_prev)))
                && self.polish(prob, cost, tol, iter)
            {
                return Status::Solved;
            }
            if !(psi0.is_finite() && psi0 > 0.0) {
                // No ascent direction left (rounding-level residual on a near-singular H, or
                // non-finite data): stop rather than spin to the iteration limit.
                self.info.objective = objective(cost, &self.x[..n], disk);
                return Status::NumericalError;
            }
            prev_exact = exact;
            res_prev = res;
            let t = match self.step_length(
                prob,
                cost,
                (psi0, psi1, dpsi1),
                bd,
                b_inf,
                &mut rows_checked,
            ) {
                Ok(t) => t,
                Err(status) => return status,
            };
            let dl = &self.dlambda[..m];
            for (l, d) in self.lambda[..m].iter_mut().zip(dl) {
                *l += t * d;
            }
            iter += 1;
        }
    }

    /// Checks the shape and the data, and sets the starting multipliers: the previous
    /// solve's (warm start, same shape, finite) or zero. `Err` ends the solve.
    #[inline(always)]
    fn start<C: SeparableCost>(&mut self, prob: &Problem, cost: &C) -> Result<(), Status> {
        let (n, m) = (prob.n, prob.m);
        self.info = SolveInfo::default();
        if n > self.n_cap
            || m > self.m_cap
            || cost.len() != n
            || prob.validate().is_err()
            || cost.validate().is_err()
        {
            self.shape = None;
            return Err(Status::InvalidInput);
        }
        let st = self.settings;
        let warm = st.warm_start
            && self.shape == Some((n, m))
            && self.lambda[..m].iter().all(|v| v.is_finite());
        if !warm {
            self.lambda[..m].iter_mut().for_each(|v| *v = 0.0);
        }
        self.shape = Some((n, m));
        self.info.warm_started = warm;
        Ok(())
    }

    /// Pass 1: s = Aᵀλ, the Lagrangian minimiser x(λ) with its slopes D, the residual
    /// r = b − A x and |A||x|. Returns (‖r‖∞, the scale of the relative tolerance).
    #[inline(always)]
    fn lagrangian_minimiser<C: SeparableCost>(
        &mut self,
        prob: &Problem,
        cost: &C,
        b_inf: f64,
    ) -> (f64, f64) {
        let (n, m) = (prob.n, prob.m);
        let (lo, hi) = (prob.lower, prob.upper);
        let b = prob.b;
        let disk = prob.disk;
        let lambda = &self.lambda[..m];
        let r = &mut self.r[..m];
        let row_abs = &mut self.row_abs[..m];
        r.copy_from_slice(b);
        row_abs.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            let col = prob.column(i);
            let si = dot(col, lambda);
            self.s[i] = si;
            if let Some(d) = disk.filter(|_| Disk::holds_var(disk, i)) {
                // The pair is minimised together once both its s are known.
                if i == d.first + 1 {
                    let (u, j) = disk_argmin(cost, d, self.s[d.first], si);
                    self.disk_j = j;
                    for (k, uk) in [(d.first, u[0]), (i, u[1])] {
                        self.x[k] = uk;
                        self.dxds[k] = 0.0;
                        subtract_column(r, row_abs, prob.column(k), uk);
                    }
                }
                continue;
            }
            let (xi, di) = cost.argmin(i, si, lo[i], hi[i]);
            self.x[i] = xi;
            self.dxds[i] = di;
            subtract_column(r, row_abs, col, xi);
        }
        let res = r.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        let scale = row_abs.iter().fold(b_inf, |acc, v| acc.max(*v));
        (res, scale)
    }

    /// Pass 2: H = A D Aᵀ (lower triangle); only free columns and the disk pair contribute.
    #[inline(always)]
    fn assemble_hessian(&mut self, prob: &Problem) {
        let (n, m) = (prob.n, prob.m);
        let h = &mut self.h[..m * m];
        h.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            let di = self.dxds[i];
            if di > 0.0 {
                let col = prob.column(i);
                for (k, &ak) in col.iter().enumerate() {
                    let dk = di * ak;
                    if dk != 0.0 {
                        // Muscle columns are sparse (1-3 coordinates): skip zero rows.
                        let hk = &mut h[k * m + k..k * m + m];
                        for (hj, &aj) in hk.iter_mut().zip(&col[k..]) {
                            *hj += dk * aj;
                        }
                    }
                }
            }
        }
        if let Some(d) = prob.disk {
            // The pair's 2 × 2 block: Σ_ab J_ab a_a a_bᵀ.
            let (c0, c1) = (prob.column(d.first), prob.column(d.first + 1));
            let [j00, j01, j11] = self.disk_j;
            for k in 0..m {
                let (p0, p1) = (j00 * c0[k] + j01 * c1[k], j01 * c0[k] + j11 * c1[k]);
                if p0 != 0.0 || p1 != 0.0 {
                    let hk = &mut h[k * m + k..k * m + m];
                    for ((hj, &a0), &a1) in hk.iter_mut().zip(&c0[k..]).zip(&c1[k..]) {
                        *hj += p0 * a0 + p1 * a1;
                    }
                }
            }
        }
    }

    /// The Newton step dλ = (H + μI)⁻¹ r, μ raised until the Cholesky factor exists, then
    /// refined against the unshifted H. False if no shift up to the limit factors.
    #[inline(always)]
    fn newton_direction(&mut self, m: usize) -> bool {
        let st = self.settings;
        let h = &self.h[..m * m];
        let max_diag = (0..m).fold(0.0f64, |acc, k| acc.max(h[k * m + k]));
        // All variables clamped (or A = 0): fall back to gradient ascent, dλ = r.
        let mut mu = if max_diag > 0.0 {
            st.reg_rel * max_diag
        } else {
            1.0
        };
        let mut factored = false;
        for _ in 0..6 {
            let hf = &mut self.hf[..m * m];
            hf.copy_from_slice(&self.h[..m * m]);
            for k in 0..m {
                hf[k * m + k] += mu;
            }
            if cholesky_factor(hf, m) {
                factored = true;
                break;
            }
            mu = (mu * 1e3).max(1e-12 * max_diag);
        }
        if !factored {
            return false;
        }
        let dl = &mut self.dlambda[..m];
        dl.copy_from_slice(&self.r[..m]);
        cholesky_solve(&self.hf[..m * m], m, dl);
        // Iterative refinement against the unshifted H: recovers the exact Newton step
        // where μ is comparable to small eigenvalues (nearly dependent rows), and is
        // harmless where H is singular (the shifted solve bounds each correction).
        for _ in 0..REFINE_STEPS {
            let e = &mut self.rp[..m];
            e.copy_from_slice(&self.r[..m]);
            sym_lower_mul_sub(&self.h[..m * m], m, dl, e);
            cholesky_solve(&self.hf[..m * m], m, e);
            for (d, v) in dl.iter_mut().zip(e.iter()) {
                *d += v;
            }
        }
        true
    }

    /// c = Aᵀ dλ: along the ray, s(t) = s + t c, so each line-search trial is O(n).
    /// Returns bᵀdλ.
    #[inline(always)]
    fn ray_slopes(&mut self, prob: &Problem) -> f64 {
        let dl = &self.dlambda[..prob.m];
        for i in 0..prob.n {
            self.c[i] = dot(prob.column(i), dl);
        }
        dot(prob.b, dl)
    }

    /// The primal polish (see its call): the first-order point x + D·Aᵀdλ, accepted with
    /// λ + dλ when it is x(λ + dλ) up to rounding and its residual meets `tol`. True if
    /// accepted, with x, λ and the info set.
    #[inline(always)]
    fn polish<C: SeparableCost>(&mut self, prob: &Problem, cost: &C, tol: f64, iter: u32) -> bool {
        let (n, m) = (prob.n, prob.m);
        if !self.polished_point(prob, cost) {
            return false;
        }
        let rp = &mut self.rp[..m];
        rp.copy_from_slice(prob.b);
        for i in 0..n {
            let col = prob.column(i);
            let xi = self.xp[i];
            for (rj, &aj) in rp.iter_mut().zip(col) {
                *rj -= aj * xi;
            }
        }
        let res_p = rp.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        if res_p <= tol {
            self.x[..n].copy_from_slice(&self.xp[..n]);
            for (l, d) in self.lambda[..m].iter_mut().zip(&self.dlambda[..m]) {
                *l += d;
            }
            self.info.primal_residual = res_p;
            self.info.iterations = iter + 1;
            self.info.objective = objective(cost, &self.x[..n], prob.disk);
            return true;
        }
        false
    }

    /// The polished point into `xp`; false as soon as a variable's first-order update is not
    /// x(λ + dλ) up to rounding (another active set, or curvature beyond rounding).
    #[inline(always)]
    fn polished_point<C: SeparableCost>(&mut self, prob: &Problem, cost: &C) -> bool {
        let (n, m) = (prob.n, prob.m);
        let (lo, hi) = (prob.lower, prob.upper);
        let disk = prob.disk;
        let dl = &self.dlambda[..m];
        let (s, c) = (&self.s[..n], &self.c[..n]);
        let mut ok = true;
        for i in 0..n {
            if Disk::holds_var(disk, i) {
                continue;
            }
            let (x1, _) = cost.argmin(i, s[i] + c[i], lo[i], hi[i]);
            let di = self.dxds[i];
            let xi = if di > 0.0 {
                let sigma: f64 = prob
                    .column(i)
                    .iter()
                    .zip(&self.lambda[..m])
                    .zip(dl)
                    .map(|((a, l), d)| a.abs() * (l.abs() + d.abs()))
                    .sum();
                let xi = self.x[i] + di * c[i];
                ok &= xi >= lo[i]
                    && xi <= hi[i]
                    && (xi - x1).abs() <= POLISH_TOL * di * sigma + f64::MIN_POSITIVE;
                xi
            } else {
                ok &= x1 == self.x[i];
                x1
            };
            self.xp[i] = xi;
            if !ok {
                break;
            }
        }
        if let Some(d) = disk.filter(|_| ok) {
            ok = self.polished_disk_pair(prob, cost, d);
        }
        ok
    }

    /// The disk pair's first-order update J c into `xp`, pulled back onto the circle if it
    /// leaves the disk, accepted on the same terms: x(λ + dλ) up to rounding.
    #[inline(always)]
    fn polished_disk_pair<C: SeparableCost>(&mut self, prob: &Problem, cost: &C, d: Disk) -> bool {
        let m = prob.m;
        let dl = &self.dlambda[..m];
        let (s, c) = (&self.s, &self.c);
        let (f, g) = (d.first, d.first + 1);
        let (u1, _) = disk_argmin(cost, d, s[f] + c[f], s[g] + c[g]);
        let [j00, j01, j11] = self.disk_j;
        let mut xp = [
            self.x[f] + j00 * c[f] + j01 * c[g],
            self.x[g] + j01 * c[f] + j11 * c[g],
        ];
        let norm = xp[0].hypot(xp[1]);
        if norm > d.radius {
            xp = [xp[0] * d.radius / norm, xp[1] * d.radius / norm];
        }
        let sigma: f64 = [f, g]
            .iter()
            .flat_map(|&k| prob.column(k).iter())
            .zip(self.lambda[..m].iter().chain(&self.lambda[..m]))
            .zip(dl.iter().chain(dl))
            .map(|((a, l), d)| a.abs() * (l.abs() + d.abs()))
            .sum();
        let jmax = j00.abs().max(j11.abs());
        let close = (xp[0] - u1[0]).hypot(xp[1] - u1[1]);
        let ok = close <= POLISH_TOL * jmax * sigma + f64::MIN_POSITIVE;
        (self.xp[f], self.xp[g]) = (xp[0], xp[1]);
        ok
    }

    /// The step along dλ: 1 while the full step still ascends (after the infeasibility
    /// checks) or lands on the maximiser, else the root of ψ on (0, 1). `Err` when the
    /// still-ascending ray certifies infeasibility.
    #[inline(always)]
    fn step_length<C: SeparableCost>(
        &mut self,
        prob: &Problem,
        cost: &C,
        (psi0, psi1, dpsi1): (f64, f64, f64),
        bd: f64,
        b_inf: f64,
        rows_checked: &mut bool,
    ) -> Result<f64, Status> {
        let (n, m) = (prob.n, prob.m);
        let st = self.settings;
        let (lo, hi) = (prob.lower, prob.upper);
        let disk = prob.disk;
        let dl = &self.dlambda[..m];
        let (s, c) = (&self.s[..n], &self.c[..n]);
        let t = if psi1 >= 0.0 {
            // Still ascending at the Newton point. If it ascends forever, the dual is
            // unbounded along dλ: that is the infeasibility certificate. Checked only when
            // the ascent is still substantial (along an unbounded ray ψ stays ≥ ψ(∞) > 0,
            // and the final MaxIterations check catches the rest).
            if psi1 > 0.1 * psi0 && certificate(prob, dl, c, st, b_inf) {
                return Err(Status::Infeasible);
            }
            if !*rows_checked && psi1 > 0.1 * psi0 {
                *rows_checked = true;
                if row_ranges_exclude_b(prob, st, b_inf) {
                    return Err(Status::Infeasible);
                }
            }
            1.0
        } else if psi1 >= -LS_TOL * psi0 {
            1.0
        } else {
            let exact = piecewise_linear_root(cost, s, c, lo, hi, disk, psi0, &mut self.events);
            let (t, evals) = match exact {
                Some(t) => (t, 0),
                None => line_search(
                    cost,
                    s,
                    c,
                    lo,
                    hi,
                    disk,
                    bd,
                    (psi0, psi1, dpsi1),
                    st.max_linesearch,
                ),
            };
            self.info.linesearch_evals += evals;
            t
        };
        Ok(t)
    }
}

/// Line-search stop: `|ψ(t)| ≤ LS_TOL·ψ(0)`, i.e. the exact maximiser along the ray up to
/// rounding-level slack.
const LS_TOL: f64 = 1e-9;

/// Polish acceptance: `|x_p − x(λ+dλ)| ≤ POLISH_TOL · D·Σ|a||λ|`, i.e. a stationarity error of
/// `POLISH_TOL` relative to the terms of `aᵀλ` (rounding is ~1e-16 of them).
const POLISH_TOL: f64 = 1e-12;

/// Refinement passes on each Newton solve.
const REFINE_STEPS: usize = 2;

/// Exact maximiser along the ray on `(0, 1)` for costs whose minimiser is affine in `s` between
/// kinks ([`SeparableCost::free_interval`]): ψ is then piecewise linear, so sorting the points
/// where variables enter or leave their free range and walking the slope finds the root in one
/// O(n + k log k) pass (k events inside (0, 1), few when warm). This matters when a clamped
/// muscle with a large column unclamps just after t = 0 and ψ drops steeply there, which a
/// numeric root finder approaches one trial per halving. A disk pair adds its own term
/// `Q(t) = −c_pᵀ(x_p(t) − x_p(0))`, nonlinear where the pair is on its circle but O(1) to
/// evaluate: on the segment between two kinks where ψ changes sign the root is then found by
/// a bracketed Newton iteration on that term alone. `None` if the cost is not of this kind.
/// `events` keeps its capacity (2n), so this does not allocate.
#[allow(clippy::too_many_arguments)]
fn piecewise_linear_root<C: SeparableCost>(
    cost: &C,
    s: &[f64],
    c: &[f64],
    lo: &[f64],
    hi: &[f64],
    disk: Option<Disk>,
    psi0: f64,
    events: &mut Vec<(f64, f64)>,
) -> Option<f64> {
    events.clear();
    // -ψ'(0+): summed over variables free just after t = 0.
    let mut slope = 0.0f64;
    for i in 0..s.len() {
        let ci = c[i];
        if ci == 0.0 || Disk::holds_var(disk, i) {
            continue;
        }
        let (t0, t1, d) = cost.free_interval(i, s[i], ci, lo[i], hi[i])?;
        // Empty (or NaN) interval, or one already behind us.
        if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) || t1 <= 0.0 {
            continue;
        }
        let w = ci * ci * d;
        if t0 <= 0.0 {
            slope += w;
        } else if t0 < 1.0 {
            events.push((t0, w));
        }
        if t1 < 1.0 {
            events.push((t1, -w));
        }
    }
    events.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    // The disk's term and its slope at t (0 without a disk).
    let q = |t: f64| -> (f64, f64) {
        let Some(d) = disk else {
            return (0.0, 0.0);
        };
        let (f, g) = (d.first, d.first + 1);
        let (u, [j00, j01, j11]) = disk_argmin(cost, d, s[f] + t * c[f], s[g] + t * c[g]);
        let (cf, cg) = (c[f], c[g]);
        (
            -(cf * u[0] + cg * u[1]),
            -(cf * (j00 * cf + j01 * cg) + cg * (j01 * cf + j11 * cg)),
        )
    };
    let q0 = q(0.0).0;
    // ψ(t) = p + q(t) − q0 − slope (t − t_p) on the current segment.
    let (mut t, mut p) = (0.0f64, psi0);
    let ends = events.iter().map(|e| (e.0.min(1.0), e.1));
    for (te, dw) in ends.chain(std::iter::once((1.0, 0.0))) {
        let at = |tau: f64| {
            let (qv, dq) = q(tau);
            (p - slope * (tau - t) + qv - q0, dq - slope)
        };
        let (f_end, _) = at(te);
        if f_end <= 0.0 {
            // The root lies in [t, te]: Newton from the left end, kept in the bracket.
            let (mut a, mut b) = (t, te);
            let (mut x, (mut fx, mut dfx)) = (t, at(t));
            for _ in 0..60 {
                if fx.abs() <= LS_TOL * psi0 || b - a <= 1e-15 * b {
                    break;
                }
                let newton = x - fx / dfx;
                x = if dfx < 0.0 && newton > a && newton < b {
                    newton
                } else {
                    0.5 * (a + b)
                };
                (fx, dfx) = at(x);
                if fx > 0.0 {
                    a = x;
                } else {
                    b = x;
                }
            }
            return (x > 0.0).then_some(x);
        }
        p -= slope * (te - t);
        t = te;
        slope += dw;
        if te >= 1.0 {
            break;
        }
    }
    Some(1.0)
}

/// `ψ(t)` and `ψ'(t) = −Σ c_i² D_i(t)` along the ray (the disk pair's block included).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn psi<C: SeparableCost>(
    cost: &C,
    s: &[f64],
    c: &[f64],
    lo: &[f64],
    hi: &[f64],
    disk: Option<Disk>,
    bd: f64,
    t: f64,
) -> (f64, f64) {
    let mut v = bd;
    let mut dv = 0.0;
    let it = s.iter().zip(c).zip(lo.iter().zip(hi));
    for (i, ((&si, &ci), (&l, &u))) in it.enumerate() {
        if ci != 0.0 && !Disk::holds_var(disk, i) {
            let (xi, di) = cost.argmin(i, si + t * ci, l, u);
            v -= ci * xi;
            dv -= ci * ci * di;
        }
    }
    if let Some(d) = disk {
        let (f, g) = (d.first, d.first + 1);
        let (u, [j00, j01, j11]) = disk_argmin(cost, d, s[f] + t * c[f], s[g] + t * c[g]);
        let (cf, cg) = (c[f], c[g]);
        v -= cf * u[0] + cg * u[1];
        dv -= cf * (j00 * cf + j01 * cg) + cg * (j01 * cf + j11 * cg);
    }
    (v, dv)
}

/// Root of the nonincreasing `ψ` on `(0, 1)` given `ψ(0) > 0 > ψ(1)`, for costs without
/// [`SeparableCost::free_interval`]: bracketed Newton/secant with a bisection fallback.
/// Returns the step and the number of trials.
#[allow(clippy::too_many_arguments)]
fn line_search<C: SeparableCost>(
    cost: &C,
    s: &[f64],
    c: &[f64],
    lo: &[f64],
    hi: &[f64],
    disk: Option<Disk>,
    bd: f64,
    (psi0, psi1, dpsi1): (f64, f64, f64),
    max_evals: u32,
) -> (f64, u32) {
    // Bracket [a, b] with ψ(a) > 0 > ψ(b). Trials alternate between Newton from the latest
    // point and a secant through the bracket ends: on a concave stretch of ψ, Newton from the
    // right stays right of the root and the secant stays left (vice versa when convex), so both
    // ends close in. Illinois halving of a stale end's value keeps the secant from stalling, and
    // a bisection is forced if the bracket stops shrinking.
    let (mut a, mut fa) = (0.0f64, psi0);
    let (mut b, mut fb) = (1.0f64, psi1);
    let (mut t, mut ft, mut dft) = (1.0f64, psi1, dpsi1);
    let mut last_side = 0i8; // +1: last trial moved a, −1: moved b
    let mut width_old = 1.0f64;
    let mut evals = 0;
    let mut converged = false;
    while evals < max_evals {
        let newton = if dft < 0.0 { t - ft / dft } else { f64::NAN };
        let secant = a + fa * (b - a) / (fa - fb);
        let mut cand = if evals % 2 == 0 && newton > a && newton < b {
            newton
        } else {
            secant
        };
        if !(cand > a && cand < b) || (evals >= 4 && b - a > 0.5 * width_old) {
            cand = 0.5 * (a + b);
        }
        if evals % 2 == 1 {
            width_old = b - a;
        }
        let (f, df) = psi(cost, s, c, lo, hi, disk, bd, cand);
        evals += 1;
        (t, ft, dft) = (cand, f, df);
        // Stop at the maximiser, or (strong-Wolfe style) at a point short of it where the slope
        // has dropped tenfold: g has then risen and exact root finding is not worth the trials.
        if f.abs() <= LS_TOL * psi0 || (f >= 0.0 && f <= 0.1 * psi0) {
            converged = true;
            break;
        }
        if f > 0.0 {
            if last_side == 1 {
                fb *= 0.5;
            }
            (a, fa, last_side) = (t, f, 1);
        } else {
            if last_side == -1 {
                fa *= 0.5;
            }
            (b, fb, last_side) = (t, f, -1);
        }
        if b - a <= 1e-15 * b {
            break;
        }
    }
    // Prefer a point that has not passed the maximum: g is then guaranteed not to decrease.
    if !converged && ft < 0.0 && a > 0.0 {
        t = a;
    }
    (t, evals)
}

/// Farkas test along `d` with `c = Aᵀd`: `bᵀd − σ_box(c) > 0` means no box point satisfies
/// `A x = b`, and the residual of any box point is at least that value over `‖d‖₁`.
fn certificate(prob: &Problem, d: &[f64], c: &[f64], st: Settings, b_inf: f64) -> bool {
    let d1: f64 = d.iter().map(|v| v.abs()).sum();
    if !(d1.is_finite() && d1 > 0.0) {
        return false;
    }
    let mut val = dot(prob.b, d);
    let mut mag = val.abs();
    if let Some(dk) = prob.disk {
        // The disk's support function: radius · |c_pair|.
        let v = dk.radius * c[dk.first].hypot(c[dk.first + 1]);
        val -= v;
        mag += v;
    }
    for (i, ((&ci, &l), &u)) in c[..prob.n]
        .iter()
        .zip(prob.lower)
        .zip(prob.upper)
        .enumerate()
    {
        if Disk::holds_var(prob.disk, i) {
            continue;
        }
        let bound = if ci > 0.0 {
            u
        } else if ci < 0.0 {
            l
        } else {
            continue;
        };
        if !bound.is_finite() {
            return false;
        }
        val -= ci * bound;
        mag += (ci * bound).abs();
    }
    let rounding = 64.0 * f64::EPSILON * mag;
    val - rounding > (st.tol_infeas_abs + st.tol_infeas_rel * b_inf) * d1
}

/// The certificates `d = ±e_j`: some `b_j` outside the range of row `j` over the box.
fn row_ranges_exclude_b(prob: &Problem, st: Settings, b_inf: f64) -> bool {
    let m = prob.m;
    let tol = st.tol_infeas_abs + st.tol_infeas_rel * b_inf;
    for j in 0..m {
        let (mut rmin, mut rmax, mut mag) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..prob.n {
            let aji = prob.a[i * m + j];
            if aji != 0.0 {
                let (p, q) = (aji * prob.lower[i], aji * prob.upper[i]);
                rmin += p.min(q);
                rmax += p.max(q);
                mag += p.abs().max(q.abs());
            }
        }
        let margin = tol + 64.0 * f64::EPSILON * mag;
        if prob.b[j] > rmax + margin || prob.b[j] < rmin - margin {
            return true;
        }
    }
    false
}

/// `e −= H y` for symmetric `H` stored as the lower triangle (column-major).
fn sym_lower_mul_sub(h: &[f64], m: usize, y: &[f64], e: &mut [f64]) {
    for k in 0..m {
        let col = &h[k * m..k * m + m];
        e[k] -= col[k] * y[k];
        for j in k + 1..m {
            e[j] -= col[j] * y[k];
            e[k] -= col[j] * y[j];
        }
    }
}

/// In-place Cholesky of the lower triangle of a column-major `m × m` matrix (entry (j, k) at
/// `h[k*m + j]`, j ≥ k), with `1/L_kk` stored on the diagonal. Returns false on a nonpositive
/// pivot. m ≤ ~20, so plain loops.
fn cholesky_factor(h: &mut [f64], m: usize) -> bool {
    for k in 0..m {
        let mut dkk = h[k * m + k];
        for p in 0..k {
            dkk -= h[p * m + k] * h[p * m + k];
        }
        if !(dkk.is_finite() && dkk > 0.0) {
            return false;
        }
        // The diagonal slot keeps 1/L_kk: the solves then multiply instead of divide.
        let inv = 1.0 / dkk.sqrt();
        h[k * m + k] = inv;
        for j in k + 1..m {
            let mut v = h[k * m + j];
            for p in 0..k {
                v -= h[p * m + j] * h[p * m + k];
            }
            h[k * m + j] = v * inv;
        }
    }
    true
}

/// Solves `L Lᵀ y = rhs` in place with the factor from [`cholesky_factor`].
fn cholesky_solve(l: &[f64], m: usize, y: &mut [f64]) {
    for k in 0..m {
        let mut v = y[k];
        for p in 0..k {
            v -= l[p * m + k] * y[p];
        }
        y[k] = v * l[k * m + k];
    }
    for k in (0..m).rev() {
        let mut v = y[k];
        for j in k + 1..m {
            v -= l[k * m + j] * y[j];
        }
        y[k] = v * l[k * m + k];
    }
}

/// The disk pair's Lagrangian minimiser for its `s = (g0, g1)` and its Jacobian (J11, J12,
/// J22): the radial projection of the isotropic cost's minimiser (see [`Disk`]).
#[inline]
fn disk_argmin<C: SeparableCost>(cost: &C, d: Disk, g0: f64, g1: f64) -> ([f64; 2], [f64; 3]) {
    let gn = (g0 * g0 + g1 * g1).sqrt();
    let (rho, drho) = cost.argmin(d.first, gn, 0.0, d.radius);
    if gn > 0.0 {
        let (e0, e1, t) = (g0 / gn, g1 / gn, rho / gn);
        let k = drho - t;
        (
            [rho * e0, rho * e1],
            [t + k * e0 * e0, k * e0 * e1, t + k * e1 * e1],
        )
    } else {
        ([0.0; 2], [drho, 0.0, drho])
    }
}

/// The cost at `x`, the disk pair's counted once as `f_first(|x_pair|)`.
fn objective<C: SeparableCost>(cost: &C, x: &[f64], disk: Option<Disk>) -> f64 {
    let mut v: f64 = (0..x.len())
        .filter(|&i| !Disk::holds_var(disk, i))
        .map(|i| cost.value(i, x[i]))
        .sum();
    if let Some(d) = disk {
        v += cost.value(d.first, x[d.first].hypot(x[d.first + 1]));
    }
    v
}

/// `r −= a x`, `row_abs += |a x|` for one column.
#[inline(always)]
fn subtract_column(r: &mut [f64], row_abs: &mut [f64], col: &[f64], x: f64) {
    if x != 0.0 {
        for ((rj, ra), &aj) in r.iter_mut().zip(row_abs.iter_mut()).zip(col) {
            let v = aj * x;
            *rj -= v;
            *ra += v.abs();
        }
    }
}

#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
