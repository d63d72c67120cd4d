//! Segmented quintic Bezier curves as opensim-core builds and evaluates them
//! (`OpenSim/Common/SegmentedQuinticBezierToolkit.cpp`, `SmoothSegmentedFunction.cpp`; Millard
//! et al. 2013, J Biomech Eng 135(2), appendix): each segment a "C-shaped corner" between two
//! points with given slopes, x(u) and y(u) quintic in u in [0, 1]; y(x) by solving x(u) = x for
//! u; outside the curve's domain the line through its end point with its end slope.
//!
//! Built once ([`SmoothSegmented::new`]), immutable, `Copy`; evaluation allocates nothing.
//! The polynomials are evaluated in the same form and order as opensim-core's so the values
//! agree with OpenSim's to round-off.

/// The most segments any of Millard's curves has (the active force-length curve's five).
pub const MAX_SEGMENTS: usize = 5;

/// The tolerance on x of the solve for u (opensim-core's `UTOL`, 100 machine epsilons).
const UTOL: f64 = f64::EPSILON * 1e2;

/// The six x and six y control points of one quintic Bezier segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    pub x: [f64; 6],
    pub y: [f64; 6],
}

/// opensim-core's `scaleCurviness`: a curviness in [0, 1] to the control-point fraction
/// [0.1, 0.9] (a fraction of 0 or 1 would give a segment with a vanishing dx/du).
pub fn scale_curviness(curviness: f64) -> f64 {
    0.1 + 0.8 * curviness
}

/// The control points of the corner from (x0, y0) with slope dydx0 to (x1, y1) with slope
/// dydx1 (`calcQuinticBezierCornerControlPoints`): the two end tangents meet at (xC, yC); the
/// inner control points sit the fraction `c` of the way from each end towards it, doubled, so
/// the curve's slope and curvature at the ends are the lines' and zero.
pub fn corner(
    x0: f64,
    y0: f64,
    dydx0: f64,
    x1: f64,
    y1: f64,
    dydx1: f64,
    c: f64,
) -> Result<Corner, String> {
    if !(0.0..=1.0).contains(&c) {
        return Err(format!("Bezier corner: curviness {c} is not in [0, 1]"));
    }
    let root_eps = f64::EPSILON.sqrt();
    let xc = if (dydx0 - dydx1).abs() > root_eps {
        (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
    } else {
        (x1 + x0) / 2.0
    };
    let yc = (xc - x1) * dydx1 + y1;
    let (xcx0, ycy0, xcx1, ycy1) = (xc - x0, yc - y0, xc - x1, yc - y1);
    let (x0x1, y0y1) = (x1 - x0, y1 - y0);
    let a = xcx0 * xcx0 + ycy0 * ycy0;
    let b = xcx1 * xcx1 + ycy1 * ycy1;
    let d = x0x1 * x0x1 + y0y1 * y0y1;
    // The tangents' intersection must lie between the ends: the chord is the longest side.
    if !(d > a && d > b) {
        return Err(format!(
            "Bezier corner from ({x0}, {y0}) slope {dydx0} to ({x1}, {y1}) slope {dydx1}: \
             the tangents do not meet in a C-shaped corner"
        ));
    }
    let x0m = x0 + c * xcx0;
    let y0m = y0 + c * ycy0;
    let x1m = x1 + c * xcx1;
    let y1m = y1 + c * ycy1;
    Ok(Corner {
        x: [x0, x0m, x0m, x1m, x1m, x1],
        y: [y0, y0m, y0m, y1m, y1m, y1],
    })
}

/// The quintic Bezier polynomial with control points `p` at `u`
/// (`calcQuinticBezierCurveDerivU`, order 0, in its expanded form).
#[inline]
pub fn bezier_value(u: f64, p: &[f64; 6]) -> f64 {
    let u4 = u;
    let u3 = u4 * u;
    let u2 = u3 * u;
    let u1 = u2 * u;
    let u0 = u1 * u;
    let t2 = u1 * 5.0;
    let t3 = u2 * 10.0;
    let t4 = u3 * 10.0;
    let t5 = u4 * 5.0;
    let t9 = u0 * 5.0;
    let t10 = u1 * 20.0;
    let t11 = u2 * 30.0;
    let t15 = u0 * 10.0;
    p[0] * (-u0 + t2 - t3 + t4 - t5 + 1.0)
        + p[1] * (t9 - t10 + t11 + u3 * (-20.0) + t5)
        + p[2] * (-t15 + u1 * 30.0 - t11 + t4)
        + p[3] * (t15 - t10 + t3)
        + p[4] * (-t9 + t2)
        + p[5] * u0
}

/// d(bezier_value)/du (`calcQuinticBezierCurveDerivU`, order 1).
#[inline]
pub fn bezier_du(u: f64, p: &[f64; 6]) -> f64 {
    let t1 = u * u;
    let t2 = t1 * t1;
    let t4 = t1 * u;
    let t5 = t4 * 20.0;
    let t6 = t1 * 30.0;
    let t7 = u * 20.0;
    let t10 = t2 * 25.0;
    let t11 = t4 * 80.0;
    let t12 = t1 * 90.0;
    let t16 = t2 * 50.0;
    p[0] * (t2 * (-5.0) + t5 - t6 + t7 - 5.0)
        + p[1] * (t10 - t11 + t12 + u * (-40.0) + 5.0)
        + p[2] * (-t16 + t4 * 120.0 - t12 + t7)
        + p[3] * (t16 - t11 + t6)
        + p[4] * (-t10 + t5)
        + p[5] * t2 * 5.0
}

/// u in [0, 1] with x(u) = `x` on one segment whose x control points `px` increase: Newton's
/// method from the linear guess until |x(u) - x| <= [`UTOL`] (opensim-core's `calcU` criterion;
/// it starts from a spline fit of u(x) instead, which only changes the iteration count),
/// bisection of the bracket whenever a step would leave it.
fn solve_u(x: f64, px: &[f64; 6]) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let span = px[5] - px[0];
    let mut u = if span > 0.0 {
        ((x - px[0]) / span).clamp(0.0, 1.0)
    } else {
        0.5
    };
    for _ in 0..200 {
        let f = bezier_value(u, px) - x;
        if f.abs() <= UTOL {
            break;
        }
        if f > 0.0 {
            hi = u;
        } else {
            lo = u;
        }
        let df = bezier_du(u, px);
        let next = u - f / df;
        u = if df > 0.0 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= f64::EPSILON {
            break;
        }
    }
    u
}

/// opensim-core's `SmoothSegmentedFunction` (value and first derivative): up to
/// [`MAX_SEGMENTS`] Bezier segments over [x0, x1], linear beyond with the end values and slopes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothSegmented {
    n: usize,
    px: [[f64; 6]; MAX_SEGMENTS],
    py: [[f64; 6]; MAX_SEGMENTS],
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    dydx0: f64,
    dydx1: f64,
}

impl SmoothSegmented {
    /// The curve of `segments` (consecutive, each starting where the last ends), over [x0, x1]
    /// with values y0, y1 and slopes dydx0, dydx1 at its ends for the extrapolation.
    pub fn new(segments: &[Corner], ends: [[f64; 3]; 2]) -> Self {
        assert!(
            !segments.is_empty() && segments.len() <= MAX_SEGMENTS,
            "a smooth segmented curve has 1 to {MAX_SEGMENTS} segments, not {}",
            segments.len()
        );
        let mut px = [[0.0; 6]; MAX_SEGMENTS];
        let mut py = [[0.0; 6]; MAX_SEGMENTS];
        for (k, s) in segments.iter().enumerate() {
            px[k] = s.x;
            py[k] = s.y;
        }
        let [[x0, y0, dydx0], [x1, y1, dydx1]] = ends;
        SmoothSegmented {
            n: segments.len(),
            px,
            py,
            x0,
            x1,
            y0,
            y1,
            dydx0,
            dydx1,
        }
    }

    /// [x0, x1], where the Bezier segments are (`getCurveDomain`).
    pub fn domain(&self) -> [f64; 2] {
        [self.x0, self.x1]
    }

    /// The segments' control points, x and y.
    pub fn segments(&self) -> impl Iterator<Item = Corner> + '_ {
        (0..self.n).map(|k| Corner {
            x: self.px[k],
            y: self.py[k],
        })
    }

    /// The segment holding `x` (`calcIndex`: the first with x0 <= x < x5, or the last at its
    /// end), None outside them.
    fn index(&self, x: f64) -> Option<usize> {
        (0..self.n)
            .find(|&k| x >= self.px[k][0] && x < self.px[k][5])
            .or_else(|| (x == self.px[self.n - 1][5]).then_some(self.n - 1))
    }

    /// y(x) and dy/dx (`calcValueAndFirstDerivative`); NaN for a NaN `x`.
    #[inline]
    pub fn value_and_derivative(&self, x: f64) -> (f64, f64) {
        if x < self.x0 {
            return (self.y0 + self.dydx0 * (x - self.x0), self.dydx0);
        }
        if x > self.x1 {
            return (self.y1 + self.dydx1 * (x - self.x1), self.dydx1);
        }
        let Some(k) = self.index(x) else {
            return (f64::NAN, f64::NAN);
        };
        let u = solve_u(x, &self.px[k]);
        let y = bezier_value(u, &self.py[k]);
        let dydx = bezier_du(u, &self.py[k]) / bezier_du(u, &self.px[k]);
        (y, dydx)
    }

    /// y(x).
    #[inline]
    pub fn value(&self, x: f64) -> f64 {
        self.value_and_derivative(x).0
    }

    /// dy/dx at x.
    #[inline]
    pub fn derivative(&self, x: f64) -> f64 {
        self.value_and_derivative(x).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corner_keeps_its_ends_and_end_slopes() {
        let c = corner(0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 0.5).unwrap();
        let f = SmoothSegmented::new(&[c], [[0.0, 0.0, 0.0], [1.0, 1.0, 3.0]]);
        let (y0, s0) = f.value_and_derivative(0.0);
        let (y1, s1) = f.value_and_derivative(1.0);
        assert_eq!((y0, s0), (0.0, 0.0));
        assert!(
            (y1 - 1.0).abs() < 1e-15 && (s1 - 3.0).abs() < 1e-12,
            "{y1} {s1}"
        );
        // Beyond the ends: the lines.
        assert_eq!(f.value_and_derivative(-1.0), (0.0, 0.0));
        assert_eq!(f.value_and_derivative(2.0), (4.0, 3.0));
        assert!(f.value(f64::NAN).is_nan());
    }

    #[test]
    fn the_solve_for_u_inverts_x_of_u() {
        let c = corner(0.0, 0.0, 0.2, 2.0, 1.0, 5.0, scale_curviness(0.75)).unwrap();
        for k in 0..=1000 {
            let u = k as f64 / 1000.0;
            let x = bezier_value(u, &c.x);
            let back = solve_u(x, &c.x);
            assert!((bezier_value(back, &c.x) - x).abs() <= UTOL, "u {u}");
        }
    }

    #[test]
    fn the_slope_is_the_derivative_of_the_value() {
        let c = corner(0.0, 0.0, 0.2, 2.0, 1.0, 5.0, scale_curviness(0.3)).unwrap();
        let f = SmoothSegmented::new(&[c], [[0.0, 0.0, 0.2], [2.0, 1.0, 5.0]]);
        let h = 1e-6;
        for k in 1..200 {
            let x = k as f64 / 100.0;
            let fd = (f.value(x + h) - f.value(x - h)) / (2.0 * h);
            assert!((fd - f.derivative(x)).abs() < 1e-6, "x {x}");
        }
    }

    #[test]
    fn corners_that_are_no_c_shape_are_refused() {
        // Both slopes steeper than the chord on the same side: the tangents meet outside.
        assert!(corner(0.0, 0.0, 2.0, 1.0, 1.0, 3.0, 0.5).is_err());
        assert!(corner(0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 1.5).is_err());
    }
}
