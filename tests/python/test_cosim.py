"""libcosimpy and an fmpy master loop couple myofmu with a second FMU: a PythonFMU spring pedal.

The pedal (myofmu_tools.pedal.spring_slave) gives only what a pedal knows (its pad's contact point and
pitch with their rates, its spring force); the leg (motion_input = 1, thigh on a seat) solves
its posture; the leg's hip, knee and ankle torques and speeds go back to the pedal, which
integrates the joint work. 2 s: press 1 s, release 1 s.
"""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal.cosim import leg_start_values, pedal_outputs, run_cosim
from myofmu_tools.fmu.runner import LegFMU, run_table

DT = 0.002


def test_pedal_fmu_alone_in_fmpy(pedal_fmu):
    res = simulate_fmu(str(pedal_fmu), stop_time=2.0, output_interval=0.01,
                       output=["pedal.travel", "pedal.force", "foot.force.x", "contact.position.x",
                               "contact.pitch_rate", "work.pedal"])
    assert res["pedal.travel"].max() == pytest.approx(0.15, abs=1e-3)
    assert res["pedal.force"].max() == pytest.approx(120.0, abs=0.5)
    assert res["work.pedal"][-1] == pytest.approx(0.0, abs=0.05)   # a spring gives it all back
    # its pad moves as the scenario says
    setup = cm.ClutchSetup(release=1.0)
    for i in (0, 50, 100, 150):
        c = cm.contact_at(setup, float(res["time"][i]))
        assert res["contact.position.x"][i] == pytest.approx(c["contact.position.x"], abs=1e-12)
        assert res["contact.pitch_rate"][i] == pytest.approx(c["contact.pitch_rate"], abs=1e-12)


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
    # 12 contact inputs and 9 of the foot load in; 3 torques and 3 speeds back
    assert cosim["connections"] == 21 + 6
    assert max(cosim["leg.contact.position_error"][1:]) <= 1e-9
    assert min(cosim["leg.seat.normal_force"][1:]) > 100.0
    for k, v in cosim.items():
        if k.startswith(("leg.", "pedal.")):
            assert all(map(math.isfinite, v)), k
    assert max(cosim["pedal.pedal.travel"]) == pytest.approx(0.15, abs=1e-3)
    assert np.ptp(cosim["leg.tau.knee_angle_r"]) > 1.0
    print(f"joint work {cosim['pedal.work.joints'][-1]:.3f} J, "
          f"pedal work {cosim['pedal.work.pedal'][-1]:.3f} J")


@pytest.fixture(scope="module")
def direct(fmu_path):
    """The pair's scenario run by fmpy on the leg alone: the contact table, motion_input = 1."""
    setup = cm.ClutchSetup(release=1.0)
    table = cm.contact_inputs(setup, cm.generate(setup, dt=DT))
    integers, reals = leg_start_values()
    params = {k: v for k, v in reals.items() if not k.startswith("q.")}
    outs = [f"tau.{c}" for c in cm.LEG] + [f"leg.{p}.{c}" for p in ("q", "qd", "qdd") for c in cm.LEG]
    return table, run_table(fmu_path, table, outputs=outs, integers=integers, parameters=params)


def test_cosim_torques_equal_a_direct_run(cosim, direct):
    """The leg in libcosim computes what it computes driven directly by fmpy, up to the
    one-step delay of the connections."""
    _, direct = direct
    co = np.asarray(cosim["leg.tau.knee_angle_r"])
    ref = direct["tau.knee_angle_r"]
    best = None
    for shift in range(-1, 4):   # cosim sample k against direct row k + 1 - shift
        idx = np.arange(10, len(co) - 10)
        err = np.max(np.abs(co[idx] - ref[idx + 1 - shift]))
        if best is None or err < best[0]:
            best = (err, shift)
    assert best[0] < 1e-9, f"no alignment reproduces the direct run (best {best})"
    err, shift = best
    for c in ("hip_flexion_r", "ankle_angle_r"):
        co = np.asarray(cosim[f"leg.tau.{c}"])
        idx = np.arange(10, len(co) - 10)
        assert np.max(np.abs(co[idx] - direct[f"tau.{c}"][idx + 1 - shift])) < 1e-9, c


def test_fmpy_master_loop_of_the_pair_equals_the_direct_run(fmu_path, pedal_fmu, direct):
    """Both FMUs in one fmpy loop, pedal first then leg at the same instant (no delay): the
    leg's torques are those of the direct run to rounding."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(pedal_fmu))
    pvr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(pedal_fmu))
    pedal = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="pedal")
    pedal.instantiate()
    pedal.setupExperiment(startTime=0.0)
    pedal.enterInitializationMode()
    pedal.exitInitializationMode()
    names = pedal_outputs()
    integers, reals = leg_start_values()
    first = dict(zip(names, pedal.getReal([pvr[n] for n in names])))
    table, ref = direct
    taus = []
    with LegFMU(fmu_path, integers=integers, parameters=reals, initial_inputs=first) as leg:
        for k in range(len(table["time"]) - 1):
            t = k * DT
            vals = pedal.getReal([pvr[n] for n in names])
            leg.set(dict(zip(names, vals)))
            leg.step(t, DT)
            tau = leg.get([f"tau.{c}" for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")])
            qd = leg.get([f"leg.qd.{c}" for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")])
            pedal.setReal([pvr[f"leg.tau.{c}"] for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")], tau)
            pedal.setReal([pvr[f"leg.qd.{c}"] for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")], qd)
            pedal.doStep(currentCommunicationPoint=t, communicationStepSize=DT)
            taus.append(tau)
    pedal.terminate()
    pedal.freeInstance()
    taus = np.asarray(taus)
    for j, c in enumerate(("hip_flexion_r", "knee_angle_r", "ankle_angle_r")):
        err = np.max(np.abs(taus[:, j] - ref[f"tau.{c}"][:len(taus)]))
        assert err < 1e-9, (c, err)


def test_contact_run_equals_the_joint_coordinate_run_of_its_posture(fmu_path, direct):
    """The posture the leg solves, given back as joint coordinates (motion_input = 0), gives
    the same torques: the contact input changes where the posture comes from, nothing else."""
    table, ref = direct
    joints = {"time": table["time"]}
    for c in cm.PELVIS:
        joints[f"q.{c}"] = table[f"q.{c}"]
    for c in cm.LEG:
        for p in ("q", "qd", "qdd"):
            joints[f"{p}.{c}"] = ref[f"leg.{p}.{c}"]
    for k in ("force", "point", "torque"):
        for a in "xyz":
            joints[f"foot.{k}.{a}"] = table[f"foot.{k}.{a}"]
    got = run_table(fmu_path, joints, outputs=[f"tau.{c}" for c in cm.LEG])
    for c in cm.LEG:
        err = np.max(np.abs(got[f"tau.{c}"] - ref[f"tau.{c}"]))
        assert err < 1e-8, (c, err)


def test_contact_input_reproduces_the_joint_coordinate_main_job(fmu_path):
    """The earlier main job (joint coordinates from the Python planar inverse kinematics,
    motion_input = 0) against the FMU given that motion's own foot path (motion_input = 1):
    x, y and the pitch of the pedal target exactly, z as the planar motion lets it drift
    (its rates by central differences of the forward kinematics along the motion). The FMU
    solves the same posture (hip adduction 0), so the torques agree to the accuracy of those
    differences and of the motion's own (also differenced) qdd."""
    setup = cm.ClutchSetup()
    m = cm.generate(setup, dt=0.01)
    joints = {"time": m["time"]}
    joints.update({n: m[n] for n in cm.input_names()})
    ref = run_table(fmu_path, joints, outputs=[f"tau.{c}" for c in cm.LEG]
                    + [f"leg.q.{c}" for c in cm.LEG])
    table = cm.contact_inputs(setup, m)
    h = 1e-5
    for i in range(len(m["time"])):
        q = {c: float(m[f"q.{c}"][i]) for c in cm.COORDS}
        qd = {c: float(m[f"qd.{c}"][i]) for c in cm.COORDS}
        qdd = {c: float(m[f"qdd.{c}"][i]) for c in cm.COORDS}
        z = lambda s, a=0.0: cm.forward_kinematics(
            {c: q[c] + s * qd[c] + a * qdd[c] for c in cm.COORDS})["contact"][2]
        table["contact.position.z"][i] = z(0.0)
        table["contact.velocity.z"][i] = (z(h) - z(-h)) / (2 * h)
        # d2z/dt2 = dz/dq qdd + qd^T H qd: the second along qd, the first along qdd.
        table["contact.acceleration.z"][i] = ((z(h) - 2 * z(0.0) + z(-h)) / h ** 2
                                              + (z(0.0, h) - z(0.0, -h)) / (2 * h))
        table["foot.point.z"][i] = z(0.0)
    integers = {"motion_input": 1}
    params = dict(cm.CONTACT_PARAMETERS)
    got = run_table(fmu_path, table, outputs=list(ref)[1:], integers=integers, parameters=params)
    q_err = max(np.max(np.abs(got[f"leg.q.{c}"] - ref[f"leg.q.{c}"])) for c in cm.LEG)
    tau_err = max(np.max(np.abs(got[f"tau.{c}"] - ref[f"tau.{c}"])) for c in cm.LEG)
    print(f"contact input on the planar motion: posture within {q_err:.1e} rad, torques within "
          f"{tau_err:.1e} N m of the joint-coordinate run")
    assert q_err < 1e-9
    assert tau_err < 1e-5
