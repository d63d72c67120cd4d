"""The bundled clutch-pedal motion (myofmu_tools.pedal.clutch_motion): geometry, derivatives, load."""
import math

import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from conftest import reference


def test_contact_point_follows_the_pedal_path(clutch_motion_full):
    m = clutch_motion_full
    setup = cm.ClutchSetup()
    d = setup.direction
    for i in range(0, len(m["time"]), 25):
        q = {c: m[f"q.{c}"][i] for c in cm.COORDS}
        fk = cm.forward_kinematics(q)
        s = m["pedal.travel"][i]
        expect = np.array(setup.pedal_rest) + s * d[:2]
        assert np.allclose(fk["contact"][:2], expect, atol=1e-10)
        assert math.isclose(fk["foot_pitch"], math.radians(setup.foot_pitch_rest_deg
                                                          + setup.foot_roll_deg * s / setup.travel),
                            abs_tol=1e-10)
        # the FMU's foot.point is that contact point
        assert np.allclose([m[f"foot.point.{a}"][i] for a in "xyz"], fk["contact"], atol=1e-12)
        # the hip joint centre sits where the seat puts it
        assert np.allclose(fk["hip"][:2], setup.hip_position, atol=1e-12)


def test_travel_profile():
    setup = cm.ClutchSetup()
    m = cm.generate(setup, dt=0.01)
    s = m["pedal.travel"]
    assert s[0] == 0.0 and math.isclose(s[-1], 0.150, abs_tol=1e-12)
    assert np.all(np.diff(s) >= 0)
    assert m["time"][-1] == pytest.approx(1.0)
    assert m["pedal.speed"][0] == 0.0 and m["pedal.speed"][-1] == 0.0


def test_pelvis_fixed_and_other_coordinates_zero(clutch_motion_full):
    m = clutch_motion_full
    for c in cm.PELVIS:
        assert np.ptp(m[f"q.{c}"]) == 0.0
        assert np.all(m[f"qd.{c}"] == 0.0) and np.all(m[f"qdd.{c}"] == 0.0)
    for c in set(cm.LEG) - set(cm.IK_COORDS):
        for p in ("q", "qd", "qdd"):
            assert np.all(m[f"{p}.{c}"] == 0.0)


def test_angles_are_those_of_a_seated_driver(clutch_motion_full):
    m = clutch_motion_full
    hip = np.degrees(m["q.hip_flexion_r"])
    knee = np.degrees(m["q.knee_angle_r"])
    ankle = np.degrees(m["q.ankle_angle_r"])
    assert 90 < hip.min() and hip.max() < 120          # gait2392 range: +-120 deg
    assert -100 < knee.min() and knee.max() < -20      # flexed throughout, extending
    assert knee[-1] - knee[0] > 25                     # the knee extends to push the pedal
    assert -40 < ankle.min() and ankle.max() < 30


def test_velocities_and_accelerations_are_the_derivatives_of_q(clutch_motion_full):
    m = clutch_motion_full
    t = m["time"]
    dt = t[1] - t[0]
    for c in cm.IK_COORDS:
        q, qd, qdd = m[f"q.{c}"], m[f"qd.{c}"], m[f"qdd.{c}"]
        fd = (q[2:] - q[:-2]) / (2 * dt)
        assert np.max(np.abs(fd - qd[1:-1])) < 1e-5 * max(1.0, np.max(np.abs(qd)))
        fdd = (q[2:] - 2 * q[1:-1] + q[:-2]) / dt ** 2
        assert np.max(np.abs(fdd - qdd[1:-1])) < 1e-3 * max(1.0, np.max(np.abs(qdd)))
    # at rest at both ends (minimum jerk)
    for c in cm.IK_COORDS:
        assert abs(m[f"qd.{c}"][0]) < 1e-9 and abs(m[f"qd.{c}"][-1]) < 1e-9


def test_pedal_force_is_the_spring():
    setup = cm.ClutchSetup()
    m = cm.generate(setup, dt=0.05)
    f = np.column_stack([m[f"foot.force.{a}"] for a in "xyz"])
    mag = np.linalg.norm(f, axis=1)
    assert np.allclose(mag, setup.preload + setup.stiffness * m["pedal.travel"], atol=1e-9)
    # pushes back against the travel direction (towards the driver)
    assert np.allclose(f @ setup.direction, -mag, atol=1e-9)
    assert mag[-1] == pytest.approx(120.0)
    for a in "xyz":
        assert np.all(m[f"foot.torque.{a}"] == 0.0)


def test_release_returns_to_rest():
    setup = cm.ClutchSetup(hold=0.2, release=0.8)
    m = cm.generate(setup, dt=0.01)
    assert m["time"][-1] == pytest.approx(2.0)
    assert m["pedal.travel"][-1] == pytest.approx(0.0, abs=1e-12)
    assert m["q.knee_angle_r"][-1] == pytest.approx(m["q.knee_angle_r"][0], abs=1e-9)


def test_planar_two_link_guess_is_close():
    setup = cm.ClutchSetup()
    for s in (0.0, 0.075, 0.15):
        target = setup.target(s, 0.0, 0.0)[0]
        guess = cm.planar_two_link(setup, target)
        exact = cm.solve_ik(setup, target)
        for c in cm.IK_COORDS:
            assert abs(guess[c] - exact[c]) < math.radians(8)


def test_input_names_match_the_fmu_interface():
    names = cm.input_names()
    assert len(names) == 13 * 3 + 9 == len(set(names))
    assert "q.pelvis_tilt" in names and "qdd.mtp_angle_r" in names and "foot.torque.z" in names


def test_forward_kinematics_matches_opensim():
    osim = pytest.importorskip("opensim", reason="opensim (optional, requirements-opensim.txt) not installed")
    model_file = reference("models", "gait2392_thelen2003muscle.osim")
    model = osim.Model(str(model_file))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    calcn = model.getBodySet().get("calcn_r")
    rng = np.random.default_rng(7)
    for k in range(10):
        q = {c: 0.0 for c in cm.COORDS}
        q.update({"pelvis_tilt": rng.uniform(-0.3, 0.3), "pelvis_list": rng.uniform(-0.2, 0.2),
                  "pelvis_rotation": rng.uniform(-0.2, 0.2), "pelvis_tx": rng.uniform(-1, 1),
                  "pelvis_ty": rng.uniform(0.5, 1.0), "pelvis_tz": rng.uniform(-0.2, 0.2),
                  "hip_flexion_r": rng.uniform(-0.5, 2.0), "hip_adduction_r": rng.uniform(-0.5, 0.3),
                  "hip_rotation_r": rng.uniform(-0.5, 0.5), "knee_angle_r": rng.uniform(-2.0, 0.1),
                  "ankle_angle_r": rng.uniform(-0.6, 0.5), "subtalar_angle_r": rng.uniform(-0.3, 0.3)})
        for c in cm.COORDS:
            coords.get(c).setValue(state, q[c], False)
        model.realizePosition(state)
        p = calcn.findStationLocationInGround(state, osim.Vec3(*cm.CONTACT_IN_CALCN))
        fk = cm.forward_kinematics(q)
        assert np.allclose([p.get(0), p.get(1), p.get(2)], fk["contact"], atol=1e-12)
