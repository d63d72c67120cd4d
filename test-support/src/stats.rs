//! The benches' statistics: medians of samples and of timed calls.
use std::time::Instant;

/// The median of `v`, sorted in place: its middle element (the upper one of an even count).
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median time (s) of one call of `f` over `samples` samples of `reps` calls each.
pub fn median_time(samples: usize, reps: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..samples)
        .map(|_| {
            let s = Instant::now();
            for _ in 0..reps {
                f();
            }
            s.elapsed().as_secs_f64() / reps as f64
        })
        .collect();
    median(&mut t)
}

/// Median time (s) of one call of `f`: 201 samples, each of as many calls as fill ~0.2 ms
/// (calibrated over 20 ms), short enough that a shared machine's preemptions spoil few
/// samples.
pub fn median_time_calibrated(mut f: impl FnMut()) -> f64 {
    let s = Instant::now();
    let mut calib = 0usize;
    while s.elapsed().as_secs_f64() < 0.02 {
        f();
        calib += 1;
    }
    median_time(201, (calib / 100).max(1), f)
}
