"""libcosimpy couples myofmu with a second FMU: a PythonFMU spring clutch pedal.

The pedal (myofmu_tools.pedal_slave) drives every leg input (foot.force/point/torque and,
since the foot stays on it, q/qd/qdd by inverse kinematics); the leg's hip, knee and ankle
torques go back to the pedal, which integrates the joint work. 2 s: press 1 s, release 1 s.
"""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from myofmu_tools import clutch_motion as cm
from myofmu_tools.cosim_clutch import run_cosim
from myofmu_tools.fmu_runner import run_table

DT = 0.002


def test_pedal_fmu_alone_in_fmpy(pedal_fmu):
    res = simulate_fmu(str(pedal_fmu), stop_time=2.0, output_interval=0.01,
                       output=["pedal.travel", "pedal.force", "foot.force.x", "q.knee_angle_r",
                               "work.pedal"])
    assert res["pedal.travel"].max() == pytest.approx(0.15, abs=1e-3)
    assert res["pedal.force"].max() == pytest.approx(120.0, abs=0.5)
    assert res["work.pedal"][-1] == pytest.approx(0.0, abs=0.05)   # a spring gives it all back
    # its kinematics are those of the motion generator
    setup = cm.ClutchSetup(release=1.0)
    for i in (0, 50, 100, 150):
        st = cm.state_at(setup, float(res["time"][i]))
        assert res["q.knee_angle_r"][i] == pytest.approx(st["q"]["knee_angle_r"], abs=1e-9)


def test_pedal_fmu_alone_in_libcosim(pedal_fmu):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=int(0.01e9))
    slave = CosimLocalSlave(fmu_path=str(pedal_fmu), instance_name="pedal")
    i = ex.add_local_slave(local_slave=slave)
    assert i >= 0
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(i)}
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    assert ex.simulate_until(target_time=int(1e9))
    travel, = obs.last_real_values(i, [refs["pedal.travel"]])
    assert travel == pytest.approx(0.15, abs=1e-9)


@pytest.fixture(scope="module")
def cosim(fmu_path, pedal_fmu):
    return run_cosim(fmu_path, pedal_fmu, stop_time=2.0, dt=DT)


def test_leg_and_pedal_run_2_s(cosim):
    assert cosim["ok"], cosim["status"]
    assert len(cosim["time"]) == 1000
    assert cosim["time"][-1] == pytest.approx(2.0)
    assert cosim["connections"] == 48 + 3
    for k, v in cosim.items():
        if k.startswith(("leg.", "pedal.")):
            assert all(map(math.isfinite, v)), k
    assert max(cosim["pedal.pedal.travel"]) == pytest.approx(0.15, abs=1e-3)
    assert np.ptp(cosim["leg.tau.knee_angle_r"]) > 1.0
    print(f"joint work {cosim['pedal.work.joints'][-1]:.3f} J, "
          f"pedal work {cosim['pedal.work.pedal'][-1]:.3f} J")


def test_cosim_torques_equal_a_direct_run(cosim, fmu_path):
    """The leg in libcosim computes what it computes driven directly by fmpy, up to the
    one-step delay of the connections."""
    setup = cm.ClutchSetup(release=1.0)
    m = cm.generate(setup, dt=DT)
    table = {"time": m["time"]}
    table.update({n: m[n] for n in cm.input_names()})
    direct = run_table(fmu_path, table, outputs=[f"tau.{c}" for c in cm.LEG])
    co = np.asarray(cosim["leg.tau.knee_angle_r"])
    ref = direct["tau.knee_angle_r"]
    best = None
    for shift in range(-1, 4):   # cosim sample k against direct row k + 1 - shift
        idx = np.arange(10, len(co) - 10)
        err = np.max(np.abs(co[idx] - ref[idx + 1 - shift]))
        if best is None or err < best[0]:
            best = (err, shift)
    assert best[0] < 1e-5, f"no alignment reproduces the direct run (best {best})"
    err, shift = best
    for c in ("hip_flexion_r", "ankle_angle_r"):
        co = np.asarray(cosim[f"leg.tau.{c}"])
        idx = np.arange(10, len(co) - 10)
        assert np.max(np.abs(co[idx] - direct[f"tau.{c}"][idx + 1 - shift])) < 1e-6, c
