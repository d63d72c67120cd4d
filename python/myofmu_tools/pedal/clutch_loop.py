"""Main job: a seated driver presses a clutch pedal ten times with the left foot, in the loop.

    .venv/bin/myofmu-clutch-loop [--fmu target/left/fmu/myofmu.fmu] [--out out]
                                            [--presses 10] [--dt 0.002]

Stop-and-go traffic with a manual gearbox: press the clutch (0.6 s), hold it down 2 s, release
it (0.6 s), rest 3 s, ten times. Two FMUs in an fmpy master loop (myofmu_tools.pedal.loop):

* the left leg (the FMU built from data/gait2392_l.json, ``myofmu import --side l``): the
  pelvis on the seat, the thigh on a seat cushion, the foot on the pad (``motion_input = 1``);
  it presses the normal force the driver demands and chooses the rest of its foot force by
  minimal muscular activity (``foot_load = 1``, ``criterion = 2``: the pedal-force study's
  eq. 10); its muscles tire and recover (``fatigue_model = 1``, Giat's pH model); it gives the
  sagittal force polygon every step (``capacity_polygon = 1``);
* the pedal (DynamicPedal, myofmu_tools.pedal.dynamic_slave): pad mass, progressive return
  spring, damping, travel stops; it moves under the foot's force and the foot follows it.

The driver's demand rises to 200 N, a little more than the spring's 187.5 N at the floor, so the
pedal goes home and stays there while held.

The open-loop press with a prescribed pedal travel (one FMU, the right leg, one press) is
pedal.clutch_pedal (myofmu-clutch-pedal); its docstring says how the two differ.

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

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal import loop as pl
from myofmu_tools.pedal.build import build_dynamic_pedal_fmu
from myofmu_tools.paths import LEFT_FMU, ROOT
from myofmu_tools.plotting import pyplot, save
from myofmu_tools.tables import write_csv

POLYGON = [f"foot.polygon.deg{10 * k}" for k in range(36)]


#: City stop-and-go (the default): per traffic light, the clutch pressed and held down in
#: first gear through the red phase, then the drive away with two gear changes, once every
#: LIGHT_PERIOD seconds.
RED_HOLD = 30.0           # s, clutch down at the light
LIGHT_PERIOD = 90.0       # s, from one light to the next
GEAR_CHANGES = (8.0, 20.0)  # s after the release at the light: first to second, second to third
GEAR_HOLD = 0.5           # s, clutch down during a gear change
COARSE = 0.05             # s, the communication step where the demand is steady
#: N, the foot between presses: on the pad without pressing it (the pad at its home stop), so
#: the muscles of the press (soleus) rest; pressing the spring's 30 N preload all the time
#: keeps soleus at 0.018 activation, where the three-compartment model never lets it recover.
CITY_REST_FORCE = 0.0


def scenario(presses: int = 10, kind: str = "ten", red_hold: float = RED_HOLD,
             period: float = LIGHT_PERIOD) -> pl.Demand | pl.Presses:
    """``ten``: ten presses of a 2 s hold and a 3 s rest (62.2 s). ``city``: ``presses``
    traffic lights (``red_hold`` at each, two gear changes after it), ``period`` apart."""
    if kind == "ten":
        return pl.Demand(presses=presses, press=0.6, hold=2.0, release=0.6, rest=3.0)
    if kind != "city":
        raise ValueError(f"scenario {kind!r}: ten or city")
    lead, press = 0.2, 0.6
    events = []
    for i in range(presses):
        a = lead + i * period
        events.append((a, red_hold))
        away = a + 2 * press + red_hold
        events += [(away + g, GEAR_HOLD) for g in GEAR_CHANGES]
    return pl.Presses(events=tuple(events), end=lead + presses * period, press=press,
                      release=press, rest_force=CITY_REST_FORCE)


def record_names(side: str) -> list[str]:
    return pl.leg_record(side) + POLYGON + [f"muscle.{m}_{side}.fatigue" for m in pl.MAIN_MUSCLES]


def run(fmu=LEFT_FMU, side: str = "l", presses: int = 10, dt: float = 0.002,
        fatigue_model: int = 1, progress=None, kind: str = "ten", coarse: float = COARSE,
        **city) -> dict:
    """The loop over the scenario ``kind`` (see :func:`scenario`, which takes ``city``'s
    keywords); the city's steady holds and rests in steps of ``coarse``."""
    demand = scenario(presses, kind, **city)
    pedal_z = -cm.ClutchSetup().pedal_z if side == "l" else cm.ClutchSetup().pedal_z
    with tempfile.TemporaryDirectory(prefix="clutch-loop-") as tmp:
        pedal = build_dynamic_pedal_fmu(tmp)
        rec = pl.run_fmpy_loop(fmu, pedal, demand, dt=dt, fatigue_model=fatigue_model,
                               polygon=True,
                               leg_record=record_names(side), pedal_z=pedal_z,
                               progress=progress, coarse=coarse if kind == "city" else None)
    rec["side"] = side
    rec["kind"] = kind
    rec["scenario"] = demand
    rec["fatigue_model"] = fatigue_model
    return rec


def per_press(rec: dict) -> list[dict]:
    """At the end of each hold: the largest normal force, the demand fraction, activations and
    remaining capacities; and the capacities just before the press and at the end of its
    release (what the rests took and gave back)."""
    d = rec["scenario"]
    side = rec["side"]
    out = []
    at = lambda t: min(int(np.searchsorted(rec["time"], t)), len(rec["time"]) - 1)
    for i, (a, hold) in enumerate(d.starts()):
        k = at(a + d.press + hold - 0.01)
        k0 = max(at(a) - 1, 0)
        k1 = at(a + d.press + hold + d.release)
        row = {"press": i + 1, "time": float(rec["time"][k]), "hold": hold,
               "max_normal_force": float(rec["leg.pad.max_normal_force"][k]),
               "demand_percent": 100.0 * float(rec["leg.pad.demand"][k])}
        for m in pl.MAIN_MUSCLES:
            row[f"{m}_activation"] = float(rec[f"leg.muscle.{m}_{side}.activation"][k])
            row[f"{m}_fatigue"] = float(rec[f"leg.muscle.{m}_{side}.fatigue"][k])
            row[f"{m}_fatigue_before"] = float(rec[f"leg.muscle.{m}_{side}.fatigue"][k0])
            row[f"{m}_fatigue_released"] = float(rec[f"leg.muscle.{m}_{side}.fatigue"][k1])
        out.append(row)
    return out


def stick(rec: dict, k: int) -> dict:
    """Joint centres in the sagittal plane at row k: the gait2392 leg's forward kinematics
    (myofmu_tools.pedal.clutch_motion, the right leg's geometry; the left leg is its mirror image in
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
    for m in pl.MAIN_MUSCLES:
        a.plot(t, rec[f"leg.muscle.{m}_{side}.fatigue"], lw=0.8, label=f"{m}_{side}")
    a.set_ylabel("remaining capacity (1 fresh)")
    a.set_xlabel("time (s)")
    a.ticklabel_format(useOffset=False)
    a.legend(loc="lower left", fontsize=8, ncol=2)
    a.set_title("main muscles: remaining capacity (fatigue output)")
    fx, fy = rec["leg.foot.applied_force.x"], rec["leg.foot.applied_force.y"]

    # Stick figures at rest, mid-press, held, with the foot force and the force polygon.
    a = ax[2, 0]
    d = rec["scenario"]
    first, hold = d.starts()[0]
    instants = [first - 0.05, first + 0.5 * d.press, first + d.press + 0.5 * hold]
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
    held = [p["hold"] for p in presses]
    a.plot(n, fmax, "k-", lw=0.8)
    a.plot([k for k, h in zip(n, held) if h == max(held)],
           [f for f, h in zip(fmax, held) if h == max(held)], "ko", label="largest normal force")
    a.plot([k for k, h in zip(n, held) if h != max(held)],
           [f for f, h in zip(fmax, held) if h != max(held)], "k.", ms=4)
    a.set_ylim(0.9 * min(fmax), 1.02 * max(fmax))
    fall = 100.0 * (1.0 - fmax[-1] / fmax[0])
    said = f"{fall:.2f} % less" if abs(fall) >= 0.005 else "the same"
    a.text(0.02, 0.92, f"press {n[-1]} against press 1: {said}", transform=a.transAxes)
    a.set_xlabel("press")
    a.ticklabel_format(useOffset=False)
    a.set_ylabel("largest normal force at the end of the hold (N)")
    a2 = a.twinx()
    a2.plot(n, [p["demand_percent"] for p in presses], "tab:red", marker=".", lw=0.8,
            label="demand (pad force / largest)")
    a2.set_ylabel("demand at the end of the hold (%)", color="tab:red")
    a2.ticklabel_format(useOffset=False)
    a2.legend(loc="lower right", fontsize=7)
    a.legend(loc="lower left", fontsize=7)
    a.set_title("the largest force and the demand over the presses")
    for x in ax[:2].ravel():
        x.set_xlim(t[0], t[-1])
    if rec.get("kind") == "city":
        what = (f"city stop-and-go, {d.presses // (1 + len(GEAR_CHANGES))} traffic lights "
                f"(clutch held {RED_HOLD:g} s at each, two gear changes after it, every "
                f"{LIGHT_PERIOD:g} s)")
    else:
        what = f"{d.presses} presses (press 0.6 s, hold 2 s, release 0.6 s, rest 3 s)"
    fig.suptitle(f"myofmu closed loop: {'left' if side == 'l' else 'right'}-foot clutch, "
                 f"{what}, fatigue_model {rec['fatigue_model']}")
    save(fig, path, say=False)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(LEFT_FMU),
                    help="the left-leg FMU (default %(default)s; scripts/setup_and_run.sh builds it)")
    ap.add_argument("--side", choices=("l", "r"), default="l")
    ap.add_argument("--out", default=str(ROOT / "out"))
    ap.add_argument("--scenario", choices=("city", "ten"), default="city",
                    help="city (default): stop-and-go, the clutch held 30 s at each traffic "
                         "light and two gear changes after it, a light every 90 s; ten: ten "
                         "presses of a 2 s hold and a 3 s rest (62.2 s)")
    ap.add_argument("--presses", type=int, default=None,
                    help="traffic lights (city, default 10) or presses (ten, default 10)")
    ap.add_argument("--dt", type=float, default=0.002)
    ap.add_argument("--fatigue-model", type=int, default=2, choices=(0, 1, 2),
                    help="2 the three-compartment model (default: it tires a muscle at any "
                         "load, the model of submaximal work), 1 Giat's pH model (tires a "
                         "muscle only above half activation)")
    a = ap.parse_args(argv)
    presses = 10 if a.presses is None else a.presses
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

    rec = run(a.fmu, a.side, presses, a.dt, a.fatigue_model, progress=progress,
              kind=a.scenario)
    wall = time.perf_counter() - t0
    print(file=sys.stderr)
    write_csv(out / "clutch_loop.csv", {k: rec[k] for k in rec["columns"]})
    presses = per_press(rec)
    plot(rec, presses, out / "clutch_loop.png")
    n = len(rec["time"])
    steps = f"{a.dt * 1e3:g} ms" + (f" and {COARSE * 1e3:g} ms where the demand is steady"
                                    if a.scenario == "city" else "")
    print(f"closed loop: {n} steps of {steps} ({rec['scenario'].end_time:.1f} s) in "
          f"{wall:.1f} s wall ({1e3 * wall / n:.2f} ms a step, both FMUs and the master)")
    print(pl.summary(rec))
    print("  (capacity: the remaining capacity of soleus and vas_int just before the press -> "
          "at the end of its hold)")
    for p in presses:
        print(f"  press {p['press']:2d} (hold {p['hold']:4.1f} s): largest normal force "
              f"{p['max_normal_force']:7.1f} N, demand {p['demand_percent']:5.1f} %, soleus "
              f"{p['soleus_fatigue_before']:.4f} -> {p['soleus_fatigue']:.4f}, vas_int "
              f"{p['vas_int_fatigue_before']:.4f} -> {p['vas_int_fatigue']:.4f}")
    print(f"wrote {out / 'clutch_loop.csv'} and {out / 'clutch_loop.png'}")
    bad = [k for k in rec["columns"] if not np.all(np.isfinite(rec[k]))]
    if bad:
        print(f"error: non-finite values in {bad[:5]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
