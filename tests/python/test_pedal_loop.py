"""The closed loop of issue 13 part 4: the leg pushes a pedal with its own dynamics, the pedal
moves, the leg follows through its task-space input.

The pedal is myofmu_tools.pedal.dynamic_slave (mass, progressive spring, damping, stops); the
leg runs motion_input = 1 and foot_load = 1 with the driver's demand N(t) as the scenario. In
an fmpy Gauss-Seidel loop and in libcosim (pedal.cosim's master, in its own process: see
pedal.loop.main):

* the work the foot does on the pad, summed by the master from the leg's output force and the
  pad's travel, equals what the pedal stored plus what it dissipated, within 1 %, at the end of
  the hold (the spring loaded) and after the release;
* the foot stays on the pad within the foot-contact tolerance, every step, at every step size;
* rolling both FMUs back with fmi2Get/SetFMUstate replays every recorded value bit for bit.
"""
import subprocess

import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal import loop as pl
from myofmu_tools.pedal.dynamics import Pedal, PedalParameters
from conftest import command

DEMAND = pl.Demand(presses=1, press=0.6, hold=0.8, release=0.6, rest=0.6)


def rows_until(rec: dict, t: float) -> dict:
    k = int(np.searchsorted(rec["time"], t - 1e-9)) + 1
    return {key: v[:k] for key, v in rec.items()
            if isinstance(v, np.ndarray) and v.shape[:1] == rec["time"].shape}


def test_the_pedal_dynamics_keep_their_ledger():
    """Without the FMUs: a push that bottoms the pedal out and lets it slam back onto its rest
    stop; the ledger closes to the integrator's error (RK4 across the stops' kinks: 1e-4 of
    the work here, in a slam far harder than the loop's) and the stops hold."""
    pedal = Pedal()
    x0 = x = pedal.rest()
    for k in range(3000):
        t = k * 1e-3
        push = 260.0 if t < 1.0 else 0.0
        x = pedal.advance(x, push, 1e-3)
        if k == 990:
            on_floor = x.s
    b = pedal.balance(x0, x)
    assert abs(b["error"]) < 1e-3 * b["work"], b
    assert b["stops"] > 0.0 and b["damped"] > 0.0
    p = PedalParameters()
    # settled on the floor stop: pressed into it by the push less the spring there
    s = p.travel
    for _ in range(50):
        s = p.travel + (260.0 - p.spring_force(s)) / p.stop_stiffness
    assert on_floor == pytest.approx(s, rel=1e-4)
    assert abs(x.s - x0.s) < 1e-4 and abs(x.v) < 1e-3    # back at rest on its stop


@pytest.fixture(scope="module")
def loop(fmu_path, dynamic_pedal_fmu):
    return pl.run_fmpy_loop(fmu_path, dynamic_pedal_fmu, DEMAND, dt=0.002, rollback=(0.4, 0.8))


def test_the_leg_pushes_and_the_pedal_moves(loop):
    rec = loop
    n = np.asarray(cm.ClutchSetup().direction)
    f = np.column_stack([rec[f"leg.{k}"] for k in pl.FORCE])
    # The foot presses what the driver demands, along the pad normal the pedal gives.
    assert np.max(np.abs(f @ n - rec["demand"])) < 1e-9
    # The pad goes to the floor (200 N beats the spring's 187.5 N there) and comes back.
    travel = rec["pedal.pedal.travel"]
    assert travel.max() > 0.150 and travel.max() < 0.152
    assert abs(travel[-1]) < 2e-3
    # In the hold the pad rests on its floor stop, pressed into it by the demand less the
    # spring: the spring force is then the demand less the stop's push.
    hold = (rec["time"] > 1.2) & (rec["time"] < 1.55)
    p = PedalParameters()
    s = rec["pedal.pedal.travel"][hold]
    assert np.allclose(rec["pedal.pedal.spring_force"][hold], [p.spring_force(x) for x in s])
    assert np.allclose(p.stop_stiffness * (s - p.travel) + rec["pedal.pedal.spring_force"][hold],
                       200.0, atol=0.05)
    # The foot stays on the pad: the contact error is the solver's tolerance, never out of reach.
    assert rec["leg.contact.position_error"].max() < 1e-9
    assert rec["leg.contact.pitch_error"].max() < 1e-9
    # How much of the driver the pedal takes; the seat carries the thigh at rest, and the
    # thigh lifts off it when the foot presses 200 N (the push's reaction lifts the leg).
    assert 0.05 < rec["leg.pad.demand"].max() < 0.5
    seat = rec["leg.seat.normal_force"]
    assert seat[0] > 100.0 and seat[-1] > 100.0
    assert seat[(rec["time"] > 1.0) & (rec["time"] < 1.5)].max() < 1e-6
    for k in rec["columns"]:
        assert np.all(np.isfinite(rec[k])), k


def test_the_foot_work_is_what_the_pedal_stored_and_dissipated(loop):
    # The spring loaded at the end of the hold, then everything given back after the release.
    for t_end in (DEMAND.lead + DEMAND.press + DEMAND.hold, DEMAND.end_time):
        e = pl.energy_balance(rows_until(loop, t_end))
        print(f"to t = {t_end:.2f} s: {e}")
        assert e["work"] > 1.0
        assert e["relative_error"] < 0.01, e
    held = pl.energy_balance(rows_until(loop, DEMAND.lead + DEMAND.press + DEMAND.hold))
    assert held["stored"] > 10.0          # the spring holds most of the work at the floor


def test_rolling_back_both_fmus_replays_bit_for_bit(loop):
    first, replay = loop["first"], loop["replay"]
    assert first.shape == replay.shape and first.shape[0] == 200
    assert np.array_equal(first, replay)
    # the span had the pedal moving (the press reaches the floor in it)
    j = loop["columns"].index("pedal.pedal.speed")
    assert np.ptp(first[:, j]) > 0.1


@pytest.mark.parametrize("dt", [0.001, 0.005])
def test_other_step_sizes_keep_the_balance_and_the_contact(fmu_path, dynamic_pedal_fmu, dt):
    rec = pl.run_fmpy_loop(fmu_path, dynamic_pedal_fmu, DEMAND, dt=dt)
    e = pl.energy_balance(rec)
    assert e["relative_error"] < 0.01, e
    assert rec["leg.contact.position_error"].max() < 1e-9
    assert rec["pedal.pedal.travel"].max() > 0.150


def test_libcosim_runs_the_same_loop(fmu_path, dynamic_pedal_fmu, tmp_path, loop):
    out = tmp_path / "libcosim.npz"
    r = subprocess.run([command("myofmu-pedal-loop"), "--fmu", str(fmu_path),
                        "--pedal", str(dynamic_pedal_fmu), "--master", "libcosim",
                        "--hold", str(DEMAND.hold), "--rest", str(DEMAND.rest),
                        "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    rec = dict(np.load(out))
    assert bool(rec["ok"])
    # The pedal's own ledger (libcosim hands the leg's force over one step late, so the
    # master's sum would pair the wrong rows): work in = stored + dissipated.
    work = rec["pedal.energy.work"][-1]
    sink = (rec["pedal.energy.stored"][-1] + rec["pedal.energy.damped"][-1]
            + rec["pedal.energy.stops"][-1])
    assert abs(work - sink) < 0.01 * abs(sink)
    assert rec["leg.contact.position_error"][1:].max() < 1e-9
    # The Jacobi master's one-step delay barely moves the pedal against fmpy's Gauss-Seidel.
    n = min(len(rec["time"]), len(loop["time"]))
    assert np.max(np.abs(rec["pedal.pedal.travel"][:n] - loop["pedal.pedal.travel"][:n])) < 1e-3
