//! Communication-step independence: 60 s runs with 1 ms, 10 ms and 100 ms steps agree on every
//! fatigue output at 60 s (required: 0.5 %), for both models and the 43 gait2392 muscles.
use myofmu::fatigue::{DriveBasis, Fatigue, FatigueModel};

fn gait2392_muscles() -> Vec<String> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/gait2392_r.json");
    let m = myofmu::model::Model::load(&p).unwrap();
    m.muscles.iter().map(|m| m.name.clone()).collect()
}

/// Drive of muscle `i` at `t_ms`. Constant drives are muscle-specific levels on both sides of
/// the Giat threshold; varying drives change every 500 ms (a multiple of every step tested, so
/// all runs see the same input), with rests (0) and maximal efforts.
fn drive(varying: bool, i: usize, t_ms: u64) -> f64 {
    let level = (i as f64 + 1.0) / 44.0;
    if !varying {
        return level;
    }
    let block = t_ms / 500;
    match block % 4 {
        0 => 1.0,
        1 => 0.0,
        _ => (0.5 + 0.5 * ((block as f64) * 0.9 + i as f64).sin()).clamp(0.0, 1.0),
    }
}

/// Capacity and (Giat) pH of every muscle after 60 s with steps of `dt_ms`.
fn run(model: FatigueModel, basis: DriveBasis, varying: bool, dt_ms: u64) -> (Vec<f64>, Vec<f64>) {
    let names = gait2392_muscles();
    let n = names.len();
    let mut f = Fatigue::new(&names, model).unwrap();
    f.set_drive_basis(basis);
    let mut cap = vec![0.0; n];
    let mut a = vec![0.0; n];
    let dt = dt_ms as f64 * 1e-3;
    for k in 0..60_000 / dt_ms {
        for (i, ai) in a.iter_mut().enumerate() {
            *ai = drive(varying, i, k * dt_ms);
        }
        f.advance(dt, &a, &mut cap).unwrap();
    }
    (cap, f.ph().to_vec())
}

fn check(model: FatigueModel, basis: DriveBasis, varying: bool) {
    let (c1, p1) = run(model, basis, varying, 1);
    let mut worst: f64 = 0.0;
    for dt_ms in [10, 100] {
        let (c, p) = run(model, basis, varying, dt_ms);
        for i in 0..c1.len() {
            let rel = (c[i] - c1[i]).abs() / c1[i].abs().max(1e-12);
            assert!(
                rel < 5e-3,
                "{model:?} muscle {i} dt {dt_ms} ms: {} vs {}",
                c[i],
                c1[i]
            );
            assert!((p[i] - p1[i]).abs() / p1[i] < 5e-3);
            worst = worst.max(rel);
        }
    }
    let lo = c1.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "{model:?} {basis:?} {}: capacities at 60 s {lo:.4}..1; max relative difference of 10/100 ms vs 1 ms: {worst:.2e}",
        if varying { "varying" } else { "constant" }
    );
}

#[test]
fn giat_constant_drive() {
    check(FatigueModel::GiatPh, DriveBasis::Fresh, false);
}

#[test]
fn giat_varying_drive() {
    check(FatigueModel::GiatPh, DriveBasis::Fresh, true);
}

#[test]
fn three_compartment_constant_drive() {
    check(FatigueModel::ThreeCompartment, DriveBasis::Fresh, false);
}

#[test]
fn three_compartment_varying_drive() {
    check(FatigueModel::ThreeCompartment, DriveBasis::Fresh, true);
}

#[test]
fn three_compartment_varying_drive_relative_to_remaining() {
    check(FatigueModel::ThreeCompartment, DriveBasis::Remaining, true);
}

/// The 1 ms sub-step is converged: steps of 2.5 ms (sub-step 0.833 ms, another grid) and a
/// 0.1 ms sub-step agree with the default run to 1e-6, under the varying drive.
#[test]
fn three_compartment_substep_converged() {
    let names = gait2392_muscles();
    let n = names.len();
    let base = Fatigue::new(&names, FatigueModel::ThreeCompartment).unwrap();
    let go = |mut f: Fatigue, dt_us: u64| {
        let mut c = vec![0.0; n];
        let mut a = vec![0.0; n];
        for k in 0..60_000_000 / dt_us {
            for (i, ai) in a.iter_mut().enumerate() {
                *ai = drive(true, i, k * dt_us / 1000);
            }
            f.advance(dt_us as f64 * 1e-6, &a, &mut c).unwrap();
        }
        c
    };
    let c1 = go(base.clone(), 1000);
    let c2 = go(base.clone(), 2500);
    let mut fine = base.clone();
    fine.set_max_substep(1e-4).unwrap();
    let c3 = go(fine, 10_000);
    let d = |c: &[f64]| {
        (0..n)
            .map(|i| (c[i] - c1[i]).abs() / c1[i])
            .fold(0.0, f64::max)
    };
    println!(
        "3CC vs 1 ms: 2.5 ms steps {:.2e}, 0.1 ms sub-step {:.2e} (max relative difference)",
        d(&c2),
        d(&c3)
    );
    assert!(d(&c2) < 1e-6 && d(&c3) < 1e-6);
}
