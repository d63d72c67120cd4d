//! The variable table and modelDescription: complete, consistent with the glue and the model.
use myofmu::fmu::interface::{self, Causality, Role, Type};

#[test]
fn every_variable_is_fully_described() {
    let vars = myofmu::fmu::variables();
    let units: Vec<&str> = interface::UNITS.iter().map(|u| u.0).collect();
    for (i, v) in vars.iter().enumerate() {
        assert_eq!(v.vr as usize, i);
        assert!(!v.description.is_empty(), "{}", v.name);
        assert!(v.min < v.max || v.ty == Type::String, "{}", v.name);
        if v.ty == Type::Real {
            assert!(units.contains(&v.unit.unwrap()), "{}", v.name);
        }
        if let Some(s) = v.start {
            assert!((v.min..=v.max).contains(&s), "{}", v.name);
        }
        assert_eq!(
            v.start.is_some(),
            v.causality != Causality::Output,
            "{}",
            v.name
        );
    }
    let mut names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), vars.len(), "names are unique");
}

#[test]
fn interface_names_follow_the_model() {
    let model = myofmu::model::Model::from_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let vars = myofmu::fmu::variables();
    let names: std::collections::HashSet<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    let has = |n: &str| names.contains(n);
    for c in &model.coordinates {
        for p in ["q", "qd", "qdd"] {
            assert!(has(&format!("{p}.{}", c.name)));
        }
    }
    for c in model.leg_coordinates() {
        assert!(has(&format!("tau.{}", c.name)));
    }
    for m in &model.muscles {
        for s in ["length", "speed"] {
            assert!(has(&format!("muscle.{}.{s}", m.name)));
        }
        for c in model.leg_coordinates() {
            let n = format!("muscle.{}.moment_arm.{}", m.name, c.name);
            assert!(has(&n), "{n}");
        }
    }
    for n in [
        "q.hip_flexion_r",
        "qdd.pelvis_ty",
        "foot.force.x",
        "foot.point.z",
        "foot.torque.y",
        "derivatives",
    ] {
        assert!(has(n), "{n}");
    }
    let outputs = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .count();
    let nl = model.n_leg();
    for m in &model.muscles {
        for s in ["force", "activation", "fiber_length", "fmax"] {
            assert!(has(&format!("muscle.{}.{s}", m.name)));
        }
    }
    for c in model.leg_coordinates() {
        assert!(has(&format!("reserve.{}", c.name)));
    }
    for j in ["hip_r", "knee_r", "ankle_r"] {
        for a in ["x", "y", "z"] {
            assert!(
                has(&format!("reaction.{j}.force.{a}")) && has(&format!("reaction.{j}.moment.{a}"))
            );
        }
    }
    for n in [
        "criterion",
        "tendon",
        "activation_exponent",
        "specific_tension",
        "reserve_torque",
        "reserve_tolerance",
        "feasible",
    ] {
        assert!(has(n), "{n}");
    }
    for c in model.leg_coordinates() {
        for o in ["tau_max", "tau_min", "qdd_max", "qdd_min"] {
            assert!(has(&format!("{o}.{}", c.name)), "{o}.{}", c.name);
        }
        for i in ["task.torque_ratio", "task.qdd_ratio", "task.exertion"] {
            assert!(has(&format!("{i}.{}", c.name)), "{i}.{}", c.name);
        }
    }
    for m in &model.muscles {
        for s in ["fatigue", "ph"] {
            assert!(has(&format!("muscle.{}.{s}", m.name)));
        }
    }
    for n in [
        "capacity_mode",
        "hip_axis.max_torque",
        "torque_ratio.max",
        "qdd_ratio.max",
        "foot.max_force",
        "foot.max_acceleration",
        "foot.singular",
        "capacity.feasible",
        "capacity.failed.tau",
        "capacity.failed.qdd_ratio",
        "capacity.failed.polygon",
        "fatigue_model",
        "fatigue_threshold",
        "exertion",
        "strength_scale.hip_flexors",
        "strength_scale.ankle_dorsiflexors",
    ] {
        assert!(has(n), "{n}");
    }
    let joints = model.joints.len() - 1;
    let so = nl + model.muscles.len() * (2 + nl) + model.muscles.len() * 4 + nl + 1 + 6 * joints;
    let capacity = 4 * nl + 5 + 2;
    let fatigue = 2 * model.muscles.len();
    // leg.q/qd/qdd, the two contact errors and out_of_reach; the seat's push and its vector.
    let motion = 3 * nl + 3;
    let seat = 4;
    // The foot force the leg chose, its two angles, the largest normal force, the demand.
    let pad = 7;
    let polygon = myofmu::capacity::POLYGON_DIRECTIONS;
    // model_hash.
    let model = 1;
    // capacity.failed.<family>.
    let failed = myofmu::capacity::CAPACITY_LP_FAMILIES.len();
    // foot.position and foot.velocity.
    let foot = 6;
    assert_eq!(
        outputs,
        so + capacity + fatigue + motion + seat + pad + polygon + model + failed + foot
    );
    for n in [
        "motion_input",
        "contact.position.x",
        "contact.pitch_acceleration",
        "leg.qdd.knee_angle_r",
        "contact.out_of_reach",
        "seat.point.y",
        "seat.normal.y",
        "seat.max_force",
        "seat.normal_force",
        "seat.force.z",
        "foot_load",
        "pad.normal.x",
        "pad.normal_force",
        "pad.friction",
        "foot.applied_force.y",
        "foot.applied_force_angle",
        "foot.applied_force_lateral",
        "pad.max_normal_force",
        "pad.demand",
        "capacity_polygon",
        "foot.polygon.deg0",
        "foot.polygon.deg350",
    ] {
        assert!(has(n), "{n}");
    }
    assert!(vars
        .iter()
        .all(|v| !matches!(v.role, Role::Tau(l) if l >= nl)));
}

#[test]
fn every_declared_log_category_is_accepted() {
    // The categories of the XML the FMU ships, each switched on alone through the glue.
    let xml = interface::model_description(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let names: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("Category"))
        .filter_map(|n| n.attribute("name"))
        .collect();
    assert_eq!(names.len(), 5, "{names:?}");
    let mut log = myofmu::fmi::Logger::new(None, std::ptr::null_mut(), "i", false);
    for n in &names {
        log.set_debug_logging(true, &[n])
            .unwrap_or_else(|e| panic!("{n}: {e}"));
    }
    assert!(log.set_debug_logging(true, &["logNothing"]).is_err());
}

#[test]
fn guid_is_that_of_the_embedded_model_and_changes_with_it() {
    let g = interface::guid(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    assert_eq!(g, myofmu::fmu::GUID);
    let xml = interface::model_description(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    assert!(xml.contains(&format!("guid=\"{g}\"")));
    let other = myofmu::fmu::EMBEDDED_MODEL.replacen('{', "{ ", 1);
    assert_ne!(interface::guid(&other).unwrap(), g);
}

#[test]
fn model_structure_lists_every_output_with_its_inputs() {
    let xml = interface::model_description(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let vars: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    let index = |name: &str| {
        vars.iter()
            .position(|v| v.attribute("name") == Some(name))
            .unwrap()
            + 1
    };
    // None: no `dependencies` attribute, i.e. every known.
    let unknowns = |section: &str| -> Vec<(usize, Option<Vec<usize>>)> {
        doc.descendants()
            .find(|n| n.has_tag_name(section))
            .unwrap()
            .children()
            .filter(|n| n.has_tag_name("Unknown"))
            .map(|n| {
                (
                    n.attribute("index").unwrap().parse().unwrap(),
                    n.attribute("dependencies").map(|deps| {
                        deps.split_whitespace()
                            .map(|d| d.parse().unwrap())
                            .collect()
                    }),
                )
            })
            .collect()
    };
    let outputs = unknowns("Outputs");
    let initial = unknowns("InitialUnknowns");
    let n_out = vars
        .iter()
        .filter(|v| v.attribute("causality") == Some("output"))
        .count();
    assert_eq!(outputs.len(), n_out);
    assert_eq!(initial.len(), n_out);
    for (i, deps) in &outputs {
        let deps = deps.as_ref().expect("stepping outputs list their inputs");
        assert_eq!(vars[i - 1].attribute("causality"), Some("output"));
        assert!(deps.windows(2).all(|w| w[0] < w[1]));
        assert!(deps
            .iter()
            .all(|d| vars[d - 1].attribute("causality") == Some("input")));
    }
    let deps_of = |name: &str| {
        outputs
            .iter()
            .find(|o| o.0 == index(name))
            .unwrap()
            .1
            .clone()
            .unwrap()
    };
    let tau = deps_of("tau.knee_angle_r");
    for n in [
        "q.pelvis_tilt",
        "qd.knee_angle_r",
        "qdd.pelvis_ty",
        "foot.force.y",
        "foot.torque.z",
    ] {
        assert!(tau.contains(&index(n)), "tau depends on {n}");
    }
    let len = deps_of("muscle.soleus_r.length");
    assert!(len.contains(&index("q.ankle_angle_r")));
    assert!(!len.contains(&index("qd.ankle_angle_r")));
    let speed = deps_of("muscle.soleus_r.speed");
    assert!(speed.contains(&index("qd.ankle_angle_r")));
    // In initialization every parameter matters too (the derivatives filter, the criterion,
    // the strength scales ...): the initial unknowns depend on every known.
    assert!(initial.iter().all(|(_, d)| d.is_none()));
}

/// Outputs read right after fmi2ExitInitializationMode change with parameters of
/// `initial="exact"`: each changed output must declare that dependency (here: every known).
#[test]
fn initial_outputs_declare_the_parameters_they_depend_on() {
    use crate::support::fmi_support::*;
    let xml = interface::model_description(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let vars: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    let declared: std::collections::HashMap<String, Option<Vec<usize>>> = doc
        .descendants()
        .find(|n| n.has_tag_name("InitialUnknowns"))
        .unwrap()
        .children()
        .filter(|n| n.has_tag_name("Unknown"))
        .map(|n| {
            let i: usize = n.attribute("index").unwrap().parse().unwrap();
            let deps = n
                .attribute("dependencies")
                .map(|d| d.split_whitespace().map(|x| x.parse().unwrap()).collect());
            (vars[i - 1].attribute("name").unwrap().to_string(), deps)
        })
        .collect();
    let outputs_after = |set: &dyn Fn(&Fmu)| -> Vec<f64> {
        let f = Fmu::new("init");
        set(&f);
        f.setup(0.0);
        f.set("q.knee_angle_r", -0.6);
        f.set("qd.hip_flexion_r", 0.8);
        unsafe { myofmu::fmu::exports::fmi2ExitInitializationMode(f.c) };
        f.outputs()
    };
    let base = outputs_after(&|_| {});
    let names: Vec<&str> = output_vrs()
        .iter()
        .map(|&r| variables()[r as usize].name.as_str())
        .collect();
    let int = |name: &'static str, x: i32| -> Box<dyn Fn(&Fmu)> {
        Box::new(move |f: &Fmu| assert_eq!(f.set_integer(&[vr(name)], &[x]), OK))
    };
    let real = |name: &'static str, x: f64| -> Box<dyn Fn(&Fmu)> {
        Box::new(move |f: &Fmu| f.set(name, x))
    };
    type Setter = Box<dyn Fn(&Fmu)>;
    let cases: Vec<(&str, Setter)> = vec![
        ("criterion", int("criterion", 2)),
        ("tendon", int("tendon", 1)),
        ("capacity_mode", int("capacity_mode", 1)),
        ("derivatives", int("derivatives", 1)),
        ("activation_exponent", real("activation_exponent", 3.0)),
        ("reserve_torque", real("reserve_torque", 5.0)),
        (
            "muscle.soleus_r.strength_scale",
            real("muscle.soleus_r.strength_scale", 0.5),
        ),
    ];
    for (param, set) in &cases {
        let p = vars
            .iter()
            .position(|v| v.attribute("name") == Some(param))
            .unwrap()
            + 1;
        let after = outputs_after(set.as_ref());
        let changed: Vec<&str> = names
            .iter()
            .zip(base.iter().zip(&after))
            .filter(|(_, (a, b))| a.to_bits() != b.to_bits())
            .map(|(n, _)| *n)
            .collect();
        assert!(!changed.is_empty(), "{param} changes no initial output");
        for n in changed {
            if let Some(deps) = &declared[n] {
                assert!(
                    deps.contains(&p),
                    "{n} changes with {param} but does not declare it"
                );
            }
        }
    }
}

#[test]
fn the_documented_variable_table_is_current() {
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/variables.md")).unwrap();
    let spec = interface::Spec::from_model_json(myofmu::fmu::EMBEDDED_MODEL).unwrap();
    assert!(
        doc.contains(&interface::markdown_table(&spec)),
        "docs/variables.md is stale: regenerate it with `cargo run --release --bin myofmu -- describe`"
    );
}
