//! `Fatigue::advance` allocates nothing (a counting allocator), for both models.
use crate::support::alloc_counter;
use alloc_counter::allocations;
use myofmu::fatigue::{Fatigue, FatigueModel, MuscleGroup};

#[test]
fn advance_allocates_nothing() {
    let groups: Vec<MuscleGroup> = (0..43).map(|i| MuscleGroup::ALL[i % 9]).collect();
    let drive: Vec<f64> = (0..43).map(|i| i as f64 / 42.0).collect();
    let mut cap = vec![0.0; 43];
    let mut out = vec![0.0; 43];
    for model in [FatigueModel::GiatPh, FatigueModel::ThreeCompartment] {
        let mut f = Fatigue::with_groups(&groups, model);
        let saved = f.state().to_vec();
        let before = allocations();
        for _ in 0..100 {
            f.advance(0.01, &drive, &mut cap).unwrap();
            f.force_scale_into(&mut out);
        }
        f.set_state(&saved).unwrap();
        f.reset();
        let n = allocations() - before;
        assert_eq!(n, 0, "{model:?}: {n} allocations in 100 steps");
    }
}
