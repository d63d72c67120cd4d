//! Muscle paths over OpenSim's WrapCylinder, computed as opensim-core 4.6 computes them
//! (WrapCylinder::wrapLine and _make_spiral_path, GeometryPath::applyWrapObjects; Delp and
//! Loan's SIMM wrapping, 1995). That is not the exact shortest path: the tangent points come
//! from a construction (candidates on each end's tangent lines, chosen by the quadrant, slid to
//! the plane through both path points and an apex on the cylinder), the surface path is the
//! helix between them, and the tangent points are refined toward tangency only when the path
//! has more than one wrap. With several wraps, up to eight passes each wrap the path the
//! others left (their tangent points included) until the length changes by less than 0.5 mm,
//! each tangent point's ground location frozen at its first use (`SeenInGround`). A
//! PathWrap's `method` is the ellipsoid's and is not used by a cylinder. Every point is in
//! ground here; OpenSim works in the cylinder's frame, which changes nothing beyond round-off.
//! The moment arm OpenSim's `computeMomentArm` gives for such a path is not this length's
//! slope (docs/rajagopal.md).
use super::kinematics::{offset_rotation, v3};
use super::{Model, Offset, PathPoint, Workspace};
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// An OpenSim WrapCylinder: its axis is the z of its frame, centred on the frame's origin.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WrapCylinder {
    pub name: String,
    /// Body it is fixed to.
    pub body: usize,
    /// Its frame on the body (`translation`, `xyz_body_rotation`).
    pub frame: Offset,
    pub radius: f64,
    pub length: f64,
    /// `quadrant`: (axis 0-2, sign ±1) of the side it wraps on; None for "all".
    pub quadrant: Option<(usize, i32)>,
    pub active: bool,
}

/// An OpenSim PathWrap: the cylinder and the 1-based `range` of path points it may wrap
/// between (a value below 1 meaning the path's first or last point).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PathWrap {
    pub cylinder: WrapCylinder,
    pub range: [i32; 2],
}

/// A muscle's GeometryPath: its points and its wraps, in the file's order.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WrappedPath {
    pub name: String,
    pub points: Vec<PathPoint>,
    pub wraps: Vec<PathWrap>,
}

/// What WrapObject::wrapLine returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Code {
    InsideRadius,
    NoWrap,
    Wrapped,
    Mandatory,
}

/// A successful wrap: tangent points (cylinder frame) and the length over the surface.
#[derive(Clone, Copy, Debug)]
struct Wrap {
    r1: Vector3<f64>,
    r2: Vector3<f64>,
    length: f64,
}

/// One entry of the current path: a path point, or a wrap's first or second tangent point
/// (ground), the second carrying the surface length from the first.
#[derive(Clone, Copy, Debug)]
enum Entry {
    Point(usize, Vector3<f64>),
    Tangent {
        wrap: usize,
        second: bool,
        at: Vector3<f64>,
        surface: f64,
    },
}

/// The ground location of each wrap's two tangent points as OpenSim's GeometryPath sees it:
/// a PathWrapPoint is an OpenSim Point, whose `getLocationInGround` is a cache variable of the
/// Position stage, filled at its first use in an evaluation and kept until the coordinates
/// change. A later pass that moves the point (`setLocation`) leaves it stale: every length
/// and length change then takes the location of the pass that first used it, while the wraps
/// themselves (`wrapPathSegment`, through `getLocation`) see the new one.
struct SeenInGround(Vec<[Option<Vector3<f64>>; 2]>);

impl SeenInGround {
    fn at(&mut self, e: &Entry) -> Vector3<f64> {
        match e {
            Entry::Point(_, p) => *p,
            Entry::Tangent {
                wrap, second, at, ..
            } => *self.0[*wrap][*second as usize].get_or_insert(*at),
        }
    }
}

impl Entry {
    fn at(&self) -> Vector3<f64> {
        match self {
            Entry::Point(_, p) | Entry::Tangent { at: p, .. } => *p,
        }
    }
    fn wrap(&self) -> Option<usize> {
        match self {
            Entry::Tangent { wrap, .. } => Some(*wrap),
            Entry::Point(..) => None,
        }
    }
}

/// Below this angle (0.1 degree) a tangent point counts as tangent (WrapCylinder.cpp).
const TANGENCY_THRESHOLD: f64 = 0.1 * PI / 180.0;
const MAX_ITERATIONS: usize = 100;
/// WrapMath's LINE_EPSILON and SimmMacros' ROUNDOFF_ERROR.
const LINE_EPSILON: f64 = 1e-5;
const ROUNDOFF_ERROR: f64 = 2e-13;

fn dsign(a: f64) -> i32 {
    if a >= 0.0 {
        1
    } else {
        -1
    }
}

/// WrapMath::NormalizeOrZero: the unit vector and the norm (zero below machine epsilon).
fn normalize_or_zero(v: Vector3<f64>) -> (Vector3<f64>, f64) {
    let m = v.norm();
    if m >= f64::EPSILON {
        (v / m, m)
    } else {
        (Vector3::zeros(), m)
    }
}

/// WrapMath::GetClosestPointOnLineToPoint: the point of the line through `p0` along `line`
/// closest to `pt`.
fn closest_on_line(pt: &Vector3<f64>, p0: &Vector3<f64>, line: &Vector3<f64>) -> Vector3<f64> {
    let (v1, mag) = normalize_or_zero(pt - p0);
    let (v2, _) = normalize_or_zero(*line);
    p0 + v1.dot(&v2) * mag * v2
}

/// WrapMath::IntersectLines: the closest points of lines p1p2 and p3p4 and the first's
/// parameter (fraction of p1p2); None where they are parallel.
fn intersect_lines(
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    p3: &Vector3<f64>,
    p4: &Vector3<f64>,
) -> Option<(Vector3<f64>, f64, Vector3<f64>)> {
    let (v1, mag1) = normalize_or_zero(p2 - p1);
    let (v2, _) = normalize_or_zero(p4 - p3);
    let cross = v1.cross(&v2);
    let denom = cross.norm_squared();
    if denom.abs() <= ROUNDOFF_ERROR {
        return None;
    }
    let d = p3 - p1;
    let det = |row1: &Vector3<f64>| {
        Matrix3::from_rows(&[d.transpose(), row1.transpose(), cross.transpose()]).determinant()
    };
    let t = det(&v1) / denom;
    let s = det(&v2) / denom;
    Some((p1 + s * v1, s / mag1, p3 + t * v2))
}

/// WrapMath::IntersectLineSegPlane: where segment p1p2 crosses the plane `n·x + d = 0`.
fn intersect_segment_plane(
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    n: &Vector3<f64>,
    d: f64,
) -> Option<Vector3<f64>> {
    let v = p2 - p1;
    let dot = v.dot(n);
    if dot.abs() < LINE_EPSILON {
        return None;
    }
    let t = (-d - n.dot(p1)) / dot;
    if !(-LINE_EPSILON..=1.0 + LINE_EPSILON).contains(&t) {
        return None;
    }
    Some(p1 + t * v)
}

/// WrapCylinder::wrapLine's second phase: the apex (the surface point in the plane of `p1`,
/// `p2` and the axis, nearest to, or on a far-side wrap farthest from, the muscle line's
/// point at the ratio of the ends' distances from the axis), then the tangent points `t1`,
/// `t2` slid along their lines of tangency to the plane through `p1`, `p2` and the apex.
#[allow(clippy::too_many_arguments)]
fn slide_to_apex_plane(
    r: f64,
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    p11: &Vector3<f64>,
    p22: &Vector3<f64>,
    p11_dist: f64,
    p22_dist: f64,
    far_side: bool,
    t1: &mut Vector3<f64>,
    t2: &mut Vector3<f64>,
) {
    let (p0, dn) = (Vector3::new(0.0, 0.0, -1.0), Vector3::z());
    // The apex: the surface point in the plane of p1, p2 and the axis, nearest (or, on a
    // far-side wrap, farthest from) the muscle line's point at the ratio of the ends'
    // distances from the axis.
    let t = p11_dist / (p11_dist + p22_dist);
    let mpt = p1 + t * (p2 - p1);
    let axispt = closest_on_line(&mpt, &p0, &dn);
    let l1 = normalize_or_zero(p1 - axispt).0;
    let l2 = normalize_or_zero(p2 - axispt).0;
    let plane_normal = normalize_or_zero(l1.cross(&l2).normalize()).0;
    let vert1 = normalize_or_zero(dn.cross(&plane_normal)).0;
    let vert2 = normalize_or_zero(plane_normal.cross(&dn)).0;
    let apex1 = axispt + r * vert1;
    let apex2 = axispt + r * vert2;
    let dist1 = (mpt - apex1).norm_squared();
    let dist2 = (mpt - apex2).norm_squared();
    let apex = if (dist1 < dist2) != far_side {
        apex1
    } else {
        apex2
    };
    // Slide r1, r2 along their lines of tangency to the plane through p1, p2 and the apex.
    let uu = normalize_or_zero(p1 - apex).0;
    let vv = normalize_or_zero(p2 - apex).0;
    let normal = uu.cross(&vv).normalize();
    let d = -p1.dot(&normal);
    let p11_p22 = (p11 - p22).norm_squared();
    if let Some(r1p) = intersect_segment_plane(&(*t1 - 10.0 * dn), &(*t1 + 10.0 * dn), &normal, d) {
        let c = closest_on_line(&r1p, p11, p22);
        if (c - p22).norm_squared() < p11_p22 {
            *t1 = r1p;
        }
    }
    if let Some(r2p) = intersect_segment_plane(&(*t2 - 10.0 * dn), &(*t2 + 10.0 * dn), &normal, d) {
        let c = closest_on_line(&r2p, p11, p22);
        if (c - p11).norm_squared() < p11_p22 {
            *t2 = r2p;
        }
    }
}

impl WrapCylinder {
    /// WrapCylinder::wrapLine on the segment p1p2 (cylinder frame); `single`: the path's only
    /// wrap (no tangent refinement then).
    fn wrap_line(
        &self,
        p1: &Vector3<f64>,
        p2: &Vector3<f64>,
        single: bool,
    ) -> (Code, Option<Wrap>) {
        let r = self.radius;
        let r2 = r * r;
        let p0 = Vector3::new(0.0, 0.0, -1.0);
        let dn = Vector3::z();
        let dist_sq_to_axis = |p: &Vector3<f64>| {
            let v = p0 - p;
            (v - v.dot(&dn) * dn).norm_squared()
        };
        if dist_sq_to_axis(p1) < r2 || dist_sq_to_axis(p2) < r2 {
            return (Code::InsideRadius, None);
        }
        let cyl_start = Vector3::new(0.0, 0.0, -0.5 * self.length);
        let cyl_end = Vector3::new(0.0, 0.0, 0.5 * self.length);
        let (near12, t12, near00) = intersect_lines(p1, p2, &cyl_start, &cyl_end).unwrap_or((
            Vector3::repeat(f64::NAN),
            f64::NAN,
            Vector3::repeat(f64::NAN),
        ));
        let hits = (near12 - near00).norm_squared() < r2 && t12 > 0.0 && t12 < 1.0;
        let mut code = Code::Wrapped;
        if self.quadrant.is_none() {
            if hits {
                code = Code::Mandatory;
            } else {
                return (Code::NoWrap, None);
            }
        }
        let p11 = closest_on_line(p1, &p0, &dn);
        let p22 = closest_on_line(p2, &p0, &dn);
        // Each end's two tangent-line candidates.
        let candidates = |p: &Vector3<f64>, pa: &Vector3<f64>| {
            let (vv, d) = normalize_or_zero(p - pa);
            let sin_theta = r / d;
            let dist = r * sin_theta;
            let pp = pa + dist * vv;
            let dist = (r2 - dist * dist).sqrt();
            let uu = dn.cross(&vv);
            (pp + dist * uu, pp - dist * uu, d)
        };
        let (r1a, r1b, p11_dist) = candidates(p1, &p11);
        let (r2a, r2b, p22_dist) = candidates(p2, &p22);
        let (mut t1, mut t2);
        let mut far_side = false;
        let mut long_wrap = false;
        if let Some((axis, sign)) = self.quadrant {
            if dsign(p1[axis]) == sign || dsign(p2[axis]) == sign {
                if hits {
                    code = Code::Mandatory;
                } else if dsign(p1[axis]) != dsign(p2[axis]) && dsign(near12[axis]) != sign {
                    code = Code::Wrapped;
                } else {
                    return (Code::NoWrap, None);
                }
            }
            let (r1am, r1bm, r2am, r2bm) = (r1a - p11, r1b - p11, r2a - p22, r2b - p22);
            let alpha = (r1am.dot(&r2bm) / (r1am.norm() * r2bm.norm())).acos();
            let beta = (r1bm.dot(&r2am) / (r1bm.norm() * r2am.norm())).acos();
            let on = |v: &Vector3<f64>| dsign(v[axis]) == sign;
            // (r1, r2, far side): WrapCylinder.cpp's cases, in its order.
            let ab = (r1a, r2b, alpha > beta);
            let ba = (r1b, r2a, alpha <= beta);
            let pick = if on(&r1a) && on(&r1b) {
                if on(&r2a) {
                    ba
                } else {
                    ab
                }
            } else if on(&r1a) {
                ab
            } else if on(&r1b) || on(&r2a) {
                // r1b on the wrapping side, or neither r1 and r2a.
                ba
            } else if on(&r2b) {
                ab
            } else if alpha > beta {
                (r1a, r2b, true)
            } else {
                (r1b, r2a, true)
            };
            (t1, t2, far_side) = pick;
            let sum_musc = (t1 - p1) + (t2 - p2);
            let sum_r = (t1 - p11) + (t2 - p22);
            long_wrap = sum_r.dot(&sum_musc) < 0.0;
        } else {
            let n = |v: Vector3<f64>| normalize_or_zero(v).0;
            let (r1am, r1bm, r2am, r2bm) = (n(r1a - p11), n(r1b - p11), n(r2a - p22), n(r2b - p22));
            let (d1, d2, d3, d4) = (
                r1am.dot(&r2am),
                r1am.dot(&r2bm),
                r1bm.dot(&r2am),
                r1bm.dot(&r2bm),
            );
            (t1, t2) = if d1 > d2 && d1 > d3 && d1 > d4 {
                (r1a, r2a)
            } else if d2 > d3 && d2 > d4 {
                (r1a, r2b)
            } else if d3 > d4 {
                (r1b, r2a)
            } else {
                (r1b, r2b)
            };
        }
        slide_to_apex_plane(
            r, p1, p2, &p11, &p22, p11_dist, p22_dist, far_side, &mut t1, &mut t2,
        );
        let half = self.length / 2.0;
        if (t1.z < -half || t1.z > half) && (t2.z < -half || t2.z > half) {
            return (Code::NoWrap, None);
        }
        let length = self.spiral(p1, p2, long_wrap, single, &mut t1, &mut t2);
        (
            code,
            Some(Wrap {
                r1: t1,
                r2: t2,
                length,
            }),
        )
    }

    /// WrapCylinder::_make_spiral_path: the helix's length from r1 to r2, the tangent points
    /// refined first unless `single`.
    fn spiral(
        &self,
        p1: &Vector3<f64>,
        p2: &Vector3<f64>,
        long_wrap: bool,
        single: bool,
        r1: &mut Vector3<f64>,
        r2: &mut Vector3<f64>,
    ) -> f64 {
        let dn = Vector3::z();
        let p0 = Vector3::new(0.0, 0.0, -1.0);
        let sense = if long_wrap { -1.0 } else { 1.0 };
        let mut iterations = 0;
        loop {
            let r1a = closest_on_line(r1, &p0, &dn);
            let r2a = closest_on_line(r2, &p0, &dn);
            let axial = (r2a - r1a).dot(&dn);
            let (uu, vv) = (*r1 - r1a, *r2 - r2a);
            let mut theta = uu.cross(&vv).dot(&dn).atan2(uu.dot(&vv));
            if long_wrap {
                theta = 2.0 * PI - theta;
            }
            let (x, y) = (self.radius * theta, axial);
            let length = (x * x + y * y).sqrt();
            if single {
                return length;
            }
            // The surface is drawn in 2 mm pieces; the second's start tests the tangency.
            let n = ((length / 0.002) as i64).max(1);
            if n < 2 || iterations >= MAX_ITERATIONS {
                return length;
            }
            let t = 1.0 / n as f64;
            let at = |r1: &Vector3<f64>, t: f64| {
                Rotation3::from_axis_angle(&Vector3::z_axis(), sense * t * theta) * r1
                    + dn * (t * axial)
            };
            // As opensim-core: the second test point is taken from r1 as just adjusted.
            let w1 = at(r1, t);
            let a1 = adjust_tangent_point(p1, &dn, r1, &w1);
            let w2 = at(r1, 1.0 - t);
            let a2 = adjust_tangent_point(p2, &dn, r2, &w2);
            if !(a1 || a2) {
                return length;
            }
            iterations += 1;
        }
    }
}

/// WrapCylinder::_adjust_tangent_point: moves `r` 1.5 times toward tangency with the path
/// from `p` when the angles of p→r and r→w with the axis differ by more than 0.1 degree.
fn adjust_tangent_point(
    p: &Vector3<f64>,
    dn: &Vector3<f64>,
    r: &mut Vector3<f64>,
    w: &Vector3<f64>,
) -> bool {
    let pr = normalize_or_zero(*r - p).0;
    let rw = normalize_or_zero(w - *r).0;
    let alpha = pr.dot(dn).acos();
    let omega = rw.dot(dn).acos();
    if (alpha - omega).abs() <= TANGENCY_THRESHOLD {
        return false;
    }
    let p1a = closest_on_line(p, r, dn);
    let w1a = closest_on_line(w, r, dn);
    if let Some((_, _, int)) = intersect_lines(p, w, &p1a, &w1a) {
        *r += 1.5 * (int - *r);
    } else {
        *r += Vector3::repeat(f64::NAN);
    }
    true
}

impl Model {
    /// The length (m) of a wrapped path after [`Model::kinematics`], as OpenSim's
    /// GeometryPath computes it, and how many of its wraps are engaged (ConditionalPathPoint
    /// and MovingPathPoint are not used by the wrapped models and are refused by the importer
    /// with a wrap).
    pub fn wrapped_path_length(&self, ws: &Workspace, path: &WrappedPath) -> (f64, usize) {
        let mut current: Vec<Entry> = path
            .points
            .iter()
            .enumerate()
            .filter_map(|(i, p)| match p {
                PathPoint::Fixed { body, location } => {
                    Some(Entry::Point(i, self.point_in_ground(ws, *body, location)))
                }
                _ => None,
            })
            .collect();
        let n = path.wraps.len();
        let mut seen = SeenInGround(vec![[None; 2]; path.wraps.len()]);
        if n == 0 {
            return (length_of(&current, &mut seen), 0);
        }
        // Each cylinder's frame in ground: rotation and origin.
        let frames: Vec<(Matrix3<f64>, Vector3<f64>)> = path
            .wraps
            .iter()
            .map(|w| {
                let b = &ws.bodies[w.cylinder.body];
                (
                    b.rot * offset_rotation(&w.cylinder.frame),
                    b.pos + b.rot * v3(&w.cylinder.frame.translation),
                )
            })
            .collect();
        let np = path.points.len();
        let mut order: Vec<usize> = (0..n).collect();
        let mut result = vec![Code::NoWrap; n];
        let max_passes = if n < 2 { 1 } else { 8 };
        let mut last = f64::INFINITY;
        for pass in 0..max_passes {
            for i in 0..n {
                result[i] = Code::NoWrap;
                let wi = order[i];
                let w = &path.wraps[wi];
                current.retain(|e| e.wrap() != Some(wi));
                if !w.cylinder.active {
                    continue;
                }
                let lo = if w.range[0] < 1 {
                    0
                } else {
                    w.range[0] as usize - 1
                };
                let hi = if w.range[1] < 1 {
                    np - 1
                } else {
                    w.range[1] as usize - 1
                };
                let find = |k: usize| {
                    current
                        .iter()
                        .position(|e| matches!(e, Entry::Point(j, _) if *j == k))
                };
                let (Some(start), Some(end)) = (find(lo), find(hi.min(np - 1))) else {
                    continue;
                };
                let (rot, origin) = frames[wi];
                let local = |p: Vector3<f64>| rot.transpose() * (p - origin);
                let mut best: Option<(usize, Wrap)> = None;
                let mut min_change = f64::INFINITY;
                for pt1 in start..end {
                    let (a, b) = (current[pt1], current[pt1 + 1]);
                    if a.wrap().is_some() && a.wrap() == b.wrap() {
                        continue;
                    }
                    let (code, wr) = w.cylinder.wrap_line(&local(a.at()), &local(b.at()), n == 1);
                    result[i] = code;
                    let Some(wr) = wr else { continue };
                    match code {
                        Code::Mandatory => {
                            best = Some((pt1 + 1, wr));
                            break;
                        }
                        Code::Wrapped => {
                            // GeometryPath::calcPathLengthChange, in the ground locations
                            // OpenSim sees.
                            let (ga, gb) = (seen.at(&a), seen.at(&b));
                            let g1 = rot * wr.r1 + origin;
                            let g2 = rot * wr.r2 + origin;
                            let change =
                                (ga - g1).norm() + wr.length + (g2 - gb).norm() - (ga - gb).norm();
                            if change < min_change {
                                best = Some((pt1 + 1, wr));
                                min_change = change;
                            }
                        }
                        _ => {}
                    }
                }
                if let Some((at, wr)) = best {
                    current.insert(
                        at,
                        Entry::Tangent {
                            wrap: wi,
                            second: false,
                            at: rot * wr.r1 + origin,
                            surface: 0.0,
                        },
                    );
                    current.insert(
                        at + 1,
                        Entry::Tangent {
                            wrap: wi,
                            second: true,
                            at: rot * wr.r2 + origin,
                            surface: wr.length,
                        },
                    );
                }
            }
            let length = length_of(&current, &mut seen);
            if (length - last).abs() < 0.0005 {
                break;
            }
            last = length;
            if pass == 0 && n > 1 && result[0] == Code::NoWrap && result[1] == Code::InsideRadius {
                order.swap(0, 1);
                let w0 = 0;
                current.retain(|e| e.wrap() != Some(w0));
            }
        }
        let engaged = current.iter().filter(|e| e.wrap().is_some()).count() / 2;
        let length = length_of(&current, &mut seen);
        (length, engaged)
    }
}

/// GeometryPath::calcLengthAfterPathComputation: straight segments between the locations
/// OpenSim sees, and the surface length between the two tangent points of one wrap.
fn length_of(path: &[Entry], seen: &mut SeenInGround) -> f64 {
    let mut length = 0.0;
    for s in path.windows(2) {
        length += match (s[0], s[1]) {
            (
                Entry::Tangent { wrap: a, .. },
                Entry::Tangent {
                    wrap: b, surface, ..
                },
            ) if a == b => {
                // OpenSim reads both locations first all the same (its loop's p2InGround).
                seen.at(&s[1]);
                surface
            }
            (a, b) => (seen.at(&a) - seen.at(&b)).norm(),
        };
    }
    length
}
