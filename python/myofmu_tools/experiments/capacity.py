"""Capacity and fatigue figures made from the FMU's outputs (fmpy), SI units.

  myofmu-capacity polygon [--fmu F] [--out DIR]
      The hip maximal-moment polygons of Komura et al. (1999), Figures 8-11, at the four
      postures of its Table 1 (generic model, compliant tendon, held still for 20 steps, capacity_mode 0):
      hip_axis.max_torque for axes every 5 degrees in three planes of the pelvis frame.
      Writes DIR/capacity_polygon_fmu.csv and .png, and prints the six Table 1 axes.
  myofmu-capacity fatigue [--fmu F] [--out DIR] [--model 1|2] [--step H]
      Maximal hip flexion held for 60 s at the neutral posture (exertion 1, Komura Figure 19):
      tau_max.hip_flexion_r over time, and the hip polygon (flexion/extension against
      ab/adduction) at 0, 30 and 60 s. Writes DIR/fatigue_hold_fmu.csv and .png.

DIR defaults to target/figures.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from myofmu_tools.fmu.runner import LegFMU
from myofmu_tools.paths import DEFAULT_FMU, ROOT
from myofmu_tools.plots.capacity_polygon import plot as plot_polygons
from myofmu_tools.plotting import pyplot, save
from myofmu_tools.tables import write_csv

LEG = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r"]
POSTURES = [
    ("1: neutral", [0, 0, 0, 0]),
    ("2: hip flexed 45, knee straight", [45, 0, 0, 0]),
    ("3: hip flexed 45, knee flexed 90", [45, 0, 0, -90]),
    ("4: hip adducted 45", [0, 45, 0, 0]),
]
# Komura's six axes in OpenSim's pelvis frame (x forward, y up, z right), with Table 1 (N m).
TABLE1 = [
    ("extension", (0, 0, -1), [159.053, 224.793, 172.332, 82.2737]),
    ("flexion", (0, 0, 1), [77.829, -8.9432, 94.4379, 48.1878]),
    ("internal rotation", (0, 1, 0), [22.0006, 105.011, 93.011, 38.3839]),
    ("external rotation", (0, -1, 0), [52.1495, 36.74, 54.3624, 110.324]),
    ("abduction", (-1, 0, 0), [137.633, 116.94, 109.84, 203.413]),
    ("adduction", (1, 0, 0), [103.745, 86.1093, 105.63, 20.8189]),
]
PLANES = {
    "sagittal": lambda u, v: (u, v, 0.0),
    "frontal": lambda u, v: (0.0, v, u),
    "transverse": lambda u, v: (u, 0.0, v),
}


def hip_moment(leg: LegFMU, axis) -> float:
    leg.set({f"task.hip_axis.{a}": x for a, x in zip("xyz", axis)})
    return leg.get(["hip_axis.max_torque"])[0]


def polygon_rows(leg: LegFMU, posture: int, label: str, planes=PLANES, step_deg: int = 5):
    rows = []
    for plane, axis_of in planes.items():
        for a in range(0, 360, step_deg):
            t = math.radians(a)
            u, v = math.cos(t), math.sin(t)
            axis = axis_of(u, v)
            m = hip_moment(leg, axis)
            rows.append(dict(posture=posture, label=label, plane=plane, angle_deg=a, axis_x=axis[0],
                             axis_y=axis[1], axis_z=axis[2], max_torque=m, u=m * u, v=m * v))
    return rows


def polygon(args) -> int:
    rows, table = [], []
    for p, (label, deg) in enumerate(POSTURES):
        q = {f"q.{c}": math.radians(d) for c, d in zip(LEG, deg)}
        with LegFMU(args.fmu, instance=f"posture{p}", integers={"tendon": 1, "capacity_mode": 0},
                    initial_inputs=q) as leg:
            # Held still for 20 steps first: the compliant bounds must not drift with steps.
            for k in range(20):
                leg.step(k * 0.01, 0.01)
            rows += polygon_rows(leg, p, label)
            table.append([hip_moment(leg, axis) for _, axis, _ in TABLE1])
    out = Path(args.out)
    csv_path = write_csv(out / "capacity_polygon_fmu.csv", rows)
    print(f"wrote {csv_path}")
    print("hip moment about Komura's axes (N m), FMU | Komura 1999 Table 1; postures 1-4")
    for a, (name, _, komura) in enumerate(TABLE1):
        ours = " ".join(f"{table[p][a]:7.1f}" for p in range(4))
        theirs = " ".join(f"{v:7.1f}" for v in komura)
        print(f"{name:>18}: {ours} | {theirs}")
    plot_polygons(csv_path, out / "capacity_polygon_fmu.png")
    return 0


def fatigue(args) -> int:
    h = args.step
    n = int(round(60.0 / h))
    rows, polys = [], {}
    with LegFMU(args.fmu, instance="hold", integers={"fatigue_model": args.model, "exertion": 1}) as leg:
        leg.set({"task.exertion.hip_flexion_r": 1.0})
        for k in range(n + 1):
            t = k * h
            if k > 0:
                leg.step((k - 1) * h, h)
                leg.set({"task.exertion.hip_flexion_r": 1.0})   # evaluate at the new time
            tau, fl, il, ph = leg.get(["tau_max.hip_flexion_r", "tau_min.hip_flexion_r",
                                       "muscle.iliacus_r.fatigue", "muscle.iliacus_r.ph"])
            rows.append(dict(time=t, tau_max_hip_flexion=tau, tau_min_hip_flexion=fl,
                             iliacus_fatigue=il, iliacus_ph=ph))
            if any(abs(t - s) < 1e-9 for s in (0.0, 30.0, 60.0)):
                # Flexion/extension (z) against ab/adduction (x): the "transverse" plane here.
                polys[round(t)] = polygon_rows(leg, round(t), f"{t:.0f} s",
                                               {"transverse": PLANES["transverse"]}, 10)
                leg.set({"task.hip_axis.x": 0.0, "task.hip_axis.y": 0.0, "task.hip_axis.z": 1.0})
    out = Path(args.out)
    csv_path = write_csv(out / "fatigue_hold_fmu.csv", rows)
    print(f"wrote {csv_path}")
    for s in (0, 30, 60):
        r = next(r for r in rows if abs(r["time"] - s) < 1e-9)
        print(f"t = {s:2d} s: tau_max.hip_flexion_r = {r['tau_max_hip_flexion']:.1f} N m, "
              f"iliacus_r fatigue {r['iliacus_fatigue']:.4f}")
    try:
        plt = pyplot()
    except ImportError:
        print("matplotlib missing: no plot")
        return 0
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    ts = [r["time"] for r in rows]
    a.plot(ts, [r["tau_max_hip_flexion"] for r in rows], label="tau_max.hip_flexion_r (flexion)")
    a.plot(ts, [-r["tau_min_hip_flexion"] for r in rows], label="-tau_min.hip_flexion_r (extension)")
    a.set_xlabel("time (s)")
    a.set_ylabel("maximal hip moment (N m)")
    a.set_title(f"maximal hip flexion held 60 s (fatigue_model {args.model})")
    a.legend()
    a.grid(alpha=0.3)
    for s, pr in sorted(polys.items()):
        us = [max(r["max_torque"], 0) * math.cos(math.radians(r["angle_deg"])) for r in pr]
        vs = [max(r["max_torque"], 0) * math.sin(math.radians(r["angle_deg"])) for r in pr]
        b.plot(us + us[:1], vs + vs[:1], label=f"{s} s")
    b.set_aspect("equal")
    b.set_xlabel("x: adduction (+) / abduction (-) (N m)")
    b.set_ylabel("z: flexion (+) / extension (-) (N m)")
    b.set_title("hip maximal-moment polygon (Komura Fig. 19)")
    b.legend()
    b.grid(alpha=0.3)
    save(fig, out / "fatigue_hold_fmu.png")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("job", choices=["polygon", "fatigue"])
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--out", default=str(ROOT / "target" / "figures"))
    ap.add_argument("--model", type=int, default=1, choices=[1, 2])
    ap.add_argument("--step", type=float, default=0.1)
    args = ap.parse_args(argv)
    return polygon(args) if args.job == "polygon" else fatigue(args)


if __name__ == "__main__":
    raise SystemExit(main())
