//! The time-optimal kick by Hermite–Simpson collocation and IPOPT, with figures:
//!
//!     cargo run --release -p myofmu-optimize --example kick -- [NODES...] [--tendon 1]
//!         [--iterations K] [--exact] [--then B]... [--print L] [--option NAME=VALUE]...
//!
//! `--exact`: Thelen's activation dynamics in the program (default: blended, 50 then 500);
//! `--then B`: solve again from the solution with blending B (0: exact).
//!
//! For each grid: IPOPT's status, t_f, the final posture and ankle height, the program's size,
//! iterations and time, and the optimal excitations re-simulated by the forward dynamics
//! (Dormand–Prince 1e-10, Thelen's exact activation dynamics): the ankle height and posture it
//! reaches at t_f against the collocated ones.
use myofmu::model::Model;
use myofmu::muscle::TendonModel;
use myofmu_optimize::kick::{self, KickProblem};

fn main() {
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).expect("the built-in model");
    let mut p = KickProblem::default();
    let mut grids = Vec::new();
    let mut then: Vec<Option<f64>> = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("a value after the flag");
        match a.as_str() {
            "--tendon" => {
                p.tendon = if value() == "1" {
                    TendonModel::Compliant
                } else {
                    TendonModel::Rigid
                }
            }
            "--iterations" => p.max_iterations = value().parse().expect("a count"),
            "--print" => p.print_level = value().parse().expect("a level"),
            "--exact" => p.smoothing = vec![None],
            // Then again from that solution with this smoothing (0: Thelen's exact switch).
            "--then" => {
                let b: f64 = value().parse().expect("a smoothing");
                then.push((b > 0.0).then_some(b));
            }
            "--option" => {
                let kv = value();
                let (k, v) = kv.split_once('=').expect("--option NAME=VALUE");
                let v: myofmu_optimize::OptionValue = v.parse().expect("infallible");
                p.ipopt_options.push((k.into(), v));
            }
            n => grids.push(n.parse::<usize>().expect("a node count")),
        }
    }
    if grids.is_empty() {
        grids = vec![10, 30];
    }
    let first = p.smoothing.clone();
    for nodes in grids {
        p.nodes = nodes;
        p.warm_start = None;
        let last = *first.last().unwrap_or(&None);
        for (i, stage) in std::iter::once(last)
            .chain(then.iter().cloned())
            .enumerate()
        {
            p.smoothing = if i == 0 { first.clone() } else { vec![stage] };
            let k = kick::optimize(&model, &p).expect("a kick");
            println!("smoothing {stage:?}:");
            println!("N = {nodes}: {k}");
            let mut leg = kick::kick_leg(&model, p.tendon).expect("the leg");
            match kick::resimulate(&mut leg, &k.trajectory, 1e-10) {
            Ok(xf) => println!(
                "        re-simulated: ankle +{:.4} m ({:+.1} mm), hip {:+.2e} rad, knee {:+.2e} rad off",
                kick::ankle_height(&mut leg, &xf[..2]),
                1e3 * (kick::ankle_height(&mut leg, &xf[..2]) - k.ankle_height),
                xf[0] - k.final_posture[0],
                xf[1] - k.final_posture[1]
            ),
            Err(e) => println!("        re-simulation failed: {e:?}"),
        }
            let mut smooth = kick::kick_leg(&model, p.tendon).expect("the leg");
            smooth.set_activation_smoothing(stage);
            if let Ok(xf) = kick::resimulate(&mut smooth, &k.trajectory, 1e-10) {
                println!(
                    "        re-simulated with the optimiser's activation dynamics: {:+.1} mm",
                    1e3 * (kick::ankle_height(&mut smooth, &xf[..2]) - k.ankle_height)
                );
            }
            p.warm_start = Some(k.trajectory.clone());
        }
    }
}
