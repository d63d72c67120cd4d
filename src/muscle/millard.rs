//! OpenSim's `Millard2012EquilibriumMuscle` (Millard et al. 2013, J Biomech Eng 135(2)): its
//! parameters as OpenSim names them, with OpenSim's defaults, and its curves built from
//! them as the muscle's `extendFinalizeFromProperties` does
//! (`OpenSim/Actuators/Millard2012EquilibriumMuscle.cpp` and the curve classes
//! `ActiveForceLengthCurve.cpp`, `ForceVelocityCurve.cpp`, `FiberForceLengthCurve.cpp`,
//! `TendonForceLengthCurve.cpp`).
use super::bezier::SmoothSegmented;
use super::millard_curves::{self as factory, ForceVelocityShape};
use serde::{Deserialize, Serialize};

/// OpenSim's `ActiveForceLengthCurve` properties (defaults of its constructor).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActiveForceLengthParams {
    pub min_norm_active_fiber_length: f64,
    pub transition_norm_fiber_length: f64,
    pub max_norm_active_fiber_length: f64,
    pub shallow_ascending_slope: f64,
    pub minimum_value: f64,
}

impl Default for ActiveForceLengthParams {
    fn default() -> Self {
        ActiveForceLengthParams {
            min_norm_active_fiber_length: 0.47 - 0.0259,
            transition_norm_fiber_length: 0.73,
            max_norm_active_fiber_length: 1.8123,
            shallow_ascending_slope: 0.8616,
            minimum_value: 0.1,
        }
    }
}

/// OpenSim's `ForceVelocityCurve` properties (defaults of its constructor).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceVelocityParams {
    pub concentric_slope_at_vmax: f64,
    pub concentric_slope_near_vmax: f64,
    pub isometric_slope: f64,
    pub eccentric_slope_at_vmax: f64,
    pub eccentric_slope_near_vmax: f64,
    pub max_eccentric_velocity_force_multiplier: f64,
    pub concentric_curviness: f64,
    pub eccentric_curviness: f64,
}

impl Default for ForceVelocityParams {
    fn default() -> Self {
        ForceVelocityParams {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

/// OpenSim's `FiberForceLengthCurve` properties: the last three optional, all given or none
/// (then OpenSim's fitted curve: stiffness 2/(e1 - e0) at one force, 0.2 low, curviness 0.75).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FiberForceLengthParams {
    pub strain_at_zero_force: f64,
    pub strain_at_one_norm_force: f64,
    pub stiffness_at_low_force: Option<f64>,
    pub stiffness_at_one_norm_force: Option<f64>,
    pub curviness: Option<f64>,
}

impl Default for FiberForceLengthParams {
    fn default() -> Self {
        FiberForceLengthParams {
            strain_at_zero_force: 0.0,
            strain_at_one_norm_force: 0.7,
            stiffness_at_low_force: None,
            stiffness_at_one_norm_force: None,
            curviness: None,
        }
    }
}

/// OpenSim's `TendonForceLengthCurve` properties: the last three optional, all given or none
/// (then OpenSim's fitted curve: stiffness 1.375/e0, toe end at 2/3 force, curviness 0.5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TendonForceLengthParams {
    pub strain_at_one_norm_force: f64,
    pub stiffness_at_one_norm_force: Option<f64>,
    pub norm_force_at_toe_end: Option<f64>,
    pub curviness: Option<f64>,
}

impl Default for TendonForceLengthParams {
    fn default() -> Self {
        TendonForceLengthParams {
            strain_at_one_norm_force: 0.049,
            stiffness_at_one_norm_force: None,
            norm_force_at_toe_end: None,
            curviness: None,
        }
    }
}

/// One `Millard2012EquilibriumMuscle` (SI units; angles in rad), defaults as OpenSim's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MillardParams {
    pub max_isometric_force: f64,
    pub optimal_fiber_length: f64,
    pub tendon_slack_length: f64,
    pub pennation_angle_at_optimal: f64,
    /// In optimal fiber lengths per second (default 10).
    pub max_contraction_velocity: f64,
    /// Rigid tendon when true (default false).
    pub ignore_tendon_compliance: bool,
    /// Default 0.1; below 0.001 the muscle is undamped (`use_fiber_damping` false).
    pub fiber_damping: f64,
    pub default_activation: f64,
    pub activation_time_constant: f64,
    pub deactivation_time_constant: f64,
    pub minimum_activation: f64,
    /// Default acos(0.1).
    pub maximum_pennation_angle: f64,
    pub active_force_length: ActiveForceLengthParams,
    pub force_velocity: ForceVelocityParams,
    pub fiber_force_length: FiberForceLengthParams,
    pub tendon_force_length: TendonForceLengthParams,
}

impl MillardParams {
    /// OpenSim's defaults (`Millard2012EquilibriumMuscle::constructProperties`, `Muscle`'s)
    /// with the given force and lengths.
    pub fn with_defaults(
        max_isometric_force: f64,
        optimal_fiber_length: f64,
        tendon_slack_length: f64,
    ) -> Self {
        MillardParams {
            max_isometric_force,
            optimal_fiber_length,
            tendon_slack_length,
            pennation_angle_at_optimal: 0.0,
            max_contraction_velocity: 10.0,
            ignore_tendon_compliance: false,
            fiber_damping: 0.1,
            default_activation: 0.05,
            activation_time_constant: 0.010,
            deactivation_time_constant: 0.040,
            minimum_activation: 0.01,
            maximum_pennation_angle: 0.1f64.acos(),
            active_force_length: ActiveForceLengthParams::default(),
            force_velocity: ForceVelocityParams::default(),
            fiber_force_length: FiberForceLengthParams::default(),
            tendon_force_length: TendonForceLengthParams::default(),
        }
    }

    /// Whether the fiber is damped (`use_fiber_damping`: `fiber_damping` >= 0.001).
    pub fn uses_fiber_damping(&self) -> bool {
        self.fiber_damping >= MIN_NONZERO_DAMPING_COEFFICIENT
    }
}

/// opensim-core's `MIN_NONZERO_DAMPING_COEFFICIENT`.
const MIN_NONZERO_DAMPING_COEFFICIENT: f64 = 0.001;

/// The muscle's four curves and the force-velocity inverse, as `extendFinalizeFromProperties`
/// leaves them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MillardCurves {
    /// f_L(normalised fiber length).
    pub active_force_length: SmoothSegmented,
    /// f_V(normalised fiber velocity), in [-1, 1] between the vmax.
    pub force_velocity: SmoothSegmented,
    /// The normalised fiber velocity of a force-velocity multiplier: the inverse of
    /// `force_velocity` between the near-vmax points, with end slopes half the near ones
    /// (`fvInvCurve`, for the undamped compliant model).
    pub force_velocity_inverse: SmoothSegmented,
    /// f_PE(normalised fiber length).
    pub fiber_force_length: SmoothSegmented,
    /// f_T(tendon length / tendon_slack_length).
    pub tendon_force_length: SmoothSegmented,
}

impl MillardCurves {
    /// The curves of `p`. As the muscle's `extendFinalizeFromProperties`: the classic Hill
    /// model (compliant tendon, undamped) needs the active force-length curve at least 0.1 and
    /// the force-velocity slopes at vmax at least half those near it (so Eqn. 6 of Millard et
    /// al. 2013 has no singularity); the damped and rigid-tendon models take both at zero.
    pub fn new(name: &str, p: &MillardParams) -> Result<Self, String> {
        let e = |err: String| format!("muscle {name}: {err}");
        let mut fal = p.active_force_length;
        let mut fv = p.force_velocity;
        let sqrt_eps = f64::EPSILON.sqrt();
        if fv.concentric_slope_near_vmax < sqrt_eps || fv.eccentric_slope_near_vmax < sqrt_eps {
            return Err(e(
                "ForceVelocityCurve: the slopes near vmax cannot be below \
                 SimTK::SqrtEps (1.49e-8)"
                    .into(),
            ));
        }
        if !p.ignore_tendon_compliance && !p.uses_fiber_damping() {
            fal.minimum_value = fal.minimum_value.max(0.1);
            fv.concentric_slope_at_vmax = fv
                .concentric_slope_at_vmax
                .max(fv.concentric_slope_near_vmax * 0.5);
            fv.eccentric_slope_at_vmax = fv
                .eccentric_slope_at_vmax
                .max(fv.eccentric_slope_near_vmax * 0.5);
        } else {
            fal.minimum_value = fal.minimum_value.min(0.0);
            fv.concentric_slope_at_vmax = fv.concentric_slope_at_vmax.min(0.0);
            fv.eccentric_slope_at_vmax = fv.eccentric_slope_at_vmax.min(0.0);
        }
        let fv_inv = ForceVelocityParams {
            concentric_slope_at_vmax: fv.concentric_slope_near_vmax * 0.5,
            eccentric_slope_at_vmax: fv.eccentric_slope_near_vmax * 0.5,
            ..fv
        };
        Ok(MillardCurves {
            active_force_length: active_force_length(&fal).map_err(e)?,
            force_velocity: force_velocity(&fv).map_err(e)?,
            force_velocity_inverse: factory::force_velocity_inverse(&shape(&fv_inv)).map_err(e)?,
            fiber_force_length: fiber_force_length(&p.fiber_force_length).map_err(e)?,
            tendon_force_length: tendon_force_length(&p.tendon_force_length).map_err(e)?,
        })
    }
}

/// `ActiveForceLengthCurve::createSimTKFunction`: the plateau at 1 and curviness 1.
pub fn active_force_length(p: &ActiveForceLengthParams) -> Result<SmoothSegmented, String> {
    factory::active_force_length(
        [
            p.min_norm_active_fiber_length,
            p.transition_norm_fiber_length,
            1.0,
            p.max_norm_active_fiber_length,
        ],
        p.minimum_value,
        p.shallow_ascending_slope,
        1.0,
    )
}

/// `ForceVelocityCurve::createSimTKFunction`.
pub fn force_velocity(p: &ForceVelocityParams) -> Result<SmoothSegmented, String> {
    factory::force_velocity(&shape(p))
}

fn shape(p: &ForceVelocityParams) -> ForceVelocityShape {
    ForceVelocityShape {
        max_eccentric_velocity_force_multiplier: p.max_eccentric_velocity_force_multiplier,
        concentric_slope_at_vmax: p.concentric_slope_at_vmax,
        concentric_slope_near_vmax: p.concentric_slope_near_vmax,
        isometric_slope: p.isometric_slope,
        eccentric_slope_at_vmax: p.eccentric_slope_at_vmax,
        eccentric_slope_near_vmax: p.eccentric_slope_near_vmax,
        concentric_curviness: p.concentric_curviness,
        eccentric_curviness: p.eccentric_curviness,
    }
}

/// The optional three all given, or none (OpenSim's fitted values `fitted`); else an error.
fn all_or_none(curve: &str, given: [Option<f64>; 3], fitted: [f64; 3]) -> Result<[f64; 3], String> {
    match given {
        [Some(a), Some(b), Some(c)] => Ok([a, b, c]),
        [None, None, None] => Ok(fitted),
        _ => Err(format!(
            "{curve}: its three optional parameters must either all be set or all be empty"
        )),
    }
}

/// `FiberForceLengthCurve::ensureCurveUpToDate`, with the fitted defaults.
pub fn fiber_force_length(p: &FiberForceLengthParams) -> Result<SmoothSegmented, String> {
    let (e0, e1) = (p.strain_at_zero_force, p.strain_at_one_norm_force);
    let [k_low, k_iso, c] = all_or_none(
        "FiberForceLengthCurve",
        [
            p.stiffness_at_low_force,
            p.stiffness_at_one_norm_force,
            p.curviness,
        ],
        [0.2, 2.0 / (e1 - e0), 0.75],
    )?;
    factory::fiber_force_length(e0, e1, k_low, k_iso, c)
}

/// `TendonForceLengthCurve::ensureCurveUpToDate`, with the fitted defaults.
pub fn tendon_force_length(p: &TendonForceLengthParams) -> Result<SmoothSegmented, String> {
    let e0 = p.strain_at_one_norm_force;
    let [k_iso, f_toe, c] = all_or_none(
        "TendonForceLengthCurve",
        [
            p.stiffness_at_one_norm_force,
            p.norm_force_at_toe_end,
            p.curviness,
        ],
        [1.375 / e0, 2.0 / 3.0, 0.5],
    )?;
    factory::tendon_force_length(e0, k_iso, f_toe, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn defaults() -> MillardCurves {
        MillardCurves::new("test", &MillardParams::with_defaults(1000.0, 0.1, 0.2)).unwrap()
    }

    /// Where consecutive segments meet, the curve is continuous in value and slope.
    fn assert_c1_at_joints(f: &SmoothSegmented, what: &str) {
        let segs: Vec<_> = f.segments().collect();
        for w in segs.windows(2) {
            let x = w[0].x[5];
            assert_eq!(x, w[1].x[0], "{what}: segments meet");
            let h = 1e-9;
            let (yl, sl) = f.value_and_derivative(x - h);
            let (yr, sr) = f.value_and_derivative(x + h);
            let jump = (yl - yr).abs() - 2.0 * h * sl.abs().max(sr.abs());
            assert!(jump < 1e-12, "{what} at {x}: {yl} {yr}");
            assert!(
                (sl - sr).abs() < 1e-5 * (1.0 + sl.abs()),
                "{what} at {x}: {sl} {sr}"
            );
        }
        // And at the domain's ends with the extrapolating lines.
        for x in f.domain() {
            let h = 1e-9;
            let (yl, sl) = f.value_and_derivative(x - h);
            let (yr, sr) = f.value_and_derivative(x + h);
            let jump = (yl - yr).abs() - 2.0 * h * sl.abs().max(sr.abs());
            assert!(jump < 1e-12, "{what} at end {x}: {yl} {yr}");
            assert!(
                (sl - sr).abs() < 1e-5 * (1.0 + sl.abs()),
                "{what} at end {x}: {sl} {sr}"
            );
        }
    }

    #[test]
    fn the_curves_pass_through_their_defining_points() {
        let c = defaults();
        let p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        // Active force-length: 1 with zero slope at the optimal length; the damped model
        // takes the minimum value to 0, reached at and beyond both ends of the domain.
        let (fl, dfl) = c.active_force_length.value_and_derivative(1.0);
        assert!((fl - 1.0).abs() < 1e-15 && dfl.abs() < 1e-12, "{fl} {dfl}");
        let [lo, hi] = c.active_force_length.domain();
        assert_eq!(lo, p.active_force_length.min_norm_active_fiber_length);
        assert_eq!(hi, p.active_force_length.max_norm_active_fiber_length);
        assert_eq!(
            c.active_force_length.value_and_derivative(lo - 0.1),
            (0.0, 0.0)
        );
        assert_eq!(c.active_force_length.value(hi + 0.5), 0.0);
        // Force-velocity: 1 at isometric with the isometric slope, 0 at -vmax, the
        // eccentric multiplier at +vmax.
        let (fv, dfv) = c.force_velocity.value_and_derivative(0.0);
        assert!(
            (fv - 1.0).abs() < 1e-15 && (dfv - 5.0).abs() < 1e-12,
            "{fv} {dfv}"
        );
        assert!(c.force_velocity.value(-1.0).abs() < 1e-15);
        assert!((c.force_velocity.value(1.0) - 1.4).abs() < 1e-15);
        assert_eq!(c.force_velocity.value_and_derivative(1.5), (1.4, 0.0));
        // Fiber force-length: 0 at its zero strain, 1 with the fitted stiffness 2/(e1-e0)
        // at its strain at one force, the line of that slope beyond.
        let (fp, dfp) = c.fiber_force_length.value_and_derivative(1.7);
        assert!(
            (fp - 1.0).abs() < 1e-14 && (dfp - 2.0 / 0.7).abs() < 1e-10,
            "{fp} {dfp}"
        );
        assert_eq!(c.fiber_force_length.value_and_derivative(0.9), (0.0, 0.0));
        let (fp2, _) = c.fiber_force_length.value_and_derivative(1.8);
        assert!((fp2 - (1.0 + 0.1 * 2.0 / 0.7)).abs() < 1e-12);
        // Tendon: 0 at the slack length, 1 at the strain at one force with the fitted
        // stiffness 1.375/e0 (on the linear part), the toe ending at 2/3.
        let k = 1.375 / 0.049;
        let (ft, dft) = c.tendon_force_length.value_and_derivative(1.049);
        assert!(
            (ft - 1.0).abs() < 1e-12 && (dft - k).abs() < 1e-10,
            "{ft} {dft}"
        );
        assert_eq!(c.tendon_force_length.value_and_derivative(0.99), (0.0, 0.0));
        let [_, toe] = c.tendon_force_length.domain();
        assert!((c.tendon_force_length.value(toe) - 2.0 / 3.0).abs() < 1e-14);
    }

    #[test]
    fn the_inverse_force_velocity_curve_inverts_it_in_the_classic_hill_model() {
        // Undamped and compliant, the force-velocity curve's slopes at vmax are raised to the
        // inverse's (half those near vmax), so the two are inverses between -vmax and vmax; in
        // the damped model they differ (the inverse is then only a first guess).
        let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        p.fiber_damping = 0.0;
        let c = MillardCurves::new("undamped", &p).unwrap();
        for k in 0..=200 {
            let v = -1.0 + 0.01 * k as f64;
            let (f, df) = c.force_velocity.value_and_derivative(v);
            let (back, dback) = c.force_velocity_inverse.value_and_derivative(f);
            assert!((back - v).abs() < 1e-12, "v {v}: {back}");
            assert!((dback * df - 1.0).abs() < 1e-9, "v {v}: {dback} {df}");
        }
        // Beyond vmax the inverse has the finite end slopes 1/(half the near slopes), in
        // the damped model too.
        let d = defaults();
        assert_eq!(d.force_velocity_inverse.derivative(-0.1), 1.0 / 0.125);
        assert_eq!(d.force_velocity_inverse.derivative(2.0), 1.0 / 0.075);
        assert_ne!(d.force_velocity.value(-0.95), c.force_velocity.value(-0.95));
    }

    #[test]
    fn the_curves_are_c1_at_their_joints_and_ends() {
        let c = defaults();
        assert_c1_at_joints(&c.active_force_length, "active force-length");
        assert_c1_at_joints(&c.force_velocity, "force-velocity");
        assert_c1_at_joints(&c.force_velocity_inverse, "force-velocity inverse");
        assert_c1_at_joints(&c.fiber_force_length, "fiber force-length");
        assert_c1_at_joints(&c.tendon_force_length, "tendon force-length");
    }

    #[test]
    fn the_curves_rise_where_they_should() {
        let c = defaults();
        let (mut prev_v, mut prev_p, mut prev_t) = (f64::MIN, f64::MIN, f64::MIN);
        for k in 0..=2000 {
            let s = k as f64 / 2000.0;
            let v = c.force_velocity.value(-1.2 + 2.4 * s);
            let p = c.fiber_force_length.value(0.8 + 1.2 * s);
            let t = c.tendon_force_length.value(0.98 + 0.1 * s);
            assert!(v >= prev_v && p >= prev_p && t >= prev_t, "at {s}");
            (prev_v, prev_p, prev_t) = (v, p, t);
        }
    }

    #[test]
    fn the_classic_hill_model_raises_the_minimum_and_the_slopes_at_vmax() {
        let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        p.fiber_damping = 0.0;
        let c = MillardCurves::new("undamped", &p).unwrap();
        assert_eq!(c.active_force_length.value(0.1), 0.1);
        assert_eq!(c.force_velocity.derivative(-1.5), 0.125);
        assert_eq!(c.force_velocity.derivative(1.5), 0.075);
        // Rigid tendon: the damped model's values whatever the damping.
        p.ignore_tendon_compliance = true;
        let r = MillardCurves::new("rigid", &p).unwrap();
        assert_eq!(r.active_force_length.value(0.1), 0.0);
        assert_eq!(r.force_velocity.derivative(-1.5), 0.0);
    }

    #[test]
    fn curve_parameters_out_of_range_are_refused_naming_the_muscle() {
        let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        p.fiber_force_length.curviness = Some(0.5);
        let e = MillardCurves::new("vasint_r", &p).unwrap_err();
        assert!(
            e.contains("vasint_r") && e.contains("FiberForceLengthCurve"),
            "{e}"
        );
        let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        p.active_force_length.transition_norm_fiber_length = 1.2;
        let e = MillardCurves::new("soleus_l", &p).unwrap_err();
        assert!(
            e.contains("soleus_l") && e.contains("ActiveForceLengthCurve"),
            "{e}"
        );
        let mut p = MillardParams::with_defaults(1000.0, 0.1, 0.2);
        p.tendon_force_length.strain_at_one_norm_force = 0.0;
        assert!(MillardCurves::new("x", &p).is_err());
    }
}
