//! `Model::scaled` (what `myofmu scale` writes) against OpenSim 4.6's ScaleTool scaling step
//! (its ModelScaler: manual factors, "preserve mass distribution"; `myofmu_tools.opensim.scale`,
//! run now, never stored), at three sets of factors on the generic gait2392 right leg:
//! - masses, mass centres and inertias against the bodies of OpenSim's scaled model (read by
//!   the project's importer): within 1e-9 relative; optimal fiber and tendon slack lengths too;
//! - muscle-tendon lengths and moment arms at the default pose and 49 random postures against
//!   OpenSim's: within 0.05 mm;
//! - the right leg's inverse dynamics along the subject01 walking trial (every 5th row)
//!   against OpenSim's InverseDynamicsSolver on its scaled model: RMS within 0.1 N m.
//!
//! Without OpenSim: a factor of 1 changes nothing, a uniform factor scales every length and
//! moment arm by itself, and the masses add up to the total asked for.

use crate::model_inverse_dynamics::trial_inputs;
use crate::support::common;
use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu_opensim::scale::{scaled, ScaleFactors, SEGMENTS};
use std::path::PathBuf;

const GENERIC: &str = "gait2392_thelen2003muscle.osim";

/// The three sets: a small subject scaled uniformly, one scaled per axis, a tall one.
fn cases() -> Vec<(&'static str, &'static str, f64)> {
    vec![
        ("uniform", "pelvis=0.92;femur=0.92;tibia=0.92;talus=0.92;calcn=0.92;toes=0.92", 58.0),
        (
            "per_axis",
            "pelvis=1.1,1.05,1.2;femur=0.9,1.1,1.0;tibia=1.05,0.95,1.1;calcn=1.1,1.2,0.9;toes=0.95,1.05,1.15",
            80.0,
        ),
        (
            "tall",
            "pelvis=1.08,1.1,1.05;femur=1.12;tibia=1.1,1.14,1.1;talus=1.05;calcn=1.08,1.02,1.06;toes=1.1",
            98.0,
        ),
    ]
}

fn factors(spec: &str) -> ScaleFactors {
    let mut f = ScaleFactors::uniform(1.0);
    for part in spec.split(';') {
        let (seg, vals) = part.split_once('=').unwrap();
        let v: Vec<f64> = vals.split(',').map(|x| x.parse().unwrap()).collect();
        let k = SEGMENTS.iter().position(|s| *s == seg).unwrap();
        f.segments[k] = if v.len() == 1 {
            [v[0]; 3]
        } else {
            [v[0], v[1], v[2]]
        };
    }
    f
}

/// OpenSim's scaled model and its outputs, in a folder of target/.
fn opensim_scaled(tag: &str, spec: &str, mass: f64) -> Option<PathBuf> {
    let osim = common::reference(&format!("models/{GENERIC}"))?;
    let trial = common::reference("trial/subject01_walk1_inputs.csv")?;
    let Some(py) = common::opensim_python() else {
        common::skipped("no Python with opensim (set MYOFMU_OPENSIM_PYTHON or run scripts/setup.sh): scaling against OpenSim not checked");
        return None;
    };
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("opensim_scale_{tag}"));
    let st = std::process::Command::new(py)
        .args(["-m", "myofmu_tools.opensim.scale"])
        .arg(&osim)
        .args([spec, &mass.to_string()])
        .arg(&out)
        .args(["49", "17"])
        .arg(&trial)
        .env("PYTHONPATH", concat!(env!("CARGO_MANIFEST_DIR"), "/python"))
        .status()
        .unwrap();
    assert!(st.success(), "myofmu_tools.opensim.scale failed");
    Some(out)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-12)
}

#[test]
fn scaling_matches_opensims_scale_tool() {
    let generic = Model::load(&common::data("gait2392_r.json")).unwrap();
    for (tag, spec, mass) in cases() {
        let Some(dir) = opensim_scaled(tag, spec, mass) else {
            return;
        };
        let ours = scaled(&generic, &factors(spec), Some(mass)).unwrap();
        let theirs = myofmu_opensim::osim::import_file(&dir.join("scaled.osim"), "r").unwrap();

        // Mass properties and muscle parameters.
        let mut worst = 0.0f64;
        for (a, b) in theirs.bodies.iter().zip(&ours.bodies) {
            assert_eq!(a.name, b.name);
            let pairs = std::iter::once((a.mass, b.mass))
                .chain(a.mass_center.iter().copied().zip(b.mass_center))
                .chain(a.inertia.iter().copied().zip(b.inertia));
            for (x, y) in pairs {
                assert!(
                    close(x, y, 1e-9),
                    "{tag}: body {} {x} (OpenSim) vs {y}",
                    a.name
                );
                worst = worst.max((x - y).abs() / x.abs().max(1e-12));
            }
        }
        for (a, b) in theirs.muscles.iter().zip(&ours.muscles) {
            for (x, y) in [
                (a.params.optimal_fiber_length, b.params.optimal_fiber_length),
                (a.params.tendon_slack_length, b.params.tendon_slack_length),
            ] {
                assert!(close(x, y, 1e-9), "{tag}: {} {x} (OpenSim) vs {y}", a.name);
            }
        }

        // Geometry at 50 postures, against OpenSim's own numbers.
        let (l, r, n) = common::compare_geometry(&ours, &dir.join("geometry.csv"));
        assert_eq!(n, 43);
        assert!(
            l <= 5e-5 && r <= 5e-5,
            "{tag}: length {l:e} m, moment arm {r:e} m"
        );

        // Inverse dynamics along the trial.
        let inp = common::reference("trial/subject01_walk1_inputs.csv").unwrap();
        let t = common::read_csv(&inp);
        let id = common::read_csv(&dir.join("id.csv"));
        let frames = trial_inputs(&ours, &t);
        let mut ws = Workspace::new(&ours);
        let nl = ours.n_leg();
        let mut sq = vec![0.0; nl];
        for row in 0..id.rows.len() {
            let k = 5 * row;
            assert!((t.f(k, "time") - id.f(row, "time")).abs() < 1e-9);
            let (q, qd, qdd, load) = &frames[k];
            ours.evaluate(&mut ws, q, qd, qdd, load);
            for (j, c) in ours.leg_coordinates().iter().enumerate() {
                let e = ws.tau[j] - id.f(row, &format!("{}_moment", c.name));
                sq[j] += e * e;
            }
        }
        let rms: Vec<f64> = sq
            .iter()
            .map(|s| (s / id.rows.len() as f64).sqrt())
            .collect();
        eprintln!(
            "  {tag}: mass properties within {worst:.1e} relative; geometry within {l:.1e} m (length), {r:.1e} m (moment arm); inverse dynamics RMS {:?} N m over {} rows",
            rms.iter().map(|x| format!("{x:.1e}")).collect::<Vec<_>>(),
            id.rows.len()
        );
        assert!(
            rms.iter().all(|x| *x <= 0.1),
            "{tag}: inverse dynamics RMS {rms:?} N m"
        );
    }
}

#[test]
fn scaling_by_one_changes_nothing_and_uniform_scales_lengths() {
    let generic = Model::load(&common::data("gait2392_r.json")).unwrap();
    assert_eq!(
        scaled(&generic, &ScaleFactors::uniform(1.0), None)
            .unwrap()
            .to_json(),
        {
            // Factors of 1 still wrap the joints' translation functions in a multiplier of 1
            // (as OpenSim does); everything else is the same text.
            let mut g = generic.clone();
            for j in g.joints.iter_mut().skip(1) {
                for a in &mut j.axes[3..] {
                    a.function = match &a.function {
                        f @ myofmu::model::Function::Multiplier { .. } => f.clone(),
                        f => myofmu::model::Function::Multiplier {
                            scale: 1.0,
                            function: Box::new(f.clone()),
                        },
                    };
                }
            }
            for m in &mut g.muscles {
                for p in &mut m.path {
                    if let myofmu::model::PathPoint::Moving { location, .. } = p {
                        for (_, f) in location.iter_mut() {
                            *f = myofmu::model::Function::Multiplier {
                                scale: 1.0,
                                function: Box::new(f.clone()),
                            };
                        }
                    }
                }
            }
            g.to_json()
        }
    );
    let s = 1.07;
    let big = scaled(&generic, &ScaleFactors::uniform(s), Some(90.0)).unwrap();
    let total: f64 = big.bodies.iter().map(|b| b.mass).sum();
    let generic_total: f64 = generic.bodies.iter().map(|b| b.mass).sum();
    let whole = generic.whole_body_mass.unwrap();
    assert!((total - generic_total * 90.0 / whole).abs() < 1e-12);
    assert_eq!(big.whole_body_mass, Some(90.0));
    let (mut a, mut b) = (Workspace::new(&generic), Workspace::new(&big));
    let nc = generic.n_coordinates();
    let zero = vec![0.0; nc];
    for k in 0..20 {
        let mut q = zero.clone();
        for (j, c) in generic.coordinates.iter().enumerate().skip(6) {
            q[j] = c.range[0] + (c.range[1] - c.range[0]) * ((k * 7 + j * 3) % 20) as f64 / 19.0;
        }
        generic.evaluate(&mut a, &q, &zero, &zero, &ExternalLoad::default());
        big.evaluate(&mut b, &q, &zero, &zero, &ExternalLoad::default());
        for i in 0..generic.muscles.len() {
            assert!((b.length[i] - s * a.length[i]).abs() < 1e-12, "length {i}");
            for l in 0..generic.n_leg() {
                assert!((b.moment_arm(i, l) - s * a.moment_arm(i, l)).abs() < 1e-12);
            }
        }
    }
    // Factors no human segment has, and a mass of nothing, are refused by name.
    let mut f = ScaleFactors::uniform(1.0);
    f.segments[1] = [1.0, 0.0, 1.0];
    assert!(scaled(&generic, &f, None).unwrap_err().contains("femur"));
    assert!(scaled(&generic, &ScaleFactors::uniform(1.0), Some(-3.0))
        .unwrap_err()
        .contains("mass"));
}
