"""Co-simulate myofmu with a spring clutch pedal FMU in libcosim (libcosimpy, Open Simulation Platform).

    .venv/bin/myofmu-cosim-clutch [--fmu target/fmu/myofmu.fmu] [--stop 2] [--dt 0.002]

The pedal (myofmu_tools.pedal.spring_slave, a PythonFMU built on the fly by myofmu_tools.pedal.build) is pressed 150 mm in 1 s
and released in the next second. It outputs only what a pedal knows: its pad's contact point
and pitch with their rates, and the spring force there. The leg (myofmu, motion_input = 1, the
thigh on a seat cushion, the pelvis on the seat as initial values) solves its posture from them.
Connections:

    pedal  contact.* foot.force.* foot.point.* foot.torque.*   ->  leg (myofmu) inputs
    leg    tau.* and leg.qd.* of hip flexion, knee, ankle       ->  pedal leg.tau.*, leg.qd.*
           (the pedal integrates the joint work, work.joints, next to its spring work, work.pedal)

libcosim's fixed-step master moves values over the connections after each step, so the leg sees
the pedal's state one communication step late.
"""
from __future__ import annotations

import argparse
import math
import tempfile

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal.build import build_pedal_fmu
from myofmu_tools.paths import DEFAULT_FMU

WORK_COORDS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
LEG_RECORD = ([f"tau.{c}" for c in cm.LEG] + [f"leg.q.{c}" for c in cm.LEG]
              + ["muscle.vas_int_r.length", "muscle.soleus_r.length", "seat.normal_force",
                 "contact.position_error"])
PEDAL_RECORD = ["pedal.travel", "pedal.force", "contact.position.x", "work.joints", "work.pedal"]


def pedal_outputs() -> list[str]:
    """The pedal outputs that are leg inputs (the pedal FMU's side of the connections)."""
    names = list(cm.contact_at(cm.ClutchSetup(), 0.0))
    return names + [f"foot.{k}.{a}" for k in ("force", "point", "torque") for a in "xyz"]


def leg_start_values() -> tuple[dict, dict]:
    """The leg's Integer and Real start values for the pair: foot contact, the pedal's pad
    point on the foot, a seat cushion, the pelvis on the seat."""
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


def run_cosim(leg_fmu, pedal_fmu, stop_time: float = 2.0, dt: float = 0.002,
              leg_record=LEG_RECORD, pedal_record=PEDAL_RECORD) -> dict:
    """Run leg + pedal for ``stop_time``; return recorded values per step (lists) and status."""
    from libcosimpy.CosimEnums import CosimExecutionState
    from libcosimpy.CosimObserver import CosimObserver

    ex, leg, pedal, li, pi, lv, pv = load_pair(leg_fmu, pedal_fmu, dt)
    connections = [(pi, pv[n], li, lv[n]) for n in pedal_outputs()]
    connections += [(li, lv[f"tau.{c}"], pi, pv[f"leg.tau.{c}"]) for c in WORK_COORDS]
    connections += [(li, lv[f"leg.qd.{c}"], pi, pv[f"leg.qd.{c}"]) for c in WORK_COORDS]
    for c in connections:
        if ex.connect_real_variables(*c) != 0:
            raise RuntimeError(f"libcosim refused the connection {c}")
    if "derivatives" in lv:
        ex.integer_initial_value(li, lv["derivatives"], 0)
    integers, reals = leg_start_values()
    for n, v in integers.items():
        ex.integer_initial_value(li, lv[n], v)
    for n, v in reals.items():
        ex.real_initial_value(li, lv[n], v)
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)

    n = int(round(stop_time / dt))
    rec = {"time": []}
    rec.update({f"leg.{k}": [] for k in leg_record})
    rec.update({f"pedal.{k}": [] for k in pedal_record})
    lrefs = [lv[k] for k in leg_record]
    prefs = [pv[k] for k in pedal_record]
    for _ in range(n):
        if not ex.step():
            raise RuntimeError(f"libcosim step failed: {ex.status()}")
        rec["time"].append(ex.status().current_time * 1e-9)
        for k, v in zip(leg_record, obs.last_real_values(li, lrefs)):
            rec[f"leg.{k}"].append(v)
        for k, v in zip(pedal_record, obs.last_real_values(pi, prefs)):
            rec[f"pedal.{k}"].append(v)
    st = ex.status()
    rec["status"] = st
    rec["ok"] = st.error_code == 0 and st.state != CosimExecutionState.ERROR.value
    rec["connections"] = len(connections)
    del obs, ex, leg, pedal
    return rec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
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
