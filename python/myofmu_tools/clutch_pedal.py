"""Main job: run myofmu on the bundled clutch-pedal motion and write a CSV and a plot.

    .venv/bin/python scripts/clutch_pedal.py [--fmu target/fmu/myofmu.fmu] [--out out] [--dt 0.001]

The motion (myofmu_tools.clutch_motion) is a seated driver pressing a 150 mm spring clutch pedal
in 1 s: pelvis fixed on the seat, hip/knee/ankle from inverse kinematics of the pedal path,
qd and qdd exact, the pedal's spring force on the ball of the foot. The FMU is stepped by an
fmpy FMU2Slave master loop (myofmu_tools.fmu_runner), ``derivatives = 0`` (qd, qdd from the inputs).

Writes
  OUT/clutch_pedal.csv          time and every FMU output (tau.*, muscle.*) at every step
  OUT/clutch_pedal_inputs.csv   the motion: time, every FMU input, pedal travel
  OUT/clutch_pedal.png          joint angles, tau of hip/knee/ankle, a few muscle lengths, force
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from myofmu_tools import clutch_motion as cm
from myofmu_tools.fmu_runner import run_table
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
        a.plot(t, np.degrees(motion[f"q.{c}"]), label=c)
    a.set_ylabel("joint angle (deg)")
    a.set_title("joint angles (inverse kinematics of the pedal path)")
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
    a.set_ylabel("force (N)")
    a.set_title("spring pedal: F = preload + k * travel")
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
    a = ap.parse_args(argv)
    out = Path(a.out)
    if not Path(a.fmu).is_file():
        sys.exit(f"error: no FMU at {a.fmu}; build it with `cargo build --release`")

    setup = cm.ClutchSetup()
    t0 = time.perf_counter()
    motion = cm.generate(setup, dt=a.dt)
    t1 = time.perf_counter()
    table = {"time": motion["time"]}
    table.update({n: motion[n] for n in cm.input_names()})
    res = run_table(a.fmu, table, derivatives=a.derivatives)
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
        q = np.degrees(motion[f"q.{c}"])
        line = f"  {c:15s} {q[0]:7.1f} -> {q[-1]:7.1f} deg"
        if f"tau.{c}" in res:
            tau = res[f"tau.{c}"]
            line += f"   tau {tau[0]:7.2f} -> {tau[-1]:7.2f} N m (range {tau.min():.2f} .. {tau.max():.2f})"
        print(line)
    print(f"FMU: {a.fmu}, {len(res) - 1} outputs, {n} steps in {t2 - t1:.2f} s")
    if bad:
        print(f"warning: non-finite values in {len(bad)} outputs, e.g. {bad[:5]}")
    print(f"wrote {csv}")
    print(f"wrote {out / 'clutch_pedal_inputs.csv'}")
    print(f"wrote {png}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
