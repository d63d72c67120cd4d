//! IPOPT through its C interface (`coin/IpStdCInterface.h`, IPOPT 3.11).

use std::any::Any;
use std::ffi::{c_char, c_int, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::Problem;

/// The C interface: exactly what [`solve`] uses.
mod ffi {
    use std::ffi::{c_char, c_int, c_void};

    pub type Index = c_int;
    pub type Number = f64;
    pub type Bool = c_int;
    pub type UserDataPtr = *mut c_void;

    #[repr(C)]
    pub struct IpoptProblemInfo {
        _private: [u8; 0],
    }
    pub type IpoptProblem = *mut IpoptProblemInfo;

    pub type EvalF = extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
    pub type EvalGradF = extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
    pub type EvalG =
        extern "C" fn(Index, *mut Number, Bool, Index, *mut Number, UserDataPtr) -> Bool;
    pub type EvalJacG = extern "C" fn(
        Index,
        *mut Number,
        Bool,
        Index,
        Index,
        *mut Index,
        *mut Index,
        *mut Number,
        UserDataPtr,
    ) -> Bool;
    pub type EvalH = extern "C" fn(
        Index,
        *mut Number,
        Bool,
        Number,
        Index,
        *mut Number,
        Bool,
        Index,
        *mut Index,
        *mut Index,
        *mut Number,
        UserDataPtr,
    ) -> Bool;
    pub type IntermediateCb = extern "C" fn(
        Index,
        Index,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Index,
        UserDataPtr,
    ) -> Bool;

    // Linked by build.rs.
    extern "C" {
        #[allow(clippy::too_many_arguments)]
        pub fn CreateIpoptProblem(
            n: Index,
            x_l: *mut Number,
            x_u: *mut Number,
            m: Index,
            g_l: *mut Number,
            g_u: *mut Number,
            nele_jac: Index,
            nele_hess: Index,
            index_style: Index,
            eval_f: EvalF,
            eval_g: EvalG,
            eval_grad_f: EvalGradF,
            eval_jac_g: EvalJacG,
            eval_h: EvalH,
        ) -> IpoptProblem;
        pub fn FreeIpoptProblem(problem: IpoptProblem);
        pub fn AddIpoptStrOption(problem: IpoptProblem, key: *mut c_char, val: *mut c_char)
            -> Bool;
        pub fn AddIpoptNumOption(problem: IpoptProblem, key: *mut c_char, val: Number) -> Bool;
        pub fn AddIpoptIntOption(problem: IpoptProblem, key: *mut c_char, val: c_int) -> Bool;
        pub fn SetIntermediateCallback(problem: IpoptProblem, cb: IntermediateCb) -> Bool;
        /// Returns `enum ApplicationReturnStatus` (an `int`).
        #[allow(clippy::too_many_arguments)]
        pub fn IpoptSolve(
            problem: IpoptProblem,
            x: *mut Number,
            g: *mut Number,
            obj_val: *mut Number,
            mult_g: *mut Number,
            mult_x_l: *mut Number,
            mult_x_u: *mut Number,
            user_data: UserDataPtr,
        ) -> c_int;
    }
}

/// IPOPT's `mu_strategy`: how the barrier parameter is updated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MuStrategy {
    /// Fiacco–McCormick: decrease `mu` once each barrier problem is solved well enough.
    Monotone,
    /// Choose `mu` at every iteration (by the quality function; Nocedal, Wächter, Waltz 2009).
    Adaptive,
}

/// IPOPT's `nlp_scaling_method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NlpScaling {
    /// Scale the objective and each constraint so that its gradient at the start is at most
    /// `nlp_scaling_max_gradient` (100) in the max norm.
    GradientBased,
    /// No scaling.
    None,
}

/// The value of an IPOPT option.
#[derive(Clone, Debug, PartialEq)]
pub enum OptionValue {
    Str(String),
    Num(f64),
    Int(i32),
}

/// As a command line gives it: an integer, else a number, else a string (IPOPT tells an
/// integer option from a numeric one, so `3` is `Int` and `3.0` or `1e-3` are `Num`).
impl std::str::FromStr for OptionValue {
    type Err = std::convert::Infallible;
    fn from_str(v: &str) -> Result<Self, Self::Err> {
        Ok(if let Ok(i) = v.parse::<i32>() {
            OptionValue::Int(i)
        } else if let Ok(x) = v.parse::<f64>() {
            OptionValue::Num(x)
        } else {
            OptionValue::Str(v.into())
        })
    }
}

/// The solver's settings; each field is the IPOPT option named in its doc.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// `tol`: the desired relative tolerance of the (scaled) KKT conditions.
    pub tolerance: f64,
    /// `acceptable_tol`: a point meeting it for `acceptable_iter` (15) iterations in a row
    /// ends the solve as [`Status::SolvedToAcceptableLevel`].
    pub acceptable_tolerance: f64,
    /// `max_iter`.
    pub max_iterations: u32,
    /// `max_cpu_time` (CPU seconds); `None`: IPOPT's (1e6 s).
    pub max_cpu_time: Option<f64>,
    /// `print_level`, 0 (silent, and no banner: `sb yes`) to 12.
    pub print_level: i32,
    /// `limited_memory_max_history`: how many last steps the quasi-Newton Hessian keeps.
    pub limited_memory_max_history: u32,
    /// `mu_strategy`; `Adaptive` by default (IPOPT's is `monotone`). On the tests the two
    /// are close: HS71 and the double integrator on 40 nodes take fewer iterations adaptive,
    /// the double integrator on 50 to 100 nodes a few more.
    pub mu_strategy: MuStrategy,
    /// `nlp_scaling_method`.
    pub nlp_scaling: NlpScaling,
    /// Any other IPOPT option, set after the ones above (so one here overrides them).
    pub extra: Vec<(String, OptionValue)>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tolerance: 1e-8,
            acceptable_tolerance: 1e-6,
            max_iterations: 3000,
            max_cpu_time: None,
            print_level: 0,
            limited_memory_max_history: 6,
            mu_strategy: MuStrategy::Adaptive,
            nlp_scaling: NlpScaling::GradientBased,
            extra: Vec::new(),
        }
    }
}

/// How a solve ended: IPOPT's `ApplicationReturnStatus`, and what this crate detects itself.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    SolveSucceeded,
    SolvedToAcceptableLevel,
    InfeasibleProblemDetected,
    SearchDirectionBecomesTooSmall,
    DivergingIterates,
    UserRequestedStop,
    FeasiblePointFound,
    MaximumIterationsExceeded,
    RestorationFailed,
    ErrorInStepComputation,
    MaximumCpuTimeExceeded,
    NotEnoughDegreesOfFreedom,
    InvalidProblemDefinition,
    InvalidNumberDetected,
    UnrecoverableException,
    NonIpoptExceptionThrown,
    InsufficientMemory,
    InternalError,
    /// A status this binding does not know.
    Unknown(i32),
    /// IPOPT refused an option (its name and value), or, as IPOPT's own `Invalid_Option`,
    /// found an inconsistency between options at the solve.
    InvalidOption(String),
    /// The problem's sizes or Jacobian structure are inconsistent (what is wrong); IPOPT was
    /// not run.
    InvalidProblem(String),
    /// The problem panicked in a callback (the panic's message); the solve was stopped.
    Panicked(String),
}

impl Status {
    fn from_ipopt(code: c_int) -> Status {
        match code {
            0 => Status::SolveSucceeded,
            1 => Status::SolvedToAcceptableLevel,
            2 => Status::InfeasibleProblemDetected,
            3 => Status::SearchDirectionBecomesTooSmall,
            4 => Status::DivergingIterates,
            5 => Status::UserRequestedStop,
            6 => Status::FeasiblePointFound,
            -1 => Status::MaximumIterationsExceeded,
            -2 => Status::RestorationFailed,
            -3 => Status::ErrorInStepComputation,
            -4 => Status::MaximumCpuTimeExceeded,
            -10 => Status::NotEnoughDegreesOfFreedom,
            -11 => Status::InvalidProblemDefinition,
            -12 => Status::InvalidOption("IPOPT's Invalid_Option at the solve".into()),
            -13 => Status::InvalidNumberDetected,
            -100 => Status::UnrecoverableException,
            -101 => Status::NonIpoptExceptionThrown,
            -102 => Status::InsufficientMemory,
            -199 => Status::InternalError,
            other => Status::Unknown(other),
        }
    }

    /// Solved to `tolerance` (`Solve_Succeeded`).
    pub fn is_optimal(&self) -> bool {
        *self == Status::SolveSucceeded
    }

    /// Solved to `tolerance` or to `acceptable_tolerance`.
    pub fn is_acceptable(&self) -> bool {
        matches!(
            self,
            Status::SolveSucceeded | Status::SolvedToAcceptableLevel
        )
    }
}

/// How many times IPOPT called each evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Evaluations {
    pub objective: usize,
    pub objective_gradient: usize,
    pub constraints: usize,
    /// Jacobian values (the one structure call is not counted).
    pub jacobian: usize,
}

/// The end of a solve. Where IPOPT did not run (an invalid option or problem), `x` is the
/// initial point and the objective and multipliers are NaN.
#[derive(Clone, Debug)]
pub struct Solution {
    pub status: Status,
    /// The last iterate, length `n`.
    pub x: Vec<f64>,
    /// `f(x)`.
    pub objective: f64,
    /// `g(x)`, length `m`.
    pub constraints: Vec<f64>,
    /// The multipliers of the constraints, length `m` (IPOPT's sign: the Lagrangian is
    /// `f + λᵀg`).
    pub constraint_multipliers: Vec<f64>,
    /// IPOPT's iteration count at the end (from the intermediate callback).
    pub iterations: usize,
    pub evaluations: Evaluations,
    /// Wall time of `IpoptSolve`.
    pub solve_time: Duration,
}

/// What the callbacks get through `user_data`.
struct Data<'a, P> {
    problem: &'a mut P,
    n: usize,
    m: usize,
    structure: Vec<(usize, usize)>,
    panic: Option<String>,
    iterations: usize,
    evaluations: Evaluations,
}

fn panic_message(payload: Box<dyn Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// Runs `f` on the data behind `user_data`, catching a panic (recorded; `false` to IPOPT).
/// Once a callback has panicked, every later one returns `false` without calling the problem.
///
/// # Safety
/// `user_data` is the `Data<P>` that [`solve`] gave `IpoptSolve`.
unsafe fn guarded<P: Problem>(
    user_data: ffi::UserDataPtr,
    f: impl FnOnce(&mut Data<P>) -> bool,
) -> ffi::Bool {
    let data = &mut *(user_data as *mut Data<P>);
    if data.panic.is_some() {
        return 0;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *data))) {
        Ok(ok) => ok as ffi::Bool,
        Err(payload) => {
            data.panic = Some(panic_message(payload));
            0
        }
    }
}

/// # Safety
/// `ptr` is valid for `len` numbers (or `len` is 0).
unsafe fn slice<'a>(ptr: *const f64, len: usize) -> &'a [f64] {
    if len == 0 {
        &[]
    } else {
        std::slice::from_raw_parts(ptr, len)
    }
}

/// # Safety
/// `ptr` is valid for `len` numbers (or `len` is 0).
unsafe fn slice_mut<'a>(ptr: *mut f64, len: usize) -> &'a mut [f64] {
    if len == 0 {
        &mut []
    } else {
        std::slice::from_raw_parts_mut(ptr, len)
    }
}

extern "C" fn eval_f<P: Problem>(
    _n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    obj: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    unsafe {
        guarded::<P>(user_data, |d| {
            d.evaluations.objective += 1;
            match d.problem.objective(slice(x, d.n), new_x != 0) {
                Some(f) => {
                    *obj = f;
                    true
                }
                None => false,
            }
        })
    }
}

extern "C" fn eval_grad_f<P: Problem>(
    _n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    grad: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    unsafe {
        guarded::<P>(user_data, |d| {
            d.evaluations.objective_gradient += 1;
            d.problem
                .objective_gradient(slice(x, d.n), new_x != 0, slice_mut(grad, d.n))
        })
    }
}

extern "C" fn eval_g<P: Problem>(
    _n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    _m: ffi::Index,
    g: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    unsafe {
        guarded::<P>(user_data, |d| {
            d.evaluations.constraints += 1;
            d.problem
                .constraints(slice(x, d.n), new_x != 0, slice_mut(g, d.m))
        })
    }
}

#[allow(clippy::too_many_arguments)]
extern "C" fn eval_jac_g<P: Problem>(
    _n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    _m: ffi::Index,
    _nele_jac: ffi::Index,
    rows: *mut ffi::Index,
    cols: *mut ffi::Index,
    values: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    unsafe {
        guarded::<P>(user_data, |d| {
            let nnz = d.structure.len();
            if values.is_null() {
                // The structure (checked in range by `solve`), 0-based.
                for (k, &(i, j)) in d.structure.iter().enumerate() {
                    *rows.add(k) = i as ffi::Index;
                    *cols.add(k) = j as ffi::Index;
                }
                true
            } else {
                d.evaluations.jacobian += 1;
                d.problem
                    .jacobian_values(slice(x, d.n), new_x != 0, slice_mut(values, nnz))
            }
        })
    }
}

/// Never called: the Hessian is `limited-memory`.
#[allow(clippy::too_many_arguments)]
extern "C" fn eval_h(
    _n: ffi::Index,
    _x: *mut ffi::Number,
    _new_x: ffi::Bool,
    _obj_factor: ffi::Number,
    _m: ffi::Index,
    _lambda: *mut ffi::Number,
    _new_lambda: ffi::Bool,
    _nele_hess: ffi::Index,
    _rows: *mut ffi::Index,
    _cols: *mut ffi::Index,
    _values: *mut ffi::Number,
    _user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    0
}

/// Counts the iterations; stops the solve (`false`) once a callback has panicked.
#[allow(clippy::too_many_arguments)]
extern "C" fn intermediate<P: Problem>(
    _alg_mod: ffi::Index,
    iter_count: ffi::Index,
    _obj_value: ffi::Number,
    _inf_pr: ffi::Number,
    _inf_du: ffi::Number,
    _mu: ffi::Number,
    _d_norm: ffi::Number,
    _regularization_size: ffi::Number,
    _alpha_du: ffi::Number,
    _alpha_pr: ffi::Number,
    _ls_trials: ffi::Index,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    unsafe {
        guarded::<P>(user_data, |d| {
            d.iterations = iter_count.max(0) as usize;
            true
        })
    }
}

/// Frees the IPOPT problem on every path.
struct Guard(ffi::IpoptProblem);

impl Drop for Guard {
    fn drop(&mut self) {
        unsafe { ffi::FreeIpoptProblem(self.0) }
    }
}

impl Guard {
    fn set(&self, name: &str, value: &OptionValue) -> Result<(), String> {
        let refused = || format!("{name} = {value:?}");
        let key = CString::new(name).map_err(|_| refused())?;
        let key = key.as_ptr() as *mut c_char;
        let ok = unsafe {
            match value {
                OptionValue::Str(s) => {
                    let val = CString::new(s.as_str()).map_err(|_| refused())?;
                    ffi::AddIpoptStrOption(self.0, key, val.as_ptr() as *mut c_char)
                }
                OptionValue::Num(v) => ffi::AddIpoptNumOption(self.0, key, *v),
                OptionValue::Int(v) => ffi::AddIpoptIntOption(self.0, key, *v as c_int),
            }
        };
        if ok != 0 {
            Ok(())
        } else {
            Err(refused())
        }
    }
}

fn options(settings: &Settings) -> Vec<(String, OptionValue)> {
    use OptionValue::*;
    let s = |v: &str| Str(v.to_string());
    let int = |v: u32| Int(v.min(i32::MAX as u32) as i32);
    let mut o = vec![
        ("print_level".to_string(), Int(settings.print_level)),
        (
            "sb".into(),
            s(if settings.print_level == 0 {
                "yes"
            } else {
                "no"
            }),
        ),
        ("hessian_approximation".into(), s("limited-memory")),
        ("tol".into(), Num(settings.tolerance)),
        ("acceptable_tol".into(), Num(settings.acceptable_tolerance)),
        ("max_iter".into(), int(settings.max_iterations)),
        (
            "limited_memory_max_history".into(),
            int(settings.limited_memory_max_history),
        ),
        (
            "mu_strategy".into(),
            s(match settings.mu_strategy {
                MuStrategy::Monotone => "monotone",
                MuStrategy::Adaptive => "adaptive",
            }),
        ),
        (
            "nlp_scaling_method".into(),
            s(match settings.nlp_scaling {
                NlpScaling::GradientBased => "gradient-based",
                NlpScaling::None => "none",
            }),
        ),
    ];
    if let Some(t) = settings.max_cpu_time {
        o.push(("max_cpu_time".into(), Num(t)));
    }
    o.extend(settings.extra.iter().cloned());
    o
}

/// Debian's IPOPT factorizes with sequential MUMPS, whose Fortran state is global: one solve
/// at a time in the process.
static SOLVING: Mutex<()> = Mutex::new(());

/// Solves `problem` from its initial point by IPOPT, with a limited-memory Hessian. Never
/// panics on the problem's account: a panic in a callback ends the solve as
/// [`Status::Panicked`].
pub fn solve<P: Problem>(problem: &mut P, settings: &Settings) -> Solution {
    let n = problem.n_variables();
    let m = problem.n_constraints();
    let mut x = vec![0.0; n];
    let mut solution = Solution {
        status: Status::SolveSucceeded,
        x: Vec::new(),
        objective: f64::NAN,
        constraints: vec![f64::NAN; m],
        constraint_multipliers: vec![f64::NAN; m],
        iterations: 0,
        evaluations: Evaluations::default(),
        solve_time: Duration::ZERO,
    };
    let fail = |mut solution: Solution, x: Vec<f64>, status| {
        solution.status = status;
        solution.x = x;
        solution
    };

    // Everything the problem says before the solve, with its panics caught too.
    let setup = catch_unwind(AssertUnwindSafe(|| {
        let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
        let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
        problem.variable_bounds(&mut xl, &mut xu);
        problem.constraint_bounds(&mut gl, &mut gu);
        problem.initial_point(&mut x);
        (xl, xu, gl, gu, problem.jacobian_structure())
    }));
    let (mut xl, mut xu, mut gl, mut gu, structure) = match setup {
        Ok(s) => s,
        Err(payload) => return fail(solution, x, Status::Panicked(panic_message(payload))),
    };
    let nnz = structure.len();
    let invalid = if n == 0 {
        Some("no variables".to_string())
    } else if n > c_int::MAX as usize || m > c_int::MAX as usize || nnz > c_int::MAX as usize {
        Some(format!(
            "too large for IPOPT's int: n {n}, m {m}, {nnz} Jacobian entries"
        ))
    } else if m > 0 && nnz == 0 {
        Some(format!("{m} constraints and an empty Jacobian structure"))
    } else {
        structure
            .iter()
            .enumerate()
            .find(|(_, &(i, j))| i >= m || j >= n)
            .map(|(k, &(i, j))| {
                format!("Jacobian entry {k} at ({i}, {j}), outside {m} rows and {n} columns")
            })
    };
    if let Some(why) = invalid {
        return fail(solution, x, Status::InvalidProblem(why));
    }

    let _solving = SOLVING.lock().unwrap_or_else(|e| e.into_inner());
    let raw = unsafe {
        ffi::CreateIpoptProblem(
            n as ffi::Index,
            xl.as_mut_ptr(),
            xu.as_mut_ptr(),
            m as ffi::Index,
            gl.as_mut_ptr(),
            gu.as_mut_ptr(),
            nnz as ffi::Index,
            0,
            0,
            eval_f::<P>,
            eval_g::<P>,
            eval_grad_f::<P>,
            eval_jac_g::<P>,
            eval_h,
        )
    };
    if raw.is_null() {
        return fail(solution, x, Status::InvalidProblemDefinition);
    }
    let ipopt = Guard(raw);
    for (name, value) in options(settings) {
        if let Err(what) = ipopt.set(&name, &value) {
            return fail(solution, x, Status::InvalidOption(what));
        }
    }
    if unsafe { ffi::SetIntermediateCallback(ipopt.0, intermediate::<P>) } == 0 {
        return fail(solution, x, Status::InternalError);
    }

    let mut data = Data {
        problem,
        n,
        m,
        structure,
        panic: None,
        iterations: 0,
        evaluations: Evaluations::default(),
    };
    let (mut mult_xl, mut mult_xu) = (vec![0.0; n], vec![0.0; n]);
    let start = Instant::now();
    let code = unsafe {
        ffi::IpoptSolve(
            ipopt.0,
            x.as_mut_ptr(),
            solution.constraints.as_mut_ptr(),
            &mut solution.objective,
            solution.constraint_multipliers.as_mut_ptr(),
            mult_xl.as_mut_ptr(),
            mult_xu.as_mut_ptr(),
            &mut data as *mut Data<P> as *mut c_void,
        )
    };
    solution.solve_time = start.elapsed();
    drop(ipopt);
    solution.status = match data.panic.take() {
        Some(message) => Status::Panicked(message),
        None => Status::from_ipopt(code),
    };
    solution.x = x;
    solution.iterations = data.iterations;
    solution.evaluations = data.evaluations;
    solution
}
