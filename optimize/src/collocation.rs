//! Direct collocation by Hermite–Simpson (separated form, as OpenSim Moco's default
//! transcription; Betts 2010, ch. 4): on `N` nodes over `[0, t_f]`, the states at the nodes
//! and at each interval's midpoint, the controls at the nodes and linear between them (the
//! midpoint's control is the mean of its nodes', so that the controls a re-simulation reads
//! are the ones the program optimised). Per interval `k`, `h = t_f / (N - 1)`:
//!
//! - Simpson: `x_{k+1} - x_k - h/6 (f_k + 4 f_m + f_{k+1}) = 0`
//! - Hermite: `x_m - (x_k + x_{k+1})/2 - h/8 (f_k - f_{k+1}) = 0`
//!
//! Hermite–Simpson rather than trapezoidal: fourth order in `h`, so that the 10-node kick
//! still re-simulates close to its collocated states, at 2 evaluations an interval.
//!
//! Variables: node `k` holds `(x_k, u_k)` at `k (n_x + n_u)`, then the midpoints' states,
//! then `t_f` (fixed by equal bounds where the problem fixes the time). The initial state is
//! fixed by its bounds; the terminal conditions are constraints on the last node's state.
use myofmu::solver::{DormandPrince, OdeSettings, OdeStatus};
use myofmu_nlp::Problem;
use std::collections::HashMap;

/// An ODE `dx/dt = f(x, u)` with its sparse Jacobian (dense blocks, fixed patterns).
pub trait Dynamics {
    fn n_state(&self) -> usize;
    fn n_control(&self) -> usize;
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]) -> bool;
    /// `f` into `dx`, `df/dx` (row-major `n × n`) into `jx`, `df/du` (`n × n_u`) into `ju`.
    fn jacobian(
        &mut self,
        x: &[f64],
        u: &[f64],
        dx: &mut [f64],
        jx: &mut [f64],
        ju: &mut [f64],
    ) -> bool;
    fn state_pattern(&self) -> Vec<(usize, usize)>;
    fn control_pattern(&self) -> Vec<(usize, usize)>;
}

/// Conditions on the final state, `g(x_N) = 0`.
pub trait Terminal<D> {
    fn conditions(&self) -> usize;
    fn eval(&self, dynamics: &mut D, x: &[f64], g: &mut [f64]) -> bool;
    /// `dg/dx` row-major `conditions × n_state`.
    fn jacobian(&self, dynamics: &mut D, x: &[f64], jac: &mut [f64]) -> bool;
    /// The columns of `x` that `g` depends on.
    fn columns(&self) -> Vec<usize>;
}

/// What is minimised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Objective {
    /// The final time plus `weight ∫ Σ u_i² dt` (0: the final time alone). A small weight
    /// makes the optimum unique where the final time alone leaves controls free (muscles
    /// that do not matter at an instant, co-contraction): the quasi-Newton solve converges.
    FinalTime(f64),
    /// `∫ Σ u_i² dt`, by the transcription's own Simpson rule.
    Effort,
}

/// The bounds of a problem.
#[derive(Clone, Debug)]
pub struct Bounds {
    pub state: (Vec<f64>, Vec<f64>),
    pub control: (Vec<f64>, Vec<f64>),
    pub final_time: (f64, f64),
}

/// The collocated problem, an [`myofmu_nlp::Problem`].
pub struct Collocation<D, T> {
    pub dynamics: D,
    pub terminal: T,
    pub objective: Objective,
    nodes: usize,
    x0: Vec<f64>,
    bounds: Bounds,
    guess: Vec<f64>,
    structure: Vec<(usize, usize)>,
    recipe: Vec<usize>,
    state_pattern: Vec<(usize, usize)>,
    control_pattern: Vec<(usize, usize)>,
    // Per point (node k at 2k, midpoint k at 2k + 1): f, df/dx, df/du, at `cached`.
    f: Vec<f64>,
    jx: Vec<f64>,
    ju: Vec<f64>,
    u_mid: Vec<f64>,
    /// `dg/dx` of the terminal conditions at the last node, `len × n_x`.
    terminal_jac: Vec<f64>,
    cached: Vec<f64>,
    have_f: bool,
    have_j: bool,
    /// States fixed at single nodes `(node, index, value)`, beyond the initial state.
    fixed: Vec<(usize, usize, f64)>,
    /// Points evaluated (derivatives) and Jacobians, for the report.
    pub derivative_points: u64,
    pub jacobian_points: u64,
}

/// A trajectory on the nodes (and midpoints) of a solution or a guess.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Node times (s), `N` of them.
    pub time: Vec<f64>,
    /// States at the nodes, `N × n_x` row-major.
    pub state: Vec<f64>,
    /// Controls at the nodes, `N × n_u`.
    pub control: Vec<f64>,
    /// States at the midpoints, `(N - 1) × n_x`.
    pub mid_state: Vec<f64>,
    pub n_state: usize,
    pub n_control: usize,
}

impl Trajectory {
    /// An empty trajectory on `nodes` equally spaced nodes from 0 to `tf`, its states and
    /// controls to be pushed node by node.
    pub fn uniform(tf: f64, nodes: usize, n_state: usize, n_control: usize) -> Trajectory {
        Trajectory {
            time: (0..nodes)
                .map(|k| tf * k as f64 / (nodes - 1) as f64)
                .collect(),
            state: Vec::with_capacity(nodes * n_state),
            control: Vec::with_capacity(nodes * n_control),
            mid_state: Vec::new(),
            n_state,
            n_control,
        }
    }

    /// The nodes and midpoints in time order, `(time, state)` (the nodes alone where the
    /// midpoints are empty, as in a guess).
    pub fn samples(&self) -> Vec<(f64, &[f64])> {
        let n = self.time.len();
        let h = self.final_time() / (n - 1) as f64;
        let mut v = Vec::with_capacity(2 * n - 1);
        for k in 0..n {
            v.push((self.time[k], self.state_at(k)));
            if k + 1 < n && !self.mid_state.is_empty() {
                v.push((
                    self.time[k] + 0.5 * h,
                    &self.mid_state[k * self.n_state..(k + 1) * self.n_state],
                ));
            }
        }
        v
    }

    pub fn final_time(&self) -> f64 {
        *self.time.last().unwrap()
    }
    pub fn state_at(&self, k: usize) -> &[f64] {
        &self.state[k * self.n_state..(k + 1) * self.n_state]
    }
    pub fn control_at(&self, k: usize) -> &[f64] {
        &self.control[k * self.n_control..(k + 1) * self.n_control]
    }
    /// The controls at `t`, linear between the nodes (held outside).
    pub fn control(&self, t: f64, u: &mut [f64]) {
        let n = self.time.len();
        let tf = self.final_time();
        let s = if tf > 0.0 {
            (t / tf * (n - 1) as f64).clamp(0.0, (n - 1) as f64)
        } else {
            0.0
        };
        let k = (s.floor() as usize).min(n - 2);
        let w = s - k as f64;
        let (a, b) = (self.control_at(k), self.control_at(k + 1));
        for i in 0..self.n_control {
            u[i] = (1.0 - w) * a[i] + w * b[i];
        }
    }
}

impl<D: Dynamics, T: Terminal<D>> Collocation<D, T> {
    /// `nodes >= 2`; `x0` the fixed initial state; `guess` a trajectory on the same nodes
    /// (its midpoints may be empty: they are then the mean of their nodes).
    pub fn new(
        dynamics: D,
        terminal: T,
        objective: Objective,
        nodes: usize,
        x0: Vec<f64>,
        bounds: Bounds,
        guess: &Trajectory,
    ) -> Collocation<D, T> {
        assert!(nodes >= 2, "collocation: at least 2 nodes");
        let (nx, nu) = (dynamics.n_state(), dynamics.n_control());
        let points = 2 * nodes - 1;
        let nt = terminal.conditions();
        let state_pattern = dynamics.state_pattern();
        let control_pattern = dynamics.control_pattern();
        let mut c = Collocation {
            dynamics,
            terminal,
            objective,
            nodes,
            x0,
            bounds,
            guess: Vec::new(),
            structure: Vec::new(),
            recipe: Vec::new(),
            state_pattern,
            control_pattern,
            f: vec![0.0; points * nx],
            jx: vec![0.0; points * nx * nx],
            ju: vec![0.0; points * nx * nu],
            u_mid: vec![0.0; nu],
            terminal_jac: vec![0.0; nt * nx],
            cached: Vec::new(),
            have_f: false,
            have_j: false,
            fixed: Vec::new(),
            derivative_points: 0,
            jacobian_points: 0,
        };
        c.guess = c.pack(guess);
        let mut map: HashMap<(usize, usize), usize> = HashMap::new();
        let (mut structure, mut recipe) = (Vec::new(), Vec::new());
        c.walk(&mut |r, col, _| {
            let next = map.len();
            let i = *map.entry((r, col)).or_insert(next);
            if i == structure.len() {
                structure.push((r, col));
            }
            recipe.push(i);
        });
        c.structure = structure;
        c.recipe = recipe;
        c
    }

    pub fn nodes(&self) -> usize {
        self.nodes
    }

    /// Fixes state `index` at node `node` to `value` (by equal bounds): a prescribed path.
    pub fn fix_state(&mut self, node: usize, index: usize, value: f64) {
        assert!(
            node < self.nodes && index < self.nx(),
            "collocation: no such state"
        );
        self.fixed.push((node, index, value));
    }
    fn nx(&self) -> usize {
        self.dynamics.n_state()
    }
    fn nu(&self) -> usize {
        self.dynamics.n_control()
    }
    fn node(&self, k: usize) -> usize {
        k * (self.nx() + self.nu())
    }
    fn mid(&self, k: usize) -> usize {
        self.nodes * (self.nx() + self.nu()) + k * self.nx()
    }
    fn tf_index(&self) -> usize {
        self.mid(self.nodes - 1)
    }

    /// A trajectory as the program's variables.
    pub fn pack(&self, t: &Trajectory) -> Vec<f64> {
        let (nx, nu) = (self.nx(), self.nu());
        let mut z = vec![0.0; self.tf_index() + 1];
        for k in 0..self.nodes {
            let o = self.node(k);
            z[o..o + nx].copy_from_slice(t.state_at(k));
            z[o + nx..o + nx + nu].copy_from_slice(t.control_at(k));
        }
        for k in 0..self.nodes - 1 {
            let o = self.mid(k);
            for i in 0..nx {
                z[o + i] = if t.mid_state.is_empty() {
                    0.5 * (t.state_at(k)[i] + t.state_at(k + 1)[i])
                } else {
                    t.mid_state[k * nx + i]
                };
            }
        }
        z[self.tf_index()] = t.final_time();
        z
    }

    /// The program's size: variables, constraints, Jacobian nonzeros.
    pub fn size(&self) -> (usize, usize, usize) {
        use myofmu_nlp::Problem;
        (
            self.n_variables(),
            self.n_constraints(),
            self.jacobian_structure().len(),
        )
    }

    /// Solves the program with IPOPT: its solution and the solution's trajectory.
    pub fn solve(&mut self, settings: &myofmu_nlp::Settings) -> (myofmu_nlp::Solution, Trajectory) {
        let sol = myofmu_nlp::solve(self, settings);
        let t = self.unpack(&sol.x);
        (sol, t)
    }

    /// The program's variables as a trajectory.
    pub fn unpack(&self, z: &[f64]) -> Trajectory {
        let (nx, nu, n) = (self.nx(), self.nu(), self.nodes);
        let tf = z[self.tf_index()];
        let mut t = Trajectory {
            time: (0..n).map(|k| tf * k as f64 / (n - 1) as f64).collect(),
            state: Vec::with_capacity(n * nx),
            control: Vec::with_capacity(n * nu),
            mid_state: Vec::with_capacity((n - 1) * nx),
            n_state: nx,
            n_control: nu,
        };
        for k in 0..n {
            let o = self.node(k);
            t.state.extend_from_slice(&z[o..o + nx]);
            t.control.extend_from_slice(&z[o + nx..o + nx + nu]);
        }
        for k in 0..n - 1 {
            let o = self.mid(k);
            t.mid_state.extend_from_slice(&z[o..o + nx]);
        }
        t
    }

    /// Every Jacobian entry as `(row, column, value)`, in a fixed order (the values from the
    /// cache; any value during the structure's pass).
    fn walk(&self, emit: &mut dyn FnMut(usize, usize, f64)) {
        let (nx, nu, n) = (self.nx(), self.nu(), self.nodes);
        let tf = if self.cached.is_empty() {
            1.0
        } else {
            self.cached[self.tf_index()]
        };
        let h = tf / (n - 1) as f64;
        let (jsz, usz) = (nx * nx, nx * nu);
        let tfc = self.tf_index();
        for k in 0..n - 1 {
            let (pa, pm, pb) = (2 * k, 2 * k + 1, 2 * k + 2);
            let (ja, jm, jb) = (
                &self.jx[pa * jsz..(pa + 1) * jsz],
                &self.jx[pm * jsz..(pm + 1) * jsz],
                &self.jx[pb * jsz..(pb + 1) * jsz],
            );
            let (ua, um, ub) = (
                &self.ju[pa * usz..(pa + 1) * usz],
                &self.ju[pm * usz..(pm + 1) * usz],
                &self.ju[pb * usz..(pb + 1) * usz],
            );
            let (xa, xm, xb) = (self.node(k), self.mid(k), self.node(k + 1));
            let s_row = 2 * k * nx;
            let h_row = s_row + nx;
            for r in 0..nx {
                emit(s_row + r, xa + r, -1.0);
                emit(s_row + r, xb + r, 1.0);
                emit(h_row + r, xm + r, 1.0);
                emit(h_row + r, xa + r, -0.5);
                emit(h_row + r, xb + r, -0.5);
            }
            for &(r, c) in &self.state_pattern {
                let i = r * nx + c;
                emit(s_row + r, xa + c, -h / 6.0 * ja[i]);
                emit(s_row + r, xm + c, -4.0 * h / 6.0 * jm[i]);
                emit(s_row + r, xb + c, -h / 6.0 * jb[i]);
                emit(h_row + r, xa + c, -h / 8.0 * ja[i]);
                emit(h_row + r, xb + c, h / 8.0 * jb[i]);
            }
            for &(r, c) in &self.control_pattern {
                let i = r * nu + c;
                emit(s_row + r, xa + nx + c, -h / 6.0 * (ua[i] + 2.0 * um[i]));
                emit(s_row + r, xb + nx + c, -h / 6.0 * (ub[i] + 2.0 * um[i]));
                emit(h_row + r, xa + nx + c, -h / 8.0 * ua[i]);
                emit(h_row + r, xb + nx + c, h / 8.0 * ub[i]);
            }
            let (fa, fm, fb) = (
                &self.f[pa * nx..(pa + 1) * nx],
                &self.f[pm * nx..(pm + 1) * nx],
                &self.f[pb * nx..(pb + 1) * nx],
            );
            let d = (n - 1) as f64;
            for r in 0..nx {
                emit(s_row + r, tfc, -(fa[r] + 4.0 * fm[r] + fb[r]) / (6.0 * d));
                emit(h_row + r, tfc, -(fa[r] - fb[r]) / (8.0 * d));
            }
        }
        let t_row = 2 * (n - 1) * nx;
        let xn = self.node(n - 1);
        let cols = self.terminal.columns();
        let nt = self.terminal.conditions();
        for r in 0..nt {
            for &c in &cols {
                emit(t_row + r, xn + c, self.terminal_jac[r * nx + c]);
            }
        }
    }

    /// Evaluates `f` (and with `jacobian` its derivatives) at every point of `z`.
    fn evaluate(&mut self, z: &[f64], jacobian: bool) -> bool {
        if self.cached.as_slice() != z {
            self.cached = z.to_vec();
            self.have_f = false;
            self.have_j = false;
        }
        if self.have_j || (self.have_f && !jacobian) {
            return true;
        }
        let (nx, nu, n) = (self.nx(), self.nu(), self.nodes);
        let mut ok = true;
        let mut u = std::mem::take(&mut self.u_mid);
        for p in 0..2 * n - 1 {
            let xs = if p % 2 == 0 {
                let o = self.node(p / 2);
                u.copy_from_slice(&z[o + nx..o + nx + nu]);
                &z[o..o + nx]
            } else {
                let (a, b) = (self.node(p / 2), self.node(p / 2 + 1));
                for i in 0..nu {
                    u[i] = 0.5 * (z[a + nx + i] + z[b + nx + i]);
                }
                let o = self.mid(p / 2);
                &z[o..o + nx]
            };
            let f = &mut self.f[p * nx..(p + 1) * nx];
            if jacobian {
                let jx = &mut self.jx[p * nx * nx..(p + 1) * nx * nx];
                let ju = &mut self.ju[p * nx * nu..(p + 1) * nx * nu];
                ok &= self.dynamics.jacobian(xs, &u, f, jx, ju);
                self.jacobian_points += 1;
            } else {
                ok &= self.dynamics.derivative(xs, &u, f);
                self.derivative_points += 1;
            }
        }
        self.u_mid = u;
        if jacobian {
            let xn = self.node(n - 1);
            let mut jac = std::mem::take(&mut self.terminal_jac);
            ok &= self
                .terminal
                .jacobian(&mut self.dynamics, &z[xn..xn + nx], &mut jac);
            self.terminal_jac = jac;
            self.have_j = ok;
        }
        self.have_f = ok;
        ok
    }
}

impl<D: Dynamics, T: Terminal<D>> Problem for Collocation<D, T> {
    fn n_variables(&self) -> usize {
        self.tf_index() + 1
    }
    fn n_constraints(&self) -> usize {
        2 * (self.nodes - 1) * self.nx() + self.terminal.conditions()
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        let (nx, nu) = (self.nx(), self.nu());
        let b = &self.bounds;
        for k in 0..self.nodes {
            let o = self.node(k);
            if k == 0 {
                lower[o..o + nx].copy_from_slice(&self.x0);
                upper[o..o + nx].copy_from_slice(&self.x0);
            } else {
                lower[o..o + nx].copy_from_slice(&b.state.0);
                upper[o..o + nx].copy_from_slice(&b.state.1);
            }
            lower[o + nx..o + nx + nu].copy_from_slice(&b.control.0);
            upper[o + nx..o + nx + nu].copy_from_slice(&b.control.1);
        }
        for k in 0..self.nodes - 1 {
            let o = self.mid(k);
            lower[o..o + nx].copy_from_slice(&b.state.0);
            upper[o..o + nx].copy_from_slice(&b.state.1);
        }
        let t = self.tf_index();
        (lower[t], upper[t]) = b.final_time;
        for &(k, i, v) in &self.fixed {
            let o = self.node(k) + i;
            (lower[o], upper[o]) = (v, v);
        }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.iter_mut().for_each(|v| *v = 0.0);
        upper.iter_mut().for_each(|v| *v = 0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.guess);
    }
    fn objective(&mut self, z: &[f64], _new_x: bool) -> Option<f64> {
        let tf = z[self.tf_index()];
        let (time, weight) = match self.objective {
            Objective::FinalTime(w) => (tf, w),
            Objective::Effort => (0.0, 1.0),
        };
        if weight == 0.0 {
            return Some(time);
        }
        Some(
            time + weight * {
                {
                    let (nx, nu, n) = (self.nx(), self.nu(), self.nodes);
                    let h = tf / (n - 1) as f64;
                    let mut s = 0.0;
                    for k in 0..n - 1 {
                        let (a, b) = (self.node(k) + nx, self.node(k + 1) + nx);
                        for i in 0..nu {
                            let (ua, ub) = (z[a + i], z[b + i]);
                            let um = 0.5 * (ua + ub);
                            s += h / 6.0 * (ua * ua + 4.0 * um * um + ub * ub);
                        }
                    }
                    s
                }
            },
        )
    }
    fn objective_gradient(&mut self, z: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
        grad.iter_mut().for_each(|v| *v = 0.0);
        let t = self.tf_index();
        let (time, weight) = match self.objective {
            Objective::FinalTime(w) => (1.0, w),
            Objective::Effort => (0.0, 1.0),
        };
        grad[t] = time;
        if weight != 0.0 {
            {
                let (nx, nu, n) = (self.nx(), self.nu(), self.nodes);
                let tf = z[t];
                let h = tf / (n - 1) as f64;
                let mut s = 0.0;
                for k in 0..n - 1 {
                    let (a, b) = (self.node(k) + nx, self.node(k + 1) + nx);
                    for i in 0..nu {
                        let (ua, ub) = (z[a + i], z[b + i]);
                        let um = 0.5 * (ua + ub);
                        s += (ua * ua + 4.0 * um * um + ub * ub) / 6.0;
                        // d/dua of ua² + 4 um² + ub² is 2 ua + 2 um.
                        grad[a + i] += weight * h / 6.0 * (2.0 * ua + 4.0 * um);
                        grad[b + i] += weight * h / 6.0 * (2.0 * ub + 4.0 * um);
                    }
                }
                grad[t] += weight * s / (n - 1) as f64;
            }
        }
        true
    }
    fn constraints(&mut self, z: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        if !self.evaluate(z, false) {
            return false;
        }
        let (nx, n) = (self.nx(), self.nodes);
        let h = z[self.tf_index()] / (n - 1) as f64;
        for k in 0..n - 1 {
            let (xa, xm, xb) = (self.node(k), self.mid(k), self.node(k + 1));
            let (pa, pm, pb) = (2 * k, 2 * k + 1, 2 * k + 2);
            for r in 0..nx {
                let (fa, fm, fb) = (
                    self.f[pa * nx + r],
                    self.f[pm * nx + r],
                    self.f[pb * nx + r],
                );
                g[2 * k * nx + r] = z[xb + r] - z[xa + r] - h / 6.0 * (fa + 4.0 * fm + fb);
                g[2 * k * nx + nx + r] =
                    z[xm + r] - 0.5 * (z[xa + r] + z[xb + r]) - h / 8.0 * (fa - fb);
            }
        }
        let xn = self.node(n - 1);
        let t_row = 2 * (n - 1) * nx;
        self.terminal
            .eval(&mut self.dynamics, &z[xn..xn + nx], &mut g[t_row..])
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.structure.clone()
    }
    fn jacobian_values(&mut self, z: &[f64], _new_x: bool, values: &mut [f64]) -> bool {
        if !self.evaluate(z, true) {
            return false;
        }
        values.iter_mut().for_each(|v| *v = 0.0);
        let recipe = std::mem::take(&mut self.recipe);
        let mut n = 0;
        self.walk(&mut |_, _, v| {
            values[recipe[n]] += v;
            n += 1;
        });
        self.recipe = recipe;
        true
    }
}

/// The controls of `t` re-simulated by the ODE itself (Dormand–Prince at `tolerance`, the
/// controls linear between the nodes as the program has them), from its first state: the
/// state at t_f.
pub fn resimulate<D: Dynamics>(
    dynamics: &mut D,
    t: &Trajectory,
    tolerance: f64,
) -> Result<Vec<f64>, OdeStatus> {
    let mut x = t.state_at(0).to_vec();
    let settings = OdeSettings {
        rtol: tolerance,
        atol: tolerance,
        ..OdeSettings::default()
    };
    let mut dp = DormandPrince::new(x.len(), settings).expect("valid settings");
    let mut u = vec![0.0; t.n_control];
    // Node by node, so that no step straddles a kink of the linear controls.
    for k in 0..t.time.len() - 1 {
        let mut sys = |tt: f64, x: &[f64], dx: &mut [f64]| {
            t.control(tt, &mut u);
            dynamics.derivative(x, &u, dx)
        };
        let st = dp.integrate(&mut sys, t.time[k], t.time[k + 1], &mut x);
        if !st.is_solved() {
            return Err(st);
        }
    }
    Ok(x)
}

/// `∫ Σ u_i² dt` of `t` by the transcription's Simpson rule (controls linear between nodes).
pub fn effort(t: &Trajectory) -> f64 {
    let n = t.time.len();
    let mut s = 0.0;
    for k in 0..n - 1 {
        let h = t.time[k + 1] - t.time[k];
        let (a, b) = (t.control_at(k), t.control_at(k + 1));
        for (ua, ub) in a.iter().zip(b) {
            let um = 0.5 * (ua + ub);
            s += h / 6.0 * (ua * ua + 4.0 * um * um + ub * ub);
        }
    }
    s
}

/// IPOPT's settings for a transcription: `tol`, `acceptable_tol`, the iteration limit and
/// the output level; "acceptable" only with the dynamics met as tightly as the solution
/// itself (the constraints within a tenth of `tol`, ten iterations in a row); then `extra`.
pub fn solver_settings(
    tolerance: f64,
    acceptable_tolerance: f64,
    max_iterations: u32,
    print_level: i32,
    extra: &[(String, myofmu_nlp::OptionValue)],
) -> myofmu_nlp::Settings {
    myofmu_nlp::Settings {
        tolerance,
        acceptable_tolerance,
        print_level,
        max_iterations,
        extra: [
            (
                "acceptable_constr_viol_tol".to_string(),
                myofmu_nlp::OptionValue::Num(0.1 * tolerance.max(1e-9)),
            ),
            (
                "acceptable_iter".to_string(),
                myofmu_nlp::OptionValue::Int(10),
            ),
        ]
        .into_iter()
        .chain(extra.iter().cloned())
        .collect(),
        ..myofmu_nlp::Settings::default()
    }
}
