//! Time all capacity outputs per step on the subject01 walking trial (right leg, 43 muscles,
//! 1 kHz inputs from ../shared; a synthetic swing when absent), and Clarabel's time per LP on
//! the same problems for comparison. `cargo bench --bench capacity`; prints medians.
//!
//! Per step: `Capacity::muscle_bounds` (compliant equilibrium at the current lengths and
//! speeds) and `Capacity::compute` in mode 0 (14 closed-form torques and accelerations, 5 LPs)
//! and mode 1 (33 LPs), each warm-started from the previous step.
use myofmu::analysis::{SoSettings, TendonMode};
use myofmu::capacity::{
    Capacity, CapacityInputs, CapacityMode, CapacitySettings, FiberVelocityScheme, Slot,
};
use myofmu::leg::Leg;
use myofmu::model::{ExternalLoad, Model, Workspace};
use myofmu::solver::lp::maximise_linear;
use myofmu::solver::reference::default_settings;
use myofmu::solver::Problem;
use std::hint::black_box;
use std::time::Instant;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// (q, qd, qdd) per step.
type Steps = Vec<(Vec<f64>, Vec<f64>, Vec<f64>)>;

fn synthetic(model: &Model) -> Steps {
    let n = model.n_coordinates();
    (0..1000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let w = std::f64::consts::TAU;
            let mut q = vec![0.0; n];
            let mut qd = vec![0.0; n];
            let mut qdd = vec![0.0; n];
            q[6] = 0.4 * (w * t).sin();
            qd[6] = 0.4 * w * (w * t).cos();
            qdd[6] = -0.4 * w * w * (w * t).sin();
            q[9] = -0.6 - 0.5 * (w * t).cos();
            qd[9] = 0.5 * w * (w * t).sin();
            qdd[9] = 0.5 * w * w * (w * t).cos();
            (q, qd, qdd)
        })
        .collect()
}

fn percentile(t: &mut [f64], p: f64) -> f64 {
    t.sort_by(f64::total_cmp);
    t[((t.len() - 1) as f64 * p) as usize]
}

fn main() {
    let model = Model::load(std::path::Path::new(&format!(
        "{ROOT}/data/subject01_r.json"
    )))
    .expect("data/subject01_r.json");
    let trial = myofmu_test_support::trial::frames(&model)
        .map(|f| f.into_iter().map(|f| (f.q, f.qd, f.qdd)).collect());
    let (steps, source) = match trial {
        Some(s) => (s, "subject01 walking trial, 1 kHz"),
        None => (synthetic(&model), "synthetic swing (../shared absent)"),
    };
    let cap = Capacity::new(&model);
    let mut cws = cap.workspace();
    let mut ws = Workspace::new(&model);
    let inputs = {
        let mut i = CapacityInputs::new(&model);
        i.hip_axis = [0.3, 0.1, 1.0];
        i.torque_ratio = vec![1.0, 0.2, 0.0, -0.5, 0.3, 0.0, 0.0];
        i.acceleration_ratio = vec![1.0, 0.0, 0.0, -1.0, 0.5, 0.0, 0.0];
        i
    };
    let strength = vec![1.0; cap.n_muscles];
    let load = ExternalLoad::default();
    let nl = model.n_leg();
    let load_avg = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "machine load average (1, 5, 15 min): {}",
        load_avg
            .split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!(
        "capacity, {} muscles, {nl} leg coordinates ({source}, {} steps, 3 passes)",
        cap.n_muscles,
        steps.len()
    );
    for mode in [CapacityMode::OthersFree, CapacityMode::KeepTask] {
        let mut settings = CapacitySettings::new(&model);
        settings.mode = mode;
        let (mut tb, mut tc) = (Vec::new(), Vec::new());
        let (mut lps, mut iters, mut warm, mut infeasible) = (0u64, 0u64, 0u64, 0u64);
        for _pass in 0..3 {
            for (q, qd, qdd) in &steps {
                model.evaluate(&mut ws, q, qd, qdd, &load);
                let s = Instant::now();
                cap.muscle_bounds(
                    &ws,
                    FiberVelocityScheme::StiffnessSplit,
                    &strength,
                    &mut cws,
                );
                let s2 = Instant::now();
                let st = cap.compute(&model, &ws, &load, &inputs, &settings, qdd, &mut cws);
                let e = s2.elapsed().as_secs_f64();
                tb.push((s2 - s).as_secs_f64());
                tc.push(e);
                black_box(&cws.out);
                lps += (st.lp_solved + st.lp_infeasible + st.lp_failed) as u64;
                iters += st.iterations as u64;
                warm += st.warm_started as u64;
                infeasible += st.lp_infeasible as u64;
            }
        }
        let n = tc.len() as f64;
        let total: Vec<f64> = tb.iter().zip(&tc).map(|(a, b)| a + b).collect();
        let mut total = total;
        // Per step, the fastest of the 3 passes (same work each pass): on a shared, loaded
        // machine this is closer to the cost itself than the raw median.
        let ns = steps.len();
        let mut cmin: Vec<f64> = (0..ns)
            .map(|k| tc[k].min(tc[ns + k]).min(tc[2 * ns + k]))
            .collect();
        let mut bmin: Vec<f64> = (0..ns)
            .map(|k| tb[k].min(tb[ns + k]).min(tb[2 * ns + k]))
            .collect();
        println!(
            "  mode {} ({mode:?}): compute median {:.1} us (p90 {:.1}, max {:.1}); bounds \
             median {:.1} us; bounds + compute median {:.1} us",
            mode as u8,
            1e6 * percentile(&mut tc.clone(), 0.5),
            1e6 * percentile(&mut tc.clone(), 0.9),
            1e6 * percentile(&mut tc, 1.0),
            1e6 * percentile(&mut tb, 0.5),
            1e6 * percentile(&mut total, 0.5),
        );
        println!(
            "    fastest of 3 passes per step: compute median {:.1} us (p90 {:.1}), bounds median {:.1} us",
            1e6 * percentile(&mut cmin.clone(), 0.5),
            1e6 * percentile(&mut cmin, 0.9),
            1e6 * percentile(&mut bmin, 0.5),
        );
        println!(
            "    {:.1} LPs/step, {:.2} pivots/LP, {:.0}% warm-started, {:.1} infeasible/step",
            lps as f64 / n,
            iters as f64 / lps.max(1) as f64,
            100.0 * warm as f64 / lps.max(1) as f64,
            infeasible as f64 / n
        );
    }

    // What the FMU does each step: the whole pipeline (`Leg::evaluate`: geometry, inverse
    // dynamics, the static optimisation's bounds and solve, joint reactions, every capacity
    // output on those bounds, the fatigue drive), then `Leg::commit`.
    println!("  the whole step as in the FMU (myofmu::leg, criterion 5), median per step:");
    for tendon in [TendonMode::Rigid, TendonMode::Compliant] {
        for mode in [CapacityMode::OthersFree, CapacityMode::KeepTask] {
            let mut leg = Leg::new(model.clone()).unwrap();
            let mut params = leg.params();
            params.so = SoSettings {
                tendon,
                reserve_tolerance: 1e6,
                ..SoSettings::default()
            };
            params.capacity.mode = mode;
            leg.configure(&params);
            let mut li = leg.inputs();
            li.capacity = inputs.clone();
            li.load = load;
            let mut out = leg.outputs();
            let mut times = Vec::new();
            for _pass in 0..3 {
                leg.reset();
                let mut mem = leg.memory();
                for (k, (q, qd, qdd)) in steps.iter().enumerate() {
                    let t = k as f64 * 1e-3;
                    li.q.copy_from_slice(q);
                    li.qd.copy_from_slice(qd);
                    li.qdd.copy_from_slice(qdd);
                    let s0 = Instant::now();
                    leg.evaluate(t, &li, &params, &mut mem, &mut out).unwrap();
                    leg.commit(t, 1e-3, &li, &params, &out, &mut mem).unwrap();
                    times.push(s0.elapsed().as_secs_f64());
                    black_box(&out);
                }
            }
            println!(
                "    tendon {tendon:?}, mode {} ({mode:?}): {:.1} us (p90 {:.1}, p99 {:.1})",
                mode as u8,
                1e6 * percentile(&mut times.clone(), 0.5),
                1e6 * percentile(&mut times.clone(), 0.9),
                1e6 * percentile(&mut times, 0.99),
            );
        }
    }

    // Clarabel on the mode-1 torque LP of hip flexion, every 10th step of the trial.
    let mut settings = CapacitySettings::new(&model);
    settings.mode = CapacityMode::KeepTask;
    let nm = cap.n_muscles;
    let mut t = Vec::new();
    let mut simplex_t = Vec::new();
    let mut a = vec![0.0; (nl - 1) * nm];
    for (q, qd, qdd) in steps.iter().step_by(10) {
        model.evaluate(&mut ws, q, qd, qdd, &load);
        cap.muscle_bounds(
            &ws,
            FiberVelocityScheme::StiffnessSplit,
            &strength,
            &mut cws,
        );
        cap.compute(&model, &ws, &load, &inputs, &settings, qdd, &mut cws);
        let c = 0;
        let rows: Vec<usize> = (0..nl).filter(|&k| k != c).collect();
        for i in 0..nm {
            for (kk, &k) in rows.iter().enumerate() {
                a[i * rows.len() + kk] = ws.moment_arm[i * nl + k];
            }
        }
        let b: Vec<f64> = rows.iter().map(|&k| ws.tau[k]).collect();
        let obj: Vec<f64> = (0..nm).map(|i| ws.moment_arm[i * nl + c]).collect();
        let p = Problem::new(rows.len(), nm, &a, &b, &cws.f_min, &cws.f_max);
        let s = Instant::now();
        let r = maximise_linear(&obj, &p, default_settings());
        t.push(s.elapsed().as_secs_f64());
        black_box(r);
        simplex_t.push(cws.lp_info[Slot::TauMax(c).index(nl)].iterations as f64);
    }
    println!(
        "  Clarabel (solver::lp::maximise_linear), one mode-1 torque LP: median {:.0} us per \
         LP ({} LPs); x33 LPs = {:.0} us per step",
        1e6 * percentile(&mut t.clone(), 0.5),
        t.len(),
        33.0 * 1e6 * percentile(&mut t, 0.5)
    );
}
