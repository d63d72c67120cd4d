//! `myofmu optimize kick` and `myofmu optimize press`: their files (OpenSim Storage, every leg coordinate and muscle), their
//! line, and its refusals. The optimum itself is checked in optimize/ (and the example
//! prints the grids' figures); here a few iterations on a coarse grid, which do not
//! converge: the command says so (exit code 2, as every failing command) and still writes
//! the last iterate.
use myofmu::model::Model;
use myofmu_opensim::storage::Storage;

use crate::myofmu;

#[test]
fn kick_writes_states_controls_and_figure() {
    let dir = std::env::temp_dir().join(format!("myofmu-optimize-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = myofmu(&[
        "optimize",
        "kick",
        "--nodes",
        "4",
        "--iterations",
        "3",
        "-o",
        d,
    ]);
    assert_eq!(code, 2, "3 iterations do not converge: {out} {err}");
    assert!(err.contains("MaximumIterationsExceeded"), "{err}");
    assert!(
        out.starts_with("t_f = ") && out.contains("iterations"),
        "{out}"
    );
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let states = Storage::read(&dir.join("kick_states.sto")).unwrap();
    // Nodes and midpoints.
    assert_eq!(states.rows.len(), 7);
    for c in &model.coordinates[6..] {
        assert!(
            states.index(&format!("q.{}", c.name)).is_some(),
            "q.{}",
            c.name
        );
        assert!(
            states.index(&format!("qd.{}", c.name)).is_some(),
            "qd.{}",
            c.name
        );
    }
    for m in &model.muscles {
        assert!(states.index(&format!("activation.{}", m.name)).is_some());
    }
    let q = states.column("q.hip_flexion_r").unwrap();
    assert!(
        (q[0] + 15f64.to_radians()).abs() < 1e-12,
        "starts at hip extension 15 deg: {}",
        q[0]
    );
    let controls = Storage::read(&dir.join("kick_controls.sto")).unwrap();
    assert_eq!(controls.rows.len(), 4);
    for m in &model.muscles {
        let u = controls.column(&format!("excitation.{}", m.name)).unwrap();
        assert!(
            u.iter().all(|v| (0.01..=1.0).contains(v)),
            "{}: {u:?}",
            m.name
        );
    }
    let svg = std::fs::read_to_string(dir.join("kick.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn kick_refuses_bad_arguments() {
    let d = std::env::temp_dir().join("myofmu-optimize-refused");
    let d = d.to_str().unwrap();
    for (args, says) in [
        (&["--tendon", "2"][..], "--tendon 2"),
        (&["--posture", "90"], "--posture 90"),
        (&["--nodes", "2"], "--nodes 2"),
        (&["--smoothing", "50,-1"], "--smoothing 50,-1"),
        (&["--repeat", "0"], "--repeat 0"),
        (
            &["--repeat", "2", "--fatigue-model", "5"],
            "--fatigue-model",
        ),
        (
            &["--repeat", "2", "--fatigue-clock", "0"],
            "fatigue clock 0",
        ),
        (&["--repeat", "2", "--rest", "-1"], "rest -1"),
    ] {
        let mut a = vec!["optimize", "kick", "-o", d];
        a.extend_from_slice(args);
        let (code, _, err) = myofmu(&a);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `myofmu optimize press`: a few iterations on a coarse grid (not converged: exit code 2,
/// the last iterate still written), its files with every leg coordinate and muscle, the
/// pedal's travel from rest, and the line it prints.
#[test]
fn press_writes_states_controls_and_figure() {
    let dir = std::env::temp_dir().join(format!("myofmu-press-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = myofmu(&[
        "optimize",
        "press",
        "--nodes",
        "5",
        "--iterations",
        "3",
        "--travel",
        "0.12",
        "-o",
        d,
    ]);
    assert_eq!(code, 2, "3 iterations do not converge: {out} {err}");
    assert!(err.contains("MaximumIterationsExceeded"), "{err}");
    assert!(
        out.starts_with("effort = ") && out.contains("iterations"),
        "{out}"
    );
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let states = Storage::read(&dir.join("press_states.sto")).unwrap();
    assert_eq!(states.rows.len(), 9, "nodes and midpoints");
    for c in &model.coordinates[6..] {
        assert!(
            states.index(&format!("q.{}", c.name)).is_some(),
            "q.{}",
            c.name
        );
        assert!(
            states.index(&format!("qd.{}", c.name)).is_some(),
            "qd.{}",
            c.name
        );
    }
    for m in &model.muscles {
        assert!(states.index(&format!("activation.{}", m.name)).is_some());
    }
    let s = states.column("pedal.travel").unwrap();
    assert_eq!(s[0], 0.0, "from rest");
    assert!(
        (s[s.len() - 1] - 0.12).abs() < 0.02,
        "toward --travel: {s:?}"
    );
    // The seated driver's hip flexed, the knee flexed (OpenSim's sign), as the clutch motion.
    let hip = states.column("q.hip_flexion_r").unwrap();
    let knee = states.column("q.knee_angle_r").unwrap();
    assert!(hip[0] > 1.0 && knee[0] < -0.3, "{} {}", hip[0], knee[0]);
    let controls = Storage::read(&dir.join("press_controls.sto")).unwrap();
    assert_eq!(controls.rows.len(), 5);
    for m in &model.muscles {
        let u = controls.column(&format!("excitation.{}", m.name)).unwrap();
        assert!(
            u.iter().all(|v| (0.01..=1.0).contains(v)),
            "{}: {u:?}",
            m.name
        );
    }
    let svg = std::fs::read_to_string(dir.join("press.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("pedal travel"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn press_refuses_bad_arguments() {
    let d = std::env::temp_dir().join("myofmu-press-refused");
    let d = d.to_str().unwrap();
    for (args, says) in [
        (&["--nodes", "2"][..], "--nodes 2"),
        (&["--travel", "0"], "--travel 0"),
        (&["--duration", "0"], "--duration 0"),
        (&["--stiffness", "inf"], "--stiffness inf"),
    ] {
        let mut a = vec!["optimize", "press", "-o", d];
        a.extend_from_slice(args);
        let (code, _, err) = myofmu(&a);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `--forward-only`: even a few iterations (interior points, inside the bounds) keep the
/// pedal's speed at or above 0 at every node and midpoint.
#[test]
fn press_forward_only_never_moves_the_pedal_back() {
    let dir = std::env::temp_dir().join(format!("myofmu-press-fwd-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = myofmu(&[
        "optimize",
        "press",
        "--nodes",
        "5",
        "--iterations",
        "20",
        "--forward-only",
        "-o",
        d,
    ]);
    assert!(code == 0 || code == 2, "{out} {err}");
    let states = Storage::read(&dir.join("press_states.sto")).unwrap();
    let sd = states.column("pedal.speed").unwrap();
    assert!(sd.iter().all(|v| *v >= -1e-6), "{sd:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
