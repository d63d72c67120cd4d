//! Cost of a communication step as an importer pays it: the packaged `.fmu` is unzipped, its
//! `binaries/linux64/myofmu.so` loaded with `dlopen` (fmi-sys's binding), and on the
//! subject01 walking trial at 1 kHz (1500 rows, `--passes` times) every cell of
//! `criterion` 1-6 x `tendon` 0/1 x `capacity_mode` 0/1 is timed with every output on:
//! fmi2SetReal of the 48 inputs, fmi2DoStep, fmi2GetReal of every Real output.
//!
//!     cargo run --release --example abi_table -- [--fmu target/fmu/myofmu.fmu] [--passes 5]
//!         [--cells 5,0,0;4,1,1] [--opensim-ms 110] [--keep]
//!
//! Prints median, p90 and p99 of each call per cell (µs) and, given OpenSim's
//! StaticOptimization time per frame (`.venv/bin/myofmu-speed-table` measures it in the same run and
//! passes it on), the ratio of that to the cell's median step with its set and get calls.
use std::ffi::CString;
use std::io::Read;
use std::time::Instant;

use fmi_sys::fmi2::*;

// Only the trial table: the interface comes from the FMU's own modelDescription.
use myofmu_test_support::trial;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize] * 1e6
}

/// What an importer takes from the FMU: the library, written where it can be loaded from,
/// and from the modelDescription the GUID and each variable (name, reference, causality,
/// type).
struct Unpacked {
    so: std::path::PathBuf,
    guid: String,
    vars: Vec<Var>,
}

/// A ScalarVariable: name, value reference, causality, type element (`Real`, `Integer`, ...).
struct Var {
    name: String,
    vr: u32,
    causality: String,
    ty: String,
}

/// The trial's rows, and each input's value reference and the column that feeds it.
struct Feed {
    rows: Vec<Vec<f64>>,
    vr: Vec<u32>,
    col: Vec<usize>,
}

fn unpack(fmu: &str) -> Unpacked {
    let file = std::fs::File::open(fmu).unwrap_or_else(|e| {
        panic!("{fmu}: {e} (build it first: cargo build --release)");
    });
    let mut zip = zip::ZipArchive::new(file).expect("an FMU is a zip archive");
    let mut read = |name: &str| {
        let mut bytes = Vec::new();
        zip.by_name(name)
            .unwrap_or_else(|e| panic!("{name} in {fmu}: {e}"))
            .read_to_end(&mut bytes)
            .unwrap();
        bytes
    };
    let lib = read("binaries/linux64/myofmu.so");
    let xml = String::from_utf8(read("modelDescription.xml")).expect("UTF-8");
    let doc = roxmltree::Document::parse(&xml).expect("a modelDescription");
    let root = doc.root_element();
    let guid = root.attribute("guid").expect("a guid").to_string();
    let vars = root
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .map(|n| {
            let ty = n
                .children()
                .find(|c| c.is_element())
                .map_or("", |c| c.tag_name().name());
            Var {
                name: n.attribute("name").unwrap().to_string(),
                vr: n.attribute("valueReference").unwrap().parse().unwrap(),
                causality: n.attribute("causality").unwrap_or("local").to_string(),
                ty: ty.to_string(),
            }
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("myofmu-abi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let so = dir.join("myofmu.so");
    std::fs::write(&so, lib).unwrap();
    Unpacked { so, guid, vars }
}

/// The trial's rows and, per input the FMU declares, the column that feeds it (`q.<c>`:
/// `<c>`, `qd.<c>`: `<c>_u`, `qdd.<c>`: `<c>_udot`, `foot.force.x`: `foot_force_x`, ...).
fn trial(vars: &[Var]) -> Option<Feed> {
    let (head, rows) = trial::table()?;
    let (mut vr, mut col) = (Vec::new(), Vec::new());
    for v in vars {
        let name = &v.name;
        if v.causality != "input" || v.ty != "Real" {
            continue;
        }
        let column = if let Some(c) = name.strip_prefix("qdd.") {
            format!("{c}_udot")
        } else if let Some(c) = name.strip_prefix("qd.") {
            format!("{c}_u")
        } else if let Some(c) = name.strip_prefix("q.") {
            c.to_string()
        } else if name.starts_with("foot.") {
            name.replace('.', "_")
        } else {
            continue;
        };
        if let Some(k) = head.iter().position(|h| *h == column) {
            vr.push(v.vr);
            col.push(k);
        }
    }
    Some(Feed { rows, vr, col })
}

struct Cell {
    config: [i32; 3],
    set: Vec<f64>,
    step: Vec<f64>,
    get: Vec<f64>,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let opt = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .map(|i| args[i + 1].clone())
    };
    let fmu = opt("--fmu").unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/target/fmu/myofmu.fmu").to_string()
    });
    let passes: usize = opt("--passes").map_or(5, |s| s.parse().unwrap());
    let opensim_ms: Option<f64> = opt("--opensim-ms").map(|s| s.parse().unwrap());
    let cells: Vec<[i32; 3]> = match opt("--cells") {
        Some(s) => s
            .split(';')
            .map(|c| {
                let v: Vec<i32> = c.split(',').map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2]]
            })
            .collect(),
        None => (1..=6)
            .flat_map(|c| [0, 1].map(move |t| [0, 1].map(move |m| [c, t, m])))
            .flatten()
            .collect(),
    };
    let Unpacked { so, guid, vars } = unpack(&fmu);
    let Some(Feed {
        rows,
        vr: in_vr,
        col: in_col,
    }) = trial(&vars)
    else {
        return;
    };
    let out_vr: Vec<u32> = vars
        .iter()
        .filter(|v| v.causality == "output" && v.ty == "Real")
        .map(|v| v.vr)
        .collect();
    let lib = unsafe { Fmi2Binding::new(&so) }.unwrap_or_else(|e| panic!("{}: {e}", so.display()));
    let int_vr = |name: &str| vars.iter().find(|v| v.name == name).unwrap().vr;
    let guid = CString::new(guid).unwrap();
    let name = CString::new("abi_table").unwrap();
    let cb = myofmu_test_support::fmi_support::callbacks_with(None);
    let mut values = vec![0.0; in_vr.len()];
    let mut out = vec![0.0; out_vr.len()];
    let t0 = rows[0][0];
    let mut results = Vec::new();
    let mut instantiate = Vec::new();
    for config in cells {
        let mut cell = Cell {
            config,
            set: Vec::new(),
            step: Vec::new(),
            get: Vec::new(),
        };
        for _ in 0..passes {
            unsafe {
                let t = Instant::now();
                let c = lib.fmi2Instantiate(
                    name.as_ptr(),
                    fmi2Type_fmi2CoSimulation,
                    guid.as_ptr(),
                    std::ptr::null(),
                    &cb,
                    0,
                    0,
                );
                instantiate.push(t.elapsed().as_secs_f64());
                assert!(!c.is_null(), "fmi2Instantiate of {}", so.display());
                for (n, x) in ["criterion", "tendon", "capacity_mode"].iter().zip(config) {
                    let r = int_vr(n);
                    assert_eq!(lib.fmi2SetInteger(c, &r, 1, &x), fmi2Status_fmi2OK);
                }
                // The trial's motion is beyond the muscles in places: no warnings to log.
                let r = int_vr("reserve_tolerance");
                lib.fmi2SetReal(c, &r, 1, &1e6);
                lib.fmi2SetupExperiment(c, 0, 0.0, t0, 0, 0.0);
                lib.fmi2EnterInitializationMode(c);
                lib.fmi2ExitInitializationMode(c);
                for row in &rows {
                    for (v, &k) in values.iter_mut().zip(&in_col) {
                        *v = row[k];
                    }
                    let a = Instant::now();
                    let s1 = lib.fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), values.as_ptr());
                    let b = Instant::now();
                    let s2 = lib.fmi2DoStep(c, row[0], 1e-3, 1);
                    let d = Instant::now();
                    let s3 = lib.fmi2GetReal(c, out_vr.as_ptr(), out_vr.len(), out.as_mut_ptr());
                    let e = Instant::now();
                    assert!(
                        s1 <= fmi2Status_fmi2Warning
                            && s2 <= fmi2Status_fmi2Warning
                            && s3 == fmi2Status_fmi2OK,
                        "cell {config:?} at t = {}: {s1} {s2} {s3}",
                        row[0]
                    );
                    cell.set.push((b - a).as_secs_f64());
                    cell.step.push((d - b).as_secs_f64());
                    cell.get.push((e - d).as_secs_f64());
                }
                lib.fmi2FreeInstance(c);
            }
        }
        results.push(cell);
    }
    // A profiler resolves the library's symbols after the run: --keep leaves it in place.
    if !args.iter().any(|a| a == "--keep") {
        let _ = std::fs::remove_dir_all(so.parent().unwrap());
    }
    println!(
        "{} via dlopen: {} rows x {passes} passes a cell, {} inputs set, {} Real outputs read a step ({} muscles)",
        fmu,
        rows.len(),
        in_vr.len(),
        out_vr.len(),
        vars.iter()
            .filter(|v| v.name.starts_with("muscle.") && v.name.ends_with(".activation"))
            .count()
    );
    println!(
        "fmi2Instantiate (no resource location: the built-in model) median {:.2} ms over {} instances",
        pct(&mut instantiate, 0.5) / 1e3,
        instantiate.len()
    );
    println!(
        "| criterion | tendon | capacity_mode | fmi2DoStep median | p90 | p99 | fmi2SetReal + fmi2GetReal median | step with set and get | OpenSim SO frame / that |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for mut c in results {
        let step = pct(&mut c.step, 0.5);
        let (p90, p99) = (pct(&mut c.step, 0.9), pct(&mut c.step, 0.99));
        let io = pct(&mut c.set, 0.5) + pct(&mut c.get, 0.5);
        let mut all: Vec<f64> = c
            .set
            .iter()
            .zip(&c.step)
            .zip(&c.get)
            .map(|((a, b), d)| a + b + d)
            .collect();
        let total = pct(&mut all, 0.5);
        let ratio = opensim_ms.map_or("-".to_string(), |ms| format!("{:.0}", ms * 1e3 / total));
        println!(
            "| {} | {} | {} | {step:.1} µs | {p90:.1} | {p99:.1} | {io:.1} µs | {total:.1} µs | {ratio} |",
            c.config[0], c.config[1], c.config[2]
        );
    }
}
