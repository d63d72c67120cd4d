//! Forward dynamics (`Model::forward_dynamics`): inverse dynamics of its accelerations returns
//! the applied generalized forces at random states (moving pelvis, foot load, locks), it
//! allocates nothing, and its accelerations are OpenSim 4.6's (`myofmu_tools.opensim.forward`).
use crate::support::alloc_counter::allocations;
use crate::support::common;
use myofmu::model::mass_matrix::mass_matrix;
use myofmu::model::{
    ExternalLoad, ForwardWorkspace, MassMatrixWorkspace, Model, Workspace, MAX_LEG, PELVIS_DOF,
};

/// SplitMix64, seeded: the same random states on every run.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A random state: every coordinate inside its range (the pelvis near its default), speeds
/// up to 5 rad/s (1 m/s for the pelvis translations), pelvis accelerations up to 10, leg
/// generalized forces up to 100 N m, and a foot load up to 800 N with a free torque.
fn random_state(
    model: &Model,
    rng: &mut Rng,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, ExternalLoad) {
    let nc = model.n_coordinates();
    let mut q = vec![0.0; nc];
    let mut qd = vec![0.0; nc];
    for (i, c) in model.coordinates.iter().enumerate() {
        q[i] = if i < PELVIS_DOF {
            c.default_value + rng.range(-0.3, 0.3)
        } else {
            rng.range(c.range[0], c.range[1])
        };
        qd[i] = if c.rotational {
            rng.range(-5.0, 5.0)
        } else {
            rng.range(-1.0, 1.0)
        };
    }
    let pelvis_qdd = (0..PELVIS_DOF).map(|_| rng.range(-10.0, 10.0)).collect();
    let tau = (0..model.n_leg())
        .map(|_| rng.range(-100.0, 100.0))
        .collect();
    let mut v = |s: f64| [rng.range(-s, s), rng.range(-s, s), rng.range(-s, s)];
    let mut load = ExternalLoad {
        force: v(300.0),
        point: v(0.2),
        torque: v(5.0),
    };
    load.force[1] += 500.0;
    (q, qd, pelvis_qdd, tau, load)
}

/// Runs forward dynamics, then inverse dynamics at its accelerations; returns the worst
/// difference from `tau` over the free coordinates, relative to the size of the terms the
/// inverse dynamics sums there (`|tau_k| + |h_k| + sum_j |M_kj qdd_j|`: a light toe driven
/// by 100 N m accelerates at 10^5 rad/s^2, and its inertial forces are that large), and
/// the worst absolute difference (N m).
fn id_of_fd(model: &Model, n: usize, seed: u64, by_mass_matrix: bool) -> (f64, f64) {
    let mut ws = Workspace::new(model);
    let mut fws = ForwardWorkspace::new(model);
    let mut mws = MassMatrixWorkspace::new(model);
    let (nl, nc) = (model.n_leg(), model.n_coordinates());
    let mut rng = Rng(seed);
    let mut qdd_leg = vec![0.0; nl];
    let (mut worst, mut worst_abs) = (0.0f64, 0.0f64);
    let mut mass = [0.0; MAX_LEG * MAX_LEG];
    for _ in 0..n {
        let (mut q, mut qd, pelvis_qdd, tau, load) = random_state(model, &mut rng);
        let mut scratch = vec![0.0; nc];
        model.hold_locked(&mut q, &mut qd, &mut scratch, false);
        let (q, qd, p) = (&q, &qd, &pelvis_qdd);
        if by_mass_matrix {
            model.forward_dynamics_by_mass_matrix(
                &mut ws,
                &mut mws,
                q,
                qd,
                p,
                &tau,
                &load,
                &mut qdd_leg,
            )
        } else {
            model.forward_dynamics(&mut ws, &mut fws, q, qd, p, &tau, &load, &mut qdd_leg)
        }
        .unwrap();
        let mut qdd = pelvis_qdd.clone();
        qdd.extend_from_slice(&qdd_leg);
        model.evaluate(&mut ws, q, qd, &qdd, &load);
        mass_matrix(model, &ws, &mut mass);
        for k in 0..nl {
            let c = &model.coordinates[PELVIS_DOF + k];
            if c.locked {
                assert_eq!(qdd_leg[k], 0.0, "{} is locked", c.name);
                continue;
            }
            let terms: f64 = (0..nl)
                .map(|j| (mass[k * nl + j] * qdd_leg[j]).abs())
                .sum::<f64>()
                + tau[k].abs()
                + ws.tau[k].abs();
            let e = (ws.tau[k] - tau[k]).abs();
            worst = worst.max(e / terms);
            worst_abs = worst_abs.max(e);
        }
    }
    (worst, worst_abs)
}

#[test]
fn inverse_dynamics_of_forward_dynamics_returns_the_forces() {
    for file in ["gait2392_r.json", "subject01_r.json", "gait2392_l.json"] {
        let model = Model::load(&common::data(file)).unwrap();
        for (how, mm) in [("articulated body", false), ("mass matrix", true)] {
            let (worst, abs) = id_of_fd(&model, 2000, 7, mm);
            eprintln!(
                "{file}, {how}: ID(FD(tau)) - tau, worst relative {worst:.2e}, absolute \
                 {abs:.2e} N m"
            );
            // Absolute: 1e-9 of the largest terms (10^4..10^5 N m in the inertial forces of a
            // toe at 10^5 rad/s^2) is 1e-5 N m.
            assert!(worst < 1e-11, "{file}, {how}: {worst:.2e}");
            assert!(abs < 1e-7, "{file}, {how}: {abs:.2e} N m");
        }
    }
}

#[test]
fn locked_coordinates_are_held_and_get_no_equation() {
    let mut model = Model::load(&common::data("gait2392_r.json")).unwrap();
    for name in ["subtalar_angle_r", "mtp_angle_r", "hip_rotation_r"] {
        let c = model.coordinate_index(name).unwrap();
        model.coordinates[c].locked = true;
        model.coordinates[c].default_value = 0.1;
    }
    for (how, mm) in [("articulated body", false), ("mass matrix", true)] {
        let (worst, abs) = id_of_fd(&model, 1000, 11, mm);
        eprintln!(
            "three locks, {how}: ID(FD(tau)) - tau at the free coordinates, worst relative \
             {worst:.2e}, absolute {abs:.2e} N m"
        );
        assert!(
            worst < 1e-11 && abs < 1e-7,
            "{how}: {worst:.2e}, {abs:.2e} N m"
        );
    }
}

/// The articulated-body algorithm gives the mass matrix's accelerations (locks included).
#[test]
fn articulated_body_agrees_with_the_mass_matrix() {
    let mut locked = Model::load(&common::data("gait2392_r.json")).unwrap();
    for name in ["subtalar_angle_r", "hip_adduction_r"] {
        let c = locked.coordinate_index(name).unwrap();
        locked.coordinates[c].locked = true;
    }
    for (what, model) in [
        (
            "subject01_r",
            Model::load(&common::data("subject01_r.json")).unwrap(),
        ),
        (
            "gait2392_l",
            Model::load(&common::data("gait2392_l.json")).unwrap(),
        ),
        ("two locks", locked),
    ] {
        let mut ws = Workspace::new(&model);
        let mut fws = MassMatrixWorkspace::new(&model);
        let mut aws = ForwardWorkspace::new(&model);
        let mut rng = Rng(17);
        let nl = model.n_leg();
        let (mut a, mut b) = (vec![0.0; nl], vec![0.0; nl]);
        let mut worst = 0.0f64;
        for _ in 0..1000 {
            let (q, qd, p, tau, load) = random_state(&model, &mut rng);
            model
                .forward_dynamics_by_mass_matrix(
                    &mut ws, &mut fws, &q, &qd, &p, &tau, &load, &mut a,
                )
                .unwrap();
            model
                .forward_dynamics(&mut ws, &mut aws, &q, &qd, &p, &tau, &load, &mut b)
                .unwrap();
            let scale = a.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for k in 0..nl {
                worst = worst.max((a[k] - b[k]).abs() / scale);
            }
        }
        eprintln!("{what}: articulated body against mass matrix, worst {worst:.2e} of the largest acceleration");
        assert!(worst < 1e-10, "{what}: {worst:.2e}");
    }
}

#[test]
fn forward_dynamics_allocates_nothing() {
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let mut ws = Workspace::new(&model);
    let mut fws = MassMatrixWorkspace::new(&model);
    let mut rng = Rng(3);
    let states: Vec<_> = (0..100).map(|_| random_state(&model, &mut rng)).collect();
    let mut qdd = vec![0.0; model.n_leg()];
    let before = allocations();
    for (q, qd, pelvis_qdd, tau, load) in &states {
        model
            .forward_dynamics_by_mass_matrix(
                &mut ws, &mut fws, q, qd, pelvis_qdd, tau, load, &mut qdd,
            )
            .unwrap();
    }
    let n = allocations() - before;
    assert_eq!(
        n, 0,
        "forward_dynamics_by_mass_matrix allocated {n} times in 100 calls"
    );
    let mut aws = ForwardWorkspace::new(&model);
    let before = allocations();
    for (q, qd, pelvis_qdd, tau, load) in &states {
        model
            .forward_dynamics(&mut ws, &mut aws, q, qd, pelvis_qdd, tau, load, &mut qdd)
            .unwrap();
    }
    let n = allocations() - before;
    assert_eq!(n, 0, "forward_dynamics allocated {n} times in 100 calls");
}

#[test]
fn accelerations_match_opensim() {
    let Some(t) = common::opensim_csv(
        "opensim.forward",
        "gait2392_thelen2003muscle.osim",
        &["40", "5"],
    ) else {
        return;
    };
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let mut ws = Workspace::new(&model);
    let mut fws = ForwardWorkspace::new(&model);
    let mut mws = MassMatrixWorkspace::new(&model);
    let mut qdd_mm = vec![0.0; model.n_leg()];
    let mut worst_mm = 0.0f64;
    let nl = model.n_leg();
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    let (mut worst_norm, mut worst_comp) = (0.0f64, 0.0f64);
    let mut qdd = vec![0.0; nl];
    for r in 0..t.rows.len() {
        let q: Vec<f64> = names.iter().map(|c| t.f(r, &format!("q_{c}"))).collect();
        let qd: Vec<f64> = names.iter().map(|c| t.f(r, &format!("u_{c}"))).collect();
        let pelvis_qdd: Vec<f64> = names[..PELVIS_DOF]
            .iter()
            .map(|c| t.f(r, &format!("udot_{c}")))
            .collect();
        let tau: Vec<f64> = names[PELVIS_DOF..]
            .iter()
            .map(|c| t.f(r, &format!("tau_{c}")))
            .collect();
        let v = |p: &str| [0, 1, 2].map(|i| t.f(r, &format!("{p}_{}", ["x", "y", "z"][i])));
        let load = ExternalLoad {
            force: v("force"),
            point: v("point"),
            torque: v("torque"),
        };
        model
            .forward_dynamics(
                &mut ws,
                &mut fws,
                &q,
                &qd,
                &pelvis_qdd,
                &tau,
                &load,
                &mut qdd,
            )
            .unwrap();
        let theirs: Vec<f64> = names[PELVIS_DOF..]
            .iter()
            .map(|c| t.f(r, &format!("udot_{c}")))
            .collect();
        model
            .forward_dynamics_by_mass_matrix(
                &mut ws,
                &mut mws,
                &q,
                &qd,
                &pelvis_qdd,
                &tau,
                &load,
                &mut qdd_mm,
            )
            .unwrap();
        let scale = theirs.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        for k in 0..nl {
            worst_mm = worst_mm.max((qdd_mm[k] - theirs[k]).abs() / scale);
            let d = (qdd[k] - theirs[k]).abs();
            worst_norm = worst_norm.max(d / scale);
            worst_comp = worst_comp.max(d / theirs[k].abs().max(1.0));
        }
    }
    eprintln!(
        "{} random states against OpenSim 4.6: leg qdd worst error {worst_norm:.2e} of the \
         sample's largest acceleration, {worst_comp:.2e} of each (at least 1 rad/s^2); by the \
         mass matrix {worst_mm:.2e} of the largest",
        t.rows.len()
    );
    assert!(worst_norm < 1e-10 && worst_comp < 1e-10 && worst_mm < 1e-10);
}

/// What one forward-dynamics call costs and where: kinematics, the bias (inverse dynamics),
/// the mass matrix and its Cholesky solve (median ns over random states, release build).
#[test]
fn forward_dynamics_cost() {
    use myofmu::model::mass_matrix::{cholesky, cholesky_solve};
    use std::hint::black_box;
    use std::time::Instant;
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let mut ws = Workspace::new(&model);
    let mut fws = MassMatrixWorkspace::new(&model);
    let mut rng = Rng(5);
    let states: Vec<_> = (0..200).map(|_| random_state(&model, &mut rng)).collect();
    let nl = model.n_leg();
    let zero = vec![0.0; model.n_coordinates()];
    let mut qdd = vec![0.0; nl];
    let mut mass = [0.0; MAX_LEG * MAX_LEG];
    let median = |f: &mut dyn FnMut(usize)| {
        let mut t: Vec<f64> = (0..15)
            .map(|_| {
                let t0 = Instant::now();
                for i in 0..states.len() {
                    f(i);
                }
                t0.elapsed().as_nanos() as f64 / states.len() as f64
            })
            .collect();
        t.sort_by(|a, b| a.partial_cmp(b).unwrap());
        t[t.len() / 2]
    };
    let full = median(&mut |i| {
        let (q, qd, p, tau, load) = &states[i];
        let r =
            model.forward_dynamics_by_mass_matrix(&mut ws, &mut fws, q, qd, p, tau, load, &mut qdd);
        black_box((r.is_ok(), &qdd));
    });
    let mut aws = ForwardWorkspace::new(&model);
    let aba = median(&mut |i| {
        let (q, qd, p, tau, load) = &states[i];
        let r = model.forward_dynamics(&mut ws, &mut aws, q, qd, p, tau, load, &mut qdd);
        black_box((r.is_ok(), &qdd));
    });
    let kin = median(&mut |i| {
        model.kinematics(&mut ws, &states[i].0, &states[i].1, &zero);
        black_box(&ws.bodies);
    });
    let id = median(&mut |i| {
        model.inverse_dynamics(&mut ws, &states[i].4);
        black_box(&ws.tau);
    });
    let mm = median(&mut |_| {
        mass_matrix(&model, &ws, &mut mass);
        black_box(&mass);
    });
    let ch = median(&mut |_| {
        let mut m = mass;
        let ok = cholesky(&mut m, nl);
        let mut x = [1.0; MAX_LEG];
        cholesky_solve(&m, nl, &mut x[..nl]);
        black_box((ok, x));
    });
    eprintln!(
        "forward dynamics, {nl} leg coordinates: {full:.0} ns a call (kinematics {kin:.0}, \
         bias by inverse dynamics {id:.0}, mass matrix {mm:.0}, Cholesky and solve {ch:.0}); \
         articulated-body algorithm {aba:.0} ns a call"
    );
}
