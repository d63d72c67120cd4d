//! Hock–Schittkowski problem 71, IPOPT's own example: the optimum is 17.0140173 at
//! (1, 4.7429994, 3.8211503, 1.3794082).
use myofmu_nlp::{solve, MuStrategy, Problem, Settings, Status};

struct Hs071;

impl Problem for Hs071 {
    fn n_variables(&self) -> usize {
        4
    }
    fn n_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(1.0);
        upper.fill(5.0);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&[25.0, 40.0]);
        upper.copy_from_slice(&[f64::INFINITY, 40.0]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[1.0, 5.0, 5.0, 1.0]);
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        Some(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2])
    }
    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        grad[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
        grad[1] = x[0] * x[3];
        grad[2] = x[0] * x[3] + 1.0;
        grad[3] = x[0] * (x[0] + x[1] + x[2]);
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        g[0] = x.iter().product();
        g[1] = x.iter().map(|v| v * v).sum();
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..2).flat_map(|i| (0..4).map(move |j| (i, j))).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        for j in 0..4 {
            values[j] = (0..4).filter(|&k| k != j).map(|k| x[k]).product();
            values[4 + j] = 2.0 * x[j];
        }
        true
    }
}

#[test]
fn hs071_reaches_the_known_optimum() {
    let solution = solve(&mut Hs071, &Settings::default());
    check(&solution);
    let monotone = Settings {
        mu_strategy: MuStrategy::Monotone,
        ..Settings::default()
    };
    check(&solve(&mut Hs071, &monotone));
}

fn check(solution: &myofmu_nlp::Solution) {
    println!(
        "HS71: {:?}, objective {:.10}, {} iterations, {:?}, {:?}",
        solution.status,
        solution.objective,
        solution.iterations,
        solution.evaluations,
        solution.solve_time
    );
    assert_eq!(solution.status, Status::SolveSucceeded);
    assert!(solution.status.is_optimal());
    assert!(
        (solution.objective - 17.0140173).abs() < 1e-6,
        "{}",
        solution.objective
    );
    let expected = [1.0, 4.7429994, 3.8211503, 1.3794082];
    for (x, e) in solution.x.iter().zip(expected) {
        assert!((x - e).abs() < 1e-6, "{:?}", solution.x);
    }
    // Both constraints are active, g = (25, 40).
    assert!((solution.constraints[0] - 25.0).abs() < 1e-6);
    assert!((solution.constraints[1] - 40.0).abs() < 1e-6);
    assert!(solution
        .constraint_multipliers
        .iter()
        .all(|l| l.is_finite() && *l != 0.0));
    assert!(solution.iterations > 0);
    assert!(solution.evaluations.objective > 0 && solution.evaluations.jacobian > 0);
}
