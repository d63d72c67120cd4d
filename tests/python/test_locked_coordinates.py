"""Locked coordinates as OpenSim treats them, against OpenSim 4.6's own tools run now
(issue 28, points 1 and 4).

The full-body subject01 model (gait2392 scaled) with subtalar and mtp locked on both sides,
as OpenSim's gait2392-family example models lock them, both feet loaded, each leg run in
turn (``--side r``, ``--side l``): OpenSim's InverseDynamicsTool ignores the locks (the motion as
given, every coordinate's moment reported), while StaticOptimization and JointReaction run
at the locked values (each frame assembled to the lock, zero speed and acceleration) and
leave the locked coordinates' torque balance to the locks. ``myofmu run`` on the same .osim
must give the same three files, every row: ID within 0.05 N m, SO within max(2 % F0, 5 N)
and 0.02 activation, reaction forces within 2 % of each joint's peak.
"""
import numpy as np
import pytest

from myofmu_tools.opensim.run import (KINEMATICS, LOADS, SUBJECT_OSIM, lock_coordinates,
                                      myofmu_run, opensim_tools)
from myofmu_tools.tables import read_sto

from conftest import reference

LOCKED = ["subtalar_angle_r", "mtp_angle_r", "subtalar_angle_l", "mtp_angle_l"]
LEG = ["hip_flexion", "hip_adduction", "hip_rotation", "knee_angle", "ankle_angle",
       "subtalar_angle", "mtp_angle"]
TIME = (0.6, 1.2)


@pytest.fixture(scope="module")
def opensim_runs(tmp_path_factory):
    osim = pytest.importorskip("opensim", reason="opensim==4.6 (requirements-opensim.txt) is not installed")
    osim.Logger.setLevelString("error")
    reference("trial", "foot_floor_loads.xml")
    out = tmp_path_factory.mktemp("locked")
    text = lock_coordinates(SUBJECT_OSIM.read_text(), LOCKED)
    model = out / SUBJECT_OSIM.name
    model.write_text(text)
    theirs = opensim_tools(out, text, TIME)
    m = osim.Model(str(model))
    f0 = {m.getMuscles().get(i).getName(): m.getMuscles().get(i).getMaxIsometricForce()
          for i in range(m.getMuscles().getSize())}
    return out, model, {k: read_sto(v) for k, v in theirs.items()}, f0


@pytest.fixture(scope="module", params=["r", "l"])
def runs(request, opensim_runs):
    out, model, theirs, f0 = opensim_runs
    side = request.param
    r = myofmu_run([model, KINEMATICS, "--loads", LOADS, "--from", TIME[0], "--to", TIME[1],
                    "--side", side, "--reserve_torque", "0.01", "--name", f"mine_{side}",
                    "-o", out])
    mine = {k: read_sto(out / f"mine_{side}_{f}.sto") for k, f in (
        ("id", "inverse_dynamics"), ("so_force", "StaticOptimization_force"),
        ("so_activation", "StaticOptimization_activation"), ("jr", "JointReaction_ReactionLoads"),
        ("own", "myofmu"))}
    return theirs, mine, f0, r.stderr, side


def rows_at(mine, times):
    """myofmu's row at each of OpenSim's times."""
    i = np.searchsorted(mine["time"], times - 1e-9)
    assert np.allclose(mine["time"][i], times, atol=1e-9)
    return i


def test_inverse_dynamics_is_opensims_locks_ignored(runs):
    theirs, mine, _, _, side = runs
    i = rows_at(mine["id"], theirs["id"]["time"])
    assert len(i) == 601
    for c in LEG:
        k = f"{c}_{side}_moment"
        err = np.max(np.abs(mine["id"][k][i] - theirs["id"][k]))
        assert err <= 0.05, (c, err)
    # The locked coordinates' moments are reported, as OpenSim's tool does.
    assert np.max(np.abs(theirs["id"][f"subtalar_angle_{side}_moment"])) > 5.0


def test_static_optimization_leaves_the_locked_moments_to_the_locks(runs):
    theirs, mine, f0, _, side = runs
    i = rows_at(mine["so_force"], theirs["so_force"]["time"])
    assert len(i) == 61
    worst = (0.0, "")
    for name in (n for n in f0 if n in mine["so_force"]):
        ef = np.max(np.abs(mine["so_force"][name][i] - theirs["so_force"][name]))
        ea = np.max(np.abs(mine["so_activation"][name][i] - theirs["so_activation"][name]))
        tol = max(0.02 * f0[name], 5.0)
        worst = max(worst, (ef / tol, f"{name}: {ef:.2f} N, activation {ea:.4f}"))
        assert ef <= tol and ea <= 0.02, (name, ef, ea)
    print(f"side {side}, worst muscle against its tolerance:", worst)
    # No reserve at a locked coordinate: its lock carries the moment.
    for c in (f"subtalar_angle_{side}", f"mtp_angle_{side}"):
        assert np.max(np.abs(mine["so_force"][f"{c}_reserve"])) == 0.0


def test_joint_reactions_at_the_locked_posture(runs):
    theirs, mine, _, _, side = runs
    i = rows_at(mine["jr"], theirs["jr"]["time"])
    for j in (f"hip_{side}_on_femur_{side}", f"knee_{side}_on_tibia_{side}",
              f"ankle_{side}_on_talus_{side}"):
        # 2 % of the peak of the joint's reaction force: a component that stays small (the
        # ankle's fz, 43 N of a 3.1 kN reaction) carries newton-sized differences like the
        # others (1.1 N at the ankle's fz on the unlocked trial too).
        force = np.stack([theirs["jr"][f"{j}_in_ground_f{ax}"] for ax in "xyz"])
        peak = np.max(np.linalg.norm(force, axis=0))
        for ax in "xyz":
            k = f"{j}_in_ground_f{ax}"
            err = np.max(np.abs(mine["jr"][k][i] - theirs["jr"][k]))
            assert err <= 0.02 * peak, (k, err, peak)
            print(f"{k}: {err:.2f} N, {100 * err / peak:.2f} % of the peak {peak:.0f} N")
            p = f"{j}_in_ground_p{ax}"
            assert np.max(np.abs(mine["jr"][p][i] - theirs["jr"][p])) < 1e-6, p


def test_the_leg_holds_the_locked_coordinates_and_says_so(runs, opensim_runs):
    _, mine, _, stderr, side = runs
    own = mine["own"]
    text = opensim_runs[1].read_text()
    i = text.index(f'<Coordinate name="subtalar_angle_{side}">')
    default = float(text[i:].split("<default_value>")[1].split("<")[0])
    assert np.all(own[f"leg.q.subtalar_angle_{side}"] == default)
    assert np.all(own[f"leg.qd.subtalar_angle_{side}"] == 0.0)
    assert np.all(own[f"leg.qdd.mtp_angle_{side}"] == 0.0)
    # The capacity of a locked coordinate: none.
    for c in (f"subtalar_angle_{side}", f"mtp_angle_{side}"):
        for out in ("tau_max", "tau_min", "qdd_max", "qdd_min"):
            assert np.all(own[f"{out}.{c}"] == 0.0), (out, c)
    assert np.all(own[f"tau_max.ankle_angle_{side}"] > 10.0)
    assert f"subtalar_angle_{side}" in stderr and "disagree with its lock" in stderr
