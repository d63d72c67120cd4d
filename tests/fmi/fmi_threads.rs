//! Instances are independent: two on two threads give what one alone gives.
use crate::support::fmi_support;

use fmi_support::*;

fn trial(name: &str, derivatives: i32, steps: usize) -> Vec<Vec<u64>> {
    let f = Fmu::new(name);
    assert_eq!(f.set_integer(&[vr("derivatives")], &[derivatives]), OK);
    f.init(0.0);
    (0..steps)
        .map(|k| bits(&f.step_with_inputs(k as f64 * 0.01, 0.01)))
        .collect()
}

#[test]
fn two_instances_on_two_threads_match_one_alone() {
    let alone0 = trial("alone0", 0, 60);
    let alone1 = trial("alone1", 1, 60);
    assert_ne!(alone0, alone1);
    let a = std::thread::spawn(|| trial("thread_a", 0, 60));
    let b = std::thread::spawn(|| trial("thread_b", 1, 60));
    assert_eq!(a.join().unwrap(), alone0);
    assert_eq!(b.join().unwrap(), alone1);

    // Interleaved on one thread too: nothing is shared between instances.
    let x = Fmu::new("x");
    let y = Fmu::new("y");
    assert_eq!(y.set_integer(&[vr("derivatives")], &[1]), OK);
    x.init(0.0);
    y.init(0.0);
    for k in 0..60 {
        let t = k as f64 * 0.01;
        assert_eq!(bits(&x.step_with_inputs(t, 0.01)), alone0[k]);
        assert_eq!(bits(&y.step_with_inputs(t, 0.01)), alone1[k]);
    }
}
