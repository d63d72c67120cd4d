//! The seat under the thigh (issue 12 part 2): it carries the resting thigh instead of the hip
//! flexors, the forces balance the inverse dynamics, an independent Clarabel solve of the
//! same problem agrees, and the seat force enters the joint reactions and the capacity LPs.
use myofmu::analysis::{Extras, SoSettings, StaticOptimization, Support};
use myofmu::leg::{Inputs, Leg, Outputs, Params, Seat};
use myofmu::model::kinematics::point_jacobian;
use myofmu::model::{ExternalLoad, Model, Workspace, MAX_LEG};
use myofmu::solver::reference::{reference_settings, solve_qp_reference};
use nalgebra::Vector3;

const HIP_FLEXORS: [&str; 5] = ["iliacus_r", "psoas_r", "rect_fem_r", "sar_r", "tfl_r"];

fn model() -> Model {
    Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap()
}

/// A driver on the seat, leg at rest: pelvis tilted back, thigh near horizontal, knee bent.
fn seated(leg: &Leg) -> Inputs {
    crate::posed(
        leg,
        &[
            ("pelvis_tilt", -0.2),
            ("pelvis_ty", 0.6),
            ("hip_flexion_r", 1.6),
            ("knee_angle_r", -1.4),
            ("ankle_angle_r", 0.1),
        ],
    )
}

fn run(seat: f64) -> (Leg, Params, Outputs) {
    let mut leg = Leg::new(model()).unwrap();
    let mut params = leg.params();
    params.seat = Seat {
        max_force: seat,
        ..Seat::default()
    };
    leg.configure(&params);
    let inputs = seated(&leg);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    leg.evaluate(0.0, &inputs, &params, &mut mem, &mut out)
        .unwrap();
    (leg, params, out)
}

fn force_of(leg: &Leg, out: &Outputs, names: &[&str]) -> f64 {
    let m = leg.model();
    names
        .iter()
        .map(|n| out.force[m.muscles.iter().position(|x| x.name == *n).unwrap()])
        .sum()
}

#[test]
fn the_seat_not_the_hip_flexors_carries_the_resting_thigh() {
    let (leg, params, without) = run(0.0);
    let (_, _, with) = run(1000.0);
    let flexors = (
        force_of(&leg, &without, &HIP_FLEXORS),
        force_of(&leg, &with, &HIP_FLEXORS),
    );
    let hip = 0; // hip_flexion_r among the leg coordinates
    eprintln!(
        "seated at rest: hip flexors {:.1} N without the seat, {:.1} N with it; seat {:.1} N; hip flexion torque {:.2} N m, reserve {:.3} -> {:.3} N m",
        flexors.0, flexors.1, with.seat_force, with.tau[hip], without.reserve[hip], with.reserve[hip]
    );
    assert_eq!(without.seat_force, 0.0);
    assert!(
        without.tau[hip] > 10.0,
        "the thigh's weight needs hip flexion torque"
    );
    assert!(
        flexors.0 > 100.0,
        "without a seat the hip flexors hold the leg up"
    );
    assert!(with.seat_force > 50.0, "{}", with.seat_force);
    assert!(flexors.1 < 0.1 * flexors.0, "{flexors:?}");
    assert!(with.feasible);
    assert!(with
        .reserve
        .iter()
        .all(|r| r.abs() < params.so.reserve_tolerance));
    // The force pushes along the normal (up), never pulls.
    let v = with.seat_force_vector;
    assert!(v[0].abs() < 1e-12 && v[2].abs() < 1e-12 && (v[1] - with.seat_force).abs() < 1e-9);
    // The hip joint carries less: the hip flexors no longer press the femur into the
    // acetabulum to hold the leg up.
    let norm = |o: &Outputs| {
        Vector3::new(
            o.reaction_force[0],
            o.reaction_force[1],
            o.reaction_force[2],
        )
        .norm()
    };
    eprintln!(
        "hip reaction on the femur: {:.1} N -> {:.1} N",
        norm(&without),
        norm(&with)
    );
    assert!(norm(&with) < 0.7 * norm(&without));
}

/// The same step solved by the kernel and by Clarabel (an independent interior-point QP on
/// the problem the kernel was given): forces and seat agree, and both balance the torques.
#[test]
fn an_independent_clarabel_solve_agrees() {
    let m = model();
    let mut ws = Workspace::new(&m);
    let leg = Leg::new(model()).unwrap();
    let i = seated(&leg);
    m.evaluate(&mut ws, &i.q, &i.qd, &i.qdd, &ExternalLoad::default());
    let mut so = StaticOptimization::new(&m);
    // The seat column: the femur point's partial velocities along the normal (up).
    let femur = m.body_index("femur_r").unwrap();
    let b = &ws.bodies[femur];
    let p = b.pos + b.rot * Vector3::from(Seat::default().point);
    let mut jv = [Vector3::zeros(); MAX_LEG];
    let mut jw = jv;
    point_jacobian(&m, &ws, femur, &p, &mut jv, &mut jw);
    let column: Vec<f64> = jv[..m.n_leg()].iter().map(|v| v.y).collect();
    let extras = Extras {
        support: Some(Support {
            column: &column,
            max: 1000.0,
        }),
        ..Default::default()
    };
    let settings = SoSettings::default();
    let ones = vec![1.0; m.muscles.len()];
    assert!(so
        .solve_with(&m, &ws, &settings, None, &ones, &extras)
        .is_solved());
    let (prob, w) = so.last_problem(&m);
    let r = solve_qp_reference(&prob, w, reference_settings());
    assert!(r.status.is_solved(), "{:?}", r.status);
    let x = so.last_x();
    let n = x.len();
    let seat_k = x[n - 1] * 1000.0;
    let seat_c = r.x[n - 1] * 1000.0;
    eprintln!("seat force: kernel {seat_k:.6} N, Clarabel {seat_c:.6} N");
    assert!(seat_k > 50.0);
    assert!(
        (seat_k - seat_c).abs() < 1e-3 * seat_k.max(1.0),
        "{seat_k} vs {seat_c}"
    );
    for (a, c) in x.iter().zip(&r.x).take(m.muscles.len()) {
        assert!((a - c).abs() < 1e-4, "activation {a} vs {c}");
    }
    // Balance: R F + reserves + G s = tau, for the kernel's solution.
    for (c, g) in column.iter().enumerate() {
        let mut sum = so.reserve[c] + g * so.support_force;
        for k in 0..m.muscles.len() {
            sum += ws.moment_arm(k, c) * so.force[k];
        }
        assert!(
            (sum - ws.tau[c]).abs() < 1e-6,
            "coordinate {c}: {sum} vs {}",
            ws.tau[c]
        );
    }
}

/// With capacity_mode 1 (the other coordinates keep the task) the LPs see the task less the
/// seat's share: the knee has more to give when the seat, not the hip flexors (two of which
/// cross the knee), holds the thigh, and never more than the free dynamometer maximum.
#[test]
fn the_seat_enters_the_capacity_lps_as_a_load_the_muscles_need_not_produce() {
    let (_, _, free) = run(1000.0);
    let mut leg = Leg::new(model()).unwrap();
    let mut params = leg.params();
    params.seat.max_force = 1000.0;
    params.capacity.mode = myofmu::capacity::CapacityMode::KeepTask;
    leg.configure(&params);
    let inputs = seated(&leg);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    leg.evaluate(0.0, &inputs, &params, &mut mem, &mut out)
        .unwrap();
    assert!(out.capacity_feasible);
    let mut no_seat = leg.outputs();
    let mut leg0 = Leg::new(model()).unwrap();
    let mut p0 = leg0.params();
    p0.capacity.mode = myofmu::capacity::CapacityMode::KeepTask;
    leg0.configure(&p0);
    let mut mem0 = leg0.memory();
    leg0.evaluate(0.0, &inputs, &p0, &mut mem0, &mut no_seat)
        .unwrap();
    eprintln!(
        "knee extension maximum under the task: {:.1} N m without the seat, {:.1} with; free {:.1}",
        -no_seat.tau_min[3], -out.tau_min[3], -free.tau_min[3]
    );
    // The capacity differs with the seat (the hip flexors it frees), and never exceeds the
    // free dynamometer maximum.
    assert!(out
        .tau_max
        .iter()
        .zip(&no_seat.tau_max)
        .any(|(a, b)| (a - b).abs() > 1e-6));
    for (a, f) in out.tau_max.iter().zip(&free.tau_max) {
        assert!(*a <= f + 1e-6);
    }
}
