"""motion_input = 1 (the foot contact in, issue 12 part 1) through the FMU, checked by OpenSim.

The FMU is given a foot-point target and a foot pitch that OpenSim's forward kinematics makes
from a posture (a moving, tilted, yawed pelvis; hip rotation and subtalar set); the posture the
FMU solves is put back into OpenSim, whose station location of the foot point on calcn_r and
whose calcn_r orientation must meet the target within 1e-9 m and 1e-9 rad. Out of reach: the
flag and finite outputs (the one warning per transition: tests/fmi/fmi_foot_contact.rs).
"""
import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU
from conftest import reference

FOOT_POINT = (0.16, -0.02, 0.0)
SOLVED = ["hip_flexion_r", "hip_adduction_r", "knee_angle_r", "ankle_angle_r"]


def _opensim():
    osim = pytest.importorskip("opensim", reason="opensim==4.6 (optional) is not installed")
    osim.Logger.removeFileSink()
    model = osim.Model(str(reference("models", "gait2392_thelen2003muscle.osim")))
    state = model.initSystem()
    return osim, model, state


def _foot(osim, model, state, q):
    """OpenSim's foot point in ground and foot pitch (calcn x axis above the horizontal, in
    the vertical plane of the pelvis x axis) at posture q."""
    coords = model.getCoordinateSet()
    for c in cm.COORDS:
        coords.get(c).setValue(state, float(q[c]), False)
    model.realizePosition(state)
    calcn = model.getBodySet().get("calcn_r")
    p = calcn.findStationLocationInGround(state, osim.Vec3(*FOOT_POINT))
    rc = calcn.getTransformInGround(state).R()
    rp = model.getBodySet().get("pelvis").getTransformInGround(state).R()
    xc = np.array([rc.get(i, 0) for i in range(3)])
    xp = np.array([rp.get(i, 0) for i in range(3)])
    h = np.array([xp[0], 0.0, xp[2]])
    h /= np.linalg.norm(h)
    return np.array([p.get(k) for k in range(3)]), float(np.arctan2(xc[1], xc @ h))


def _postures(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = {c: 0.0 for c in cm.COORDS}
        q.update({"pelvis_tilt": rng.uniform(-0.4, 0.1), "pelvis_list": rng.uniform(-0.1, 0.1),
                  "pelvis_rotation": rng.uniform(-0.3, 0.3), "pelvis_tx": rng.uniform(-0.5, 0.5),
                  "pelvis_ty": rng.uniform(0.3, 1.0), "pelvis_tz": rng.uniform(-0.2, 0.2),
                  "hip_flexion_r": rng.uniform(0.2, 1.8), "hip_adduction_r": rng.uniform(-0.3, 0.3),
                  "hip_rotation_r": rng.uniform(-0.3, 0.3), "knee_angle_r": rng.uniform(-1.9, -0.3),
                  "ankle_angle_r": rng.uniform(-0.6, 0.4), "subtalar_angle_r": rng.uniform(-0.2, 0.2),
                  "mtp_angle_r": rng.uniform(-0.3, 0.3)})
        yield q


def _leg(fmu_path):
    return LegFMU(fmu_path, integers={"motion_input": 1},
                  parameters={f"task.foot_point.{a}": v for a, v in zip("xyz", FOOT_POINT)})


def test_solved_posture_puts_the_foot_on_target_by_opensim(fmu_path):
    osim, model, state = _opensim()
    worst_p = worst_t = worst_q = 0.0
    with _leg(fmu_path) as leg:
        # Postures far apart from step to step: each solve must find its own way there.
        for k, q in enumerate(_postures(40, 12)):
            p, pitch = _foot(osim, model, state, q)
            values = {f"q.{c}": q[c] for c in cm.COORDS if c not in SOLVED}
            values.update({f"contact.position.{a}": p[i] for i, a in enumerate("xyz")})
            values["contact.pitch"] = pitch
            leg.set(values)
            leg.step(0.01 * k, 0.01)
            solved = dict(zip(cm.LEG, leg.get([f"leg.q.{c}" for c in cm.LEG])))
            assert not leg.get_bool(["contact.out_of_reach"])[0]
            back = dict(q, **solved)
            p2, pitch2 = _foot(osim, model, state, back)
            worst_p = max(worst_p, float(np.linalg.norm(p2 - p)))
            worst_t = max(worst_t, abs(pitch2 - pitch))
            worst_q = max(worst_q, max(abs(solved[c] - q[c]) for c in SOLVED))
            for c in cm.LEG:
                if c not in SOLVED:
                    assert solved[c] == q[c]
    print(f"OpenSim FK of the solved postures: point {worst_p:.2e} m, pitch {worst_t:.2e} rad, "
          f"posture {worst_q:.2e} rad from the sampled one")
    assert worst_p <= 1e-9 and worst_t <= 1e-9
    # The flexed branch is unique here: the sampled posture comes back.
    assert worst_q <= 1e-8


def test_out_of_reach_is_flagged_once_and_stays_finite(fmu_path):
    osim, model, state = _opensim()
    q = next(_postures(1, 3))
    p, pitch = _foot(osim, model, state, q)
    base = {f"q.{c}": q[c] for c in cm.COORDS if c not in SOLVED}
    base["contact.pitch"] = pitch
    with _leg(fmu_path) as leg:
        real = [n for n in leg.outputs]
        flags = []
        for k in range(30):
            # reachable, then 1.5 m too far for 10 steps, then reachable again
            far = 10 <= k < 20
            target = p + (np.array([1.5, -0.5, 0.0]) if far else 0.0)
            values = dict(base, **{f"contact.position.{a}": target[i] for i, a in enumerate("xyz")})
            leg.set(values)
            leg.step(0.01 * k, 0.01)
            flags.append(leg.get_bool(["contact.out_of_reach"])[0])
            out = np.array(leg.get(real))
            assert np.all(np.isfinite(out)), k
            err = leg.get(["contact.position_error"])[0]
            assert (err > 0.5) if far else (err <= 1e-9), (k, err)
            knee = leg.get(["leg.q.knee_angle_r"])[0]
            assert knee <= 0.0
        assert flags == [False] * 10 + [True] * 10 + [False] * 10
