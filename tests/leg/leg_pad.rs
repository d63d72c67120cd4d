//! The foot force chosen by the leg (issue 13 part 1): pressing a pad with a given normal
//! force, the tangential part chosen with the muscles. Every criterion solves; the force meets
//! the normal force and the Coulomb cone; the torques balance; an independent Clarabel
//! solve of the same problem gives the same direction (tests/leg/leg_cone.rs has the
//! second-order cone programs written out).
use myofmu::analysis::Criterion;
use myofmu::leg::{pad_direction, FootLoad, Inputs, Leg, Outputs, Params};
use myofmu::model::Model;
use myofmu::solver::reference::{reference_settings, solve_power_reference};
use nalgebra::Vector3;

/// The clutch pedal's travel direction (15 deg below the horizontal, forward).
pub(crate) fn pedal_normal() -> [f64; 3] {
    let a = (-15.0f64).to_radians();
    [a.cos(), a.sin(), 0.0]
}

pub(crate) fn leg() -> Leg {
    Leg::new(Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap()).unwrap()
}

/// A seated driver with the foot on the pedal, halfway down.
pub(crate) fn pressing(leg: &Leg, normal_force: f64, friction: f64) -> Inputs {
    let mut i = crate::posed(
        leg,
        &[
            ("pelvis_tilt", -0.2),
            ("pelvis_ty", 0.4),
            ("hip_flexion_r", 1.9),
            ("knee_angle_r", -1.0),
            ("ankle_angle_r", -0.1),
        ],
    );
    i.pad.normal = pedal_normal();
    i.pad.normal_force = normal_force;
    i.pad.friction = friction;
    i
}

fn run(leg: &mut Leg, criterion: Criterion, inputs: &Inputs) -> (Params, Outputs) {
    let mut params = leg.params();
    params.foot_load = FootLoad::Chosen;
    params.so.criterion = criterion;
    params.foot_point = [0.16, -0.02, 0.0];
    leg.configure(&params);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    leg.evaluate(0.0, inputs, &params, &mut mem, &mut out)
        .unwrap();
    (params, out)
}

#[test]
fn every_criterion_presses_with_the_normal_force_inside_the_cone_and_balances() {
    let mut l = leg();
    let inputs = pressing(&l, 150.0, 0.6);
    let n = Vector3::from(pedal_normal());
    for c in 1..=6 {
        let crit = Criterion::try_from(c).unwrap();
        let (_, out) = run(&mut l, crit, &inputs);
        let f = Vector3::from(out.foot_force);
        assert!(
            (f.dot(&n) - 150.0).abs() < 1e-9,
            "criterion {c}: normal {}",
            f.dot(&n)
        );
        let t = f - f.dot(&n) * n;
        let [us, ul] = l.static_optimization().pad_tangential;
        assert!(
            us.hypot(ul) <= 0.6 * (1.0 + 1e-9),
            "criterion {c}: {us} {ul}"
        );
        assert!(t.norm() <= 0.6 * 150.0 * (1.0 + 1e-9));
        // R f + reserves = tau, tau the inverse dynamics with the chosen force on the pad.
        let m = l.model();
        let nl = m.n_leg();
        for k in 0..nl {
            let sum: f64 = (0..m.muscles.len())
                .map(|i| out.moment_arm[i * nl + k] * out.force[i])
                .sum::<f64>()
                + out.reserve[k];
            assert!(
                (sum - out.tau[k]).abs() < 1e-6,
                "criterion {c} coordinate {k}: {sum} vs {}",
                out.tau[k]
            );
        }
        let angle = out.foot_force_angle.to_degrees();
        let lateral = out.foot_force_lateral.to_degrees();
        eprintln!(
            "criterion {c}: foot force ({:.1}, {:.1}, {:.1}) N, {angle:.2} deg from the normal in the sagittal plane, {lateral:.2} deg lateral; feasible {}",
            f[0], f[1], f[2], out.feasible
        );
        assert!(out.foot_force_angle.is_finite() && out.foot_force_lateral.is_finite());
    }
    // Without friction the force is the normal force.
    let frictionless = pressing(&l, 150.0, 0.0);
    let (_, out) = run(&mut l, Criterion::SumRelForce2, &frictionless);
    let f = Vector3::from(out.foot_force);
    assert!((f - 150.0 * n).norm() < 1e-9);
    assert!(out.foot_force_angle.abs() < 1e-12 && out.foot_force_lateral.abs() < 1e-12);
}

/// The kernel's direction against Clarabel's on the same problem (criteria 2 and 5, and the
/// power cost p = 3), within 0.1 degree (they agree far closer).
#[test]
fn an_independent_clarabel_solve_gives_the_same_direction() {
    let mut l = leg();
    let inputs = pressing(&l, 150.0, 0.6);
    let n = Vector3::from(pedal_normal());
    for (crit, p) in [
        (Criterion::SumRelForce2, 2.0),
        (Criterion::SumActivationP, 2.0),
        (Criterion::SumActivationP, 3.0),
    ] {
        let mut params = l.params();
        params.foot_load = FootLoad::Chosen;
        params.so.criterion = crit;
        params.so.activation_exponent = p;
        params.foot_point = [0.16, -0.02, 0.0];
        l.configure(&params);
        let (mut mem, mut out) = (l.memory(), l.outputs());
        l.evaluate(0.0, &inputs, &params, &mut mem, &mut out)
            .unwrap();
        let so = l.static_optimization();
        let (prob, w) = so.last_problem(l.model());
        let wmax = w.iter().cloned().fold(0.0, f64::max);
        let w: Vec<f64> = w.iter().map(|v| v / wmax).collect();
        let r = solve_power_reference(&prob, &w, p, reference_settings());
        assert!(r.status.is_solved(), "{:?}", r.status);
        // The pad's two tangential fractions are the last variables.
        let k = prob.n - 2;
        let (x, y) = (&so.last_x()[k..], &r.x[k..]);
        let (a, b) = ((x[0], x[1]), (y[0], y[1]));
        // Directions n + u_s s + u_l l (s, l unit, normal to n and each other): the angle
        // between the two, to first order.
        let angle = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
            / (1.0 + a.0 * a.0 + a.1 * a.1).sqrt();
        eprintln!(
            "criterion {} p {p}: tangential fractions kernel ({:.6}, {:.6}), Clarabel ({:.6}, {:.6}); {:.2e} deg apart",
            crit as i32, a.0, a.1, b.0, b.1, angle.to_degrees()
        );
        assert!(angle.to_degrees() < 0.1);
        // The pad's price only makes the problem strictly convex: with it 10^4 times lower
        // the direction moves by far less than 0.1 degree.
        let mut w2 = w.clone();
        w2[k] *= 1e-4;
        w2[k + 1] *= 1e-4;
        let r2 = solve_power_reference(&prob, &w2, p, reference_settings());
        assert!(r2.status.is_solved());
        let c = (r2.x[k], r2.x[k + 1]);
        let moved = ((a.0 - c.0).powi(2) + (a.1 - c.1).powi(2)).sqrt()
            / (1.0 + a.0 * a.0 + a.1 * a.1).sqrt();
        eprintln!(
            "  with the pad's price 1e-4 of PAD_PRICE: {:.2e} deg away",
            moved.to_degrees()
        );
        assert!(moved.to_degrees() < 0.1);
        // The outputs say the direction of the force the kernel chose.
        let z = Vector3::z();
        let (sag, lat) = pad_direction(&Vector3::from(out.foot_force), &n, &z);
        assert!(
            (sag - out.foot_force_angle).abs() < 1e-12
                && (lat - out.foot_force_lateral).abs() < 1e-12
        );
    }
}

/// The largest normal force (issue 13 part 2) is what the static optimisation can meet: 95%
/// of it is pressed with the muscles alone, 105% needs reserves (feasible false) and every
/// output stays finite (tests/leg/leg_cone.rs checks it against Clarabel's cone program).
#[test]
fn the_largest_normal_force_is_what_the_muscles_can_press() {
    let mut l = leg();
    let probe = pressing(&l, 10.0, 0.6);
    let (_, out) = run(&mut l, Criterion::SumActivationP, &probe);
    let max = out.pad_max_force;
    assert!(max > 100.0 && max < 1e4, "{max}");
    assert!((out.pad_demand - 10.0 / max).abs() < 1e-12);

    for (frac, feasible) in [(0.95, true), (1.05, false)] {
        let inputs = pressing(&l, frac * max, 0.6);
        let (params, out) = run(&mut l, Criterion::SumActivationP, &inputs);
        let worst = out.reserve.iter().fold(0.0f64, |a, r| a.max(r.abs()));
        eprintln!(
            "pressing {:.0}% of it: largest reserve {worst:.3} N m, feasible {}",
            100.0 * frac,
            out.feasible
        );
        assert_eq!(out.feasible, feasible, "{frac}");
        assert_eq!(worst < params.so.reserve_tolerance, feasible);
        assert!((out.pad_demand - frac).abs() < 1e-3);
        assert!(crate::support::common::outputs_finite(&out));
    }
}

/// The sagittal force polygon (issue 13 part 3): each of its 36 values is the foot-force
/// maximum along its direction (what `foot.max_force` gives for that `task.foot_direction`),
/// the directions turn in the pelvis' sagittal plane, and it reads zero when off.
#[test]
fn the_polygon_is_the_foot_force_maximum_along_each_direction() {
    use myofmu::capacity::{polygon_direction, POLYGON_DIRECTIONS};
    let mut l = leg();
    // Seated with the foot forward (the hip flexors can hold the leg here; at 1.9 rad of hip
    // flexion they cannot, and the directions whose line misses the feasible forces have no
    // solution, reported as 0 with capacity.feasible false as for foot.max_force).
    let mut inputs = pressing(&l, 0.0, 0.6);
    let m = l.model();
    inputs.q[m.coordinate_index("hip_flexion_r").unwrap()] = 1.4;
    inputs.q[m.coordinate_index("knee_angle_r").unwrap()] = -1.2;
    let mut params = l.params();
    params.foot_point = [0.16, -0.02, 0.0];
    params.capacity.polygon = true;
    l.configure(&params);
    let (mut mem, mut out) = (l.memory(), l.outputs());
    l.evaluate(0.0, &inputs, &params, &mut mem, &mut out)
        .unwrap();
    let polygon = out.polygon.clone();
    // In this posture the leg holds itself up (no foot force needed), so every direction has
    // a solution: the polygon surrounds the origin.
    assert!(out.capacity_feasible);
    assert!(polygon.iter().all(|v| *v > 0.0), "{polygon:?}");
    assert_eq!(polygon.len(), POLYGON_DIRECTIONS);
    // The pelvis of `pressing` is tilted about z only.
    let m = l.model();
    let tilt = inputs.q[m.coordinate_index("pelvis_tilt").unwrap()];
    let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), tilt).into_inner();
    let mut off = l.params();
    off.foot_point = params.foot_point;
    for k in [0, 9, 13, 18, 27, 31] {
        let d = polygon_direction(&rot, k);
        // Forward is horizontal, 90 deg is up: the tilt does not turn the polygon.
        let a = (k as f64 * 10.0).to_radians();
        assert!(
            (d - Vector3::new(a.cos(), a.sin(), 0.0)).norm() < 1e-12,
            "{k}"
        );
        let mut i = inputs.clone();
        i.capacity.foot_direction = d.into();
        l.configure(&off);
        let (mut mem, mut o) = (l.memory(), l.outputs());
        l.evaluate(0.0, &i, &off, &mut mem, &mut o).unwrap();
        assert!(o.polygon.iter().all(|v| *v == 0.0), "off reads zero");
        assert!(
            (o.foot_max_force - polygon[k]).abs() < 1e-6 * (1.0 + polygon[k].abs()),
            "direction {k}: {} vs {}",
            o.foot_max_force,
            polygon[k]
        );
    }
    let down = polygon[27];
    let up = polygon[9];
    eprintln!(
        "sagittal polygon at the pressing posture: forward {:.0} N, up {up:.0} N, back {:.0} N, down {down:.0} N; largest {:.0} N at {} deg",
        polygon[0],
        polygon[18],
        polygon.iter().cloned().fold(f64::MIN, f64::max),
        10 * polygon.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap().0
    );
}

/// `foot_load` 2 (minimal joint torques, the pedal-force study's Chapter 3): the chosen foot
/// force presses the normal force inside the cone, does not depend on the recruitment
/// criterion, and no foot force of the cone (a 61 x 61 grid in the disk, through the inverse dynamics of
/// `foot_load` 0 with that force given) needs smaller joint torques. Without a seat, so the
/// torques are the inverse dynamics' own.
#[test]
fn minimal_joint_torques_choose_the_foot_force_no_grid_point_beats() {
    let mut l = leg();
    let inputs = pressing(&l, 150.0, 0.6);
    let n = Vector3::from(pedal_normal());
    let mut chosen = vec![];
    for c in [2, 5, 1] {
        let mut params = l.params();
        params.foot_load = FootLoad::MinTorque;
        params.so.criterion = Criterion::try_from(c).unwrap();
        params.foot_point = [0.16, -0.02, 0.0];
        l.configure(&params);
        let (mut mem, mut out) = (l.memory(), l.outputs());
        l.evaluate(0.0, &inputs, &params, &mut mem, &mut out)
            .unwrap();
        chosen.push(out);
    }
    let f = Vector3::from(chosen[0].foot_force);
    for out in &chosen[1..] {
        assert_eq!(
            out.foot_force, chosen[0].foot_force,
            "the criterion moved the force"
        );
    }
    assert!((f.dot(&n) - 150.0).abs() < 1e-9);
    // The foot point in ground and the pad's tangents, from the model's kinematics.
    let m = l.model();
    let mut ws = myofmu::model::Workspace::new(m);
    let zeros = vec![0.0; inputs.q.len()];
    m.kinematics(&mut ws, &inputs.q, &zeros, &zeros);
    let b = &ws.bodies[m.foot_body()];
    let p = b.pos + b.rot * Vector3::new(0.16, -0.02, 0.0);
    let (sag, lat) = myofmu::capacity::pad_tangents(&n, &ws.bodies[0].rot.column(2).into_owned());
    let us = (f - 150.0 * n).dot(&sag) / 150.0;
    let ul = (f - 150.0 * n).dot(&lat) / 150.0;
    let bound = 0.6;
    assert!(us.hypot(ul) <= bound * (1.0 + 1e-12));
    // Joint torques under a given foot force: foot_load 0.
    let mut given = l.params();
    given.foot_point = [0.16, -0.02, 0.0];
    l.configure(&given);
    let mut torques = |force: Vector3<f64>| {
        let mut i = inputs.clone();
        i.load.force = (-force).into();
        i.load.point = p.into();
        i.load.torque = [0.0; 3];
        let (mut mem, mut out) = (l.memory(), l.outputs());
        l.evaluate(0.0, &i, &given, &mut mem, &mut out).unwrap();
        out.tau.iter().map(|t| t * t).sum::<f64>()
    };
    let at_chosen = torques(f);
    assert!(
        (at_chosen - chosen[0].tau.iter().map(|t| t * t).sum::<f64>()).abs() < 1e-9 * at_chosen,
        "the FMU's tau is not the inverse dynamics of its foot force"
    );
    let mut best = f64::INFINITY;
    for i in 0..=60 {
        for j in 0..=60 {
            let (a, c) = (
                bound * (i as f64 / 30.0 - 1.0),
                bound * (j as f64 / 30.0 - 1.0),
            );
            if a.hypot(c) <= bound {
                best = best.min(torques(150.0 * (n + a * sag + c * lat)));
            }
        }
    }
    eprintln!(
        "minimal joint torques: u = ({us:.5}, {ul:.5}), sum tau^2 {at_chosen:.4} N^2 m^2, best of the grid {best:.4}; angle {:.2} deg, lateral {:.2} deg",
        chosen[0].foot_force_angle.to_degrees(),
        chosen[0].foot_force_lateral.to_degrees()
    );
    assert!(at_chosen <= best * (1.0 + 1e-12), "{at_chosen} > {best}");
    // And the grid's best lies next to it: the minimum is not at a grid point by luck.
    assert!(best - at_chosen < 0.05 * at_chosen);
}

/// Pressed up to the input's limit (10^5 N) at postures over the pedal's travel and speeds:
/// every criterion solves, the reserves taking what the muscles cannot (the solver ran out
/// of iterations near 10^5 N under criteria 1, 2, 3, 5 and 6, and the step failed).
#[test]
fn every_criterion_solves_up_to_the_largest_normal_force() {
    let mut l = leg();
    let m = l.model().clone();
    let (hip, knee) = (
        m.coordinate_index("hip_flexion_r").unwrap(),
        m.coordinate_index("knee_angle_r").unwrap(),
    );
    let mut failures = Vec::new();
    for c in 1..=6 {
        let crit = Criterion::try_from(c).unwrap();
        for k in 0..8 {
            for normal in [2e4, 5e4, 9.915e4, 1e5] {
                let mut inputs = pressing(&l, normal, 0.6);
                let s = k as f64 / 7.0;
                inputs.q[hip] = 1.5 + 0.6 * s;
                inputs.q[knee] = -0.5 - 1.0 * s;
                inputs.qd[hip] = 2.0 * (s - 0.5);
                inputs.qd[knee] = -3.0 * (s - 0.5);
                let mut params = l.params();
                params.foot_load = FootLoad::Chosen;
                params.so.criterion = crit;
                l.configure(&params);
                let (mut mem, mut out) = (l.memory(), l.outputs());
                match l.evaluate(0.0, &inputs, &params, &mut mem, &mut out) {
                    Ok(_) if !out.feasible && out.force.iter().all(|f| f.is_finite()) => {}
                    Ok(_) => failures.push(format!(
                        "criterion {c}, {normal} N, posture {k}: feasible or not finite"
                    )),
                    Err(e) => {
                        failures.push(format!("criterion {c}, {normal} N, posture {k}: {e:?}"))
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The pipeline itself refuses a pad pressed along no direction (so every caller, the FMU and
/// `myofmu run` alike, hears of it), before it evaluates anything.
#[test]
fn a_zero_pad_normal_with_a_force_is_refused_by_the_pipeline() {
    let mut l = leg();
    let mut inputs = pressing(&l, 150.0, 0.6);
    inputs.pad.normal = [0.0; 3];
    let mut params = l.params();
    params.foot_load = FootLoad::Chosen;
    l.configure(&params);
    let (mut mem, mut out) = (l.memory(), l.outputs());
    let (mem0, out0) = (mem.clone(), out.clone());
    match l.evaluate(0.0, &inputs, &params, &mut mem, &mut out) {
        Err(myofmu::leg::StepError::Input { reason }) => {
            assert!(reason.contains("pad.normal"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        (mem, out),
        (mem0, out0),
        "a refusal changed the memory or the outputs"
    );
    inputs.pad.normal_force = 0.0;
    assert!(l
        .evaluate(0.0, &inputs, &params, &mut l.memory(), &mut l.outputs())
        .is_ok());
}
