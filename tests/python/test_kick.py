"""Komura et al. (1999), exhaustive motion (issue 30, point 1): the kick as paper 000 ran it.
Kicks back to back unless a rest is asked for, each integrated until t_f (the speed along n
no longer positive); where the LP has no optimum, the feasible direction nearest to n. A few
kicks (seconds): kick 1 against Table 5, the protocol's clock, the fallback's choice. The
150-kick comparison is myofmu-kick's (README, docs/fatigue.md).
"""
import math

import numpy as np
import pytest

from myofmu_tools.experiments import kick as kk
@pytest.fixture(scope="module")
def three(fmu_path):
    return kk.run(fmu_path, 3)


def test_kick_1_is_table_5s(three):
    k = three[0]
    tf, hip, knee, height = kk.TABLE5[1]
    assert not k.stopped, k.stopped
    assert abs(k.tf - tf) <= 0.2 * tf, k.tf
    assert abs(math.degrees(k.theta["hip_flexion_r"]) - hip) < 3.0
    assert abs(-math.degrees(k.theta["knee_angle_r"]) - knee) < 2.0
    # Height above the ankle at the first frame, Table 5's zero.
    assert abs(k.ankle_height - height) < 0.05 * height, k.ankle_height
    # t_f is the highest: the speed there is small beside the kick's (7.1 rad/s at most).
    assert k.speed_at_tf < 0.5


def test_the_zero_of_height_is_the_first_frames_ankle():
    # Table 5's heights with its own angles and this leg's segments: the zero is 0.622-0.633
    # m below the hip (kicks 1, 50, 100); START puts the ankle 0.634 m below; standing 0.83 m.
    for i in (1, 50, 100):
        _, h, kf, height = kk.TABLE5[i]
        q = {"hip_flexion_r": math.radians(h), "knee_angle_r": -math.radians(kf)}
        above = kk.ankle_heights(q)[0]
        assert abs(above - height) < 0.015, (i, above, height)
    assert kk.ankle_heights(kk.START)[1] > 0.15


def test_back_to_back_unless_a_rest_is_asked_for(fmu_path):
    for rest in (0.0, 0.25):
        r = kk.KickRunner(fmu_path)
        try:
            a, b = r.kick(1, rest), r.kick(2, rest)
            # Each kick takes t_f and the step at t_f; then the rest asked for, nothing else.
            assert r.t == pytest.approx(a.tf + b.tf + 2 * kk.DT + 2 * rest, abs=1e-9)
        finally:
            r.close()


def test_the_leg_tires_kick_by_kick(three):
    h = [k.ankle_height for k in three]
    assert h[0] > h[1] > h[2]
    assert all(k.tf > 0.3 for k in three)


def test_where_the_lp_has_no_optimum_the_nearest_feasible_direction(fmu_path, three):
    # Kick 1 runs out of an optimum along n near the top; "stop" ends it there, lower.
    k = three[0]
    assert 0 < k.nearest_steps < 30 and 0.0 < k.nearest_angle < 10.0
    stop = kk.run(fmu_path, 1, fallback="stop")[0]
    assert "no optimum" in stop.stopped
    assert stop.tf < k.tf and stop.ankle_height < k.ankle_height
    # At the state where it stopped: n has no optimum, the nearest direction has one, and a
    # direction a little nearer along the same axis has none (the search is tight).
    r = kk.KickRunner(fmu_path)
    try:
        q = np.array([stop.theta[c] for c in kk.LEG])
        qd = np.array(stop.qd)
        r.leg.fmu.setReal(r.q_in, list(q) + list(qd) + [0.0] * len(kk.LEG))
        assert r._max_along(r.n) is None
        d, a, ang = r._nearest()
        assert a is not None and np.isfinite(a) and 0.0 < ang < 10.0
        x = math.tan(math.radians(ang))
        off = d / (d @ r.n) - r.n          # x e_j
        assert np.count_nonzero(np.abs(off) > 1e-12) == 1
        assert np.linalg.norm(off) == pytest.approx(x, rel=1e-6)
        assert r._max_along(r.n + 0.99 * off) is None
    finally:
        r.close()


def test_the_first_kick_is_reproducible_bit_for_bit(fmu_path):
    paths = []
    for _ in range(2):
        r = kk.KickRunner(fmu_path)
        try:
            paths.append(np.array(r.kick(1).path))
        finally:
            r.close()
    assert paths[0].shape == paths[1].shape and np.array_equal(paths[0], paths[1])
