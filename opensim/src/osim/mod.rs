//! Importer for `.osim` models of the gait2392 family: extracts one leg with the pelvis as its
//! base into the project's own [`Model`].
//!
//! Both the OpenSim 4 layout (Version 40000 and later: a JointSet with socket-connected
//! PhysicalOffsetFrames, path points with sockets) and the older OpenSim 2.x/3.x layout
//! (Version 20000 to 39999: joints nested in their child body, `parent_body`, `location` /
//! `orientation` offsets, `<body>` and `<coordinate>` names) are read. The older layout is first
//! normalised (see `legacy`) into the same joint and path-point descriptions, so both
//! share one extraction and one set of error messages.
//!
//! Supported: Body, CustomJoint (SpatialTransform with Constant, LinearFunction, SimmSpline,
//! MultiplierFunction and PolynomialFunction, each axis as the file gives it), PinJoint (a
//! rotation about the joint frames' common z), PhysicalOffsetFrame, Coordinate, the leg's
//! CoordinateCouplerConstraints (its dependent coordinate, Rajagopal et al. 2016's patella, is
//! no coordinate of the model: the axes it drives follow the independent one through the
//! coupler), Thelen2003Muscle with GeometryPath of PathPoint, ConditionalPathPoint and
//! MovingPathPoint. [`import_skeleton_str`] reads the skeleton alone, for models whose muscles
//! are not read into the model yet (Millard2012EquilibriumMuscle); [`import_millard_str`]
//! reads those muscles' parameters and curves (`millard`). Anything else the leg depends on
//! (wrapping, other constraints, other joint or muscle classes) is an error that names the
//! element and its owner; it is never skipped silently. The `<defaults>` block describes no
//! element of the skeleton and is not read.
mod legacy;
mod millard;
mod source;

pub use millard::import_millard_str;

use myofmu::model::functions::{Function, Spline};
use myofmu::model::{
    Body, Coordinate, Joint, Model, Muscle, Offset, PathPoint, TransformAxis, FORMAT, PELVIS_DOF,
};
use myofmu::muscle::ThelenParams;
use roxmltree::{Document, Node};
use source::{
    child, flag, last_component, name, num, numbers, objects, pair, set_objects, socket_body, text,
    vec3, JointSrc, PathSets,
};
use std::path::Path;

/// The importer reads models of the gait2392 family (its muscles and joints), which OpenSim
/// distributes under CC BY 3.0 with this credit; the file's own `<credits>` follow it.
const CREDITS: &str =
    "Delp S.L., Loan J.P., Hoy M.G., Zajac F.E., Topp E.L., Rosen J.M. (1990) An \
interactive graphics-based model of the lower extremity to study orthopaedic surgical procedures. \
IEEE Trans Biomed Eng 37:757-767; OpenSim gait2392 model (Thelen, Seth, Anderson, Delp), \
CC BY 3.0. Imported by myofmu.";

/// [`CREDITS`] and what the model file itself credits (whitespace folded), if anything.
fn credits(model: Node, source: &str) -> String {
    let own = child(model, "credits")
        .map(|c| text(c).split_whitespace().collect::<Vec<_>>().join(" "))
        .filter(|c| !c.is_empty());
    match own {
        Some(c) => format!("{CREDITS} Credits in {source}: {c}"),
        None => format!("{CREDITS} {source} gives no credits of its own."),
    }
}

/// Reads `path` and extracts leg `side` ("r" or "l").
pub fn import_file(path: &Path, side: &str) -> Result<Model, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let source = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    import_str(&text, side, &source).map_err(|e| format!("{}: {e}", path.display()))
}

/// The names of every Coordinate of an .osim model (both legs, the torso: what a motion
/// file of that model may have columns for).
pub fn coordinate_names(text: &str) -> Result<Vec<String>, String> {
    let doc = Document::parse(text).map_err(|e| format!("not a valid XML file: {e}"))?;
    Ok(doc
        .descendants()
        .filter(|n| n.has_tag_name("Coordinate"))
        .filter_map(|n| n.attribute("name").map(str::to_string))
        .collect())
}

/// Extracts leg `side` from the text of an .osim file; `source` names it in the model.
pub fn import_str(text: &str, side: &str, source: &str) -> Result<Model, String> {
    import(text, side, source, true)
}

/// The skeleton of leg `side` alone (bodies, joints, coordinates, couplers: no muscles), for
/// a model whose muscles are not read yet (Millard2012EquilibriumMuscle, issue 34).
pub fn import_skeleton_str(text: &str, side: &str, source: &str) -> Result<Model, String> {
    import(text, side, source, false)
}

fn import(text: &str, side: &str, source: &str, muscles: bool) -> Result<Model, String> {
    if side != "r" && side != "l" {
        return Err(format!("side must be \"r\" or \"l\", not {side:?}"));
    }
    let doc = Document::parse(text).map_err(|e| format!("not a valid XML file: {e}"))?;
    let root = doc.root_element();
    if root.tag_name().name() != "OpenSimDocument" {
        return Err(format!(
            "root element <{}> is not <OpenSimDocument>",
            root.tag_name().name()
        ));
    }
    let version: u32 = root
        .attribute("Version")
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let layout = if version >= 40000 {
        Layout::V4
    } else if (20000..30500).contains(&version) {
        Layout::Legacy
    } else if version >= 30500 {
        return Err(format!(
            "OpenSimDocument Version {version}: a pre-release OpenSim 4.0 format, not read \
             (OpenSim 2.x, 3.x and 4 are); open the model in OpenSim 4 and save it again"
        ));
    } else {
        return Err(format!(
            "OpenSimDocument Version {version}: the OpenSim 1.x format is not read (OpenSim 2.x, \
             3.x and 4 are); open the model in OpenSim 4 and save it again"
        ));
    };
    let model = child(root, "Model").ok_or("no <Model> element")?;
    let mut out = Model {
        format: FORMAT.into(),
        name: format!("{}_{side}", model.attribute("name").unwrap_or("model")),
        side: side.into(),
        source: source.into(),
        credits: credits(model, source),
        gravity: match child(model, "gravity") {
            Some(g) => vec3(g, "Model gravity")?,
            None => [0.0, -9.80665, 0.0],
        },
        bodies: vec![],
        joints: vec![],
        coordinates: vec![],
        muscles: vec![],
        whole_body_mass: None,
    };
    let bodies: Vec<Node> = set_objects(model, "BodySet")
        .filter(|n| n.has_tag_name("Body"))
        .collect();
    let mut whole = 0.0;
    for b in &bodies {
        whole += read_body(*b, layout)?.mass;
    }
    out.whole_body_mass = Some(whole);
    let joints: Vec<JointSrc> = match layout {
        Layout::V4 => set_objects(model, "JointSet")
            .map(v4_joint)
            .collect::<Result<_, _>>()?,
        Layout::Legacy => legacy::joints(&bodies)?,
    };

    // The chain: the joint from ground to the pelvis, then every joint whose parent is
    // already in the leg and whose child carries the side suffix, in tree order.
    // Each entry indexes `joints`.
    let suffix = format!("_{side}");
    let mut chain: Vec<usize> = vec![];
    for (k, j) in joints.iter().enumerate() {
        if j.parent.is_none() {
            if j.child != "pelvis" {
                return Err(format!(
                    "joint {}: ground's child is {:?}, expected the pelvis",
                    name(j.node),
                    j.child
                ));
            }
            chain.push(k);
        }
    }
    if chain.len() != 1 {
        return Err("missing bodies: no single joint from ground to a body named pelvis".into());
    }
    let mut grew = true;
    while grew {
        grew = false;
        for (k, j) in joints.iter().enumerate() {
            if let Some(p) = &j.parent {
                let known = chain.iter().any(|&c| &joints[c].child == p);
                let have = chain.iter().any(|&c| joints[c].child == j.child);
                if known && !have && j.child.ends_with(&suffix) {
                    chain.push(k);
                    grew = true;
                }
            }
        }
    }
    let chain: Vec<&JointSrc> = chain.iter().map(|&k| &joints[k]).collect();
    for need in ["femur", "tibia", "calcn"] {
        if !chain.iter().any(|c| c.child == format!("{need}{suffix}")) {
            return Err(format!(
                "missing bodies: no body {need}{suffix} joined to the pelvis chain"
            ));
        }
    }

    for j in &chain {
        let b = bodies
            .iter()
            .find(|b| name(**b) == j.child)
            .ok_or_else(|| {
                format!(
                    "missing bodies: joint {} names body {:?}, not in the BodySet",
                    name(j.node),
                    j.child
                )
            })?;
        out.bodies.push(read_body(*b, layout)?);
    }
    // A PinJoint is checked against OpenSim in the OpenSim 4 layout only.
    if let Some(j) = chain
        .iter()
        .find(|j| layout == Layout::Legacy && j.node.has_tag_name("PinJoint"))
    {
        return Err(format!(
            "joint {}: <PinJoint> is read in the OpenSim 4 layout only; open the model in \
             OpenSim 4 and save it again",
            name(j.node)
        ));
    }
    let couplers = read_couplers(model, &chain)?;
    // Coordinates of the chain's joints, pelvis first; a coupler's dependent coordinate is
    // none of them (the axes it drives follow the independent one, `read_joint`).
    for (ji, j) in chain.iter().enumerate() {
        let cs = &j.coordinates;
        if ji == 0 && cs.len() != PELVIS_DOF {
            return Err(format!(
                "joint {}: the pelvis joint has {} coordinates, expected {PELVIS_DOF}",
                name(j.node),
                cs.len()
            ));
        }
        for &c in cs {
            if couplers.iter().any(|k| k.dependent == name(c)) {
                continue;
            }
            out.coordinates.push(Coordinate {
                name: name(c).into(),
                range: match child(c, "range") {
                    Some(r) => pair(r, &format!("coordinate {} range", name(c)))?,
                    None => [-f64::INFINITY, f64::INFINITY],
                },
                default_value: child(c, "default_value")
                    .map(|v| num(v, "default_value"))
                    .transpose()?
                    .unwrap_or(0.0),
                locked: flag(c, "locked"),
                clamped: flag(c, "clamped"),
                rotational: true,
                joint: ji,
            });
        }
    }
    for (ji, j) in chain.iter().enumerate() {
        let joint = read_joint(j, &out, &chain, &couplers)?;
        for (i, a) in joint.axes.iter().enumerate() {
            // A coupled axis follows the independent coordinate of another joint, by design.
            if matches!(a.function, Function::Coupled { .. }) {
                continue;
            }
            if let Some(c) = a.coordinate {
                if i >= 3 && !joint.axes[..3].iter().any(|r| r.coordinate == Some(c)) {
                    out.coordinates[c].rotational = false;
                }
                if out.coordinates[c].joint != ji {
                    return Err(format!(
                        "joint {}: axis driven by coordinate {} of another joint",
                        joint.name, out.coordinates[c].name
                    ));
                }
            }
        }
        out.joints.push(joint);
    }

    // Muscles whose every path point lies on the leg (pelvis included), at least one beyond it.
    let leg_bodies: Vec<&str> = chain.iter().map(|c| c.child.as_str()).collect();
    if !muscles {
        out.validate()?;
        return Ok(out);
    }
    for f in set_objects(model, "ForceSet") {
        let Some(path) = layout.path(f) else {
            continue;
        };
        let pts: Vec<Node> = path.points.map(objects).into_iter().flatten().collect();
        let fname = name(f);
        if pts.is_empty() {
            if fname.ends_with(&suffix) {
                return Err(format!(
                    "muscle {fname}: its GeometryPath has no path points"
                ));
            }
            continue;
        }
        let frames: Vec<String> = pts
            .iter()
            .map(|p| layout.point_body(*p))
            .collect::<Result<_, _>>()?;
        let on_leg = frames.iter().all(|b| leg_bodies.contains(&b.as_str()));
        let beyond_pelvis = frames.iter().any(|b| b != "pelvis");
        if !(on_leg && beyond_pelvis) {
            continue;
        }
        if f.tag_name().name() != "Thelen2003Muscle" {
            return Err(format!(
                "{fname}: <{}> is not supported on the leg (only Thelen2003Muscle); convert it or remove it",
                f.tag_name().name()
            ));
        }
        if let Some(w) = path.wraps.map(objects).into_iter().flatten().next() {
            return Err(format!(
                "muscle {fname}: path wrap {:?} ({}): wrapping is not supported; remove the wrap from the path",
                name(w),
                w.tag_name().name()
            ));
        }
        let mut points = vec![];
        for (p, body) in pts.iter().zip(&frames) {
            points.push(read_point(*p, body, &out, fname, layout)?);
        }
        if points.len() < 2 {
            return Err(format!("muscle {fname}: fewer than two path points"));
        }
        out.muscles.push(Muscle {
            name: fname.into(),
            params: read_thelen(f, layout)?,
            path: points,
            fatigue_group: None,
        });
    }
    if out.muscles.is_empty() {
        return Err(format!("no muscle of the {side} leg found in the ForceSet"));
    }
    out.validate()?;
    out.assign_fatigue_groups()?;
    Ok(out)
}

/// The two layouts of an .osim file.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Layout {
    /// OpenSim 4 (Version 40000 and later).
    V4,
    /// OpenSim 2.x and 3.x (Version 20000 to 30499; see `legacy`).
    Legacy,
}

impl Layout {
    /// The path sets of a force; None when it has no geometry path.
    fn path<'a>(self, f: Node<'a, 'a>) -> Option<PathSets<'a>> {
        match self {
            Layout::V4 => child(f, "GeometryPath").map(|path| PathSets {
                points: child(path, "PathPointSet"),
                wraps: child(path, "PathWrapSet"),
            }),
            Layout::Legacy => legacy::path(f),
        }
    }

    /// The body a path point is attached to.
    fn point_body(self, p: Node) -> Result<String, String> {
        match self {
            Layout::V4 => socket_body(p, "socket_parent_frame"),
            Layout::Legacy => legacy::point_body(p),
        }
    }

    /// The element naming a path point's coordinate: `which` is "" (ConditionalPathPoint)
    /// or "x_", "y_", "z_" (MovingPathPoint).
    fn point_coordinate<'a>(self, p: Node<'a, 'a>, which: &str) -> Option<Node<'a, 'a>> {
        match self {
            Layout::V4 => child(p, &format!("socket_{which}coordinate")),
            Layout::Legacy => legacy::point_coordinate(p, which),
        }
    }

    /// A MovingPathPoint's location function element for axis "x", "y" or "z".
    fn moving_location<'a>(self, p: Node<'a, 'a>, ax: &str) -> Option<Node<'a, 'a>> {
        match self {
            Layout::V4 => child(p, &format!("{ax}_location")),
            Layout::Legacy => legacy::moving_location(p, ax),
        }
    }
}

/// An OpenSim 4 joint of the JointSet, resolving its offset frames.
fn v4_joint<'a>(j: Node<'a, 'a>) -> Result<JointSrc<'a>, String> {
    let (p, parent_offset) = joint_frame(j, "socket_parent_frame")?;
    let (c, child_offset) = joint_frame(j, "socket_child_frame")?;
    Ok(JointSrc {
        node: j,
        parent: (p != "ground").then_some(p),
        child: c,
        parent_offset,
        child_offset,
        coordinates: child(j, "coordinates")
            .map(|c| {
                c.children()
                    .filter(|n| n.has_tag_name("Coordinate"))
                    .collect::<Vec<_>>()
            })
            .unwrap_or_default(),
    })
}

fn joint_frame(j: Node, tag: &str) -> Result<(String, Offset), String> {
    let s = child(j, tag)
        .map(text)
        .ok_or_else(|| format!("joint {}: no <{tag}>", name(j)))?;
    let local = last_component(s);
    let frames = child(j, "frames")
        .map(|f| f.children().filter(|c| c.is_element()).collect::<Vec<_>>())
        .unwrap_or_default();
    if let Some(f) = frames.iter().find(|f| name(**f) == local) {
        if !f.has_tag_name("PhysicalOffsetFrame") {
            return Err(format!(
                "joint {}: frame <{}> is not supported",
                name(j),
                f.tag_name().name()
            ));
        }
        let body = socket_body(*f, "socket_parent")?;
        let off = Offset {
            translation: child(*f, "translation")
                .map(|t| vec3(t, "translation"))
                .transpose()?
                .unwrap_or_default(),
            orientation: child(*f, "orientation")
                .map(|t| vec3(t, "orientation"))
                .transpose()?
                .unwrap_or_default(),
        };
        return Ok((body, off));
    }
    // A socket naming the body directly: no offset.
    let body = socket_body(j, tag)?;
    Ok((body, Offset::default()))
}

fn read_body(b: Node, layout: Layout) -> Result<Body, String> {
    let what = |p: &str| format!("body {} {p}", name(b));
    let inertia: Vec<f64> = match layout {
        Layout::V4 => child(b, "inertia")
            .map(|n| numbers(n, &what("inertia")))
            .transpose()?
            .unwrap_or_default(),
        Layout::Legacy => legacy::inertia(b)?.to_vec(),
    };
    let inertia: [f64; 6] = match inertia.len() {
        6 => inertia.try_into().unwrap(),
        _ => {
            return Err(format!(
                "{}: expected 6 numbers (xx yy zz xy xz yz)",
                what("inertia")
            ))
        }
    };
    Ok(Body {
        name: name(b).into(),
        mass: num(
            child(b, "mass").ok_or_else(|| what("has no <mass>"))?,
            &what("mass"),
        )?,
        mass_center: vec3(
            child(b, "mass_center").ok_or_else(|| what("has no <mass_center>"))?,
            &what("mass_center"),
        )?,
        inertia,
    })
}

fn read_joint(
    src: &JointSrc,
    m: &Model,
    chain: &[&JointSrc],
    couplers: &[Coupler],
) -> Result<Joint, String> {
    let j = src.node;
    let jn = name(j);
    let parent = src
        .parent
        .as_ref()
        .map(|p| chain.iter().position(|c| &c.child == p).unwrap());
    let joint = |axes: Vec<TransformAxis>| Joint {
        name: jn.into(),
        parent,
        parent_offset: src.parent_offset.clone(),
        child_offset: src.child_offset.clone(),
        axes: axes.try_into().unwrap(),
    };
    let coordinate = |c: &str, what: &str| -> Result<(usize, Option<&Coupler>), String> {
        let k = couplers.iter().find(|k| k.dependent == c);
        let own = k.map_or(c, |k| k.independent.as_str());
        let i = m
            .coordinate_index(own)
            .ok_or_else(|| format!("{what}: coordinate {c:?} is not a coordinate of this leg"))?;
        Ok((i, k))
    };
    if j.has_tag_name("PinJoint") {
        // Simbody's Pin: a rotation about the z axis the frames F and M share.
        let [c] = src.coordinates.as_slice() else {
            return Err(format!(
                "joint {jn}: a PinJoint has one coordinate, not {}",
                src.coordinates.len()
            ));
        };
        let (c, k) = coordinate(name(*c), &format!("joint {jn}"))?;
        let identity = Function::Linear {
            slope: 1.0,
            intercept: 0.0,
        };
        let fixed = |axis: [f64; 3]| TransformAxis {
            axis,
            coordinate: None,
            function: Function::Constant { value: 0.0 },
        };
        let mut axes = vec![TransformAxis {
            axis: [0.0, 0.0, 1.0],
            coordinate: Some(c),
            function: coupled(identity, k),
        }];
        axes.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]].map(fixed));
        axes.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].map(fixed));
        return Ok(joint(axes));
    }
    if !j.has_tag_name("CustomJoint") {
        return Err(format!(
            "joint {jn}: <{}> is not supported (only CustomJoint and PinJoint)",
            j.tag_name().name()
        ));
    }
    let st =
        child(j, "SpatialTransform").ok_or_else(|| format!("joint {jn}: no <SpatialTransform>"))?;
    let order = [
        "rotation1",
        "rotation2",
        "rotation3",
        "translation1",
        "translation2",
        "translation3",
    ];
    let mut axes = vec![];
    for an in order {
        let ta = st
            .children()
            .find(|c| c.has_tag_name("TransformAxis") && name(*c) == an)
            .ok_or_else(|| format!("joint {jn}: no TransformAxis {an}"))?;
        let what = format!("joint {jn} {an}");
        let axis = vec3(
            child(ta, "axis").ok_or_else(|| format!("{what}: no <axis>"))?,
            &what,
        )?;
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if norm < 1e-12 {
            return Err(format!("{what}: zero axis"));
        }
        let coords: Vec<&str> = child(ta, "coordinates")
            .map(text)
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let (coordinate, coupler) = match coords.as_slice() {
            [] => (None, None),
            [c] => {
                let (c, k) = coordinate(c, &what)?;
                (Some(c), k)
            }
            _ => {
                return Err(format!(
                    "{what}: functions of several coordinates are not supported"
                ))
            }
        };
        let fnode = ta
            .children()
            .find(|c| c.is_element() && !matches!(c.tag_name().name(), "coordinates" | "axis"))
            .ok_or_else(|| format!("{what}: no function"))?;
        let function = coupled(read_function(fnode, &what)?, coupler);
        if coordinate.is_none() && !function.is_constant() {
            return Err(format!(
                "{what}: a non-constant function with no coordinate"
            ));
        }
        axes.push(TransformAxis {
            axis: axis.map(|a| a / norm),
            coordinate,
            function,
        });
    }
    Ok(joint(axes))
}

/// A transform's function of a coupler's dependent coordinate, as a function of its
/// independent one; any other unchanged.
fn coupled(f: Function, k: Option<&Coupler>) -> Function {
    match k {
        Some(k) => Function::Coupled {
            function: Box::new(f),
            coupler: Box::new(k.function.clone()),
        },
        None => f,
    }
}

/// An enforced CoordinateCouplerConstraint of one leg: `dependent = function(independent)`,
/// the file's `scale_factor` folded into `function` (opensim-core's CompoundFunction).
struct Coupler {
    independent: String,
    dependent: String,
    function: Function,
}

/// The leg's CoordinateCouplerConstraints (those of other chains, e.g. the other leg's, are
/// left out); any other constraint, or a coupler that is off or links the leg to the rest,
/// is an error naming it.
fn read_couplers(model: Node, chain: &[&JointSrc]) -> Result<Vec<Coupler>, String> {
    let on_leg = |c: &str| {
        chain
            .iter()
            .any(|j| j.coordinates.iter().any(|n| name(*n) == c))
    };
    let mut out = vec![];
    for c in set_objects(model, "ConstraintSet") {
        let what = format!("constraint <{}> {:?}", c.tag_name().name(), name(c));
        if !c.has_tag_name("CoordinateCouplerConstraint") {
            return Err(format!(
                "{what}: only CoordinateCouplerConstraint is supported; remove it from the model"
            ));
        }
        let field = |tag: &str| {
            child(c, tag)
                .map(text)
                .filter(|t| !t.is_empty())
                .ok_or_else(|| format!("{what}: no <{tag}>"))
        };
        let dependent = field("dependent_coordinate_name")?;
        let independent: Vec<&str> = field("independent_coordinate_names")?
            .split_whitespace()
            .collect();
        let [independent] = independent.as_slice() else {
            return Err(format!(
                "{what}: couplers of several independent coordinates are not supported"
            ));
        };
        match (on_leg(independent), on_leg(dependent)) {
            (false, false) => continue,
            (true, true) => {}
            _ => {
                return Err(format!(
                    "{what}: couples {independent} and {dependent}, not both of the leg"
                ))
            }
        }
        if child(c, "isEnforced").is_some_and(|e| text(e) != "true") {
            return Err(format!(
                "{what}: not enforced, {dependent} would be free: not supported; enforce it \
                 or remove it"
            ));
        }
        let fnode = child(c, "coupled_coordinates_function")
            .ok_or_else(|| format!("{what}: no <coupled_coordinates_function>"))?;
        let f = read_function(fnode, &what)?;
        let scale = child(c, "scale_factor")
            .map(|s| num(s, &what))
            .transpose()?
            .unwrap_or(1.0);
        let dep_node = chain
            .iter()
            .flat_map(|j| &j.coordinates)
            .find(|n| name(**n) == dependent);
        if dep_node.is_some_and(|n| flag(*n, "locked")) {
            return Err(format!(
                "{what}: its dependent coordinate {dependent} is locked: not supported"
            ));
        }
        if out.iter().any(|k: &Coupler| k.dependent == dependent) {
            return Err(format!("{what}: a second coupler of {dependent}"));
        }
        out.push(Coupler {
            independent: (*independent).into(),
            dependent: dependent.into(),
            function: if scale == 1.0 {
                f
            } else {
                Function::Multiplier {
                    scale,
                    function: Box::new(f),
                }
            },
        });
    }
    // The independent coordinate must be a coordinate of its own (no chains of couplers).
    if let Some(k) = out
        .iter()
        .find(|k| out.iter().any(|o| o.dependent == k.independent))
    {
        return Err(format!(
            "coupler of {}: its independent coordinate {} is itself coupled: not supported",
            k.dependent, k.independent
        ));
    }
    Ok(out)
}

/// One OpenSim function element (possibly the `<function>` wrapper of a MultiplierFunction).
fn read_function(f: Node, what: &str) -> Result<Function, String> {
    let f = if matches!(
        f.tag_name().name(),
        "function"
            | "coupled_coordinates_function"
            | "x_location"
            | "y_location"
            | "z_location"
            | "XAttachment"
            | "YAttachment"
            | "ZAttachment"
    ) {
        f.children()
            .find(|c| c.is_element())
            .ok_or_else(|| format!("{what}: empty <{}>", f.tag_name().name()))?
    } else {
        f
    };
    let w = format!("{what} <{}>", f.tag_name().name());
    match f.tag_name().name() {
        "Constant" => Ok(Function::Constant {
            value: num(
                child(f, "value").ok_or_else(|| format!("{w}: no <value>"))?,
                &w,
            )?,
        }),
        "LinearFunction" => match numbers(
            child(f, "coefficients").ok_or_else(|| format!("{w}: no <coefficients>"))?,
            &w,
        )?
        .as_slice()
        {
            [s, i] => Ok(Function::Linear {
                slope: *s,
                intercept: *i,
            }),
            _ => Err(format!("{w}: expected 2 coefficients")),
        },
        "SimmSpline" => {
            let x = numbers(child(f, "x").ok_or_else(|| format!("{w}: no <x>"))?, &w)?;
            let y = numbers(child(f, "y").ok_or_else(|| format!("{w}: no <y>"))?, &w)?;
            Ok(Function::SimmSpline(
                Spline::new(x, y).map_err(|e| format!("{w}: {e}"))?,
            ))
        }
        "MultiplierFunction" => {
            let inner = child(f, "function").ok_or_else(|| format!("{w}: no <function>"))?;
            let scale = child(f, "scale")
                .map(|s| num(s, &w))
                .transpose()?
                .unwrap_or(1.0);
            Ok(Function::Multiplier {
                scale,
                function: Box::new(read_function(inner, &w)?),
            })
        }
        "PolynomialFunction" => {
            let c = numbers(
                child(f, "coefficients").ok_or_else(|| format!("{w}: no <coefficients>"))?,
                &w,
            )?;
            if c.is_empty() {
                return Err(format!("{w}: no coefficients"));
            }
            Ok(Function::Polynomial { coefficients: c })
        }
        other => Err(format!(
            "{what}: function <{other}> is not supported (Constant, LinearFunction, SimmSpline, \
             MultiplierFunction, PolynomialFunction are); refit it as a SimmSpline"
        )),
    }
}

fn read_point(
    p: Node,
    body: &str,
    m: &Model,
    muscle: &str,
    layout: Layout,
) -> Result<PathPoint, String> {
    let what = format!("muscle {muscle} path point {:?}", name(p));
    let body = m
        .body_index(body)
        .ok_or_else(|| format!("{what}: body {body} is not on the leg"))?;
    let coord = |which: &str| -> Result<Option<usize>, String> {
        let Some(n) = layout.point_coordinate(p, which) else {
            return Ok(None);
        };
        match text(n) {
            "" => Ok(None),
            s => {
                let c = last_component(s);
                m.coordinate_index(c).map(Some).ok_or_else(|| {
                    format!(
                        "{what}: <{}> {c:?} is not a coordinate of this leg",
                        n.tag_name().name()
                    )
                })
            }
        }
    };
    let location = || -> Result<[f64; 3], String> {
        vec3(
            child(p, "location").ok_or_else(|| format!("{what}: no <location>"))?,
            &what,
        )
    };
    match p.tag_name().name() {
        "PathPoint" => Ok(PathPoint::Fixed { body, location: location()? }),
        "ConditionalPathPoint" => Ok(PathPoint::Conditional {
            body,
            location: location()?,
            coordinate: coord("")?.ok_or_else(|| format!("{what}: no coordinate"))?,
            range: pair(child(p, "range").ok_or_else(|| format!("{what}: no <range>"))?, &what)?,
        }),
        "MovingPathPoint" => {
            let mut loc = vec![];
            for ax in ["x", "y", "z"] {
                let f = layout.moving_location(p, ax).ok_or_else(|| format!("{what}: no <{ax}_location>"))?;
                let c = coord(&format!("{ax}_"))?;
                let func = read_function(f, &what)?;
                if c.is_none() && !func.is_constant() {
                    return Err(format!("{what}: {ax}_location varies but has no coordinate"));
                }
                loc.push((c, func));
            }
            Ok(PathPoint::Moving { body, location: loc.try_into().unwrap() })
        }
        other => Err(format!("{what}: <{other}> is not supported (PathPoint, ConditionalPathPoint, MovingPathPoint are)")),
    }
}

fn read_thelen(f: Node, layout: Layout) -> Result<ThelenParams, String> {
    let mn = name(f);
    // OpenSim's Thelen2003Muscle defaults, for properties a file leaves out.
    let get = |tag: &str, default: Option<f64>| -> Result<f64, String> {
        let n = match layout {
            Layout::V4 => child(f, tag),
            Layout::Legacy => legacy::muscle_property(f, tag),
        };
        match n {
            Some(n) => num(n, &format!("muscle {mn} {tag}")),
            None => default.ok_or_else(|| format!("muscle {mn}: no <{tag}>")),
        }
    };
    let p = ThelenParams {
        max_isometric_force: get("max_isometric_force", None)?,
        optimal_fiber_length: get("optimal_fiber_length", None)?,
        tendon_slack_length: get("tendon_slack_length", None)?,
        pennation_angle_at_optimal: get("pennation_angle_at_optimal", Some(0.0))?,
        max_contraction_velocity: get("max_contraction_velocity", Some(10.0))?,
        fmax_tendon_strain: get("FmaxTendonStrain", Some(0.04))?,
        fmax_muscle_strain: get("FmaxMuscleStrain", Some(0.6))?,
        kshape_active: get("KshapeActive", Some(0.45))?,
        kshape_passive: get("KshapePassive", Some(5.0))?,
        af: get("Af", Some(0.25))?,
        flen: get("Flen", Some(1.4))?,
        activation_time_constant: get("activation_time_constant", Some(0.015))?,
        deactivation_time_constant: get("deactivation_time_constant", Some(0.05))?,
        minimum_activation: get("minimum_activation", Some(0.01))?,
    };
    if !(p.max_isometric_force > 0.0 && p.optimal_fiber_length > 0.0 && p.tendon_slack_length > 0.0)
    {
        return Err(format!("muscle {mn}: max_isometric_force, optimal_fiber_length and tendon_slack_length must be positive"));
    }
    Ok(p)
}

/// The skeleton of leg `side` ([`import_skeleton_str`]) and the GeometryPath of every force
/// on the leg, WrapCylinders included, whatever its muscle class: the paths of a model whose
/// muscles are not read yet (Rajagopal et al. 2016's Millard2012EquilibriumMuscles). OpenSim 4
/// files only. A wrap other than a WrapCylinder is an error naming it.
pub fn import_paths_str(
    xml: &str,
    side: &str,
    source: &str,
) -> Result<(Model, Vec<myofmu::model::wrap::WrappedPath>), String> {
    use myofmu::model::wrap::{PathWrap, WrappedPath};
    let model = import_skeleton_str(xml, side, source)?;
    let doc = Document::parse(xml).map_err(|e| format!("not a valid XML file: {e}"))?;
    let root = child(doc.root_element(), "Model").ok_or("no <Model> element")?;
    let layout = Layout::V4;
    let leg_bodies: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
    let mut out = vec![];
    for f in set_objects(root, "ForceSet") {
        let Some(path) = layout.path(f) else { continue };
        let pts: Vec<Node> = path.points.map(objects).into_iter().flatten().collect();
        let frames: Vec<String> = pts
            .iter()
            .map(|p| layout.point_body(*p))
            .collect::<Result<_, _>>()?;
        if frames.is_empty()
            || !frames.iter().all(|b| leg_bodies.contains(&b.as_str()))
            || frames.iter().all(|b| b == "pelvis")
        {
            continue;
        }
        let fname = name(f);
        let mut points = vec![];
        for (p, body) in pts.iter().zip(&frames) {
            points.push(read_point(*p, body, &model, fname, layout)?);
        }
        let mut wraps = vec![];
        for w in path.wraps.map(objects).into_iter().flatten() {
            let what = format!("muscle {fname} path wrap {:?}", name(w));
            let object = child(w, "wrap_object")
                .map(text)
                .ok_or_else(|| format!("{what}: no <wrap_object>"))?;
            let range = match child(w, "range") {
                Some(r) => {
                    let v = pair(r, &what)?;
                    [v[0] as i32, v[1] as i32]
                }
                None => [-1, -1],
            };
            wraps.push(PathWrap {
                cylinder: read_wrap_cylinder(root, &model, object, &what)?,
                range,
            });
        }
        if !wraps.is_empty() && points.iter().any(|p| !matches!(p, PathPoint::Fixed { .. })) {
            return Err(format!(
                "muscle {fname}: wrapping with conditional or moving path points is not supported"
            ));
        }
        out.push(WrappedPath {
            name: fname.into(),
            points,
            wraps,
        });
    }
    Ok((model, out))
}

/// The WrapCylinder `object` of a body of the leg; any other wrap class is an error.
fn read_wrap_cylinder(
    root: Node,
    model: &Model,
    object: &str,
    what: &str,
) -> Result<myofmu::model::wrap::WrapCylinder, String> {
    for b in set_objects(root, "BodySet") {
        let Some(set) = child(b, "WrapObjectSet") else {
            continue;
        };
        let Some(w) = objects(set).find(|w| name(*w) == object) else {
            continue;
        };
        let wn = format!("{what}: wrap object {object:?}");
        if !w.has_tag_name("WrapCylinder") {
            return Err(format!(
                "{wn}: <{}> is not supported (only WrapCylinder)",
                w.tag_name().name()
            ));
        }
        let body = model
            .body_index(name(b))
            .ok_or_else(|| format!("{wn}: on body {}, not of the leg", name(b)))?;
        let v3 = |tag: &str| {
            child(w, tag)
                .map(|n| vec3(n, &wn))
                .transpose()
                .map(Option::unwrap_or_default)
        };
        let num_of = |tag: &str| {
            child(w, tag)
                .map(|n| num(n, &wn))
                .transpose()?
                .ok_or_else(|| format!("{wn}: no <{tag}>"))
        };
        let quadrant = match child(w, "quadrant").map(text).unwrap_or("all") {
            "all" | "ALL" | "All" | "Unassigned" => None,
            q => {
                let sign = if q.starts_with('-') { -1 } else { 1 };
                let axis = match q.trim_start_matches(['-', '+']) {
                    "x" | "X" => 0,
                    "y" | "Y" => 1,
                    "z" | "Z" => 2,
                    _ => return Err(format!("{wn}: quadrant {q:?} is not understood")),
                };
                Some((axis, sign))
            }
        };
        return Ok(myofmu::model::wrap::WrapCylinder {
            name: object.into(),
            body,
            frame: Offset {
                translation: v3("translation")?,
                orientation: v3("xyz_body_rotation")?,
            },
            radius: num_of("radius")?,
            length: num_of("length")?,
            quadrant,
            active: child(w, "active").is_none_or(|a| text(a) == "true"),
        });
    }
    Err(format!("{what}: no wrap object {object:?} on any body"))
}
