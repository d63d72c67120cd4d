//! Solves that do not succeed end in a `Status`, never in an abort.
use myofmu_nlp::{solve, OptionValue, Problem, Settings, Status};

/// `min (x - 1)² + (y - 2)²` s.t. `x + y = 1` (optimum (0, 1)), or, `infeasible`, s.t.
/// `x² + y² <= 1` and `x + y >= 3`; it panics at its objective evaluation `panic_at`.
struct Small {
    infeasible: bool,
    panic_at: Option<usize>,
    evaluations: usize,
}

impl Small {
    fn new() -> Self {
        Small {
            infeasible: false,
            panic_at: None,
            evaluations: 0,
        }
    }
}

impl Problem for Small {
    fn n_variables(&self) -> usize {
        2
    }
    fn n_constraints(&self) -> usize {
        if self.infeasible {
            2
        } else {
            1
        }
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(-f64::INFINITY);
        upper.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        if self.infeasible {
            lower.copy_from_slice(&[-f64::INFINITY, 3.0]);
            upper.copy_from_slice(&[1.0, f64::INFINITY]);
        } else {
            lower[0] = 1.0;
            upper[0] = 1.0;
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.5, 0.5]);
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        self.evaluations += 1;
        if Some(self.evaluations) == self.panic_at {
            panic!("objective evaluation {}", self.evaluations);
        }
        Some((x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2))
    }
    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        grad.copy_from_slice(&[2.0 * (x[0] - 1.0), 2.0 * (x[1] - 2.0)]);
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        if self.infeasible {
            g.copy_from_slice(&[x[0] * x[0] + x[1] * x[1], x[0] + x[1]]);
        } else {
            g[0] = x[0] + x[1];
        }
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.n_constraints())
            .flat_map(|i| [(i, 0), (i, 1)])
            .collect()
    }
    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        if self.infeasible {
            values.copy_from_slice(&[2.0 * x[0], 2.0 * x[1], 1.0, 1.0]);
        } else {
            values.copy_from_slice(&[1.0, 1.0]);
        }
        true
    }
}

#[test]
fn the_small_problem_is_solved() {
    let solution = solve(&mut Small::new(), &Settings::default());
    assert!(solution.status.is_optimal(), "{:?}", solution.status);
    assert!((solution.x[0]).abs() < 1e-7 && (solution.x[1] - 1.0).abs() < 1e-7);
    // The Lagrangian's stationarity: 2 (x - 1) + λ = 0 at x = 0.
    assert!((solution.constraint_multipliers[0] - 2.0).abs() < 1e-7);
}

#[test]
fn a_panic_in_a_callback_is_a_status() {
    for panic_at in [1, 3] {
        let mut problem = Small {
            panic_at: Some(panic_at),
            ..Small::new()
        };
        let solution = solve(&mut problem, &Settings::default());
        assert_eq!(
            solution.status,
            Status::Panicked(format!("objective evaluation {panic_at}"))
        );
        assert!(!solution.status.is_optimal());
        // The problem is not called again once it has panicked.
        assert_eq!(problem.evaluations, panic_at);
    }
    // And the solver is usable afterwards.
    assert!(solve(&mut Small::new(), &Settings::default())
        .status
        .is_optimal());
}

#[test]
fn a_panic_before_the_solve_is_a_status() {
    struct NoBounds;
    impl Problem for NoBounds {
        fn n_variables(&self) -> usize {
            1
        }
        fn n_constraints(&self) -> usize {
            0
        }
        fn variable_bounds(&self, _: &mut [f64], _: &mut [f64]) {
            panic!("no bounds")
        }
        fn constraint_bounds(&self, _: &mut [f64], _: &mut [f64]) {}
        fn initial_point(&self, _: &mut [f64]) {}
        fn objective(&mut self, _: &[f64], _: bool) -> Option<f64> {
            Some(0.0)
        }
        fn objective_gradient(&mut self, _: &[f64], _: bool, _: &mut [f64]) -> bool {
            true
        }
        fn constraints(&mut self, _: &[f64], _: bool, _: &mut [f64]) -> bool {
            true
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            Vec::new()
        }
        fn jacobian_values(&mut self, _: &[f64], _: bool, _: &mut [f64]) -> bool {
            true
        }
    }
    let solution = solve(&mut NoBounds, &Settings::default());
    assert_eq!(solution.status, Status::Panicked("no bounds".into()));
}

#[test]
fn an_option_ipopt_does_not_know_is_an_error_naming_it() {
    let settings = Settings {
        extra: vec![("no_such_option".into(), OptionValue::Num(1.0))],
        ..Settings::default()
    };
    let solution = solve(&mut Small::new(), &settings);
    match &solution.status {
        Status::InvalidOption(what) => assert!(what.contains("no_such_option"), "{what}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(solution.iterations, 0);
    assert_eq!(solution.x, [0.5, 0.5]);
}

#[test]
fn an_option_value_ipopt_refuses_is_an_error_naming_it() {
    for (name, value) in [
        ("mu_strategy", OptionValue::Str("sideways".into())),
        ("max_iter", OptionValue::Int(-1)),
        // An option of another type.
        ("tol", OptionValue::Str("small".into())),
    ] {
        let settings = Settings {
            extra: vec![(name.into(), value)],
            ..Settings::default()
        };
        match solve(&mut Small::new(), &settings).status {
            Status::InvalidOption(what) => assert!(what.starts_with(name), "{what}"),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn an_infeasible_problem_is_detected() {
    let mut problem = Small {
        infeasible: true,
        ..Small::new()
    };
    let solution = solve(&mut problem, &Settings::default());
    assert_eq!(solution.status, Status::InfeasibleProblemDetected);
    assert!(!solution.status.is_acceptable());
    // It stops at a point of least infeasibility, on the line x = y.
    assert!(
        (solution.x[0] - solution.x[1]).abs() < 1e-3,
        "{:?}",
        solution.x
    );
}

#[test]
fn the_iteration_limit_is_a_status() {
    let settings = Settings {
        max_iterations: 2,
        ..Settings::default()
    };
    let mut problem = Small {
        infeasible: true,
        ..Small::new()
    };
    let solution = solve(&mut problem, &settings);
    assert_eq!(solution.status, Status::MaximumIterationsExceeded);
    assert_eq!(solution.iterations, 2);
}
