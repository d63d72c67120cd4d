//! Optimal kicks again and again, tiring (issue 33 point 5): paper 000's protocol of section
//! 10 (kicks back to back, each from the same start at rest, the muscles as the last kick
//! left them) with each kick the time-optimal one of [`crate::kick`] on the muscles' remaining
//! capacity.
//!
//! Per kick: the fatigue state gives each driven muscle's force scale (its capacity times its
//! group's strength, [`Fatigue::force_scale`]), which scales its active force in the
//! dynamics ([`KickProblem::active_scale`], eq. 45 of paper 000); the kick is optimised,
//! warm-started from the last one; then the fatigue state is advanced along the optimal
//! kick, each muscle driven by its activation (the muscles the kick does not drive rest), and
//! by `rest` seconds of rest before the next kick.
//!
//! The drive. The activation is piecewise linear between the transcription's nodes and
//! midpoints, and held over fatigue steps of [`RepeatSettings::step`] at its mean value. For
//! the three-compartment model the drive is a fraction of the remaining capacity
//! ([`DriveBasis::Remaining`]): the optimiser already used the fatigued strength, so an
//! activation a means a force a · capacity · F_max. Giat's model counts a muscle as
//! fatiguing while its activation exceeds the threshold (0.5, paper 000), whatever the basis.
use crate::collocation::Trajectory;
use crate::kick::{self, Kick, KickProblem};
use myofmu::fatigue::{DriveBasis, Fatigue, FatigueModel};
use myofmu::model::Model;

/// How the kicks repeat.
#[derive(Clone, Debug, PartialEq)]
pub struct RepeatSettings {
    /// How many kicks (at most: the series ends at the first kick the optimiser cannot
    /// bring to the target).
    pub kicks: usize,
    pub fatigue_model: FatigueModel,
    /// Seconds of fatigue per second of kick (1: the published rates). A faster clock shows
    /// in a few kicks what takes many at 1, as the greedy runner's `fatigue_clock`.
    pub clock: f64,
    /// Rest between kicks (s), every muscle at rest; 0 back to back, as paper 000.
    pub rest: f64,
    /// The fatigue step (s) over which each muscle's activation is held at its mean.
    pub step: f64,
    /// The iteration limit of a kick started from the last one (at most the problem's);
    /// past it, the kick starts afresh (the problem's own guess and stages). Warm starts are
    /// not cheap under IPOPT's quasi-Newton Hessian (it rebuilds its curvature from scratch):
    /// a few hundred iterations a kick, two thousand where the optimum moves from the knee
    /// straight at t_f to the knee bent.
    pub warm_iterations: u32,
}

impl Default for RepeatSettings {
    fn default() -> Self {
        RepeatSettings {
            kicks: 10,
            fatigue_model: FatigueModel::GiatPh,
            clock: 1.0,
            rest: 0.0,
            step: 1e-3,
            warm_iterations: 3000,
        }
    }
}

/// One kick of a series.
#[derive(Clone, Debug)]
pub struct RepeatedKick {
    /// 1 for the first.
    pub number: usize,
    pub kick: Kick,
    /// Each driven muscle's force scale as the kick started ([`Kick::driven`]'s order).
    pub scale: Vec<f64>,
    /// Where its solve started (the iterations and time are of both solves where the warm
    /// one failed).
    pub start: Start,
}

/// Where a kick's solve started.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// The problem's own first guess, through all its smoothing stages.
    Cold,
    /// The last kick's solution, through the problem's stages.
    Warm,
}

impl RepeatedKick {
    /// The force scale of the model's muscle `m` as the kick started (1 if not driven).
    pub fn scale_of(&self, m: usize) -> f64 {
        match self.kick.driven.iter().position(|&d| d == m) {
            Some(j) => self.scale[j],
            None => 1.0,
        }
    }
}

/// Kicks `s.kicks` times from `p` (its `active_scale` is replaced kick by kick), calling
/// `each` after every kick; ends early, with the failed kick last, when one is not
/// acceptable (the target out of the tired leg's reach, or IPOPT's limits).
pub fn repeat(
    model: &Model,
    p: &KickProblem,
    s: &RepeatSettings,
    mut each: impl FnMut(&RepeatedKick),
) -> Result<Vec<RepeatedKick>, String> {
    if !(s.clock.is_finite() && s.clock > 0.0) {
        return Err(format!("fatigue clock {}: a value > 0", s.clock));
    }
    if !(s.rest.is_finite() && s.rest >= 0.0) {
        return Err(format!("rest {} s: a value >= 0", s.rest));
    }
    if !(s.step.is_finite() && s.step > 0.0) {
        return Err(format!("fatigue step {} s: a value > 0", s.step));
    }
    let mut fatigue = Fatigue::with_groups(&model.fatigue_groups()?, s.fatigue_model);
    fatigue.set_drive_basis(DriveBasis::Remaining);
    let leg = kick::kick_leg(model, p.tendon).map_err(|e| e.0)?;
    let (driven, a0) = (leg.driven().to_vec(), leg.activation_start());
    let mut done: Vec<RepeatedKick> = Vec::with_capacity(s.kicks);
    for number in 1..=s.kicks {
        let scale: Vec<f64> = driven.iter().map(|&m| fatigue.force_scale(m)).collect();
        let cold = KickProblem {
            active_scale: scale.clone(),
            warm_start: None,
            ..p.clone()
        };
        let (k, start) = match done.last() {
            None => (kick::optimize(model, &cold)?, Start::Cold),
            Some(last) => {
                let warm = KickProblem {
                    // Through every stage again: from the last kick's solution (sharp, of
                    // the last stage) the sharp stage alone often fails where the blended
                    // one first converges (and the sharp one then from it).
                    warm_start: Some(last.kick.trajectory.clone()),
                    max_iterations: p.max_iterations.min(s.warm_iterations),
                    ..cold.clone()
                };
                let k = kick::optimize(model, &warm)?;
                if k.status.is_acceptable() {
                    (k, Start::Warm)
                } else {
                    // The optimum moved to another branch (the knee straight or bent at
                    // t_f, a few milliseconds apart) and the warm start would not follow.
                    let mut c = kick::optimize(model, &cold)?;
                    c.iterations += k.iterations;
                    c.solve_time += k.solve_time;
                    (c, Start::Cold)
                }
            }
        };
        let ok = k.status.is_acceptable();
        if ok {
            advance(&mut fatigue, &k.trajectory, &k.driven, a0, s)?;
        }
        let r = RepeatedKick {
            number,
            kick: k,
            scale,
            start,
        };
        each(&r);
        done.push(r);
        if !ok {
            break;
        }
    }
    Ok(done)
}

/// Advances `fatigue` along the kick `t` (activations of `driven` from the state's index
/// `a0` on, the others at rest), then over the rest.
fn advance(
    fatigue: &mut Fatigue,
    t: &Trajectory,
    driven: &[usize],
    a0: usize,
    s: &RepeatSettings,
) -> Result<(), String> {
    let n = fatigue.n_muscles();
    let mut drive = vec![0.0; n];
    let mut capacity = vec![0.0; n];
    let tf = t.final_time();
    let steps = (tf / s.step).ceil().max(1.0) as usize;
    let h = tf / steps as f64;
    let samples = t.samples();
    for k in 0..steps {
        activations_mean(
            &samples,
            driven,
            a0,
            k as f64 * h,
            (k + 1) as f64 * h,
            &mut drive,
        );
        fatigue
            .advance(h * s.clock, &drive, &mut capacity)
            .map_err(|e| e.to_string())?;
    }
    if s.rest > 0.0 {
        drive.iter_mut().for_each(|d| *d = 0.0);
        let rest_steps = (s.rest / s.step).ceil() as usize;
        for _ in 0..rest_steps {
            fatigue
                .advance(s.rest / rest_steps as f64 * s.clock, &drive, &mut capacity)
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// The mean over `[t0, t1]` of each driven muscle's activation, piecewise linear between the
/// nodes and midpoints ([`Trajectory::samples`]; Simpson's rule: exact but where a step holds
/// a kink), into `drive` by model index.
fn activations_mean(
    samples: &[(f64, &[f64])],
    driven: &[usize],
    a0: usize,
    t0: f64,
    t1: f64,
    drive: &mut [f64],
) {
    for (j, &m) in driven.iter().enumerate() {
        let a = |time: f64| interpolate(samples, time, a0 + j);
        drive[m] = (a(t0) + 4.0 * a(0.5 * (t0 + t1)) + a(t1)) / 6.0;
    }
}

/// Component `i` of the state at `time`, linear between `samples`.
fn interpolate(samples: &[(f64, &[f64])], time: f64, i: usize) -> f64 {
    let j = samples
        .partition_point(|&(s, _)| s <= time)
        .clamp(1, samples.len() - 1)
        - 1;
    let ((t0, x0), (t1, x1)) = (samples[j], samples[j + 1]);
    let w = ((time - t0) / (t1 - t0)).clamp(0.0, 1.0);
    (1.0 - w) * x0[i] + w * x1[i]
}
