//! The pipeline's memory is everything the next step depends on: saving it after a failed
//! evaluation and restoring it replays the following steps bit for bit, and an evaluation
//! depends on the memory and its inputs only, not on evaluations before it.
use myofmu::leg::Leg;
use myofmu::model::Model;

fn leg() -> Leg {
    Leg::new(Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap()).unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn a_memory_saved_after_a_failed_evaluation_replays_bit_for_bit() {
    let mut leg = leg();
    let params = leg.params();
    leg.configure(&params);
    let (mut mem, mut out) = (leg.memory(), leg.outputs());
    let mut inputs = leg.inputs();
    let set = |inputs: &mut myofmu::leg::Inputs, k: usize| {
        for c in 6..inputs.q.len() {
            inputs.q[c] = 0.2 * ((k + c) as f64 * 0.37).sin();
            inputs.qd[c] = 0.5 * ((k + 2 * c) as f64 * 0.21).cos();
            inputs.qdd[c] = 3.0 * ((k + c) as f64 * 0.13).sin();
        }
        inputs.load.force = [20.0, 300.0 + k as f64, -5.0];
        inputs.load.point = [0.1, 0.0, 0.05];
    };
    for k in 0..10 {
        set(&mut inputs, k);
        let t = k as f64 * 1e-3;
        leg.evaluate(t, &inputs, &params, &mut mem, &mut out)
            .unwrap();
        leg.commit(t, 1e-3, &inputs, &params, &out, &mut mem)
            .unwrap();
    }
    // A failed evaluation (a speed no solver can use), then the snapshot: the failure moved
    // the solvers' scratch, not the memory of the last commit.
    let mut bad = inputs.clone();
    bad.qd[6] = 1e300;
    assert!(leg
        .evaluate(0.01, &bad, &params, &mut mem, &mut out)
        .is_err());
    let saved = mem.clone();
    let run = |leg: &mut Leg, mem: &mut myofmu::leg::Memory| -> Vec<Vec<u64>> {
        let mut inputs = inputs.clone();
        let mut out = leg.outputs();
        (10..20)
            .map(|k| {
                set(&mut inputs, k);
                let t = k as f64 * 1e-3;
                leg.evaluate(t, &inputs, &params, mem, &mut out).unwrap();
                leg.commit(t, 1e-3, &inputs, &params, &out, mem).unwrap();
                [bits(&out.force), bits(&out.activation), bits(&out.tau_max)].concat()
            })
            .collect()
    };
    let first = run(&mut leg, &mut mem);
    let mut again_mem = saved.clone();
    leg.restore(&params, &again_mem);
    let again = run(&mut leg, &mut again_mem);
    let differ = |a: &[Vec<u64>], b: &[Vec<u64>]| -> usize {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.iter().zip(y).filter(|(p, q)| p != q).count())
            .sum()
    };
    assert_eq!(
        differ(&first, &again),
        0,
        "replay after restoring the snapshot differs"
    );
    // And a fresh leg restored from the snapshot replays the same.
    let mut fresh = self::leg();
    let mut fresh_mem = saved.clone();
    fresh.restore(&params, &fresh_mem);
    assert_eq!(differ(&run(&mut fresh, &mut fresh_mem), &first), 0);
}
