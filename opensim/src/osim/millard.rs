//! The `Millard2012EquilibriumMuscle`s of an OpenSim 4 `.osim` file (Rajagopal et al. 2016
//! and its 2023 revision): each muscle's properties and its four curves' parameters, a
//! property the muscle leaves out taken from the file's `<defaults>` muscle, else OpenSim's
//! default (`Object::updateDefaultObjectsFromXMLNode` registers the `<defaults>` objects as the
//! types' defaults). Any other muscle class, or a path actuator, is an error naming it.
use super::source::{child, name, num, set_objects, text};
use myofmu::muscle::millard::{
    ActiveForceLengthParams, FiberForceLengthParams, ForceVelocityParams, MillardCurves,
    MillardParams, TendonForceLengthParams,
};
use roxmltree::{Document, Node};

const CLASS: &str = "Millard2012EquilibriumMuscle";
const CURVES: [&str; 4] = [
    "ActiveForceLengthCurve",
    "ForceVelocityCurve",
    "FiberForceLengthCurve",
    "TendonForceLengthCurve",
];

/// Every Millard2012EquilibriumMuscle of the file's ForceSet, both legs, in file order, with
/// its name; each checked by building its curves ([`MillardCurves::new`]). Forces without a
/// path (CoordinateActuators) are not muscles and are passed over; a force of another class
/// with a GeometryPath (another muscle model, a PathActuator, a ligament) is an error.
pub fn import_millard_str(xml: &str) -> Result<Vec<(String, MillardParams)>, String> {
    let doc = Document::parse(xml).map_err(|e| format!("not a valid XML file: {e}"))?;
    let root = child(doc.root_element(), "Model").ok_or("no <Model> element")?;
    let defaults = child(root, "defaults");
    let default_muscle = defaults.and_then(|d| child(d, CLASS));
    if let Some(d) = defaults {
        // A curve in <defaults> would become its type's default for every muscle's curve
        // element; not read, so refused rather than ignored.
        let curve_default = d
            .descendants()
            .find(|n| CURVES.iter().any(|c| n.has_tag_name(*c)));
        if let Some(c) = curve_default {
            return Err(format!(
                "<defaults>: a default <{}> is not supported",
                c.tag_name().name()
            ));
        }
    }
    let mut out = vec![];
    for f in set_objects(root, "ForceSet") {
        let tag = f.tag_name().name();
        let fname = name(f);
        if tag != CLASS {
            if tag.ends_with("Muscle") || child(f, "GeometryPath").is_some() {
                return Err(format!(
                    "force {fname:?}: <{tag}> is not supported (only {CLASS})"
                ));
            }
            continue;
        }
        let p = read_millard(f, default_muscle)?;
        MillardCurves::new(fname, &p)?;
        out.push((fname.to_string(), p));
    }
    Ok(out)
}

/// The property `tag` of the muscle `f`, else of the `<defaults>` muscle `d`.
fn property<'a>(f: Node<'a, 'a>, d: Option<Node<'a, 'a>>, tag: &str) -> Option<Node<'a, 'a>> {
    child(f, tag).or_else(|| d.and_then(|d| child(d, tag)))
}

fn read_millard(f: Node, d: Option<Node>) -> Result<MillardParams, String> {
    let mn = name(f);
    let get = |tag: &str, default: Option<f64>| -> Result<f64, String> {
        match property(f, d, tag) {
            Some(n) => num(n, &format!("muscle {mn} {tag}")),
            None => default.ok_or_else(|| format!("muscle {mn}: no <{tag}>")),
        }
    };
    let flag = |tag: &str, default: bool| -> Result<bool, String> {
        match property(f, d, tag).map(text) {
            None => Ok(default),
            Some("true") => Ok(true),
            Some("false") => Ok(false),
            Some(t) => Err(format!("muscle {mn} {tag}: {t:?} is not true or false")),
        }
    };
    let b = MillardParams::with_defaults(
        get("max_isometric_force", None)?,
        get("optimal_fiber_length", None)?,
        get("tendon_slack_length", None)?,
    );
    let p = MillardParams {
        pennation_angle_at_optimal: get("pennation_angle_at_optimal", Some(0.0))?,
        max_contraction_velocity: get(
            "max_contraction_velocity",
            Some(b.max_contraction_velocity),
        )?,
        ignore_tendon_compliance: flag("ignore_tendon_compliance", false)?,
        fiber_damping: get("fiber_damping", Some(b.fiber_damping))?,
        default_activation: get("default_activation", Some(b.default_activation))?,
        activation_time_constant: get(
            "activation_time_constant",
            Some(b.activation_time_constant),
        )?,
        deactivation_time_constant: get(
            "deactivation_time_constant",
            Some(b.deactivation_time_constant),
        )?,
        minimum_activation: get("minimum_activation", Some(b.minimum_activation))?,
        maximum_pennation_angle: get("maximum_pennation_angle", Some(b.maximum_pennation_angle))?,
        active_force_length: read_active_force_length(property(f, d, CURVES[0]), mn)?,
        force_velocity: read_force_velocity(property(f, d, CURVES[1]), mn)?,
        fiber_force_length: read_fiber_force_length(property(f, d, CURVES[2]), mn)?,
        tendon_force_length: read_tendon_force_length(property(f, d, CURVES[3]), mn)?,
        ..b
    };
    if !(p.max_isometric_force > 0.0
        && p.optimal_fiber_length > 0.0
        && p.tendon_slack_length > 0.0
        && p.max_contraction_velocity > 0.0)
    {
        return Err(format!("muscle {mn}: max_isometric_force, optimal_fiber_length, tendon_slack_length and max_contraction_velocity must be positive"));
    }
    Ok(p)
}

/// A number of the curve element `c` (absent: None), named for errors.
fn curve_num(c: Option<Node>, tag: &str, mn: &str) -> Result<Option<f64>, String> {
    let Some(c) = c else { return Ok(None) };
    child(c, tag)
        .map(|n| num(n, &format!("muscle {mn} {} {tag}", c.tag_name().name())))
        .transpose()
}

fn read_active_force_length(c: Option<Node>, mn: &str) -> Result<ActiveForceLengthParams, String> {
    let d = ActiveForceLengthParams::default();
    let g = |tag: &str, v: f64| curve_num(c, tag, mn).map(|o| o.unwrap_or(v));
    Ok(ActiveForceLengthParams {
        min_norm_active_fiber_length: g(
            "min_norm_active_fiber_length",
            d.min_norm_active_fiber_length,
        )?,
        transition_norm_fiber_length: g(
            "transition_norm_fiber_length",
            d.transition_norm_fiber_length,
        )?,
        max_norm_active_fiber_length: g(
            "max_norm_active_fiber_length",
            d.max_norm_active_fiber_length,
        )?,
        shallow_ascending_slope: g("shallow_ascending_slope", d.shallow_ascending_slope)?,
        minimum_value: g("minimum_value", d.minimum_value)?,
    })
}

fn read_force_velocity(c: Option<Node>, mn: &str) -> Result<ForceVelocityParams, String> {
    let d = ForceVelocityParams::default();
    let g = |tag: &str, v: f64| curve_num(c, tag, mn).map(|o| o.unwrap_or(v));
    Ok(ForceVelocityParams {
        concentric_slope_at_vmax: g("concentric_slope_at_vmax", d.concentric_slope_at_vmax)?,
        concentric_slope_near_vmax: g("concentric_slope_near_vmax", d.concentric_slope_near_vmax)?,
        isometric_slope: g("isometric_slope", d.isometric_slope)?,
        eccentric_slope_at_vmax: g("eccentric_slope_at_vmax", d.eccentric_slope_at_vmax)?,
        eccentric_slope_near_vmax: g("eccentric_slope_near_vmax", d.eccentric_slope_near_vmax)?,
        max_eccentric_velocity_force_multiplier: g(
            "max_eccentric_velocity_force_multiplier",
            d.max_eccentric_velocity_force_multiplier,
        )?,
        concentric_curviness: g("concentric_curviness", d.concentric_curviness)?,
        eccentric_curviness: g("eccentric_curviness", d.eccentric_curviness)?,
    })
}

fn read_fiber_force_length(c: Option<Node>, mn: &str) -> Result<FiberForceLengthParams, String> {
    let d = FiberForceLengthParams::default();
    let g = |tag: &str| curve_num(c, tag, mn);
    Ok(FiberForceLengthParams {
        strain_at_zero_force: g("strain_at_zero_force")?.unwrap_or(d.strain_at_zero_force),
        strain_at_one_norm_force: g("strain_at_one_norm_force")?
            .unwrap_or(d.strain_at_one_norm_force),
        stiffness_at_low_force: g("stiffness_at_low_force")?,
        stiffness_at_one_norm_force: g("stiffness_at_one_norm_force")?,
        curviness: g("curviness")?,
    })
}

fn read_tendon_force_length(c: Option<Node>, mn: &str) -> Result<TendonForceLengthParams, String> {
    let d = TendonForceLengthParams::default();
    let g = |tag: &str| curve_num(c, tag, mn);
    Ok(TendonForceLengthParams {
        strain_at_one_norm_force: g("strain_at_one_norm_force")?
            .unwrap_or(d.strain_at_one_norm_force),
        stiffness_at_one_norm_force: g("stiffness_at_one_norm_force")?,
        norm_force_at_toe_end: g("norm_force_at_toe_end")?,
        curviness: g("curviness")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(defaults: &str, forces: &str) -> String {
        format!(
            "<OpenSimDocument Version=\"40000\"><Model name=\"m\"><defaults>{defaults}</defaults>\
             <ForceSet><objects>{forces}</objects></ForceSet></Model></OpenSimDocument>"
        )
    }

    const MUSCLE: &str = "<Millard2012EquilibriumMuscle name=\"soleus_r\">\
        <max_isometric_force>3000</max_isometric_force>\
        <optimal_fiber_length>0.04</optimal_fiber_length>\
        <tendon_slack_length>0.26</tendon_slack_length>\
        <FiberForceLengthCurve><strain_at_one_norm_force>0.5</strain_at_one_norm_force>\
        </FiberForceLengthCurve></Millard2012EquilibriumMuscle>";

    #[test]
    fn absent_properties_come_from_the_defaults_block_then_opensim() {
        let d = "<Millard2012EquilibriumMuscle name=\"default\">\
            <max_contraction_velocity>12</max_contraction_velocity>\
            <ignore_tendon_compliance>true</ignore_tendon_compliance>\
            </Millard2012EquilibriumMuscle>";
        let m = import_millard_str(&model(d, MUSCLE)).unwrap();
        assert_eq!(m.len(), 1);
        let (n, p) = &m[0];
        assert_eq!(n, "soleus_r");
        assert_eq!(p.max_contraction_velocity, 12.0);
        assert!(p.ignore_tendon_compliance);
        assert_eq!(p.fiber_force_length.strain_at_one_norm_force, 0.5);
        assert_eq!(p.fiber_force_length.strain_at_zero_force, 0.0);
        assert_eq!(p.fiber_force_length.curviness, None);
        assert_eq!(p.active_force_length, ActiveForceLengthParams::default());
        assert_eq!(p.fiber_damping, 0.1);
        let m = import_millard_str(&model("", MUSCLE)).unwrap();
        assert_eq!(m[0].1.max_contraction_velocity, 10.0);
        assert!(!m[0].1.ignore_tendon_compliance);
    }

    #[test]
    fn other_muscle_classes_are_refused_naming_the_element() {
        let t = "<Thelen2003Muscle name=\"vasint_r\"><GeometryPath/></Thelen2003Muscle>";
        let e = import_millard_str(&model("", &format!("{MUSCLE}{t}"))).unwrap_err();
        assert!(
            e.contains("vasint_r") && e.contains("Thelen2003Muscle"),
            "{e}"
        );
        let a =
            "<CoordinateActuator name=\"hip\"><coordinate>hip</coordinate></CoordinateActuator>";
        assert_eq!(
            import_millard_str(&model("", &format!("{MUSCLE}{a}")))
                .unwrap()
                .len(),
            1
        );
        let bad = MUSCLE.replace("0.5</strain", "-0.5</strain");
        let e = import_millard_str(&model("", &bad)).unwrap_err();
        assert!(
            e.contains("soleus_r") && e.contains("FiberForceLengthCurve"),
            "{e}"
        );
        let c = "<ActiveForceLengthCurve/>";
        assert!(import_millard_str(&model(c, MUSCLE))
            .unwrap_err()
            .contains("<defaults>"));
    }
}
