"""OpenSim 4.6 forward simulations of the right leg, for the accuracy test of the forward dynamics
(issue 32, point 4): the reference our `myofmu::forward` + `DormandPrince` run is compared with.

The model: every coordinate but the right leg's seven prescribed constant at its default value
(the pelvis fixed at the model's default pose, as `PelvisMotion::fixed` of the defaults; the
left leg and the lumbar joint still: with the pelvis prescribed they cannot act on the right
leg), every muscle but the right leg's 43 removed. The 43 right-leg muscles (compliant
tendons: OpenSim 4.6 refuses `ignore_tendon_compliance` for Thelen2003Muscle) are driven by a
PrescribedController whose excitations are PiecewiseConstantFunctions on the communication
grid `t_k = k dt`, value `u_k` on `[t_k, t_{k+1})` (a master's zero-order hold; OpenSim's
function is right-continuous, so the stage of a step that ends at `t_{k+1}` already sees
`u_{k+1}`: the integrator's error control passes that jump by shrinking its last step). The
foot-load case adds a PrescribedForce on calcn_r: a constant force at a point fixed in ground,
both in ground.

Initial state: the case's right-leg q and qd, each activation equal to its first excitation,
`equilibrateMuscles`. Then `Manager` (RungeKuttaMerson, accuracy 1e-9 unless --accuracy),
`integrate(t_k)` to every grid time in turn, and per grid time the right leg's q and u and each
muscle's activation, fiber length and tendon force (`realizeDynamics`).

In every case the toes (mtp_angle_r, nothing under them) swing by 2 rad and more within 0.1 s:
the light end of the chain, where the errors are largest.

The cases (their excitations written into the CSV, so the Rust side reads them, not a formula):

* ``relaxed``: every excitation 0.01, from rest at mid-range; 0.2 s, dt 10 ms.
* ``random``: smooth random excitations (per muscle two sinusoids of random frequency 1..8 Hz
  and phase about a random mean, clipped to 0.01..1, seed ``--seed``) sampled at the grid
  times, from mid-range at random speeds up to 1 rad/s; 0.2 s, dt 10 ms.
* ``kick``: quadriceps and hip flexors at 1 for 60 ms, then 0.01, the rest 0.01, from the hip
  flexed 0.4 rad and the knee bent 1.2 rad; 0.15 s, dt 5 ms (the knee passes its 0.1745 rad
  limit at 0.105 s: the check of the paths beyond a range).
* ``foot_load``: excitations 0.05, a constant 150 N upward (10 N forward) on calcn_r at the
  point of ground where the ankle's centre (talus_r's origin) is at the start, the leg from a
  posture near standing; 0.15 s, dt 10 ms (the load holds hip and knee, not the hanging foot:
  its plantarflexors turn the ankle past -1.5 rad by 0.17 s).

    PYTHONPATH=python python -m myofmu_tools.opensim.forward_sim MODEL.osim CASE OUT.csv
        [--duration S] [--dt S] [--accuracy A] [--seed N] [--time]

Columns, one row per grid time: time; wall (OpenSim's wall seconds from the start of the
integration to this row); q_<c>, u_<c> of the
pelvis and right-leg coordinates; force_x..z, point_x..z, torque_x..z of the foot load (ground);
per right-leg muscle m: excitation_<m> (held from this row's time to the next), activation_<m>,
fiber_length_<m>, tendon_force_<m>. ``--time`` prints the wall time on stderr.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from myofmu_tools.pedal.clutch_motion import LEG, PELVIS
from myofmu_tools.opensim.tools import right_leg_muscles
from myofmu_tools.tables import write_csv

CASES = ("relaxed", "random", "kick", "foot_load")
# (duration s, communication step s) of each case
GRID = {"relaxed": (0.2, 0.01), "random": (0.2, 0.01), "kick": (0.15, 0.005),
        "foot_load": (0.15, 0.01)}
KICKERS = ("rect_fem_r", "vas_med_r", "vas_int_r", "vas_lat_r", "iliacus_r", "psoas_r")
U_MIN = 0.01


def _mid(coords) -> dict:
    return {c: 0.5 * (coords.get(c).getRangeMin() + coords.get(c).getRangeMax()) for c in LEG}


def case_inputs(name: str, coords, muscles: list[str], n: int, dt: float, seed: int):
    """(q0, qd0, excitations n x muscles, foot force, torque) of case `name`; the foot point
    is the ankle's, set by the caller."""
    rng = np.random.default_rng(seed)
    q0, qd0 = _mid(coords), {c: 0.0 for c in LEG}
    u = np.full((n, len(muscles)), U_MIN)
    force = torque = None
    t = dt * np.arange(n)
    if name == "random":
        qd0 = {c: float(rng.uniform(-1, 1)) for c in LEG}
        for j in range(len(muscles)):
            mean = rng.uniform(0.05, 0.5)
            f = rng.uniform(1, 8, 2)
            ph = rng.uniform(0, 2 * np.pi, 2)
            amp = rng.uniform(0.05, 0.4, 2)
            s = mean + amp[0] * np.sin(2 * np.pi * f[0] * t + ph[0]) \
                + amp[1] * np.sin(2 * np.pi * f[1] * t + ph[1])
            u[:, j] = np.clip(s, U_MIN, 1.0)
    elif name == "kick":
        q0.update(hip_flexion_r=0.4, knee_angle_r=-1.2)
        on = [muscles.index(m) for m in KICKERS]
        u[t < 0.06 - 1e-12, :] = U_MIN
        u[np.ix_(t < 0.06 - 1e-12, on)] = 1.0
    elif name == "foot_load":
        q0.update(hip_flexion_r=0.2, knee_angle_r=-0.3, ankle_angle_r=0.1)
        u[:] = 0.05
        force, torque = (10.0, 150.0, 0.0), (0.0, 0.0, 0.0)
    elif name != "relaxed":
        raise ValueError(f"unknown case {name!r}: one of {', '.join(CASES)}")
    return q0, qd0, u, force, torque


def build(osim, model_file: str):
    """The model with everything but the right leg held and only its 43 muscles."""
    model = osim.Model(model_file)
    right = {m.getName() for m in right_leg_muscles(model)}
    fs = model.updForceSet()
    for i in reversed(range(fs.getSize())):
        if fs.get(i).getName() not in right:
            fs.remove(i)
    coords = model.getCoordinateSet()
    for i in range(coords.getSize()):
        co = coords.get(i)
        if co.getName() not in LEG:
            co.setPrescribedFunction(osim.Constant(co.getDefaultValue()))
            co.setDefaultIsPrescribed(True)
    return model


def simulate(osim, model_file: str, name: str, duration: float, dt: float, accuracy: float,
             seed: int) -> list[dict]:
    model = build(osim, model_file)
    coords = model.getCoordinateSet()
    names = [m.getName() for m in right_leg_muscles(model)]
    n = int(round(duration / dt))
    q0, qd0, u, force, torque = case_inputs(name, coords, names, n, dt, seed)
    ctrl = osim.PrescribedController()
    ctrl.setName("excitations")
    for j, m in enumerate(names):
        ctrl.addActuator(model.getMuscles().get(m))
        f = osim.PiecewiseConstantFunction()
        for k in range(n):
            f.addPoint(k * dt, float(u[k, j]))
        f.addPoint(n * dt, float(u[n - 1, j]))
        ctrl.prescribeControlForActuator(m, f)
    model.addController(ctrl)
    point = (0.0, 0.0, 0.0)
    if force is not None:
        # the ankle's centre at the initial posture (talus_r's origin), from a throw-away
        # copy of the model: the force's line of action through the ankle, so that it does
        # not spin the light foot (at the heel it plantarflexes it 10 rad in 0.2 s)
        probe = build(osim, model_file)
        st = probe.initSystem()
        for c in LEG:
            probe.getCoordinateSet().get(c).setValue(st, q0[c], False)
        probe.realizePosition(st)
        p = probe.getBodySet().get("talus_r").getPositionInGround(st)
        point = (p.get(0), p.get(1), p.get(2))
        foot = osim.PrescribedForce("foot_load", model.getBodySet().get("calcn_r"))
        foot.setForceIsInGlobalFrame(True)
        foot.setPointIsInGlobalFrame(True)
        foot.setForceFunctions(*(osim.Constant(v) for v in force))
        foot.setPointFunctions(*(osim.Constant(v) for v in point))
        foot.setTorqueFunctions(*(osim.Constant(v) for v in torque))
        model.addForce(foot)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    for c in LEG:
        coords.get(c).setValue(state, q0[c], False)
        coords.get(c).setSpeedValue(state, qd0[c])
    muscles = [osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(m)) for m in names]
    for j, mu in enumerate(muscles):
        mu.setActivation(state, float(u[0, j]))
    model.realizeVelocity(state)
    model.equilibrateMuscles(state)
    load = {"force": force or (0.0, 0.0, 0.0), "point": point, "torque": torque or (0.0, 0.0, 0.0)}
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    manager.setWriteToStorage(False)
    manager.setPerformAnalyses(False)
    state.setTime(0.0)
    manager.initialize(state)
    rows = []
    start = time.perf_counter()

    def record(k: int, st):
        model.realizeDynamics(st)
        row = {"time": k * dt, "wall": time.perf_counter() - start}
        for c in PELVIS + LEG:
            row[f"q_{c}"] = coords.get(c).getValue(st)
            row[f"u_{c}"] = coords.get(c).getSpeedValue(st)
        for key, v in load.items():
            for x, vx in zip("xyz", v):
                row[f"{key}_{x}"] = float(vx)
        for j, (m, mu) in enumerate(zip(names, muscles)):
            row[f"excitation_{m}"] = float(u[min(k, n - 1), j])
            row[f"activation_{m}"] = mu.getActivation(st)
            row[f"fiber_length_{m}"] = mu.getFiberLength(st)
            row[f"tendon_force_{m}"] = mu.getTendonForce(st)
        rows.append(row)

    record(0, state)
    for k in range(1, n + 1):
        st = manager.integrate(k * dt)
        record(k, st)
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="myofmu-opensim-forward-sim", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="the .osim file (subject01_simbody_adjusted.osim)")
    p.add_argument("case", choices=CASES)
    p.add_argument("out", help="CSV file to write")
    p.add_argument("--duration", type=float, help="simulated seconds (default: the case's)")
    p.add_argument("--dt", type=float, help="communication step, s (default: the case's)")
    p.add_argument("--accuracy", type=float, default=1e-9)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--time", action="store_true", help="print OpenSim's wall time on stderr")
    a = p.parse_args(argv)
    import opensim as osim

    osim.Logger.setLevelString("error")
    duration, dt = GRID[a.case]
    duration, dt = a.duration or duration, a.dt or dt
    rows = simulate(osim, a.model, a.case, duration, dt, a.accuracy, a.seed)
    write_csv(a.out, rows)
    if a.time:
        w = rows[-1]["wall"]
        print(f"{a.case}: OpenSim Manager (RungeKuttaMerson, accuracy {a.accuracy:g}) "
              f"{duration:g} s simulated in {w:.2f} wall s ({w / duration:.1f} wall s per "
              f"simulated s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
