"""The bundled default motion of myofmu: a seated driver pressing a clutch pedal.

Everything here is made from geometry, nothing is recorded:

* The pelvis is fixed on the seat (all six pelvis coordinates constant, qd = qdd = 0).
* The ball of the right foot rides on a straight-line spring pedal in the sagittal plane.
  The pedal travel ``s(t)`` follows a minimum-jerk profile from 0 to ``travel`` (150 mm) in
  ``duration`` (1 s); optionally it is held and released the same way.
* The hip, knee and ankle angles come from inverse kinematics of that pedal path: a planar
  2-link (thigh, shank) solution by the law of cosines gives the start, and Newton iterations on
  the forward kinematics of the gait2392 right leg (the joint offsets and axes of the OpenSim
  model, numbers below) make the contact point land on the pedal path exactly (to 1e-12 m).
  The third condition besides the two contact-point coordinates is the foot pitch: the foot rolls
  on the pedal pad, plantarflexing ``foot_roll`` (10 deg) over the full travel.
* qd and qdd are exact consequences of the smooth travel profile: qd = J^-1 pdot and
  qdd = J^-1 (pddot - qd^T H qd), with the Jacobian J and the second-order term qd^T H qd of
  the forward kinematics taken by central finite differences (steps 1e-6 and 1e-4 rad); no noisy numerical
  differentiation of sampled angles is involved.
* The pedal pushes back on the foot: F = preload + k * s, along minus the travel direction,
  applied at the contact point on calcn_r (ground frame, torque zero).

Ground frame as OpenSim: x forward, y up, z to the right. Units SI, angles in radians.

Geometry of the generic gait2392 model (gait2392_thelen2003muscle.osim, right leg):

=====================  ===========================================================  =========
joint                  location of child origin in parent / axis                    length
=====================  ===========================================================  =========
hip_r (pelvis)         (-0.0707, -0.0661, 0.0835); flexion about z                  --
knee_r (femur_r)       (tx(knee), ty(knee), 0): SimmSplines of knee_angle_r,         0.395 ..
                       ty from -0.3953 (extended) to -0.4226 (full flexion);          0.423 m
                       rotation about z
ankle_r (tibia_r)      (0, -0.43, 0); axis (-0.10501355, -0.17402245, 0.97912632)    0.430 m
subtalar_r (talus_r)   (-0.04877, -0.04195, 0.00792); axis (0.78717961, 0.60474746,  --
                       -0.12094949), kept at 0
mtp_r (calcn_r)        (0.1788, -0.002, 0.00108), kept at 0                          --
=====================  ===========================================================  =========

The pedal contact point on calcn_r is under the ball of the foot, ``(0.16, -0.02, 0.0)`` in
the calcn_r frame (the mtp joint is at x = 0.1788).

Seat and pedal (defaults of :class:`ClutchSetup`): pelvis_tilt = -0.2 rad (posterior tilt of a
seated driver), the hip joint centre at (0, 0.30, 0.0835) in ground (0.30 m above the floor),
the pedal contact point at rest at (0.70, 0.05) m in the sagittal plane, travel direction 15 deg
below the horizontal, forward; spring preload 30 N and stiffness 600 N/m (120 N at 150 mm).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

PELVIS = ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz"]
LEG = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r",
       "ankle_angle_r", "subtalar_angle_r", "mtp_angle_r"]
COORDS = PELVIS + LEG
# The three coordinates that the planar inverse kinematics solves for.
IK_COORDS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]

# --- gait2392 right-leg geometry (generic model) -------------------------------------------
HIP_IN_PELVIS = np.array([-0.0707, -0.0661, 0.0835])
KNEE_TX = ([-2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344,
            0.337395, 0.490178, 1.52146, 2.0944],
           [-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435,
            -0.005574, -0.005435, -0.00525])
KNEE_TY = ([-2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 2.0944],
           [-0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264, -0.396])
ANKLE_IN_TIBIA = np.array([0.0, -0.43, 0.0])
ANKLE_AXIS = np.array([-0.10501355, -0.17402245, 0.97912632])
CALCN_IN_TALUS = np.array([-0.04877, -0.04195, 0.00792])
SUBTALAR_AXIS = np.array([0.78717961, 0.60474746, -0.12094949])
CONTACT_IN_CALCN = np.array([0.16, -0.02, 0.0])
FEMUR_LENGTH = 0.40   # nominal hip-to-knee length (knee ty spline: 0.395 ... 0.423 m)
TIBIA_LENGTH = 0.43   # knee-to-ankle


class SimmSpline:
    """Cubic spline with the end conditions of OpenSim's SimmSpline (Forsythe, Malcolm, Moler)."""

    def __init__(self, x, y):
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        n = len(x)
        assert n >= 4
        b = np.zeros(n); c = np.zeros(n); d = np.zeros(n)
        nm1 = n - 1
        d[0] = x[1] - x[0]
        c[1] = (y[1] - y[0]) / d[0]
        for i in range(1, nm1):
            d[i] = x[i + 1] - x[i]
            b[i] = 2.0 * (d[i - 1] + d[i])
            c[i + 1] = (y[i + 1] - y[i]) / d[i]
            c[i] = c[i + 1] - c[i]
        b[0] = -d[0]
        b[nm1] = -d[n - 2]
        c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0])
        c[nm1] = c[n - 2] / (x[nm1] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4])
        c[0] = c[0] * d[0] * d[0] / (x[3] - x[0])
        c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / (x[nm1] - x[n - 4])
        for i in range(1, n):
            t = d[i - 1] / b[i - 1]
            b[i] -= t * d[i - 1]
            c[i] -= t * c[i - 1]
        c[nm1] /= b[nm1]
        for i in range(n - 2, -1, -1):
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
        b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1])
        for i in range(nm1):
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
            d[i] = (c[i + 1] - c[i]) / d[i]
            c[i] = 3.0 * c[i]
        c[nm1] = 3.0 * c[nm1]
        d[nm1] = d[n - 2]
        self.x, self.y, self.b, self.c, self.d = x, y, b, c, d

    def __call__(self, xv: float) -> float:
        x = self.x
        if xv <= x[0]:
            return float(self.y[0] + self.b[0] * (xv - x[0]))
        if xv >= x[-1]:
            return float(self.y[-1] + self.b[-1] * (xv - x[-1]))
        i = int(np.searchsorted(x, xv, side="right") - 1)
        dx = xv - x[i]
        return float(self.y[i] + dx * (self.b[i] + dx * (self.c[i] + dx * self.d[i])))


_KNEE_TX = SimmSpline(*KNEE_TX)
_KNEE_TY = SimmSpline(*KNEE_TY)


def _rot(axis, angle: float) -> np.ndarray:
    """Rotation matrix about a (not necessarily unit) axis (Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    x, y, z = a
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


_X, _Y, _Z = np.eye(3)


def forward_kinematics(q: dict) -> dict:
    """Frames of the gait2392 right leg in ground for coordinate values ``q`` (name -> value).

    Returns positions ``hip``, ``knee`` (tibia origin), ``ankle`` (talus origin), ``calcn``,
    ``contact`` (the pedal contact point), rotations ``R_pelvis``, ``R_femur``, ``R_tibia``,
    ``R_calcn`` and ``foot_pitch`` (angle of the calcn x axis above the horizontal, sagittal).
    Rotations of a CustomJoint are body-fixed in the order of its TransformAxis list.
    """
    g = lambda n: float(q.get(n, 0.0))
    Rp = _rot(_Z, g("pelvis_tilt")) @ _rot(_X, g("pelvis_list")) @ _rot(_Y, g("pelvis_rotation"))
    pp = np.array([g("pelvis_tx"), g("pelvis_ty"), g("pelvis_tz")])
    hip = pp + Rp @ HIP_IN_PELVIS
    Rf = Rp @ _rot(_Z, g("hip_flexion_r")) @ _rot(_X, g("hip_adduction_r")) @ _rot(_Y, g("hip_rotation_r"))
    k = g("knee_angle_r")
    knee = hip + Rf @ np.array([_KNEE_TX(k), _KNEE_TY(k), 0.0])
    Rt = Rf @ _rot(_Z, k)
    ankle = knee + Rt @ ANKLE_IN_TIBIA
    Ra = Rt @ _rot(ANKLE_AXIS, g("ankle_angle_r"))
    calcn = ankle + Ra @ CALCN_IN_TALUS
    Rc = Ra @ _rot(SUBTALAR_AXIS, g("subtalar_angle_r"))
    contact = calcn + Rc @ CONTACT_IN_CALCN
    pitch = math.atan2(Rc[1, 0], Rc[0, 0])
    return dict(hip=hip, knee=knee, ankle=ankle, calcn=calcn, contact=contact, R_pelvis=Rp,
                R_femur=Rf, R_tibia=Rt, R_calcn=Rc, foot_pitch=pitch)


def min_jerk(tau: float) -> tuple[float, float, float]:
    """Minimum-jerk profile 10t^3 - 15t^4 + 6t^5 on [0, 1] and its first two derivatives."""
    t = min(max(tau, 0.0), 1.0)
    p = t ** 3 * (10 - 15 * t + 6 * t * t)
    v = 30 * t * t * (1 - t) ** 2
    a = 60 * t * (1 - t) * (1 - 2 * t)
    if tau <= 0.0 or tau >= 1.0:
        v = a = 0.0
    return p, v, a


@dataclass
class ClutchSetup:
    """Seat, pedal and spring of the clutch-pedal scenario (see the module docstring)."""

    pelvis_tilt: float = -0.2                 # rad, posterior tilt of a seated driver
    hip_position: tuple = (0.0, 0.30)         # m, hip joint centre (x, y) in ground
    pedal_rest: tuple = (0.70, 0.05)          # m, contact point (x, y) with the pedal released
    pedal_angle_deg: float = -15.0            # travel direction: degrees above the horizontal
    pedal_z: float = 0.1004                   # m, the pedal's plane (z of the contact point at rest)
    travel: float = 0.150                     # m, full pedal travel
    duration: float = 1.0                     # s, time to press the pedal fully
    hold: float = 0.0                         # s, held fully pressed afterwards
    release: float = 0.0                      # s, time to release it (0: no release)
    foot_pitch_rest_deg: float = 45.0         # foot (calcn x axis) above horizontal at rest
    foot_roll_deg: float = -10.0              # change of foot pitch over the full travel
    preload: float = 30.0                     # N, spring force with the pedal released
    stiffness: float = 600.0                  # N/m
    fixed: dict = field(default_factory=dict)  # other leg coordinates (default 0)

    @property
    def direction(self) -> np.ndarray:
        a = math.radians(self.pedal_angle_deg)
        return np.array([math.cos(a), math.sin(a), 0.0])

    @property
    def end_time(self) -> float:
        return self.duration + self.hold + self.release

    def pelvis(self, scale: float = 1.0) -> dict:
        """Pelvis coordinates that put the right hip joint centre at ``hip_position``, for
        the generic pelvis or one scaled uniformly by ``scale`` (``myofmu scale``)."""
        q = {c: 0.0 for c in PELVIS}
        q["pelvis_tilt"] = self.pelvis_tilt
        off = _rot(_Z, self.pelvis_tilt) @ (scale * HIP_IN_PELVIS)
        q["pelvis_tx"] = self.hip_position[0] - off[0]
        q["pelvis_ty"] = self.hip_position[1] - off[1]
        q["pelvis_tz"] = 0.0
        return q

    def travel_at(self, t: float) -> tuple[float, float, float]:
        """Pedal travel s, sdot, sddot at time t (press, hold, release)."""
        S = self.travel
        if t < self.duration or self.release <= 0.0:
            p, v, a = min_jerk(t / self.duration)
            return S * p, S * v / self.duration, S * a / self.duration ** 2
        t2 = t - self.duration - self.hold
        if t2 <= 0.0:
            return S, 0.0, 0.0
        p, v, a = min_jerk(t2 / self.release)
        return S * (1 - p), -S * v / self.release, -S * a / self.release ** 2

    def target(self, s: float, sd: float, sdd: float):
        """Task-space target (x, y of the contact point, foot pitch) and its derivatives."""
        d = self.direction
        roll = math.radians(self.foot_roll_deg) / self.travel
        p0 = np.array([self.pedal_rest[0], self.pedal_rest[1],
                       math.radians(self.foot_pitch_rest_deg)])
        dd = np.array([d[0], d[1], roll])
        return p0 + s * dd, sd * dd, sdd * dd

    def pedal_force(self, s: float) -> np.ndarray:
        """Force of the pedal on the foot (ground frame): spring along minus the travel direction."""
        return -(self.preload + self.stiffness * s) * self.direction


def _task(q: dict) -> np.ndarray:
    fk = forward_kinematics(q)
    return np.array([fk["contact"][0], fk["contact"][1], fk["foot_pitch"]])


def planar_two_link(setup: ClutchSetup, target) -> dict:
    """Closed-form planar IK (thigh FEMUR_LENGTH, shank TIBIA_LENGTH, foot rigid): first guess."""
    x, y, pitch = target
    hx, hy = setup.hip_position
    # ankle from the contact point, foot as a planar rigid body (sagittal projection)
    c = CALCN_IN_TALUS[:2] + CONTACT_IN_CALCN[:2]
    cp, sp = math.cos(pitch), math.sin(pitch)
    ax = x - (cp * c[0] - sp * c[1]) - hx
    ay = y - (sp * c[0] + cp * c[1]) - hy
    L1, L2 = FEMUR_LENGTH, TIBIA_LENGTH
    r = min(math.hypot(ax, ay), L1 + L2 - 1e-9)
    cos_k = (r * r - L1 * L1 - L2 * L2) / (2 * L1 * L2)
    knee = -math.acos(max(-1.0, min(1.0, cos_k)))            # negative in flexion
    # absolute direction of the ankle from the hip, as a rotation from straight down
    phi = math.atan2(ax, -ay)
    thigh = phi - math.atan2(L2 * math.sin(knee), L1 + L2 * math.cos(knee))
    hip = thigh - setup.pelvis_tilt
    ankle = pitch - (thigh + knee)
    return {"hip_flexion_r": hip, "knee_angle_r": knee, "ankle_angle_r": ankle}


def _jacobian(q: dict, h: float = 1e-6) -> np.ndarray:
    J = np.zeros((3, 3))
    for j, c in enumerate(IK_COORDS):
        qp = dict(q); qp[c] += h
        qm = dict(q); qm[c] -= h
        J[:, j] = (_task(qp) - _task(qm)) / (2 * h)
    return J


def solve_ik(setup: ClutchSetup, target, guess: dict | None = None, tol: float = 1e-12) -> dict:
    """Coordinates (all 13) that put the contact point and foot pitch on ``target``."""
    q = setup.pelvis()
    q.update({c: 0.0 for c in LEG})
    q.update(setup.fixed)
    q.update(guess if guess is not None else planar_two_link(setup, target))
    for _ in range(50):
        err = np.asarray(target) - _task(q)
        if np.max(np.abs(err)) < tol:
            return q
        dq = np.linalg.solve(_jacobian(q), err)
        for j, c in enumerate(IK_COORDS):
            q[c] += float(dq[j])
    raise RuntimeError(f"inverse kinematics did not converge, residual {np.max(np.abs(err)):.3e}")


def kinematics(setup: ClutchSetup, q: dict, pd, pdd, h: float = 1e-4):
    """qd, qdd of the IK coordinates from task-space velocity pd and acceleration pdd."""
    J = _jacobian(q)
    qd = np.linalg.solve(J, pd)
    qp = dict(q); qm = dict(q)
    for j, c in enumerate(IK_COORDS):
        qp[c] += h * qd[j]
        qm[c] -= h * qd[j]
    quad = (_task(qp) - 2 * _task(q) + _task(qm)) / (h * h)   # qd^T H qd
    qdd = np.linalg.solve(J, np.asarray(pdd) - quad)
    return qd, qdd


def generate(setup: ClutchSetup | None = None, dt: float = 0.001) -> dict:
    """The whole motion sampled every ``dt``: a dict of numpy arrays.

    Keys: ``time``; for every coordinate c of COORDS: ``q.c``, ``qd.c``, ``qdd.c``;
    ``foot.force.{x,y,z}``, ``foot.point.{x,y,z}``, ``foot.torque.{x,y,z}`` (the FMU input
    names), and ``pedal.travel``, ``pedal.speed`` for plotting.
    """
    setup = setup or ClutchSetup()
    n = int(round(setup.end_time / dt)) + 1
    time = np.arange(n) * dt
    out = {"time": time}
    for c in COORDS:
        for p in ("q", "qd", "qdd"):
            out[f"{p}.{c}"] = np.zeros(n)
    for k in ("force", "point", "torque"):
        for a in "xyz":
            out[f"foot.{k}.{a}"] = np.zeros(n)
    out["pedal.travel"] = np.zeros(n)
    out["pedal.speed"] = np.zeros(n)
    guess = None
    for i, t in enumerate(time):
        sample = state_at(setup, float(t), guess)
        guess = {c: sample["q"][c] for c in IK_COORDS}
        for c in COORDS:
            out[f"q.{c}"][i] = sample["q"][c]
            out[f"qd.{c}"][i] = sample["qd"][c]
            out[f"qdd.{c}"][i] = sample["qdd"][c]
        for j, a in enumerate("xyz"):
            out[f"foot.force.{a}"][i] = sample["force"][j]
            out[f"foot.point.{a}"][i] = sample["point"][j]
        out["pedal.travel"][i] = sample["s"]
        out["pedal.speed"][i] = sample["sd"]
    return out


def state_at(setup: ClutchSetup, t: float, guess: dict | None = None) -> dict:
    """Everything at one instant: q, qd, qdd (dicts over COORDS), force, point, s, sd."""
    s, sd, sdd = setup.travel_at(t)
    p, pd, pdd = setup.target(s, sd, sdd)
    q = solve_ik(setup, p, guess)
    qd_ik, qdd_ik = kinematics(setup, q, pd, pdd)
    qd = {c: 0.0 for c in COORDS}
    qdd = {c: 0.0 for c in COORDS}
    for j, c in enumerate(IK_COORDS):
        qd[c] = float(qd_ik[j])
        qdd[c] = float(qdd_ik[j])
    fk = forward_kinematics(q)
    return dict(q=q, qd=qd, qdd=qdd, force=setup.pedal_force(s), point=fk["contact"], s=s, sd=sd)


# The FMU parameters of the seated driver under motion_input = 1: the pedal's contact point
# on the foot, and a seat cushion under the thigh (the seat's point and normal keep the FMU's
# defaults: under the middle of the thigh, pushing up).
CONTACT_PARAMETERS = {f"task.foot_point.{a}": float(v) for a, v in zip("xyz", CONTACT_IN_CALCN)}
SEAT_MAX_FORCE = 1000.0   # N: a car seat cushion carries a resting thigh many times over


def contact_at(setup: ClutchSetup, t: float) -> dict:
    """The pedal's contact target at t: ``contact.*`` inputs of the FMU (motion_input = 1)."""
    p, pd, pdd = setup.target(*setup.travel_at(t))
    out = {}
    for k, v in (("position", p), ("velocity", pd), ("acceleration", pdd)):
        out[f"contact.{k}.x"] = float(v[0])
        out[f"contact.{k}.y"] = float(v[1])
        out[f"contact.{k}.z"] = setup.pedal_z if k == "position" else 0.0
    out["contact.pitch"] = float(p[2])
    out["contact.pitch_rate"] = float(pd[2])
    out["contact.pitch_acceleration"] = float(pdd[2])
    return out


def contact_inputs(setup: ClutchSetup, motion: dict) -> dict:
    """The FMU inputs of ``motion`` (from :func:`generate`) for motion_input = 1.

    What a pedal model knows: the pelvis on the seat (q.pelvis_*), the contact point on the
    pedal path (x, y from the travel, exactly differentiated; z = ``setup.pedal_z``: the pedal
    moves in its plane, where the planar inverse kinematics of :func:`generate` lets z drift by
    15 mm with hip adduction held at 0), the foot pitch rolling on the pad, and the spring force
    at the contact point. The FMU solves the leg posture itself.
    """
    time = motion["time"]
    n = len(time)
    z0 = setup.pedal_z
    table = {"time": time}
    for c in PELVIS:
        table[f"q.{c}"] = motion[f"q.{c}"]
    cols = {f"contact.{k}.{a}": np.zeros(n) for k in ("position", "velocity", "acceleration")
            for a in "xyz"}
    cols.update({k: np.zeros(n) for k in ("contact.pitch", "contact.pitch_rate",
                                         "contact.pitch_acceleration")})
    for i, t in enumerate(time):
        for k, v in contact_at(setup, float(t)).items():
            cols[k][i] = v
    table.update(cols)
    for k in ("force", "torque"):
        for a in "xyz":
            table[f"foot.{k}.{a}"] = motion[f"foot.{k}.{a}"]
    for a in "xyz":
        table[f"foot.point.{a}"] = cols[f"contact.position.{a}"]
    return table


def input_names() -> list[str]:
    """All FMU input names (q, qd, qdd of the 13 coordinates and the foot load)."""
    names = [f"{p}.{c}" for c in COORDS for p in ("q", "qd", "qdd")]
    names += [f"foot.{k}.{a}" for k in ("force", "point", "torque") for a in "xyz"]
    return names


def main(argv: list[str] | None = None) -> int:
    """Print the default motion's start and end (``.venv/bin/myofmu-clutch-motion``)."""
    import argparse

    ap = argparse.ArgumentParser(description="The bundled clutch-pedal motion: its start and end.")
    ap.add_argument("--dt", type=float, default=0.001, help="sampling step, s")
    args = ap.parse_args(argv)
    m = generate(dt=args.dt)
    for c in IK_COORDS:
        v = np.degrees(m[f"q.{c}"])
        print(f"{c:15s} {v[0]:8.2f} deg -> {v[-1]:8.2f} deg")
    print("pelvis", {c: round(float(m[f'q.{c}'][0]), 4) for c in PELVIS})
    print("force at end", [round(float(m[f'foot.force.{a}'][-1]), 2) for a in "xyz"])
    print("point at start", [round(float(m[f'foot.point.{a}'][0]), 4) for a in "xyz"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
