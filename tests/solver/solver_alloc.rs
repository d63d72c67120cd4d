//! The kernel must not allocate after construction: a counting global allocator watches a
//! sequence of warm- and cold-started solves (including infeasible and shape-changing calls).

use crate::support::alloc_counter;
use crate::support::testgen::{LegSequence, LegShape, Rng};
use alloc_counter::allocations;
use myofmu::solver::{DualSolver, PowerCost, Problem, QuadraticCost, Settings, Status};

#[test]
fn solves_do_not_allocate() {
    let mut rng = Rng::new(31);
    let seq = LegSequence::new(&mut rng, LegShape::default(), 0.05);
    let mut p = seq.base.clone();
    let mut solver = DualSolver::new(50, 7, Settings::default()).unwrap();
    let big_b = [1e7; 7];
    let before = allocations();
    let mut solved = 0;
    for k in 0..200 {
        seq.step_into(k, &mut p);
        let cost = QuadraticCost::new(&p.weights);
        solved += (solver.solve(&p.view(), &cost) == Status::Solved) as u32;
        if k % 50 == 0 {
            solver.reset();
            let pc = PowerCost::new(&p.weights, 1.5);
            solved += (solver.solve(&p.view(), &pc) == Status::Solved) as u32;
            let inf = Problem::new(7, 50, &p.a, &big_b, &p.lower, &p.upper);
            assert_eq!(solver.solve(&inf, &cost), Status::Infeasible);
            let small = Problem::new(3, 10, &p.a[..30], &p.b[..3], &p.lower[..10], &p.upper[..10]);
            solver.solve(&small, &QuadraticCost::new(&p.weights[..10]));
        }
    }
    let after = allocations();
    assert_eq!(solved, 204);
    assert_eq!(
        after - before,
        0,
        "the kernel allocated {} times",
        after - before
    );
}

/// With the pad's disk pair (quadratic and power costs, cold and warm) and the min-max level
/// with its disk generators, nothing allocates either.
#[test]
fn disk_solves_do_not_allocate() {
    use myofmu::solver::minmax::MinMax;
    let mut rng = Rng::new(32);
    let shape = LegShape {
        reserve_bound: 1e6,
        ..Default::default()
    };
    let mut seq = LegSequence::new(&mut rng, shape, 0.05);
    seq.base.add_pad(&mut rng, 2e3, 0.6, 1e-6, 3.0);
    let mut p = seq.base.clone();
    let n = p.n;
    let mut solver = DualSolver::new(n, 7, Settings::default()).unwrap();
    let mut mm = MinMax::new(n, 7);
    let scale: Vec<f64> = (0..n)
        .map(|i| if i >= n - 2 { f64::INFINITY } else { 1.0 })
        .collect();
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    let before = allocations();
    let mut solved = 0;
    for k in 0..100 {
        seq.step_into(k, &mut p);
        solved +=
            (solver.solve(&p.view(), &QuadraticCost::new(&p.weights)) == Status::Solved) as u32;
        solved += mm
            .level(&scale, &p.view(), &mut lo, &mut hi)
            .status
            .is_solved() as u32;
        if k % 25 == 0 {
            solver.reset();
            let pc = PowerCost::new(&p.weights, 3.0);
            solved += (solver.solve(&p.view(), &pc) == Status::Solved) as u32;
        }
    }
    let after = allocations();
    assert_eq!(solved, 204);
    assert_eq!(after - before, 0, "{} allocations", after - before);
}
