//! Optimisation kernels: the static optimisation's QP, and the linear programs' reference.
//!
//! - [`DualSolver`]: the per-step static-optimisation kernel, an exact dual Newton method on
//!   the equality multipliers; allocation-free after construction, warm-started.
//! - [`cost`]: the separable strictly convex costs it accepts (`w x²`, `w |x|^p`, or your own).
//! - [`reference`]: the same problem through Clarabel (interior point), for tests and benches.
//! - [`simplex`]: the warm-started bounded dual simplex of the capacity LPs; it reports the
//!   same [`Status`] and [`SolveInfo`] as the dual kernel.
//! - [`lp`]: linear programs through Clarabel: the reference of criterion 4's min-max and of the
//!   capacity LPs are tested against, with the box-only fast path.
//! - [`minmax`]: the level of criterion 4's min-max (a Newton iteration of warm simplex
//!   LPs), exact and allocation-free.
//! - [`box_lsq`]: least squares in three boxed variables, exact by its faces (the
//!   minimal-joint-torque foot force).
//! - [`ode`]: the error-controlled Dormand-Prince 5(4) integrator of the forward simulation,
//!   over one communication step, allocation-free.
//!
//! ```
//! use myofmu::solver::{DualSolver, Problem, QuadraticCost, Settings, Status};
//!
//! // Two muscles (activations in [0, 1]) and a reserve on one coordinate:
//! // minimise a1² + a2² + r²  s.t.  40 a1 + 25 a2 + r = 30 N m.
//! let a = [40.0, 25.0, 1.0]; // column-major 1 × 3
//! let (lower, upper) = ([0.0, 0.0, -100.0], [1.0, 1.0, 100.0]);
//! let w = [1.0; 3];
//! let mut solver = DualSolver::new(3, 1, Settings::default()).unwrap(); // once, sized for the model
//! let prob = Problem::new(1, 3, &a, &[30.0], &lower, &upper);
//! assert_eq!(solver.solve(&prob, &QuadraticCost::new(&w)), Status::Solved);
//! let x = solver.x();
//! assert!((40.0 * x[0] + 25.0 * x[1] + x[2] - 30.0).abs() < 1e-9);
//! // Next step: new data, same workspace; the multipliers carry over.
//! let prob = Problem::new(1, 3, &a, &[31.0], &lower, &upper);
//! solver.solve(&prob, &QuadraticCost::new(&w));
//! assert!(solver.info().warm_started);
//! ```

pub mod box_lsq;
pub mod cost;
pub mod dual;
pub mod generators;
pub mod lp;
pub mod minmax;
pub mod ode;
pub mod reference;
pub mod settings;
pub mod simplex;

pub use cost::{PowerCost, QuadraticCost, SeparableCost};
pub use dual::{Disk, DualSolver, Problem};
pub use ode::{DormandPrince, OdeInfo, OdeSettings, OdeStatus, OdeSystem};
pub use settings::{Settings, SolveInfo, Status};
