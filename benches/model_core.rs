//! Median cost of one model-core step on this machine: lengths, speeds and moment arms of
//! all muscles (with the kinematics they need), and inverse dynamics.
//! Run: `cargo bench --bench model_core`. Budgets (issue 2): 10 us and 2 us.
use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu_test_support::stats::median;
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let model = Model::load(std::path::Path::new(&format!(
        "{root}/data/subject01_r.json"
    )))
    .unwrap();
    let nc = model.n_coordinates();
    // Postures from the walking trial when ../shared is there, else a synthetic swing.
    let mut frames: Vec<[Vec<f64>; 3]> = vec![];
    if let Some(rows) = myofmu_test_support::trial::frames(&model) {
        frames = rows.into_iter().map(|f| [f.q, f.qd, f.qdd]).collect();
        println!("postures: the 1500 frames of the subject01 walking trial");
    } else {
        for i in 0..1500 {
            let t = i as f64 * 1e-3;
            let q: Vec<f64> = (0..nc)
                .map(|k| {
                    if k >= 6 {
                        0.5 * (6.0 * t + k as f64).sin()
                    } else {
                        0.0
                    }
                })
                .collect();
            frames.push([q, vec![0.1; nc], vec![0.0; nc]]);
        }
        println!("postures: synthetic (../shared absent)");
    }
    let load = ExternalLoad {
        force: [50.0, 700.0, -20.0],
        point: [0.1, 0.0, 0.05],
        torque: [0.0, 2.0, 0.0],
    };
    let mut ws = Workspace::new(&model);
    let reps = 20;
    let (mut geo, mut id, mut all) = (vec![], vec![], vec![]);
    for _ in 0..reps {
        for f in &frames {
            let t0 = Instant::now();
            model.kinematics(&mut ws, &f[0], &f[1], &f[2]);
            model.muscle_geometry(&mut ws, &f[0], &f[1]);
            let t1 = Instant::now();
            model.inverse_dynamics(&mut ws, black_box(&load));
            let t2 = Instant::now();
            black_box(&ws.tau);
            geo.push((t1 - t0).as_secs_f64());
            id.push((t2 - t1).as_secs_f64());
        }
    }
    for _ in 0..reps {
        for f in &frames {
            let t0 = Instant::now();
            model.evaluate(&mut ws, &f[0], &f[1], &f[2], black_box(&load));
            all.push(t0.elapsed().as_secs_f64());
            black_box(&ws.moment_arm);
        }
    }
    // Inverse dynamics alone includes its kinematics pass, as a user calling it would pay.
    let mut id_full = vec![];
    for f in frames.iter().cycle().take(frames.len() * reps) {
        let t0 = Instant::now();
        model.kinematics(&mut ws, &f[0], &f[1], &f[2]);
        model.inverse_dynamics(&mut ws, black_box(&load));
        id_full.push(t0.elapsed().as_secs_f64());
        black_box(&ws.tau);
    }
    let us = |mut v: Vec<f64>| median(&mut v) * 1e6;
    println!(
        "model core, {} muscles, {} coordinates, {} steps each:",
        model.muscles.len(),
        nc,
        frames.len() * reps
    );
    println!(
        "  kinematics + lengths, speeds, moment arms : {:7.3} us median  (budget 10 us)",
        us(geo)
    );
    println!(
        "  inverse dynamics (after kinematics)       : {:7.3} us median  (budget 2 us)",
        us(id)
    );
    println!(
        "  kinematics + inverse dynamics             : {:7.3} us median",
        us(id_full)
    );
    println!(
        "  whole evaluate()                          : {:7.3} us median",
        us(all)
    );
}
