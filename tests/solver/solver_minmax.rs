//! The min-max level kernel (src/solver/minmax.rs) against Clarabel solving the whole LP
//! (`lp::minimise_max_ratio`), on random problems of the leg's shape: feasible ones with and
//! without reserves, tight and loose boxes, and infeasible ones.

use crate::support::testgen::{LegProblem, LegShape, Rng};
use myofmu::solver::lp::minimise_max_ratio;
use myofmu::solver::minmax::MinMax;
use myofmu::solver::reference::reference_settings;
use myofmu::solver::Status;

/// Scales as the static optimisation's criterion 4 uses them: activations' bounds are
/// fractions already (scale 1), reserves count per unit torque (scale 1), and one variable
/// in ten is left out of the max (a support).
fn scales(p: &LegProblem, rng: &mut Rng) -> Vec<f64> {
    (0..p.n)
        .map(|i| {
            if i < p.muscles && rng.below(10) == 0 {
                f64::INFINITY
            } else if i < p.muscles {
                rng.range(0.5, 2.0)
            } else {
                1.0
            }
        })
        .collect()
}

#[test]
fn level_equals_clarabel_on_leg_problems() {
    let mut rng = Rng::new(41);
    let mut mm = MinMax::new(60, 7);
    let (mut lo, mut hi) = (vec![0.0; 60], vec![0.0; 60]);
    let (mut worst, mut levels, mut pivots, mut solved) = (0.0f64, 0, 0, 0);
    for k in 0..300 {
        let reserves = k % 3 != 0;
        let mut p = LegProblem::random(
            &mut rng,
            LegShape {
                reserves,
                reserve_bound: 1e3,
                torque_max: if k % 2 == 0 { 50.0 } else { 400.0 },
                ..Default::default()
            },
        );
        if !reserves {
            p.make_feasible(&mut rng);
        }
        // Lower bounds above zero on some muscles (minimum activation).
        for i in 0..p.muscles {
            if rng.below(4) == 0 {
                p.lower[i] = rng.range(0.0, 0.05);
            }
        }
        let s = scales(&p, &mut rng);
        let n = p.n;
        let r = minimise_max_ratio(&s, &p.view(), 0.0, reference_settings());
        let info = mm.level(&s, &p.view(), &mut lo[..n], &mut hi[..n]);
        if !r.status.is_solved() {
            assert_ne!(info.status, Status::Solved, "{k}: Clarabel {:?}", r.status);
            continue;
        }
        assert_eq!(info.status, Status::Solved, "{k}: {info:?}");
        solved += 1;
        levels += info.levels;
        pivots += info.pivots;
        let rel = (info.level - r.objective).abs() / r.objective.max(1e-9);
        worst = worst.max(rel);
        assert!(
            rel < 1e-7,
            "{k}: level {} vs Clarabel {}",
            info.level,
            r.objective
        );
        // The box it hands on is the box of its level.
        for i in 0..n {
            assert!(lo[i] >= p.lower[i] && hi[i] <= p.upper[i] && lo[i] <= hi[i]);
            if s[i].is_finite() {
                assert!(hi[i] <= s[i] * info.level * (1.0 + 1e-15));
            }
        }
    }
    eprintln!(
        "{solved} of 300 solved: level within {worst:.1e} of Clarabel's; {:.2} levels and {:.2} pivots a problem (cold and warm mixed)",
        levels as f64 / solved as f64,
        pivots as f64 / solved as f64
    );
    assert!(solved > 150);
}

#[test]
fn a_single_row_gives_the_closed_form() {
    // min t s.t. |x_i| ≤ t s_i, Σ a_i x_i = b: t = |b| / Σ |a_i| s_i.
    let a = [2.0, -1.0, 0.5, 3.0];
    let s = [1.0, 2.0, 4.0, 0.5];
    let (l, u) = ([-1e3; 4], [1e3; 4]);
    let p = myofmu::solver::Problem::new(1, 4, &a, &[7.0], &l, &u);
    let mut mm = MinMax::new(4, 1);
    let (mut lo, mut hi) = ([0.0; 4], [0.0; 4]);
    let info = mm.level(&s, &p, &mut lo, &mut hi);
    assert_eq!(info.status, Status::Solved);
    let t = 7.0 / (2.0 + 2.0 + 2.0 + 1.5);
    assert!((info.level - t).abs() < 1e-12, "{} vs {t}", info.level);
}

#[test]
fn an_infeasible_box_is_reported() {
    // x in [0, 1] cannot make 2 x = 3 at any level.
    let p = myofmu::solver::Problem::new(1, 1, &[2.0], &[3.0], &[0.0], &[1.0]);
    let mut mm = MinMax::new(1, 1);
    let (mut lo, mut hi) = ([0.0], [0.0]);
    assert_eq!(
        mm.level(&[1.0], &p, &mut lo, &mut hi).status,
        Status::Infeasible
    );
    // A NaN scale is refused.
    let p = myofmu::solver::Problem::new(1, 1, &[2.0], &[1.0], &[0.0], &[1.0]);
    assert_eq!(
        mm.level(&[f64::NAN], &p, &mut lo, &mut hi).status,
        Status::InvalidInput
    );
}
