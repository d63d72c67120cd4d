"""The two criteria of the pedal-force study over the clutch travel (myofmu_tools.experiments.pedal_direction).

Each criterion is checked against the other's choice, which it must never lose to: the
minimal-joint-torque force (foot_load 2) leaves the smaller sum of squared joint torques, the
minimal-activity force (foot_load 1, criterion 2) the smaller sum of squared relative muscle
forces (where the muscles carry the task alone). Both press the demanded normal force inside
the exact Coulomb cone, on its circle where friction binds (beyond the four-face pyramid's
face |t_sag| = mu / sqrt 2 N the FMU used before).
"""
import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.experiments import pedal_direction as pd
@pytest.fixture(scope="module")
def study(fmu_path):
    return pd.run(fmu_path, positions=6, forces=(50.0, 400.0))


def test_both_criteria_press_the_demand_inside_the_cone(study):
    n = np.asarray(cm.ClutchSetup().direction)
    f = np.column_stack([study["fx"], study["fy"], study["fz"]])
    assert np.max(np.abs(f @ n - study["force"])) < 1e-9
    t = f - np.outer(f @ n, n)
    tangential = np.linalg.norm(t, axis=1)
    assert np.all(tangential <= 0.6 * study["force"] * (1 + 1e-9))
    # At 50 N friction binds for both criteria: on the circle, steeper than the pyramid's face.
    light = study["force"] == 50.0
    assert np.all(np.abs(tangential[light] - 0.6 * 50.0) < 1e-9 * 50.0), tangential[light]
    # The sagittal tangent, normal to n and to the pelvis z axis (ground z: no list here).
    sag = np.cross(n, [0.0, 0.0, 1.0])
    sagittal = np.abs(t @ (sag / np.linalg.norm(sag)))
    assert np.max(sagittal[light]) > 1.1 * 0.6 / np.sqrt(2) * 50.0
    assert np.all(np.isfinite(study["angle_deg"])) and np.all(np.isfinite(study["lateral_deg"]))


def test_each_criterion_wins_on_its_own_objective(study):
    a = study["criterion"] == "min_activity"
    t = study["criterion"] == "min_torque"
    assert a.sum() == t.sum() == 12
    # Rows pair up: same travel and force in the same order.
    assert np.array_equal(study["travel"][a], study["travel"][t])
    tau_a, tau_t = study["sum_tau2"][a], study["sum_tau2"][t]
    assert np.all(tau_t <= tau_a * (1 + 1e-9)), (tau_t, tau_a)
    both = study["feasible"][a] & study["feasible"][t]
    assert both.sum() >= 6
    act_a, act_t = study["sum_rel_force2"][a][both], study["sum_rel_force2"][t][both]
    assert np.all(act_a <= act_t * (1 + 1e-6)), (act_a, act_t)
    # And they do choose differently somewhere (the comparison is not of one force with itself).
    assert np.max(np.abs(study["angle_deg"][a] - study["angle_deg"][t])
                  + np.abs(study["lateral_deg"][a] - study["lateral_deg"][t])) > 0.5
    for n, c in pd.compare(study).items():
        print(f"{n:.0f} N: {c}")
