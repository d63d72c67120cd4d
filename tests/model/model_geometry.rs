//! Muscle-tendon lengths and moment arms against OpenSim 4.6 (computeMomentArm) on the
//! generic gait2392 right leg: 201 postures x 43 muscles, tolerance 0.05 mm.
use crate::support::common;
use myofmu::model::Model;

const TOL: f64 = 0.05e-3;

#[test]
fn generic_right_leg_matches_opensim() {
    let Some(csv) = common::reference("geometry/gait2392_geometry.csv") else {
        return;
    };
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let (l, r, _) = common::compare_geometry(&model, &csv);
    assert!(l < TOL, "length error {l}");
    assert!(r < TOL, "moment arm error {r}");
}

#[test]
fn subject01_right_leg_matches_opensim_at_generated_postures() {
    let (Some(tool), Some(osim)) = (
        common::reference("../tools/opensim_ref.py"),
        common::reference("models/subject01_simbody_adjusted.osim"),
    ) else {
        return;
    };
    let Some(py) = common::opensim_python() else {
        common::skipped("no Python with opensim (set MYOFMU_OPENSIM_PYTHON or run scripts/setup.sh); the generic-model comparison still ran");
        return;
    };
    // OpenSim output is generated here, into target/, never stored in the repository.
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let csv = dir.join("subject01_geometry.csv");
    let st = std::process::Command::new(py)
        .arg(&tool)
        .args([
            "geometry",
            osim.to_str().unwrap(),
            "100",
            "2024",
            csv.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(st.success(), "opensim_ref.py geometry failed");
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let (l, r, _) = common::compare_geometry(&model, &csv);
    assert!(l < TOL, "length error {l}");
    assert!(r < TOL, "moment arm error {r}");
}

/// A random state: the pelvis anywhere within ±1, the leg to 10 % beyond its ranges, speeds
/// to 5 rad/s.
fn random_state(
    model: &Model,
    rng: &mut myofmu_test_support::testgen::Rng,
) -> (Vec<f64>, Vec<f64>) {
    let nc = model.n_coordinates();
    let (mut q, mut qd) = (vec![0.0; nc], vec![0.0; nc]);
    for (k, c) in model.coordinates.iter().enumerate() {
        let w = c.range[1] - c.range[0];
        q[k] = if k < 6 {
            rng.range(-1.0, 1.0)
        } else {
            rng.range(c.range[0] - 0.1 * w, c.range[1] + 0.1 * w)
        };
        qd[k] = rng.range(-5.0, 5.0);
    }
    (q, qd)
}

/// `Model::muscle_paths` (the forward simulation's route: pulls gathered per body, no
/// per-point Jacobians) against `Model::muscle_geometry` at random states of both right legs
/// (coordinates across and a little beyond their ranges, so conditional points switch;
/// speeds to 5 rad/s; the pelvis anywhere and moving): lengths bit-identical, moment arms
/// within 1e-12 of the muscle's largest (or of 1 mm), speeds within 1e-12 of `Σ |r qd|` (or of
/// 1 mm at 5 rad/s).
#[test]
fn muscle_paths_agree_with_muscle_geometry() {
    use myofmu::model::Workspace;
    use myofmu_test_support::testgen::Rng;
    for json in ["gait2392_r.json", "subject01_r.json"] {
        let model = Model::load(&common::data(json)).unwrap();
        let (nc, nl, nm) = (model.n_coordinates(), model.n_leg(), model.muscles.len());
        let (mut a, mut b) = (Workspace::new(&model), Workspace::new(&model));
        let mut rng = Rng::new(32);
        let (mut worst_r, mut worst_v, mut worst_abs) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..2000 {
            let (q, qd) = random_state(&model, &mut rng);
            let qdd = vec![0.0; nc];
            model.kinematics(&mut a, &q, &qd, &qdd);
            model.kinematics(&mut b, &q, &qd, &qdd);
            model.muscle_geometry(&mut a, &q, &qd);
            model.muscle_paths(&mut b, &q, &qd);
            for i in 0..nm {
                assert_eq!(
                    a.length[i].to_bits(),
                    b.length[i].to_bits(),
                    "{json} muscle {i}"
                );
                let ra = &a.moment_arm[i * nl..(i + 1) * nl];
                let rb = &b.moment_arm[i * nl..(i + 1) * nl];
                let scale = ra.iter().fold(0.0f64, |m, r| m.max(r.abs()));
                let dr = ra
                    .iter()
                    .zip(rb)
                    .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                let vscale: f64 = ra.iter().zip(&qd[6..]).map(|(r, v)| (r * v).abs()).sum();
                worst_abs = worst_abs.max(dr);
                // Relative to the muscle's largest moment arm, 1 mm at least: a muscle whose
                // arms are all near zero (bifemsh at full flexion: 3 µm) has noise of 1e-16 m
                // on both routes.
                worst_r = worst_r.max(dr / scale.max(1e-3));
                worst_v = worst_v.max((a.speed[i] - b.speed[i]).abs() / vscale.max(5e-3));
            }
        }
        eprintln!(
            "{json}: muscle_paths against muscle_geometry: moment arms within {worst_r:.1e} of \
             the muscle's largest (1 mm at least), {worst_abs:.1e} m; speeds within \
             {worst_v:.1e} of Σ|r qd|"
        );
        assert!(
            worst_r < 1e-12 && worst_v < 1e-12,
            "{json}: {worst_r:e} {worst_v:e}"
        );
    }
}

/// The forward simulation's route, `Model::muscle_path_pulls` then
/// `Model::muscle_generalized_forces` (no moment arm formed), against `muscle_geometry`'s
/// lengths, speeds and `Σ_i r_i F_i` at random states (as above, the pelvis moving) and random
/// tendon forces up to 3000 N: lengths bit-identical, speeds within 1e-12 of `Σ |r qd|` (or of
/// 1 mm at 5 rad/s), generalized forces within 1e-12 of `Σ_i |r_i F_i|` (or of 1 N m); and
/// each muscle's moment arms, the generalized force of a unit tension on it alone, within
/// 1e-12 of its largest (or of 1 mm).
#[test]
fn generalized_forces_from_pulls_agree_with_moment_arms() {
    use myofmu::model::Workspace;
    use myofmu_test_support::testgen::Rng;
    for json in ["gait2392_r.json", "subject01_r.json"] {
        let model = Model::load(&common::data(json)).unwrap();
        let (nc, nl, nm) = (model.n_coordinates(), model.n_leg(), model.muscles.len());
        let (mut a, mut b) = (Workspace::new(&model), Workspace::new(&model));
        let mut rng = Rng::new(3232);
        let (mut worst_v, mut worst_t, mut worst_r) = (0.0f64, 0.0f64, 0.0f64);
        let mut tau = vec![0.0; nl];
        let mut unit = vec![0.0; nm];
        for n in 0..1000 {
            let (q, qd) = random_state(&model, &mut rng);
            let qdd = vec![0.0; nc];
            model.kinematics(&mut a, &q, &qd, &qdd);
            model.kinematics(&mut b, &q, &qd, &qdd);
            model.muscle_geometry(&mut a, &q, &qd);
            model.muscle_path_pulls(&mut b, &q, &qd);
            for i in 0..nm {
                assert_eq!(
                    a.length[i].to_bits(),
                    b.length[i].to_bits(),
                    "{json} muscle {i}"
                );
                let vscale: f64 = (0..nl)
                    .map(|c| (a.moment_arm(i, c) * qd[6 + c]).abs())
                    .sum();
                worst_v = worst_v.max((a.speed[i] - b.speed[i]).abs() / vscale.max(5e-3));
            }
            let force: Vec<f64> = (0..nm).map(|_| rng.range(0.0, 3000.0)).collect();
            model.muscle_generalized_forces(&mut b, &force, &mut tau);
            for (c, t) in tau.iter().enumerate() {
                let want: f64 = (0..nm).map(|i| a.moment_arm(i, c) * force[i]).sum();
                let scale: f64 = (0..nm).map(|i| (a.moment_arm(i, c) * force[i]).abs()).sum();
                worst_t = worst_t.max((t - want).abs() / scale.max(1.0));
            }
            if n % 10 == 0 {
                for i in 0..nm {
                    unit.iter_mut().for_each(|u| *u = 0.0);
                    unit[i] = 1.0;
                    model.muscle_generalized_forces(&mut b, &unit, &mut tau);
                    let r = &a.moment_arm[i * nl..(i + 1) * nl];
                    let scale = r.iter().fold(0.0f64, |m, r| m.max(r.abs()));
                    let d = r
                        .iter()
                        .zip(&tau)
                        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                    worst_r = worst_r.max(d / scale.max(1e-3));
                }
            }
        }
        eprintln!(
            "{json}: pulls against muscle_geometry: speeds within {worst_v:.1e} of Σ|r qd|, \
             Σ r F within {worst_t:.1e} of Σ|r F|, moment arms within {worst_r:.1e} of the \
             muscle's largest"
        );
        assert!(
            worst_v < 1e-12 && worst_t < 1e-12 && worst_r < 1e-12,
            "{json}: {worst_v:e} {worst_t:e} {worst_r:e}"
        );
    }
}
