//! Three-compartment model (Xia & Frey-Law 2008 with Looft et al. 2018's rest multiplier):
//! conservation, endurance times against the closed form and the published power model.
use myofmu::fatigue::{Fatigue, FatigueModel, MuscleGroup};
use std::io::Write;

/// Endurance time (s) of one muscle held at target load `tl`: the first time 1 - MF < TL
/// (Frey-Law et al. 2012: MA + MR below the target), interpolated between 10 ms steps.
fn endurance_time(group: MuscleGroup, tl: f64) -> f64 {
    let mut f = Fatigue::with_groups(&[group], FatigueModel::ThreeCompartment);
    let dt = 0.01;
    let mut cap = [1.0];
    let mut prev = 1.0;
    for k in 1..2_000_000 {
        f.advance(dt, &[tl], &mut cap).unwrap();
        if cap[0] < tl {
            let frac = (prev - tl) / (prev - cap[0]);
            return (k as f64 - 1.0 + frac) * dt;
        }
        prev = cap[0];
    }
    f64::INFINITY
}

/// The model's own sustained-load solution. While MR lasts the controller holds MA at its
/// steady tracking value TL L_D / (L_D + F) (C = L_D (TL - MA) = F MA), so MF obeys
/// dMF/dt = Fe TL - R MF with Fe = F L_D / (L_D + F): MF(t) = Fe TL / R (1 - e^{-R t}),
/// reaching 1 - TL at ET = -ln(1 - R (1 - TL) / (Fe TL)) / R. With Fe = F this is the usual
/// form (Frey-Law et al. 2012); the difference is up to 0.7 s at low loads.
fn closed_form(f: f64, r: f64, l_d: f64, tl: f64) -> f64 {
    let fe = f * l_d / (l_d + f);
    -(1.0 - r * (1.0 - tl) / (fe * tl)).ln() / r
}

#[test]
fn endurance_matches_closed_form() {
    for g in [
        MuscleGroup::KneeExtensors,
        MuscleGroup::AnklePlantarflexors,
        MuscleGroup::HipFlexors,
    ] {
        let p = g.three_compartment_defaults();
        for tl in [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] {
            let et = endurance_time(g, tl);
            let want = closed_form(p.fatigue_rate, p.recovery_rate, p.gain_develop, tl);
            // The closed form skips the controller's start-up, MA = TL (1 - e^{-L_D t}), which
            // delays everything after it by its time constant 1/L_D = 0.1 s.
            let d = et - want;
            println!("{g} TL {tl}: ET {et:8.3} s, closed form {want:8.3} s ({d:+.4} s)");
            assert!(
                (d - 1.0 / p.gain_develop).abs() < 5e-3,
                "{g} {tl}: {et} vs {want}"
            );
        }
    }
}

/// Frey-Law & Avin (2010), Ergonomics 53:109, Table 2, knee power model ET = 19.38 TL^-1.88 s,
/// the empirical curve that Frey-Law et al. (2012) fitted F = 0.015, R = 0.00149 to. Their fit
/// has an RMS error of 6.7 s over 10-90 % MVC and is best at mid intensities; we require 3 %
/// at 40-50 % MVC and 10 % at 30-60 % MVC.
#[test]
fn knee_endurance_matches_frey_law_avin_power_model() {
    for (tl, tol) in [(0.3, 0.10), (0.4, 0.03), (0.5, 0.03), (0.6, 0.10)] {
        let et = endurance_time(MuscleGroup::KneeExtensors, tl);
        let power = 19.38 * f64::powf(tl, -1.88);
        let rel = (et - power) / power;
        println!(
            "knee TL {tl}: ET {et:7.2} s, power model {power:7.2} s ({:+.1} %)",
            100.0 * rel
        );
        assert!(rel.abs() < tol, "TL {tl}: {et} vs {power}");
    }
}

#[test]
fn compartments_sum_to_one_at_every_step() {
    let names: Vec<String> = gait2392_muscles();
    let n = names.len();
    let mut f = Fatigue::new(&names, FatigueModel::ThreeCompartment).unwrap();
    let mut cap = vec![0.0; n];
    let mut drive = vec![0.0; n];
    let mut worst: f64 = 0.0;
    for k in 0..12_000u64 {
        // Switching loads every 0.7 s, with rests (drive 0) and maximal efforts.
        let block = k / 70;
        for (i, d) in drive.iter_mut().enumerate() {
            let v = ((block as f64) * 1.7 + i as f64).sin();
            *d = if block % 3 == 2 { 0.0 } else { v.abs() };
        }
        f.advance(0.01, &drive, &mut cap).unwrap();
        for (i, &c) in cap.iter().enumerate() {
            let x = f.compartments(i);
            let s = x.active + x.fatigued + x.resting;
            worst = worst.max((s - 1.0).abs());
            assert!((s - 1.0).abs() <= 1e-9, "step {k} muscle {i}: sum {s}");
            assert!(x.active >= 0.0 && x.fatigued >= 0.0 && x.resting >= 0.0);
            assert_eq!(c, 1.0 - x.fatigued);
        }
    }
    println!("max |MA + MF + MR - 1| over 12000 steps x {n} muscles: {worst:e}");
}

#[test]
fn rest_multiplier_speeds_recovery() {
    // After fatiguing, recovery at drive 0 (rest, r R) beats recovery at a light load (R).
    let g = MuscleGroup::KneeExtensors;
    let run = |rest_drive: f64| {
        let mut f = Fatigue::with_groups(&[g], FatigueModel::ThreeCompartment);
        let mut cap = [1.0];
        f.advance(60.0, &[1.0], &mut cap).unwrap();
        f.advance(60.0, &[rest_drive], &mut cap).unwrap();
        cap[0]
    };
    let (rest, light) = (run(0.0), run(0.05));
    println!("capacity after 60 s max effort + 60 s: rest {rest:.4}, light load {light:.4}");
    assert!(rest > light + 0.05);
}

pub fn gait2392_muscles() -> Vec<String> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/gait2392_r.json");
    let m = myofmu::model::Model::load(&p).unwrap();
    m.muscles.iter().map(|m| m.name.clone()).collect()
}

/// Writes target/fatigue/three_compartment.csv: a knee extensor at 50 % for 60 s, at rest for
/// 120 s, then 5 s on / 5 s off at 50 % for 120 s. Plot: .venv/bin/myofmu-plot-fatigue.
#[test]
fn write_three_compartment_csv() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fatigue");
    std::fs::create_dir_all(&dir).unwrap();
    let mut out = std::fs::File::create(dir.join("three_compartment.csv")).unwrap();
    writeln!(out, "time_s,target_load,ma,mf,mr,capacity").unwrap();
    let mut f = Fatigue::with_groups(
        &[MuscleGroup::KneeExtensors],
        FatigueModel::ThreeCompartment,
    );
    let mut cap = [1.0];
    writeln!(out, "0,0,0,0,1,1").unwrap();
    for k in 1..=3000u64 {
        let t = k as f64 * 0.1;
        let tl = if k <= 600 {
            0.5
        } else if k <= 1800 {
            0.0
        } else if ((k - 1801) / 50) % 2 == 0 {
            0.5
        } else {
            0.0
        };
        f.advance(0.1, &[tl], &mut cap).unwrap();
        let x = f.compartments(0);
        writeln!(
            out,
            "{t},{tl},{},{},{},{}",
            x.active, x.fatigued, x.resting, cap[0]
        )
        .unwrap();
    }
}
