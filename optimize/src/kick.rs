//! The time-optimal kick (paper 002's experiment, on paper 000's start): from rest at
//! `python/myofmu_tools/experiments/kick.py`'s first posture, hip flexion and knee free, every other leg coordinate
//! held at 0, the pelvis fixed upright at standing height, the muscles that cross the hip
//! flexion or the knee driven from rest (activations at their minimum), reach the target in
//! the least time.
//!
//! Targets: the ankle height (the ankle joint centre, `talus_r`'s origin, above its height
//! at the start: paper 000 Table 5's zero, paper 002 Fig. 8's goal), the default because the
//! greedy kick (paper 000's method, `myofmu_tools.experiments.kick`) reaches it too, so the
//! two can be compared; or a posture (hip flexion and knee angle, e.g. paper 000's kicked
//! posture, hip 90 degrees and knee straight), which the greedy kick along its fixed ratio
//! does not pass through.
use crate::collocation::{Bounds, Collocation, Dynamics, Objective, Terminal, Trajectory};
use crate::FreeLeg;
use myofmu::model::{Model, PELVIS_DOF};
use myofmu::muscle::TendonModel;
use myofmu::solver::OdeStatus;

/// `python/myofmu_tools/experiments/kick.py`'s START: hip extension 15 degrees, knee flexion 40 degrees.
pub const START: [f64; 2] = [
    -15.0 * std::f64::consts::PI / 180.0,
    -40.0 * std::f64::consts::PI / 180.0,
];
/// The pelvis height of the generic model standing (m), as `python/myofmu_tools/experiments/kick.py`.
pub const PELVIS_TY: f64 = 0.95;
/// The default target: the ankle 0.6 m above its start (the greedy kick tops at 0.668 m).
pub const DEFAULT_HEIGHT: f64 = 0.6;
/// The free coordinates.
pub const FREE: [&str; 2] = ["hip_flexion_r", "knee_angle_r"];
/// The body whose origin is the ankle joint centre.
pub const ANKLE_BODY: &str = "talus_r";

/// Where the kick ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// The ankle joint centre this high (m) above its height at the start.
    AnkleHeight(f64),
    /// Hip flexion and knee angle (rad, the model's signs: knee negative in flexion).
    Posture([f64; 2]),
}

/// The target as terminal conditions.
pub struct KickTarget {
    target: Target,
    ankle: usize,
    /// The ankle's height at the start (m, ground).
    zero: f64,
}

impl Terminal<FreeLeg> for KickTarget {
    fn conditions(&self) -> usize {
        match self.target {
            Target::AnkleHeight(_) => 1,
            Target::Posture(_) => 2,
        }
    }
    fn eval(&self, leg: &mut FreeLeg, x: &[f64], g: &mut [f64]) -> bool {
        match self.target {
            Target::AnkleHeight(h) => {
                g[0] = leg.point(&x[..2], self.ankle, &[0.0; 3])[1] - self.zero - h
            }
            Target::Posture(p) => {
                g[0] = x[0] - p[0];
                g[1] = x[1] - p[1];
            }
        }
        g.iter().all(|v| v.is_finite())
    }
    fn jacobian(&self, leg: &mut FreeLeg, x: &[f64], jac: &mut [f64]) -> bool {
        let n = leg.n_state();
        jac.iter_mut().for_each(|v| *v = 0.0);
        match self.target {
            Target::AnkleHeight(_) => {
                // Kinematics only: a central difference, error ~h² of the leg's curvature.
                for c in 0..2 {
                    let h = 1e-6;
                    let (mut qp, mut qm) = ([x[0], x[1]], [x[0], x[1]]);
                    qp[c] += h;
                    qm[c] -= h;
                    let yp = leg.point(&qp, self.ankle, &[0.0; 3])[1];
                    let ym = leg.point(&qm, self.ankle, &[0.0; 3])[1];
                    jac[c] = (yp - ym) / (2.0 * h);
                }
            }
            Target::Posture(_) => {
                jac[0] = 1.0;
                jac[n + 1] = 1.0;
            }
        }
        true
    }
    fn columns(&self) -> Vec<usize> {
        match self.target {
            Target::AnkleHeight(_) => vec![0, 1],
            Target::Posture(_) => vec![0, 1],
        }
    }
}

/// A kick to optimise.
#[derive(Clone, Debug)]
pub struct KickProblem {
    pub nodes: usize,
    pub tendon: TendonModel,
    pub target: Target,
    /// Per driven muscle, the scale of its active force (what fatigue leaves; 1 fresh), in
    /// the order of [`FreeLeg::driven`]. Empty: all fresh.
    pub active_scale: Vec<f64>,
    /// IPOPT's tolerance (`tol`).
    pub tolerance: f64,
    /// IPOPT's `acceptable_tol`: met for 10 iterations in a row, with the constraints within
    /// a tenth of `tolerance`, it ends the solve as acceptable. The optimality error of the
    /// kick stalls near 1e-3 under the quasi-Newton Hessian while t_f and the feasibility have
    /// converged (the excitations of muscles that barely matter keep moving).
    pub acceptable_tolerance: f64,
    /// The weight of the excitations' effort beside the final time
    /// ([`Objective::FinalTime`]).
    pub effort_weight: f64,
    /// The activation dynamics' switch blended for the optimiser
    /// ([`FreeLeg::set_activation_smoothing`]), stage by stage, each solve starting from the
    /// last; `None`: Thelen's exact switch. The default, 50 then 500: the first converges
    /// from the straight-line guess, the second (within 0.2 mm of Thelen's dynamics on
    /// re-simulation) from the first in half the iterations. Thelen's exact switch itself
    /// stalls the solve (its kink at `u = a`).
    pub smoothing: Vec<Option<f64>>,
    pub max_iterations: u32,
    /// More IPOPT options, set last.
    pub ipopt_options: Vec<(String, myofmu_nlp::OptionValue)>,
    /// IPOPT's output, 0 silent.
    pub print_level: i32,
    /// A solution to start from (the previous kick, a coarser grid), resampled to the nodes.
    pub warm_start: Option<Trajectory>,
}

impl Default for KickProblem {
    fn default() -> Self {
        KickProblem {
            nodes: 30,
            tendon: TendonModel::Rigid,
            target: Target::AnkleHeight(DEFAULT_HEIGHT),
            active_scale: Vec::new(),
            tolerance: 1e-6,
            acceptable_tolerance: 1e-2,
            effort_weight: 1e-3,
            smoothing: vec![Some(50.0), Some(500.0)],
            max_iterations: 3000,
            ipopt_options: Vec::new(),
            print_level: 0,
            warm_start: None,
        }
    }
}

/// An optimised kick.
#[derive(Clone, Debug)]
pub struct Kick {
    pub status: myofmu_nlp::Status,
    pub trajectory: Trajectory,
    pub final_time: f64,
    /// The ankle height above its start at t_f (m).
    pub ankle_height: f64,
    /// Hip flexion and knee at t_f (rad).
    pub final_posture: [f64; 2],
    pub variables: usize,
    pub constraints: usize,
    pub jacobian_nonzeros: usize,
    pub iterations: usize,
    pub solve_time: std::time::Duration,
    /// Driven muscles (indices in the model) in the state's order.
    pub driven: Vec<usize>,
}

/// `t_f = ... s: hip flexion ... deg, knee ... deg, ankle +... m; <status>; <size>,
/// iterations, time`: the line the command prints.
impl std::fmt::Display for Kick {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "t_f = {:.4} s: hip flexion {:.2} deg, knee {:.2} deg, ankle +{:.4} m; {:?}; \
             {} variables, {} constraints, {} Jacobian nonzeros, {} iterations, {:.2} s",
            self.final_time,
            self.final_posture[0].to_degrees(),
            self.final_posture[1].to_degrees(),
            self.ankle_height,
            self.status,
            self.variables,
            self.constraints,
            self.jacobian_nonzeros,
            self.iterations,
            self.solve_time.as_secs_f64()
        )
    }
}

/// The leg of the kick on `model`.
pub fn kick_leg(model: &Model, tendon: TendonModel) -> Result<FreeLeg, crate::LegError> {
    let mut pelvis = [0.0; PELVIS_DOF];
    let ty = model
        .coordinate_index("pelvis_ty")
        .ok_or_else(|| crate::LegError("no pelvis_ty".into()))?;
    pelvis[ty] = PELVIS_TY;
    FreeLeg::new(model, &FREE, &vec![0.0; model.n_leg()], pelvis, tendon)
}

/// The state at the start (at rest, muscles at their minimum activation).
pub fn start_state(leg: &mut FreeLeg) -> Vec<f64> {
    let amin = leg
        .muscles()
        .iter()
        .map(|m| m.minimum_activation)
        .fold(0.0, f64::max);
    let mut x = vec![0.0; leg.n_state()];
    leg.rest_state(&START, amin, &mut x);
    // Each muscle at its own minimum.
    let a0 = leg.activation_start();
    for (i, m) in leg.muscles().iter().enumerate() {
        x[a0 + i] = m.minimum_activation;
    }
    x
}

fn ankle_body(leg: &FreeLeg) -> Result<usize, String> {
    leg.model()
        .body_index(ANKLE_BODY)
        .ok_or_else(|| format!("no body {ANKLE_BODY}"))
}

/// The ankle's height above its start at the free coordinates `q`.
pub fn ankle_height(leg: &mut FreeLeg, q: &[f64]) -> f64 {
    let b = ankle_body(leg).expect("the kick's leg has a talus");
    leg.point(q, b, &[0.0; 3])[1] - leg.point(&START, b, &[0.0; 3])[1]
}

/// A first guess: the free coordinates along a straight line from the start to a posture
/// that reaches the target, in 0.35 s; activations and excitations at 0.3; fibers at their
/// start.
fn guess(leg: &FreeLeg, x0: &[f64], target: Target, nodes: usize) -> Trajectory {
    let end = match target {
        Target::Posture(p) => p,
        Target::AnkleHeight(_) => [80f64.to_radians(), -10f64.to_radians()],
    };
    let tf = 0.35;
    let (nx, nu) = (leg.n_state(), leg.n_control());
    let mut t = Trajectory {
        control: vec![0.3; nodes * nu],
        ..Trajectory::uniform(tf, nodes, nx, nu)
    };
    let a0 = leg.activation_start();
    for k in 0..nodes {
        let s = k as f64 / (nodes - 1) as f64;
        let mut x = x0.to_vec();
        for c in 0..2 {
            x[c] = START[c] + s * (end[c] - START[c]);
            x[2 + c] = (end[c] - START[c]) / tf;
        }
        if k > 0 {
            x[a0..a0 + leg.n_muscles()]
                .iter_mut()
                .for_each(|v| *v = 0.3);
        }
        t.state.extend_from_slice(&x);
    }
    t
}

/// Resamples `t` onto `nodes` nodes (states and controls linear in time).
pub fn resample(t: &Trajectory, nodes: usize) -> Trajectory {
    let (nx, nu) = (t.n_state, t.n_control);
    let tf = t.final_time();
    let n0 = t.time.len();
    let mut out = Trajectory::uniform(tf, nodes, nx, nu);
    for k in 0..nodes {
        let s = (k as f64 / (nodes - 1) as f64 * (n0 - 1) as f64).min((n0 - 1) as f64);
        let j = (s.floor() as usize).min(n0 - 2);
        let w = s - j as f64;
        for i in 0..nx {
            out.state
                .push((1.0 - w) * t.state_at(j)[i] + w * t.state_at(j + 1)[i]);
        }
        for i in 0..nu {
            out.control
                .push((1.0 - w) * t.control_at(j)[i] + w * t.control_at(j + 1)[i]);
        }
    }
    out
}

/// Optimises the kick on `model`: each stage of `p.smoothing` from the last one's solution;
/// the iterations and times are the stages' sums.
pub fn optimize(model: &Model, p: &KickProblem) -> Result<Kick, String> {
    let stages = if p.smoothing.is_empty() {
        vec![None]
    } else {
        p.smoothing.clone()
    };
    let mut stage = p.clone();
    let mut done: Option<Kick> = None;
    for s in stages {
        stage.smoothing = vec![s];
        let mut k = optimize_stage(model, &stage, s)?;
        if let Some(d) = &done {
            k.iterations += d.iterations;
            k.solve_time += d.solve_time;
        }
        stage.warm_start = Some(k.trajectory.clone());
        done = Some(k);
    }
    Ok(done.expect("one stage at least"))
}

fn optimize_stage(model: &Model, p: &KickProblem, smoothing: Option<f64>) -> Result<Kick, String> {
    let mut leg = kick_leg(model, p.tendon).map_err(|e| e.0)?;
    if !p.active_scale.is_empty() {
        if p.active_scale.len() != leg.n_muscles() {
            return Err(format!(
                "{} active scales for {} driven muscles",
                p.active_scale.len(),
                leg.n_muscles()
            ));
        }
        leg.set_active_scale(&p.active_scale);
    }
    leg.set_activation_smoothing(smoothing);
    let x0 = start_state(&mut leg);
    let ankle = ankle_body(&leg)?;
    let zero = leg.point(&START, ankle, &[0.0; 3])[1];
    let (nx, nu) = (leg.n_state(), leg.n_control());
    let m = leg.model();
    let mut lo = vec![f64::NEG_INFINITY; nx];
    let mut hi = vec![f64::INFINITY; nx];
    for (j, &k) in leg.free().iter().enumerate() {
        let r = m.coordinates[PELVIS_DOF + k].range;
        (lo[j], hi[j]) = (r[0], r[1]);
        (lo[2 + j], hi[2 + j]) = (-50.0, 50.0);
    }
    let a0 = leg.activation_start();
    let (mut ulo, mut uhi) = (vec![0.0; nu], vec![1.0; nu]);
    for (i, th) in leg.muscles().iter().enumerate() {
        (lo[a0 + i], hi[a0 + i]) = (th.minimum_activation, 1.0);
        // Paper 002 and the issue: excitations in [0.01, 1].
        (ulo[i], uhi[i]) = (0.01f64.max(th.minimum_activation), 1.0);
        if p.tendon == TendonModel::Compliant {
            let l0 = leg.fiber_start();
            (lo[l0 + i], hi[l0 + i]) = (
                th.pennation.minimum_fiber_length,
                3.0 * th.optimal_fiber_length,
            );
        }
    }
    let bounds = Bounds {
        state: (lo, hi),
        control: (ulo, uhi),
        final_time: (0.05, 2.0),
    };
    let first = match &p.warm_start {
        Some(t) if t.n_state == nx && t.n_control == nu && t.time.len() == p.nodes => t.clone(),
        Some(t) if t.n_state == nx && t.n_control == nu => resample(t, p.nodes),
        _ => guess(&leg, &x0, p.target, p.nodes),
    };
    let driven = leg.driven().to_vec();
    let terminal = KickTarget {
        target: p.target,
        ankle,
        zero,
    };
    let mut col = Collocation::new(
        leg,
        terminal,
        Objective::FinalTime(p.effort_weight),
        p.nodes,
        x0,
        bounds,
        &first,
    );
    let settings = crate::collocation::solver_settings(
        p.tolerance,
        p.acceptable_tolerance,
        p.max_iterations,
        p.print_level,
        &p.ipopt_options,
    );
    let (n_var, n_con, nnz) = col.size();
    let (sol, trajectory) = col.solve(&settings);
    let k = trajectory.time.len() - 1;
    let q = [trajectory.state_at(k)[0], trajectory.state_at(k)[1]];
    let ankle_height = col.dynamics.point(&q, ankle, &[0.0; 3])[1] - zero;
    Ok(Kick {
        status: sol.status,
        final_time: trajectory.final_time(),
        final_posture: q,
        ankle_height,
        trajectory,
        variables: n_var,
        constraints: n_con,
        jacobian_nonzeros: nnz,
        iterations: sol.iterations,
        solve_time: sol.solve_time,
        driven,
    })
}

/// The optimal controls re-simulated by the forward dynamics (Dormand–Prince at `tolerance`,
/// the excitations linear between the nodes as the program has them): the state at t_f.
pub fn resimulate(
    leg: &mut FreeLeg,
    t: &Trajectory,
    tolerance: f64,
) -> Result<Vec<f64>, OdeStatus> {
    crate::collocation::resimulate(leg, t, tolerance)
}
