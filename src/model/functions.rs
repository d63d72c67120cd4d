//! OpenSim functions of one variable, evaluated with their first two derivatives, as the
//! joint transforms and moving path points of the Delp 1990 leg use them.
use serde::{Deserialize, Serialize};

/// SIMM's `TINY_NUMBER` (smallest knot spacing) and `ROUNDOFF_ERROR` (end-point snap).
const TINY: f64 = 1e-7;
const ROUNDOFF: f64 = 2e-13;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type")]
pub enum Function {
    Constant {
        value: f64,
    },
    /// `slope * x + intercept` (OpenSim's LinearFunction coefficients, in that order).
    Linear {
        slope: f64,
        intercept: f64,
    },
    /// OpenSim's SimmSpline: a cubic spline whose end third derivatives come from divided
    /// differences (SIMM's `calc_natural_spline`), linear outside the knots.
    SimmSpline(Spline),
    /// `scale * function(x)`.
    Multiplier {
        scale: f64,
        function: Box<Function>,
    },
    /// `c[0] x^n + c[1] x^(n-1) + ... + c[n]` (highest order first, as SimTK).
    Polynomial {
        coefficients: Vec<f64>,
    },
    /// `function(coupler(x))`: a transform of a coordinate that a CoordinateCouplerConstraint
    /// makes a function of another (OpenSim's `scale_factor * f(q_independent)`, the
    /// coupler, gives the dependent coordinate; Seth et al. 2011).
    Coupled {
        function: Box<Function>,
        coupler: Box<Function>,
    },
}

/// Value, first and second derivative at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Eval {
    pub f: f64,
    pub df: f64,
    pub ddf: f64,
}

impl Function {
    /// Finite coefficients within 10^4 (what a joint or path function of a human leg uses, by
    /// far: gait2392's are below 10), and a spline as [`Spline::new`] requires (a hand-edited
    /// data file or a foreign importer may give anything).
    pub fn validate(&self) -> Result<(), String> {
        let finite = |v: &[f64]| {
            v.iter()
                .all(|x| x.is_finite() && x.abs() <= 1e4)
                .then_some(())
                .ok_or_else(|| "a function coefficient is not finite or beyond 10^4".to_string())
        };
        match self {
            Function::Constant { value } => finite(&[*value]),
            Function::Linear { slope, intercept } => finite(&[*slope, *intercept]),
            Function::SimmSpline(s) => {
                finite(&s.x)?;
                finite(&s.y)?;
                Spline::new(s.x.clone(), s.y.clone()).map(|_| ())
            }
            Function::Multiplier { scale, function } => {
                finite(&[*scale])?;
                function.validate()
            }
            Function::Polynomial { coefficients } if coefficients.is_empty() => {
                Err("a polynomial without coefficients".into())
            }
            Function::Polynomial { coefficients } => finite(coefficients),
            Function::Coupled { function, coupler } => {
                function.validate()?;
                coupler.validate()
            }
        }
    }

    pub fn eval(&self, x: f64) -> Eval {
        match self {
            Function::Constant { value } => Eval {
                f: *value,
                df: 0.0,
                ddf: 0.0,
            },
            Function::Linear { slope, intercept } => Eval {
                f: slope * x + intercept,
                df: *slope,
                ddf: 0.0,
            },
            Function::SimmSpline(s) => s.eval(x),
            Function::Multiplier { scale, function } => {
                let e = function.eval(x);
                Eval {
                    f: scale * e.f,
                    df: scale * e.df,
                    ddf: scale * e.ddf,
                }
            }
            Function::Polynomial { coefficients } => {
                // Horner for the value and both derivatives at once.
                let (mut f, mut df, mut ddf) = (0.0, 0.0, 0.0);
                for &c in coefficients {
                    ddf = ddf * x + 2.0 * df;
                    df = df * x + f;
                    f = f * x + c;
                }
                Eval { f, df, ddf }
            }
            Function::Coupled { function, coupler } => {
                // The chain rule to second order.
                let g = coupler.eval(x);
                let e = function.eval(g.f);
                Eval {
                    f: e.f,
                    df: e.df * g.df,
                    ddf: e.ddf * g.df * g.df + e.df * g.ddf,
                }
            }
        }
    }

    pub fn value(&self, x: f64) -> f64 {
        self.eval(x).f
    }

    pub fn is_constant(&self) -> bool {
        match self {
            Function::Constant { .. } => true,
            Function::Multiplier { function, .. } => function.is_constant(),
            Function::Coupled { function, coupler } => {
                function.is_constant() || coupler.is_constant()
            }
            _ => false,
        }
    }
}

/// Knots and the cubic coefficients `y + b dx + c dx^2 + d dx^3` on each interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spline {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    #[serde(skip)]
    coef: Vec<[f64; 3]>,
}

impl Spline {
    /// Builds the spline; knots must be increasing and at least two.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Spline, String> {
        if x.len() != y.len() {
            return Err(format!("{} x values but {} y values", x.len(), y.len()));
        }
        if x.len() < 2 {
            return Err("a SimmSpline needs at least two points".into());
        }
        if x.windows(2).any(|w| w[1] <= w[0]) || x.iter().chain(&y).any(|v| !v.is_finite()) {
            return Err("SimmSpline x values must be finite and increasing".into());
        }
        let coef = simm_coefficients(&x, &y);
        Ok(Spline { x, y, coef })
    }

    /// Restores the coefficients after deserialisation (they are not stored).
    pub fn rebuild(&mut self) {
        self.coef = simm_coefficients(&self.x, &self.y);
    }

    pub fn eval(&self, x: f64) -> Eval {
        let n = self.x.len();
        let (x0, xn) = (self.x[0], self.x[n - 1]);
        // Linear outside the knots with the end slopes, as SimmSpline.
        if x < x0 {
            let b = self.coef[0][0];
            return Eval {
                f: self.y[0] + (x - x0) * b,
                df: b,
                ddf: 0.0,
            };
        }
        if x > xn {
            let b = self.coef[n - 1][0];
            return Eval {
                f: self.y[n - 1] + (x - xn) * b,
                df: b,
                ddf: 0.0,
            };
        }
        if (x - x0).abs() <= ROUNDOFF {
            let [b, c, _] = self.coef[0];
            return Eval {
                f: self.y[0],
                df: b,
                ddf: 2.0 * c,
            };
        }
        if (x - xn).abs() <= ROUNDOFF {
            let [b, c, _] = self.coef[n - 1];
            return Eval {
                f: self.y[n - 1],
                df: b,
                ddf: 2.0 * c,
            };
        }
        // Interval k with x[k] <= x <= x[k+1] (the first such, as SimmSpline's search).
        let k = match self.x.partition_point(|&xk| xk < x) {
            0 => 0,
            i => (i - 1).min(n - 2),
        };
        let [b, c, d] = self.coef[k];
        let dx = x - self.x[k];
        Eval {
            f: self.y[k] + dx * (b + dx * (c + dx * d)),
            df: b + dx * (2.0 * c + 3.0 * dx * d),
            ddf: 2.0 * c + 6.0 * dx * d,
        }
    }
}

/// SIMM's spline coefficients: a tridiagonal system for the second derivatives with end
/// conditions that match the third derivative of the cubic through the four end points.
fn simm_coefficients(x: &[f64], y: &[f64]) -> Vec<[f64; 3]> {
    let n = x.len();
    if n == 2 {
        let s = (y[1] - y[0]) / (x[1] - x[0]).max(TINY);
        return vec![[s, 0.0, 0.0]; 2];
    }
    let (nm1, nm2) = (n - 1, n - 2);
    let h: Vec<f64> = (0..nm1).map(|i| (x[i + 1] - x[i]).max(TINY)).collect();
    let mut diag = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    let mut off = h.clone();
    off.push(0.0);
    rhs[1] = (y[1] - y[0]) / h[0];
    for i in 1..nm1 {
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        rhs[i + 1] = (y[i + 1] - y[i]) / h[i];
        rhs[i] = rhs[i + 1] - rhs[i];
    }
    diag[0] = -h[0];
    diag[nm1] = -h[nm2];
    rhs[0] = 0.0;
    rhs[nm1] = 0.0;
    if n > 3 {
        let d31 = (x[3] - x[1]).max(TINY);
        let d20 = (x[2] - x[0]).max(TINY);
        let d1 = (x[nm1] - x[n - 3]).max(TINY);
        let d2 = (x[nm2] - x[n - 4]).max(TINY);
        let d30 = (x[3] - x[0]).max(TINY);
        let d3 = (x[nm1] - x[n - 4]).max(TINY);
        rhs[0] = (rhs[2] / d31 - rhs[1] / d20) * h[0] * h[0] / d30;
        rhs[nm1] = -(rhs[nm2] / d1 - rhs[n - 3] / d2) * h[nm2] * h[nm2] / d3;
    }
    for i in 1..n {
        let t = off[i - 1] / diag[i - 1];
        diag[i] -= t * off[i - 1];
        rhs[i] -= t * rhs[i - 1];
    }
    let mut c = rhs;
    c[nm1] /= diag[nm1];
    for i in (0..nm1).rev() {
        c[i] = (c[i] - off[i] * c[i + 1]) / diag[i];
    }
    let mut out = vec![[0.0; 3]; n];
    out[nm1][0] = (y[nm1] - y[nm2]) / h[nm2] + h[nm2] * (c[nm2] + 2.0 * c[nm1]);
    for i in 0..nm1 {
        out[i] = [
            (y[i + 1] - y[i]) / h[i] - h[i] * (c[i + 1] + 2.0 * c[i]),
            3.0 * c[i],
            (c[i + 1] - c[i]) / h[i],
        ];
    }
    out[nm1][1] = 3.0 * c[nm1];
    out[nm1][2] = out[nm2][2];
    out
}

/// Rebuilds every spline's coefficients inside a function tree after deserialisation.
pub(crate) fn rebuild(f: &mut Function) {
    match f {
        Function::SimmSpline(s) => s.rebuild(),
        Function::Multiplier { function, .. } => rebuild(function),
        Function::Coupled { function, coupler } => {
            rebuild(function);
            rebuild(coupler);
        }
        _ => {}
    }
}

#[cfg(test)]
// Knot values are the model's own numbers, not approximations of constants.
#[allow(clippy::approx_constant)]
mod tests {
    use super::*;

    fn num_deriv(f: &Function, x: f64) -> (f64, f64) {
        let h = 1e-5;
        let (a, b, c) = (f.value(x - h), f.value(x), f.value(x + h));
        ((c - a) / (2.0 * h), (c - 2.0 * b + a) / (h * h))
    }

    #[test]
    fn constant_linear_multiplier_polynomial() {
        let c = Function::Constant { value: 2.5 };
        assert_eq!(
            c.eval(7.0),
            Eval {
                f: 2.5,
                df: 0.0,
                ddf: 0.0
            }
        );
        let l = Function::Linear {
            slope: -2.0,
            intercept: 0.5,
        };
        assert_eq!(
            l.eval(3.0),
            Eval {
                f: -5.5,
                df: -2.0,
                ddf: 0.0
            }
        );
        let m = Function::Multiplier {
            scale: 3.0,
            function: Box::new(l.clone()),
        };
        assert_eq!(
            m.eval(3.0),
            Eval {
                f: -16.5,
                df: -6.0,
                ddf: 0.0
            }
        );
        // 2x^3 - x + 4 at x = 1.5: 6.75 - 1.5 + 4; 6x^2 - 1; 12x.
        let p = Function::Polynomial {
            coefficients: vec![2.0, 0.0, -1.0, 4.0],
        };
        let e = p.eval(1.5);
        assert!((e.f - 9.25).abs() < 1e-12 && (e.df - 12.5).abs() < 1e-12);
        assert!((e.ddf - 18.0).abs() < 1e-12);
        assert!(
            !m.is_constant()
                && Function::Multiplier {
                    scale: 2.0,
                    function: Box::new(c)
                }
                .is_constant()
        );
    }

    #[test]
    fn spline_interpolates_and_reproduces_cubics() {
        // The SIMM end conditions match third derivatives of the end cubics, so a cubic
        // polynomial is reproduced exactly, which a natural spline would not do.
        let xs: Vec<f64> = vec![-2.0, -1.3, -0.2, 0.4, 1.1, 2.0];
        let p = |x: f64| 0.3 * x * x * x - x * x + 0.5 * x - 1.0;
        let s = Spline::new(xs.clone(), xs.iter().map(|&x| p(x)).collect()).unwrap();
        for i in 0..=100 {
            let x = -2.0 + 4.0 * i as f64 / 100.0;
            let e = s.eval(x);
            assert!((e.f - p(x)).abs() < 1e-12, "value at {x}");
            assert!(
                (e.df - (0.9 * x * x - 2.0 * x + 0.5)).abs() < 1e-10,
                "slope at {x}"
            );
            assert!((e.ddf - (1.8 * x - 2.0)).abs() < 1e-9, "curvature at {x}");
        }
    }

    #[test]
    fn spline_ends_and_extrapolation() {
        // A knee translation spline of gait2392.
        let x = vec![
            -2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344,
            0.337395, 0.490178, 1.52146, 2.0944,
        ];
        let y = vec![
            -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435,
            -0.005574, -0.005435, -0.00525,
        ];
        let s = Function::SimmSpline(Spline::new(x.clone(), y.clone()).unwrap());
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.value(*xi) - yi).abs() < 1e-15);
        }
        // Continuity of value and slope across every interior knot.
        for &xi in &x[1..x.len() - 1] {
            let (a, b) = (s.eval(xi - 1e-9), s.eval(xi + 1e-9));
            assert!((a.f - b.f).abs() < 1e-10 && (a.df - b.df).abs() < 1e-6);
        }
        // Derivatives agree with finite differences inside.
        for &xt in &[-1.9, -0.5, 0.0, 0.3, 1.0, 2.0] {
            let e = s.eval(xt);
            let (d1, d2) = num_deriv(&s, xt);
            assert!((e.df - d1).abs() < 1e-7, "slope at {xt}");
            assert!((e.ddf - d2).abs() < 1e-3, "curvature at {xt}");
        }
        // Outside: linear with the end slope, zero curvature, continuous at the end.
        let end = s.eval(2.0944);
        let out = s.eval(2.5944);
        assert!((out.f - (end.f + 0.5 * end.df)).abs() < 1e-15);
        assert_eq!((out.df, out.ddf), (end.df, 0.0));
        let start = s.eval(-2.0944);
        let before = s.eval(-3.0944);
        assert!((before.f - (start.f - start.df)).abs() < 1e-15);
        // Exactly at the ends: the knot values.
        assert_eq!(start.f, -0.0032);
        assert_eq!(end.f, -0.00525);
    }

    #[test]
    fn two_and_three_point_splines() {
        let s2 = Spline::new(vec![-2.0944, 2.0944], vec![-0.0146, -0.0146]).unwrap();
        assert_eq!(
            s2.eval(0.3),
            Eval {
                f: -0.0146,
                df: 0.0,
                ddf: 0.0
            }
        );
        let s2 = Spline::new(vec![0.0, 2.0], vec![1.0, 2.0]).unwrap();
        assert!((s2.eval(0.5).f - 1.25).abs() < 1e-15 && (s2.eval(3.0).f - 2.5).abs() < 1e-15);
        // Three points: end conditions are zero third-derivative differences; interpolates.
        let s3 = Spline::new(vec![0.0, 1.0, 3.0], vec![0.0, 1.0, 0.0]).unwrap();
        for (x, y) in [(0.0, 0.0), (1.0, 1.0), (3.0, 0.0)] {
            assert!((s3.eval(x).f - y).abs() < 1e-14);
        }
        assert!(Spline::new(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(Spline::new(vec![0.0], vec![1.0]).is_err());
    }

    #[test]
    fn serde_round_trip_rebuilds_coefficients() {
        let s = Function::SimmSpline(
            Spline::new(vec![0.0, 1.0, 2.0, 4.0], vec![0.0, 1.0, 0.5, 2.0]).unwrap(),
        );
        let mut back: Function = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        rebuild(&mut back);
        assert_eq!(back.eval(1.7), s.eval(1.7));
    }
}
