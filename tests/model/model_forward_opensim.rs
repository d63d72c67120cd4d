//! Forward runs of subject01's right leg against OpenSim 4.6's own forward simulation (issue 32,
//! point 4): `myofmu_tools.opensim.forward_sim` integrates each case with OpenSim's Manager
//! (RungeKuttaMerson, accuracy 1e-9), the pelvis fixed, the 43 excitations
//! PiecewiseConstantFunctions on the communication grid, compliant tendons, and writes per grid
//! time the leg's q and qd, each muscle's activation, fiber length and tendon force, and the
//! inputs it used (excitations per interval, foot load, pelvis pose). This side reads those
//! inputs from the CSV, integrates the same case with `DormandPrince` on `LegOde` over each
//! communication step (the excitations held: a master's zero-order hold) and holds every grid
//! point to the tolerances: q 1e-5 rad, qd 1e-4 rad/s, activations 1e-6, fiber lengths
//! 1e-6 m, tendon forces max(0.1 %, 0.1 N). It starts from its own equilibrium fibers
//! (`initial_state`), again from OpenSim's initial fibers (to tell the integrator from the
//! equilibrium), and once more with every interval started afresh from OpenSim's state (the
//! local agreement); all three are held to the tolerances and reported, with our own
//! convergence (a run at 1e-12). The kick passes the knee's range, where OpenSim clamps the
//! coordinate of a MovingPathPoint's location (src/model/path.rs). Our run is written to
//! target/tmp for `myofmu-plot-forward`.
use crate::support::common::{self, Table};
use myofmu::forward::{
    initial_state, state_derivative, ForwardLegWorkspace, Inputs, LegOde, MuscleDriven,
    PelvisMotion,
};
use myofmu::model::path::conditional_active;
use myofmu::model::{ExternalLoad, Model, PathPoint, PELVIS_DOF};
use myofmu::muscle::{TendonModel, Thelen};
use myofmu::solver::{DormandPrince, OdeSettings, OdeStatus};

/// Our integrator's tolerance (rtol = atol): the FMU's default `forward_tolerance`, so the
/// default is what is held to the accuracy; MYOFMU_FORWARD_TEST_TOL sets another, to
/// find which tolerances still meet it (the speed section of docs/forward_dynamics.md).
fn tol() -> f64 {
    std::env::var("MYOFMU_FORWARD_TEST_TOL")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(myofmu::leg::DEFAULT_FORWARD_TOLERANCE)
}
const Q_TOL: f64 = 1e-5;
const QD_TOL: f64 = 1e-4;
const ACTIVATION_TOL: f64 = 1e-6;
const FIBER_TOL: f64 = 1e-6;
fn force_tol(f: f64) -> f64 {
    (1e-3 * f.abs()).max(0.1)
}
const QUANTITIES: [&str; 5] = ["q", "qd", "activation", "fiber length", "tendon force"];

/// Where a run of ours starts: OpenSim's q and qd with our equilibrium fibers
/// ([`initial_state`]), or with OpenSim's; or every interval afresh from OpenSim's whole state
/// at its start (the local agreement: one interval of both integrators and both models).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Start {
    OurEquilibrium,
    TheirFibers,
    TheirState,
}

impl Start {
    fn describe(self) -> &'static str {
        match self {
            Start::OurEquilibrium => "our equilibrium fibers",
            Start::TheirFibers => "OpenSim's initial fibers",
            Start::TheirState => "OpenSim's state at each interval's start",
        }
    }
}

/// One run of ours at OpenSim's grid: the state and the tendon forces at every row.
struct Run {
    x: Vec<Vec<f64>>,
    force: Vec<Vec<f64>>,
    wall: f64,
    steps: u32,
    evaluations: u64,
}

/// The worst error of one quantity: its ratio to the tolerance, the error, OpenSim's value
/// there, and where (time, coordinate or muscle).
#[derive(Clone, Default)]
struct Worst {
    ratio: f64,
    err: f64,
    theirs: f64,
    at: String,
}

impl Worst {
    fn see(&mut self, ours: f64, theirs: f64, tol: f64, t: f64, what: &str) {
        let err = (ours - theirs).abs();
        // NaN-explicit: a NaN is the worst error.
        let ratio = if err.is_nan() {
            f64::INFINITY
        } else {
            err / tol
        };
        if ratio > self.ratio || self.at.is_empty() {
            *self = Worst {
                ratio,
                err,
                theirs,
                at: format!("t {t:.3} s, {what}"),
            };
        }
    }
}

struct Leg {
    model: Model,
    muscles: Vec<Thelen>,
}

impl Leg {
    fn new() -> Leg {
        let model = Model::load(&common::data("subject01_r.json")).unwrap();
        let muscles = model.thelen_models().to_vec();
        Leg { model, muscles }
    }
    fn sys(&self) -> MuscleDriven<'_> {
        MuscleDriven::new(&self.model, &self.muscles, TendonModel::Compliant)
    }
    fn leg_names(&self) -> Vec<&str> {
        let m = &self.model;
        m.coordinates[PELVIS_DOF..]
            .iter()
            .map(|c| c.name.as_str())
            .collect()
    }

    /// The inputs of row `r`'s interval (excitations held to the next row).
    fn inputs(&self, t: &Table, r: usize) -> Inputs {
        let pelvis =
            std::array::from_fn(|k| t.f(0, &format!("q_{}", self.model.coordinates[k].name)));
        let v = |p: &str| [0, 1, 2].map(|i| t.f(0, &format!("{p}_{}", ["x", "y", "z"][i])));
        Inputs {
            excitation: self
                .model
                .muscles
                .iter()
                .map(|m| t.f(r, &format!("excitation_{}", m.name)))
                .collect(),
            pelvis: PelvisMotion::fixed(pelvis),
            load: ExternalLoad {
                force: v("force"),
                point: v("point"),
                torque: v("torque"),
            },
            active_scale: vec![1.0; self.model.muscles.len()],
        }
    }

    /// OpenSim's state at row `r` (leg q, qd, activations, fiber lengths).
    fn their_state(&self, t: &Table, r: usize) -> Vec<f64> {
        let lay = self.sys().layout();
        let mut x = vec![0.0; lay.len()];
        for (k, c) in self.leg_names().iter().enumerate() {
            x[k] = t.f(r, &format!("q_{c}"));
            x[lay.qd().start + k] = t.f(r, &format!("u_{c}"));
        }
        for (i, m) in self.model.muscles.iter().enumerate() {
            x[lay.activation().start + i] = t.f(r, &format!("activation_{}", m.name));
            x[lay.fiber().start + i] = t.f(r, &format!("fiber_length_{}", m.name));
        }
        x
    }

    /// Integrates OpenSim's case on its grid at tolerance `tol`, from `start`.
    fn run(&self, t: &Table, start: Start, tol: f64) -> Run {
        let (sys, lay) = (self.sys(), self.sys().layout());
        let mut fws = ForwardLegWorkspace::new(&self.model);
        let leg = self.leg_names();
        let q0: Vec<f64> = leg.iter().map(|c| t.f(0, &format!("q_{c}"))).collect();
        let qd0: Vec<f64> = leg.iter().map(|c| t.f(0, &format!("u_{c}"))).collect();
        let inputs: Vec<Inputs> = (0..t.rows.len()).map(|r| self.inputs(t, r)).collect();
        let mut x = vec![0.0; lay.len()];
        initial_state(&sys, &mut fws, &inputs[0], 0.0, &q0, &qd0, &mut x);
        if start == Start::TheirState {
            x = self.their_state(t, 0);
        }
        if start == Start::TheirFibers {
            for (i, m) in self.model.muscles.iter().enumerate() {
                x[lay.fiber().start + i] = t.f(0, &format!("fiber_length_{}", m.name));
            }
        }
        let s = OdeSettings {
            rtol: tol,
            atol: tol,
            ..OdeSettings::default()
        };
        let mut ode = DormandPrince::new(x.len(), s).unwrap();
        let mut dx = vec![0.0; x.len()];
        let mut run = Run {
            x: vec![],
            force: vec![],
            wall: 0.0,
            steps: 0,
            evaluations: 0,
        };
        let mut record = |run: &mut Run, fws: &mut ForwardLegWorkspace, r: usize, x: &[f64]| {
            state_derivative(&sys, fws, &inputs[r], t.f(r, "time"), x, &mut dx).unwrap();
            run.x.push(x.to_vec());
            run.force.push(fws.force.clone());
        };
        record(&mut run, &mut fws, 0, &x);
        for r in 1..t.rows.len() {
            let (t0, t1) = (t.f(r - 1, "time"), t.f(r, "time"));
            if start == Start::TheirState {
                // Each interval from OpenSim's state at its start: the local agreement.
                x = self.their_state(t, r - 1);
                ode.set_next_step(0.0);
            }
            let start = std::time::Instant::now();
            let mut f = LegOde {
                sys,
                fws: &mut fws,
                inputs: &inputs[r - 1],
                evaluations: 0,
            };
            let st = ode.integrate(&mut f, t0, t1, &mut x);
            run.wall += start.elapsed().as_secs_f64();
            run.evaluations += f.evaluations;
            run.steps += ode.info().steps;
            assert_eq!(st, OdeStatus::Solved, "at {t0} s");
            record(&mut run, &mut fws, r, &x);
        }
        run
    }

    /// The worst error per quantity over every row.
    fn compare(&self, t: &Table, run: &Run) -> [Worst; 5] {
        let lay = self.sys().layout();
        let mut w: [Worst; 5] = Default::default();
        let leg = self.leg_names();
        for r in 0..t.rows.len() {
            let (x, time) = (&run.x[r], t.f(r, "time"));
            for (k, c) in leg.iter().enumerate() {
                w[0].see(x[k], t.f(r, &format!("q_{c}")), Q_TOL, time, c);
                w[1].see(
                    x[lay.qd().start + k],
                    t.f(r, &format!("u_{c}")),
                    QD_TOL,
                    time,
                    c,
                );
            }
            for (i, m) in self.model.muscles.iter().enumerate() {
                let n = m.name.as_str();
                let a = t.f(r, &format!("activation_{n}"));
                w[2].see(x[lay.activation().start + i], a, ACTIVATION_TOL, time, n);
                let l = t.f(r, &format!("fiber_length_{n}"));
                w[3].see(x[lay.fiber().start + i], l, FIBER_TOL, time, n);
                let f = t.f(r, &format!("tendon_force_{n}"));
                w[4].see(run.force[r][i], f, force_tol(f), time, n);
            }
        }
        w
    }
}

/// Writes our run beside OpenSim's CSV, in its columns (q_, u_, activation_, fiber_length_,
/// tendon_force_): `target/tmp/forward_sim_ours_<case>.csv`, for the figure of the docs
/// (`myofmu-plot-forward`) and for whoever looks into a difference.
fn write_ours(leg: &Leg, t: &Table, run: &Run, case: &str) {
    use std::fmt::Write;
    let lay = leg.sys().layout();
    let names = leg.leg_names();
    let mut head = vec!["time".to_string()];
    head.extend(names.iter().map(|c| format!("q_{c}")));
    head.extend(names.iter().map(|c| format!("u_{c}")));
    for p in ["activation", "fiber_length", "tendon_force"] {
        head.extend(leg.model.muscles.iter().map(|m| format!("{p}_{}", m.name)));
    }
    let mut out = head.join(",") + "\n";
    for (r, (x, f)) in run.x.iter().zip(&run.force).enumerate() {
        write!(out, "{:?}", t.f(r, "time")).unwrap();
        for v in x[..lay.fiber().end].iter().chain(f) {
            write!(out, ",{v:?}").unwrap();
        }
        out.push('\n');
    }
    let path = common::target_tmp().join(format!("forward_sim_ours_{case}.csv"));
    std::fs::write(&path, out).unwrap();
}

/// The muscles whose ConditionalPathPoints switch on or off between two rows of OpenSim's run
/// (where the tendon force of a compliant muscle jumps), and how often.
fn switches(leg: &Leg, t: &Table) -> Vec<(String, usize)> {
    let m = &leg.model;
    let mut out = vec![];
    for mu in &m.muscles {
        let mut n = 0;
        for p in &mu.path {
            if let PathPoint::Conditional {
                coordinate, range, ..
            } = p
            {
                let c = format!("q_{}", m.coordinates[*coordinate].name);
                let on: Vec<bool> = (0..t.rows.len())
                    .map(|r| conditional_active(t.f(r, &c), *range))
                    .collect();
                n += on.windows(2).filter(|w| w[0] != w[1]).count();
            }
        }
        if n > 0 {
            out.push((mu.name.clone(), n));
        }
    }
    out
}

/// The largest difference of two runs over all rows: q, fiber length (m), tendon force (N).
fn spread(a: &Run, b: &Run, lay: myofmu::forward::StateLayout) -> (f64, f64, f64) {
    let max = |f: &dyn Fn(usize) -> f64| (0..a.x.len()).map(f).fold(0.0, f64::max);
    let dmax = |u: &[f64], v: &[f64], r: std::ops::Range<usize>| {
        r.map(|k| (u[k] - v[k]).abs()).fold(0.0, f64::max)
    };
    (
        max(&|r| dmax(&a.x[r], &b.x[r], lay.q())),
        max(&|r| dmax(&a.x[r], &b.x[r], lay.fiber())),
        max(&|r| dmax(&a.force[r], &b.force[r], 0..a.force[r].len())),
    )
}

/// Runs `case` through OpenSim and us, prints the worst errors, holds them to the tolerances
/// (from our equilibrium and from OpenSim's fibers; the local agreement and our own
/// convergence, a run at 1e-12, are printed).
fn check(case: &str) {
    let Some(t) = common::opensim_csv(
        "opensim.forward_sim",
        "subject01_simbody_adjusted.osim",
        &[case],
    ) else {
        return;
    };
    let leg = Leg::new();
    let duration = t.f(t.rows.len() - 1, "time");
    let their_wall = t.f(t.rows.len() - 1, "wall");
    eprintln!(
        "{case}: conditional path points switch (muscle, times): {:?}",
        switches(&leg, &t)
    );
    let mut failed = vec![];
    let mut ours = None;
    for start in [Start::OurEquilibrium, Start::TheirFibers, Start::TheirState] {
        let run = leg.run(&t, start, tol());
        let w = leg.compare(&t, &run);
        eprintln!(
            "{case}, {duration} s on a {} ms grid, from {}: OpenSim {their_wall:.2} wall s, \
             ours {:.3} wall s ({} steps, {} evaluations, tolerance {:e})",
            1e3 * t.f(1, "time"),
            start.describe(),
            run.wall,
            run.steps,
            run.evaluations,
            tol()
        );
        for (q, w) in QUANTITIES.iter().zip(&w) {
            eprintln!(
                "  {q:<13} worst {:.2e} ({:.3} of its tolerance; OpenSim {:.6}) at {}",
                w.err, w.ratio, w.theirs, w.at
            );
            // A NaN error has an infinite ratio (`Worst::see`).
            if w.ratio > 1.0 {
                failed.push(format!(
                    "{}: {q} {:.2e} at {}",
                    start.describe(),
                    w.err,
                    w.at
                ));
            }
        }
        if start == Start::OurEquilibrium {
            write_ours(&leg, &t, &run, case);
            ours = Some(run);
        }
    }
    let fine = leg.run(&t, Start::OurEquilibrium, 1e-12);
    let (dq, dl, df) = spread(ours.as_ref().unwrap(), &fine, leg.sys().layout());
    eprintln!(
        "{case}: ours at tolerance {:e} against 1e-12 ({} steps): q {dq:.2e} rad, fiber \
         {dl:.2e} m, tendon force {df:.2e} N",
        tol(),
        fine.steps
    );
    assert!(failed.is_empty(), "{case} beyond tolerance: {failed:?}");
}

#[test]
fn relaxed_fall_matches_opensim() {
    check("relaxed");
}

#[test]
fn random_excitations_match_opensim() {
    check("random");
}

#[test]
fn kick_matches_opensim() {
    check("kick");
}

#[test]
fn foot_load_matches_opensim() {
    check("foot_load");
}
