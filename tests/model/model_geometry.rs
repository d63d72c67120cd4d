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
