"""The largest normal force on a pad (pad.max_normal_force) against an LP built on OpenSim.

At 20 seated postures (held still) and pad normals around the clutch's travel direction, the
OpenSim side is made from OpenSim 4.6 alone on gait2392_thelen2003muscle.osim:

* moment arms: ``GeometryPath.computeMomentArm`` of the 43 right-leg muscles;
* force bounds as the FMU's capacity LPs take them with a rigid tendon (``tendon`` 0; Komura
  et al. 1999 eq. 9, passive force included): from P + a_min A to P + A, where A is
  ``Muscle.calcInextensibleTendonActiveFiberForce(state, 1)`` (the active bound of OpenSim's
  StaticOptimization with muscle physiology), a_min the muscle's minimum activation and P
  OpenSim's ``getPassiveFiberForceAlongTendon`` with the fiber set to its rigid-tendon length
  (path length less tendon slack length, at the muscle's constant pennation height);
* the leg's own dynamics: ``InverseDynamicsSolver`` at zero accelerations, muscles applying
  no force (gravity);
* the foot Jacobian of ``task.foot_point`` on calcn_r: central differences of
  ``findStationLocationInGround`` over the leg coordinates;
* the pad's tangents from the pelvis z axis (``getTransformInGround``), as the docs define.

The reference (scipy's HiGHS, LPs only, so independent of the FMU's column generation):
maximise N over the muscle forces f and the foot's force F = N n + t1 s + t2 l on the pad,
subject to R f = tau_own + J^T F on the leg coordinates, f_min <= f <= f_max and the exact
Coulomb cone |t| <= mu N. The cone is bracketed by two regular polygons of K = 8192
generators: the inscribed one (radius mu) gives a lower bound, the circumscribed one (radius
mu / cos(pi / K)) an upper bound, 7.4e-8 apart in mu (at K = 2048 the bracket of N is up to
5e-6 wide, too wide for the tolerance). The FMU's answer must lie in the bracket to 2e-6
relative (its column generation stops within 1e-6 of the cone's maximum,
`capacity::PAD_CG_TOL`, and the central differences of the Jacobian put it up to 1.9e-8
outside) and the bracket be narrower than 1e-6 relative, so the FMU agrees with the exact
cone to 2e-6. The
four-face pyramid the FMU used before is computed for the record.
"""
import math

import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU
from myofmu_tools.opensim.tools import right_leg_muscles
from conftest import reference

osim = pytest.importorskip("opensim", reason="opensim==4.6 (optional) is not installed")
linprog = pytest.importorskip("scipy.optimize", reason="scipy is not installed").linprog
osim.Logger.removeFileSink()

FOOT_POINT = (0.16, -0.02, 0.0)
MU = 0.6
GENERATORS = 8192     # of each bracketing polygon


def postures(n=20, seed=13):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = {c: 0.0 for c in cm.COORDS}
        q.update(pelvis_tilt=rng.uniform(-0.3, -0.1), pelvis_ty=0.4,
                 hip_flexion_r=rng.uniform(1.2, 1.9), hip_adduction_r=rng.uniform(-0.1, 0.1),
                 hip_rotation_r=rng.uniform(-0.1, 0.1), knee_angle_r=rng.uniform(-1.6, -0.5),
                 ankle_angle_r=rng.uniform(-0.3, 0.3))
        a = math.radians(-15.0 + rng.uniform(-10.0, 10.0))
        b = math.radians(rng.uniform(-5.0, 5.0))
        normal = np.array([math.cos(a) * math.cos(b), math.sin(a) * math.cos(b), math.sin(b)])
        out.append((q, normal))
    return out


class OpenSimPad:
    def __init__(self, model_file):
        self.model = osim.Model(str(model_file))
        # The inverse dynamics of the leg's own motion: muscles apply no force in it.
        muscles = self.model.getMuscles()
        for i in range(muscles.getSize()):
            muscles.get(i).set_appliesForce(False)
        self.state = self.model.initSystem()
        self.coords = self.model.getCoordinateSet()
        self.muscles = right_leg_muscles(self.model)
        self.solver = osim.InverseDynamicsSolver(self.model)
        self.calcn = self.model.getBodySet().get("calcn_r")
        self.pelvis = self.model.getBodySet().get("pelvis")
        self.uindex = {}
        n = self.state.getNU()
        for c in cm.COORDS:
            for j in range(self.coords.getSize()):
                self.coords.get(j).setSpeedValue(self.state, 0.0)
            self.coords.get(c).setSpeedValue(self.state, 1.0)
            u = self.state.getU()
            self.uindex[c] = [k for k in range(n) if u.get(k) == 1.0][0]

    def set_q(self, q):
        for j in range(self.coords.getSize()):
            c = self.coords.get(j)
            c.setValue(self.state, float(q.get(c.getName(), 0.0)), False)
            c.setSpeedValue(self.state, 0.0)
        self.model.realizeVelocity(self.state)

    def point(self, q):
        self.set_q(q)
        p = self.calcn.findStationLocationInGround(self.state, osim.Vec3(*FOOT_POINT))
        return np.array([p.get(k) for k in range(3)])

    def problem(self, q):
        """R (7 x 43), f_min, f_max, tau_own (7), J (3 x 7), pelvis z axis."""
        self.set_q(q)
        R = np.array([[m.getGeometryPath().computeMomentArm(self.state, self.coords.get(c))
                       for m in self.muscles] for c in cm.LEG])
        active = np.array([m.calcInextensibleTendonActiveFiberForce(self.state, 1.0)
                           for m in self.muscles])
        a_min = np.array([osim.Thelen2003Muscle.safeDownCast(m).get_minimum_activation()
                          for m in self.muscles])
        for m in self.muscles:
            t = osim.Thelen2003Muscle.safeDownCast(m)
            height = t.getOptimalFiberLength() * math.sin(t.get_pennation_angle_at_optimal())
            along = m.getGeometryPath().getLength(self.state) - t.getTendonSlackLength()
            t.setFiberLength(self.state, math.hypot(along, height))
        self.model.realizeDynamics(self.state)
        passive = np.array([m.getPassiveFiberForceAlongTendon(self.state)
                            for m in self.muscles])
        f_min, f_max = passive + a_min * active, passive + active
        tau = self.solver.solve(self.state, osim.Vector(self.state.getNU(), 0.0))
        tau_own = np.array([tau.get(self.uindex[c]) for c in cm.LEG])
        rot = self.pelvis.getTransformInGround(self.state).R()
        z = np.array([rot.get(k, 2) for k in range(3)])
        h = 1e-7
        J = np.zeros((3, len(cm.LEG)))
        for j, c in enumerate(cm.LEG):
            qp, qm = dict(q), dict(q)
            qp[c] += h
            qm[c] -= h
            J[:, j] = (self.point(qp) - self.point(qm)) / (2 * h)
        self.set_q(q)
        return R, f_min, f_max, tau_own, J, z


def max_normal_force(R, f_min, f_max, tau_own, J, z, n, generators=GENERATORS, outer=False):
    """Max N = sum beta_k with F = sum beta_k g_k, g_k = n + rho (cos th_k s + sin th_k l) the
    generators of a regular polygon of radius rho = mu (inscribed in the cone's section) or
    mu / cos(pi / K) (circumscribed); generators = 4 (edges at 45 degrees, on the cone) is the
    pyramid |t_k| <= mu / sqrt 2 N the FMU used before. None where the LP has no solution."""
    lat = z - z.dot(n) * n
    lat /= np.linalg.norm(lat)
    sag = np.cross(lat, n)
    nm = R.shape[1]
    k = generators
    theta = 2 * np.pi * np.arange(k) / k + (np.pi / 4 if k == 4 else 0.0)
    rho = MU / math.cos(math.pi / k) if outer else MU
    g = n[:, None] + rho * (np.outer(sag, np.cos(theta)) + np.outer(lat, np.sin(theta)))
    A_eq = np.hstack([R, -(J.T @ g)])
    c = np.concatenate([np.zeros(nm), -np.ones(k)])
    bounds = list(zip(f_min, f_max)) + [(0.0, None)] * k
    res = linprog(c, A_eq=A_eq, b_eq=tau_own, bounds=bounds, method="highs")
    if res.status == 2:
        return None     # the muscles cannot hold the leg there whatever the foot does
    assert res.status == 0, res.message
    return -res.fun


@pytest.fixture(scope="module")
def cases(fmu_path):
    sim = OpenSimPad(reference("models", "gait2392_thelen2003muscle.osim"))
    cases = postures()
    fmu_max, fmu_ok = [], []
    params = {f"task.foot_point.{a}": v for a, v in zip("xyz", FOOT_POINT)}
    with LegFMU(fmu_path, integers={"foot_load": 1}, parameters=params) as leg:
        for i, (q, n) in enumerate(cases):
            values = {f"q.{c}": q[c] for c in cm.COORDS}
            values.update({f"qd.{c}": 0.0 for c in cm.COORDS})
            values.update({f"qdd.{c}": 0.0 for c in cm.COORDS})
            values.update({f"pad.normal.{a}": float(n[k]) for k, a in enumerate("xyz")})
            values.update({"pad.normal_force": 100.0, "pad.friction": MU})
            leg.set(values)
            leg.step(0.01 * i, 0.01)
            fmu_max.append(leg.get(["pad.max_normal_force"])[0])
            fmu_ok.append(leg.get_bool(["capacity.feasible"])[0])
    osim_max = []
    for q, n in cases:
        prob = sim.problem(q)
        osim_max.append((max_normal_force(*prob, n), max_normal_force(*prob, n, outer=True),
                         max_normal_force(*prob, n, generators=4)))
    return fmu_max, fmu_ok, osim_max


def test_the_largest_normal_force_matches_the_exact_cone_on_opensim(cases):
    fmu, ok, ref = cases
    rel, width, pyramid = [], [], []
    for i, (a, feasible, (lo, hi, pyr)) in enumerate(zip(fmu, ok, ref)):
        if hi is None:
            # Not even the circumscribed polygon's LP has a solution, so neither has the
            # cone's: the FMU says so (0, capacity.feasible false).
            print(f"posture {i:2d}: myofmu {a:9.3f} N (feasible {feasible}), OpenSim LP infeasible")
            assert a == 0.0 and not feasible
            continue
        assert lo is not None, f"posture {i}: the cone's feasibility is undecided by the bracket"
        # Distance from the bracket [lo, hi] (0 inside it), and the bracket's width.
        rel.append(max(lo - a, a - hi, 0.0) / lo)
        width.append((hi - lo) / lo)
        if pyr is not None:
            pyramid.append((a - pyr) / a)
        print(f"posture {i:2d}: myofmu {a:9.3f} N, OpenSim cone in [{lo:10.4f}, {hi:10.4f}] N "
              f"(width {width[-1]:.1e}, outside by {rel[-1]:.1e}); the pyramid "
              f"{'infeasible' if pyr is None else f'{pyr:.3f} N'}")
        assert feasible
    solved = [r[0] for r in ref if r[0] is not None]
    print(f"{len(solved)} of {len(ref)} postures can press; the FMU outside the bracket by at "
          f"most {max(rel):.1e} relative, the bracket at most {max(width):.1e} wide; forces "
          f"{min(solved):.0f} .. {max(solved):.0f} N; the pyramid lower by up to "
          f"{100 * max(pyramid):.1f} % (infeasible at "
          f"{sum(r[2] is None for r in ref) - (len(ref) - len(solved))} more)")
    assert len(solved) >= 12           # most postures can press: a real comparison
    assert max(rel) < 2e-6
    assert max(width) < 1e-6
