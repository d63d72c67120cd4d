//! The minimal-effort press of the clutch pedal: its Jacobian against Richardson differences
//! of its own derivative; the optimum against the prescribed minimum-jerk press (the same
//! program with the travel fixed at the nodes); its excitations re-simulated forward.
use myofmu::model::Model;
use myofmu_optimize::collocation::{resimulate, Dynamics};
use myofmu_optimize::press::{self, PressLeg, PressProblem, PressSetup};

fn model() -> Model {
    Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap()
}

/// Richardson-extrapolated central difference of column `c` (of x, or of u when `control`).
fn reference_column(leg: &mut PressLeg, x: &[f64], u: &[f64], c: usize, control: bool) -> Vec<f64> {
    let n = leg.n_state();
    let mut diff = |h: f64| {
        let (mut xp, mut xm, mut up, mut um) = (x.to_vec(), x.to_vec(), u.to_vec(), u.to_vec());
        if control {
            up[c] += h;
            um[c] -= h;
        } else {
            xp[c] += h;
            xm[c] -= h;
        }
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        assert!(leg.derivative(&xp, &up, &mut fp) && leg.derivative(&xm, &um, &mut fm));
        fp.iter()
            .zip(&fm)
            .map(|(p, m)| (p - m) / (2.0 * h))
            .collect::<Vec<f64>>()
    };
    let h = 1e-4;
    let (d1, d2) = (diff(h), diff(h / 2.0));
    d1.iter()
        .zip(&d2)
        .map(|(a, b)| (4.0 * b - a) / 3.0)
        .collect()
}

fn check_jacobian(smoothing: Option<f64>) {
    let mut leg = PressLeg::new(&model(), &PressSetup::default()).unwrap();
    leg.set_activation_smoothing(smoothing);
    let (n, nu, nm) = (leg.n_state(), leg.n_control(), leg.n_muscles());
    assert!(nm > 30, "{nm} muscles act on the press");
    let mut x = vec![0.07, 0.3];
    x.extend((0..nm).map(|i| 0.03 + 0.6 * ((i * 37 % 11) as f64 / 11.0)));
    let u: Vec<f64> = (0..nu)
        .map(|i| 0.05 + 0.9 * ((i * 53 % 13) as f64 / 13.0))
        .collect();
    // Off Thelen's switch at u = a, where no difference is meaningful.
    assert!((0..nm).all(|i| (u[i] - x[2 + i]).abs() > 1e-2));
    let (mut dx, mut jx, mut ju) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * nu]);
    assert!(leg.jacobian(&x, &u, &mut dx, &mut jx, &mut ju));
    let mut f = vec![0.0; n];
    assert!(leg.derivative(&x, &u, &mut f));
    assert_eq!(f, dx, "the Jacobian's f is the derivative");
    let (pattern, cp) = (leg.state_pattern(), leg.control_pattern());
    let mut worst = 0.0f64;
    for (control, cols) in [(false, n), (true, nu)] {
        for c in 0..cols {
            let r = reference_column(&mut leg, &x, &u, c, control);
            for row in 0..n {
                let got = if control {
                    ju[row * nu + c]
                } else {
                    jx[row * n + c]
                };
                let want = r[row];
                let err = (got - want).abs() / (1.0 + want.abs());
                worst = worst.max(err);
                assert!(
                    err < 1e-5,
                    "d f{row} / d {}{c}: {got} vs {want}",
                    ["x", "u"][control as usize]
                );
                if want.abs() > 1e-9 {
                    let p = if control { &cp } else { &pattern };
                    assert!(
                        p.contains(&(row, c)),
                        "({row}, {c}) = {want} outside the pattern"
                    );
                }
            }
        }
    }
    println!("{smoothing:?}: {nm} muscles, worst relative Jacobian error {worst:.1e}");
}

#[test]
fn jacobian_matches_richardson_differences() {
    check_jacobian(None);
    check_jacobian(Some(50.0));
}

#[test]
fn the_rest_is_held_and_the_spring_pushes_back() {
    let mut leg = PressLeg::new(&model(), &PressSetup::default()).unwrap();
    let a = leg.holding_activations();
    let (sdd, mass) = leg.mechanics(0.0, 0.0, &a).unwrap();
    assert!(sdd.abs() < 1e-9, "held at rest: sdd = {sdd}");
    assert!(mass > 0.1 && mass < 20.0, "generalized mass {mass} kg");
    // A stiffer spring pushes the pedal back harder, by exactly k s / D.
    let stiff = PressSetup {
        stiffness: 1600.0,
        ..PressSetup::default()
    };
    let mut leg2 = PressLeg::new(&model(), &stiff).unwrap();
    let (s1, m1) = leg.mechanics(0.1, 0.0, &a).unwrap();
    let (s2, m2) = leg2.mechanics(0.1, 0.0, &a).unwrap();
    assert!((m1 - m2).abs() < 1e-12);
    assert!(((s1 - s2) * m1 - 1000.0 * 0.1).abs() < 1e-9, "{s1} {s2}");
}

/// The optimum on 8 nodes (one blending stage, 50) against the minimum-jerk press solved by
/// the same program with the travel fixed at the nodes: no more effort; and its excitations
/// re-simulated forward by the program's own dynamics reach the travel and rest.
#[test]
fn the_optimal_press_costs_no_more_than_the_minimum_jerk_one_and_resimulates() {
    let model = model();
    let p = PressProblem {
        nodes: 8,
        smoothing: vec![Some(50.0)],
        ..PressProblem::default()
    };
    let free = press::optimize(&model, &p).unwrap();
    // The prescribed program converges slowly (not in 1000 iterations on 8 nodes): 300, and
    // the comparison on its last iterate, feasible (an upper bound of its optimum's effort).
    let prescribed = press::optimize(
        &model,
        &PressProblem {
            prescribed: true,
            max_iterations: 300,
            ..p.clone()
        },
    )
    .unwrap();
    println!(
        "optimal {:?} effort {:.5} ({} iterations, {:.1} s); minimum jerk {:?} effort {:.5} ({} iterations, {:.1} s)",
        free.status,
        free.effort,
        free.iterations,
        free.solve_time.as_secs_f64(),
        prescribed.status,
        prescribed.effort,
        prescribed.iterations,
        prescribed.solve_time.as_secs_f64()
    );
    assert!(free.status.is_acceptable(), "{:?}", free.status);
    assert!((free.final_travel - 0.15).abs() < 1e-6 && free.final_speed.abs() < 1e-6);
    // The minimum-jerk press is one point of the free program: never cheaper (within the
    // solves' tolerance).
    assert!(
        prescribed.max_violation < 1e-5,
        "{}",
        prescribed.max_violation
    );
    assert!(
        free.effort <= prescribed.effort * (1.0 + 1e-3),
        "{} > {}",
        free.effort,
        prescribed.effort
    );
    // Its nodes on the minimum-jerk path.
    let t = &prescribed.trajectory;
    for k in 0..t.time.len() {
        let (s, _) = press::min_jerk(0.15, 1.0, t.time[k]);
        assert!((t.state_at(k)[0] - s).abs() < 1e-9);
    }
    let (mut leg, _, _) = press::press_leg(&model, &p.setup).unwrap();
    leg.set_activation_smoothing(Some(50.0));
    let x = resimulate(&mut leg, &free.trajectory, 1e-10).unwrap();
    println!("re-simulated: travel {:.5} m, speed {:+.4} m/s", x[0], x[1]);
    // Hermite-Simpson on 8 nodes (143 ms) against the leg on its spring (about 3 Hz): the
    // forward run ends within 5 mm of the travel, near rest.
    assert!((x[0] - 0.15).abs() < 5e-3, "{}", x[0]);
    assert!(x[1].abs() < 0.05, "{}", x[1]);
}
