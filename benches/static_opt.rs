//! Static-optimisation time per step on the subject01 walking trial, per criterion, beside
//! OpenSim's StaticOptimization time per frame measured in the same run
//! (`reference/tools/opensim_ref.py so`, when a Python with opensim is found: env
//! `MYOFMU_OPENSIM_PYTHON` or the project's `.venv`). Run: `cargo bench --bench static_opt`.
use myofmu::analysis::{Carry, Criterion, SoSettings, StaticOptimization};
use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu_test_support::stats::median;
use myofmu_test_support::trial;
use std::time::Instant;

fn opensim_ms_per_frame(root: &str) -> Option<f64> {
    let py = [
        std::env::var("MYOFMU_OPENSIM_PYTHON").ok(),
        Some(format!("{root}/.venv/bin/python")),
    ]
    .into_iter()
    .flatten()
    .find(|p| {
        std::process::Command::new(p)
            .args(["-c", "import opensim"])
            .output()
            .is_ok_and(|o| o.status.success())
    })?;
    let tool = format!("{root}/../shared/reference/tools/opensim_ref.py");
    let out_dir = std::env::temp_dir().join("myofmu-bench-so");
    let out = std::process::Command::new(py)
        .args([tool.as_str(), "so", "--out", out_dir.to_str()?])
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    // "OpenSim StaticOptimization: 151 frames in 13.52 s = 89.5 ms/frame (92 muscles, both legs)"
    let line = text.lines().find(|l| l.contains("ms/frame"))?;
    println!("  {line}");
    line.split('=')
        .nth(1)?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let model = Model::load(std::path::Path::new(&format!(
        "{root}/data/subject01_r.json"
    )))
    .unwrap();
    let Some(rows) = trial::frames(&model) else {
        println!(
            "SKIPPED: {} not found (../shared absent)",
            trial::path().display()
        );
        return;
    };
    let frames: Vec<[Vec<f64>; 3]> = rows.into_iter().map(|f| [f.q, f.qd, f.qdd]).collect();
    // The foot load only shifts tau; a constant stance-like load keeps the bench self-contained.
    let load = ExternalLoad {
        force: [0.0, 0.0, 0.0],
        point: [0.0; 3],
        torque: [0.0; 3],
    };
    let mut ws = Workspace::new(&model);
    let ones = vec![1.0; model.muscles.len()];
    println!(
        "static optimisation, {} muscles + {} reserves, {} trial steps at 1 kHz:",
        model.muscles.len(),
        model.n_leg(),
        frames.len()
    );
    let mut c5 = f64::NAN;
    for crit in 1..=6 {
        let settings = SoSettings {
            criterion: Criterion::try_from(crit).unwrap(),
            ..Default::default()
        };
        let mut so = StaticOptimization::new(&model);
        let mut carry = Carry::new(model.muscles.len());
        let reps = 10;
        let (mut t, mut it) = (vec![], 0u64);
        let (mut levels, mut pivots, mut qp) = (0u64, 0u64, 0u64);
        for _ in 0..reps {
            so.reset();
            carry.clear();
            for (k, f) in frames.iter().enumerate() {
                model.evaluate(&mut ws, &f[0], &f[1], &f[2], &load);
                let t0 = Instant::now();
                so.solve(
                    &model,
                    &ws,
                    &settings,
                    carry.previous(k as f64 * 1e-3).as_ref(),
                    &ones,
                );
                t.push(t0.elapsed().as_secs_f64());
                carry.commit(&so, k as f64 * 1e-3);
                it += so.iterations as u64;
                levels += so.minmax_info.levels as u64;
                pivots += so.minmax_info.pivots as u64;
                qp += so.minmax_qp_iterations as u64;
            }
        }
        let n = t.len();
        let med = median(&mut t) * 1e6;
        if crit == 5 {
            c5 = med;
        }
        println!(
            "  criterion {crit}: {med:8.2} us median per step, {:.2} iterations mean ({n} steps)",
            it as f64 / n as f64
        );
        if crit == 4 {
            println!(
                "    (min-max: {:.2} levels, {:.2} simplex pivots, {:.2} dual-kernel iterations for the forces, a step)",
                levels as f64 / n as f64,
                pivots as f64 / n as f64,
                qp as f64 / n as f64
            );
        }
    }
    // Model evaluation per step, for the whole picture.
    let mut t = vec![];
    for f in &frames {
        let t0 = Instant::now();
        model.evaluate(&mut ws, &f[0], &f[1], &f[2], &load);
        t.push(t0.elapsed().as_secs_f64());
    }
    println!(
        "  model evaluate (kinematics, geometry, inverse dynamics): {:.2} us median",
        median(&mut t) * 1e6
    );
    match opensim_ms_per_frame(root) {
        Some(ms) => println!(
            "  ratio: OpenSim {:.1} ms/frame (both legs, 92 muscles) / myofmu criterion 5 {:.2} us/step = {:.0}x",
            ms,
            c5,
            ms * 1e3 / c5
        ),
        None => println!("  OpenSim not run (no Python with opensim; set MYOFMU_OPENSIM_PYTHON or run scripts/setup.sh)"),
    }
}
