"""Running the FMU with fmpy: simulate_fmu with an input signal, FMU2Slave master loops."""
import numpy as np
import pytest
from fmpy import simulate_fmu

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU, run_table

JOINTS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]


def structured(table: dict, names) -> np.ndarray:
    """fmpy's input signal: a structured array, first field 'time'."""
    sig = np.zeros(len(table["time"]), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    sig["time"] = table["time"]
    for n in names:
        sig[n] = table[n]
    return sig


@pytest.fixture(scope="module")
def clutch_result(fmu_path, clutch_motion_table):
    return run_table(fmu_path, clutch_motion_table, derivatives=0)


def test_simulate_fmu_cosimulation_with_input(fmu_path, clutch_motion_table, clutch_result):
    names = cm.input_names()
    sig = structured(clutch_motion_table, names)
    outputs = [f"tau.{c}" for c in cm.LEG] + ["muscle.rect_fem_r.length", "muscle.soleus_r.length"]
    res = simulate_fmu(str(fmu_path), fmi_type="CoSimulation", start_time=0.0, stop_time=1.0,
                       output_interval=0.005, input=sig, output=outputs,
                       start_values={"derivatives": 0})
    assert len(res) == 201
    assert res["time"][-1] == pytest.approx(1.0)
    for n in outputs:
        assert np.all(np.isfinite(res[n])), n
    assert np.ptp(res["tau.knee_angle_r"]) > 1.0      # it did move
    # simulate_fmu samples after each 5 ms step: the outputs belong to the inputs of the
    # sample time or of the step's start (held over the step), depending on when the FMU
    # evaluates; either way they are those of the FMU2Slave loop at one of these rows
    rows = np.rint(res["time"] / 0.001).astype(int)
    errs = {}
    for lag in (0, 5):
        k = rows[2:] - lag
        errs[lag] = max(float(np.max(np.abs(res[f"tau.{c}"][2:] - clutch_result[f"tau.{c}"][k])))
                        for c in JOINTS)
    assert min(errs.values()) < 1e-6, f"max |simulate_fmu - FMU2Slave loop| by lag in ms: {errs}"


def test_clutch_motion_outputs_finite_and_plausible(clutch_result, clutch_motion_table):
    for n, v in clutch_result.items():
        assert np.all(np.isfinite(v)), n
    # a seated leg pushing a 30..120 N pedal: torques of tens of N m, not thousands
    for c in JOINTS:
        tau = clutch_result[f"tau.{c}"]
        assert np.max(np.abs(tau)) < 300, c
        assert np.ptp(tau) > 0.5, c
    # the quadriceps shorten as the knee extends, the hamstrings lengthen
    assert clutch_result["muscle.vas_int_r.length"][-1] < clutch_result["muscle.vas_int_r.length"][0]
    # muscle speed is the time derivative of muscle length
    t = clutch_result["time"]
    for m in ("vas_int_r", "soleus_r", "bifemlh_r"):
        L = clutch_result[f"muscle.{m}.length"]
        v = clutch_result[f"muscle.{m}.speed"]
        fd = np.gradient(L, t)
        assert np.max(np.abs(fd[2:-2] - v[2:-2])) < 1e-3 + 1e-2 * np.max(np.abs(v)), m


def test_moment_arm_is_minus_dlength_dq(clutch_result, clutch_motion_table):
    """OpenSim's moment arm r = -dL/dq: check it along the motion (knee, ankle, hip)."""
    for m, c in (("vas_int_r", "knee_angle_r"), ("soleus_r", "ankle_angle_r"),
                 ("iliacus_r", "hip_flexion_r")):
        name = f"muscle.{m}.moment_arm.{c}"
        if name not in clutch_result:
            pytest.fail(f"no output {name}")
    # L depends on all three moving coordinates: dL/dt = -sum_c r_c qd_c
    for m in ("rect_fem_r", "med_gas_r", "bifemlh_r"):
        dLdt = clutch_result[f"muscle.{m}.speed"]
        s = np.zeros_like(dLdt)
        for c in JOINTS:
            arm = clutch_result.get(f"muscle.{m}.moment_arm.{c}")
            if arm is not None:
                s -= arm * clutch_motion_table[f"qd.{c}"]
        assert np.max(np.abs(s - dLdt)) < 1e-6 + 1e-3 * np.max(np.abs(dLdt)), m


def test_derivatives_estimated_from_q(fmu_path, clutch_motion_table, clutch_result):
    """derivatives = 1: the FMU estimates qd, qdd from q itself; on this smooth 1 kHz motion
    that must come close to the exact qd, qdd (after a start-up of a few steps)."""
    est = run_table(fmu_path, clutch_motion_table, derivatives=1)
    for c in JOINTS:
        err = np.abs(est[f"tau.{c}"] - clutch_result[f"tau.{c}"])[20:]
        assert np.max(err) < 1.0, f"{c}: max |tau(estimated) - tau(exact)| = {np.max(err):.3f} N m"


def test_two_instances_are_independent(fmu_path, clutch_motion_table):
    first = {k: v[0] for k, v in clutch_motion_table.items() if k != "time"}
    last = {k: v[-1] for k, v in clutch_motion_table.items() if k != "time"}
    names = [f"tau.{c}" for c in JOINTS]
    with LegFMU(fmu_path, instance="a", initial_inputs=first) as a, \
            LegFMU(fmu_path, instance="b", initial_inputs=last) as b:
        a.set(first); b.set(last)
        a.step(0.0, 0.001); b.step(0.0, 0.001)
        ta, tb = a.get(names), b.get(names)
        a.set(last)
        a.step(0.001, 0.001)
        assert a.get(names) == pytest.approx(tb, abs=1e-9)
        assert ta != pytest.approx(tb, abs=1e-3)
