"""Pedalling (paper 003) through the FMU: the run's own checks, not the paper's finding.

Most tests run a synthetic pedal-force profile (a smooth effective and ineffective force
over the crank angle, chosen for this test): they check the run (torque balance, force
bounds, periodicity over cycles, the pedal followed), which holds for any profile. The
bundled measured profiles (Kautz et al. 1991) are checked for what they are (the pedal's
frame, a downstroke at 90 degrees), for their turning into the crank's frame, and for a
run the muscles carry at every step.
"""
import math

import numpy as np
import pytest

from myofmu_tools.experiments import pedalling as pd
from myofmu_tools.tables import write_csv

STEPS = 72   # per crank cycle (5 degrees)


@pytest.fixture(scope="module")
def profile(tmp_path_factory):
    a = np.arange(0, 360, 10.0)
    t = np.radians(a)
    path = tmp_path_factory.mktemp("profile") / "synthetic.csv"
    write_csv(path, {"crank_angle_deg": a,
                     "effective_N": 100 + 180 * np.sin(t) - 30 * np.cos(2 * t),
                     "ineffective_N": 120 + 150 * np.sin(t + 0.3)})
    return pd.read_profile(path)


@pytest.fixture(scope="module")
def runs(fmu_path, profile):
    return {c: pd.run(profile, pd.Bike(), c, cycles=3, steps_per_cycle=STEPS, fmu=fmu_path)
            for c in (1, 5)}


def test_torques_balance_and_bounds_hold_at_every_step(runs):
    for c, r in runs.items():
        assert pd.torque_imbalance(r) < 1e-9, c
        for m in r["muscles"]:
            f, fmax = r[f"muscle.{m}.force"], r[f"muscle.{m}.fmax"]
            assert np.all(f >= -1e-9) and np.all(f <= fmax * (1 + 1e-9) + 1e-9), (c, m)
            if c == 5:
                a = r[f"muscle.{m}.activation"]
                assert np.all(a >= 0.01 - 1e-9) and np.all(a <= 1 + 1e-9), m


def test_the_leg_follows_the_pedal_and_the_results_repeat_each_cycle(runs):
    for c, r in runs.items():
        assert not r["out_of_reach"].any(), c
        assert r["contact.position_error"].max() < 1e-6, c
        for m in r["muscles"]:
            f = r[f"muscle.{m}.force"]
            assert np.abs(f[STEPS:2 * STEPS] - f[2 * STEPS:]).max() <= 1e-6 * max(1.0, f.max()), (c, m)
        # The crank angle covers the cycle once per STEPS steps.
        ang = r["crank_angle_deg"]
        assert ang[0] == 0.0 and abs(ang[STEPS // 4] - 90.0) < 1e-9


def test_the_foot_load_is_the_profile_turned_into_ground(profile):
    bike = pd.Bike()
    for deg in (0.0, 90.0, 200.0):
        th = math.radians(deg)
        v = pd.inputs_at(bike, profile, th)
        f = -np.array([v["foot.force.x"], v["foot.force.y"]])
        eff, ineff = pd.force_at(profile, th, bike)
        assert f @ np.array([math.cos(th), -math.sin(th)]) == pytest.approx(eff)
        assert f @ np.array([math.sin(th), math.cos(th)]) == pytest.approx(ineff)
        p, _, _ = bike.pedal(th)
        assert np.hypot(*(p - np.array(bike.crank_axle))) == pytest.approx(bike.crank)


def test_a_profile_without_its_columns_is_refused(tmp_path):
    path = tmp_path / "bad.csv"
    write_csv(path, {"angle": [0, 90, 180, 270], "effective_N": [1, 2, 3, 4]})
    with pytest.raises(ValueError, match="crank_angle_deg"):
        pd.read_profile(path)


def test_maxima_counts_peaks_of_a_cycle():
    t = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    assert pd.maxima(np.sin(t)) == 1
    assert pd.maxima(np.sin(2 * t) + 2) == 2
    assert pd.maxima(np.sin(t) + 0.02 * np.sin(9 * t)) == 1


def test_a_profile_with_an_angle_twice_is_refused(tmp_path):
    path = tmp_path / "twice.csv"
    write_csv(path, {"crank_angle_deg": [0, 90, 180, 270, 360],
                     "effective_N": [1, 2, 3, 4, 5], "ineffective_N": [0, 0, 0, 0, 0]})
    with pytest.raises(ValueError, match="twice"):
        pd.read_profile(path)


def test_pedal_frame_forces_turn_into_the_cranks_frame():
    # Level pedal at the top: the surface's tangent is the crank's motion, its normal the arm.
    assert pd.pedal_to_crank(-300.0, 40.0, 0.0, 0.0) == pytest.approx((40.0, -300.0))
    # Level pedal with the crank forward: pressing down (normal < 0) drives the crank.
    assert pd.pedal_to_crank(-300.0, 40.0, math.pi / 2, 0.0) == pytest.approx((300.0, 40.0))
    # The turn keeps the magnitude, and a pedal pitched by phi at theta is the level pedal
    # at theta + phi.
    e, i = pd.pedal_to_crank(-250.0, 30.0, 1.1, -0.4)
    assert math.hypot(e, i) == pytest.approx(math.hypot(-250.0, 30.0))
    assert (e, i) == pytest.approx(pd.pedal_to_crank(-250.0, 30.0, 0.7, 0.0))


def test_a_pedal_frame_profile_is_applied_with_the_pedal_at_the_foots_pitch(tmp_path):
    a = np.arange(0, 360, 30.0)
    path = tmp_path / "pedal.csv"
    normal, tangential = -200 - 100 * np.sin(np.radians(a)), 20 + 10 * np.cos(np.radians(a))
    with open(path, "w") as f:
        f.write("# a comment line, skipped\n")
    write_csv(tmp_path / "body.csv", {"crank_angle_deg": a, "pedal_normal_N": normal,
                                      "pedal_tangential_N": tangential})
    path.write_text(path.read_text() + (tmp_path / "body.csv").read_text())
    prof = pd.read_profile(path)
    assert prof.frame == "pedal"
    bike = pd.Bike()
    for k in (0, 3, 7):
        th = math.radians(a[k])
        phi = bike.pitch(th)[0]
        v = pd.inputs_at(bike, prof, th)
        f = -np.array([v["foot.force.x"], v["foot.force.y"]])
        want = (tangential[k] * np.array([math.cos(phi), math.sin(phi)])
                + normal[k] * np.array([-math.sin(phi), math.cos(phi)]))
        assert f == pytest.approx(want, abs=1e-9)
    with pytest.raises(ValueError, match="bike"):
        pd.force_at(prof, 0.3)


def test_the_bundled_kautz_profiles_are_a_pedal_frame_downstroke():
    for w in ("low", "high"):
        path = pd.DEFAULT_PROFILE.with_name(f"kautz1991_{w}_workload.csv")
        assert "10.1123/ijsb.7.1.29" in path.read_text().splitlines()[0]
        prof = pd.read_profile(path)
        assert prof.frame == "pedal" and len(prof.angle) == 100
        # The foot presses hardest in the downstroke, near 90 degrees.
        assert 80 <= math.degrees(prof.angle[np.argmin(prof.first)]) <= 100, w
        assert prof.first.min() < -350
    low = pd.read_profile(pd.DEFAULT_PROFILE)
    high = pd.read_profile(pd.DEFAULT_PROFILE.with_name("kautz1991_high_workload.csv"))
    bike = pd.Bike()
    assert pd.crank_power(high, bike) > pd.crank_power(low, bike) > 100


def test_the_kautz_converter_averages_each_group(tmp_path):
    from myofmu_tools.experiments import kautz1991
    rng = np.random.default_rng(3)
    rows = []
    for g in (0, 0, 1, 1, 1):
        x = rng.normal(size=100)
        rows.append(np.concatenate([[g], x, x[:1]]))
    a = np.array(rows)
    b = a.copy()
    b[:, 1:] *= 2
    np.savetxt(tmp_path / "a.csv", a, delimiter=",")
    np.savetxt(tmp_path / "b.csv", b, delimiter=",")
    m = kautz1991.group_means(tmp_path / "a.csv", tmp_path / "b.csv")
    assert m[0]["cyclists"] == 2 and m[1]["cyclists"] == 3
    assert m[1]["pedal_normal_N"] == pytest.approx(a[2:, 1:101].mean(axis=0))
    assert m[0]["pedal_tangential_N"] == pytest.approx(b[:2, 1:101].mean(axis=0))
    assert m[0]["crank_angle_deg"][[0, -1]] == pytest.approx([0.0, 356.4])
    np.savetxt(tmp_path / "c.csv", a[::-1], delimiter=",")
    with pytest.raises(ValueError, match="same group labels"):
        kautz1991.group_means(tmp_path / "a.csv", tmp_path / "c.csv")
    np.savetxt(tmp_path / "d.csv", a[2:], delimiter=",")
    with pytest.raises(ValueError, match="no row of group 0"):
        kautz1991.group_means(tmp_path / "d.csv", tmp_path / "d.csv")


def test_the_measured_low_workload_is_carried_by_the_muscles_at_every_step(fmu_path):
    prof = pd.read_profile(pd.DEFAULT_PROFILE)
    for c in (1, 5):
        r = pd.run(prof, pd.Bike(), c, cycles=2, steps_per_cycle=STEPS, fmu=fmu_path)
        assert r["feasible"].all() and not r["out_of_reach"].any(), c
        assert pd.torque_imbalance(r) < 1e-9, c
        for q in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r"):
            assert np.abs(r[f"reserve.{q}"]).max() < 1.0, (c, q)
        assert pd.peaks(pd.last_cycle(r, "muscle.med_gas_r.force")), c


def test_peaks_gives_where_and_how_high():
    t = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    bump = lambda c: np.exp(-np.angle(np.exp(1j * (t - c))) ** 2 / 0.1)
    y = 3 * bump(1.0) + bump(4.0)
    found = pd.peaks(y)
    assert [i for i, _ in found] == [int(np.argmin(abs(t - 1.0))), int(np.argmin(abs(t - 4.0)))]
    assert [v for _, v in found] == pytest.approx([y.max(), y[np.argmin(abs(t - 4.0))]])
    # A bump below a fifth of the range is not a maximum.
    assert len(pd.peaks(3 * bump(1.0) + 0.2 * bump(4.0))) == 1


def test_a_maximum_is_a_peak_of_a_fifth_of_the_range_in_prominence():
    """The one rule (pd.PROMINENCE), on a cycle of known prominences: a second bump on a
    floor of 0 whose height is 15 % or 25 % of the range, and one across the cycle's end."""
    assert pd.PROMINENCE == 0.2
    t = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    bump = lambda c: np.exp(-np.angle(np.exp(1j * (t - c))) ** 2 / 0.05)
    for h, n in ((0.15, 1), (0.25, 2)):
        y = bump(2.0) + h * bump(4.5)
        assert pd.maxima(y) == n, h
        counts = pd.maxima_by_rule(y)
        assert counts[0.1] == 2 and counts[0.3] == 1, (h, counts)
    # A peak across the cycle's end counts once, at its place.
    y = bump(0.0) + 0.5 * bump(3.0)
    assert [i for i, _ in pd.peaks(y)] == [0, int(np.argmin(abs(t - 3.0)))]
