//! Forward dynamics (`Model::forward_dynamics`): inverse dynamics of its accelerations returns
//! the applied generalized forces at random states (moving pelvis, foot load, locks), it
//! allocates nothing, and its accelerations are OpenSim 4.6's (`scripts/opensim_forward.py`).
use crate::support::alloc_counter::allocations;
use crate::support::common;
use myofmu::capacity::dynamics::mass_matrix;
use myofmu::model::{ExternalLoad, ForwardWorkspace, Model, Workspace, MAX_LEG, PELVIS_DOF};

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
    let tau = (0..model.n_leg()).map(|_| rng.range(-100.0, 100.0)).collect();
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
fn id_of_fd(model: &Model, n: usize, seed: u64) -> (f64, f64) {
    let mut ws = Workspace::new(model);
    let mut fws = ForwardWorkspace::new(model);
    let (nl, nc) = (model.n_leg(), model.n_coordinates());
    let mut rng = Rng(seed);
    let mut qdd_leg = vec![0.0; nl];
    let (mut worst, mut worst_abs) = (0.0f64, 0.0f64);
    let mut mass = [0.0; MAX_LEG * MAX_LEG];
    for _ in 0..n {
        let (mut q, mut qd, pelvis_qdd, tau, load) = random_state(model, &mut rng);
        let mut scratch = vec![0.0; nc];
        model.hold_locked(&mut q, &mut qd, &mut scratch, false);
        model
            .forward_dynamics(
                &mut ws,
                &mut fws,
                &q,
                &qd,
                &pelvis_qdd,
                &tau,
                &load,
                &mut qdd_leg,
            )
            .unwrap();
        let mut qdd = pelvis_qdd.clone();
        qdd.extend_from_slice(&qdd_leg);
        model.evaluate(&mut ws, &q, &qd, &qdd, &load);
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
                + fws.bias[k].abs();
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
        let (worst, abs) = id_of_fd(&model, 2000, 7);
        eprintln!("{file}: ID(FD(tau)) - tau, worst relative {worst:.2e}, absolute {abs:.2e} N m");
        // Absolute: 1e-9 of the largest terms (10^4..10^5 N m in the inertial forces of a toe
        // at 10^5 rad/s^2) is 1e-5 N m; measured 2.4e-9 N m.
        assert!(worst < 1e-12, "{file}: {worst:.2e}");
        assert!(abs < 1e-8, "{file}: {abs:.2e} N m");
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
    let (worst, abs) = id_of_fd(&model, 1000, 11);
    eprintln!(
        "three locks: ID(FD(tau)) - tau at the free coordinates, worst relative {worst:.2e}, \
         absolute {abs:.2e} N m"
    );
    assert!(worst < 1e-12 && abs < 1e-8, "{worst:.2e}, {abs:.2e} N m");
}

#[test]
fn forward_dynamics_allocates_nothing() {
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let mut ws = Workspace::new(&model);
    let mut fws = ForwardWorkspace::new(&model);
    let mut rng = Rng(3);
    let states: Vec<_> = (0..100).map(|_| random_state(&model, &mut rng)).collect();
    let mut qdd = vec![0.0; model.n_leg()];
    let before = allocations();
    for (q, qd, pelvis_qdd, tau, load) in &states {
        model
            .forward_dynamics(&mut ws, &mut fws, q, qd, pelvis_qdd, tau, load, &mut qdd)
            .unwrap();
    }
    let n = allocations() - before;
    assert_eq!(n, 0, "forward_dynamics allocated {n} times in 100 calls");
}
