//! Sparse nonlinear programs and their solution by IPOPT (Wächter and Biegler 2006).
//!
//! A program is `min f(x)` subject to `x_l <= x <= x_u` and `g_l <= g(x) <= g_u` (equality
//! where `g_l == g_u`), with a sparse constraint Jacobian whose structure is fixed. The
//! Hessian of the Lagrangian is IPOPT's limited-memory quasi-Newton approximation, so a
//! program gives first derivatives only. Nothing here knows of legs or muscles.
mod problem;

pub use problem::Problem;
