//! Optimal kicks again and again, tiring (issue 33 point 5), one line a kick:
//!
//!     cargo run --release -p myofmu-optimize --example repeat -- [--nodes N] [--kicks K]
//!         [--clock C] [--smoothing B] [--warm-iterations K]
//!         [--option NAME=VALUE]...
use myofmu::model::Model;
use myofmu_optimize::kick::KickProblem;
use myofmu_optimize::repeat::{self, RepeatSettings};
use myofmu_optimize::OptionValue;

fn main() {
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL).expect("the built-in model");
    let mut p = KickProblem {
        nodes: 10,
        ..KickProblem::default()
    };
    let mut s = RepeatSettings::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("a value after the flag");
        match a.as_str() {
            "--nodes" => p.nodes = value().parse().expect("a count"),
            "--kicks" => s.kicks = value().parse().expect("a count"),
            "--clock" => s.clock = value().parse().expect("a number"),
            "--smoothing" => p.smoothing = vec![Some(value().parse().expect("a number"))],
            "--warm-iterations" => s.warm_iterations = value().parse().expect("a count"),
            "--option" => {
                let kv = value();
                let (k, v) = kv.split_once('=').expect("--option NAME=VALUE");
                let v: OptionValue = v.parse().expect("infallible");
                p.ipopt_options.push((k.into(), v));
            }
            f => panic!("unknown flag {f}"),
        }
    }
    let start = std::time::Instant::now();
    repeat::repeat(&model, &p, &s, |r| {
        let mean = r.scale.iter().sum::<f64>() / r.scale.len() as f64;
        println!(
            "kick {:3}: {:?} ({:?}), t_f = {:.4} s, hip {:.2} deg, knee {:.2} deg; scale mean {:.4}, least {:.4}; {} iterations, {:.2} s",
            r.number,
            r.kick.status,
            r.start,
            r.kick.final_time,
            r.kick.final_posture[0].to_degrees(),
            r.kick.final_posture[1].to_degrees(),
            mean,
            r.scale.iter().cloned().fold(f64::INFINITY, f64::min),
            r.kick.iterations,
            r.kick.solve_time.as_secs_f64()
        )
    })
    .expect("the series");
    println!("{:.1} s in all", start.elapsed().as_secs_f64());
}
