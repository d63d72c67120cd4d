"""Main job: a seated driver presses a clutch pedal ten times with the left foot, in the loop.

    .venv/bin/python scripts/clutch_loop.py [--fmu target/left/fmu/myofmu.fmu] [--out out]
                                            [--presses 10] [--dt 0.002]

Stop-and-go traffic with a manual gearbox: press the clutch (0.6 s), hold it down 2 s, release
it (0.6 s), rest 3 s, ten times. Two FMUs in an fmpy master loop (myofmu_tools.pedal_loop):

* the left leg (the FMU built from data/gait2392_l.json, ``myofmu import --side l``): the
  pelvis on the seat, the thigh on a seat cushion, the foot on the pad (``motion_input = 1``);
  it presses the normal force the driver demands and chooses the rest of its foot force by
  minimal muscular activity (``foot_load = 1``, ``criterion = 2``: the pedal-force study's
  eq. 10); its muscles tire and recover (``fatigue_model = 1``, Giat's pH model); it gives the
  sagittal force polygon every step (``capacity_polygon = 1``);
* the pedal (DynamicPedal, myofmu_tools.dynamic_pedal_slave): pad mass, progressive return
  spring, damping, travel stops; it moves under the foot's force and the foot follows it.

The driver's demand rises to 200 N, a little more than the spring's 187.5 N at the floor, so the
pedal goes home and stays there while held.

Writes
  OUT/clutch_loop.csv   every recorded value at every step (leg, pedal, demand)
  OUT/clutch_loop.png   pedal travel and forces; the demand as a percent of the leg's maximum;
                        the main muscles' activations and fatigue; the seat force; the leg as a
                        stick figure at a few instants with its foot force and sagittal force
                        polygon; the largest normal force at the end of each hold, press by press
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from myofmu_tools import clutch_motion as cm
from myofmu_tools import pedal_loop as pl
from myofmu_tools.build_pedal import build_dynamic_pedal_fmu
from myofmu_tools.paths import LEFT_FMU, ROOT
from myofmu_tools.plotting import pyplot, save
from myofmu_tools.tables import write_csv

POLYGON = [f"foot.polygon.deg{10 * k}" for k in range(36)]


def scenario(presses: int = 10) -> pl.Demand:
    return pl.Demand(presses=presses, press=0.6, hold=2.0, release=0.6, rest=3.0)


def record_names(side: str) -> list[str]:
    return pl.leg_record(side) + POLYGON + [f"muscle.{m}_{side}.fatigue" for m in pl.MAIN_MUSCLES]


def run(fmu=LEFT_FMU, side: str = "l", presses: int = 10, dt: float = 0.002,
        fatigue_model: int = 1, progress=None) -> dict:
    demand = scenario(presses)
    pedal_z = -cm.ClutchSetup().pedal_z if side == "l" else cm.ClutchSetup().pedal_z
    with tempfile.TemporaryDirectory(prefix="clutch-loop-") as tmp:
        pedal = build_dynamic_pedal_fmu(tmp)
        rec = pl.run_fmpy_loop(fmu, pedal, demand, dt=dt, fatigue_model=fatigue_model,
                               polygon=True,
                               leg_record=record_names(side), pedal_z=pedal_z,
                               progress=progress)
    rec["side"] = side
    rec["scenario"] = demand
    rec["fatigue_model"] = fatigue_model
    return rec


def per_press(rec: dict) -> list[dict]:
    """At the end of each hold: the largest normal force, the demand fraction, activations."""
    d: pl.Demand = rec["scenario"]
    side = rec["side"]
    out = []
    for i in range(d.presses):
        t = d.lead + i * d.period + d.press + d.hold - 0.01
        k = int(np.searchsorted(rec["time"], t))
        row = {"press": i + 1, "time": float(rec["time"][k]),
               "max_normal_force": float(rec["leg.pad.max_normal_force"][k]),
               "demand_percent": 100.0 * float(rec["leg.pad.demand"][k])}
        for m in pl.MAIN_MUSCLES:
            row[f"{m}_activation"] = float(rec[f"leg.muscle.{m}_{side}.activation"][k])
            row[f"{m}_fatigue"] = float(rec[f"leg.muscle.{m}_{side}.fatigue"][k])
        out.append(row)
    return out


def stick(rec: dict, k: int) -> dict:
    """Joint centres in the sagittal plane at row k: the gait2392 leg's forward kinematics
    (myofmu_tools.clutch_motion, the right leg's geometry; the left leg is its mirror image in
    z, so the sagittal projection is the same for the same coordinates)."""
    side = rec["side"]
    q = cm.ClutchSetup().pelvis()
    for c in cm.LEG:
        q[c] = float(rec[f"leg.leg.q.{c[:-1]}{side}"][k])
    return cm.forward_kinematics(q)


def plot(rec: dict, presses: list[dict], path: Path) -> None:
    plt = pyplot()
    side = rec["side"]
    t = rec["time"]
    fig, ax = plt.subplots(3, 2, figsize=(13, 12))
    a = ax[0, 0]
    a.plot(t, 1e3 * rec["pedal.pedal.travel"], "k", label="pedal travel (mm)")
    a.set_ylabel("pedal travel (mm)")
    a2 = a.twinx()
    a2.plot(t, rec["demand"], "tab:red", lw=1, label="driver's demand N(t)")
    a2.plot(t, rec["pedal.pedal.spring_force"], "tab:blue", lw=1, label="spring force")
    a2.set_ylabel("force (N)")
    a2.legend(loc="upper right", fontsize=8)
    a.set_title("the pedal: travel, the foot's normal force, the spring")

    a = ax[0, 1]
    a.plot(t, 100 * rec["leg.pad.demand"], "tab:red")
    a.set_ylabel("demand, % of the leg's maximal normal force")
    a2 = a.twinx()
    a2.plot(t, rec["leg.pad.max_normal_force"], "k", lw=0.8)
    a2.set_ylabel("largest normal force the leg can press (N), black")
    a.set_title("how much of the driver the pedal takes")

    a = ax[1, 0]
    for m in pl.MAIN_MUSCLES:
        a.plot(t, rec[f"leg.muscle.{m}_{side}.activation"], lw=0.8, label=f"{m}_{side}")
    a.set_ylabel("activation")
    a.set_xlabel("time (s)")
    a.legend(loc="upper right", fontsize=8, ncol=2)
    a.set_title("main muscles: activation (minimal activity, criterion 2)")

    a = ax[1, 1]
    a.plot(t, rec["leg.seat.normal_force"], "tab:brown", label="seat under the thigh")
    fx, fy = rec["leg.foot.applied_force.x"], rec["leg.foot.applied_force.y"]
    a.plot(t, np.hypot(fx, fy), "tab:red", lw=0.8, label="foot force on the pad (sagittal)")
    a.set_ylabel("force (N)")
    a.set_xlabel("time (s)")
    a.legend(loc="upper right", fontsize=8)
    a.set_title("seat and foot forces")

    # Stick figures at rest, mid-press, held, with the foot force and the force polygon.
    a = ax[2, 0]
    d: pl.Demand = rec["scenario"]
    instants = [d.lead - 0.05, d.lead + 0.5 * d.press, d.lead + d.press + 0.5 * d.hold]
    colors = ["tab:gray", "tab:blue", "tab:red"]
    scale = 0.15 / 1000.0     # m per N: the force and the polygon alike
    for ti, color in zip(instants, colors):
        k = int(np.searchsorted(t, ti))
        fk = stick(rec, k)
        pts = np.array([fk["hip"], fk["knee"], fk["ankle"], fk["calcn"], fk["contact"]])
        a.plot(pts[:, 0], pts[:, 1], "-o", color=color, ms=3, label=f"t = {t[k]:.2f} s")
        p = fk["contact"]
        f = np.array([fx[k], fy[k]])
        a.annotate("", xy=(p[0] + scale * f[0], p[1] + scale * f[1]), xytext=(p[0], p[1]),
                   arrowprops=dict(arrowstyle="->", color=color))
        # A negative value (the foot can only pull that way) is drawn at the point itself.
        poly = np.maximum(np.array([rec[f"leg.{n}"][k] for n in POLYGON]), 0.0)
        tilt = 0.0   # the pelvis' forward axis made horizontal: ground x here
        ang = np.radians(10 * np.arange(36)) + tilt
        xs = p[0] + scale * poly * np.cos(ang)
        ys = p[1] + scale * poly * np.sin(ang)
        a.plot(np.append(xs, xs[0]), np.append(ys, ys[0]), ":", color=color, lw=1)
    a.set_aspect("equal")
    a.set_xlabel("x (m, forward)")
    a.set_ylabel("y (m, up)")
    a.legend(loc="lower left", fontsize=8)
    a.set_title(f"{'left' if side == 'l' else 'right'} leg: foot force (arrow), force "
                f"polygon (dotted), {scale * 1000:.2f} m per kN")

    a = ax[2, 1]
    n = [p["press"] for p in presses]
    fmax = [p["max_normal_force"] for p in presses]
    a.plot(n, fmax, "ko-", label="largest normal force")
    a.set_ylim(0.9 * min(fmax), 1.02 * max(fmax))
    fall = 100.0 * (1.0 - fmax[-1] / fmax[0])
    said = f"{fall:.2f} % less" if abs(fall) >= 0.005 else "the same"
    a.text(0.02, 0.92, f"press {n[-1]} against press 1: {said}", transform=a.transAxes)
    a.set_xlabel("press")
    a.ticklabel_format(useOffset=False)
    a.set_ylabel("largest normal force at the end of the hold (N)")
    a2 = a.twinx()
    for m in pl.MAIN_MUSCLES:
        a2.plot(n, [p[f"{m}_fatigue"] for p in presses], lw=0.8, label=f"{m}_{side} capacity")
    a2.set_ylabel("remaining capacity (fatigue output)")
    a2.ticklabel_format(useOffset=False)
    a2.legend(loc="lower right", fontsize=7)
    a.set_title("the maximal force over the presses")
    for x in ax[:2].ravel():
        x.set_xlim(t[0], t[-1])
    fig.suptitle(f"myofmu closed loop: {'left' if side == 'l' else 'right'}-foot clutch, "
                 f"{d.presses} presses (press 0.6 s, hold 2 s, release 0.6 s, rest 3 s), "
                 f"fatigue_model {rec['fatigue_model']}")
    save(fig, path, say=False)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(LEFT_FMU),
                    help="the left-leg FMU (default %(default)s; scripts/setup_and_run.sh builds it)")
    ap.add_argument("--side", choices=("l", "r"), default="l")
    ap.add_argument("--out", default=str(ROOT / "out"))
    ap.add_argument("--presses", type=int, default=10)
    ap.add_argument("--dt", type=float, default=0.002)
    ap.add_argument("--fatigue-model", type=int, default=1, choices=(0, 1, 2),
                    help="1 Giat's pH model (default; it tires a muscle only above half "
                         "activation), 2 the three-compartment model (tires at any load)")
    a = ap.parse_args(argv)
    if not Path(a.fmu).is_file():
        print(f"error: no FMU at {a.fmu}: build the left leg with scripts/setup_and_run.sh "
              f"(or MYOFMU_MODEL=data/gait2392_l.json CARGO_TARGET_DIR=target/left cargo build "
              f"--release)", file=sys.stderr)
        return 2
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    def progress(k, n):
        print(f"\r  step {k:6d} / {n}  ({100 * k / n:5.1f} %)", end="", file=sys.stderr, flush=True)

    rec = run(a.fmu, a.side, a.presses, a.dt, a.fatigue_model, progress=progress)
    wall = time.perf_counter() - t0
    print(file=sys.stderr)
    write_csv(out / "clutch_loop.csv", {k: rec[k] for k in rec["columns"]})
    presses = per_press(rec)
    plot(rec, presses, out / "clutch_loop.png")
    n = len(rec["time"])
    print(f"closed loop: {n} steps of {a.dt * 1e3:g} ms ({rec['time'][-1] + a.dt:.1f} s) in "
          f"{wall:.1f} s wall ({1e3 * wall / n:.2f} ms a step, both FMUs and the master)")
    print(pl.summary(rec))
    for p in presses:
        print(f"  press {p['press']:2d}: largest normal force {p['max_normal_force']:7.1f} N, "
              f"demand {p['demand_percent']:5.1f} %, soleus capacity "
              f"{p['soleus_fatigue']:.4f}, vas_int capacity {p['vas_int_fatigue']:.4f}")
    print(f"wrote {out / 'clutch_loop.csv'} and {out / 'clutch_loop.png'}")
    bad = [k for k in rec["columns"] if not np.all(np.isfinite(rec[k]))]
    if bad:
        print(f"error: non-finite values in {bad[:5]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
