//! Sparse nonlinear programs and their solution by IPOPT (Wächter and Biegler 2006).
//!
//! A program is `min f(x)` subject to `x_l <= x <= x_u` and `g_l <= g(x) <= g_u` (equality
//! where `g_l == g_u`), with a sparse constraint Jacobian whose structure is fixed. Nothing
//! here knows of legs or muscles.
//!
//! # The Hessian
//! [`solve`] always sets `hessian_approximation limited-memory`: the Hessian of the
//! Lagrangian is IPOPT's L-BFGS approximation from the last
//! [`Settings::limited_memory_max_history`] steps, so a [`Problem`] gives first derivatives
//! only (the objective's gradient and the constraints' sparse Jacobian). The price is
//! convergence that is superlinear at best rather than quadratic, so more iterations than
//! with an exact Hessian, and a dense quasi-Newton term where the exact Hessian of a
//! collocation would be block sparse.
//!
//! # Why IPOPT's C interface is bound here
//! The system's IPOPT is Debian's `coinor-libipopt-dev` (3.11.9; `scripts/setup.sh`
//! installs it), found by pkg-config in `build.rs`. The crates.io `ipopt` crate does not
//! build against it: its `ipopt-sys` 0.6 needs cmake, and finding Debian's `libipopt.a` it
//! links IPOPT and then every dependency statically, which fails on LAPACK. The C interface
//! (`coin/IpStdCInterface.h`: `CreateIpoptProblem`, `AddIpopt*Option`,
//! `SetIntermediateCallback`, `IpoptSolve`, `FreeIpoptProblem`) is small and stable, so
//! `ipopt.rs` declares just those functions and links the shared library.
//!
//! Solves are serialized within a process (a lock in [`solve`]): Debian's IPOPT factorizes
//! with sequential MUMPS, whose state is global.
mod ipopt;
mod problem;

pub use ipopt::{
    solve, Evaluations, MuStrategy, NlpScaling, OptionValue, Settings, Solution, Status,
};
pub use problem::Problem;
