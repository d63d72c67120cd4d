//! A program shaped like optimal control's: the minimum-time double integrator `x'' = u`,
//! `|u| <= 1`, from rest at 0 to rest at 1, by trapezoidal collocation with a free final
//! time. The continuous optimum is bang-bang (`u = 1`, then `-1` from `t = 1`), `t_f = 2`.
use std::cell::Cell;

use myofmu_nlp::{solve, MuStrategy, Problem, Settings, Status};

/// `nodes` nodes of `(p, v, u)`, interleaved, then `t_f`; constraints `2k` (position) and
/// `2k + 1` (velocity) are interval `k`'s trapezoidal defects. The Jacobian's entries are
/// given in a scrambled order (a stride through the natural one) to check that the solver
/// takes the structure's order, not a sorted one.
struct DoubleIntegrator {
    nodes: usize,
    structure_calls: Cell<usize>,
}

impl DoubleIntegrator {
    fn new(nodes: usize) -> Self {
        DoubleIntegrator {
            nodes,
            structure_calls: Cell::new(0),
        }
    }
    fn t_f(&self) -> usize {
        3 * self.nodes
    }
    /// The Jacobian's (row, column, value) in the natural order.
    fn entries(&self, x: &[f64]) -> Vec<(usize, usize, f64)> {
        let c = 1.0 / (2.0 * (self.nodes - 1) as f64);
        let t = x[self.t_f()];
        let mut e = Vec::new();
        for k in 0..self.nodes - 1 {
            let (a, b) = (3 * k, 3 * (k + 1));
            // p[k+1] - p[k] - c t (v[k] + v[k+1])
            e.push((2 * k, a, -1.0));
            e.push((2 * k, b, 1.0));
            e.push((2 * k, a + 1, -c * t));
            e.push((2 * k, b + 1, -c * t));
            e.push((2 * k, self.t_f(), -c * (x[a + 1] + x[b + 1])));
            // v[k+1] - v[k] - c t (u[k] + u[k+1])
            e.push((2 * k + 1, a + 1, -1.0));
            e.push((2 * k + 1, b + 1, 1.0));
            e.push((2 * k + 1, a + 2, -c * t));
            e.push((2 * k + 1, b + 2, -c * t));
            e.push((2 * k + 1, self.t_f(), -c * (x[a + 2] + x[b + 2])));
        }
        e
    }
    /// The scrambled order: entry `i` is the natural one `s i mod nnz`, `s` the first
    /// stride from 7 prime to `nnz` (a stride sharing a factor with `nnz` would repeat
    /// entries, which IPOPT sums).
    fn order(&self) -> impl Iterator<Item = usize> {
        fn gcd(a: usize, b: usize) -> usize {
            if b == 0 {
                a
            } else {
                gcd(b, a % b)
            }
        }
        let nnz = 10 * (self.nodes - 1);
        let stride = (7..).find(|&s| gcd(s, nnz) == 1).unwrap();
        (0..nnz).map(move |i| stride * i % nnz)
    }
}

impl Problem for DoubleIntegrator {
    fn n_variables(&self) -> usize {
        3 * self.nodes + 1
    }
    fn n_constraints(&self) -> usize {
        2 * (self.nodes - 1)
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for k in 0..self.nodes {
            lower[3 * k..3 * k + 3].copy_from_slice(&[-f64::INFINITY, -f64::INFINITY, -1.0]);
            upper[3 * k..3 * k + 3].copy_from_slice(&[f64::INFINITY, f64::INFINITY, 1.0]);
        }
        let last = 3 * (self.nodes - 1);
        for (i, value) in [(0, 0.0), (1, 0.0), (last, 1.0), (last + 1, 0.0)] {
            lower[i] = value;
            upper[i] = value;
        }
        lower[self.t_f()] = 0.1;
        upper[self.t_f()] = 10.0;
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.fill(0.0);
        upper.fill(0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        for k in 0..self.nodes {
            let s = k as f64 / (self.nodes - 1) as f64;
            x[3 * k..3 * k + 3].copy_from_slice(&[s, 0.0, 0.0]);
        }
        x[self.t_f()] = 3.0;
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        Some(x[self.t_f()])
    }
    fn objective_gradient(&mut self, _x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        grad.fill(0.0);
        grad[self.t_f()] = 1.0;
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        let c = 1.0 / (2.0 * (self.nodes - 1) as f64);
        let t = x[self.t_f()];
        for k in 0..self.nodes - 1 {
            let (a, b) = (3 * k, 3 * (k + 1));
            g[2 * k] = x[b] - x[a] - c * t * (x[a + 1] + x[b + 1]);
            g[2 * k + 1] = x[b + 1] - x[a + 1] - c * t * (x[a + 2] + x[b + 2]);
        }
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.structure_calls.set(self.structure_calls.get() + 1);
        let e = self.entries(&vec![0.0; self.n_variables()]);
        self.order().map(|i| (e[i].0, e[i].1)).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        let e = self.entries(x);
        for (v, i) in values.iter_mut().zip(self.order()) {
            *v = e[i].2;
        }
        true
    }
}

/// A deterministic point away from the optimum, with `t_f` in its bounds.
fn test_point(n: usize) -> Vec<f64> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut x: Vec<f64> = (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect();
    x[n - 1] = 1.7;
    x
}

#[test]
fn the_analytic_jacobian_matches_central_differences() {
    let mut p = DoubleIntegrator::new(9);
    let (n, m) = (p.n_variables(), p.n_constraints());
    let x = test_point(n);
    let structure = p.jacobian_structure();
    let mut values = vec![0.0; structure.len()];
    assert!(p.jacobian_values(&x, true, &mut values));
    let mut analytic = vec![vec![0.0; n]; m];
    for (&(i, j), v) in structure.iter().zip(&values) {
        assert_eq!(analytic[i][j], 0.0, "({i}, {j}) twice in the structure");
        analytic[i][j] = *v;
    }
    // Every column of the dense Jacobian by central differences: entries outside the
    // structure must vanish too.
    let h = 1e-6;
    let (mut plus, mut minus) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..n {
        let mut xp = x.clone();
        xp[j] += h;
        let mut xm = x.clone();
        xm[j] -= h;
        assert!(p.constraints(&xp, true, &mut plus) && p.constraints(&xm, true, &mut minus));
        for i in 0..m {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            assert!(
                (fd - analytic[i][j]).abs() < 1e-7,
                "∂g{i}/∂x{j}: analytic {}, central difference {fd}",
                analytic[i][j]
            );
        }
    }
}

/// The discrete optimum is `2 + O(h²)`: 2.00066 on 40 nodes; on 41 (the switch at a node,
/// where `u` must pass 0) 2.00125, outside the 1e-3 checked here. `NODES` sets the nodes.
#[test]
fn minimum_time_double_integrator_takes_two() {
    let nodes = std::env::var("NODES").map_or(40, |s| s.parse().unwrap());
    let mut failures = Vec::new();
    for mu_strategy in [MuStrategy::Adaptive, MuStrategy::Monotone] {
        let mut p = DoubleIntegrator::new(nodes);
        let settings = Settings {
            mu_strategy,
            ..Settings::default()
        };
        let solution = solve(&mut p, &settings);
        let t_f = solution.x[p.t_f()];
        println!(
            "double integrator, {nodes} nodes, {mu_strategy:?}: {:?}, t_f {t_f:.9}, {} \
             iterations, {:?}, {:?}",
            solution.status, solution.iterations, solution.evaluations, solution.solve_time
        );
        let u = |k: usize| solution.x[3 * k + 2];
        if solution.status != Status::SolveSucceeded
            || (t_f - 2.0).abs() >= 1e-3
            || solution.objective != t_f
            || solution.constraints.iter().any(|g| g.abs() >= 1e-8)
            // Bang-bang: full acceleration early, full braking late.
            || (u(nodes / 8) - 1.0).abs() >= 1e-4
            || (u(nodes - 1 - nodes / 8) + 1.0).abs() >= 1e-4
            || p.structure_calls.get() != 1
        {
            failures.push(mu_strategy);
        }
    }
    assert!(failures.is_empty(), "failed with {failures:?}");
}

/// A structure entry outside the Jacobian is the problem's error, found before IPOPT runs.
#[test]
fn a_structure_outside_the_jacobian_is_refused() {
    struct OutOfRange(DoubleIntegrator);
    impl Problem for OutOfRange {
        fn n_variables(&self) -> usize {
            self.0.n_variables()
        }
        fn n_constraints(&self) -> usize {
            self.0.n_constraints()
        }
        fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
            self.0.variable_bounds(lower, upper)
        }
        fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
            self.0.constraint_bounds(lower, upper)
        }
        fn initial_point(&self, x: &mut [f64]) {
            self.0.initial_point(x)
        }
        fn objective(&mut self, x: &[f64], new_x: bool) -> Option<f64> {
            self.0.objective(x, new_x)
        }
        fn objective_gradient(&mut self, x: &[f64], new_x: bool, grad: &mut [f64]) -> bool {
            self.0.objective_gradient(x, new_x, grad)
        }
        fn constraints(&mut self, x: &[f64], new_x: bool, g: &mut [f64]) -> bool {
            self.0.constraints(x, new_x, g)
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            let mut s = self.0.jacobian_structure();
            s[3].1 = self.n_variables();
            s
        }
        fn jacobian_values(&mut self, x: &[f64], new_x: bool, values: &mut [f64]) -> bool {
            self.0.jacobian_values(x, new_x, values)
        }
    }
    let mut p = OutOfRange(DoubleIntegrator::new(5));
    let solution = solve(&mut p, &Settings::default());
    match &solution.status {
        Status::InvalidProblem(why) => assert!(why.contains("entry 3"), "{why}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(solution.iterations, 0);
    assert_eq!(solution.x.len(), p.n_variables());
}
