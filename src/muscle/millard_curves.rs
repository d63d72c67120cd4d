//! The four curves of OpenSim's `Millard2012EquilibriumMuscle` as opensim-core's
//! `SmoothSegmentedFunctionFactory` builds them from their parameters (Millard et al. 2013,
//! J Biomech Eng 135(2); `OpenSim/Common/SmoothSegmentedFunctionFactory.cpp`): active
//! force-length, force-velocity (and its inverse), fiber (passive) force-length and tendon force-length, each a
//! [`SmoothSegmented`] of quintic Bezier corners. Lengths in optimal fiber (tendon slack)
//! lengths, velocities in `max_contraction_velocity * optimal_fiber_length`, forces in
//! `max_isometric_force`. Each builder checks its parameters as the factory does.
use super::bezier::{corner, scale_curviness, Corner, SmoothSegmented};

/// Err naming the curve unless `ok`; the message is only formatted for an error, so a valid
/// curve is built without allocating.
fn check(ok: bool, curve: &str, what: impl std::fmt::Display) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("{curve}: {what}"))
    }
}

/// `createFiberActiveForceLengthCurve(x0, x1, x2, x3, ylow, dydx, curviness)`: zero slope
/// at `ylow` from `x0`, a steep ascending limb to the shallow one of slope `dydx` from `x1`,
/// the plateau 1 at `x2`, the descending limb to `ylow` at `x3`; five corners.
pub fn active_force_length(
    x: [f64; 4],
    ylow: f64,
    dydx: f64,
    curviness: f64,
) -> Result<SmoothSegmented, String> {
    let name = "ActiveForceLengthCurve";
    let [x0, x1, x2, x3] = x;
    let root_eps = f64::EPSILON.sqrt();
    check(
        x0 >= 0.0 && x1 > x0 + root_eps && x2 > x1 + root_eps && x3 > x2 + root_eps,
        name,
        "this must be true: 0 < lce0 < lce1 < lce2 < lce3",
    )?;
    check(ylow >= 0.0, name, "minimum_value must be >= 0")?;
    let upper = (1.0 - ylow) / (x2 - x1);
    check(
        dydx >= 0.0 && dydx < upper,
        name,
        format_args!("shallow_ascending_slope must be in [0, {upper})"),
    )?;
    check(
        (0.0..=1.0).contains(&curviness),
        name,
        "curviness must be in [0, 1]",
    )?;
    let c = scale_curviness(curviness);
    // Half the width of the sarcomere's plateau (Millard et al. 2013 after Gollapudi & Lin 2009).
    let x_delta = 0.05 * x2;
    let xs = x2 - x_delta;
    let (y0, dydx0) = (0.0, 0.0);
    let y1 = 1.0 - dydx * (xs - x1);
    let dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
    let x01 = x0 + 0.5 * (x1 - x0);
    let y01 = y0 + 0.5 * (y1 - y0);
    let x1s = x1 + 0.5 * (xs - x1);
    let y1s = y1 + 0.5 * (1.0 - y1);
    let dydx1s = dydx;
    let (y2, dydx2, y3, dydx3) = (1.0, 0.0, 0.0, 0.0);
    let x23 = (x2 + x_delta) + 0.5 * (x3 - (x2 + x_delta));
    let y23 = y2 + 0.5 * (y3 - y2);
    let dydx23 = (y3 - y2) / ((x3 - x_delta) - (x2 + x_delta));
    let p = [
        corner(x0, ylow, dydx0, x01, y01, dydx01, c)?,
        corner(x01, y01, dydx01, x1s, y1s, dydx1s, c)?,
        corner(x1s, y1s, dydx1s, x2, y2, dydx2, c)?,
        corner(x2, y2, dydx2, x23, y23, dydx23, c)?,
        corner(x23, y23, dydx23, x3, ylow, dydx3, c)?,
    ];
    Ok(SmoothSegmented::new(&p, [[x0, ylow, 0.0], [x3, ylow, 0.0]]))
}

/// The force-velocity curve's shape (`createFiberForceVelocityCurve`'s arguments, OpenSim's
/// ForceVelocityCurve property names).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceVelocityShape {
    pub max_eccentric_velocity_force_multiplier: f64,
    pub concentric_slope_at_vmax: f64,
    pub concentric_slope_near_vmax: f64,
    pub isometric_slope: f64,
    pub eccentric_slope_at_vmax: f64,
    pub eccentric_slope_near_vmax: f64,
    pub concentric_curviness: f64,
    pub eccentric_curviness: f64,
}

/// `createFiberForceVelocityCurve`: 0 at v = -1, 1 at v = 0 with the isometric slope,
/// `max_eccentric_velocity_force_multiplier` at v = 1; the "near" slopes at v = -0.9 and 0.9;
/// four corners, linear beyond +-1 with the slopes at vmax.
pub fn force_velocity(s: &ForceVelocityShape) -> Result<SmoothSegmented, String> {
    let name = "ForceVelocityCurve";
    let fmax_e = s.max_eccentric_velocity_force_multiplier;
    let (dydx_c, dydx_e) = (s.concentric_slope_at_vmax, s.eccentric_slope_at_vmax);
    check(
        (0.0..1.0).contains(&dydx_c),
        name,
        "concentric_slope_at_vmax must be in [0, 1)",
    )?;
    check(
        s.concentric_slope_near_vmax > dydx_c && s.concentric_slope_near_vmax <= 1.0,
        name,
        "concentric_slope_near_vmax must be in (concentric_slope_at_vmax, 1]",
    )?;
    check(
        dydx_e >= 0.0 && dydx_e < fmax_e - 1.0,
        name,
        "eccentric_slope_at_vmax must be in [0, max_eccentric_velocity_force_multiplier - 1)",
    )?;
    let p = force_velocity_corners(s, name)?;
    Ok(SmoothSegmented::new(
        &p,
        [[-1.0, 0.0, dydx_c], [1.0, fmax_e, dydx_e]],
    ))
}

/// `createFiberForceVelocityInverseCurve`: the force-velocity curve's corners with x and y
/// swapped, so velocity of force multiplier, over [0, fmaxE]; its slopes at vmax must be
/// positive (the inverse's end slopes are their reciprocals). Millard's muscle builds it with
/// the slopes at vmax half those near it, for the undamped compliant model's fiber velocity
/// (Millard et al. 2013, Eqn. 6).
pub fn force_velocity_inverse(s: &ForceVelocityShape) -> Result<SmoothSegmented, String> {
    let name = "ForceVelocityInverseCurve";
    let fmax_e = s.max_eccentric_velocity_force_multiplier;
    let (dydx_c, dydx_e) = (s.concentric_slope_at_vmax, s.eccentric_slope_at_vmax);
    let significant = f64::EPSILON.powf(7.0 / 8.0);
    check(
        dydx_c > significant && dydx_c < 1.0,
        name,
        "concentric_slope_at_vmax must be in (0, 1)",
    )?;
    check(
        s.concentric_slope_near_vmax > dydx_c && s.concentric_slope_near_vmax < 1.0,
        name,
        "concentric_slope_near_vmax must be in (concentric_slope_at_vmax, 1)",
    )?;
    check(
        dydx_e > significant && dydx_e < fmax_e - 1.0,
        name,
        "eccentric_slope_at_vmax must be in (0, max_eccentric_velocity_force_multiplier - 1)",
    )?;
    let p = force_velocity_corners(s, name)?.map(|c| Corner { x: c.y, y: c.x });
    Ok(SmoothSegmented::new(
        &p,
        [[0.0, -1.0, 1.0 / dydx_c], [fmax_e, 1.0, 1.0 / dydx_e]],
    ))
}

/// The four corners of the force-velocity curve, with the checks the two factory functions
/// share.
fn force_velocity_corners(s: &ForceVelocityShape, name: &str) -> Result<[Corner; 4], String> {
    let fmax_e = s.max_eccentric_velocity_force_multiplier;
    let (dydx_c, dydx_near_c) = (s.concentric_slope_at_vmax, s.concentric_slope_near_vmax);
    let (dydx_e, dydx_near_e) = (s.eccentric_slope_at_vmax, s.eccentric_slope_near_vmax);
    let dydx_iso = s.isometric_slope;
    check(
        fmax_e > 1.0,
        name,
        "max_eccentric_velocity_force_multiplier must be > 1",
    )?;
    check(dydx_iso > 1.0, name, "isometric_slope must be > 1")?;
    check(
        dydx_near_e >= dydx_e && dydx_near_e < fmax_e - 1.0,
        name,
        "eccentric_slope_near_vmax must be in [eccentric_slope_at_vmax, max_eccentric_velocity_force_multiplier - 1)",
    )?;
    for (v, what) in [
        (s.concentric_curviness, "concentric_curviness"),
        (s.eccentric_curviness, "eccentric_curviness"),
    ] {
        check(
            (0.0..=1.0).contains(&v),
            name,
            format_args!("{what} must be in [0, 1]"),
        )?;
    }
    let cc = scale_curviness(s.concentric_curviness);
    let ce = scale_curviness(s.eccentric_curviness);
    let (xc, yc) = (-1.0, 0.0);
    let x_near_c = -0.9;
    let y_near_c = yc + 0.5 * dydx_near_c * (x_near_c - xc) + 0.5 * dydx_c * (x_near_c - xc);
    let (x_iso, y_iso) = (0.0, 1.0);
    let (xe, ye) = (1.0, fmax_e);
    let x_near_e = 0.9;
    let y_near_e = ye + 0.5 * dydx_near_e * (x_near_e - xe) + 0.5 * dydx_e * (x_near_e - xe);
    Ok([
        corner(xc, yc, dydx_c, x_near_c, y_near_c, dydx_near_c, cc)?,
        corner(x_near_c, y_near_c, dydx_near_c, x_iso, y_iso, dydx_iso, cc)?,
        corner(x_iso, y_iso, dydx_iso, x_near_e, y_near_e, dydx_near_e, ce)?,
        corner(x_near_e, y_near_e, dydx_near_e, xe, ye, dydx_e, ce)?,
    ])
}

/// `createFiberForceLengthCurve(eZero, eIso, kLow, kIso, curviness)`: zero up to the strain
/// `e_zero`, slope `k_low` at the end of the toe, 1 at the strain `e_iso` with slope `k_iso`
/// (linear beyond); two corners.
pub fn fiber_force_length(
    e_zero: f64,
    e_iso: f64,
    k_low: f64,
    k_iso: f64,
    curviness: f64,
) -> Result<SmoothSegmented, String> {
    let name = "FiberForceLengthCurve";
    check(
        e_iso > e_zero,
        name,
        "strain_at_one_norm_force must exceed strain_at_zero_force",
    )?;
    check(
        k_iso > 1.0 / (e_iso - e_zero),
        name,
        format_args!(
            "stiffness_at_one_norm_force must be > 1/(eIso - eZero) = {}",
            1.0 / (e_iso - e_zero)
        ),
    )?;
    check(
        k_low > 0.0 && k_low < 1.0 / (e_iso - e_zero),
        name,
        "stiffness_at_low_force must be in (0, 1/(eIso - eZero))",
    )?;
    check(
        (0.0..=1.0).contains(&curviness),
        name,
        "curviness must be in [0, 1]",
    )?;
    let c = scale_curviness(curviness);
    let (x_zero, y_zero) = (1.0 + e_zero, 0.0);
    let (x_iso, y_iso) = (1.0 + e_iso, 1.0);
    let delta_x = (0.1 * (1.0 / k_iso)).min(0.1 * (x_iso - x_zero));
    let x_low = x_zero + delta_x;
    let x_foot = x_zero + 0.5 * (x_low - x_zero);
    let y_foot = 0.0;
    let y_low = y_foot + k_low * (x_low - x_foot);
    let p: [Corner; 2] = [
        corner(x_zero, y_zero, 0.0, x_low, y_low, k_low, c)?,
        corner(x_low, y_low, k_low, x_iso, y_iso, k_iso, c)?,
    ];
    Ok(SmoothSegmented::new(
        &p,
        [[x_zero, y_zero, 0.0], [x_iso, y_iso, k_iso]],
    ))
}

/// `createTendonForceLengthCurve(eIso, kIso, fToe, curviness)`: zero at the slack length
/// (normalised length 1), the toe up to the force `f_toe`, then the line of slope `k_iso`
/// through 1 at the strain `e_iso`; two corners.
pub fn tendon_force_length(
    e_iso: f64,
    k_iso: f64,
    f_toe: f64,
    curviness: f64,
) -> Result<SmoothSegmented, String> {
    let name = "TendonForceLengthCurve";
    check(e_iso > 0.0, name, "strain_at_one_norm_force must be > 0")?;
    check(
        f_toe > 0.0 && f_toe < 1.0,
        name,
        "norm_force_at_toe_end must be in (0, 1)",
    )?;
    check(
        k_iso > 1.0 / e_iso,
        name,
        format_args!(
            "stiffness_at_one_norm_force must be > 1/eIso = {}",
            1.0 / e_iso
        ),
    )?;
    check(
        (0.0..=1.0).contains(&curviness),
        name,
        "curviness must be in [0, 1]",
    )?;
    let c = scale_curviness(curviness);
    let (x0, y0, dydx0) = (1.0, 0.0, 0.0);
    let (x_iso, y_iso, dydx_iso) = (1.0 + e_iso, 1.0, k_iso);
    let y_toe = f_toe;
    let x_toe = (y_toe - 1.0) / k_iso + x_iso;
    let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
    let y_foot = 0.0;
    let y_toe_mid = y_toe * 0.5;
    let x_toe_mid = (y_toe_mid - y_iso) / k_iso + x_iso;
    let dydx_toe_mid = (y_toe_mid - y_foot) / (x_toe_mid - x_foot);
    let x_toe_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot);
    let y_toe_ctrl = y_foot + dydx_toe_mid * (x_toe_ctrl - x_foot);
    let p = [
        corner(x0, y0, dydx0, x_toe_ctrl, y_toe_ctrl, dydx_toe_mid, c)?,
        corner(
            x_toe_ctrl,
            y_toe_ctrl,
            dydx_toe_mid,
            x_toe,
            y_toe,
            dydx_iso,
            c,
        )?,
    ];
    Ok(SmoothSegmented::new(
        &p,
        [[x0, y0, dydx0], [x_toe, y_toe, dydx_iso]],
    ))
}
