"""myofmu with a pedal FMU in libcosim (libcosimpy, Open Simulation Platform): one master,
:func:`run_libcosim`, for both pairs.

    .venv/bin/myofmu-cosim-clutch [--fmu target/fmu/myofmu.fmu] [--stop 2] [--dt 0.002]

libcosim's fixed-step (Jacobi) master moves values over the connections after each step, so
each FMU sees the other's outputs one communication step late. The pairs:

* :func:`run_cosim`, the spring pedal, open loop (this command): the pedal
  (myofmu_tools.pedal.spring_slave, ClutchPedal, a PythonFMU built on the fly by
  myofmu_tools.pedal.build) is pressed 150 mm in 1 s along a prescribed travel and released
  in the next second. It outputs only what a pedal knows: its pad's contact point and pitch
  with their rates, and the spring force there. The leg (myofmu, motion_input = 1, the thigh
  on a seat cushion, the pelvis on the seat as initial values) solves its posture from them
  and takes the spring force as its foot load:

      pedal  contact.* foot.force.* foot.point.* foot.torque.*   ->  leg (myofmu) inputs
      leg    tau.* and leg.qd.* of hip flexion, knee, ankle       ->  pedal leg.tau.*, leg.qd.*
             (the pedal integrates the joint work, work.joints, next to its spring work, work.pedal)

* :func:`run_libcosim_loop`, the pedal with its own dynamics, closed loop (DynamicPedal,
  myofmu_tools.pedal.dynamic_slave; the pair and the driver's demand N(t) are
  myofmu_tools.pedal.loop's, whose fmpy master is the Gauss-Seidel one): N(t) reaches the
  leg's ``pad.normal_force`` through an override manipulator, the leg chooses its foot force
  (foot_load = 1) and the pedal moves under it:

      pedal  contact.* (12), pad.normal.* (3)   ->  leg inputs
      leg    foot.applied_force.* (3)           ->  pedal inputs

  ``myofmu-pedal-loop --master libcosim`` runs it in a process of its own.
"""
from __future__ import annotations

import argparse
import math
import tempfile

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal import loop as pl
from myofmu_tools.pedal.build import build_pedal_fmu
from myofmu_tools.paths import DEFAULT_FMU

WORK_COORDS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
LEG_RECORD = ([f"tau.{c}" for c in cm.LEG] + [f"leg.q.{c}" for c in cm.LEG]
              + ["muscle.vas_int_r.length", "muscle.soleus_r.length", "seat.normal_force",
                 "contact.position_error"])
PEDAL_RECORD = ["pedal.travel", "pedal.force", "contact.position.x", "work.joints", "work.pedal"]


def pedal_outputs() -> list[str]:
    """The spring pedal's outputs that are leg inputs (its side of the connections)."""
    names = list(cm.contact_at(cm.ClutchSetup(), 0.0))
    return names + [f"foot.{k}.{a}" for k in ("force", "point", "torque") for a in "xyz"]


def leg_start_values() -> tuple[dict, dict]:
    """The leg's Integer and Real start values for the spring pair: foot contact, the pedal's
    pad point on the foot, a seat cushion, the pelvis on the seat."""
    reals = dict(cm.CONTACT_PARAMETERS, **{"seat.max_force": cm.SEAT_MAX_FORCE})
    reals.update({f"q.{c}": v for c, v in cm.ClutchSetup().pelvis().items()})
    return {"motion_input": 1}, reals


def load_pair(leg_fmu, pedal_fmu, dt: float):
    """A libcosim execution of step ``dt`` with the leg and the pedal FMU loaded: the
    execution, both slaves (keep them alive with it), their indices and their variables'
    references by name."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=int(round(dt * 1e9)))
    leg = CosimLocalSlave(fmu_path=str(leg_fmu), instance_name="leg")
    pedal = CosimLocalSlave(fmu_path=str(pedal_fmu), instance_name="pedal")
    li = ex.add_local_slave(local_slave=leg)
    pi = ex.add_local_slave(local_slave=pedal)
    if li < 0 or pi < 0:
        raise RuntimeError(f"libcosim could not load the FMUs (leg {li}, pedal {pi})")
    lv = {v.name.decode(): v.reference for v in ex.slave_variables(li)}
    pv = {v.name.decode(): v.reference for v in ex.slave_variables(pi)}
    return ex, leg, pedal, li, pi, lv, pv


def run_libcosim(leg_fmu, pedal_fmu, *, to_leg, to_pedal, integers: dict, reals: dict,
                 stop_time: float, dt: float, leg_record, pedal_record,
                 demand=None) -> dict:
    """The pair in libcosim's fixed-step master: the Real connections ``to_leg`` (pedal
    output, leg input) and ``to_pedal`` (leg output, pedal input), the leg's Integer and Real
    start values, ``stop_time / dt`` steps. ``demand(t)``, if given, is set on the leg's
    ``pad.normal_force`` before each step through an override manipulator and recorded.
    Returns the recorded values per step (arrays: ``time``, ``demand``, ``leg.<name>``,
    ``pedal.<name>``) and ``ok``, ``status``, ``connections``."""
    from libcosimpy.CosimEnums import CosimExecutionState
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    ex, leg, pedal, li, pi, lv, pv = load_pair(leg_fmu, pedal_fmu, dt)
    connections = [(pi, pv[p], li, lv[q]) for p, q in to_leg]
    connections += [(li, lv[q], pi, pv[p]) for q, p in to_pedal]
    for c in connections:
        if ex.connect_real_variables(*c) != 0:
            raise RuntimeError(f"libcosim refused the connection {c}")
    for k, v in integers.items():
        ex.integer_initial_value(li, lv[k], v)
    for k, v in reals.items():
        ex.real_initial_value(li, lv[k], v)
    manipulator = None
    if demand is not None:
        manipulator = CosimManipulator.create_override()
        ex.add_manipulator(manipulator=manipulator)
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    n = int(round(stop_time / dt))
    rec = {"time": []}
    if demand is not None:
        rec["demand"] = []
    rec.update({f"leg.{k}": [] for k in leg_record})
    rec.update({f"pedal.{k}": [] for k in pedal_record})
    lrefs = [lv[k] for k in leg_record]
    prefs = [pv[k] for k in pedal_record]
    for k in range(n):
        t = k * dt
        if demand is not None:
            manipulator.slave_real_values(li, [lv["pad.normal_force"]], [demand(t)])
        if not ex.step():
            raise RuntimeError(f"libcosim step failed at t = {t:.4f} s: {ex.status()}")
        rec["time"].append(ex.status().current_time * 1e-9)
        if demand is not None:
            rec["demand"].append(demand(t))
        for name, v in zip(leg_record, obs.last_real_values(li, lrefs)):
            rec[f"leg.{name}"].append(v)
        for name, v in zip(pedal_record, obs.last_real_values(pi, prefs)):
            rec[f"pedal.{name}"].append(v)
    st = ex.status()
    out = {k: np.asarray(v) for k, v in rec.items()}
    out["ok"] = st.error_code == 0 and st.state != CosimExecutionState.ERROR.value
    out["status"] = st
    out["connections"] = len(connections)
    del ex, obs, manipulator, leg, pedal
    return out


def run_cosim(leg_fmu, pedal_fmu, stop_time: float = 2.0, dt: float = 0.002,
              leg_record=LEG_RECORD, pedal_record=PEDAL_RECORD) -> dict:
    """The spring pedal (ClutchPedal.fmu) and the leg for ``stop_time``, open loop."""
    integers, reals = leg_start_values()
    to_pedal = ([(f"tau.{c}", f"leg.tau.{c}") for c in WORK_COORDS]
                + [(f"leg.qd.{c}", f"leg.qd.{c}") for c in WORK_COORDS])
    return run_libcosim(leg_fmu, pedal_fmu, to_leg=[(n, n) for n in pedal_outputs()],
                        to_pedal=to_pedal, integers={"derivatives": 0, **integers},
                        reals=reals, stop_time=stop_time, dt=dt, leg_record=leg_record,
                        pedal_record=pedal_record)


def run_libcosim_loop(leg_fmu, pedal_fmu, demand: pl.Demand | None = None, dt: float = 0.002,
                      stop_time: float | None = None, criterion: int = 2,
                      leg_record=pl.LEG_RECORD, pedal_record=pl.PEDAL_RECORD) -> dict:
    """The dynamic pedal (DynamicPedal.fmu) and the leg in the closed loop, N(t) through an
    override manipulator."""
    demand = demand or pl.Demand()
    stop_time = demand.end_time if stop_time is None else stop_time
    integers, reals = pl.leg_start(criterion)
    reals = dict(reals)
    # The pad at rest before the first step (libcosim connects outputs only after it).
    rest = cm.ClutchSetup()
    reals.update(cm.contact_at(rest, 0.0))
    reals.update({f"pad.normal.{a}": float(rest.direction[j]) for j, a in enumerate("xyz")})
    reals["pad.normal_force"] = demand(0.0)
    return run_libcosim(leg_fmu, pedal_fmu, to_leg=[(k, k) for k in pl.PAD_OUTPUTS],
                        to_pedal=[(k, k) for k in pl.FORCE], integers=integers, reals=reals,
                        stop_time=stop_time, dt=dt, leg_record=leg_record,
                        pedal_record=pedal_record, demand=demand)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="myofmu and the spring clutch pedal FMU in "
                                 "libcosim, open loop (myofmu_tools.pedal.cosim).")
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--stop", type=float, default=2.0)
    ap.add_argument("--dt", type=float, default=0.002)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        pedal = build_pedal_fmu(tmp)
        r = run_cosim(a.fmu, pedal, a.stop, a.dt)
    print(f"libcosim: {len(r['time'])} steps to t = {r['time'][-1]:.3f} s, {r['connections']} "
          f"connections, status {r['status']}")
    for k in r:
        if k.startswith(("leg.", "pedal.")):
            v = r[k]
            print(f"  {k:32s} min {min(v):10.4f}  max {max(v):10.4f}  end {v[-1]:10.4f}")
    bad = [k for k in r if k.startswith(("leg.", "pedal.")) and not all(map(math.isfinite, r[k]))]
    return 1 if bad or not r["ok"] else 0


if __name__ == "__main__":
    raise SystemExit(main())
