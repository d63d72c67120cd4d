//! `Model::evaluate` allocates nothing once the workspace exists (a counting allocator).
use crate::support::alloc_counter;
use crate::support::common;
use alloc_counter::allocations;
use myofmu::model::{ExternalLoad, Model, Workspace};

#[test]
fn evaluate_allocates_nothing() {
    let model = Model::load(&common::data("subject01_r.json")).unwrap();
    let mut ws = Workspace::new(&model);
    let nc = model.n_coordinates();
    let qs: Vec<Vec<f64>> = (0..100)
        .map(|i| (0..nc).map(|k| 0.01 * (i * k) as f64 - 0.3).collect())
        .collect();
    let qd = vec![0.3; nc];
    let load = ExternalLoad {
        force: [1.0, 500.0, 2.0],
        point: [0.1, 0.0, 0.1],
        torque: [0.0; 3],
    };
    model.evaluate(&mut ws, &qs[0], &qd, &qd, &load);
    let before = allocations();
    for q in &qs {
        model.evaluate(&mut ws, q, &qd, &qd, &load);
    }
    let n = allocations() - before;
    assert_eq!(n, 0, "evaluate allocated {n} times in 100 steps");
}

#[test]
fn static_optimization_allocates_nothing() {
    use myofmu::analysis::{Carry, Criterion, SoSettings, StaticOptimization, TendonMode};
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let mut ws = Workspace::new(&model);
    let nc = model.n_coordinates();
    let ones = vec![1.0; model.muscles.len()];
    for (crit, tendon) in [
        (5, TendonMode::Rigid),
        (1, TendonMode::Rigid),
        (6, TendonMode::Rigid),
        (5, TendonMode::Compliant),
    ] {
        let settings = SoSettings {
            criterion: Criterion::try_from(crit).unwrap(),
            tendon,
            ..Default::default()
        };
        let mut so = StaticOptimization::new(&model);
        let mut carry = Carry::new(model.muscles.len());
        let mut n = 0;
        for i in 0..60 {
            let t = i as f64 * 0.01;
            let q: Vec<f64> = (0..nc)
                .map(|k| {
                    if k >= 6 {
                        0.3 * (3.0 * t + k as f64).sin() - 0.2
                    } else {
                        0.0
                    }
                })
                .collect();
            let qd = vec![0.2; nc];
            let load = ExternalLoad {
                force: [0.0, 300.0, 0.0],
                point: [0.1, -0.8, 0.1],
                torque: [0.0; 3],
            };
            model.evaluate(&mut ws, &q, &qd, &vec![0.0; nc], &load);
            let before = allocations();
            let st = so.solve(&model, &ws, &settings, carry.previous(t).as_ref(), &ones);
            carry.commit(&so, t);
            if i > 0 {
                n += allocations() - before;
            }
            assert!(st.is_solved());
        }
        assert_eq!(n, 0, "criterion {crit} {tendon:?}: {n} allocations");
    }
}
