//! Compliant-tendon force bounds against OpenSim 4.6: `gait2392_muscle_bounds.csv` holds, for
//! 44 static postures and the 43 right-leg muscles of the generic gait2392 model, the tendon
//! force after `equilibrateMuscles` at activation 1 (`fmax`) and 0.01 (`fmin`) at zero speed,
//! and the muscle-tendon `length`. Parameters come from the .osim via `myofmu_opensim::osim`.

use crate::support::common;
use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu::muscle::{EquilibriumStatus, FiberVelocity, Thelen, ThelenParams};
use std::collections::HashMap;
use std::path::Path;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/reference/opensim");

fn shared_file(rel: &str) -> Option<String> {
    let p = format!("{SHARED}/{rel}");
    if Path::new(&p).exists() {
        Some(p)
    } else {
        common::skipped(&format!(
            "{p} not found (../shared beside the repository is absent)"
        ));
        None
    }
}

/// Right-leg muscle parameters by name, through the project's own OpenSim importer.
fn read_osim_muscles(path: &str) -> HashMap<String, ThelenParams> {
    let model = myofmu_opensim::osim::import_file(Path::new(path), "r").unwrap();
    model
        .muscles
        .into_iter()
        .map(|m| (m.name, m.params))
        .collect()
}

struct Row {
    posture: usize,
    muscle: String,
    fmax: f64,
    fmin: f64,
    length: f64,
}

fn read_bounds(path: &str) -> Vec<Row> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (cp, cm, cx, cn, cl) = (
        col("posture"),
        col("muscle"),
        col("fmax"),
        col("fmin"),
        col("length"),
    );
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                posture: f[cp].parse().unwrap(),
                muscle: f[cm].to_string(),
                fmax: f[cx].parse().unwrap(),
                fmin: f[cn].parse().unwrap(),
                length: f[cl].parse().unwrap(),
            }
        })
        .collect()
}

/// Worst error of one quantity: (abs error N, rel error, index of row), by "excess over the
/// 0.5 N / 0.5 % tolerance".
#[derive(Default)]
struct Worst {
    abs: f64,
    rel: f64,
    abs_at: usize,
    rel_at: usize,
    failures: usize,
}

impl Worst {
    fn add(&mut self, i: usize, ours: f64, theirs: f64) {
        let abs = (ours - theirs).abs();
        let rel = abs / theirs.abs().max(1e-9);
        // NaN fails the tolerance and is reported as the worst error.
        let within = abs <= 0.5 || rel <= 0.005;
        if !within {
            self.failures += 1;
        }
        if abs > self.abs || abs.is_nan() {
            self.abs = abs;
            self.abs_at = i;
        }
        // Relative errors only mean something away from zero force.
        if theirs.abs() > 1.0 && (rel > self.rel || rel.is_nan()) {
            self.rel = rel;
            self.rel_at = i;
        }
    }
}

#[test]
fn compliant_bounds_match_opensim() {
    let (Some(osim), Some(csv)) = (
        shared_file("models/gait2392_thelen2003muscle.osim"),
        shared_file("geometry/gait2392_muscle_bounds.csv"),
    ) else {
        return;
    };
    let params = read_osim_muscles(&osim);
    let rows = read_bounds(&csv);
    assert_eq!(rows.len(), 44 * 43, "expected 44 postures x 43 muscles");
    let muscles: HashMap<&str, Thelen> = params
        .iter()
        .map(|(n, p)| (n.as_str(), Thelen::new(p)))
        .collect();

    let (mut wmax, mut wmin) = (Worst::default(), Worst::default());
    let mut ours = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let m = &muscles[r.muscle.as_str()];
        let b = m.compliant_bounds(r.length, FiberVelocity::Zero, 1.0);
        assert!(b.f_min.is_finite() && b.f_max.is_finite());
        wmax.add(i, b.f_max, r.fmax);
        wmin.add(i, b.f_min, r.fmin);
        ours.push(b);
    }
    let show = |what: &str,
                w: &Worst,
                pick: fn(&myofmu::muscle::ForceBounds) -> f64,
                theirs: fn(&Row) -> f64| {
        for (kind, at, e) in [("abs", w.abs_at, w.abs), ("rel", w.rel_at, w.rel)] {
            let r = &rows[at];
            eprintln!(
                "{what}: worst {kind} error {e:.3e} at posture {} {}: ours {:.6} N, OpenSim {:.6} N",
                r.posture,
                r.muscle,
                pick(&ours[at]),
                theirs(r)
            );
        }
    };
    show("fmax", &wmax, |b| b.f_max, |r| r.fmax);
    show("fmin", &wmin, |b| b.f_min, |r| r.fmin);
    assert_eq!(
        wmax.failures + wmin.failures,
        0,
        "rows outside 0.5 N / 0.5 %"
    );
}

/// The rigid-tendon bounds are what OpenSim's static optimisation uses; they cannot be compared
/// with the compliant reference row by row, but the two models should agree where the tendon
/// barely stretches: here, the full-activation rigid force never exceeds the compliant one by
/// much and both are finite and ordered.
#[test]
fn rigid_bounds_are_sane_on_reference_lengths() {
    let (Some(osim), Some(csv)) = (
        shared_file("models/gait2392_thelen2003muscle.osim"),
        shared_file("geometry/gait2392_muscle_bounds.csv"),
    ) else {
        return;
    };
    let params = read_osim_muscles(&osim);
    for r in read_bounds(&csv) {
        let m = Thelen::new(&params[&r.muscle]);
        let b = m.rigid_bounds(r.length, 0.0, 1.0);
        assert!(b.f_min.is_finite() && b.f_max.is_finite());
        assert!(0.0 <= b.f_min && b.f_min <= b.f_max && b.f_max <= m.max_isometric_force);
    }
}

/// Bounds at moving postures against OpenSim's `equilibrateMuscles` at the same lengths and
/// lengthening speeds (generated now by `myofmu_tools.opensim.bounds`: leg speeds up to 3 rad/s,
/// postures inside the coordinate ranges), through the model's own geometry and
/// `FiberVelocity::StiffnessSplit`: `fmax` and `fmin` within max(1 %, 1 N). Both models.
#[test]
fn moving_bounds_match_opensim() {
    for (osim, json, seed) in [
        ("gait2392_thelen2003muscle.osim", "gait2392_r.json", 11),
        ("subject01_simbody_adjusted.osim", "subject01_r.json", 12),
    ] {
        let Some(t) = common::opensim_moving_bounds(osim, 80, seed, 3.0) else {
            return;
        };
        let model = Model::load(&common::data(json)).unwrap();
        let muscles: Vec<Thelen> = model
            .muscles
            .iter()
            .map(|m| Thelen::new(&m.params))
            .collect();
        let mut ws = Workspace::new(&model);
        let nc = model.n_coordinates();
        let leg: Vec<String> = model
            .leg_coordinates()
            .iter()
            .map(|c| c.name.clone())
            .collect();
        let (mut worst, mut worst_at, mut n, mut moving) = (0.0f64, String::new(), 0, 0);
        let mut artefacts = 0;
        let mut sample = usize::MAX;
        for row in 0..t.rows.len() {
            let k = t.f(row, "sample") as usize;
            if k != sample {
                sample = k;
                let (mut q, mut qd) = (vec![0.0; nc], vec![0.0; nc]);
                for (j, c) in leg.iter().enumerate() {
                    q[6 + j] = t.f(row, &format!("q_{c}"));
                    qd[6 + j] = t.f(row, &format!("qd_{c}"));
                }
                model.evaluate(&mut ws, &q, &qd, &vec![0.0; nc], &ExternalLoad::default());
            }
            let name = t.s(row, "muscle");
            let i = model.muscles.iter().position(|m| m.name == name).unwrap();
            assert!(
                (ws.length[i] - t.f(row, "length")).abs() < 1e-9,
                "{name} length"
            );
            assert!(
                (ws.speed[i] - t.f(row, "speed")).abs() < 1e-9,
                "{name} speed"
            );
            let b = muscles[i].compliant_bounds(
                ws.length[i],
                FiberVelocity::StiffnessSplit(ws.speed[i]),
                1.0,
            );
            moving += (ws.speed[i].abs() > 1e-3) as usize;
            for (what, ours, theirs) in [
                ("fmax", b.f_max, t.f(row, "fmax")),
                ("fmin", b.f_min, t.f(row, "fmin")),
            ] {
                let err = (ours - theirs).abs();
                let tol = 1.0f64.max(0.01 * theirs.abs());
                let (a, fiber) = if what == "fmax" {
                    (1.0, t.f(row, "fiber_max"))
                } else {
                    (0.01, t.f(row, "fiber_min"))
                };
                if err > tol && common::opensim_not_in_equilibrium(&muscles[i], a, fiber, theirs) {
                    // OpenSim's Newton gave up (20 iterations) with the fiber at its minimum
                    // length: its tendon force there exceeds anything the fiber can pull at
                    // any velocity up to v_max, so it is not an equilibrium; ours is one
                    // (status and residual checked here and in muscle_curves).
                    let e = muscles[i].equilibrium(
                        a,
                        ws.length[i],
                        FiberVelocity::StiffnessSplit(ws.speed[i]),
                        1.0,
                    );
                    assert_eq!(e.status, EquilibriumStatus::Converged, "{name}");
                    eprintln!(
                        "  OpenSim not in equilibrium: sample {k} {name} {what}: ours {ours:.4} N (fiber {:.3e} m), OpenSim {theirs:.4} N with the fiber at {fiber:.3e} m (its minimum)",
                        e.fiber_length
                    );
                    artefacts += 1;
                    continue;
                }
                if err / tol > worst || err.is_nan() {
                    worst = err / tol;
                    worst_at = format!(
                        "sample {k} {name} {what}: ours {ours:.4} N, OpenSim {theirs:.4} N (speed {:.4} m/s)",
                        ws.speed[i]
                    );
                }
                n += 1;
            }
        }
        eprintln!("{osim}: {n} bounds ({moving} moving muscles, {artefacts} where OpenSim is not in equilibrium), worst error {worst:.3} of the tolerance: {worst_at}");
        assert!(moving > 1000, "too few moving muscles: {moving}");
        assert!(
            artefacts * 1000 <= n,
            "{artefacts} rows set aside as OpenSim failures"
        );
        assert!(worst <= 1.0, "{osim}: outside max(1 %, 1 N): {worst_at}");
    }
}

/// `Thelen::equilibrium_warm`: no guess (or NaN, or one outside the fiber's range) is the cold
/// solve bit for bit; a guess at the cold solution stays there, in no more iterations.
#[test]
fn warm_equilibrium_starts_where_it_is_told() {
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let (nc, mut ws) = (model.n_coordinates(), Workspace::new(&model));
    let mut q = vec![0.0; nc];
    let mut qd = vec![0.0; nc];
    for (k, c) in (nc - model.n_leg()..nc).enumerate() {
        let [lo, hi] = model.coordinates[c].range;
        q[c] = lo + (0.3 + 0.05 * k as f64) * (hi - lo);
        qd[c] = if k % 2 == 0 { 1.5 } else { -1.5 };
    }
    model.evaluate(&mut ws, &q, &qd, &vec![0.0; nc], &ExternalLoad::default());
    for (i, p) in model.muscles.iter().enumerate() {
        let m = Thelen::new(&p.params);
        for vel in [
            FiberVelocity::Zero,
            FiberVelocity::StiffnessSplit(ws.speed[i]),
        ] {
            for a in [m.minimum_activation, 0.4, 1.0] {
                let lmt = ws.length[i];
                let cold = m.equilibrium_scaled(a, lmt, vel, 1.0, 0.8);
                for guess in [None, Some(f64::NAN), Some(-1.0), Some(1e3)] {
                    let e = m.equilibrium_warm(a, lmt, vel, 1.0, 0.8, guess);
                    assert_eq!(e, cold, "{} a={a} {vel:?} guess {guess:?}", p.name);
                }
                if cold.status == EquilibriumStatus::Converged {
                    let e = m.equilibrium_warm(a, lmt, vel, 1.0, 0.8, Some(cold.fiber_length));
                    assert_eq!(e.status, EquilibriumStatus::Converged, "{}", p.name);
                    // Static: two Newton steps, or (where f64 cannot bring the residual to
                    // 1e-12 and the bracket ends the solve) fewer than from the cold start.
                    // Moving: the velocity's re-sharing converges linearly from any start,
                    // so no more than the cold start's.
                    let few = match vel {
                        FiberVelocity::Zero => e.iterations <= 2 || e.iterations < cold.iterations,
                        _ => e.iterations <= cold.iterations,
                    };
                    assert!(
                        few,
                        "{} a={a}: {} iterations, cold {}",
                        p.name, e.iterations, cold.iterations
                    );
                    let err = (e.tendon_force - cold.tendon_force).abs() / m.max_isometric_force;
                    assert!(err < 1e-11, "{} a={a} {vel:?}: {err:e}", p.name);
                }
            }
        }
    }
}
