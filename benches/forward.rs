//! Speed of the forward simulation (issue 32, point 6): the muscle-driven leg (subject01, 43
//! Thelen muscles, pelvis fixed) integrated by Dormand-Prince over 1 ms communication steps,
//! rigid and compliant tendon, a relaxed fall (excitations 0.01 from rest at mid-range) and a
//! driven case (random smooth excitations, held over each step as a master's zero-order hold
//! would). Prints the integrator's steps (rejected ones), derivative evaluations per simulated
//! second, µs per derivative, the real-time factor (simulated seconds per wall second) and the
//! allocations per communication step; then, in the same run, OpenSim 4.6's Manager
//! (RungeKuttaMerson, accuracy 1e-9, compliant tendon) on the same cases, timed by
//! `myofmu_tools.opensim.forward_time`, and the ratio of the two.
//!
//!     cargo bench --bench forward
//!
//! MYOFMU_BENCH_CASE=rigid,relaxed (tendon, case) runs one case alone, MYOFMU_BENCH_REPEATS
//! the repetitions (default 5, the median reported), MYOFMU_BENCH_SECONDS the simulated time
//! (default 0.2 s), MYOFMU_BENCH_TOL the tolerance (rtol = atol, default 1e-8),
//! MYOFMU_BENCH_OPENSIM=0 leaves OpenSim out (as under valgrind). The OpenSim column needs a
//! Python with opensim (MYOFMU_OPENSIM_PYTHON, or .venv/bin/python of the checkout) and
//! ../shared's subject01 model; without them it says so and is skipped. Wall times are noisy
//! on a shared machine: instruction counts (valgrind --tool=callgrind) decide.
use myofmu::forward::{
    initial_state, update_activation_rates, ForwardLegWorkspace, Inputs, LegOde, MuscleDriven,
};
use myofmu::model::Model;
use myofmu::muscle::{TendonModel, Thelen};
use myofmu::solver::{DormandPrince, OdeSettings, OdeStatus};
use myofmu_test_support::alloc_counter::allocations;
use myofmu_test_support::common;
use std::time::Instant;

myofmu_test_support::install_alloc_counter!();

const DT: f64 = 1e-3;

#[derive(Clone, Copy, PartialEq)]
enum Drive {
    Relaxed,
    Driven,
}

impl Drive {
    fn name(self) -> &'static str {
        match self {
            Drive::Relaxed => "relaxed",
            Drive::Driven => "driven",
        }
    }
}

/// The excitation of muscle `i` at `t`: 0.01 relaxed; driven, a smooth random wave per
/// muscle between 0.01 and 0.4 (two sines of 1 to 4 Hz, phases from a fixed seed).
fn excitation(drive: Drive, i: usize, t: f64) -> f64 {
    if drive == Drive::Relaxed {
        return 0.01;
    }
    // A small deterministic hash of the muscle index for frequencies and phases.
    let h = |k: u64| {
        let mut z = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ k;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let tau = std::f64::consts::TAU;
    let w = 0.5
        + 0.25 * (tau * (1.0 + 3.0 * h(1)) * t + tau * h(2)).sin()
        + 0.25 * (tau * (1.0 + 3.0 * h(3)) * t + tau * h(4)).sin();
    0.01 + 0.39 * w
}

struct Bench {
    model: Model,
    muscles: Vec<Thelen>,
}

/// One simulation's counts and its wall time.
#[derive(Clone, Copy, Default)]
struct Run {
    steps: u64,
    rejected: u64,
    evaluations: u64,
    allocations: usize,
    seconds: f64,
}

impl Bench {
    fn sys(&self, tendon: TendonModel) -> MuscleDriven<'_> {
        MuscleDriven::new(&self.model, &self.muscles, tendon)
    }

    /// `t_end` simulated seconds in 1 ms communication steps, the excitations set at each
    /// step's start (the first stage from the last step's last, its activation rates patched
    /// for them: `integrate_continuing`); the counts, and the state at every grid point.
    fn run(&self, tendon: TendonModel, drive: Drive, t_end: f64, tol: f64) -> (Run, Vec<Vec<f64>>) {
        let sys = self.sys(tendon);
        let m = &self.model;
        let pelvis = std::array::from_fn(|k| m.coordinates[k].default_value);
        let mut inputs = Inputs::constant(m, 0.01, pelvis);
        for (i, u) in inputs.excitation.iter_mut().enumerate() {
            *u = excitation(drive, i, 0.0);
        }
        let q: Vec<f64> = m
            .leg_coordinates()
            .iter()
            .map(|c| 0.5 * (c.range[0] + c.range[1]))
            .collect();
        let qd = vec![0.0; q.len()];
        let mut fws = ForwardLegWorkspace::new(m);
        let mut x = vec![0.0; sys.layout().len()];
        initial_state(&sys, &mut fws, &inputs, 0.0, &q, &qd, &mut x);
        let settings = OdeSettings {
            rtol: tol,
            atol: tol,
            ..OdeSettings::default()
        };
        let mut ode = DormandPrince::new(x.len(), settings).unwrap();
        let n = (t_end / DT).round() as usize;
        let mut r = Run::default();
        let mut grid = vec![x.clone(); n + 1];
        let a0 = allocations();
        let mut wall = 0.0;
        for k in 0..n {
            let start = Instant::now();
            let (t0, t1) = (k as f64 * DT, (k + 1) as f64 * DT);
            for (i, u) in inputs.excitation.iter_mut().enumerate() {
                *u = excitation(drive, i, t0);
            }
            update_activation_rates(&sys, &inputs, &x, ode.last_derivative_mut());
            let mut f = LegOde {
                sys,
                fws: &mut fws,
                inputs: &inputs,
                evaluations: 0,
            };
            let st = ode.integrate_continuing(&mut f, t0, t1, &mut x);
            assert_eq!(st, OdeStatus::Solved, "at {t0}");
            r.evaluations += f.evaluations;
            r.steps += ode.info().steps as u64;
            r.rejected += ode.info().rejected as u64;
            wall += start.elapsed().as_secs_f64();
            // Outside the timing (preallocated): the bench's record.
            grid[k + 1].copy_from_slice(&x);
        }
        r.seconds = wall;
        r.allocations = allocations() - a0;
        (r, grid)
    }
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// OpenSim 4.6's Manager on the case (compliant tendon), timed by
/// `myofmu_tools.opensim.forward_time`: its wall seconds, or why it was not run.
fn opensim_wall(bench: &Bench, drive: Drive, t_end: f64) -> Result<f64, String> {
    let root = common::root();
    let osim = root.join("../shared/reference/opensim/models/subject01_simbody_adjusted.osim");
    if !osim.exists() {
        return Err(format!("{} is absent", osim.display()));
    }
    let py = common::opensim_python().ok_or(
        "no Python with opensim (set MYOFMU_OPENSIM_PYTHON or run scripts/setup.sh)".to_string(),
    )?;
    let mut cmd = std::process::Command::new(py);
    cmd.args(["-m", "myofmu_tools.opensim.forward_time"])
        .arg(&osim)
        .arg(t_end.to_string());
    if drive == Drive::Driven {
        // The excitations on the 1 ms grid, as the bench holds them.
        let csv = common::target_tmp().join("forward_bench_excitations.csv");
        let mut text = String::from("time");
        for m in &bench.model.muscles {
            text += &format!(",{}", m.name);
        }
        for k in 0..=(t_end / DT).round() as usize {
            let t = k as f64 * DT;
            text += &format!("\n{t}");
            for i in 0..bench.model.muscles.len() {
                text += &format!(",{}", excitation(drive, i, t));
            }
        }
        std::fs::write(&csv, text + "\n").map_err(|e| e.to_string())?;
        cmd.arg(&csv);
    }
    let mut pythonpath = vec![root.join("python")];
    if let Some(p) = std::env::var_os("PYTHONPATH") {
        pythonpath.extend(std::env::split_paths(&p));
    }
    let out = cmd
        .env("PYTHONPATH", std::env::join_paths(pythonpath).unwrap())
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("forward_time's answer: {e}"))?;
    v["wall"].as_f64().ok_or("no wall time".into())
}

/// Our error against a 1e-12 run, as a function of the tolerance (MYOFMU_BENCH_SWEEP=1): the
/// largest over the 1 ms grid of q (rad), qd (rad/s), activations and fiber lengths (m),
/// beside the steps and evaluations per simulated second.
fn sweep(bench: &Bench, t_end: f64) {
    println!("error against rtol = atol = 1e-12, largest over the grid, {t_end} s:");
    for tendon in [TendonModel::Rigid, TendonModel::Compliant] {
        let lay = bench.sys(tendon).layout();
        for drive in [Drive::Relaxed, Drive::Driven] {
            let (_, reference) = bench.run(tendon, drive, t_end, 1e-12);
            for tol in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
                let (r, grid) = bench.run(tendon, drive, t_end, tol);
                let worst = |range: std::ops::Range<usize>| {
                    grid.iter()
                        .zip(&reference)
                        .flat_map(|(a, b)| range.clone().map(move |i| (a[i] - b[i]).abs()))
                        .fold(0.0, f64::max)
                };
                println!(
                    "  {:<9} {:<7} tol {tol:.0e}: q {:.1e}  qd {:.1e}  a {:.1e}  l_ce {:.1e}  \
                     {:5.0} steps/s ({:4.0} rejected)  {:6.0} evaluations/s",
                    format!("{tendon:?}"),
                    drive.name(),
                    worst(lay.q()),
                    worst(lay.qd()),
                    worst(lay.activation()),
                    worst(lay.fiber()),
                    r.steps as f64 / t_end,
                    r.rejected as f64 / t_end,
                    r.evaluations as f64 / t_end,
                );
            }
        }
    }
}

fn main() {
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let muscles = model.thelen_models().to_vec();
    let bench = Bench { model, muscles };
    let t_end: f64 = env_or("MYOFMU_BENCH_SECONDS", 0.2);
    let tol: f64 = env_or("MYOFMU_BENCH_TOL", 1e-8);
    let repeats: usize = env_or("MYOFMU_BENCH_REPEATS", 5);
    let only = std::env::var("MYOFMU_BENCH_CASE").ok();
    if std::env::var("MYOFMU_BENCH_SWEEP").is_ok_and(|v| v == "1") {
        sweep(&bench, t_end);
    }
    let with_opensim = std::env::var("MYOFMU_BENCH_OPENSIM").map_or(true, |v| v != "0");
    let mut ours = Vec::new();
    println!(
        "forward simulation, subject01 right leg, {} muscles, pelvis fixed, {t_end} s in 1 ms \
         communication steps, Dormand-Prince rtol = atol = {tol:e}, median of {repeats}:",
        bench.muscles.len()
    );
    for tendon in [TendonModel::Rigid, TendonModel::Compliant] {
        for drive in [Drive::Relaxed, Drive::Driven] {
            let tname = match tendon {
                TendonModel::Rigid => "rigid",
                TendonModel::Compliant => "compliant",
            };
            if only
                .as_deref()
                .is_some_and(|o| o != format!("{tname},{}", drive.name()))
            {
                continue;
            }
            let mut runs: Vec<Run> = (0..repeats)
                .map(|_| bench.run(tendon, drive, t_end, tol).0)
                .collect();
            runs.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
            let r = runs[runs.len() / 2];
            let steps = (t_end / DT).round();
            println!(
                "  {tname:<9} {:<7}  {:6.0} steps/s ({:4.0} rejected)  {:6.0} evaluations/s  \
                 {:5.2} us/derivative  {:6.1} x real time  {} allocations/step",
                drive.name(),
                r.steps as f64 / t_end,
                r.rejected as f64 / t_end,
                r.evaluations as f64 / t_end,
                r.seconds / r.evaluations as f64 * 1e6,
                t_end / r.seconds,
                r.allocations as f64 / steps
            );
            if tendon == TendonModel::Compliant {
                ours.push((drive, r.seconds));
            }
        }
    }
    if !with_opensim {
        println!("OpenSim: left out (MYOFMU_BENCH_OPENSIM=0)");
        return;
    }
    for (drive, seconds) in ours {
        match opensim_wall(&bench, drive, t_end) {
            Ok(wall) => println!(
                "  OpenSim 4.6 Manager, RungeKuttaMerson 1e-9, compliant {:<7}: {wall:.2} s wall \
                 ({:.3} x real time, {:.1} wall s per simulated s); ours is {:.0} times faster",
                drive.name(),
                t_end / wall,
                wall / t_end,
                wall / seconds
            ),
            Err(why) => println!("  OpenSim column SKIPPED ({}): {why}", drive.name()),
        }
    }
}
