//! Hermite–Simpson collocation on problems with known solutions, solved by IPOPT.
use myofmu_optimize::collocation::{
    Bounds, Collocation, Dynamics, Objective, Terminal, Trajectory,
};

/// `x'' = u`: state (position, speed), one control.
struct DoubleIntegrator;

impl Dynamics for DoubleIntegrator {
    fn n_state(&self) -> usize {
        2
    }
    fn n_control(&self) -> usize {
        1
    }
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]) -> bool {
        dx[0] = x[1];
        dx[1] = u[0];
        true
    }
    fn jacobian(
        &mut self,
        x: &[f64],
        u: &[f64],
        dx: &mut [f64],
        jx: &mut [f64],
        ju: &mut [f64],
    ) -> bool {
        self.derivative(x, u, dx);
        jx.iter_mut().for_each(|v| *v = 0.0);
        jx[1] = 1.0;
        ju[0] = 0.0;
        ju[1] = 1.0;
        true
    }
    fn state_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 1)]
    }
    fn control_pattern(&self) -> Vec<(usize, usize)> {
        vec![(1, 0)]
    }
}

/// At rest at 1.
struct AtRestAtOne;

impl Terminal<DoubleIntegrator> for AtRestAtOne {
    fn conditions(&self) -> usize {
        2
    }
    fn eval(&self, _: &mut DoubleIntegrator, x: &[f64], g: &mut [f64]) -> bool {
        g[0] = x[0] - 1.0;
        g[1] = x[1];
        true
    }
    fn jacobian(&self, _: &mut DoubleIntegrator, _: &[f64], jac: &mut [f64]) -> bool {
        jac.copy_from_slice(&[1.0, 0.0, 0.0, 1.0]);
        true
    }
    fn columns(&self) -> Vec<usize> {
        vec![0, 1]
    }
}

fn guess(nodes: usize, tf: f64) -> Trajectory {
    Trajectory {
        time: (0..nodes)
            .map(|k| tf * k as f64 / (nodes - 1) as f64)
            .collect(),
        state: (0..nodes)
            .flat_map(|k| [k as f64 / (nodes - 1) as f64, 0.5])
            .collect(),
        control: vec![0.0; nodes],
        mid_state: Vec::new(),
        n_state: 2,
        n_control: 1,
    }
}

fn problem(
    objective: Objective,
    nodes: usize,
    tf: (f64, f64),
) -> Collocation<DoubleIntegrator, AtRestAtOne> {
    let inf = f64::INFINITY;
    let bounds = Bounds {
        state: (vec![-inf, -inf], vec![inf, inf]),
        control: (vec![-1.0], vec![1.0]),
        final_time: tf,
    };
    Collocation::new(
        DoubleIntegrator,
        AtRestAtOne,
        objective,
        nodes,
        vec![0.0, 0.0],
        bounds,
        &guess(nodes, tf.1.min(3.0)),
    )
}

/// Least effort in 1 s: `u = 6 - 12 t`, effort 12. The state is cubic and the control
/// linear, which Hermite–Simpson with linear controls represents exactly, and the effort's
/// integrand is quadratic, which Simpson's rule integrates exactly: exact on any grid.
#[test]
fn least_effort_is_exact() {
    let inf = f64::INFINITY;
    for nodes in [3, 7, 20] {
        // No control bound: the optimum starts at 6.
        let bounds = Bounds {
            state: (vec![-inf, -inf], vec![inf, inf]),
            control: (vec![-inf], vec![inf]),
            final_time: (1.0, 1.0),
        };
        let x0 = vec![0.0, 0.0];
        let g = guess(nodes, 1.0);
        let mut p = Collocation::new(
            DoubleIntegrator,
            AtRestAtOne,
            Objective::Effort,
            nodes,
            x0,
            bounds,
            &g,
        );
        let sol = myofmu_nlp::solve(&mut p, &myofmu_nlp::Settings::default());
        assert!(sol.status.is_optimal(), "{nodes} nodes: {:?}", sol.status);
        assert!(
            (sol.objective - 12.0).abs() < 1e-7,
            "{nodes} nodes: effort {}",
            sol.objective
        );
        let t = p.unpack(&sol.x);
        for k in 0..nodes {
            let want = 6.0 - 12.0 * t.time[k];
            assert!(
                (t.control_at(k)[0] - want).abs() < 1e-6,
                "u({}) = {}",
                t.time[k],
                t.control_at(k)[0]
            );
            let s = t.time[k];
            assert!((t.state_at(k)[0] - (3.0 * s * s - 2.0 * s.powi(3))).abs() < 1e-8);
        }
    }
}

/// Least time with |u| <= 1: bang-bang, t_f = 2. Linear controls between nodes blur the
/// switch over one interval, so t_f approaches 2 from above as the grid refines.
#[test]
fn least_time_approaches_two() {
    let mut last = f64::INFINITY;
    for nodes in [11, 21, 41] {
        let mut p = problem(Objective::FinalTime(0.0), nodes, (0.1, 10.0));
        let sol = myofmu_nlp::solve(&mut p, &myofmu_nlp::Settings::default());
        assert!(sol.status.is_optimal(), "{nodes} nodes: {:?}", sol.status);
        let tf = sol.objective;
        println!("{nodes} nodes: t_f {tf:.6}, {} iterations", sol.iterations);
        assert!(
            tf >= 2.0 - 1e-9 && tf < 2.0 + 2.0 / (nodes - 1) as f64,
            "{nodes} nodes: t_f {tf}"
        );
        assert!(tf <= last + 1e-9, "refining from {last} to {tf}");
        last = tf;
    }
    assert!(last < 2.02);
}
