//! Repeated optimal kicks with fatigue (issue 33 point 5), at a size that runs in tens of
//! seconds: two kicks on 10 nodes (8 do not converge), one stage of smoothing, Giat's pH model on a clock 20 times the published one so that one kick
//! tires the leg measurably.
use myofmu::fatigue::FatigueModel;
use myofmu::model::Model;
use myofmu::solver::OdeStatus;
use myofmu_optimize::kick::{self, KickProblem};
use myofmu_optimize::repeat::{self, RepeatSettings, RepeatedKick};

fn model() -> Model {
    Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap()
}

fn problem() -> KickProblem {
    KickProblem {
        nodes: 10,
        smoothing: vec![Some(50.0)],
        ..KickProblem::default()
    }
}

fn series(model: &Model, kicks: usize) -> Vec<RepeatedKick> {
    let s = RepeatSettings {
        kicks,
        fatigue_model: FatigueModel::GiatPh,
        clock: 20.0,
        ..RepeatSettings::default()
    };
    let mut seen = 0;
    let r = repeat::repeat(model, &problem(), &s, |r| {
        seen += 1;
        assert_eq!(r.number, seen);
    })
    .unwrap();
    assert_eq!(seen, r.len());
    r
}

/// The ankle's height above its start at the end of the re-simulated kick `r` with the
/// active-force scales `scale`.
fn resimulated_height(model: &Model, r: &RepeatedKick, scale: &[f64]) -> Result<f64, OdeStatus> {
    let mut leg = kick::kick_leg(model, problem().tendon).unwrap();
    leg.set_active_scale(scale);
    let x = kick::resimulate(&mut leg, &r.kick.trajectory, 1e-10)?;
    Ok(kick::ankle_height(&mut leg, &x[..2]))
}

#[test]
fn fatigue_carries_from_kick_to_kick_and_slows_the_next() {
    let model = model();
    let s = series(&model, 2);
    assert_eq!(s.len(), 2);
    assert!(s.iter().all(|r| r.kick.status.is_acceptable()));
    // The first kick is fresh; the hip flexors it drove hard are tired for the second.
    assert!(s[0].scale.iter().all(|&c| c == 1.0));
    let iliacus = model
        .muscles
        .iter()
        .position(|m| m.name == "iliacus_r")
        .unwrap();
    assert!(s[1].scale_of(iliacus) < 0.99, "{}", s[1].scale_of(iliacus));
    assert!(s[1].scale.iter().all(|&c| c > 0.0 && c <= 1.0));
    // Weaker, the same target takes longer.
    assert!(
        s[1].kick.final_time > s[0].kick.final_time + 1e-3,
        "{} then {}",
        s[0].kick.final_time,
        s[1].kick.final_time
    );
    for r in &s {
        assert!((r.kick.ankle_height - kick::DEFAULT_HEIGHT).abs() < 1e-6);
    }
    // The second kick was optimised on the tired leg: its excitations, re-simulated on the
    // tired leg, reach the target (10 nodes: within the coarse grid's error), and on the
    // fresh leg overshoot it.
    let tired = resimulated_height(&model, &s[1], &s[1].scale).unwrap();
    let fresh = resimulated_height(&model, &s[1], &vec![1.0; s[1].scale.len()]).unwrap();
    assert!((tired - kick::DEFAULT_HEIGHT).abs() < 0.05, "{tired}");
    assert!(fresh > tired + 0.01, "fresh {fresh}, tired {tired}");
}

#[test]
fn without_fatigue_the_kicks_repeat_exactly() {
    let model = model();
    let s = RepeatSettings {
        kicks: 2,
        fatigue_model: FatigueModel::None,
        ..RepeatSettings::default()
    };
    let r = repeat::repeat(&model, &problem(), &s, |_| {}).unwrap();
    assert!(r[1].scale.iter().all(|&c| c == 1.0));
    // Warm-started from the first, the second solve finds the same kick.
    assert!(
        (r[1].kick.final_time - r[0].kick.final_time).abs() < 1e-4 * r[0].kick.final_time,
        "{} {}",
        r[0].kick.final_time,
        r[1].kick.final_time
    );
}

#[test]
fn bad_settings_are_refused_by_name() {
    let model = model();
    for (s, word) in [
        (
            RepeatSettings {
                clock: 0.0,
                ..RepeatSettings::default()
            },
            "clock",
        ),
        (
            RepeatSettings {
                rest: -1.0,
                ..RepeatSettings::default()
            },
            "rest",
        ),
        (
            RepeatSettings {
                step: f64::NAN,
                ..RepeatSettings::default()
            },
            "step",
        ),
    ] {
        let e = repeat::repeat(&model, &problem(), &s, |_| {}).unwrap_err();
        assert!(e.contains(word), "{e}");
    }
}
