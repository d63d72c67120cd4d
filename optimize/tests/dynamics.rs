//! The free leg's Jacobian against differences of its own derivative, column by column.
use myofmu::model::{Model, PELVIS_DOF};
use myofmu::muscle::TendonModel;
use myofmu_optimize::collocation::Dynamics;
use myofmu_optimize::FreeLeg;

fn leg(tendon: TendonModel) -> FreeLeg {
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let mut pelvis = [0.0; PELVIS_DOF];
    pelvis[model.coordinate_index("pelvis_ty").unwrap()] = 0.95;
    let hold = vec![0.0; model.n_leg()];
    FreeLeg::new(
        &model,
        &["hip_flexion_r", "knee_angle_r"],
        &hold,
        pelvis,
        tendon,
    )
    .unwrap()
}

/// Richardson-extrapolated central difference of column `c` (of x, or of u when `control`).
fn reference_column(leg: &mut FreeLeg, x: &[f64], u: &[f64], c: usize, control: bool) -> Vec<f64> {
    let n = leg.n_state();
    let diff = |leg: &mut FreeLeg, h: f64| {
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
    // Fiber lengths (beyond the joint states and activations) a hundred times finer: the
    // tendon's force is exponential in its strain.
    let fine = !control && c >= leg.fiber_start();
    let h = if fine { 1e-6 } else { 1e-4 };
    let (d1, d2) = (diff(leg, h), diff(leg, h / 2.0));
    d1.iter()
        .zip(&d2)
        .map(|(a, b)| (4.0 * b - a) / 3.0)
        .collect()
}

fn check(tendon: TendonModel) {
    let mut leg = leg(tendon);
    let (n, nu, nm) = (leg.n_state(), leg.n_control(), leg.n_muscles());
    assert!(
        nm > 10 && nm < 43,
        "{nm} muscles cross hip flexion and knee"
    );
    let mut x = vec![0.0; n];
    leg.rest_state(&[0.6, -0.7], 0.3, &mut x);
    x[2] = 2.0;
    x[3] = -3.0;
    let a0 = leg.activation_start();
    for i in 0..nm {
        x[a0 + i] = 0.15 + 0.7 * ((i * 37 % 11) as f64 / 11.0);
    }
    let u: Vec<f64> = (0..nu)
        .map(|i| 0.05 + 0.9 * ((i * 53 % 13) as f64 / 13.0))
        .collect();
    let (mut dx, mut jx, mut ju) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * nu]);
    assert!(leg.jacobian(&x, &u, &mut dx, &mut jx, &mut ju));
    let pattern = leg.state_pattern();
    let mut worst = 0.0f64;
    for c in 0..n {
        let r = reference_column(&mut leg, &x, &u, c, false);
        for row in 0..n {
            let (got, want) = (jx[row * n + c], r[row]);
            let scale = 1.0 + want.abs();
            let err = (got - want).abs() / scale;
            worst = worst.max(err);
            assert!(err < 1e-5, "df{row}/dx{c}: {got} vs {want}");
            if want.abs() > 1e-9 {
                assert!(
                    pattern.contains(&(row, c)),
                    "({row}, {c}) = {want} outside the pattern"
                );
            }
        }
    }
    let cp = leg.control_pattern();
    for c in 0..nu {
        let r = reference_column(&mut leg, &x, &u, c, true);
        for row in 0..n {
            let (got, want) = (ju[row * nu + c], r[row]);
            assert!(
                (got - want).abs() < 1e-6 * (1.0 + want.abs()),
                "df{row}/du{c}: {got} vs {want}"
            );
            if want.abs() > 1e-9 {
                assert!(cp.contains(&(row, c)));
            }
        }
    }
    println!("{tendon:?}: {nm} muscles, worst relative Jacobian error {worst:.1e}");
}

#[test]
fn rigid_jacobian_matches_differences() {
    check(TendonModel::Rigid);
}

#[test]
fn compliant_jacobian_matches_differences() {
    check(TendonModel::Compliant);
}
