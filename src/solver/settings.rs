//! Settings, status and result-info types shared by the solvers in this module, in the style of
//! Clarabel.rs (explicit settings struct, status enum, info with iterations and residuals).

/// Outcome of a solve. `Unsolved` until the first call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Status {
    #[default]
    Unsolved,
    /// Converged to the requested tolerances.
    Solved,
    /// Converged only to a reduced accuracy (reported by the Clarabel-based helpers).
    AlmostSolved,
    /// Iteration limit reached; the last iterate is still returned.
    MaxIterations,
    /// No point satisfies `A x = b` within the box (a Farkas certificate was found).
    Infeasible,
    /// The objective is unbounded (linear programs with an infinite bound only).
    Unbounded,
    /// Factorisation failure or non-finite data/iterates.
    NumericalError,
    /// Dimensions, weights, exponent or bounds are inconsistent; nothing was solved.
    InvalidInput,
}

impl Status {
    pub fn is_solved(self) -> bool {
        matches!(self, Status::Solved | Status::AlmostSolved)
    }
}

/// Settings of the dual static-optimisation kernel ([`super::DualSolver`]).
///
/// Termination is on the equality residual only: every iterate `x(λ)` is the exact minimiser of
/// the Lagrangian over the box, so stationarity, bounds and complementarity hold by construction
/// and `‖A x − b‖∞` is the whole KKT error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Maximum number of Newton steps on the multipliers.
    pub max_iter: u32,
    /// Absolute tolerance on `‖A x − b‖∞`, in the units of `b` (N m for joint torques).
    pub tol_feas_abs: f64,
    /// Relative tolerance on `‖A x − b‖∞`, scaled by `max(‖b‖∞, max_j Σ_i |A_ji x_i|)`.
    pub tol_feas_rel: f64,
    /// Infeasibility is declared on a Farkas direction `d`: `bᵀd − σ_box(Aᵀd) > (tol_infeas_abs
    /// + tol_infeas_rel·‖b‖∞)·‖d‖₁` (after a rounding guard). The left side over `‖d‖₁` is a
    /// lower bound on `‖A x − b‖∞` for every box point, so this says "no point in the box gets
    /// closer to `b` than the tolerance", in the units of `b`.
    pub tol_infeas_abs: f64,
    pub tol_infeas_rel: f64,
    /// Tikhonov shift of the Newton matrix, relative to its largest diagonal entry. Keeps the
    /// step defined when rows of `A` are (nearly) dependent on the free variables.
    pub reg_rel: f64,
    /// Maximum evaluations of the 1-D line-search derivative per Newton step.
    pub max_linesearch: u32,
    /// Start from the previous solve's multipliers (when the problem shape is unchanged).
    pub warm_start: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iter: 50,
            tol_feas_abs: 1e-10,
            tol_feas_rel: 1e-13,
            tol_infeas_abs: 1e-9,
            tol_infeas_rel: 1e-10,
            reg_rel: 1e-15,
            max_linesearch: 30,
            warm_start: true,
        }
    }
}

impl Settings {
    /// Checks ranges; returns a description of the first bad field.
    pub fn validate(&self) -> Result<(), &'static str> {
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if self.max_iter == 0 {
            return Err("max_iter must be positive");
        }
        if !(nonneg(self.tol_feas_abs) && nonneg(self.tol_feas_rel)) {
            return Err("feasibility tolerances must be finite and nonnegative");
        }
        if self.tol_feas_abs == 0.0 && self.tol_feas_rel == 0.0 {
            return Err("at least one feasibility tolerance must be positive");
        }
        if !(nonneg(self.tol_infeas_abs) && nonneg(self.tol_infeas_rel)) {
            return Err("infeasibility tolerances must be finite and nonnegative");
        }
        if !(nonneg(self.reg_rel) && self.reg_rel < 1.0) {
            return Err("reg_rel must be in [0, 1)");
        }
        if self.max_linesearch == 0 {
            return Err("max_linesearch must be positive");
        }
        Ok(())
    }
}

/// What a solve did, filled by every call.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveInfo {
    pub status: Status,
    /// Newton steps (kernel) or interior-point iterations (Clarabel helpers).
    pub iterations: u32,
    /// Derivative evaluations spent in line searches (dual Newton kernel only).
    pub linesearch_evals: u32,
    /// `‖A x − b‖∞` at the returned point, in the units of `b` (0 from the simplex, which
    /// accepts a point only within its primal tolerance).
    pub primal_residual: f64,
    /// Objective value at the returned point.
    pub objective: f64,
    /// Whether the solve started from the previous multipliers.
    pub warm_started: bool,
}
