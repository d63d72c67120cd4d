//! The minimal-effort press of a pedal (issue 33, point 6): the seated driver of
//! `python/myofmu_tools/pedal/clutch_motion.py` moves the pedal through its travel against
//! its spring in a given time with the least `∫ Σ u² dt`, so that a pedal designer sees an
//! optimal press, not only the prescribed minimum-jerk one.
//!
//! The foot is held on the pad: the contact point on the ball of the foot on the pedal's
//! straight path, the foot pitch rolling with the travel (clutch_motion's rule), so the leg
//! is a closed chain of one degree of freedom, the travel `s`. Its posture `q(s)` (hip
//! flexion, hip adduction, knee, ankle; the other leg coordinates at 0, the pelvis fixed on
//! the seat) is the FMU's own foot-contact inverse kinematics ([`FootContact::solve`], the
//! FMU's `motion_input = 1`), which also gives `J = dq/ds` and `J' = d²q/ds²` exactly (the
//! target's rate `dp/ds` and acceleration 0 along a straight path). Then `qd = J sd`,
//! `qdd = J sdd + J' sd²`, and the leg's equations of motion projected on `s` (the pad's
//! other constraint forces do no work along it):
//!
//! `(Jᵀ M J + m_pedal) sdd = Jᵀ (R F(a) − b(q, qd) − M J' sd²) − (preload + k s)`
//!
//! with both sides from the recursive Newton–Euler inverse dynamics (`b + M J' sd²` is the
//! inverse dynamics at `qdd = J' sd²`; `Jᵀ M J` the difference of a second one at
//! `qdd = J' sd² + J`), gravity included. States `(s, sd, a)`: one activation per muscle
//! with a moment arm about one of the four coordinates (Thelen's first-order dynamics, as
//! [`crate::FreeLeg`]); rigid tendons only (the compliant tendon's fiber states are not
//! carried here). Controls: the excitations, in `[0.01, 1]`.
//!
//! Jacobian: the activation rows analytic, `d sdd / d a_i = Jᵀ r_i F_max,i(l, v) / D`
//! analytic, `d sdd / d(s, sd)` central differences of the scalar acceleration.
use crate::collocation::{Bounds, Collocation, Dynamics, Objective, Terminal, Trajectory};
use crate::dynamics::{activation_partials, smooth_activation};
use myofmu::model::PELVIS_DOF;
use myofmu::model::{ContactTarget, ExternalLoad, FootContact, Model, Start, Workspace};
use myofmu::muscle::Thelen;

/// The seat, the pedal and its spring: `clutch_motion.ClutchSetup`'s defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct PressSetup {
    /// Pelvis tilt (rad), a seated driver's posterior tilt.
    pub pelvis_tilt: f64,
    /// The right hip joint centre (x, y) in ground (m).
    pub hip_position: [f64; 2],
    /// The contact point (x, y) with the pedal released (m).
    pub pedal_rest: [f64; 2],
    /// The travel direction above the horizontal (rad).
    pub pedal_angle: f64,
    /// The pedal's plane: z of the contact point (m).
    pub pedal_z: f64,
    /// Full travel (m).
    pub travel: f64,
    /// Time to press it fully (s).
    pub duration: f64,
    /// Foot pitch at rest (rad) and its change over the full travel.
    pub foot_pitch_rest: f64,
    pub foot_roll: f64,
    /// Spring force released (N) and stiffness (N/m).
    pub preload: f64,
    pub stiffness: f64,
    /// The pedal's mass moving with the foot (kg): 0, clutch_motion has the spring only.
    pub pedal_mass: f64,
    /// The contact point in the calcn frame (m): the ball of the foot.
    pub contact_point: [f64; 3],
}

impl Default for PressSetup {
    fn default() -> Self {
        PressSetup {
            pelvis_tilt: -0.2,
            hip_position: [0.0, 0.30],
            pedal_rest: [0.70, 0.05],
            pedal_angle: (-15f64).to_radians(),
            pedal_z: 0.1004,
            travel: 0.150,
            duration: 1.0,
            foot_pitch_rest: 45f64.to_radians(),
            foot_roll: (-10f64).to_radians(),
            preload: 30.0,
            stiffness: 600.0,
            pedal_mass: 0.0,
            contact_point: [0.16, -0.02, 0.0],
        }
    }
}

impl PressSetup {
    /// The unit travel direction (ground).
    pub fn direction(&self) -> [f64; 3] {
        [self.pedal_angle.cos(), self.pedal_angle.sin(), 0.0]
    }
    /// The spring's force against the travel (N).
    pub fn spring(&self, s: f64) -> f64 {
        self.preload + self.stiffness * s
    }
    /// The foot's target at travel `s`, its rates per unit travel (`dp/ds`, and 0: the path
    /// is straight and the roll linear).
    pub fn target(&self, s: f64) -> ContactTarget {
        let d = self.direction();
        let roll = self.foot_roll / self.travel;
        ContactTarget {
            position: [
                self.pedal_rest[0] + s * d[0],
                self.pedal_rest[1] + s * d[1],
                self.pedal_z,
            ],
            velocity: [d[0], d[1], 0.0],
            acceleration: [0.0; 3],
            pitch: self.foot_pitch_rest + s * roll,
            pitch_rate: roll,
            pitch_acceleration: 0.0,
        }
    }
}

/// clutch_motion's minimum-jerk travel `S (10τ³ − 15τ⁴ + 6τ⁵)`, `τ = t / T`: `(s, sd)`.
pub fn min_jerk(travel: f64, duration: f64, t: f64) -> (f64, f64) {
    let r = (t / duration).clamp(0.0, 1.0);
    let p = r * r * r * (10.0 - 15.0 * r + 6.0 * r * r);
    let v = 30.0 * r * r * (1.0 - r) * (1.0 - r);
    (travel * p, travel * v / duration)
}

/// The leg with the foot on the pedal: the ODE of `(s, sd, a)`.
pub struct PressLeg {
    model: Model,
    muscles: Vec<Thelen>,
    driven: Vec<usize>,
    setup: PressSetup,
    ws: Workspace,
    contact: FootContact,
    /// The posture at `s = 0` (every coordinate): where each inverse kinematics starts, so
    /// that `q(s)` is a function of `s` alone.
    rest: Vec<f64>,
    q: Vec<f64>,
    dq: Vec<f64>,
    ddq: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau0: Vec<f64>,
    /// Per muscle, `Jᵀ r_i` (m: the force's lever along the travel) and `F_max,i`, the
    /// full-activation active force, at the last [`PressLeg::mechanics`].
    lever: Vec<f64>,
    fmax: Vec<f64>,
    force: Vec<f64>,
    smoothing: Option<f64>,
    /// Postures the inverse kinematics did not reach.
    pub unreached: u64,
}

/// A muscle is driven when its moment arm about one of the solved coordinates exceeds this
/// (m) at one of the sampled postures of the press.
const CROSSING: f64 = 1e-6;

impl PressLeg {
    /// The leg of `model` on the pedal of `setup`.
    pub fn new(model: &Model, setup: &PressSetup) -> Result<PressLeg, String> {
        let contact = FootContact::new(model)?;
        let nc = model.n_coordinates();
        let mut q = vec![0.0; nc];
        pelvis_on_seat(model, setup, &mut q)?;
        let mut m = model.clone();
        let mut leg = PressLeg {
            muscles: Vec::new(),
            driven: Vec::new(),
            setup: setup.clone(),
            ws: Workspace::new(model),
            contact,
            rest: q.clone(),
            q,
            dq: vec![0.0; nc],
            ddq: vec![0.0; nc],
            qd: vec![0.0; nc],
            qdd: vec![0.0; nc],
            tau0: vec![0.0; model.n_leg()],
            lever: Vec::new(),
            fmax: Vec::new(),
            force: Vec::new(),
            smoothing: None,
            unreached: 0,
            model: model.clone(),
        };
        // The rest posture from the seeds, then the muscles that act along the path.
        let (mut qq, mut qd, mut qdd) = (leg.q.clone(), vec![0.0; nc], vec![0.0; nc]);
        let sol = leg.contact.solve(
            &leg.model,
            &mut leg.ws,
            &setup.contact_point,
            &setup.target(0.0),
            Start::Seeds,
            &mut qq,
            &mut qd,
            &mut qdd,
        );
        if !sol.reached {
            return Err(format!(
                "the pedal at rest is out of the leg's reach ({:.1e} m)",
                sol.position_error
            ));
        }
        leg.rest = qq;
        let driven = leg.acting_muscles()?;
        m.muscles = driven.iter().map(|&i| model.muscles[i].clone()).collect();
        m.validate()?;
        leg.muscles = m.thelen_models().iter().cloned().collect();
        leg.ws = Workspace::new(&m);
        leg.model = m;
        let nm = driven.len();
        leg.driven = driven;
        (leg.lever, leg.fmax, leg.force) = (vec![0.0; nm], vec![0.0; nm], vec![0.0; nm]);
        Ok(leg)
    }

    /// The muscles with a moment arm about a solved coordinate at 5 postures along the travel.
    fn acting_muscles(&mut self) -> Result<Vec<usize>, String> {
        let n = self.model.muscles.len();
        let mut acts = vec![false; n];
        let unknowns = self.contact.unknowns();
        for j in 0..5 {
            let s = self.setup.travel * j as f64 / 4.0;
            if !self.posture(s) {
                return Err(format!("the pedal at {s} m is out of the leg's reach"));
            }
            let zero = vec![0.0; self.q.len()];
            self.model.kinematics(&mut self.ws, &self.q, &zero, &zero);
            self.model.muscle_geometry(&mut self.ws, &self.q, &zero);
            for (i, a) in acts.iter_mut().enumerate() {
                *a |= unknowns
                    .iter()
                    .any(|&k| self.ws.moment_arm(i, k - PELVIS_DOF).abs() > CROSSING);
            }
        }
        Ok((0..n).filter(|&i| acts[i]).collect())
    }

    /// `q(s)`, `dq/ds`, `d²q/ds²` (every coordinate) into `q`, `dq`, `ddq`; false if the
    /// pedal there is out of reach.
    fn posture(&mut self, s: f64) -> bool {
        self.q.copy_from_slice(&self.rest);
        self.dq.iter_mut().for_each(|v| *v = 0.0);
        self.ddq.iter_mut().for_each(|v| *v = 0.0);
        let sol = self.contact.solve(
            &self.model,
            &mut self.ws,
            &self.setup.contact_point,
            &self.setup.target(s),
            Start::Previous,
            &mut self.q,
            &mut self.dq,
            &mut self.ddq,
        );
        if !sol.reached {
            self.unreached += 1;
        }
        sol.reached
    }

    /// The travel's acceleration at `(s, sd)` with activations `a`; also `Jᵀ r_i`, `F_max,i`
    /// and the muscle forces into `lever`, `fmax`, `force`, and returns `(sdd, D)`, `D` the
    /// generalized mass along the travel. `None` where the pedal is out of reach.
    pub fn mechanics(&mut self, s: f64, sd: f64, a: &[f64]) -> Option<(f64, f64)> {
        if !self.posture(s) {
            return None;
        }
        let nc = self.q.len();
        for k in 0..nc {
            self.qd[k] = self.dq[k] * sd;
            self.qdd[k] = self.ddq[k] * sd * sd;
        }
        let m = &self.model;
        let load = ExternalLoad::default();
        m.kinematics(&mut self.ws, &self.q, &self.qd, &self.qdd);
        m.muscle_geometry(&mut self.ws, &self.q, &self.qd);
        m.inverse_dynamics(&mut self.ws, &load);
        self.tau0.copy_from_slice(&self.ws.tau);
        let dq = &self.dq[PELVIS_DOF..];
        let mut work = 0.0;
        for (i, th) in self.muscles.iter().enumerate() {
            let (lmt, vmt) = (self.ws.length[i], self.ws.speed[i]);
            self.lever[i] = dq
                .iter()
                .enumerate()
                .map(|(k, d)| d * self.ws.moment_arm(i, k))
                .sum();
            self.force[i] = th.rigid_force(th.clamp_activation(a[i]), lmt, vmt);
            self.fmax[i] = th.rigid_max_active_force(lmt, vmt);
            work += self.lever[i] * self.force[i];
        }
        let bias: f64 = dq.iter().zip(&self.tau0).map(|(d, t)| d * t).sum();
        for k in 0..nc {
            self.qdd[k] += self.dq[k];
        }
        m.kinematics(&mut self.ws, &self.q, &self.qd, &self.qdd);
        m.inverse_dynamics(&mut self.ws, &load);
        let mass: f64 = dq
            .iter()
            .zip(self.ws.tau.iter().zip(&self.tau0))
            .map(|(d, (t1, t0))| d * (t1 - t0))
            .sum::<f64>()
            + self.setup.pedal_mass;
        let sdd = (work - bias - self.setup.spring(s)) / mass;
        (sdd.is_finite() && mass > 0.0).then_some((sdd, mass))
    }

    /// Blends Thelen's switch between the activation time constants (as
    /// [`crate::FreeLeg::set_activation_smoothing`]); `None`: Thelen's, exact.
    pub fn set_activation_smoothing(&mut self, b: Option<f64>) {
        self.smoothing = b;
    }
    /// The reduced model (the driven muscles only).
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn setup(&self) -> &PressSetup {
        &self.setup
    }
    pub fn muscles(&self) -> &[Thelen] {
        &self.muscles
    }
    /// The driven muscles' indices in the model the leg was made from.
    pub fn driven(&self) -> &[usize] {
        &self.driven
    }
    pub fn n_muscles(&self) -> usize {
        self.muscles.len()
    }
    /// The muscle forces (N) of the last [`PressLeg::mechanics`].
    pub fn forces(&self) -> &[f64] {
        &self.force
    }
    /// The leg coordinates (rad) and speeds at travel `s` and speed `sd`; `None` out of reach.
    pub fn leg_state(&mut self, s: f64, sd: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        if !self.posture(s) {
            return None;
        }
        let q = self.q[PELVIS_DOF..].to_vec();
        let qd = self.dq[PELVIS_DOF..].iter().map(|d| d * sd).collect();
        Some((q, qd))
    }

    /// The activations that hold the pedal at rest at `s = 0` with the least
    /// `Σ (a_i − a_min,i)²`: `a_i = a_min,i + max(λ c_i, 0)`, `c_i = Jᵀ r_i F_max,i`, the
    /// muscles that push the way the rest needs; at their minimum if none can.
    pub fn holding_activations(&mut self) -> Vec<f64> {
        let amin: Vec<f64> = self.muscles.iter().map(|m| m.minimum_activation).collect();
        let Some((sdd, mass)) = self.mechanics(0.0, 0.0, &amin) else {
            return amin;
        };
        // The generalized force missing for rest, and each muscle's per unit activation.
        let need = -sdd * mass;
        let c: Vec<f64> = (0..amin.len())
            .map(|i| self.lever[i] * self.fmax[i])
            .collect();
        let sum: f64 = c
            .iter()
            .filter(|&&ci| ci * need > 0.0)
            .map(|ci| ci * ci)
            .sum();
        if sum <= 0.0 {
            return amin;
        }
        let lambda = need / sum;
        amin.iter()
            .zip(&c)
            .map(|(m, ci)| (m + (lambda * ci).max(0.0)).min(1.0))
            .collect()
    }

    fn activation_rate(&self, i: usize, a: f64, u: f64) -> f64 {
        match self.smoothing {
            None => self.muscles[i].activation_rate(a, u),
            Some(b) => smooth_activation(&self.muscles[i], b, a, u).0,
        }
    }
}

/// The pelvis coordinates that put the hip joint centre (the femur's origin) at
/// `setup.hip_position`, tilted by `setup.pelvis_tilt`, into `q`.
fn pelvis_on_seat(model: &Model, setup: &PressSetup, q: &mut [f64]) -> Result<(), String> {
    let idx = |n: &str| {
        model
            .coordinate_index(n)
            .ok_or_else(|| format!("the model has no {n}"))
    };
    let (tilt, tx, ty) = (idx("pelvis_tilt")?, idx("pelvis_tx")?, idx("pelvis_ty")?);
    let femur = format!("femur_{}", model.side);
    let femur = model
        .body_index(&femur)
        .ok_or_else(|| format!("the model has no body {femur}"))?;
    q[tilt] = setup.pelvis_tilt;
    let zero = vec![0.0; q.len()];
    let mut ws = Workspace::new(model);
    model.kinematics(&mut ws, q, &zero, &zero);
    let hip = model.point_in_ground(&ws, femur, &[0.0; 3]);
    q[tx] = setup.hip_position[0] - hip.x;
    q[ty] = setup.hip_position[1] - hip.y;
    Ok(())
}

impl Dynamics for PressLeg {
    fn n_state(&self) -> usize {
        2 + self.muscles.len()
    }
    fn n_control(&self) -> usize {
        self.muscles.len()
    }
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]) -> bool {
        let Some((sdd, _)) = self.mechanics(x[0], x[1], &x[2..]) else {
            return false;
        };
        dx[0] = x[1];
        dx[1] = sdd;
        for i in 0..self.muscles.len() {
            dx[2 + i] = self.activation_rate(i, x[2 + i], u[i]);
        }
        dx.iter().all(|v| v.is_finite())
    }
    fn jacobian(
        &mut self,
        x: &[f64],
        u: &[f64],
        dx: &mut [f64],
        jx: &mut [f64],
        ju: &mut [f64],
    ) -> bool {
        let (n, nm) = (self.n_state(), self.n_muscles());
        jx.iter_mut().for_each(|v| *v = 0.0);
        ju.iter_mut().for_each(|v| *v = 0.0);
        let a = &x[2..];
        // Central differences in s and sd of the acceleration.
        for c in 0..2 {
            let h = 1e-6 * (1.0 + x[c].abs());
            let (mut p, mut m) = ([x[0], x[1]], [x[0], x[1]]);
            p[c] += h;
            m[c] -= h;
            let (Some((fp, _)), Some((fm, _))) =
                (self.mechanics(p[0], p[1], a), self.mechanics(m[0], m[1], a))
            else {
                return false;
            };
            jx[n + c] = (fp - fm) / (2.0 * h);
        }
        // The state itself last: lever, fmax in place.
        let Some((sdd, mass)) = self.mechanics(x[0], x[1], a) else {
            return false;
        };
        dx[0] = x[1];
        dx[1] = sdd;
        for i in 0..nm {
            dx[2 + i] = self.activation_rate(i, a[i], u[i]);
        }
        jx[1] = 1.0;
        for (i, th) in self.muscles.iter().enumerate() {
            let ai = a[i];
            let inside = ai >= th.minimum_activation && ai <= 1.0;
            if inside {
                jx[n + 2 + i] = self.lever[i] * self.fmax[i] / mass;
            }
            let (da, du) = match self.smoothing {
                None => activation_partials(th, ai, u[i]),
                Some(b) => {
                    let (_, da, du) = smooth_activation(th, b, ai, u[i]);
                    (da, du)
                }
            };
            jx[(2 + i) * n + 2 + i] = da;
            ju[(2 + i) * nm + i] = du;
        }
        dx.iter().all(|v| v.is_finite()) && jx.iter().all(|v| v.is_finite())
    }
    fn state_pattern(&self) -> Vec<(usize, usize)> {
        let nm = self.n_muscles();
        let mut p = vec![(0, 1), (1, 0), (1, 1)];
        p.extend((0..nm).map(|i| (1, 2 + i)));
        p.extend((0..nm).map(|i| (2 + i, 2 + i)));
        p
    }
    fn control_pattern(&self) -> Vec<(usize, usize)> {
        (0..self.n_muscles()).map(|i| (2 + i, i)).collect()
    }
}

/// Where the press ends: the pedal held at full travel, `sd = 0` and `sdd = 0` (the
/// muscles hold the spring; without it the cheapest "rest" is the turning point of a bounce,
/// the pedal flying back the instant after). On a prescribed path, whose nodes fix the travel
/// already, the travel is left out.
pub struct PressEnd {
    pub travel: Option<f64>,
    /// The leg's state size (the acceleration depends on every activation).
    pub n_state: usize,
}

impl Terminal<PressLeg> for PressEnd {
    fn conditions(&self) -> usize {
        2 + usize::from(self.travel.is_some())
    }
    fn eval(&self, leg: &mut PressLeg, x: &[f64], g: &mut [f64]) -> bool {
        let Some((sdd, _)) = leg.mechanics(x[0], x[1], &x[2..]) else {
            return false;
        };
        g[0] = x[1];
        g[1] = sdd;
        if let Some(t) = self.travel {
            g[2] = x[0] - t;
        }
        true
    }
    fn jacobian(&self, leg: &mut PressLeg, x: &[f64], jac: &mut [f64]) -> bool {
        let (n, nu) = (leg.n_state(), leg.n_control());
        let (mut dx, mut jx, mut ju) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * nu]);
        // The acceleration does not depend on the excitations: any will do.
        if !leg.jacobian(x, &x[2..], &mut dx, &mut jx, &mut ju) {
            return false;
        }
        jac.iter_mut().for_each(|v| *v = 0.0);
        jac[1] = 1.0;
        jac[n..2 * n].copy_from_slice(&jx[n..2 * n]);
        if self.travel.is_some() {
            jac[2 * n] = 1.0;
        }
        true
    }
    fn columns(&self) -> Vec<usize> {
        (0..self.n_state).collect()
    }
}

/// How far the travel may pass its ends on the way (m): not at all for the pedal's stops,
/// but an interior-point solver needs the end condition `s = travel` off the bound.
const SLACK: f64 = 0.01;

/// A press to optimise.
#[derive(Clone, Debug)]
pub struct PressProblem {
    pub nodes: usize,
    pub setup: PressSetup,
    /// The travel prescribed at the nodes: clutch_motion's minimum-jerk press (the muscles
    /// still chosen with the least effort), the comparison for the free optimum.
    pub prescribed: bool,
    /// The pedal never moves back (its speed ≥ 0 at the nodes and midpoints). Without it
    /// the least-effort press rides the leg-and-spring's 3 Hz oscillation, out and back
    /// (0, 86, 50, 96, 40, 150 mm at its turning points on 20 nodes), for 19 % less effort
    /// than the forward-only one. Not the default: on 8 nodes it does not converge in 1000
    /// iterations (on 20 in 279).
    pub forward_only: bool,
    /// IPOPT's `tol` and `acceptable_tol` (as [`crate::kick::KickProblem`]).
    pub tolerance: f64,
    pub acceptable_tolerance: f64,
    /// The activation dynamics' blending, stage by stage (as the kick's: 50 then 500).
    pub smoothing: Vec<Option<f64>>,
    pub max_iterations: u32,
    pub print_level: i32,
    /// More IPOPT options, set last.
    pub ipopt_options: Vec<(String, myofmu_nlp::OptionValue)>,
}

impl Default for PressProblem {
    fn default() -> Self {
        PressProblem {
            nodes: 20,
            setup: PressSetup::default(),
            prescribed: false,
            forward_only: false,
            tolerance: 1e-6,
            acceptable_tolerance: 1e-2,
            smoothing: vec![Some(50.0), Some(500.0)],
            max_iterations: 1000,
            print_level: 0,
            ipopt_options: Vec::new(),
        }
    }
}

/// An optimised press.
#[derive(Clone, Debug)]
pub struct Press {
    pub status: myofmu_nlp::Status,
    pub trajectory: Trajectory,
    /// `∫ Σ u² dt` (s).
    pub effort: f64,
    /// The travel and its speed at the end (m, m/s).
    pub final_travel: f64,
    pub final_speed: f64,
    /// The largest constraint violation (dynamics, end) of the solution.
    pub max_violation: f64,
    pub variables: usize,
    pub constraints: usize,
    pub jacobian_nonzeros: usize,
    pub iterations: usize,
    pub solve_time: std::time::Duration,
    /// Driven muscles (indices in the model) in the state's order.
    pub driven: Vec<usize>,
}

/// The first guess: the minimum-jerk press, the activations and excitations holding the
/// pedal at rest throughout (a floor of 0.05).
fn guess(x0: &[f64], setup: &PressSetup, nodes: usize) -> Trajectory {
    let (nx, nu) = (x0.len(), x0.len() - 2);
    let tf = setup.duration;
    let mut t = Trajectory::uniform(tf, nodes, nx, nu);
    for k in 0..nodes {
        let (s, sd) = min_jerk(setup.travel, tf, t.time[k]);
        t.state.extend_from_slice(&[s, sd]);
        t.state.extend(x0[2..].iter().map(|a| a.max(0.05)));
        t.control.extend(x0[2..].iter().map(|a| a.max(0.05)));
    }
    t.state[2..nx].copy_from_slice(&x0[2..]);
    t
}

/// Optimises the press on `model`: each stage of `p.smoothing` from the last one's
/// solution; iterations and times summed over the stages.
pub fn optimize(model: &Model, p: &PressProblem) -> Result<Press, String> {
    let stages = if p.smoothing.is_empty() {
        vec![None]
    } else {
        p.smoothing.clone()
    };
    let mut done: Option<Press> = None;
    for s in stages {
        let warm = done.as_ref().map(|d| d.trajectory.clone());
        let mut r = optimize_stage(model, p, s, warm)?;
        if let Some(d) = &done {
            r.iterations += d.iterations;
            r.solve_time += d.solve_time;
        }
        done = Some(r);
    }
    Ok(done.expect("one stage at least"))
}

/// The leg of the press, its rest state (the holding activations) and the program's bounds.
pub fn press_leg(
    model: &Model,
    setup: &PressSetup,
) -> Result<(PressLeg, Vec<f64>, Bounds), String> {
    let mut leg = PressLeg::new(model, setup)?;
    let nm = leg.n_muscles();
    let mut x0 = vec![0.0; 2 + nm];
    x0[2..].copy_from_slice(&leg.holding_activations());
    let (mut lo, mut hi) = (vec![-SLACK, -2.0], vec![setup.travel + SLACK, 2.0]);
    let (mut ulo, mut uhi) = (Vec::new(), Vec::new());
    for th in leg.muscles() {
        lo.push(th.minimum_activation);
        hi.push(1.0);
        // The issue: excitations in [0.01, 1].
        ulo.push(0.01f64.max(th.minimum_activation));
        uhi.push(1.0);
    }
    let t = setup.duration;
    let bounds = Bounds {
        state: (lo, hi),
        control: (ulo, uhi),
        final_time: (t, t),
    };
    Ok((leg, x0, bounds))
}

fn optimize_stage(
    model: &Model,
    p: &PressProblem,
    smoothing: Option<f64>,
    warm: Option<Trajectory>,
) -> Result<Press, String> {
    let setup = &p.setup;
    let (mut leg, x0, mut bounds) = press_leg(model, setup)?;
    if p.forward_only {
        bounds.state.0[1] = 0.0;
    }
    leg.set_activation_smoothing(smoothing);
    let driven = leg.driven().to_vec();
    let first = warm.unwrap_or_else(|| guess(&x0, setup, p.nodes));
    let terminal = PressEnd {
        travel: (!p.prescribed).then_some(setup.travel),
        n_state: leg.n_state(),
    };
    let mut col = Collocation::new(
        leg,
        terminal,
        Objective::Effort,
        p.nodes,
        x0,
        bounds,
        &first,
    );
    if p.prescribed {
        for k in 1..p.nodes {
            let t = setup.duration * k as f64 / (p.nodes - 1) as f64;
            col.fix_state(k, 0, min_jerk(setup.travel, setup.duration, t).0);
        }
    }
    let settings = myofmu_nlp::Settings {
        // 30 steps of the quasi-Newton Hessian rather than 6: the optimal press on 8
        // nodes ends (acceptably) in 440 iterations instead of not in 1000.
        limited_memory_max_history: 30,
        ..crate::collocation::solver_settings(
            p.tolerance,
            p.acceptable_tolerance,
            p.max_iterations,
            p.print_level,
            &p.ipopt_options,
        )
    };
    let (n_var, n_con, nnz) = col.size();
    let (sol, trajectory) = col.solve(&settings);
    let last = trajectory.state_at(p.nodes - 1);
    Ok(Press {
        status: sol.status,
        effort: crate::collocation::effort(&trajectory),
        final_travel: last[0],
        final_speed: last[1],
        max_violation: sol.constraints.iter().fold(0.0, |m, g| m.max(g.abs())),
        trajectory,
        variables: n_var,
        constraints: n_con,
        jacobian_nonzeros: nnz,
        iterations: sol.iterations,
        solve_time: sol.solve_time,
        driven,
    })
}

/// The muscle forces (N) at every node of `t`, `N × n_muscles`; per muscle its peak.
pub fn peak_forces(leg: &mut PressLeg, t: &Trajectory) -> Vec<f64> {
    let mut peak = vec![0.0f64; leg.n_muscles()];
    for k in 0..t.time.len() {
        let x = t.state_at(k);
        if leg.mechanics(x[0], x[1], &x[2..]).is_some() {
            for (p, f) in peak.iter_mut().zip(leg.forces()) {
                *p = p.max(*f);
            }
        }
    }
    peak
}
