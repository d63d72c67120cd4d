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

The LP (scipy's HiGHS): maximise N over the muscle forces f and the tangential components t of
the foot's force F = N n + t1 s + t2 l on the pad, subject to R f = tau_own + J^T F on the leg
coordinates, 0 <= f <= f_max and |t_k| <= (mu / sqrt 2) N (the four-face pyramid). The FMU's
answer must agree to 1e-6 relative (the central differences of the Jacobian: 1e-8 here).
"""
import math

import numpy as np
import pytest

from myofmu_tools import clutch_motion as cm
from myofmu_tools.fmu_runner import LegFMU
from myofmu_tools.opensim_tools import right_leg_muscles
from conftest import reference

osim = pytest.importorskip("opensim", reason="opensim==4.6 (optional) is not installed")
linprog = pytest.importorskip("scipy.optimize", reason="scipy is not installed").linprog
osim.Logger.removeFileSink()

FOOT_POINT = (0.16, -0.02, 0.0)
MU = 0.6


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


def max_normal_force(R, f_min, f_max, tau_own, J, z, n):
    lat = z - z.dot(n) * n
    lat /= np.linalg.norm(lat)
    sag = np.cross(lat, n)
    nm = R.shape[1]
    # variables: f (nm), N, t_sag, t_lat
    A_eq = np.hstack([R, -(J.T @ n)[:, None], -(J.T @ sag)[:, None], -(J.T @ lat)[:, None]])
    a = MU / math.sqrt(2.0)
    A_ub = np.zeros((4, nm + 3))
    for row, (k, sign) in enumerate([(1, 1), (1, -1), (2, 1), (2, -1)]):
        A_ub[row, nm + k] = sign
        A_ub[row, nm] = -a
    c = np.zeros(nm + 3)
    c[nm] = -1.0
    bounds = list(zip(f_min, f_max)) + [(0.0, None), (None, None), (None, None)]
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(4), A_eq=A_eq, b_eq=tau_own, bounds=bounds,
                  method="highs")
    if res.status == 2:
        return None     # the muscles cannot hold the leg there whatever the foot does
    assert res.status == 0, res.message
    return res.x[nm]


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
    osim_max = [max_normal_force(*sim.problem(q), n) for q, n in cases]
    return fmu_max, fmu_ok, osim_max


def test_the_largest_normal_force_matches_an_lp_on_opensim(cases):
    fmu, ok, ref = cases
    rel = []
    for i, (a, feasible, b) in enumerate(zip(fmu, ok, ref)):
        if b is None:
            # OpenSim's LP has no solution: the FMU says so (0, capacity.feasible false).
            print(f"posture {i:2d}: myofmu {a:9.3f} N (feasible {feasible}), OpenSim LP infeasible")
            assert a == 0.0 and not feasible
            continue
        rel.append(abs(a - b) / b)
        print(f"posture {i:2d}: myofmu {a:9.3f} N, OpenSim LP {b:9.3f} N, {rel[-1]:.2e}")
        assert feasible
    solved = [b for b in ref if b is not None]
    print(f"{len(solved)} of {len(ref)} postures can press; largest relative difference "
          f"{max(rel):.2e}; forces {min(solved):.0f} .. {max(solved):.0f} N")
    assert len(solved) >= 12           # most postures can press: a real comparison
    assert max(rel) < 1e-6
