//! The Millard2012EquilibriumMuscles of Rajagopal et al. (2016) and its 2023 revision (issue
//! 34 point 3): every muscle of both legs read by `osim::import_millard_str`, its properties
//! and its four curves and the force-velocity inverse (value and slope, inside the curves'
//! domains and on the extrapolating lines beyond) against OpenSim 4.6's on the same file, sampled now by
//! `myofmu_tools.opensim.millard_curves`.
use crate::support::common;
use myofmu::muscle::bezier::SmoothSegmented;
use myofmu::muscle::{MillardCurves, MillardParams};
use myofmu_opensim::osim;
use std::collections::BTreeMap;

const MODELS: [&str; 2] = ["Rajagopal2016.osim", "RajagopalLaiUhlrich2023.osim"];

/// The relative error of `ours` against OpenSim's `theirs`, relative to max(|theirs|, 1) (a
/// curve near zero is compared in units of the maximum isometric force).
fn rel(ours: f64, theirs: f64) -> f64 {
    (ours - theirs).abs() / theirs.abs().max(1.0)
}

fn curve<'a>(c: &'a MillardCurves, name: &str) -> &'a SmoothSegmented {
    match name {
        "ActiveForceLengthCurve" => &c.active_force_length,
        "ForceVelocityCurve" => &c.force_velocity,
        "ForceVelocityInverseCurve" => &c.force_velocity_inverse,
        "FiberForceLengthCurve" => &c.fiber_force_length,
        "TendonForceLengthCurve" => &c.tendon_force_length,
        other => panic!("no curve {other}"),
    }
}

fn property(p: &MillardParams, name: &str) -> f64 {
    match name {
        "max_isometric_force" => p.max_isometric_force,
        "optimal_fiber_length" => p.optimal_fiber_length,
        "tendon_slack_length" => p.tendon_slack_length,
        "pennation_angle_at_optimal" => p.pennation_angle_at_optimal,
        "max_contraction_velocity" => p.max_contraction_velocity,
        "ignore_tendon_compliance" => f64::from(u8::from(p.ignore_tendon_compliance)),
        "fiber_damping" => p.fiber_damping,
        other => panic!("no property {other}"),
    }
}

#[test]
fn millard_curves_match_opensim_for_every_muscle_of_both_legs() {
    for file in MODELS {
        compare_curves(file, false);
    }
}

/// The same with every muscle undamped (`fiber_damping` 0, set in both): the classic Hill
/// model's wiring of the curves where the tendon is compliant (the active curve's minimum
/// raised to 0.1, the force-velocity slopes at vmax to half those near it).
#[test]
fn millard_classic_hill_curves_match_opensim() {
    for file in MODELS {
        compare_curves(file, true);
    }
}

fn compare_curves(file: &str, undamped: bool) {
    {
        let Some(path) = common::reference(&format!("models/{file}")) else {
            return;
        };
        let xml = std::fs::read_to_string(path).unwrap();
        let mut muscles = osim::import_millard_str(&xml).unwrap_or_else(|e| panic!("{file}: {e}"));
        for side in ["_r", "_l"] {
            let n = muscles.iter().filter(|(m, _)| m.ends_with(side)).count();
            assert_eq!(n, 40, "{file}: 40 muscles per leg ({side})");
        }
        let args: &[&str] = if undamped {
            for (_, p) in &mut muscles {
                p.fiber_damping = 0.0;
            }
            &["301", "undamped"]
        } else {
            &["301"]
        };
        let Some(t) = common::opensim_csv("opensim.millard_curves", file, args) else {
            return;
        };
        let built: BTreeMap<&str, (MillardCurves, &MillardParams)> = muscles
            .iter()
            .map(|(m, p)| (m.as_str(), (MillardCurves::new(m, p).unwrap(), p)))
            .collect();
        let mut worst: BTreeMap<String, (f64, f64, String)> = BTreeMap::new();
        let mut seen = std::collections::BTreeSet::new();
        let mut outside = 0;
        for row in 0..t.rows.len() {
            let m = t.s(row, "muscle");
            let (c, p) = built
                .get(m)
                .unwrap_or_else(|| panic!("{file}: OpenSim has muscle {m}, the import has not"));
            seen.insert(m.to_string());
            let what = t.s(row, "curve");
            if let Some(prop) = what.strip_prefix("property:") {
                assert_eq!(property(p, prop), t.f(row, "value"), "{file} {m} {prop}");
                continue;
            }
            let x = t.f(row, "x");
            let f = curve(c, what);
            let [lo, hi] = f.domain();
            outside += usize::from(x < lo || x > hi);
            let (y, dy) = f.value_and_derivative(x);
            let (ey, edy) = (rel(y, t.f(row, "value")), rel(dy, t.f(row, "derivative")));
            let w = worst.entry(what.to_string()).or_default();
            if ey.max(edy) > w.0.max(w.1) {
                w.2 = format!("{m} at {x}");
            }
            w.0 = w.0.max(ey);
            w.1 = w.1.max(edy);
        }
        assert_eq!(seen.len(), muscles.len(), "{file}: every muscle compared");
        assert!(outside > 0, "{file}: the extrapolation is compared too");
        for (what, (ey, edy, at)) in &worst {
            let mode = if undamped { " (undamped)" } else { "" };
            eprintln!(
                "{file}{mode} {what}: worst relative error value {ey:.1e}, slope {edy:.1e} ({at})"
            );
            assert!(
                *ey < 1e-9 && *edy < 1e-9,
                "{file} {what}: {ey:e} {edy:e} at {at}"
            );
        }
        assert_eq!(
            worst.len(),
            5,
            "{file}: all four curves and the inverse compared"
        );
    }
}

/// Rajagopal et al. 2016 gives some muscles a rigid tendon; the 2023 revision none, and it
/// gives each muscle its own passive curve (all three optional FiberForceLengthCurve
/// parameters), the 2016 file OpenSim's fitted one.
#[test]
fn millard_tendon_modes_and_passive_curves_are_read_per_file() {
    for file in MODELS {
        let Some(path) = common::reference(&format!("models/{file}")) else {
            return;
        };
        let xml = std::fs::read_to_string(path).unwrap();
        let m = osim::import_millard_str(&xml).unwrap();
        let rigid = m.iter().filter(|(_, p)| p.ignore_tendon_compliance).count();
        let own_passive = m
            .iter()
            .filter(|(_, p)| p.fiber_force_length.curviness.is_some())
            .count();
        if file == "Rajagopal2016.osim" {
            assert!(rigid > 0 && rigid < m.len(), "{file}: {rigid} rigid");
            assert_eq!(own_passive, 0, "{file}");
        } else {
            assert_eq!(rigid, 0, "{file}");
            assert_eq!(own_passive, m.len(), "{file}");
        }
    }
}

/// Every muscle of both files with its tendon made rigid (as OpenSim's helper makes them):
/// the tendon force at activation 0 (OpenSim clamps it to `minimum_activation`), 0.5 and 1
/// at OpenSim's path lengths and lengthening speeds of random postures and speeds, against
/// OpenSim 4.6's `getTendonForce`. The bounds (`rigid_bounds`) are its forces at the two ends.
#[test]
fn millard_rigid_tendon_forces_match_opensim_at_random_postures() {
    for file in MODELS {
        let Some(path) = common::reference(&format!("models/{file}")) else {
            return;
        };
        let xml = std::fs::read_to_string(path).unwrap();
        let muscles: BTreeMap<String, myofmu::muscle::Millard> = osim::import_millard_str(&xml)
            .unwrap()
            .into_iter()
            .map(|(n, mut p)| {
                p.ignore_tendon_compliance = true;
                let m = myofmu::muscle::Millard::new(&n, &p).unwrap();
                (n, m)
            })
            .collect();
        let Some(t) = common::opensim_csv("opensim.millard_rigid", file, &["20", "34", "4"]) else {
            return;
        };
        let (mut worst, mut at) = (0.0f64, String::new());
        let (mut zero, mut pulling) = (0, 0);
        for row in 0..t.rows.len() {
            let name = t.s(row, "muscle");
            let m = &muscles[name];
            let (a, lmt, vmt) = (
                t.f(row, "activation"),
                t.f(row, "length"),
                t.f(row, "speed"),
            );
            let theirs = t.f(row, "force");
            let ours = m.rigid_tendon_force(a, lmt, vmt);
            let e = (ours - theirs).abs() / theirs.abs().max(1.0);
            if e > worst {
                (worst, at) = (
                    e,
                    format!("{name} a {a} at {lmt} m, {vmt} m/s: {ours} vs {theirs} N"),
                );
            }
            if theirs == 0.0 {
                zero += 1;
            } else {
                pulling += 1;
            }
            let b = m.rigid_bounds(lmt, vmt);
            assert!(
                b.f_min <= ours && ours <= b.f_max,
                "{file} {name}: {b:?} {ours}"
            );
        }
        eprintln!(
            "{file}: rigid tendon, {} forces ({zero} zero), worst error {worst:.1e} of max(F, 1 N) ({at})",
            t.rows.len()
        );
        assert!(pulling > zero, "{file}: most samples pull");
        assert!(worst < 1e-9, "{file}: {worst:e} at {at}");
    }
}

/// Every compliant-tendon muscle of both files (all of the 2023 revision's, those of the 2016
/// file not made rigid there): the equilibrium tendon force, fiber length and fiber velocity
/// at activation 0 (clamped to `minimum_activation`), 0.5 and 1 at OpenSim's path lengths of
/// random postures and speeds, against OpenSim 4.6's `getTendonForce`, `getFiberLength` and
/// `getFiberVelocity` after `computeInitialFiberEquilibrium` (what `equilibrateMuscles` does).
/// OpenSim's `computeFiberEquilibrium(s, true)`, meant to share the path's speed between fiber
/// and tendon, gives the same fiber length (the flag reaches `estimateMuscleFiberState` as
/// `staticSolution`): the equilibrium, and so the bounds (`compliant_bounds`, the forces at the
/// two ends), do not depend on the speed.
#[test]
fn millard_compliant_equilibria_match_opensim_at_random_postures() {
    for file in MODELS {
        compare_compliant(file, None);
    }
}

/// The same with every compliant muscle's tendon slack length made 1.3 times longer (in both):
/// many tendons slack and fibers at their shortest, the equilibrium's edge cases.
#[test]
fn millard_compliant_equilibria_match_opensim_with_slack_tendons() {
    for file in MODELS {
        compare_compliant(file, Some(1.3));
    }
}

fn compare_compliant(file: &str, slack_scale: Option<f64>) {
    use myofmu::muscle::EquilibriumStatus;
    {
        let Some(path) = common::reference(&format!("models/{file}")) else {
            return;
        };
        let xml = std::fs::read_to_string(path).unwrap();
        let muscles: BTreeMap<String, myofmu::muscle::Millard> = osim::import_millard_str(&xml)
            .unwrap()
            .into_iter()
            .filter(|(_, p)| !p.ignore_tendon_compliance)
            .map(|(n, mut p)| {
                if let Some(k) = slack_scale {
                    p.tendon_slack_length *= k;
                }
                let m = myofmu::muscle::Millard::new(&n, &p).unwrap();
                (n, m)
            })
            .collect();
        let scale = slack_scale.map(|k| k.to_string());
        let args: Vec<&str> = ["20", "34", "4"]
            .into_iter()
            .chain(scale.as_deref())
            .collect();
        let Some(t) = common::opensim_csv("opensim.millard_compliant", file, &args) else {
            return;
        };
        // Worst relative errors: force (of max(F, 1 N)), fiber length, fiber velocity (of
        // max(|v|, 1e-3 m/s)).
        let (mut worst, mut at) = ([0.0f64; 3], [String::new(), String::new(), String::new()]);
        let (mut failed, mut at_bound, mut slack) = (0, 0, 0);
        let mut seen = std::collections::BTreeSet::new();
        for row in 0..t.rows.len() {
            let name = t.s(row, "muscle");
            let m = muscles
                .get(name)
                .unwrap_or_else(|| panic!("{file}: {name} is compliant in OpenSim, not here"));
            seen.insert(name);
            let (a, lmt) = (t.f(row, "activation"), t.f(row, "length"));
            let e = m.compliant_equilibrium(a, lmt);
            if t.f(row, "failed") == 1.0 {
                failed += 1;
                assert_eq!(e.status, EquilibriumStatus::MaxIterations, "{file} {name}");
                continue;
            }
            assert_ne!(
                e.status,
                EquilibriumStatus::MaxIterations,
                "{file} {name} {e:?}"
            );
            at_bound += usize::from(e.status == EquilibriumStatus::FiberAtLowerBound);
            let (f, lce, v) = (
                t.f(row, "force"),
                t.f(row, "fiber_length"),
                t.f(row, "fiber_velocity"),
            );
            slack += usize::from(f == 0.0);
            assert_eq!(
                t.f(row, "fiber_length_solve_for_velocity"),
                lce,
                "{file} {name}: OpenSim's solveForVelocity changes nothing"
            );
            let errs = [
                (e.tendon_force - f).abs() / f.abs().max(1.0),
                (e.fiber_length - lce).abs() / lce,
                (e.fiber_velocity - v).abs() / v.abs().max(1e-3),
            ];
            for k in 0..3 {
                if errs[k] > worst[k] {
                    worst[k] = errs[k];
                    at[k] = format!("{name} a {a} at {lmt} m: {e:?} vs {f} N, {lce} m, {v} m/s");
                }
            }
            let b = m.compliant_bounds(lmt);
            if a == 0.0 {
                assert_eq!(b.f_min, e.tendon_force, "{file} {name}");
            }
            if a == 1.0 {
                assert_eq!(b.f_max, e.tendon_force, "{file} {name}");
            }
        }
        assert_eq!(
            seen.len(),
            muscles.len(),
            "{file}: every compliant muscle compared"
        );
        let mode = slack_scale.map_or(String::new(), |k| format!(" (slack lengths x{k})"));
        eprintln!(
            "{file}{mode}: compliant tendon, {} equilibria of {} muscles ({failed} OpenSim \
             failed, {at_bound} at the lower bound, {slack} slack), worst error force {:.1e} of max(F, 1 N) ({}), \
             fiber length {:.1e} ({}), fiber velocity {:.1e} of max(|v|, 1 mm/s) ({})",
            t.rows.len(),
            muscles.len(),
            worst[0],
            at[0],
            worst[1],
            at[1],
            worst[2],
            at[2]
        );
        assert!(worst[0] < 1e-9, "{file}: force {:e} at {}", worst[0], at[0]);
        assert!(
            worst[1] < 1e-11,
            "{file}: fiber length {:e} at {}",
            worst[1],
            at[1]
        );
        assert!(
            worst[2] < 1e-7,
            "{file}: fiber velocity {:e} at {}",
            worst[2],
            at[2]
        );
    }
}

/// Building the curves allocates nothing, nor does evaluating them, the rigid tendon force or
/// the compliant equilibria.
#[test]
fn millard_curves_and_forces_allocate_nothing() {
    use crate::support::alloc_counter::allocations;
    let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
    p.pennation_angle_at_optimal = 0.2;
    let before = allocations();
    let m = myofmu::muscle::Millard::new("m", &p).unwrap();
    let mut sum = 0.0;
    for k in 0..1000 {
        let x = 0.2 + 2e-3 * k as f64;
        for f in [
            &m.curves.active_force_length,
            &m.curves.force_velocity,
            &m.curves.fiber_force_length,
            &m.curves.tendon_force_length,
        ] {
            let (y, dy) = f.value_and_derivative(x - 1.0);
            sum += y + dy;
        }
        sum += m.rigid_tendon_force(0.5, 0.2 + 0.1 * x, x - 1.0);
        sum += m.compliant_equilibrium(0.5, 0.2 + 0.1 * x).tendon_force;
        sum += m
            .shared_speed_equilibrium(0.5, 0.2 + 0.1 * x, x - 1.0)
            .tendon_force;
        sum += m.compliant_bounds(0.2 + 0.1 * x).f_max;
    }
    let n = allocations() - before;
    assert!(sum.is_finite());
    assert_eq!(n, 0, "{n} allocations");
}
