//! Deterministic synthetic problems of the leg's shape, for the solver's tests and benches,
//! and the one random generator of the tests (the fuzz targets draw from it too): no `rand`
//! dependency, a SplitMix64 generator is enough and keeps sequences reproducible. (It was
//! `myofmu::solver::testgen`; only tests and benches used it, so the FMU no longer carries it.)
//!
//! Scaling follows the model: columns are moment arm (±0.005–0.08 m) times maximum isometric
//! force (100–3000 N) on 1–3 consecutive coordinates, activations boxed in [0, 1] with unit
//! weight, one reserve actuator per coordinate (identity column, weight 1, large box), and
//! joint torques `b` up to ±200 N m.

use myofmu::solver::{Disk, Problem};

/// SplitMix64.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }

    /// Uniform integer in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.uniform() * n as f64) as usize % n.max(1)
    }

    pub fn sign(&mut self) -> f64 {
        if self.next_u64() & 1 == 0 {
            1.0
        } else {
            -1.0
        }
    }

    /// True with probability p.
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// An element of `v` (not empty), uniformly.
    pub fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }

    /// A value a hostile or careless caller might send: NaN, infinities, huge, tiny, zero.
    pub fn nasty(&mut self) -> f64 {
        *self.pick(&[
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            -1e300,
            f64::MIN_POSITIVE,
            -0.0,
            0.0,
            1e20,
            -1e20,
        ])
    }
}

/// Shape and scaling of a synthetic problem.
#[derive(Clone, Copy, Debug)]
pub struct LegShape {
    /// Equality rows (leg coordinates).
    pub m: usize,
    pub muscles: usize,
    /// One identity-column reserve per coordinate.
    pub reserves: bool,
    /// Reserve box `[-reserve_bound, reserve_bound]` (N m, optimal force 1).
    pub reserve_bound: f64,
    /// `|b_j|` drawn up to this (N m).
    pub torque_max: f64,
}

impl Default for LegShape {
    fn default() -> Self {
        LegShape {
            m: 7,
            muscles: 43,
            reserves: true,
            reserve_bound: 1000.0,
            torque_max: 200.0,
        }
    }
}

/// An owned problem; borrow it as a [`Problem`] with [`LegProblem::view`].
#[derive(Clone, Debug)]
pub struct LegProblem {
    pub m: usize,
    pub n: usize,
    pub muscles: usize,
    /// Column-major `m × n`.
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub weights: Vec<f64>,
    /// A pad's pair of tangential fractions in the friction disk ([`LegProblem::add_pad`]).
    pub disk: Option<Disk>,
}

impl LegProblem {
    pub fn view(&self) -> Problem<'_> {
        Problem::new(self.m, self.n, &self.a, &self.b, &self.lower, &self.upper)
            .with_disk(self.disk)
    }

    /// Appends a pad: two dense columns of entries up to `column` (N m per unit fraction:
    /// the normal force times the foot's Jacobian), weight `weight`, in the disk of radius
    /// `radius` (their box its bounding box); and adds to `b` the pad's torque at
    /// tangential fractions `push` times the radius in a random direction, so that with
    /// `push > 1` friction tends to bind.
    pub fn add_pad(&mut self, rng: &mut Rng, column: f64, radius: f64, weight: f64, push: f64) {
        let m = self.m;
        let first = self.n;
        let theta = rng.range(0.0, std::f64::consts::TAU);
        let u = [push * radius * theta.cos(), push * radius * theta.sin()];
        for uk in u {
            let col: Vec<f64> = (0..m)
                .map(|_| rng.sign() * rng.range(0.1, 1.0) * column)
                .collect();
            for (bj, a) in self.b.iter_mut().zip(&col) {
                *bj += a * uk;
            }
            self.a.extend(col);
            self.lower.push(-radius);
            self.upper.push(radius);
            self.weights.push(weight);
        }
        self.n += 2;
        self.disk = Some(Disk { first, radius });
    }

    pub fn random(rng: &mut Rng, shape: LegShape) -> Self {
        let m = shape.m;
        let nr = if shape.reserves { m } else { 0 };
        let n = shape.muscles + nr;
        let mut a = vec![0.0; m * n];
        for i in 0..shape.muscles {
            let span = 1 + rng.below(3.min(m));
            let first = rng.below(m + 1 - span);
            // Log-uniform maximum force: many small muscles, a few large ones.
            let fmax = 100.0 * 30f64.powf(rng.uniform());
            for j in first..first + span {
                a[i * m + j] = rng.sign() * rng.range(0.005, 0.08) * fmax;
            }
        }
        for j in 0..nr {
            a[(shape.muscles + j) * m + j] = 1.0;
        }
        let mut lower = vec![0.0; n];
        let mut upper = vec![1.0; n];
        for i in shape.muscles..n {
            lower[i] = -shape.reserve_bound;
            upper[i] = shape.reserve_bound;
        }
        let b = (0..m)
            .map(|_| rng.sign() * rng.range(0.0, shape.torque_max))
            .collect();
        LegProblem {
            m,
            n,
            muscles: shape.muscles,
            a,
            b,
            lower,
            upper,
            weights: vec![1.0; n],
            disk: None,
        }
    }

    /// Replaces `b` by `A x0` for an `x0` drawn inside the box, so the problem is feasible even
    /// without reserves.
    pub fn make_feasible(&mut self, rng: &mut Rng) {
        let m = self.m;
        self.b.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.n {
            let (l, u) = (self.lower[i].max(-1e3), self.upper[i].min(1e3));
            let xi = rng.range(l, u);
            for j in 0..m {
                self.b[j] += self.a[i * m + j] * xi;
            }
        }
    }
}

/// A slowly varying sequence (as successive FMU steps): `A` entries scaled by
/// `1 + amp_a·sin(ω k + φ_ij)` and `b_j = b0_j + amp_b·sin(ω_j k + φ_j)`.
#[derive(Clone, Debug)]
pub struct LegSequence {
    pub base: LegProblem,
    phase_a: Vec<f64>,
    phase_b: Vec<f64>,
    freq_b: Vec<f64>,
    pub omega: f64,
    pub amp_a: f64,
    pub amp_b: f64,
}

impl LegSequence {
    pub fn new(rng: &mut Rng, shape: LegShape, omega: f64) -> Self {
        let mut base = LegProblem::random(rng, shape);
        // Centre the torques so the sinusoid keeps |b| within the shape's range.
        base.b.iter_mut().for_each(|v| *v *= 0.5);
        let phase_a = (0..base.a.len())
            .map(|_| rng.range(0.0, std::f64::consts::TAU))
            .collect();
        let phase_b = (0..base.m)
            .map(|_| rng.range(0.0, std::f64::consts::TAU))
            .collect();
        let freq_b = (0..base.m).map(|_| rng.range(0.5, 1.5)).collect();
        LegSequence {
            base,
            phase_a,
            phase_b,
            freq_b,
            omega,
            amp_a: 0.1,
            amp_b: 0.5 * shape.torque_max,
        }
    }

    /// Writes step `k` into `out` (same shape as `base`), allocation-free.
    pub fn step_into(&self, k: usize, out: &mut LegProblem) {
        let tk = self.omega * k as f64;
        for ((o, a0), ph) in out.a.iter_mut().zip(&self.base.a).zip(&self.phase_a) {
            *o = a0 * (1.0 + self.amp_a * (tk + ph).sin());
        }
        for j in 0..self.base.m {
            out.b[j] = self.base.b[j] + self.amp_b * (tk * self.freq_b[j] + self.phase_b[j]).sin();
        }
    }
}
