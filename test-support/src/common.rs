//! Shared helpers for tests that read the OpenSim reference data in `../shared`.
use myofmu::model::{ExternalLoad, Model, Workspace};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The checkout: the folder of the workspace's Cargo.toml, the parent of this crate's.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("test-support/ is a folder of the checkout")
        .to_path_buf()
}

/// The target folder's `tmp/`, as CARGO_TARGET_TMPDIR is for the tests themselves.
pub fn target_tmp() -> PathBuf {
    PathBuf::from(env!("MYOFMU_TARGET_TMPDIR"))
}

/// `../shared/reference/opensim/<rel>`, or None (and a message) when ../shared is absent.
pub fn reference(rel: &str) -> Option<PathBuf> {
    let p = root().join("../shared/reference/opensim").join(rel);
    if p.exists() {
        Some(p)
    } else {
        skipped(&format!(
            "reference file {} is absent (../shared not found beside the repository)",
            p.display()
        ));
        None
    }
}

/// Reports a check that could not run for want of data or tools: `SKIPPED: why` on stderr,
/// and a line (test name and reason) in `target/tmp/skipped-tests.log`, which
/// `scripts/test.sh` empties before the run and counts after it, so no skip passes silently.
pub fn skipped(why: &str) {
    use std::io::Write;
    eprintln!("SKIPPED: {why}");
    let log = target_tmp().join("skipped-tests.log");
    let test = std::thread::current().name().unwrap_or("?").to_string();
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
    {
        // One write per line, so lines of tests running in parallel do not interleave.
        let _ = f.write_all(format!("{test}: {why}\n").as_bytes());
    }
}

/// OpenSim's static maxima at the sampled postures and its muscle force bounds there
/// (`geometry/gait2392_max_torque.csv`, `geometry/gait2392_muscle_bounds.csv`), or None (with
/// a counted skip) when ../shared is absent.
pub fn opensim_static_capacity() -> Option<(Table, Table)> {
    let tp = reference("geometry/gait2392_max_torque.csv")?;
    let bp = reference("geometry/gait2392_muscle_bounds.csv")?;
    Some((read_csv(&tp), read_csv(&bp)))
}

pub fn data(rel: &str) -> PathBuf {
    root().join("data").join(rel)
}

/// A CSV file as rows of named string fields.
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    index: HashMap<String, usize>,
}

impl Table {
    pub fn col(&self, name: &str) -> usize {
        *self
            .index
            .get(name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
    pub fn f(&self, row: usize, name: &str) -> f64 {
        self.rows[row][self.col(name)].parse().unwrap()
    }
    pub fn s(&self, row: usize, name: &str) -> &str {
        &self.rows[row][self.col(name)]
    }
}

fn table(header: Vec<String>, rows: Vec<Vec<String>>) -> Table {
    let index = header
        .iter()
        .enumerate()
        .map(|(i, h)| (h.clone(), i))
        .collect();
    Table {
        header,
        rows,
        index,
    }
}

pub fn read_csv(path: &std::path::Path) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    table(header, rows)
}

/// An OpenSim .sto/.mot file: header up to `endheader`, then whitespace-separated columns.
pub fn read_sto(path: &std::path::Path) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().skip_while(|l| l.trim() != "endheader").skip(1);
    let header = lines
        .next()
        .unwrap()
        .split('\t')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect();
    table(header, rows)
}

/// The right-foot load as OpenSim's ExternalLoads applies it in the subject01 trial
/// (`trial/foot_floor_loads.xml`): force `right_foot_force_v*` at point `right_foot_force_p*`
/// and free torque from the `left_foot_torque_*` columns (the tutorial's quirk), all in
/// ground, each interpolated by a cubic spline through the samples (OpenSim: GCVSpline of
/// degree 3 with zero error variance, i.e. interpolating).
///
/// The tests take it from the .mot file, the source the ExternalLoads file names. The foot
/// columns of `trial/subject01_walk1_inputs.csv` carry the same load (they were all zero in
/// an earlier copy of ../shared).
pub struct FootLoad(myofmu_opensim::storage::ExternalLoadSeries);

impl FootLoad {
    pub fn load() -> Option<FootLoad> {
        let mot = reference("trial/subject01_walk1_grf.mot")?;
        let st = myofmu_opensim::storage::Storage::read(&mot).unwrap();
        let s = myofmu_opensim::storage::ExternalLoadSeries::new(
            &st,
            "right_foot_force_v",
            "right_foot_force_p",
            "left_foot_torque_",
        )
        .unwrap();
        Some(FootLoad(s))
    }

    pub fn at(&self, time: f64) -> myofmu::model::ExternalLoad {
        self.0.at(time)
    }
}

/// A Python with OpenSim 4.6: `MYOFMU_OPENSIM_PYTHON`, else the project's `.venv`.
pub fn opensim_python() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("MYOFMU_OPENSIM_PYTHON").map(PathBuf::from),
        Some(root().join(".venv/bin/python")),
    ];
    candidates.into_iter().flatten().find(|p| {
        std::process::Command::new(p)
            .args(["-c", "import opensim"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// Worst length and moment-arm errors (m) of `model` against an OpenSim geometry CSV
/// (`opensim_ref.py geometry`), and the number of muscles compared.
pub fn compare_geometry(model: &Model, csv: &Path) -> (f64, f64, usize) {
    let t = read_csv(csv);
    let mut ws = Workspace::new(model);
    let nc = model.n_coordinates();
    let leg: Vec<String> = model
        .leg_coordinates()
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let (mut worst_l, mut worst_r) = (0.0f64, 0.0f64);
    let mut worst_where = String::new();
    let mut muscles = std::collections::BTreeSet::new();
    let zero = vec![0.0; nc];
    for row in 0..t.rows.len() {
        let mut q = vec![0.0; nc];
        for (k, c) in leg.iter().enumerate() {
            q[6 + k] = t.f(row, c);
        }
        model.evaluate(&mut ws, &q, &zero, &zero, &ExternalLoad::default());
        let name = t.s(row, "muscle");
        muscles.insert(name.to_string());
        let i = model
            .muscles
            .iter()
            .position(|m| m.name == name)
            .unwrap_or_else(|| panic!("OpenSim has muscle {name}, the import has not"));
        worst_l = worst_l.max((ws.length[i] - t.f(row, "length")).abs());
        for (k, c) in leg.iter().enumerate() {
            let er = (ws.moment_arm(i, k) - t.f(row, &format!("ma_{c}"))).abs();
            if er > worst_r {
                worst_r = er;
                worst_where = format!(
                    "{name} about {c} at sample {}",
                    t.s(row, t.header[0].as_str())
                );
            }
        }
    }
    eprintln!(
        "{}: {} muscles, worst length error {worst_l:.2e} m, worst moment arm error {worst_r:.2e} m ({worst_where})",
        csv.display(),
        muscles.len()
    );
    (worst_l, worst_r, muscles.len())
}

/// OpenSim's right-leg muscle bounds at `n` moving postures of `model` (a file under
/// `models/`), speeds up to `max_speed` rad/s, generated now by `myofmu_tools.opensim.bounds`
/// into target/ (never stored in the repository); None, with a SKIPPED message, where
/// ../shared or a Python with opensim is absent. One file per set of arguments, so tests
/// running in parallel do not write the same file.
pub fn opensim_moving_bounds(model: &str, n: usize, seed: u64, max_speed: f64) -> Option<Table> {
    let osim = reference(&format!("models/{model}"))?;
    let Some(py) = opensim_python() else {
        skipped("no Python with opensim (set MYOFMU_OPENSIM_PYTHON or run scripts/setup.sh): moving-posture bounds against OpenSim not checked");
        return None;
    };
    let csv = target_tmp().join(format!("opensim_bounds_{model}_{n}_{seed}_{max_speed}.csv"));
    // The module is of the package myofmu_tools: from python/ of this checkout, first on
    // PYTHONPATH, so an OpenSim Python without the package installed runs it too.
    let mut pythonpath = vec![root().join("python")];
    if let Some(p) = std::env::var_os("PYTHONPATH") {
        pythonpath.extend(std::env::split_paths(&p));
    }
    let st = std::process::Command::new(py)
        .args(["-m", "myofmu_tools.opensim.bounds"])
        .arg(&osim)
        .args([n.to_string(), seed.to_string(), max_speed.to_string()])
        .arg(&csv)
        .env("PYTHONPATH", std::env::join_paths(pythonpath).unwrap())
        .status()
        .unwrap();
    assert!(st.success(), "myofmu_tools.opensim.bounds failed");
    Some(read_csv(&csv))
}

/// Whether OpenSim's answer (tendon force `ft` with the fiber at `fiber`, its minimum length)
/// is no equilibrium: the fiber there cannot pull `ft` along the tendon even at full
/// lengthening speed (force-velocity multiplier at v_max, the largest within it).
pub fn opensim_not_in_equilibrium(m: &myofmu::muscle::Thelen, a: f64, fiber: f64, ft: f64) -> bool {
    if fiber > m.pennation.minimum_fiber_length + 1e-12 {
        return false;
    }
    let ln = fiber / m.optimal_fiber_length;
    let (cos, _) = m
        .pennation
        .cos_and_deriv(fiber.max(m.pennation.minimum_fiber_length));
    let strongest = m.max_isometric_force
        * (a * myofmu::muscle::curves::active_force_length(ln, m.kshape_active)
            * m.force_velocity.multiplier(a, 1.0)
            + myofmu::muscle::curves::passive_force_length(
                ln,
                m.passive.kshape_passive,
                m.passive.fmax_muscle_strain,
            ))
        * cos;
    strongest < ft - 1.0
}

/// Whether every number of the outputs is finite: serde_json writes a NaN or an infinity as
/// `null`, and the outputs have no other null (every field, from the type; the FMU checks its
/// Real outputs from the variable table instead).
pub fn outputs_finite(out: &myofmu::leg::Outputs) -> bool {
    !serde_json::to_string(out)
        .expect("outputs encode")
        .contains("null")
}

/// Runs the module `myofmu_tools.<module>` with the OpenSim Python on `osim` (a file under
/// ../shared's models/) and the further `args`, and reads the CSV it writes into target/tmp;
/// None (a counted skip) where ../shared or a Python with opensim is absent.
pub fn opensim_csv(module: &str, osim: &str, args: &[&str]) -> Option<Table> {
    let osim_path = reference(&format!("models/{osim}"))?;
    let Some(py) = opensim_python() else {
        skipped(&format!(
            "no Python with opensim (set MYOFMU_OPENSIM_PYTHON or run scripts/setup.sh): \
             myofmu_tools.{module} against OpenSim not run"
        ));
        return None;
    };
    let csv = target_tmp().join(format!(
        "{}_{osim}_{}.csv",
        module.replace('.', "_"),
        args.join("_")
    ));
    // From python/ of this checkout, first on PYTHONPATH (as `opensim_moving_bounds`).
    let mut pythonpath = vec![root().join("python")];
    if let Some(p) = std::env::var_os("PYTHONPATH") {
        pythonpath.extend(std::env::split_paths(&p));
    }
    let st = std::process::Command::new(py)
        .arg("-m")
        .arg(format!("myofmu_tools.{module}"))
        .arg(&osim_path)
        .args(args)
        .arg(&csv)
        .env("PYTHONPATH", std::env::join_paths(pythonpath).unwrap())
        .status()
        .unwrap();
    assert!(st.success(), "myofmu_tools.{module} failed");
    Some(read_csv(&csv))
}
