//! Time the 43-muscle force-bounds evaluation (right leg of gait2392) in both tendon models.
//! `cargo bench --bench muscle`; prints medians. Uses the generic model and the reference
//! muscle-tendon lengths under ../shared when present, else made-up muscles.

use myofmu::muscle::{bounds_into, TendonModel, Thelen, ThelenParams};
use myofmu_test_support::stats::median_time_calibrated;
use std::hint::black_box;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/reference/opensim");

/// (muscle, muscle-tendon length) pairs in file order, 43 per posture.
fn reference() -> Option<(Vec<Thelen>, Vec<Vec<f64>>)> {
    let osim = std::path::PathBuf::from(format!("{SHARED}/models/gait2392_thelen2003muscle.osim"));
    let csv =
        std::fs::read_to_string(format!("{SHARED}/geometry/gait2392_muscle_bounds.csv")).ok()?;
    let model = myofmu_opensim::osim::import_file(&osim, "r").ok()?;
    let params = |name: &str| -> Option<ThelenParams> {
        model
            .muscles
            .iter()
            .find(|m| m.name == name)
            .map(|m| m.params.clone())
    };
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next()?.split(',').collect();
    let (cp, cm, cl) = (
        head.iter().position(|h| *h == "posture")?,
        head.iter().position(|h| *h == "muscle")?,
        head.iter().position(|h| *h == "length")?,
    );
    let mut muscles = Vec::new();
    let mut postures: Vec<Vec<f64>> = Vec::new();
    for l in lines.filter(|l| !l.is_empty()) {
        let f: Vec<&str> = l.split(',').collect();
        let k: usize = f[cp].parse().ok()?;
        if k == 0 {
            muscles.push(Thelen::new(&params(f[cm])?));
        }
        if postures.len() <= k {
            postures.push(Vec::new());
        }
        postures[k].push(f[cl].parse().ok()?);
    }
    Some((muscles, postures))
}

fn synthetic() -> (Vec<Thelen>, Vec<Vec<f64>>) {
    let muscles: Vec<Thelen> = (0..43)
        .map(|i| {
            let t = i as f64 / 42.0;
            Thelen::new(&ThelenParams {
                max_isometric_force: 300.0 + 3000.0 * t,
                optimal_fiber_length: 0.03 + 0.1 * t,
                tendon_slack_length: 0.4 - 0.3 * t,
                pennation_angle_at_optimal: 0.4 * t,
                max_contraction_velocity: 10.0,
                fmax_tendon_strain: 0.033,
                fmax_muscle_strain: 0.6,
                kshape_active: 0.5,
                kshape_passive: 4.0,
                af: 0.3,
                flen: 1.8,
                activation_time_constant: 0.01,
                deactivation_time_constant: 0.04,
                minimum_activation: 0.01,
            })
        })
        .collect();
    let postures = (0..44)
        .map(|k| {
            muscles
                .iter()
                .map(|m| m.tendon_slack_length + m.optimal_fiber_length * (0.6 + 0.02 * k as f64))
                .collect()
        })
        .collect();
    (muscles, postures)
}

fn main() {
    let (muscles, postures, source) = match reference() {
        Some((m, p)) => (m, p, "gait2392 right leg, reference lengths"),
        None => {
            let (m, p) = synthetic();
            (m, p, "synthetic muscles (../shared absent)")
        }
    };
    let n = muscles.len();
    let vmt: Vec<f64> = (0..n).map(|i| 0.05 * ((i % 7) as f64 - 3.0)).collect();
    let strength = vec![1.0; n];
    let still = vec![0.0; n];
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    println!(
        "muscle bounds, {n} muscles ({source}), {} postures cycled",
        postures.len()
    );
    let mut k = 0;
    let mut run = |label: &str, model: TendonModel, moving: bool| {
        let t = median_time_calibrated(|| {
            k = (k + 1) % postures.len();
            bounds_into(
                &muscles,
                model,
                black_box(&postures[k]),
                if moving { &vmt } else { &still },
                &strength,
                &mut lo,
                &mut hi,
            );
            black_box((&lo, &hi));
        });
        println!(
            "  {label:<44} median {:8.2} us per leg, {:6.1} ns per muscle",
            t * 1e6,
            t * 1e9 / n as f64
        );
    };
    run("rigid tendon (f_min, f_max)", TendonModel::Rigid, true);
    run(
        "compliant, static (2 equilibria per muscle)",
        TendonModel::Compliant,
        false,
    );
    run(
        "compliant, moving (OpenSim's stiffness split)",
        TendonModel::Compliant,
        true,
    );
}
