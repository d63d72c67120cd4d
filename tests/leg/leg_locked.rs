//! Coordinates the model locks, as OpenSim treats them (issue 28, point 1): held at their
//! default value, still, whatever the inputs say (one report per transition); no torque
//! balance of their own in the static optimisation (the solution is the one of the problem
//! with their rows left out, solved by Clarabel); no capacity (0), the free coordinates'
//! LPs on the free rows only (Clarabel's LP on those rows agrees). OpenSim's own tools on a
//! locked model: tests/python/test_locked_coordinates.py.
use myofmu::capacity::CapacityMode;
use myofmu::leg::{Derivatives, Inputs, Leg, MotionInput, StepError};
use myofmu::model::Model;
use myofmu::solver::lp::maximise_linear;
use myofmu::solver::reference::{reference_settings, solve_scaled_reference};
use myofmu::solver::Problem;

const LOCKED: [&str; 2] = ["subtalar_angle_r", "mtp_angle_r"];

fn locked_leg(names: &[&str]) -> Leg {
    let mut model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    for n in names {
        let i = model.coordinate_index(n).unwrap();
        model.coordinates[i].locked = true;
        // A lock away from zero, so that holding it shows.
        model.coordinates[i].default_value = 0.05;
    }
    Leg::new(model).unwrap()
}

/// A moving posture at step k, every leg coordinate away from its default.
fn moving(leg: &Leg, k: usize) -> Inputs {
    let mut i = super::posed(
        leg,
        &[
            ("hip_flexion_r", 0.4),
            ("knee_angle_r", -0.6),
            ("ankle_angle_r", 0.1),
            ("subtalar_angle_r", 0.2),
            ("mtp_angle_r", 0.15),
        ],
    );
    for c in 6..i.q.len() {
        i.q[c] += 0.05 * ((k + c) as f64 * 0.3).sin();
        i.qd[c] = 0.8 * ((k + 2 * c) as f64 * 0.2).cos();
        i.qdd[c] = 4.0 * ((k + c) as f64 * 0.17).sin();
    }
    i.load.force = [30.0, 250.0, -10.0];
    i.load.point = [0.15, -0.85, 0.1];
    i
}

#[test]
fn locked_coordinates_are_held_still_and_said_once_per_transition() {
    let mut leg = locked_leg(&LOCKED);
    let mut params = leg.params();
    leg.configure(&params);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    let m = leg.model().clone();
    let (s, t) = (
        m.coordinate_index("subtalar_angle_r").unwrap(),
        m.coordinate_index("mtp_angle_r").unwrap(),
    );
    let bits = (1u64 << s) | (1 << t);
    let mut reported = vec![];
    for k in 0..30 {
        let mut inputs = moving(&leg, k);
        // Steps 10-19: the inputs agree with the locks (value, speed, acceleration).
        if (10..20).contains(&k) {
            for c in [s, t] {
                (inputs.q[c], inputs.qd[c], inputs.qdd[c]) = (0.05, 0.0, 0.0);
            }
        }
        let time = k as f64 * 1e-3;
        let report = leg
            .evaluate(time, &inputs, &params, &mut mem, &mut out)
            .unwrap();
        reported.push(report.locked_overridden);
        for c in [s, t] {
            let l = c - 6;
            assert_eq!(
                (out.leg_q[l], out.leg_qd[l], out.leg_qdd[l]),
                (0.05, 0.0, 0.0)
            );
        }
        let agree = (10..20).contains(&k);
        assert_eq!(
            out.locked_overridden,
            if agree { 0 } else { bits },
            "step {k}"
        );
        assert!(crate::support::common::outputs_finite(&out));
        leg.commit(time, 1e-3, &inputs, &params, &out, &mut mem)
            .unwrap();
    }
    // Said when the inputs start to disagree: at the first step and again at step 20.
    let said: Vec<usize> = (0..30).filter(|&k| reported[k] != 0).collect();
    assert_eq!(said, [0, 20]);
    assert_eq!(reported[0], bits);
    let mut text = String::new();
    leg.describe(
        &myofmu::leg::Report {
            locked_overridden: bits,
            ..Default::default()
        },
        0.0,
        &params,
        &out,
        |_, f| f.write_str("an output"),
        |m| text.push_str(&m.to_string()),
    );
    assert!(
        text.contains("subtalar_angle_r")
            && text.contains("mtp_angle_r")
            && text.contains("0.05 rad"),
        "{text}"
    );

    // Speeds estimated from q: only q is an input, and the estimate of a held q is zero.
    params.derivatives = Derivatives::Estimated;
    let mut leg = locked_leg(&LOCKED);
    leg.configure(&params);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    for k in 0..5 {
        let mut inputs = moving(&leg, k);
        for c in [s, t] {
            inputs.q[c] = 0.05;
        }
        let time = k as f64 * 1e-3;
        let report = leg
            .evaluate(time, &inputs, &params, &mut mem, &mut out)
            .unwrap();
        assert_eq!(report.locked_overridden, 0);
        assert_eq!((out.leg_qd[s - 6], out.leg_qdd[t - 6]), (0.0, 0.0));
        leg.commit(time, 1e-3, &inputs, &params, &out, &mut mem)
            .unwrap();
    }
}

#[test]
fn static_optimisation_is_the_problem_without_the_locked_rows() {
    for criterion in [1, 2, 3, 5, 6] {
        let mut leg = locked_leg(&LOCKED);
        let mut params = leg.params();
        params.so.criterion = criterion.try_into().unwrap();
        leg.configure(&params);
        let (mut mem, mut out) = (leg.memory(), leg.outputs());
        let locked: Vec<usize> = LOCKED
            .iter()
            .map(|n| leg.model().coordinate_index(n).unwrap() - 6)
            .collect();
        for k in 0..3 {
            let inputs = moving(&leg, k);
            let time = k as f64 * 1e-3;
            leg.evaluate(time, &inputs, &params, &mut mem, &mut out)
                .unwrap();
            leg.commit(time, 1e-3, &inputs, &params, &out, &mut mem)
                .unwrap();
        }
        let nl = leg.model().n_leg();
        let nm = leg.model().muscles.len();
        // The torque balance of the free coordinates holds; the locked ones have none (the
        // muscles' moment there is whatever it is) and no reserve.
        for c in 0..nl {
            let moment: f64 = (0..nm)
                .map(|i| out.moment_arm[i * nl + c] * out.force[i])
                .sum();
            if locked.contains(&c) {
                assert_eq!(out.reserve[c], 0.0);
                assert!(
                    (moment - out.tau[c]).abs() > 1e-3,
                    "criterion {criterion}: {c}"
                );
            } else {
                let e = moment + out.reserve[c] - out.tau[c];
                assert!(
                    e.abs() < 1e-6 * (1.0 + out.tau[c].abs()),
                    "criterion {criterion}: {c}: {e}"
                );
            }
        }
        // Clarabel on the same problem with the locked rows left out.
        let so = leg.static_optimization();
        let (p, w) = so.last_problem(leg.model());
        let free: Vec<usize> = (0..nl).filter(|c| !locked.contains(c)).collect();
        let a: Vec<f64> = (0..p.n)
            .flat_map(|j| free.iter().map(move |&c| p.a[j * p.m + c]))
            .collect();
        let b: Vec<f64> = free.iter().map(|&c| p.b[c]).collect();
        let reduced = Problem::new(free.len(), p.n, &a, &b, p.lower, p.upper);
        let power = if criterion >= 5 {
            params.so.activation_exponent
        } else {
            2.0
        };
        let r = solve_scaled_reference(&reduced, w, power);
        assert!(
            r.status.is_solved(),
            "criterion {criterion}: {:?}",
            r.clarabel_status
        );
        let x = so.last_x();
        let cost = |x: &[f64]| -> f64 { (0..p.n).map(|j| w[j] * x[j].abs().powf(power)).sum() };
        let resid = |x: &[f64]| -> f64 {
            (0..reduced.m)
                .map(|r| ((0..p.n).map(|j| a[j * reduced.m + r] * x[j]).sum::<f64>() - b[r]).abs())
                .fold(0.0, f64::max)
        };
        // Feasible for the reduced rows, and no costlier than Clarabel's optimum (the problem
        // is strictly convex: one minimiser), and near it variable by variable.
        assert!(
            resid(x) < 1e-8,
            "criterion {criterion}: residual {}",
            resid(x)
        );
        assert!(
            cost(x) <= cost(&r.x) * (1.0 + 1e-7),
            "criterion {criterion}: {} against Clarabel's {}",
            cost(x),
            cost(&r.x)
        );
        for (j, (mine, theirs)) in x.iter().zip(&r.x).take(nm).enumerate() {
            let tol = 1e-3 * (1.0 + p.upper[j].abs());
            assert!(
                (mine - theirs).abs() < tol,
                "criterion {criterion}: muscle {j}: {mine} vs {theirs}"
            );
        }
    }
}

#[test]
fn a_locked_coordinate_has_no_capacity_and_the_others_keep_the_free_rows() {
    let mut leg = locked_leg(&LOCKED);
    let mut params = leg.params();
    params.capacity.mode = CapacityMode::KeepTask;
    leg.configure(&params);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    let inputs = moving(&leg, 0);
    leg.evaluate(0.0, &inputs, &params, &mut mem, &mut out)
        .unwrap();
    assert!(out.capacity_feasible);
    let nl = leg.model().n_leg();
    let nm = leg.model().muscles.len();
    let locked: Vec<usize> = LOCKED
        .iter()
        .map(|n| leg.model().coordinate_index(n).unwrap() - 6)
        .collect();
    for &c in &locked {
        assert_eq!(
            (
                out.tau_max[c],
                out.tau_min[c],
                out.qdd_max[c],
                out.qdd_min[c]
            ),
            (0.0, 0.0, 0.0, 0.0)
        );
    }
    // The torque LPs of the free coordinates: the others at their inverse-dynamics torques,
    // the free ones only (a locked coordinate's moment is its lock's).
    let cws = leg.capacity_workspace();
    let free: Vec<usize> = (0..nl).filter(|c| !locked.contains(c)).collect();
    for &c in &free {
        let rows: Vec<usize> = free.iter().copied().filter(|&k| k != c).collect();
        let r = &out.moment_arm;
        let a: Vec<f64> = (0..nm)
            .flat_map(|i| rows.iter().map(move |&k| r[i * nl + k]))
            .collect();
        let b: Vec<f64> = rows.iter().map(|&k| out.tau[k]).collect();
        let p = Problem::new(rows.len(), nm, &a, &b, &cws.f_min, &cws.f_max);
        for (sign, got) in [(1.0, out.tau_max[c]), (-1.0, out.tau_min[c])] {
            let obj: Vec<f64> = (0..nm).map(|i| sign * out.moment_arm[i * nl + c]).collect();
            let r = maximise_linear(&obj, &p, reference_settings());
            assert!(r.status.is_solved(), "{c}");
            let want = sign * r.objective;
            assert!(
                (got - want).abs() < 1e-6 * (1.0 + want.abs()),
                "{c}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn foot_contact_refuses_a_locked_coordinate_it_solves_for() {
    let mut leg = locked_leg(&["ankle_angle_r"]);
    let mut params = leg.params();
    params.motion_input = MotionInput::FootContact;
    leg.configure(&params);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    let inputs = leg.inputs();
    match leg.evaluate(0.0, &inputs, &params, &mut mem, &mut out) {
        Err(StepError::FootContact { reason, .. }) => {
            assert!(reason.contains("locks ankle_angle_r"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}
