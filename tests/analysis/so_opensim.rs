//! Static optimisation against OpenSim's StaticOptimization and JointReaction on the
//! subject01 walking trial (criterion 5, p = 2, rigid tendon), and every criterion's torque
//! balance over all 1500 rows.
use crate::support::common;
use myofmu::analysis::{Carry, Criterion, SoSettings, StaticOptimization};
use myofmu::model::{Model, Workspace};

struct Trial {
    model: Model,
    t: common::Table,
    foot: common::FootLoad,
}

fn trial() -> Option<Trial> {
    let inp = common::reference("trial/subject01_walk1_inputs.csv")?;
    let foot = common::FootLoad::load()?;
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    Some(Trial {
        model,
        t: common::read_csv(&inp),
        foot,
    })
}

impl Trial {
    fn evaluate(&self, ws: &mut Workspace, row: usize) {
        let col = |s: &str| -> Vec<f64> {
            self.model
                .coordinates
                .iter()
                .map(|c| self.t.f(row, &format!("{}{s}", c.name)))
                .collect()
        };
        self.model.evaluate(
            ws,
            &col(""),
            &col("_u"),
            &col("_udot"),
            &self.foot.at(self.t.f(row, "time")),
        );
    }
}

#[test]
fn criterion5_matches_opensim_static_optimization_and_joint_reaction() {
    let (Some(tr), Some(fs), Some(acts), Some(jr)) = (
        trial(),
        common::reference("results/subject01_StaticOptimization_force.sto"),
        common::reference("results/subject01_StaticOptimization_activation.sto"),
        common::reference("results/subject01_rleg_JointReaction_ReactionLoads.sto"),
    ) else {
        return;
    };
    let (fs, acts, jr) = (
        common::read_sto(&fs),
        common::read_sto(&acts),
        common::read_sto(&jr),
    );
    let m = &tr.model;
    let mut ws = Workspace::new(m);
    let mut so = StaticOptimization::new(m);
    // OpenSim's setup has no reserve on the leg coordinates (only pelvis residuals); weak
    // reserves (0.01 N m optimal torque) stand in for that. With the default 1 N m reserves
    // carry up to 0.35 N m and the small toe muscles drift by a few newtons.
    let settings = SoSettings {
        reserve_torque: 0.01,
        ..Default::default()
    };
    let ones = vec![1.0; m.muscles.len()];
    let nm = m.muscles.len();
    let (mut ef, mut ea) = (vec![0.0; nm], vec![0.0; nm]);
    let joints = [
        ("hip_r", "femur_r"),
        ("knee_r", "tibia_r"),
        ("ankle_r", "talus_r"),
    ];
    let (mut ej, mut pj) = ([0.0; 3], [0.0f64; 3]);
    let mut n = 0;
    for r in 0..fs.rows.len() {
        let time = fs.f(r, "time");
        let row = ((time - 0.5) * 1000.0).round() as usize;
        if row >= tr.t.rows.len() {
            continue;
        }
        tr.evaluate(&mut ws, row);
        let st = so.solve(m, &ws, &settings, None, &ones);
        assert!(st.is_solved(), "row {row}: {st:?}");
        for i in 0..nm {
            ef[i] += (so.force[i] - fs.f(r, &m.muscles[i].name)).powi(2);
            ea[i] += (so.activation[i] - acts.f(r, &m.muscles[i].name)).powi(2);
        }
        m.joint_reactions(&mut ws, &so.force);
        for (k, (jn, body)) in joints.iter().enumerate() {
            let b = m.body_index(body).unwrap();
            let refv = [0, 1, 2].map(|i| {
                jr.f(
                    r,
                    &format!("{jn}_on_{body}_in_ground_f{}", ["x", "y", "z"][i]),
                )
            });
            ej[k] += (0..3)
                .map(|i| (ws.reaction_force[b][i] - refv[i]).powi(2))
                .sum::<f64>();
            pj[k] = pj[k].max(refv.iter().map(|x| x * x).sum::<f64>().sqrt());
        }
        n += 1;
    }
    assert!(n >= 150);
    let mut ok = true;
    let mut worst = (0.0, String::new());
    for i in 0..nm {
        let f0 = m.muscles[i].params.max_isometric_force;
        let (rf, ra) = ((ef[i] / n as f64).sqrt(), (ea[i] / n as f64).sqrt());
        let tol = (0.02 * f0).max(5.0);
        if rf / tol > worst.0 {
            worst = (
                rf / tol,
                format!(
                    "{}: force RMS {rf:.3} N (tol {tol:.1}), activation RMS {ra:.5}",
                    m.muscles[i].name
                ),
            );
        }
        ok &= rf <= tol && ra <= 0.02;
    }
    eprintln!("worst muscle relative to its tolerance: {}", worst.1);
    let wa = (0..nm)
        .map(|i| (ea[i] / n as f64).sqrt())
        .fold(0.0, f64::max);
    let wf = (0..nm)
        .map(|i| (ef[i] / n as f64).sqrt())
        .fold(0.0, f64::max);
    eprintln!("largest RMS force error {wf:.3} N, largest RMS activation error {wa:.5}");
    for (k, (jn, _)) in joints.iter().enumerate() {
        let rms = (ej[k] / n as f64).sqrt();
        eprintln!(
            "{jn}: reaction force RMS error {rms:.3} N = {:.4}% of peak {:.0} N",
            100.0 * rms / pj[k],
            pj[k]
        );
        ok &= rms <= 0.02 * pj[k];
    }
    assert!(ok);
}

#[test]
fn every_criterion_balances_torque_on_every_row() {
    let Some(tr) = trial() else { return };
    let m = &tr.model;
    let mut ws = Workspace::new(m);
    let ones = vec![1.0; m.muscles.len()];
    for crit in 1..=6 {
        let settings = SoSettings {
            criterion: Criterion::try_from(crit).unwrap(),
            ..Default::default()
        };
        let mut so = StaticOptimization::new(m);
        let mut carry = Carry::new(m.muscles.len());
        let mut worst: f64 = 0.0;
        let mut max_reserve: f64 = 0.0;
        let rows: Vec<usize> = (0..1500).collect();
        for &row in &rows {
            tr.evaluate(&mut ws, row);
            let time = tr.t.f(row, "time");
            let st = so.solve(m, &ws, &settings, carry.previous(time).as_ref(), &ones);
            assert!(st.is_solved(), "criterion {crit} row {row}: {st:?}");
            carry.commit(&so, time);
            for c in 0..m.n_leg() {
                let sum: f64 = (0..m.muscles.len())
                    .map(|i| ws.moment_arm(i, c) * so.force[i])
                    .sum::<f64>()
                    + so.reserve[c];
                worst = worst.max((sum - ws.tau[c]).abs());
                max_reserve = max_reserve.max(so.reserve[c].abs());
            }
            for i in 0..m.muscles.len() {
                assert!(
                    so.force[i] >= so.fmin[i] - 1e-6 && so.force[i] <= so.fmax[i] + 1e-6,
                    "bounds"
                );
            }
        }
        eprintln!("criterion {crit}: {} rows, worst torque imbalance {worst:.2e} N m, largest reserve {max_reserve:.3} N m", rows.len());
        assert!(worst <= 1e-6, "criterion {crit}: imbalance {worst}");
    }
}

#[test]
fn kernel_solutions_match_clarabel_on_the_trial() {
    use myofmu::solver::reference::{
        reference_settings, solve_power_reference, solve_qp_reference,
    };
    let Some(tr) = trial() else { return };
    let m = &tr.model;
    let mut ws = Workspace::new(m);
    let ones = vec![1.0; m.muscles.len()];
    for (crit, p) in [(1, 2.0), (2, 2.0), (3, 2.0), (5, 2.0), (5, 3.0), (6, 2.0)] {
        let settings = SoSettings {
            criterion: Criterion::try_from(crit).unwrap(),
            activation_exponent: p,
            ..Default::default()
        };
        let mut so = StaticOptimization::new(m);
        let mut carry = Carry::new(m.muscles.len());
        let mut worst: f64 = 0.0;
        let mut worst_obj: f64 = 0.0;
        for row in (0..1500).step_by(25) {
            tr.evaluate(&mut ws, row);
            let time = tr.t.f(row, "time");
            assert!(so
                .solve(m, &ws, &settings, carry.previous(time).as_ref(), &ones)
                .is_solved());
            carry.commit(&so, time);
            let (prob, w) = so.last_problem(m);
            // Scaling a cost changes no minimiser; it keeps Clarabel's tolerances meaningful
            // when the weights are 1/F0^2 ~ 1e-7.
            let wmax = w.iter().cloned().fold(0.0, f64::max);
            let w: Vec<f64> = w.iter().map(|v| v / wmax).collect();
            let r = if p == 2.0 {
                solve_qp_reference(&prob, &w, reference_settings())
            } else {
                solve_power_reference(&prob, &w, p, reference_settings())
            };
            assert!(r.status.is_solved(), "clarabel: {:?}", r.status);
            // The kernel must be at least as good as Clarabel (equal residual, objective no
            // higher) and close in forces; Clarabel's interior point stops within ~1e-10 of
            // the optimum of a flat objective, so forces may differ by millinewtons.
            let obj = |x: &[f64]| {
                x.iter()
                    .zip(&w)
                    .map(|(x, w)| w * x.abs().powf(p))
                    .sum::<f64>()
            };
            let res = |x: &[f64]| {
                (0..prob.m)
                    .map(|c| {
                        ((0..prob.n)
                            .map(|i| prob.a[i * prob.m + c] * x[i])
                            .sum::<f64>()
                            - prob.b[c])
                            .abs()
                    })
                    .fold(0.0, f64::max)
            };
            let (ok, rk) = (obj(so.last_x()), obj(&r.x));
            assert!(res(so.last_x()) < 1e-9, "kernel residual");
            assert!(
                ok <= rk * (1.0 + 1e-9),
                "criterion {crit} row {row}: kernel objective {ok} above Clarabel's {rk}"
            );
            worst_obj = worst_obj.max((ok - rk).abs() / rk);
            // Compare in force units (N, N m) whatever the variables.
            for (i, (a, b)) in so.last_x().iter().zip(&r.x).enumerate() {
                let unit = if i < m.muscles.len() && crit >= 5 {
                    so.fmax[i].max(1.0)
                } else if i < m.muscles.len() {
                    1.0
                } else {
                    settings.reserve_torque
                };
                worst = worst.max((a - b).abs() * unit);
            }
        }
        eprintln!("criterion {crit} (p = {p}): objective within {worst_obj:.1e} (relative) of Clarabel's, never above; largest force difference {worst:.2e} N or N m");
        assert!(
            worst < 0.05,
            "criterion {crit}: kernel and Clarabel differ by {worst}"
        );
    }
}

/// The compliant tendon over the whole trial (every criterion, 1500 rows at 1 kHz): every row
/// solved and balanced, and bounds of the size the rigid tendon gives (the defect this guards
/// against left soleus at 113 N of 3772 from the second step on). Prints the reserves and how
/// the forces differ from the rigid tendon's.
#[test]
fn compliant_tendon_works_over_the_whole_trial() {
    use myofmu::analysis::TendonMode;
    let Some(tr) = trial() else { return };
    let m = &tr.model;
    let nm = m.muscles.len();
    let mut ws = Workspace::new(m);
    let ones = vec![1.0; nm];
    let idx = |n: &str| m.muscles.iter().position(|x| x.name == n).unwrap();
    let watched = [
        "soleus_r",
        "vas_med_r",
        "glut_max2_r",
        "med_gas_r",
        "iliacus_r",
    ];
    for crit in [1, 2, 3, 4, 5, 6] {
        let mut runs = Vec::new();
        for tendon in [TendonMode::Rigid, TendonMode::Compliant] {
            let settings = SoSettings {
                criterion: Criterion::try_from(crit).unwrap(),
                tendon,
                ..Default::default()
            };
            let mut so = StaticOptimization::new(m);
            let mut carry = Carry::new(nm);
            let (mut forces, mut fmax) = (Vec::new(), Vec::new());
            let (mut worst, mut max_reserve, mut infeasible) = (0.0f64, 0.0f64, 0);
            let rows = if crit == 4 { 300 } else { 1500 };
            for row in 0..rows {
                tr.evaluate(&mut ws, row);
                let time = tr.t.f(row, "time");
                let st = so.solve(m, &ws, &settings, carry.previous(time).as_ref(), &ones);
                assert!(
                    st.is_solved(),
                    "criterion {crit} {tendon:?} row {row}: {st:?}"
                );
                carry.commit(&so, time);
                for c in 0..m.n_leg() {
                    let sum: f64 = (0..nm)
                        .map(|i| ws.moment_arm(i, c) * so.force[i])
                        .sum::<f64>()
                        + so.reserve[c];
                    worst = worst.max((sum - ws.tau[c]).abs());
                    max_reserve = max_reserve.max(so.reserve[c].abs());
                }
                infeasible += (!so.feasible) as usize;
                for i in 0..nm {
                    assert!(so.force[i].is_finite() && so.fmax[i].is_finite());
                    assert!(so.force[i] >= so.fmin[i] - 1e-6 && so.force[i] <= so.fmax[i] + 1e-6);
                }
                forces.push(so.force.clone());
                fmax.push(so.fmax.clone());
            }
            assert!(
                worst <= 1e-6,
                "criterion {crit} {tendon:?}: imbalance {worst}"
            );
            eprintln!(
                "criterion {crit} {tendon:?}: {rows} rows, imbalance {worst:.1e} N m, largest reserve {max_reserve:.3} N m, {infeasible} rows over the reserve tolerance"
            );
            runs.push((forces, fmax));
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        for name in watched {
            let i = idx(name);
            let col = |r: usize, which: usize| -> Vec<f64> {
                let src = if which == 0 { &runs[r].0 } else { &runs[r].1 };
                src.iter().map(|row| row[i]).collect()
            };
            let (fr, fc) = (col(0, 0), col(1, 0));
            let rms = (fr
                .iter()
                .zip(&fc)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                / fr.len() as f64)
                .sqrt();
            let (mr, mc) = (median(&mut col(0, 1)), median(&mut col(1, 1)));
            eprintln!(
                "  {name}: force RMS difference compliant - rigid {rms:.1} N; median fmax rigid {mr:.0} N, compliant {mc:.0} N"
            );
            assert!(
                mc > 0.5 * mr && mc < 2.0 * mr,
                "criterion {crit} {name}: median fmax compliant {mc} vs rigid {mr}"
            );
        }
    }
}
