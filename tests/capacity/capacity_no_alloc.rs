//! `Capacity::muscle_bounds` and `Capacity::compute` allocate nothing per step (a counting
//! allocator; alone in this file so no other test thread allocates meanwhile), and every
//! output stays finite and capped at a singular posture (straight leg).
use crate::support::common;

use crate::support::alloc_counter;
use alloc_counter::allocations;
use myofmu::capacity::{
    Capacity, CapacityInputs, CapacityMode, CapacitySettings, FiberVelocityScheme,
};
use myofmu::model::{ExternalLoad, Model, Workspace};

#[test]
fn compute_allocates_nothing_and_stays_finite() {
    let model = Model::load(&common::data("gait2392_r.json")).unwrap();
    let cap = Capacity::new(&model);
    let mut cws = cap.workspace();
    let mut ws = Workspace::new(&model);
    let mut settings = CapacitySettings::new(&model);
    settings.mode = CapacityMode::KeepTask;
    let mut inputs = CapacityInputs::new(&model);
    let strength = vec![1.0; cap.n_muscles];
    let n = model.n_coordinates();
    let (q, qd, qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let load = ExternalLoad::default();
    model.evaluate(&mut ws, &q, &qd, &qdd, &load);
    cap.muscle_bounds(
        &ws,
        FiberVelocityScheme::StiffnessSplit,
        &strength,
        &mut cws,
    );
    cap.compute(&model, &ws, &load, &inputs, &settings, &qdd, &mut cws);
    let before = allocations();
    cap.muscle_bounds(
        &ws,
        FiberVelocityScheme::StiffnessSplit,
        &strength,
        &mut cws,
    );
    let mid = allocations();
    cap.compute(&model, &ws, &load, &inputs, &settings, &qdd, &mut cws);
    assert_eq!(allocations(), mid, "compute allocated");
    assert_eq!(mid, before, "muscle bounds allocated");
    // Straight knee: the foot force along the leg is (nearly) singular.
    let mut singular = 0;
    for k in 0..64 {
        let t = k as f64 * std::f64::consts::TAU / 64.0;
        inputs.foot_direction = [0.3 * t.cos(), t.sin(), 0.3 * t.cos()];
        inputs.hip_axis = [t.cos(), 0.2, t.sin()];
        cap.muscle_bounds(
            &ws,
            FiberVelocityScheme::StiffnessSplit,
            &strength,
            &mut cws,
        );
        cap.compute(&model, &ws, &load, &inputs, &settings, &qdd, &mut cws);
        let o = &cws.out;
        for v in o
            .tau_max
            .iter()
            .chain(&o.tau_min)
            .chain(&o.qdd_max)
            .chain(&o.qdd_min)
            .chain([
                &o.hip_axis_max_torque,
                &o.torque_ratio_max,
                &o.qdd_ratio_max,
                &o.foot_max_force,
                &o.foot_max_acceleration,
            ])
        {
            assert!(v.is_finite());
        }
        assert!(o.foot_max_force.abs() <= settings.foot_force_cap);
        singular += o.foot_singular as usize;
    }
    assert_eq!(allocations(), before, "compute allocated");
    eprintln!("straight leg: foot force capped (singular) in {singular} of 64 directions");
}
