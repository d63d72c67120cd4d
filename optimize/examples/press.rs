//! The minimal-effort press of the clutch pedal against the prescribed minimum-jerk one:
//!
//!     cargo run --release -p myofmu-optimize --example press -- [NODES...] [--print L]
//!         [--only optimal|prescribed] [--forward-only] [--smoothing B,...]
//!         [--option NAME=VALUE]...
//!
//! For each grid, both problems: IPOPT's status, the effort, the final travel, the program's
//! size, iterations and time, the five largest peak muscle forces, and the optimal
//! excitations re-simulated by the forward dynamics (Dormand–Prince 1e-10, Thelen's exact
//! activation dynamics and the program's own blending): the travel and speed at the end.
//!
//! With `PRESS_DEBUG=1`, per node: the state, `s̈`, `∂s̈/∂s`, `∂s̈/∂ṡ`, and each interval re-simulated
//! alone from its first node against its last (the grid's local defect).
use myofmu::model::Model;
use myofmu_optimize::collocation::resimulate;
use myofmu_optimize::press::{self, PressProblem};

fn main() {
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).expect("the built-in model");
    let mut p = PressProblem::default();
    let mut grids = Vec::new();
    let mut only: Option<bool> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--forward-only" => p.forward_only = true,
            "--print" => p.print_level = args.next().unwrap().parse().expect("a level"),
            "--only" => only = Some(args.next().unwrap() == "prescribed"),
            "--smoothing" => {
                p.smoothing = args
                    .next()
                    .unwrap()
                    .split(',')
                    .map(|b| {
                        let b: f64 = b.parse().expect("a blending");
                        (b > 0.0).then_some(b)
                    })
                    .collect()
            }
            "--option" => {
                let kv = args.next().unwrap();
                let (k, v) = kv.split_once('=').expect("--option NAME=VALUE");
                let v: myofmu_optimize::OptionValue = v.parse().expect("infallible");
                p.ipopt_options.push((k.into(), v));
            }
            n => grids.push(n.parse::<usize>().expect("a node count")),
        }
    }
    if grids.is_empty() {
        grids.push(p.nodes);
    }
    for n in grids {
        for prescribed in [false, true] {
            if only.is_some_and(|o| o != prescribed) {
                continue;
            }
            let q = PressProblem {
                nodes: n,
                prescribed,
                ..p.clone()
            };
            let r = press::optimize(&model, &q).expect("the press solves");
            let name = if prescribed { "min-jerk" } else { "optimal" };
            println!(
                "N = {n} {name}: {:?}, effort {:.5}, travel {:.5} m, speed {:.1e} m/s; {} variables, \
                 {} constraints, {} iterations, {:.2} s",
                r.status,
                r.effort,
                r.final_travel,
                r.final_speed,
                r.variables,
                r.constraints,
                r.iterations,
                r.solve_time.as_secs_f64()
            );
            let (mut leg, _, _) = press::press_leg(&model, &q.setup).unwrap();
            let peak = press::peak_forces(&mut leg, &r.trajectory);
            let mut order: Vec<usize> = (0..peak.len()).collect();
            order.sort_by(|&a, &b| peak[b].total_cmp(&peak[a]));
            let top: Vec<String> = order[..5]
                .iter()
                .map(|&i| format!("{} {:.0} N", model.muscles[r.driven[i]].name, peak[i]))
                .collect();
            println!("  peak forces: {}", top.join(", "));
            if std::env::var("PRESS_DEBUG").is_ok() {
                use myofmu_optimize::collocation::Dynamics;
                let (nx, nu) = (r.trajectory.n_state, r.trajectory.n_control);
                let (mut dx, mut jx, mut ju) =
                    (vec![0.0; nx], vec![0.0; nx * nx], vec![0.0; nx * nu]);
                for k in 0..n {
                    let x = r.trajectory.state_at(k);
                    leg.jacobian(x, r.trajectory.control_at(k), &mut dx, &mut jx, &mut ju);
                    if k + 1 < n {
                        let tr = &r.trajectory;
                        let sub = myofmu_optimize::collocation::Trajectory {
                            time: vec![tr.time[k], tr.time[k + 1]],
                            state: [tr.state_at(k), tr.state_at(k + 1)].concat(),
                            control: [tr.control_at(k), tr.control_at(k + 1)].concat(),
                            mid_state: Vec::new(),
                            n_state: nx,
                            n_control: nu,
                        };
                        let y = resimulate(&mut leg, &sub, 1e-10).unwrap();
                        let d: Vec<f64> = (0..nx).map(|i| y[i] - tr.state_at(k + 1)[i]).collect();
                        let worst_a = d[2..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                        println!(
                            "  defect {k}: s {:+.2e} sd {:+.2e} a {:.2e}",
                            d[0], d[1], worst_a
                        );
                    }
                    println!(
                        "  node {k}: s {:.4} sd {:.4} sdd {:.3} dsdd/ds {:.1} dsdd/dsd {:.2}",
                        x[0],
                        x[1],
                        dx[1],
                        jx[nx],
                        jx[nx + 1]
                    );
                }
            }
            for b in [None, *q.smoothing.last().unwrap()] {
                leg.set_activation_smoothing(b);
                match resimulate(&mut leg, &r.trajectory, 1e-10) {
                    Ok(x) => println!(
                        "  re-simulated (blending {b:?}): travel {:.5} m ({:+.2} mm), speed {:+.4} m/s",
                        x[0],
                        1e3 * (x[0] - r.final_travel),
                        x[1]
                    ),
                    Err(e) => println!("  re-simulation failed: {e:?}"),
                }
            }
        }
    }
}
