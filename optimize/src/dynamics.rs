//! The leg an optimal-control problem moves: a few coordinates free, every other one held,
//! the muscles that cross the free ones driven. Its ODE is the forward dynamics of
//! [`myofmu::forward`] (the FMU's forward mode), restricted; its Jacobian is what the
//! collocation needs.
//!
//! State `x = (q_free, qd_free, a, l_ce)` (the free coordinates in model order, then one
//! activation per driven muscle, then with a compliant tendon one fiber length per driven
//! muscle), control `u` = one excitation per driven muscle.
//!
//! The Jacobian is exact where the structure allows and differenced where it does not:
//! - `d qd / d qd_free`: the identity;
//! - activation rates in `a_i`, `u_i`: analytic (Thelen's first-order dynamics, as OpenSim
//!   4.6's `MuscleFirstOrderActivationDynamicModel`);
//! - accelerations in the activations (rigid tendon) or the tendon forces (compliant): the
//!   chain `dqdd/dF_i = M⁻¹ r_i`, with the moment arms `r_i` of the state and `M⁻¹`'s columns
//!   from the articulated-body pass, which is affine in the generalized forces (one pass per
//!   free coordinate, on the kinematics already in place); `dF_i/da_i` analytic (rigid),
//!   `dF_i/dl_i` a central difference of the muscle's own scalar function (compliant);
//! - everything in `q_free` and `qd_free` (paths, conditional points, mass matrix, bias
//!   forces): central differences of the whole derivative, `2 × 2 n_free` evaluations.
use myofmu::forward::{state_derivative, ForwardLegWorkspace, Inputs, MuscleDriven, StateLayout};
use myofmu::model::{Model, PELVIS_DOF};
use myofmu::muscle::{TendonModel, Thelen};

use crate::collocation::Dynamics;

/// The leg of a problem: which coordinates are free, which muscles are driven, and the
/// scratch of its evaluations.
pub struct FreeLeg {
    model: Model,
    muscles: Vec<Thelen>,
    tendon: TendonModel,
    /// Indices among the leg coordinates.
    free: Vec<usize>,
    /// The driven muscles' indices in the model the leg was made from.
    driven: Vec<usize>,
    pelvis: [f64; PELVIS_DOF],
    fws: ForwardLegWorkspace,
    inputs: Inputs,
    x_full: Vec<f64>,
    dx_full: Vec<f64>,
    dx_plus: Vec<f64>,
    dx_minus: Vec<f64>,
    x_work: Vec<f64>,
    tau: Vec<f64>,
    qdd: Vec<f64>,
    qdd0: Vec<f64>,
    /// `M⁻¹` restricted to the free coordinates, row-major `n_free × n_free`.
    minv: Vec<f64>,
    /// With `Some(b)`, the activation dynamics' switch between its time constants blended
    /// smoothly over `|u - a| ~ 1/b` (De Groote et al. 2016's tanh), for the optimiser.
    smoothing: Option<f64>,
}

/// Why a leg cannot be made.
#[derive(Debug, Clone, PartialEq)]
pub struct LegError(pub String);

impl std::fmt::Display for LegError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LegError {}

/// A muscle crosses a coordinate when its moment arm about it exceeds this anywhere on the
/// coordinate's range (m): the gait2392 muscles that do not cross a joint have exactly 0.
const CROSSING: f64 = 1e-6;

impl FreeLeg {
    /// `model` with the leg coordinates `free` (OpenSim names) free, every other leg
    /// coordinate locked at its value in `hold` (leg coordinates in model order, rad or m),
    /// the pelvis fixed at `pelvis`, and the muscles that cross a free coordinate driven
    /// (the others cannot move it and are left out).
    pub fn new(
        model: &Model,
        free: &[&str],
        hold: &[f64],
        pelvis: [f64; PELVIS_DOF],
        tendon: TendonModel,
    ) -> Result<FreeLeg, LegError> {
        let nl = model.n_leg();
        if hold.len() != nl {
            return Err(LegError(format!(
                "{} held values for {nl} leg coordinates",
                hold.len()
            )));
        }
        let mut free_idx = Vec::new();
        for name in free {
            let c = model
                .coordinate_index(name)
                .filter(|&c| c >= PELVIS_DOF)
                .ok_or_else(|| LegError(format!("no leg coordinate {name}")))?;
            if model.coordinates[c].locked {
                return Err(LegError(format!("{name} is locked in the model")));
            }
            free_idx.push(c - PELVIS_DOF);
        }
        free_idx.sort_unstable();
        free_idx.dedup();
        let mut m = model.clone();
        for (k, co) in m.coordinates[PELVIS_DOF..].iter_mut().enumerate() {
            if !free_idx.contains(&k) {
                co.locked = true;
                co.default_value = hold[k];
            }
        }
        let driven = crossing_muscles(&m, &free_idx, pelvis);
        if driven.is_empty() {
            return Err(LegError("no muscle crosses the free coordinates".into()));
        }
        m.muscles = driven.iter().map(|&i| model.muscles[i].clone()).collect();
        m.validate().map_err(LegError)?;
        let muscles: Vec<Thelen> = m.thelen_models().iter().cloned().collect();
        let nm = muscles.len();
        let lay = StateLayout::new(&m, tendon);
        let nf = free_idx.len();
        let n_state = 2 * nf + nm * (1 + usize::from(tendon == TendonModel::Compliant));
        Ok(FreeLeg {
            fws: ForwardLegWorkspace::new(&m),
            inputs: Inputs::constant(&m, 0.0, pelvis),
            x_full: vec![0.0; lay.len()],
            dx_full: vec![0.0; lay.len()],
            dx_plus: vec![0.0; n_state],
            dx_minus: vec![0.0; n_state],
            x_work: vec![0.0; n_state],
            tau: vec![0.0; nl],
            qdd: vec![0.0; nl],
            qdd0: vec![0.0; nl],
            minv: vec![0.0; nf * nf],
            model: m,
            muscles,
            tendon,
            free: free_idx,
            driven,
            pelvis,
            smoothing: None,
        })
    }

    /// Blends the activation dynamics' two time constants with `0.5 + 0.5 tanh(b (u - a))`
    /// (De Groote et al. 2016, as OpenSim Moco's muscles) instead of Thelen's switch at
    /// `u = a`, whose kink stalls a Newton-type optimiser; `None`: Thelen's, exact.
    pub fn set_activation_smoothing(&mut self, b: Option<f64>) {
        self.smoothing = b;
    }

    /// Per driven muscle, the scale of its active force (what fatigue leaves of it; 1 fresh).
    pub fn set_active_scale(&mut self, scale: &[f64]) {
        self.inputs.active_scale.copy_from_slice(scale);
    }

    /// The reduced model: the held coordinates locked, the driven muscles only.
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn muscles(&self) -> &[Thelen] {
        &self.muscles
    }
    pub fn tendon(&self) -> TendonModel {
        self.tendon
    }
    pub fn pelvis(&self) -> [f64; PELVIS_DOF] {
        self.pelvis
    }
    /// The free coordinates (indices among the leg coordinates).
    pub fn free(&self) -> &[usize] {
        &self.free
    }
    /// The driven muscles' indices in the model the leg was made from.
    pub fn driven(&self) -> &[usize] {
        &self.driven
    }
    pub fn n_free(&self) -> usize {
        self.free.len()
    }
    pub fn n_muscles(&self) -> usize {
        self.muscles.len()
    }
    /// Where the activations start in `x`.
    pub fn activation_start(&self) -> usize {
        2 * self.n_free()
    }
    /// Where the fiber lengths start in `x` (with a compliant tendon).
    pub fn fiber_start(&self) -> usize {
        2 * self.n_free() + self.n_muscles()
    }
    fn layout(&self) -> StateLayout {
        StateLayout::new(&self.model, self.tendon)
    }

    /// The full forward state of the reduced model from the leg's `x` (held coordinates at
    /// their values, at rest).
    pub fn full_state(&self, x: &[f64], full: &mut [f64]) {
        let lay = self.layout();
        let (nf, nm) = (self.n_free(), self.n_muscles());
        for (k, co) in self.model.coordinates[PELVIS_DOF..].iter().enumerate() {
            full[lay.q().start + k] = co.default_value;
            full[lay.qd().start + k] = 0.0;
        }
        for (j, &k) in self.free.iter().enumerate() {
            full[lay.q().start + k] = x[j];
            full[lay.qd().start + k] = x[nf + j];
        }
        full[lay.activation()].copy_from_slice(&x[2 * nf..2 * nf + nm]);
        if self.tendon == TendonModel::Compliant {
            full[lay.fiber()].copy_from_slice(&x[2 * nf + nm..]);
        }
    }

    fn reduce(&self, full: &[f64], x: &mut [f64]) {
        let lay = self.layout();
        let (nf, nm) = (self.n_free(), self.n_muscles());
        for (j, &k) in self.free.iter().enumerate() {
            x[j] = full[lay.q().start + k];
            x[nf + j] = full[lay.qd().start + k];
        }
        x[2 * nf..2 * nf + nm].copy_from_slice(&full[lay.activation()]);
        if self.tendon == TendonModel::Compliant {
            x[2 * nf + nm..].copy_from_slice(&full[lay.fiber()]);
        }
    }

    /// Evaluates the reduced model's derivative at `x`, `u` into `dx_full`.
    fn full_derivative(&mut self, x: &[f64], u: &[f64]) -> bool {
        let mut full = std::mem::take(&mut self.x_full);
        self.full_state(x, &mut full);
        self.inputs.excitation.copy_from_slice(u);
        let sys = MuscleDriven::new(&self.model, &self.muscles, self.tendon);
        let ok = state_derivative(
            &sys,
            &mut self.fws,
            &self.inputs,
            0.0,
            &full,
            &mut self.dx_full,
        )
        .is_ok();
        self.x_full = full;
        ok
    }

    /// The initial state at rest: the free coordinates at `q_free`, speeds 0, activations
    /// `a0`, fibers (compliant) at OpenSim's equilibrium there.
    pub fn rest_state(&mut self, q_free: &[f64], a0: f64, x: &mut [f64]) {
        let (nf, nm) = (self.n_free(), self.n_muscles());
        x[..nf].copy_from_slice(q_free);
        x[nf..2 * nf].iter_mut().for_each(|v| *v = 0.0);
        x[2 * nf..2 * nf + nm].iter_mut().for_each(|v| *v = a0);
        if self.tendon == TendonModel::Compliant {
            let mut full = std::mem::take(&mut self.x_full);
            self.full_state(x, &mut full);
            let lay = self.layout();
            let (ql, qdl) = (full[lay.q()].to_vec(), full[lay.qd()].to_vec());
            self.inputs.excitation.iter_mut().for_each(|v| *v = a0);
            let sys = MuscleDriven::new(&self.model, &self.muscles, self.tendon);
            myofmu::forward::initial_state(
                &sys,
                &mut self.fws,
                &self.inputs,
                0.0,
                &ql,
                &qdl,
                &mut full,
            );
            self.x_full = full;
            let f = std::mem::take(&mut self.x_full);
            self.reduce(&f, x);
            self.x_full = f;
        }
    }

    /// Ground position of a point fixed on `body` (its frame) at the free coordinates `q`.
    pub fn point(&mut self, q_free: &[f64], body: usize, p: &[f64; 3]) -> [f64; 3] {
        let nc = self.model.n_coordinates();
        let (q, qd, qdd) = (&mut self.fws.q, &mut self.fws.qd, &mut self.fws.qdd);
        q[..PELVIS_DOF].copy_from_slice(&self.pelvis);
        for (k, co) in self.model.coordinates[PELVIS_DOF..].iter().enumerate() {
            q[PELVIS_DOF + k] = co.default_value;
        }
        for (j, &k) in self.free.iter().enumerate() {
            q[PELVIS_DOF + k] = q_free[j];
        }
        qd[..nc].iter_mut().for_each(|v| *v = 0.0);
        qdd[..nc].iter_mut().for_each(|v| *v = 0.0);
        self.model.kinematics(&mut self.fws.ws, q, qd, qdd);
        let g = self.model.point_in_ground(&self.fws.ws, body, p);
        [g.x, g.y, g.z]
    }
}

impl Dynamics for FreeLeg {
    fn n_state(&self) -> usize {
        self.x_work.len()
    }

    fn n_control(&self) -> usize {
        self.muscles.len()
    }

    /// `dx = f(x, u)`; false where the dynamics cannot be evaluated (a singular mass matrix,
    /// a non-finite result).
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]) -> bool {
        let ok = self.full_derivative(x, u);
        let d = std::mem::take(&mut self.dx_full);
        self.reduce(&d, dx);
        self.dx_full = d;
        if let Some(b) = self.smoothing {
            let a0 = self.activation_start();
            for (i, th) in self.muscles.iter().enumerate() {
                dx[a0 + i] = smooth_activation(th, b, x[a0 + i], u[i]).0;
            }
        }
        ok && dx.iter().all(|v| v.is_finite())
    }

    /// The sparsity of `df/dx` (row, column), as [`FreeLeg::jacobian`] fills it.
    fn state_pattern(&self) -> Vec<(usize, usize)> {
        let (nf, nm) = (self.n_free(), self.n_muscles());
        let (a0, l0) = (self.activation_start(), self.fiber_start());
        let mut p = Vec::new();
        for j in 0..nf {
            p.push((j, nf + j));
        }
        for r in nf..2 * nf {
            for c in 0..2 * nf {
                p.push((r, c));
            }
            let muscle_cols = match self.tendon {
                TendonModel::Rigid => a0..a0 + nm,
                TendonModel::Compliant => l0..l0 + nm,
            };
            for c in muscle_cols {
                p.push((r, c));
            }
        }
        for i in 0..nm {
            p.push((a0 + i, a0 + i));
        }
        if self.tendon == TendonModel::Compliant {
            for i in 0..nm {
                for c in 0..2 * nf {
                    p.push((l0 + i, c));
                }
                p.push((l0 + i, a0 + i));
                p.push((l0 + i, l0 + i));
            }
        }
        p
    }

    /// The sparsity of `df/du`.
    fn control_pattern(&self) -> Vec<(usize, usize)> {
        let a0 = self.activation_start();
        (0..self.n_muscles()).map(|i| (a0 + i, i)).collect()
    }

    /// `f(x, u)` into `dx`, `df/dx` into `jx` (row-major `n × n`) and `df/du` into `ju`
    /// (row-major `n × n_control`); entries outside the patterns are left 0.
    fn jacobian(
        &mut self,
        x: &[f64],
        u: &[f64],
        dx: &mut [f64],
        jx: &mut [f64],
        ju: &mut [f64],
    ) -> bool {
        let (n, nf, nm) = (self.n_state(), self.n_free(), self.n_muscles());
        let (a0, l0) = (self.activation_start(), self.fiber_start());
        jx.iter_mut().for_each(|v| *v = 0.0);
        ju.iter_mut().for_each(|v| *v = 0.0);
        // Central differences in q_free and qd_free, whole derivative.
        let mut xw = std::mem::take(&mut self.x_work);
        xw.copy_from_slice(x);
        let mut ok = true;
        for c in 0..2 * nf {
            let h = 1e-6 * (1.0 + x[c].abs());
            xw[c] = x[c] + h;
            let (mut plus, mut minus) = (
                std::mem::take(&mut self.dx_plus),
                std::mem::take(&mut self.dx_minus),
            );
            ok &= self.derivative(&xw, u, &mut plus);
            xw[c] = x[c] - h;
            ok &= self.derivative(&xw, u, &mut minus);
            (self.dx_plus, self.dx_minus) = (plus, minus);
            xw[c] = x[c];
            for r in nf..n {
                jx[r * n + c] = (self.dx_plus[r] - self.dx_minus[r]) / (2.0 * h);
            }
        }
        self.x_work = xw;
        for j in 0..nf {
            jx[j * n + nf + j] = 1.0;
        }
        // The state itself: forces, kinematics and qdd in place.
        ok &= self.full_derivative(x, u);
        {
            let d = std::mem::take(&mut self.dx_full);
            self.reduce(&d, dx);
            self.dx_full = d;
        }
        let m = &self.model;
        let fws = &mut self.fws;
        // M⁻¹ on the free coordinates: the articulated-body pass is affine in tau.
        self.tau.copy_from_slice(&fws.tau);
        let load = self.inputs.load;
        ok &= m
            .forward_dynamics_after_kinematics(
                &fws.ws,
                &mut fws.aws,
                &self.tau,
                &load,
                &mut self.qdd0,
            )
            .is_ok();
        for (j, &k) in self.free.iter().enumerate() {
            self.tau[k] += 1.0;
            ok &= m
                .forward_dynamics_after_kinematics(
                    &fws.ws,
                    &mut fws.aws,
                    &self.tau,
                    &load,
                    &mut self.qdd,
                )
                .is_ok();
            self.tau[k] -= 1.0;
            for (r, &kr) in self.free.iter().enumerate() {
                self.minv[r * nf + j] = self.qdd[kr] - self.qdd0[kr];
            }
        }
        // Moment arms of the state (kinematics are in place).
        m.muscle_geometry(&mut fws.ws, &fws.q, &fws.qd);
        for (i, th) in self.muscles.iter().enumerate() {
            let (lmt, vmt) = (fws.ws.length[i], fws.ws.speed[i]);
            // dF_i / d(its state): activation (rigid) or fiber length (compliant).
            let (col, dfdx) = match self.tendon {
                TendonModel::Rigid => {
                    let a = x[a0 + i];
                    // At the bounds, the side the bounded variable moves into.
                    let inside = a >= th.minimum_activation && a <= 1.0;
                    let d = if inside {
                        th.rigid_max_active_force(lmt, vmt)
                    } else {
                        0.0
                    };
                    (a0 + i, d)
                }
                TendonModel::Compliant => {
                    let (a, l) = (x[a0 + i], x[l0 + i]);
                    let h = 1e-7 * l.abs().max(1e-3);
                    let fp = th.fiber_rate(a, l + h, lmt);
                    let fm = th.fiber_rate(a, l - h, lmt);
                    jx[(l0 + i) * n + l0 + i] = (fp.fiber_velocity - fm.fiber_velocity) / (2.0 * h);
                    let ha = 1e-7;
                    let ap = th.fiber_rate(a + ha, l, lmt).fiber_velocity;
                    let am = th.fiber_rate(a - ha, l, lmt).fiber_velocity;
                    jx[(l0 + i) * n + a0 + i] = (ap - am) / (2.0 * ha);
                    (l0 + i, (fp.tendon_force - fm.tendon_force) / (2.0 * h))
                }
            };
            for r in 0..nf {
                let mut s = 0.0;
                for (j, &k) in self.free.iter().enumerate() {
                    s += self.minv[r * nf + j] * fws.ws.moment_arm(i, k);
                }
                jx[(nf + r) * n + col] = s * dfdx;
            }
            // Activation dynamics, analytic.
            let (da, du) = match self.smoothing {
                None => activation_partials(th, x[a0 + i], u[i]),
                Some(b) => {
                    let (_, da, du) = smooth_activation(th, b, x[a0 + i], u[i]);
                    (da, du)
                }
            };
            jx[(a0 + i) * n + a0 + i] = da;
            ju[(a0 + i) * nm + i] = du;
        }
        ok && dx.iter().all(|v| v.is_finite()) && jx.iter().all(|v| v.is_finite())
    }
}

/// `(d/da, d/du)` of Thelen's activation rate (see [`Thelen::activation_rate`]): `a` clamped
/// to `[a_min, 1]` (0 outside; at a bound, the side inside, where a bounded activation
/// moves), the time constant switching at `u = a` (the side of `activation_rate`'s own test).
pub fn activation_partials(th: &Thelen, a: f64, u: f64) -> (f64, f64) {
    let amin = th.minimum_activation;
    let ac = a.clamp(amin, 1.0);
    let inside = a >= amin && a <= 1.0;
    let (ta, td) = (th.activation_time_constant, th.deactivation_time_constant);
    if u > ac {
        let tau = ta * (0.5 + 1.5 * ac);
        let dtau = 1.5 * ta;
        let da = -1.0 / tau - (u - ac) * dtau / (tau * tau);
        (if inside { da } else { 0.0 }, 1.0 / tau)
    } else {
        let s = 0.5 + 1.5 * ac;
        let da = (-s + 1.5 * (u - ac)) / td;
        (if inside { da } else { 0.0 }, s / td)
    }
}

/// The smoothed activation rate and its partials `(f, df/da, df/du)`: `f = (u - a) (s /
/// tau_act(a) + (1 - s) / tau_deact(a))`, `s = 0.5 + 0.5 tanh(b (u - a))`, Thelen's time
/// constants `tau_act (0.5 + 1.5 a)` and `tau_deact / (0.5 + 1.5 a)`; `a` clamped as Thelen's.
pub fn smooth_activation(th: &Thelen, b: f64, a: f64, u: f64) -> (f64, f64, f64) {
    let amin = th.minimum_activation;
    let ac = a.clamp(amin, 1.0);
    let inside = if a >= amin && a <= 1.0 { 1.0 } else { 0.0 };
    let (ta, td) = (th.activation_time_constant, th.deactivation_time_constant);
    let c = 0.5 + 1.5 * ac;
    let (ra, rd) = (1.0 / (ta * c), c / td);
    let (dra, drd) = (-1.5 / (ta * c * c), 1.5 / td);
    let e = u - ac;
    let t = (b * e).tanh();
    let s = 0.5 + 0.5 * t;
    let ds = 0.5 * b * (1.0 - t * t);
    let r = s * ra + (1.0 - s) * rd;
    let f = e * r;
    let df_du = r + e * ds * (ra - rd);
    let df_da = -r + e * (-ds * (ra - rd) + s * dra + (1.0 - s) * drd);
    (f, inside * df_da, df_du)
}

/// The muscles of `m` whose moment arm about one of the `free` leg coordinates exceeds
/// [`CROSSING`] somewhere on its range (sampled at 9 points, the others at their held values).
fn crossing_muscles(m: &Model, free: &[usize], pelvis: [f64; PELVIS_DOF]) -> Vec<usize> {
    let mut ws = myofmu::model::Workspace::new(m);
    let nc = m.n_coordinates();
    let mut q = vec![0.0; nc];
    q[..PELVIS_DOF].copy_from_slice(&pelvis);
    for (k, co) in m.coordinates[PELVIS_DOF..].iter().enumerate() {
        q[PELVIS_DOF + k] = co.default_value;
    }
    let zero = vec![0.0; nc];
    let mut crosses = vec![false; m.muscles.len()];
    for &k in free {
        let [lo, hi] = m.coordinates[PELVIS_DOF + k].range;
        let base = q[PELVIS_DOF + k];
        for s in 0..9 {
            q[PELVIS_DOF + k] = lo + (hi - lo) * s as f64 / 8.0;
            m.kinematics(&mut ws, &q, &zero, &zero);
            m.muscle_geometry(&mut ws, &q, &zero);
            for (i, c) in crosses.iter_mut().enumerate() {
                *c |= free.iter().any(|&f| ws.moment_arm(i, f).abs() > CROSSING);
            }
        }
        q[PELVIS_DOF + k] = base;
    }
    (0..m.muscles.len()).filter(|&i| crosses[i]).collect()
}
