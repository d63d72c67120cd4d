"""One clutch press, open loop: run myofmu on the bundled clutch-pedal motion, write a CSV and a plot.

How it differs from pedal.clutch_loop (the main job): here the pedal's travel is prescribed
(one minimum-jerk press) and its spring force is an input of the leg, so nothing the leg does
moves the pedal; one FMU (the right leg) run by fmpy over an input table, one press, no
fatigue. clutch_loop is the closed loop: the left leg and a second FMU, the pedal with its own
dynamics, which moves under the force the leg chooses, over many presses with fatigue. Neither
is a case of the other (different pedal, leg, inputs and master), so both stay; this one is
the earlier main job, and the quick check of the contact inputs (tests/python/test_scripts.py).

    .venv/bin/myofmu-clutch-pedal [--fmu target/fmu/myofmu.fmu] [--out out] [--dt 0.001]

The scenario (myofmu_tools.pedal.clutch_motion) is a seated driver pressing a 150 mm spring clutch
pedal in 1 s. The FMU is given what the seat and the pedal know, not joint angles
(``motion_input = 1``): the pelvis fixed on the seat, the pedal's contact point on the ball of
the foot moving along the pedal path (exact velocity and acceleration), the foot pitch rolling
on the pad, and the spring force there; it solves the hip, knee and ankle itself. The thigh
rests on a seat cushion (``seat.max_force`` = 1000 N, the FMU's default point and normal),
whose push the static optimisation chooses with the muscle forces. Stepped by an fmpy
FMU2Slave master loop (myofmu_tools.fmu.runner).

``--joints`` runs the earlier form instead: every joint angle, speed and acceleration from the
Python inverse kinematics (``motion_input = 0``, ``derivatives`` as given), no seat.

Writes
  OUT/clutch_pedal.csv          time and every FMU output (tau.*, muscle.*, seat.*, leg.q.*) at every step
  OUT/clutch_pedal_inputs.csv   the FMU inputs at every step, and the pedal travel
  OUT/clutch_pedal.png          joint angles, tau of hip/knee/ankle, muscle lengths and forces,
                                pedal and seat forces, joint reactions
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import run_table
from myofmu_tools.paths import DEFAULT_FMU, ROOT
from myofmu_tools.plotting import pyplot, save
from myofmu_tools.tables import write_csv

JOINTS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
PLOT_MUSCLES = ["rect_fem_r", "vas_int_r", "bifemlh_r", "glut_max1_r", "iliacus_r",
                "med_gas_r", "soleus_r", "tib_ant_r"]


def plot(motion: dict, res: dict, path: Path):
    plt = pyplot()
    t = res["time"]
    fig, ax = plt.subplots(3, 2, figsize=(12, 11), sharex=True)
    a = ax[0, 0]
    for c in JOINTS:
        q = res[f"leg.q.{c}"] if f"leg.q.{c}" in res else motion[f"q.{c}"]
        a.plot(t, np.degrees(q), label=c)
    a.set_ylabel("joint angle (deg)")
    a.set_title("joint angles (the FMU's posture for the pedal path)")
    a.legend(loc="best", fontsize=8)
    a2 = a.twinx()
    a2.plot(t, 1e3 * motion["pedal.travel"], "k--", lw=1, label="pedal travel")
    a2.set_ylabel("pedal travel (mm), dashed")

    a = ax[0, 1]
    for c in JOINTS:
        if f"tau.{c}" in res:
            a.plot(t, res[f"tau.{c}"], label=f"tau.{c}")
    a.set_ylabel("generalized force (N m)")
    a.set_title("myofmu inverse dynamics")
    a.axhline(0, color="0.7", lw=0.5)
    a.legend(loc="best", fontsize=8)

    a = ax[1, 0]
    shown = [m for m in PLOT_MUSCLES if f"muscle.{m}.length" in res]
    if not shown:  # another model: the first few muscles there are
        shown = [n.split(".")[1] for n in res if n.startswith("muscle.") and n.endswith(".length")][:8]
    for m in shown:
        a.plot(t, 1e3 * res[f"muscle.{m}.length"], label=m)
    a.set_ylabel("muscle-tendon length (mm)")
    a.set_title("muscle-tendon lengths")
    a.legend(loc="best", fontsize=8, ncol=2)

    a = ax[1, 1]
    force = np.hypot(motion["foot.force.x"], motion["foot.force.y"])
    a.plot(t, force, label="|pedal force on foot|")
    a.plot(t, motion["foot.force.x"], label="foot.force.x")
    a.plot(t, motion["foot.force.y"], label="foot.force.y")
    if "seat.normal_force" in res and np.any(res["seat.normal_force"] != 0):
        a.plot(t, res["seat.normal_force"], label="seat push on the thigh")
    a.set_ylabel("force (N)")
    a.set_title("spring pedal (F = preload + k * travel) and seat")
    a.legend(loc="best", fontsize=8)

    # Muscle forces (static optimisation, the FMU's default criterion) and the joint
    # reactions they cause.
    a = ax[2, 0]
    for m in shown:
        if f"muscle.{m}.force" in res:
            a.plot(t, res[f"muscle.{m}.force"], label=m)
    a.set_ylabel("tendon force (N)")
    a.set_xlabel("time (s)")
    a.set_title("muscle forces (static optimisation)")
    a.legend(loc="best", fontsize=8, ncol=2)
    a = ax[2, 1]
    for j in ("hip_r", "knee_r", "ankle_r"):
        comps = [f"reaction.{j}.force.{x}" for x in "xyz"]
        if all(c in res for c in comps):
            a.plot(t, np.sqrt(sum(np.asarray(res[c]) ** 2 for c in comps)), label=j)
    a.set_ylabel("resultant force (N)")
    a.set_xlabel("time (s)")
    a.set_title("joint reaction forces on the child body")
    a.legend(loc="best", fontsize=8)
    fig.suptitle("myofmu: seated driver pressing a clutch pedal (gait2392 right leg)")
    save(fig, path, say=False)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(DEFAULT_FMU), help="the FMU (default %(default)s)")
    ap.add_argument("--out", default=str(ROOT / "out"), help="output folder (default %(default)s)")
    ap.add_argument("--dt", type=float, default=0.001, help="communication step, s")
    ap.add_argument("--derivatives", type=int, default=0, choices=(0, 1),
                    help="FMU parameter: 0 use qd/qdd inputs, 1 let the FMU estimate them from q")
    ap.add_argument("--joints", action="store_true",
                    help="give the FMU joint coordinates (motion_input 0, no seat) instead of "
                         "the seat and the pedal")
    a = ap.parse_args(argv)
    out = Path(a.out)
    if not Path(a.fmu).is_file():
        sys.exit(f"error: no FMU at {a.fmu}; build it with `cargo build --release`")

    setup = cm.ClutchSetup()
    t0 = time.perf_counter()
    motion = cm.generate(setup, dt=a.dt)
    t1 = time.perf_counter()
    if a.joints:
        table = {"time": motion["time"]}
        table.update({n: motion[n] for n in cm.input_names()})
        res = run_table(a.fmu, table, derivatives=a.derivatives)
    else:
        table = cm.contact_inputs(setup, motion)
        res = run_table(a.fmu, table, derivatives=a.derivatives, integers={"motion_input": 1},
                        parameters=dict(cm.CONTACT_PARAMETERS, **{"seat.max_force": cm.SEAT_MAX_FORCE}))
    t2 = time.perf_counter()

    csv = out / "clutch_pedal.csv"
    write_csv(csv, res)
    inputs = dict(table)
    inputs["pedal.travel"] = motion["pedal.travel"]
    write_csv(out / "clutch_pedal_inputs.csv", inputs)
    png = out / "clutch_pedal.png"
    plot(motion, res, png)

    n = len(res["time"])
    bad = [k for k in res if not np.all(np.isfinite(res[k]))]
    print(f"motion: {n} samples, dt {a.dt} s, {1e3 * setup.travel:.0f} mm pedal travel in "
          f"{setup.duration} s ({t1 - t0:.2f} s to make)")
    for c in JOINTS:
        q = np.degrees(res[f"leg.q.{c}"] if f"leg.q.{c}" in res else motion[f"q.{c}"])
        line = f"  {c:15s} {q[0]:7.1f} -> {q[-1]:7.1f} deg"
        if f"tau.{c}" in res:
            tau = res[f"tau.{c}"]
            line += f"   tau {tau[0]:7.2f} -> {tau[-1]:7.2f} N m (range {tau.min():.2f} .. {tau.max():.2f})"
        print(line)
    reserves = np.column_stack([res[k] for k in res if k.startswith("reserve.")])
    worst = np.max(np.abs(reserves), axis=1)
    print(f"  largest reserve torque {worst[0]:.3f} N m at the start, {worst.max():.3f} N m over the run "
          f"(the muscles {'can' if worst.max() < 1.0 else 'cannot'} produce the motion)")
    if "seat.normal_force" in res and not a.joints:
        sf = res["seat.normal_force"]
        print(f"  seat push on the thigh {sf[0]:.1f} -> {sf[-1]:.1f} N; "
              f"contact point within {res['contact.position_error'].max():.1e} m of the pedal")
    print(f"FMU: {a.fmu}, {len(res) - 1} outputs, {n} steps in {t2 - t1:.2f} s")
    if bad:
        print(f"warning: non-finite values in {len(bad)} outputs, e.g. {bad[:5]}")
    print(f"wrote {csv}")
    print(f"wrote {out / 'clutch_pedal_inputs.csv'}")
    print(f"wrote {png}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
