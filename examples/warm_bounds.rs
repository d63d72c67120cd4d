//! Would the compliant bounds gain from a warm start? Measures `Thelen::equilibrium_warm`
//! (Newton from the fiber length this bound converged to at the step before) against the cold
//! solve the FMU uses (from OpenSim's initial guess, tendon at 1.01 slack length) along
//! motions: the subject01 walking trial (1500 rows, both activations, fresh and with the
//! active force scaled to 0.6) and fast synthetic motions of every leg coordinate over 90 % of
//! its range (peak speeds 4 and 12 rad/s, steps of 1 and 10 ms).
//!
//!     cargo run --release --example warm_bounds
//!
//! Prints per motion the iterations per bound, warm and cold, and how many bounds the warm
//! start puts at another fixed point (more than 1e-9 F0 from the cold one; both solve the
//! residual to 1e-12 F0). With the velocity shared by OpenSim's stiffness rule the fiber
//! length and velocity can agree at more than one fiber length, and which one OpenSim's solve
//! reaches depends on where it starts: that is why the FMU starts every bound cold
//! (docs/reports/2026-12-17-profile.md).

use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu::muscle::{EquilibriumStatus, FiberVelocity, Thelen};

use myofmu_test_support::trial;

#[derive(Default)]
struct Tally {
    worst: f64,
    worst_at: String,
    /// Bounds more than 1e-9 F0 from the cold one.
    moved: u64,
    warm_iterations: u64,
    cold_iterations: u64,
    bounds: u64,
}

/// Follows the lengths and speeds of `motion` (one `(q, qd)` per step), warm against cold.
fn follow(model: &Model, motion: impl Iterator<Item = (Vec<f64>, Vec<f64>)>, ka: f64) -> Tally {
    let muscles: Vec<Thelen> = model
        .muscles
        .iter()
        .map(|m| Thelen::new(&m.params))
        .collect();
    let nc = model.n_coordinates();
    let mut ws = Workspace::new(model);
    let mut guess = vec![[f64::NAN; 2]; muscles.len()];
    let mut t = Tally::default();
    for (step, (q, qd)) in motion.enumerate() {
        model.evaluate(&mut ws, &q, &qd, &vec![0.0; nc], &ExternalLoad::default());
        for (i, m) in muscles.iter().enumerate() {
            let vel = FiberVelocity::StiffnessSplit(ws.speed[i]);
            for (j, a) in [m.minimum_activation, 1.0].into_iter().enumerate() {
                let cold = m.equilibrium_scaled(a, ws.length[i], vel, 1.0, ka);
                let warm = m.equilibrium_warm(a, ws.length[i], vel, 1.0, ka, Some(guess[i][j]));
                guess[i][j] = if warm.status == EquilibriumStatus::Converged {
                    warm.fiber_length
                } else {
                    f64::NAN
                };
                let err = (warm.tendon_force - cold.tendon_force).abs() / m.max_isometric_force;
                t.moved += u64::from(err > 1e-9 || err.is_nan());
                if err > t.worst || err.is_nan() {
                    t.worst = err;
                    t.worst_at = format!(
                        "step {step} {} a={a}: warm {:.9} N ({:?}), cold {:.9} N ({:?}), speed {:.3} m/s",
                        model.muscles[i].name,
                        warm.tendon_force,
                        warm.status,
                        cold.tendon_force,
                        cold.status,
                        ws.speed[i]
                    );
                }
                t.warm_iterations += u64::from(warm.iterations);
                t.cold_iterations += u64::from(cold.iterations);
                t.bounds += 1;
            }
        }
    }
    t
}

fn report(what: &str, t: &Tally) {
    println!(
        "{what}: {} bounds; iterations per bound warm {:.2}, cold {:.2}; {} bounds ({:.3} %) at \
         another fixed point, the farthest {:.2e} F0 ({})",
        t.bounds,
        t.warm_iterations as f64 / t.bounds as f64,
        t.cold_iterations as f64 / t.bounds as f64,
        t.moved,
        100.0 * t.moved as f64 / t.bounds as f64,
        t.worst,
        t.worst_at,
    );
}

fn data(json: &str) -> Model {
    Model::load(std::path::Path::new(&format!(
        "{}/data/{json}",
        env!("CARGO_MANIFEST_DIR")
    )))
    .expect("a bundled model")
}

fn main() {
    if let Some((head, rows)) = trial::table() {
        let model = data("subject01_r.json");
        let col = |name: String| head.iter().position(|h| *h == name).expect("a column");
        let q: Vec<usize> = model
            .coordinates
            .iter()
            .map(|c| col(c.name.clone()))
            .collect();
        let qd: Vec<usize> = model
            .coordinates
            .iter()
            .map(|c| col(format!("{}_u", c.name)))
            .collect();
        for ka in [1.0, 0.6] {
            let motion = rows.iter().map(|r| {
                (
                    q.iter().map(|&c| r[c]).collect(),
                    qd.iter().map(|&c| r[c]).collect(),
                )
            });
            report(
                &format!("trial, active scale {ka}"),
                &follow(&model, motion, ka),
            );
        }
    }
    fast_motions();
}
fn fast_motions() {
    let model = data("gait2392_r.json");
    let nc = model.n_coordinates();
    let leg: Vec<(usize, [f64; 2])> = (0..nc)
        .filter(|&c| !model.coordinates[c].locked && c >= nc - model.n_leg())
        .map(|c| (c, model.coordinates[c].range))
        .collect();
    for (dt, peak) in [(1e-3, 4.0), (1e-3, 12.0), (1e-2, 12.0)] {
        let steps = (2.0 / dt) as usize;
        let motion = (0..steps).map(|k| {
            let time = k as f64 * dt;
            let (mut q, mut qd) = (vec![0.0; nc], vec![0.0; nc]);
            for (j, &(c, [lo, hi])) in leg.iter().enumerate() {
                // 45 % of the range about its middle, each coordinate at its own frequency
                // so the peak speed (amplitude times 2 pi f) is `peak`.
                let amp = 0.45 * (hi - lo);
                let w = peak / amp.max(1e-3);
                let phase = 0.7 * j as f64;
                q[c] = 0.5 * (lo + hi) + amp * (w * time + phase).sin();
                qd[c] = amp * w * (w * time + phase).cos();
            }
            (q, qd)
        });
        let t = follow(&model, motion, 1.0);
        report(&format!("fast motion, dt {dt} s, peak {peak} rad/s"), &t);
    }
}
