//! What a nonlinear program gives its solver.

/// `min f(x)` s.t. `x_l <= x <= x_u`, `g_l <= g(x) <= g_u`. Indices are 0-based. Every
/// evaluation returns `false` (or `None`) where it cannot be evaluated at `x` (the solver then
/// shortens its step); `new_x` is `true` when `x` differs from the last call's, so a program
/// may cache what the objective, constraints and Jacobian share.
pub trait Problem {
    /// Number of variables `n`.
    fn n_variables(&self) -> usize;
    /// Number of constraints `m`.
    fn n_constraints(&self) -> usize;
    /// Bounds of the variables (`f64::INFINITY` for none), each of length `n`.
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Bounds of the constraints, each of length `m`.
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// The starting point, length `n`.
    fn initial_point(&self, x: &mut [f64]);
    /// `f(x)`.
    fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64>;
    /// `∇f(x)`, length `n`.
    fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool;
    /// `g(x)`, length `m`.
    fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool;
    /// The Jacobian's structure: (row, column) of each entry that may be nonzero, in the
    /// order [`Problem::jacobian_values`] fills them. Called once.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// The Jacobian's entries at `x`, in the structure's order.
    fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool;
}
