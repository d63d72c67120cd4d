//! Thelen2003Muscle parameters, as OpenSim names them.
use serde::{Deserialize, Serialize};

/// Parameters of one OpenSim `Thelen2003Muscle` (SI units; angles in rad).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThelenParams {
    pub max_isometric_force: f64,
    pub optimal_fiber_length: f64,
    pub tendon_slack_length: f64,
    pub pennation_angle_at_optimal: f64,
    /// In optimal fiber lengths per second.
    pub max_contraction_velocity: f64,
    #[serde(rename = "FmaxTendonStrain")]
    pub fmax_tendon_strain: f64,
    #[serde(rename = "FmaxMuscleStrain")]
    pub fmax_muscle_strain: f64,
    #[serde(rename = "KshapeActive")]
    pub kshape_active: f64,
    #[serde(rename = "KshapePassive")]
    pub kshape_passive: f64,
    #[serde(rename = "Af")]
    pub af: f64,
    #[serde(rename = "Flen")]
    pub flen: f64,
    pub activation_time_constant: f64,
    pub deactivation_time_constant: f64,
    /// OpenSim's Thelen2003Muscle `minimum_activation` (default 0.01).
    pub minimum_activation: f64,
}

impl ThelenParams {
    /// The ranges in which the Thelen (2003) curves are defined, as OpenSim's Thelen2003Muscle
    /// requires of its properties (positive lengths, force, velocity, strains and shapes;
    /// Flen > 1; pennation in [0, pi/2)), so a data file cannot give a NaN force later.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("max_isometric_force", self.max_isometric_force),
            ("optimal_fiber_length", self.optimal_fiber_length),
            ("tendon_slack_length", self.tendon_slack_length),
            ("max_contraction_velocity", self.max_contraction_velocity),
            ("FmaxTendonStrain", self.fmax_tendon_strain),
            ("FmaxMuscleStrain", self.fmax_muscle_strain),
            ("KshapeActive", self.kshape_active),
            ("KshapePassive", self.kshape_passive),
            ("Af", self.af),
            ("activation_time_constant", self.activation_time_constant),
            (
                "deactivation_time_constant",
                self.deactivation_time_constant,
            ),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v}, must be finite and positive"));
            }
        }
        // A human muscle: lengths below 10 m, force below 10^6 N (beyond, the equilibrium's
        // squares overflow).
        for (name, v, max) in [
            ("max_isometric_force", self.max_isometric_force, 1e6),
            ("optimal_fiber_length", self.optimal_fiber_length, 10.0),
            ("tendon_slack_length", self.tendon_slack_length, 10.0),
        ] {
            if v > max {
                return Err(format!("{name} = {v}, beyond {max}"));
            }
        }
        if !(self.flen.is_finite() && self.flen > 1.0) {
            return Err(format!("Flen = {}, must be greater than 1", self.flen));
        }
        let p = self.pennation_angle_at_optimal;
        if !(p.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&p)) {
            return Err(format!(
                "pennation_angle_at_optimal = {p}, must be in [0, pi/2)"
            ));
        }
        let a = self.minimum_activation;
        if !(a.is_finite() && (0.0..1.0).contains(&a)) {
            return Err(format!("minimum_activation = {a}, must be in [0, 1)"));
        }
        Ok(())
    }
}
