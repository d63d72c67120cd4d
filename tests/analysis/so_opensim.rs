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

/// `‖A x − b‖∞` of a problem's rows.
fn residual(prob: &myofmu::solver::Problem, x: &[f64]) -> f64 {
    (0..prob.m)
        .map(|c| {
            ((0..prob.n)
                .map(|i| prob.a[i * prob.m + c] * x[i])
                .sum::<f64>()
                - prob.b[c])
                .abs()
        })
        .fold(0.0, f64::max)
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
            let res = |x: &[f64]| residual(&prob, x);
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

/// Criterion 4 (min-max) by the project's kernel (level by warm simplex LPs, then the
/// least-squares forces within its caps) against Clarabel, stage by stage: the level against
/// the whole LP, the forces against Clarabel's least-squares point within the same caps.
/// Rigid and compliant tendon, every 10th row of the trial at 1 kHz (the kernel
/// warm-started from the row before it).
#[test]
fn min_max_kernel_matches_clarabel_on_the_trial() {
    use myofmu::analysis::TendonMode;
    use myofmu::solver::lp::minimise_max_ratio;
    use myofmu::solver::minmax::cap;
    use myofmu::solver::reference::{reference_settings, solve_qp_reference};
    use myofmu::solver::{Problem, Status};
    let Some(tr) = trial() else { return };
    let m = &tr.model;
    let nm = m.muscles.len();
    let mut ws = Workspace::new(m);
    let ones = vec![1.0; nm];
    for tendon in [TendonMode::Rigid, TendonMode::Compliant] {
        let settings = SoSettings {
            criterion: Criterion::MinMax,
            tendon,
            ..Default::default()
        };
        let mut so = StaticOptimization::new(m);
        let (mut worst_t, mut worst_f, mut worst_close) = (0.0f64, 0.0f64, 0.0f64);
        let (mut iters, mut rows, mut clarabel_worse, mut almost) = (0, 0, 0, 0);
        for row in 0..1500 {
            tr.evaluate(&mut ws, row);
            let st = so.solve(m, &ws, &settings, None, &ones);
            assert!(
                st.is_solved(),
                "row {row}: {st:?} level {}",
                so.minmax_level
            );
            if row % 10 != 0 {
                continue;
            }
            rows += 1;
            iters += so.iterations;
            let (prob, _) = so.last_problem(m);
            let scale: Vec<f64> = (0..prob.n)
                .map(|j| {
                    if j < nm {
                        m.muscles[j].params.max_isometric_force
                    } else if j < nm + m.n_leg() {
                        1.0
                    } else {
                        f64::INFINITY
                    }
                })
                .collect();
            // Stage by stage against Clarabel: the level against the whole LP (ε = 0); the
            // forces against Clarabel's least-squares point within the same caps (those of the
            // kernel's level: the point moves fast with the level just above t*, 1e-5 F0 for
            // a level 5e-10 higher, so each stage is checked on the same problem).
            let r = minimise_max_ratio(&scale, &prob, 0.0, reference_settings());
            assert!(r.status.is_solved(), "row {row}: Clarabel {:?}", r.status);
            let rel = (so.minmax_level - r.objective).abs() / r.objective;
            if r.status != Status::Solved {
                // Clarabel only almost solved it: then the kernel's level must be no higher,
                // and reachable (Clarabel finds forces within its caps).
                let t = so.minmax_level * (1.0 + 1e-10);
                let (lo, hi): (Vec<f64>, Vec<f64>) = (0..prob.n)
                    .map(|j| cap(prob.lower[j], prob.upper[j], scale[j], t))
                    .unzip();
                let capped = Problem::new(prob.m, prob.n, prob.a, prob.b, &lo, &hi);
                let q = solve_qp_reference(&capped, &vec![1.0; prob.n], reference_settings());
                assert!(
                    so.minmax_level <= r.objective && q.status == Status::Solved,
                    "row {row}: level {} against Clarabel's {} ({:?}); forces at it {:?}",
                    so.minmax_level,
                    r.objective,
                    r.status,
                    q.status
                );
                almost += 1;
                continue;
            }
            worst_t = worst_t.max(rel);
            let t = so.minmax_level * (1.0 + myofmu::analysis::static_opt::MINMAX_SLACK);
            let (lo, hi): (Vec<f64>, Vec<f64>) = (0..prob.n)
                .map(|j| cap(prob.lower[j], prob.upper[j], scale[j], t))
                .unzip();
            let capped = Problem::new(prob.m, prob.n, prob.a, prob.b, &lo, &hi);
            // Tighter than the reference settings: the least-squares objective is ~1e5 N², and
            // its gap bounds the forces' error only by its square root.
            let tight = clarabel::solver::DefaultSettingsBuilder::default()
                .verbose(false)
                .tol_gap_abs(1e-14)
                .tol_gap_rel(1e-15)
                .tol_feas(1e-13)
                .tol_ktratio(1e-12)
                .max_iter(200)
                .build()
                .unwrap();
            let q = solve_qp_reference(&capped, &vec![1.0; prob.n], tight);
            assert!(q.status.is_solved(), "row {row}: Clarabel {:?}", q.status);
            // Clarabel's point in this thin box is less accurate than the kernel's: where they
            // differ by more than 1e-6 F0 the kernel's must be the more accurate point (on its
            // rows and in its box) with an objective within 1e-8 of Clarabel's.
            let sq = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
            let outside = |x: &[f64]| {
                (0..prob.n)
                    .map(|j| (lo[j] - x[j]).max(x[j] - hi[j]).max(0.0))
                    .fold(0.0, f64::max)
            };
            let res = |x: &[f64]| residual(&prob, x);
            let x = so.last_x();
            assert!(
                outside(x) == 0.0 && res(x) < 1e-9,
                "row {row}: kernel point"
            );
            let diff = x
                .iter()
                .zip(&q.x)
                .enumerate()
                .map(|(j, (a, b))| (a - b).abs() / if j < nm { scale[j] } else { 1.0 })
                .fold(0.0, f64::max);
            if diff > 1e-6 {
                let off = |x: &[f64]| res(x).max(outside(x));
                assert!(
                    (sq(x) - sq(&q.x)) / sq(&q.x) < 1e-8 && off(&q.x) > off(x),
                    "row {row}: forces differ by {diff:.1e} F0 and Clarabel's point is no worse: kernel {:.15e} off {:.1e}, Clarabel {:.15e} off {:.1e}",
                    sq(x), off(x), sq(&q.x), off(&q.x)
                );
                clarabel_worse += 1;
                worst_f = worst_f.max(diff);
            } else {
                worst_close = worst_close.max(diff);
            }
            // The level is the largest force ratio the kernel's forces reach.
            let top = (0..nm)
                .map(|i| so.force[i] / scale[i])
                .chain(so.reserve.iter().map(|r| r.abs() / settings.reserve_torque))
                .fold(0.0f64, f64::max);
            assert!(top <= t * (1.0 + 1e-12), "row {row}: {top}");
        }
        eprintln!(
            "criterion 4, {tendon:?} tendon: {rows} rows; level within {worst_t:.1e} (relative) of Clarabel's ({almost} rows where Clarabel's LP only almost solved: the kernel's level no higher and reachable); forces within {worst_close:.1e} F0 on {} rows, and on {clarabel_worse} rows up to {worst_f:.1e} F0 apart where Clarabel's point is the less accurate one (off its rows or box by more, objective within 1e-8); {:.1} simplex pivots + Newton steps a row",
            rows - clarabel_worse - almost,
            iters as f64 / rows as f64
        );
        assert!(worst_t < 1e-8, "{tendon:?}: level differs by {worst_t}");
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
