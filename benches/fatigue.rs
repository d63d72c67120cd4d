//! Time one `Fatigue::advance` of the 43 gait2392 muscles per model and communication step.
//! `cargo bench --bench fatigue`; prints medians.
use myofmu::fatigue::{Fatigue, FatigueModel, MuscleGroup};
use myofmu_test_support::stats::median_time;
use std::hint::black_box;

fn main() {
    let groups: Vec<MuscleGroup> = (0..43).map(|i| MuscleGroup::ALL[i % 9]).collect();
    let drive: Vec<f64> = (0..43).map(|i| i as f64 / 42.0).collect();
    let mut cap = vec![0.0; 43];
    for model in [FatigueModel::GiatPh, FatigueModel::ThreeCompartment] {
        for dt in [1e-3, 1e-2] {
            let mut f = Fatigue::with_groups(&groups, model);
            let t = median_time(101, 200, || {
                f.advance(black_box(dt), black_box(&drive), &mut cap)
                    .unwrap();
                // Keep the state from saturating so every sample does the same work.
                f.reset();
            });
            println!(
                "{model:?} dt = {:>3} ms: {:8.2} us per advance of 43 muscles",
                dt * 1e3,
                t * 1e6
            );
        }
    }
}
