"""Re-run OpenSim 4.6 (optional package ``opensim``, requirements-opensim.txt) and compare.

* the trial inputs themselves: the right-foot load rebuilt from the ground-reaction file is what
  OpenSim's ExternalForce applies, and OpenSim's inverse dynamics of those inputs gives
  subject01_walk1_inverse_dynamics.sto;
* myofmu (generic gait2392 FMU) on the bundled clutch-pedal motion, which no reference file
  covers: muscle geometry at 11 postures and inverse dynamics with the pedal force at every
  step, against OpenSim on gait2392_thelen2003muscle.osim.
"""
import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU, run_table, trial_inputs
from myofmu_tools.opensim.tools import OsimLeg
from myofmu_tools.tables import read_sto
from conftest import reference

osim = pytest.importorskip("opensim", reason="opensim==4.6 (optional) is not installed")
osim.Logger.removeFileSink()   # no opensim.log in the working directory

TOL_LENGTH = 0.05e-3


@pytest.fixture(scope="module")
def trial():
    return trial_inputs(reference("trial", "subject01_walk1_inputs.csv"))


def test_rebuilt_foot_load_is_what_opensim_applies(trial):
    trial_dir = reference("trial")
    model = osim.Model(str(reference("models", "subject01_simbody_adjusted.osim")))
    data = osim.Storage(str(trial_dir / "subject01_walk1_grf.mot"))
    ef = osim.ExternalForce(data, "right_foot_force_v", "right_foot_force_p", "left_foot_torque_",
                            "calcn_r", "ground", "ground")
    ef.setName("right_foot")
    model.addForce(ef)
    model.initSystem()
    for i in range(0, 1500, 7):
        t = float(trial["time"][i])
        F, P, T = ef.getForceAtTime(t), ef.getPointAtTime(t), ef.getTorqueAtTime(t)
        for k, a in enumerate("xyz"):
            assert trial[f"foot.force.{a}"][i] == pytest.approx(F.get(k), abs=1e-9)
            assert trial[f"foot.point.{a}"][i] == pytest.approx(P.get(k), abs=1e-12)
            assert trial[f"foot.torque.{a}"][i] == pytest.approx(T.get(k), abs=1e-9)


def test_opensim_inverse_dynamics_of_the_inputs_is_the_reference(trial):
    ref = read_sto(reference("results", "subject01_walk1_inverse_dynamics.sto"))
    leg = OsimLeg(reference("models", "subject01_simbody_adjusted.osim"), trial)
    rows = range(0, 1500, 3)
    tau = leg.inverse_dynamics(trial, rows)
    for c in cm.LEG:
        assert np.max(np.abs(tau[c] - ref[f"{c}_moment"][list(rows)])) < 1e-6, c


@pytest.fixture(scope="module")
def generic_model():
    return reference("models", "gait2392_thelen2003muscle.osim")


def test_clutch_geometry_against_opensim(fmu_path, clutch_motion_table, generic_model):
    leg_osim = OsimLeg(generic_model)
    rows = list(range(0, len(clutch_motion_table["time"]), 100))
    with LegFMU(fmu_path) as leg:
        arms = {n for n in leg.outputs if ".moment_arm." in n}
        worst = (0.0, None)
        for k, i in enumerate(rows):
            values = {n: clutch_motion_table[n][i] for n in cm.input_names()}
            leg.set(values)
            leg.step(0.001 * k, 0.001)
            ref = leg_osim.geometry({c: clutch_motion_table[f"q.{c}"][i] for c in cm.COORDS})
            names = [f"muscle.{m}.length" for m in ref] + sorted(arms)
            got = dict(zip(names, leg.get(names)))
            for m, r in ref.items():
                e = abs(got[f"muscle.{m}.length"] - r["length"])
                if e > worst[0]:
                    worst = (e, (i, m, "length"))
                for c in cm.LEG:
                    name = f"muscle.{m}.moment_arm.{c}"
                    e = abs((got[name] if name in arms else 0.0) - r[c])
                    if e > worst[0]:
                        worst = (e, (i, name))
    assert worst[0] <= TOL_LENGTH, f"max error {1e3 * worst[0]:.4f} mm at {worst[1]}"


def test_clutch_inverse_dynamics_against_opensim(fmu_path, clutch_motion_table, generic_model):
    leg_osim = OsimLeg(generic_model, clutch_motion_table)
    rows = list(range(len(clutch_motion_table["time"])))
    ref = leg_osim.inverse_dynamics(clutch_motion_table, rows)
    got = run_table(fmu_path, clutch_motion_table, outputs=[f"tau.{c}" for c in cm.LEG])
    for c in cm.LEG:
        err = got[f"tau.{c}"] - ref[c]
        rms, worst = float(np.sqrt(np.mean(err ** 2))), float(np.max(np.abs(err)))
        assert rms <= 0.1 and worst <= 0.5, f"{c}: RMS {rms:.4f}, max {worst:.4f} N m"
