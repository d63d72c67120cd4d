//! Task-space motion: the leg posture that puts a point of the foot on a target and the foot
//! at a pitch, with the speeds and accelerations that follow exactly (what a pedal model
//! knows, turned into what the leg's dynamics needs).
//!
//! Four unknowns (hip flexion, hip adduction, knee, ankle) against four conditions: the three
//! coordinates of the contact point (fixed in calcn) in ground and the foot pitch, the angle of
//! the calcn x axis above the horizontal, measured in the vertical plane through the pelvis'
//! forward axis (`atan2(x_c·up, x_c·h)`, `up` the ground y axis as in OpenSim, `h` the pelvis x
//! axis projected on the horizontal and normalised). With the pelvis only tilted this is
//! `atan2(R[1,0], R[0,0])` of the calcn rotation, the definition of the clutch motion.
//!
//! Posture: projected Gauss-Newton (Newton for this square system, damped Levenberg-Marquardt
//! when a step does not reduce the error) on the exact forward kinematics, within the joint
//! ranges and with the knee flexed (`knee_angle <= 0`, OpenSim's sign): the flexed branch.
//! Warm-started from the previous solution; from fixed seeds when that fails. A target that
//! needs the knee straighter than 0 or a coordinate past its range is out of reach: the answer
//! is then the closest posture within those bounds (weighted least squares, pitch weighted by
//! [`PITCH_LENGTH`]) with `reached` false. Never NaN: every step is bounded and checked.
//!
//! Rates: with `J` the 4×4 Jacobian of (point, pitch) in the unknowns, `q̇ = J⁻¹(ṗ − b₁)` and
//! `q̈ = J⁻¹(p̈ − b₂)`, where `b₁` is the task rate with the unknowns' speeds zero (the pelvis and
//! the other coordinates moving) and `b₂` the task acceleration with the unknowns' accelerations
//! zero (their speeds solved): both from [`Model::kinematics`], so the centripetal and Coriolis
//! terms are exact. Nothing allocates.

// Four unknowns indexed together with their bounds: ranges read clearer here.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix4, Vector3, Vector4};

use super::kinematics::{point_jacobian, v3};
use super::workspace::BodyState;
use super::{Model, Workspace, MAX_LEG, PELVIS_DOF};

pub use myofmu_facts::FOOT_POINT_R;

/// The foot point of a leg of `model` by default: [`FOOT_POINT_R`], mirrored for a left leg.
pub fn default_foot_point(model: &Model) -> [f64; 3] {
    myofmu_facts::default_foot_point(&model.side)
}

/// Length that weights the pitch error against the point error in the closest posture of an
/// out-of-reach target (m/rad): 1 mrad of pitch counts as 0.1 mm, about a foot length's lever.
pub const PITCH_LENGTH: f64 = 0.1;
/// A solution is reached when the point is within this distance of its target (m) and the
/// pitch within this angle (rad); Newton goes on below it while it still gains.
pub const REACH_TOLERANCE: f64 = 1e-10;
const MAX_ITERATIONS: usize = 40;
/// Damping (relative to the largest diagonal of JᵀJ) past which no step gains: the posture is
/// a minimum within the bounds.
const MAX_DAMPING: f64 = 1e3;
/// Postures the solver starts from when there is no previous one or it fails: seated-driver
/// flexions (hip, adduction, knee, ankle; rad).
const SEEDS: [[f64; 4]; 3] = [
    [1.0, 0.0, -1.2, 0.0],
    [0.4, 0.0, -0.6, 0.0],
    [1.6, 0.0, -1.9, 0.2],
];

/// Where a solve starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// From the seeds (no previous posture).
    Seeds,
    /// From the unknowns in `q` (the previous step's), then the seeds if that fails (a
    /// target back in reach after a straight-knee closest posture needs them).
    Previous,
}

/// Where the foot must be: the contact point in ground and the foot pitch, with rates.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactTarget {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
    pub pitch: f64,
    pub pitch_rate: f64,
    pub pitch_acceleration: f64,
}

/// What a solve gave.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactSolution {
    /// Distance of the contact point from its target (m) and pitch error (rad).
    pub position_error: f64,
    pub pitch_error: f64,
    /// Both within [`REACH_TOLERANCE`].
    pub reached: bool,
    /// Forward-kinematics evaluations the posture took.
    pub iterations: usize,
}

/// The solver for one model: which coordinates it moves and their bounds.
#[derive(Clone, Debug)]
pub struct FootContact {
    /// Model coordinate indices of hip flexion, hip adduction, knee, ankle.
    unknowns: [usize; 4],
    lower: [f64; 4],
    upper: [f64; 4],
    calcn: usize,
    /// Scratch: the rates the kinematics run at.
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

/// The point, the pitch and their derivatives at one kinematic state, with the Jacobian.
#[derive(Clone, Copy)]
struct Task {
    point: Vector3<f64>,
    pitch: f64,
    /// Rate and acceleration of (point, pitch) at the state's speeds and accelerations.
    rate: Vector4<f64>,
    accel: Vector4<f64>,
    jac: Matrix4<f64>,
}

impl FootContact {
    /// Fails if the model lacks one of the coordinates or the calcn body of its side.
    pub fn new(model: &Model) -> Result<FootContact, String> {
        let side = &model.side;
        let mut unknowns = [0; 4];
        for (u, base) in
            unknowns
                .iter_mut()
                .zip(["hip_flexion", "hip_adduction", "knee_angle", "ankle_angle"])
        {
            let name = format!("{base}_{side}");
            *u = model
                .coordinate_index(&name)
                .filter(|&i| i >= PELVIS_DOF)
                .ok_or_else(|| format!("foot contact input: the model has no {name}"))?;
            if model.coordinates[*u].locked {
                return Err(format!(
                    "foot contact input: the model locks {name}, which the foot contact solves for: unlock it in the model, or use motion_input = 0"
                ));
            }
        }
        let calcn = format!("calcn_{side}");
        let calcn = model
            .body_index(&calcn)
            .ok_or_else(|| format!("foot contact input: the model has no body {calcn}"))?;
        let mut lower = [0.0; 4];
        let mut upper = [0.0; 4];
        for k in 0..4 {
            let r = model.coordinates[unknowns[k]].range;
            lower[k] = r[0];
            upper[k] = r[1];
        }
        // The flexed branch: the knee never passes straight (knee_angle > 0 is hyperextension).
        upper[2] = upper[2].min(0.0);
        let nc = model.n_coordinates();
        Ok(FootContact {
            unknowns,
            lower,
            upper,
            calcn,
            qd: vec![0.0; nc],
            qdd: vec![0.0; nc],
        })
    }

    /// Model coordinate indices of the solved coordinates (hip flexion, hip adduction, knee,
    /// ankle).
    pub fn unknowns(&self) -> [usize; 4] {
        self.unknowns
    }

    /// Solves `q` (the unknowns; the others are inputs, read), then `qd` and `qdd` of the
    /// unknowns, in place, from `start`. `point`: the contact point in the calcn frame. Leaves
    /// `ws` holding the kinematics (`Model::kinematics`) of the solution: the caller goes on
    /// with the muscle geometry and the inverse dynamics.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        point: &[f64; 3],
        target: &ContactTarget,
        start: Start,
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> ContactSolution {
        // The posture's kinematics run at the inputs' speeds with the unknowns' zero: the
        // positions and the Jacobian do not depend on speeds, and the task rate of the last
        // one is the b1 of the speeds.
        self.qd.copy_from_slice(qd);
        self.qdd.copy_from_slice(qdd);
        for &u in &self.unknowns {
            self.qd[u] = 0.0;
            self.qdd[u] = 0.0;
        }
        let mut best: Option<(f64, [f64; 4], ContactSolution, Task)> = None;
        let mut iterations = 0;
        let warm = start != Start::Seeds;
        let starts = usize::from(warm) + SEEDS.len();
        for s in 0..starts {
            if s > 0 || !warm {
                let seed = SEEDS[s - usize::from(warm)];
                for k in 0..4 {
                    q[self.unknowns[k]] = seed[k].clamp(self.lower[k], self.upper[k]);
                }
            }
            let (cost, sol, task) = self.posture(model, ws, point, target, q);
            iterations += sol.iterations;
            if best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, self.get(q), sol, task));
            }
            if sol.reached {
                break;
            }
        }
        let (_, x, mut sol, task) = best.expect("at least one start");
        self.set(q, &x);
        sol.iterations = iterations;
        self.rates(model, ws, point, target, sol.reached, &task, q, qd, qdd);
        sol
    }

    fn get(&self, q: &[f64]) -> [f64; 4] {
        self.unknowns.map(|i| q[i])
    }

    fn set(&self, q: &mut [f64], x: &[f64; 4]) {
        for k in 0..4 {
            q[self.unknowns[k]] = x[k];
        }
    }

    /// Weighted residual (point m, pitch × PITCH_LENGTH) and its Jacobian at `q`, with the
    /// task there.
    fn residual(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        point: &[f64; 3],
        target: &ContactTarget,
        q: &[f64],
    ) -> (Vector4<f64>, Matrix4<f64>, Task) {
        model.kinematics(ws, q, &self.qd, &self.qdd);
        let t = self.task(model, ws, point);
        let mut r = Vector4::zeros();
        for k in 0..3 {
            r[k] = t.point[k] - target.position[k];
        }
        r[3] = PITCH_LENGTH * wrap(t.pitch - target.pitch);
        let mut j = t.jac;
        for c in 0..4 {
            j[(3, c)] *= PITCH_LENGTH;
        }
        (r, j, t)
    }

    /// Projected Newton / Levenberg-Marquardt from the unknowns in `q`: leaves the best
    /// posture found in `q`, returns its cost (half the squared weighted residual) and task.
    fn posture(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        point: &[f64; 3],
        target: &ContactTarget,
        q: &mut [f64],
    ) -> (f64, ContactSolution, Task) {
        let mut x = self.get(q);
        for k in 0..4 {
            x[k] = x[k].clamp(self.lower[k], self.upper[k]);
        }
        self.set(q, &x);
        let (mut r, mut j, mut task) = self.residual(model, ws, point, target, q);
        let mut evals = 1;
        let mut cost = 0.5 * r.norm_squared();
        let mut mu = 0.0f64;
        let finish = |r: &Vector4<f64>, evals| {
            let pe = Vector3::new(r[0], r[1], r[2]).norm();
            let te = (r[3] / PITCH_LENGTH).abs();
            ContactSolution {
                position_error: pe,
                pitch_error: te,
                reached: pe <= REACH_TOLERANCE && te <= REACH_TOLERANCE,
                iterations: evals,
            }
        };
        while evals < MAX_ITERATIONS {
            // At rounding level: a further step cannot gain.
            let s = finish(&r, evals);
            if s.position_error <= 1e-14 && s.pitch_error <= 1e-14 {
                break;
            }
            let g = j.transpose() * r;
            // Coordinates held at a bound the gradient pushes beyond stay there this step.
            let mut free = [true; 4];
            for k in 0..4 {
                let at_lo = x[k] <= self.lower[k] && g[k] > 0.0;
                let at_hi = x[k] >= self.upper[k] && g[k] < 0.0;
                free[k] = !(at_lo || at_hi);
            }
            let dx = if mu == 0.0 && free == [true; 4] {
                // Newton on the square system: J dx = -r.
                j.lu().solve(&(-r))
            } else {
                let mut a = j.transpose() * j;
                let scale = (0..4).map(|k| a[(k, k)]).fold(0.0, f64::max).max(1e-12);
                let mut rhs = -g;
                for k in 0..4 {
                    if free[k] {
                        a[(k, k)] += mu * scale;
                    } else {
                        for c in 0..4 {
                            a[(k, c)] = 0.0;
                            a[(c, k)] = 0.0;
                        }
                        a[(k, k)] = 1.0;
                        rhs[k] = 0.0;
                    }
                }
                a.cholesky().map(|c| c.solve(&rhs))
            };
            let Some(dx) = dx.filter(|d| d.iter().all(|v| v.is_finite())) else {
                mu = if mu == 0.0 { 1e-9 } else { mu * 10.0 };
                if mu > MAX_DAMPING {
                    break;
                }
                continue;
            };
            let mut trial = x;
            for k in 0..4 {
                // At most half a radian a step: far from the solution the linearisation is
                // poor and the splines are extrapolated beyond their knots.
                trial[k] = (x[k] + dx[k].clamp(-0.5, 0.5)).clamp(self.lower[k], self.upper[k]);
            }
            self.set(q, &trial);
            let (rt, jt, tt) = self.residual(model, ws, point, target, q);
            evals += 1;
            let ct = 0.5 * rt.norm_squared();
            if ct.is_finite() && ct < cost {
                let gain = cost - ct;
                // Back towards Newton only while the error falls fast, as it does near a
                // reachable solution; a closest posture keeps its damping.
                if ct < 0.25 * cost {
                    mu = if mu < 1e-9 { 0.0 } else { mu / 10.0 };
                }
                (x, r, j, task, cost) = (trial, rt, jt, tt, ct);
                // Converged: to rounding, or (out of reach) to the closest posture, where
                // the steps gain ever less.
                if gain <= 1e-32 || (gain <= 1e-6 * cost && !finish(&r, evals).reached) {
                    break;
                }
            } else {
                self.set(q, &x);
                if finish(&r, evals).reached {
                    break;
                }
                mu = if mu == 0.0 { 1e-4 } else { mu * 10.0 };
                if mu > MAX_DAMPING {
                    break;
                }
            }
        }
        self.set(q, &x);
        (cost, finish(&r, evals), task)
    }

    /// The unknowns' speeds and accelerations at the solved posture (whose `task` has the
    /// rate b1 at zero unknown speeds). Where the Jacobian cannot be inverted (out of reach
    /// at a bound, a straight knee) a damped least-squares solve keeps them finite.
    #[allow(clippy::too_many_arguments)]
    fn rates(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        point: &[f64; 3],
        target: &ContactTarget,
        reached: bool,
        task: &Task,
        q: &[f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) {
        let want = Vector4::new(
            target.velocity[0],
            target.velocity[1],
            target.velocity[2],
            target.pitch_rate,
        );
        let ud = solve4(&task.jac, &(want - task.rate), reached);
        for k in 0..4 {
            self.qd[self.unknowns[k]] = ud[k];
        }
        model.kinematics(ws, q, &self.qd, &self.qdd);
        let t = self.task(model, ws, point);
        let want = Vector4::new(
            target.acceleration[0],
            target.acceleration[1],
            target.acceleration[2],
            target.pitch_acceleration,
        );
        let udd = solve4(&t.jac, &(want - t.accel), reached);
        for k in 0..4 {
            qd[self.unknowns[k]] = ud[k];
            qdd[self.unknowns[k]] = udd[k];
        }
        // `ws` is now the kinematics at (q, qd) with the unknowns' accelerations zero. At
        // fixed q and qd every body's accelerations are affine in qdd, with the partial
        // velocities as coefficients: adding theirs makes `ws` the kinematics of the whole
        // solution, so the caller need not run it again.
        let mut jv = [Vector3::zeros(); MAX_LEG];
        let mut jw = [Vector3::zeros(); MAX_LEG];
        for b in 1..model.bodies.len() {
            let origin = ws.bodies[b].pos;
            point_jacobian(model, ws, b, &origin, &mut jv, &mut jw);
            let (mut acc, mut alpha) = (Vector3::zeros(), Vector3::zeros());
            for k in 0..4 {
                let l = self.unknowns[k] - PELVIS_DOF;
                acc += jv[l] * udd[k];
                alpha += jw[l] * udd[k];
            }
            ws.bodies[b].acc += acc;
            ws.bodies[b].alpha += alpha;
        }
    }

    /// Point, pitch, their rates and the Jacobian, from the kinematics in `ws`.
    fn task(&self, model: &Model, ws: &Workspace, point: &[f64; 3]) -> Task {
        let c: BodyState = ws.bodies[self.calcn];
        let pelvis = ws.bodies[0];
        let rp = c.rot * v3(point);
        let p = c.pos + rp;
        let v = c.vel + c.omega.cross(&rp);
        let a = c.acc + c.alpha.cross(&rp) + c.omega.cross(&c.omega.cross(&rp));

        let up = Vector3::y();
        let xc = c.rot.column(0).into_owned();
        let xcd = c.omega.cross(&xc);
        let xcdd = c.alpha.cross(&xc) + c.omega.cross(&xcd);
        let horizontal = |v: Vector3<f64>| v - v.dot(&up) * up;
        let xp = pelvis.rot.column(0).into_owned();
        let xpd = pelvis.omega.cross(&xp);
        let xpdd = pelvis.alpha.cross(&xp) + pelvis.omega.cross(&xpd);
        let (h, hd, hdd) = (horizontal(xp), horizontal(xpd), horizontal(xpdd));
        // n = |h| and its rates: A = n (x_c·up), B = x_c·h give atan2(A, B) = the pitch
        // against the normalised horizontal forward axis.
        let n = h.norm().max(1e-12);
        let nd = h.dot(&hd) / n;
        let ndd = (hd.dot(&hd) + h.dot(&hdd) - nd * nd) / n;
        let (e, ed, edd) = (xc.dot(&up), xcd.dot(&up), xcdd.dot(&up));
        let big_a = n * e;
        let big_ad = nd * e + n * ed;
        let big_add = ndd * e + 2.0 * nd * ed + n * edd;
        let big_b = xc.dot(&h);
        let big_bd = xcd.dot(&h) + xc.dot(&hd);
        let big_bdd = xcdd.dot(&h) + 2.0 * xcd.dot(&hd) + xc.dot(&hdd);
        let r2 = (big_a * big_a + big_b * big_b).max(1e-300);
        let pitch = big_a.atan2(big_b);
        let pitch_d = (big_b * big_ad - big_a * big_bd) / r2;
        let pitch_dd = (big_b * big_add - big_a * big_bdd) / r2
            - 2.0 * pitch_d * (big_a * big_ad + big_b * big_bd) / r2;

        let mut jv = [Vector3::zeros(); MAX_LEG];
        let mut jw = [Vector3::zeros(); MAX_LEG];
        point_jacobian(model, ws, self.calcn, &p, &mut jv, &mut jw);
        let mut jac = Matrix4::zeros();
        for (k, &u) in self.unknowns.iter().enumerate() {
            let l = u - PELVIS_DOF;
            for i in 0..3 {
                jac[(i, k)] = jv[l][i];
            }
            let dxc = jw[l].cross(&xc);
            jac[(3, k)] = (big_b * n * dxc.dot(&up) - big_a * dxc.dot(&h)) / r2;
        }
        Task {
            point: p,
            pitch,
            rate: Vector4::new(v[0], v[1], v[2], pitch_d),
            accel: Vector4::new(a[0], a[1], a[2], pitch_dd),
            jac,
        }
    }
}

/// The foot pitch of the module's definition from the calcn and pelvis rotations (body to
/// ground): `atan2(x_c·y, x_c·h)`, `h` the pelvis x axis made horizontal and normalised.
pub fn foot_pitch(calcn: &nalgebra::Matrix3<f64>, pelvis: &nalgebra::Matrix3<f64>) -> f64 {
    let xc = calcn.column(0);
    let xp = pelvis.column(0);
    let h = Vector3::new(xp[0], 0.0, xp[2]);
    let h = h / h.norm().max(1e-12);
    xc[1].atan2(xc.dot(&h))
}

/// `J x = b`: exactly (LU) when reached and invertible, else damped least squares.
fn solve4(j: &Matrix4<f64>, b: &Vector4<f64>, reached: bool) -> Vector4<f64> {
    if reached {
        if let Some(x) = j.lu().solve(b).filter(|x| x.iter().all(|v| v.is_finite())) {
            if x.amax() < 1e6 {
                return x;
            }
        }
    }
    let jt = j.transpose();
    let mut a = jt * j;
    let scale = (0..4).map(|k| a[(k, k)]).fold(0.0, f64::max).max(1e-12);
    for k in 0..4 {
        a[(k, k)] += 1e-6 * scale;
    }
    a.cholesky()
        .map(|c| c.solve(&(jt * b)))
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .unwrap_or_else(Vector4::zeros)
}

/// An angle difference in (-π, π].
fn wrap(d: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    d - tau * ((d + std::f64::consts::PI) / tau).floor()
}
