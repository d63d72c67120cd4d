"""Benchmark: the cost of one FMU step through fmpy on the subject01 trial (not a test).

What a Python master pays: fmpy's calls around fmi2DoStep, timed from Python, and OpenSim's
inverse dynamics and muscle geometry in process for the ratio. The FMU's own cost without
Python, per configuration and per model size, is bench.abi's (myofmu-speed-table,
myofmu-size-scaling: examples/abi_table through the C ABI).

    .venv/bin/myofmu-bench-fmpy [--fmu target/fmu/myofmu.fmu] [--repeat 3] [--no-opensim]

Per row of ../shared/reference/opensim/trial/subject01_walk1_inputs.csv (1500 rows, 1 kHz; the
bundled clutch-pedal motion if ../shared is absent) it times, with time.perf_counter_ns:
  set     fmi2SetReal of the 48 inputs
  doStep  fmi2DoStep
  get     fmi2GetReal of every output (tau.*, muscle.*.length/speed/moment_arm.*)
and the same set and get through fmpy's raw fmi2SetReal/fmi2GetReal with ctypes arrays made
once (the cheapest way for an fmpy user to read every output), and prints the median (and 10 / 90 % quantiles) of each and of their sum, over all rows of all
repeats. The FMU keeps derivatives = 0 (qd, qdd from the inputs).

With the optional opensim package (requirements-opensim.txt) it times OpenSim 4.6 on the same
rows and prints the ratios: InverseDynamicsSolver.solve, and the 43 right-leg muscle lengths
and their moment arms about the 7 leg coordinates (GeometryPath.getLength, computeMomentArm).
Use the subject01 FMU (MYOFMU_MODEL=data/subject01_r.json, see tests/python/conftest.py) for
the same model as OpenSim's; the cost of the generic one is much the same.
"""
from __future__ import annotations

import argparse
import ctypes
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU, trial_inputs
from myofmu_tools.opensim.tools import right_leg_muscles
from myofmu_tools.paths import DEFAULT_FMU, REFERENCE

TRIAL = REFERENCE / "trial" / "subject01_walk1_inputs.csv"
SUBJECT_OSIM = REFERENCE / "models" / "subject01_simbody_adjusted.osim"


def quantiles(ns) -> str:
    a = np.asarray(ns, float) / 1e3
    return f"median {np.median(a):8.2f} us   (10% {np.quantile(a, 0.1):8.2f}, 90% {np.quantile(a, 0.9):8.2f})"


def bench_fmu(path, table, repeat):
    names = [k for k in table if k != "time"]
    rows = np.column_stack([table[k] for k in names])
    time_ = table["time"]
    first = dict(zip(names, rows[0]))
    t_set, t_step, t_get, t_all = [], [], [], []
    t_set_c, t_get_c = [], []
    with LegFMU(path, start_time=float(time_[0]), initial_inputs=first, derivatives=0) as leg:
        in_refs = leg.refs(names)
        out_refs = leg.refs(leg.outputs)
        n_out = len(out_refs)
        setReal, doStep, getReal = leg.fmu.setReal, leg.fmu.doStep, leg.fmu.getReal
        # The cheapest way from Python: fmpy's raw fmi2GetReal/fmi2SetReal with ctypes
        # arrays made once, and numpy views of them (no list built per call).
        raw_get, raw_set, comp = leg.fmu.fmi2GetReal, leg.fmu.fmi2SetReal, leg.fmu.component
        out_vr = (ctypes.c_uint * n_out)(*out_refs)
        out_val = (ctypes.c_double * n_out)()
        out_np = np.ctypeslib.as_array(out_val)
        in_vr = (ctypes.c_uint * len(in_refs))(*in_refs)
        in_val = (ctypes.c_double * len(in_refs))()
        in_np = np.ctypeslib.as_array(in_val)
        pc = time.perf_counter_ns
        t = float(time_[0])
        dt = float(time_[1] - time_[0])
        for _ in range(repeat):
            for row in rows:
                values = row.tolist()
                a = pc()
                setReal(in_refs, values)
                b = pc()
                doStep(t, dt)
                c = pc()
                getReal(out_refs)
                d = pc()
                raw_get(comp, out_vr, n_out, out_val)
                e = pc()
                in_np[:] = row
                raw_set(comp, in_vr, len(in_refs), in_val)
                f = pc()
                t += dt
                t_set.append(b - a); t_step.append(c - b); t_get.append(d - c); t_all.append(d - a)
                t_get_c.append(e - d); t_set_c.append(f - e)
        assert np.all(np.isfinite(out_np))
    return dict(set=t_set, step=t_step, get=t_get, all=t_all, n_in=len(in_refs), n_out=n_out,
                set_c=t_set_c, get_c=t_get_c)


def bench_opensim(table, repeat):
    import opensim as osim

    osim.Logger.removeFileSink()   # no opensim.log in the working directory
    model = osim.Model(str(SUBJECT_OSIM))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    right = right_leg_muscles(model)
    leg = [coords.get(c) for c in cm.LEG]
    solver = osim.InverseDynamicsSolver(model)
    ncoord = coords.getSize()
    order = [coords.get(i).getName() for i in range(ncoord)]
    # udot is ordered as the mobilities; for gait2392 the coordinate set order matches
    t_id, t_geom = [], []
    pc = time.perf_counter_ns
    n = len(table["time"])
    for _ in range(repeat):
        for i in range(n):
            for c in cm.COORDS:
                coords.get(c).setValue(state, float(table[f"q.{c}"][i]), False)
                coords.get(c).setSpeedValue(state, float(table[f"qd.{c}"][i]))
            udot = osim.Vector(ncoord, 0.0)
            for j, name in enumerate(order):
                key = f"qdd.{name}"
                if key in table:
                    udot.set(j, float(table[key][i]))
            a = pc()
            model.realizeVelocity(state)
            solver.solve(state, udot)
            b = pc()
            for m in right:
                m.getGeometryPath().getLength(state)
                for cobj in leg:
                    m.getGeometryPath().computeMomentArm(state, cobj)
            c = pc()
            t_id.append(b - a); t_geom.append(c - b)
    return dict(id=t_id, geom=t_geom, muscles=len(right))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--repeat", type=int, default=3, help="passes over the trial (default 3)")
    ap.add_argument("--no-opensim", action="store_true", help="do not time OpenSim")
    a = ap.parse_args(argv)
    if not Path(a.fmu).is_file():
        sys.exit(f"error: no FMU at {a.fmu}; build it with `cargo build --release`")
    if TRIAL.is_file():
        table = trial_inputs(TRIAL)
        what = f"subject01 trial ({TRIAL})"
    else:
        m = cm.generate(cm.ClutchSetup(), dt=0.001)
        table = {"time": m["time"], **{n: m[n] for n in cm.input_names()}}
        what = "bundled clutch-pedal motion (../shared absent)"
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"rows: {len(table['time'])} x {a.repeat} of the {what}")
    r = bench_fmu(a.fmu, table, a.repeat)
    print(f"FMU {a.fmu}: {r['n_in']} inputs set, {r['n_out']} outputs read per step, via fmpy")
    print(f"  set     {quantiles(r['set'])}")
    print(f"  doStep  {quantiles(r['step'])}")
    print(f"  get     {quantiles(r['get'])}")
    print(f"  total   {quantiles(r['all'])}   <- one fmi2DoStep with its get/set calls")
    print("the same calls through fmpy's raw fmi2SetReal/fmi2GetReal with ctypes arrays made once:")
    print(f"  set     {quantiles(r['set_c'])}")
    print(f"  get     {quantiles(r['get_c'])}")
    if a.no_opensim:
        return 0
    try:
        import opensim  # noqa: F401
    except ImportError:
        print("OpenSim: not installed (pip install -r requirements-opensim.txt), no ratio")
        return 0
    if not SUBJECT_OSIM.is_file():
        print(f"OpenSim: {SUBJECT_OSIM} absent, no ratio")
        return 0
    o = bench_opensim(table, 1)
    med = lambda x: float(np.median(x))
    print(f"OpenSim 4.6 on the same rows (subject01 model, {o['muscles']} right-leg muscles):")
    print(f"  InverseDynamicsSolver.solve        {quantiles(o['id'])}")
    print(f"  lengths + 7 moment arms per muscle {quantiles(o['geom'])}")
    tot = np.asarray(o["id"]) + np.asarray(o["geom"])
    print(f"  together                           {quantiles(tot)}")
    print(f"ratio OpenSim / myofmu step (medians): {med(tot) / med(r['all']):.1f}x "
          f"(inverse dynamics alone: {med(o['id']) / med(r['all']):.1f}x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
