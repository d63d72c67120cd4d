"""The main job (myofmu_tools.pedal.clutch_loop): the left leg presses the dynamic clutch pedal.

* The left-leg FMU (data/gait2392_l.json) has the OpenSim names of a left leg and passes
  fmpy's validation.
* Two presses of the main job with fatigue: the files are written, everything is finite, the
  foot stays on the pad, the energy ledger closes, the per-press table is read at the holds.
* The left leg is the right leg's mirror image: the same loop with the pedal in the mirrored
  plane gives the right leg's values (z components and lateral deviations negated) to 1e-9.
* The three-compartment model tires the leg over the presses: the largest normal force falls.
* The city scenario (the default main job, shortened: lights of a 10 s hold, 30 s apart):
  soleus, the muscle of the hold, tires during each hold and recovers between the lights; the
  largest normal force falls from light to light; the coarse steps of the steady phases do
  not change it (50 ms against 25 ms); the command prints the table.
"""
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from myofmu_tools.pedal import clutch_loop as job
from myofmu_tools.pedal import loop as pl
from myofmu_tools.fmu.runner import LegFMU


def test_the_left_fmu_is_a_left_leg(left_fmu):
    assert validate_fmu(str(left_fmu)) == []
    with LegFMU(left_fmu) as leg:
        names = set(leg.vr)
    for c in ("hip_flexion_l", "knee_angle_l", "ankle_angle_l"):
        assert f"leg.q.{c}" in names and f"q.{c}" in names
    assert "muscle.soleus_l.force" in names and "muscle.soleus_r.force" not in names


@pytest.fixture(scope="module")
def left(left_fmu):
    return job.run(left_fmu, "l", presses=2, dt=0.002, fatigue_model=1)


@pytest.fixture(scope="module")
def right(fmu_path):
    return job.run(fmu_path, "r", presses=2, dt=0.002, fatigue_model=1)


def test_two_presses_of_the_main_job(left, tmp_path):
    rec = left
    assert len(rec["time"]) == 6300
    for k in rec["columns"]:
        assert np.all(np.isfinite(rec[k])), k
    assert rec["leg.contact.position_error"].max() < 1e-9
    assert pl.energy_balance(rec)["relative_error"] < 0.01
    assert rec["pedal.pedal.travel"].max() > 0.150
    presses = job.per_press(rec)
    assert [p["press"] for p in presses] == [1, 2]
    for p in presses:
        # read in the hold: the demand is the peak, the leg can press far more
        assert p["demand_percent"] == pytest.approx(100 * 200.0 / p["max_normal_force"], rel=1e-9)
        assert 0.0 < p["demand_percent"] < 50.0
    # the polygon in the hold: along some direction the leg presses far more than the demand
    # (a negative value: along that direction the foot can only pull)
    k = int(np.searchsorted(rec["time"], 2.0))
    assert max(rec[f"leg.{n}"][k] for n in job.POLYGON) > 200.0
    job.plot(rec, presses, tmp_path / "clutch_loop.png")
    assert (tmp_path / "clutch_loop.png").stat().st_size > 50_000


def test_the_left_leg_mirrors_the_right(left, right):
    flip = {"leg.foot.applied_force.z", "leg.foot.applied_force_lateral"}
    compared = 0
    for k in left["columns"]:
        kr = k.replace("_l.", "_r.").replace("_l", "_r") if k not in right else k
        if kr not in right:
            continue
        a, b = left[k], right[kr] * (-1.0 if k in flip else 1.0)
        assert np.max(np.abs(a - b)) <= 1e-9 * (1.0 + np.max(np.abs(b))), k
        compared += 1
    assert compared == len(left["columns"])


def test_the_three_compartment_model_tires_the_leg_over_the_presses(left_fmu):
    rec = job.run(left_fmu, "l", presses=3, dt=0.004, fatigue_model=2)
    force = [p["max_normal_force"] for p in job.per_press(rec)]
    assert force[0] > force[1] > force[2]
    assert force[2] < 0.995 * force[0]


def test_the_main_job_command(left_fmu, tmp_path):
    """myofmu-clutch-loop as setup_and_run.sh runs it (one press, to keep it short)."""
    import subprocess

    from conftest import command
    from myofmu_tools.tables import read_csv_table

    r = subprocess.run([command("myofmu-clutch-loop"), "--fmu",
                        str(left_fmu), "--scenario", "ten", "--presses", "1", "--out",
                        str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert "press  1 (hold  2.0 s): largest normal force" in r.stdout
    table = read_csv_table(tmp_path / "clutch_loop.csv")
    assert len(table["time"]) == 3200      # 0.2 s lead and one 6.2 s cycle at 2 ms
    assert (tmp_path / "clutch_loop.png").stat().st_size > 50_000


@pytest.fixture(scope="module")
def city(left_fmu):
    return job.run(left_fmu, "l", presses=2, fatigue_model=2, kind="city", red_hold=10.0,
                   period=40.0)


def test_in_the_city_the_hold_tires_soleus_and_the_drive_lets_it_recover(city):
    presses = job.per_press(city)
    lights = [p for p in presses if p["hold"] == 10.0]
    assert [p["press"] for p in lights] == [1, 4]
    for p in lights:
        # The hold tires the soleus (the three-compartment model at about 0.1 activation).
        assert p["soleus_fatigue"] < p["soleus_fatigue_before"] - 0.003, p
    # After the second light, the foot resting on the pad, it recovers part of it before the
    # first gear change (7.4e-4 in 8 s when written; after the first light it sits near the
    # level where its floor activation, 0.01, and the rest recovery balance: 1 - 0.0068).
    assert presses[4]["soleus_fatigue_before"] > lights[1]["soleus_fatigue_released"] + 3e-4
    # Rectus femoris holds the leg up between the presses too (about 0.15): it tires throughout.
    assert all(b["rect_fem_fatigue_before"] < a["rect_fem_fatigue"]
               for a, b in zip(presses, presses[1:]))
    # And the leg can press less at the second light than at the first.
    assert lights[1]["max_normal_force"] < 0.99 * lights[0]["max_normal_force"]
    # The same press is then a larger part of what the leg can give.
    assert lights[1]["demand_percent"] > 1.005 * lights[0]["demand_percent"]
    for k in city["columns"]:
        assert np.all(np.isfinite(city[k])), k
    assert pl.energy_balance(city)["relative_error"] < 0.01
    # Steps of 2 ms through every press and release, 50 ms where the demand is steady.
    h = np.diff(city["time"])
    assert np.isclose(h.min(), 0.002) and np.isclose(h.max(), job.COARSE)


def test_the_coarse_steps_do_not_change_the_fatigue(left_fmu, city):
    finer = job.run(left_fmu, "l", presses=2, fatigue_model=2, kind="city", red_hold=10.0,
                    period=40.0, coarse=0.025)
    for a, b in zip(job.per_press(city), job.per_press(finer)):
        assert abs(a["max_normal_force"] - b["max_normal_force"]) < 1e-3 * b["max_normal_force"]
        for m in pl.MAIN_MUSCLES:
            assert abs(a[f"{m}_fatigue"] - b[f"{m}_fatigue"]) < 2e-4, (m, a["press"])


def test_the_city_main_job_command(left_fmu, tmp_path):
    """myofmu-clutch-loop with its defaults (the city, fatigue_model 2), one light."""
    import subprocess

    from conftest import command

    r = subprocess.run([command("myofmu-clutch-loop"), "--fmu",
                        str(left_fmu), "--presses", "1", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert "press  1 (hold 30.0 s): largest normal force" in r.stdout
    assert (tmp_path / "clutch_loop.png").stat().st_size > 50_000
