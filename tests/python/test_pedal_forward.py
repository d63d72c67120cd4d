"""Two-way coupling (issue 32, point 5): the forward-mode leg and a pedal that pushes back
(ContactPedal.fmu, myofmu_tools.pedal.contact_slave) in myofmu_tools.pedal.forward_loop's
fmpy loop: the leg gives its foot point's position and velocity, the pedal the force on it.

* the pad's contact keeps its energy ledger without the FMUs (a foot pressing, sliding and
  leaving), and its start is the rest the foot gives it;
* settle: a relaxed leg (excitations 0.02) on the pedal comes to rest, the pad's force holds
  it, and the work the foot did on the pedal is what the pedal stored and dissipated;
* rolling both FMUs back replays bit for bit;
* press: the inverse mode's activations of the kinematic press, turned into excitations,
  re-simulated forward with the pedal pushing back, follow the kinematic press (the
  thresholds and why they are not tighter: test_the_forward_press_follows_the_kinematic_one).
"""
import math

import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal import forward_loop as fl
from myofmu_tools.pedal.contact import ContactParameters, PadContact


def test_the_contact_keeps_its_ledger_and_starts_at_rest():
    """Without the FMUs: a foot that presses the pad 60 mm in along its travel, slides up
    the face beyond the friction cone (mu = 0.5), and leaves. The ledger (work of the foot = stored +
    dissipated) closes to RK4's error, the friction cap holds, the foot leaves the pad."""
    c = PadContact(ContactParameters(friction=0.5))
    d, t1 = c.d, c.t1
    p0 = list(c.face(0.0))
    x0 = x = c.start(p0)
    # the start: the foot on the face at s = 0 shares the preload with the rest stop
    f, terms = c.force_on_foot(x, p0, [0.0] * 3)
    pad = c.pad.p
    assert terms["n"] == pytest.approx(pad.spring_force(x["s"]) - pad.stop_force(x["s"], 0.0),
                                       rel=1e-9)
    assert x["touching"] == 1.0 and x["s"] < 0.0
    stored0 = c.stored(x0, p0)
    pos, h = list(p0), 1e-3
    caps = []
    for k in range(1500):
        t = k * h
        if t < 0.5:
            vel = [0.12 * d[i] for i in range(3)]                 # press in
        elif t < 1.0:
            vel = [0.05 * t1[i] + 0.002 * d[i] for i in range(3)]  # slide up the face
        else:
            vel = [-0.3 * d[i] for i in range(3)]                 # leave
        x = c.advance(x, pos, vel, h)
        pos = [pos[i] + vel[i] * h for i in range(3)]
        _, terms = c.force_on_foot(x, pos, vel)
        if terms["n"] > 0:
            caps.append(math.hypot(terms["t1"], terms["t2"]) / terms["n"])
    stored = c.stored(x, pos) - stored0
    sink = stored + c.dissipated(x) - c.dissipated(x0)
    # measured: 1.41 J of net work (3.99 J in, the returning pad gives some back), closed
    # to 6e-7 of it; 0.88 J lost to friction in the slide
    assert x["work"] > 1.0
    assert abs(x["work"] - sink) < 1e-5 * x["work"], (x["work"], sink)
    assert x["friction"] > 0.5            # the slide went beyond the cone
    assert max(caps) <= 0.5 + 1e-9
    assert x["touching"] == 0.0 and abs(x["v"]) < 0.05   # off the pad, which returns


@pytest.fixture(scope="module")
def locked(tmp_path_factory):
    return str(fl.locked_model(tmp_path_factory.mktemp("model")))


@pytest.fixture(scope="module")
def settled(fmu_path, contact_pedal_fmu, locked):
    return fl.settle(fmu_path, contact_pedal_fmu, stop_time=SETTLE_TIME, dt=0.001, model=locked)


SETTLE_TIME = 1.5
SETTLE_ENERGY_TOLERANCE = 0.015


def test_a_relaxed_leg_settles_on_the_pedal(settled):
    """What the settle checks: the leg comes to rest (foot below 1 mm/s, every joint below
    0.01 rad/s, accelerations below 0.05 rad/s^2 over the last 0.1 s), still on the pad; the
    pad at rest is held by the foot: its normal push balances the return spring (the stops
    idle), and the leg at rest is held by the pad: its accelerations vanish under the pad's
    force (the forward dynamics' own balance of gravity, muscles, limit force and that load);
    the foot sticks (friction within mu N)."""
    rec = settled
    last = rec["time"] > SETTLE_TIME - 0.1
    assert np.all(fl.foot_speed(rec)[last] < 1e-3)
    qd = np.abs(np.column_stack([rec[k] for k in fl.LEG_QD]))[last]
    qdd = np.abs(np.column_stack([rec[k] for k in fl.LEG_QDD]))[last]
    assert qd.max() < 1e-2 and qdd.max() < 5e-2, (qd.max(), qdd.max())
    assert fl.settling_time(rec) < SETTLE_TIME - 0.1
    n, spring = rec["contact.normal_force"][-1], rec["pedal.spring_force"][-1]
    assert rec["contact.touching"][-1] == 1.0 and n > 30.0
    assert n == pytest.approx(spring, rel=1e-3)
    assert 0.0 < rec["pedal.travel"][-1] < cm.ClutchSetup().travel
    assert rec["contact.tangent_force"][-1] < fl.SETTLE_PEDAL["friction"] * n
    for k in rec["columns"]:
        assert np.all(np.isfinite(rec[k])), k


def test_the_foot_work_is_what_the_pedal_stored_and_dissipated(settled):
    """The master's sum of the held force times the foot's displacement against the pedal's
    stored and dissipated energy. Not exact: the leg takes the force at t_k held over the
    step while the pad's contact, 1e5 N/m stiff, changes it within the step as the foot
    moves; the pedal integrates the foot moving at its start velocity. Measured at 1 ms
    steps over the 1.5 s: the master's 13.00 J against 13.09 J stored (5.19 J: the return
    spring at 86 mm) and dissipated (6.83 J friction while the foot slid in the fall, 1.17 J
    pad damping), 0.74 %; the pedal's own work, 13.15 J, 0.39 % off its sinks (its foot path
    is extrapolated over each step, the next step starts from where the leg really went)."""
    e = fl.energy_balance(settled)
    print(e)
    assert e["master_work"] > 1.0
    assert e["relative_error"] < SETTLE_ENERGY_TOLERANCE, e
    assert e["pedal_relative_error"] < SETTLE_ENERGY_TOLERANCE, e


def test_rolling_back_both_fmus_replays_bit_for_bit(fmu_path, contact_pedal_fmu, locked):
    rec = fl.settle(fmu_path, contact_pedal_fmu, stop_time=0.12, dt=0.001, model=locked,
                    rollback=(0.03, 0.08))
    first, replay = rec["first"], rec["replay"]
    assert first.shape == replay.shape and first.shape[0] == 50
    assert np.array_equal(first, replay)
    j = rec["columns"].index("pedal.speed")
    assert np.ptp(first[:, j]) > 1e-3         # the pad moved in the span


PRESS_TIME = 0.5
PRESS_TOLERANCE_DEG = {"hip_flexion_r": 1.0, "knee_angle_r": 2.5, "ankle_angle_r": 2.5,
                       "hip_adduction_r": 0.5, "hip_rotation_r": 0.8}
PRESS_TRAVEL_TOLERANCE = 0.011


@pytest.fixture(scope="module")
def pressed(fmu_path, contact_pedal_fmu, locked):
    return fl.press(fmu_path, contact_pedal_fmu, dt=0.001, stop_time=PRESS_TIME, model=locked)


def test_the_forward_press_follows_the_kinematic_one(pressed):
    """The first PRESS_TIME of the press (75 mm of travel), compliant tendons, criterion 6.
    Measured (2026-12-25, 1 ms steps): largest differences hip flexion 0.67 deg, knee 1.73,
    ankle 1.78, hip adduction 0.29, hip rotation 0.51, pad travel 7.9 mm (the pad behind);
    over the whole 1 s press 2.07, 5.16, 6.10, 0.37, 1.11 deg and 18.3 mm, the same at 0.5 ms
    steps (2.08, 5.18, 6.12 deg, 18.4 mm): not integration error. The thresholds are the
    0.5 s figures with about 40 % margin.

    Why it drifts at all, open loop: at the same posture and nearly the same activation the
    forward muscles pull harder than the static optimisation's (med_gas 189 N against 173 N
    at t = 0.1 s): the inverse mode's compliant force is linear in activation between the
    equilibria at minimum and full activation, with the speed shared between tendon and fiber
    as equilibrateMuscles shares it, where the forward state has the fiber's own velocity. The
    excitations are not the cause: criterion 6's activations ask for excitations within
    [0, 1] and the forward activations follow them (criterion 5 asks -0.24 .. 1.004, gets them
    clamped, and drifts as much). A rigid tendon drifts far more (50-90 deg in a second): the
    forward rigid muscle has its passive fiber force, the static optimisation leaves it out.
    Nothing steers the leg back: an error in the knee grows as the pad's spring pushes."""
    c = pressed["comparison"]
    print(fl.press_summary(pressed))
    for joint, tol in PRESS_TOLERANCE_DEG.items():
        assert c[joint] < math.radians(tol), (joint, math.degrees(c[joint]))
    assert c["pedal_travel"] < PRESS_TRAVEL_TOLERANCE
    est = pressed["excitation_estimate"]
    assert est.min() > -0.02 and est.max() < 1.02
    # the pedal pushed back: the pad moved most of the kinematic travel, the foot on it
    assert pressed["pedal.travel"][-1] > 0.8 * pressed["kinematic"]["pedal.travel"][-1]
    assert np.all(pressed["contact.touching"] == 1.0)


def test_the_press_work_is_what_the_pedal_stored_and_dissipated(pressed):
    """The foot presses the spring and does not slide (no friction loss): the master's foot
    work against the pedal's stored and dissipated energy. Measured over the 0.5 s: 3.751 J
    against 3.749 J (3.541 J stored, 0.207 J pad damping), 0.07 % apart; 0.10 % over the
    whole press (the contact's force changes less within a step than in the settle's fall:
    the foot is slower)."""
    e = fl.energy_balance(pressed)
    print(e)
    assert e["master_work"] > 1.0 and e["stored"] > 0.9 * e["master_work"]
    assert e["friction"] < 1e-3 * e["master_work"]
    assert e["relative_error"] < 0.005, e
