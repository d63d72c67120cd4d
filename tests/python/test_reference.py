"""myofmu against the OpenSim 4.6 ground truth in ../shared/reference/opensim.

* inverse dynamics of the subject01 walking trial (FMU built for data/subject01_r.json),
  driven by an FMU2Slave master loop: RMS <= 0.1 N m and max <= 0.5 N m per right-leg coordinate;
* muscle-tendon lengths and moment arms of the generic gait2392 FMU at the 201 postures of
  gait2392_geometry.csv: within 0.05 mm.
"""
import csv
from collections import defaultdict

import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU, run_table, trial_inputs
from myofmu_tools.tables import read_sto
from conftest import reference

TOL_LENGTH = 0.05e-3   # m
RMS_MAX, ABS_MAX = 0.1, 0.5   # N m


@pytest.fixture(scope="module")
def trial():
    return trial_inputs(reference("trial", "subject01_walk1_inputs.csv"))


@pytest.fixture(scope="module")
def inverse_dynamics_reference():
    return read_sto(reference("results", "subject01_walk1_inverse_dynamics.sto"))


def test_trial_inputs_file(trial):
    assert len(trial["time"]) == 1500
    assert trial["time"][0] == pytest.approx(0.5) and trial["time"][-1] == pytest.approx(1.999)
    assert set(trial) - {"time"} == set(cm.input_names())
    # the right foot is loaded in stance (rebuilt if the shared file's foot columns are empty)
    assert np.max(np.abs(trial["foot.force.y"])) > 500


@pytest.fixture(scope="module")
def trial_result(subject_fmu, trial):
    return run_table(subject_fmu, trial, derivatives=0, outputs=[f"tau.{c}" for c in cm.LEG])


@pytest.mark.parametrize("coord", cm.LEG)
def test_inverse_dynamics_matches_opensim(trial_result, inverse_dynamics_reference, coord):
    ref = inverse_dynamics_reference
    assert len(ref["time"]) == len(trial_result["time"]) == 1500
    assert np.allclose(ref["time"], trial_result["time"], atol=1e-9)
    err = trial_result[f"tau.{coord}"] - ref[f"{coord}_moment"]
    rms, worst = float(np.sqrt(np.mean(err ** 2))), float(np.max(np.abs(err)))
    i = int(np.argmax(np.abs(err)))
    msg = (f"{coord}: RMS {rms:.2e} N m, max {worst:.2e} N m at t = {ref['time'][i]:.3f} s "
           f"(myofmu {trial_result[f'tau.{coord}'][i]:.3f}, OpenSim {ref[f'{coord}_moment'][i]:.3f})")
    print(msg)
    assert rms <= RMS_MAX and worst <= ABS_MAX, msg


def load_geometry():
    path = reference("geometry", "gait2392_geometry.csv")
    samples = defaultdict(dict)
    postures = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            k = int(row["sample"])
            postures[k] = {c: float(row[c]) for c in cm.LEG}
            samples[k][row["muscle"]] = {"length": float(row["length"]),
                                         **{c: float(row[f"ma_{c}"]) for c in cm.LEG}}
    return postures, samples


@pytest.fixture(scope="module")
def geometry_comparison(fmu_path):
    postures, samples = load_geometry()
    with LegFMU(fmu_path) as leg:
        muscles = sorted({n.split(".")[1] for n in leg.outputs if n.startswith("muscle.")})
        arms = {n for n in leg.outputs if ".moment_arm." in n}
        names = [f"muscle.{m}.length" for m in muscles] + sorted(arms)
        zero = {n: 0.0 for n in cm.input_names()}   # the motion inputs; task.* keep their starts
        t = 0.0
        got = {}
        for k in sorted(postures):
            values = dict(zero)
            values.update({f"q.{c}": v for c, v in postures[k].items()})
            leg.set(values)
            leg.step(t, 0.001)
            t += 0.001
            got[k] = dict(zip(names, leg.get(names)))
    return postures, samples, muscles, arms, got


def test_geometry_covers_all_muscles_and_postures(geometry_comparison):
    postures, samples, muscles, arms, got = geometry_comparison
    assert len(postures) >= 200   # sample 0 (all zero) and the random postures
    assert set(muscles) == set(samples[0]) and len(muscles) == 43


def test_muscle_lengths_match_opensim(geometry_comparison):
    postures, samples, muscles, arms, got = geometry_comparison
    worst = (0.0, None)
    for k, ref in samples.items():
        for m, r in ref.items():
            e = abs(got[k][f"muscle.{m}.length"] - r["length"])
            if e > worst[0]:
                worst = (e, (k, m))
    assert worst[0] <= TOL_LENGTH, f"max length error {1e3 * worst[0]:.4f} mm at sample/muscle {worst[1]}"


def test_moment_arms_match_opensim(geometry_comparison):
    postures, samples, muscles, arms, got = geometry_comparison
    worst = (0.0, None)
    for k, ref in samples.items():
        for m, r in ref.items():
            for c in cm.LEG:
                name = f"muscle.{m}.moment_arm.{c}"
                # an arm the FMU does not output must be zero in OpenSim (muscle not crossing c)
                v = got[k][name] if name in arms else 0.0
                e = abs(v - r[c])
                if e > worst[0]:
                    worst = (e, (k, name, v, r[c]))
    assert worst[0] <= TOL_LENGTH, f"max moment-arm error {1e3 * worst[0]:.4f} mm at {worst[1]}"
