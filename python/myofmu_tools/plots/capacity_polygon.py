"""Plot hip maximal-moment polygons (Komura et al. 1999, Figures 8-11) from a CSV.

Usage: .venv/bin/myofmu-plot-capacity-polygon [CSV] [PNG]
  CSV  default target/capacity_polygon.csv (written by `cargo test --release --test capacity -- capacity_polygon::`,
       or the same columns from the FMU outputs): posture,label,plane,angle_deg,axis_x,axis_y,
       axis_z,max_torque,u,v with (u, v) = max_torque * (in-plane axis coordinates).
  PNG  default: the CSV path with .png

One row of panels per posture, one column per plane. Each ray is the axis of the moment, its
length the maximal moment about it (N m); a negative maximum (the muscles cannot produce
that sense at all) is drawn at zero and marked.
"""
from __future__ import annotations

import argparse
import csv
from collections import defaultdict
from pathlib import Path

from myofmu_tools.plotting import pyplot, save

# In-plane axis names per plane (OpenSim pelvis frame, right hip).
AXES = {
    "sagittal": ("x: adduction (+) / abduction (-)", "y: internal (+) / external (-) rotation"),
    "frontal": ("z: flexion (+) / extension (-)", "y: internal (+) / external (-) rotation"),
    "transverse": ("x: adduction (+) / abduction (-)", "z: flexion (+) / extension (-)"),
}


def plot(src, dst) -> None:
    """Draw the polygons of the CSV ``src`` into the PNG ``dst``."""
    plt = pyplot()
    data = defaultdict(list)
    labels = {}
    with open(src, newline="") as f:
        for r in csv.DictReader(f):
            key = (int(r["posture"]), r["plane"])
            m = float(r["max_torque"])
            u, v = float(r["u"]), float(r["v"])
            if m < 0:
                u, v = 0.0, 0.0
            data[key].append((float(r["angle_deg"]), u, v, m))
            labels[int(r["posture"])] = r["label"]
    postures = sorted(labels)
    planes = [p for p in AXES if any(k[1] == p for k in data)]
    lim = max(abs(m) for pts in data.values() for *_, m in pts) * 1.1
    fig, axs = plt.subplots(len(postures), len(planes), figsize=(4 * len(planes), 4 * len(postures)),
                            squeeze=False)
    for i, p in enumerate(postures):
        for j, plane in enumerate(planes):
            ax = axs[i][j]
            pts = sorted(data[(p, plane)])
            us = [u for _, u, _, _ in pts] + [pts[0][1]]
            vs = [v for _, _, v, _ in pts] + [pts[0][2]]
            for _, u, v, _ in pts:
                ax.plot([0, u], [0, v], color="0.8", lw=0.5)
            ax.fill(us, vs, alpha=0.3)
            ax.plot(us, vs, lw=1.5)
            neg = [(u, v) for _, u, v, m in pts if m < 0]
            if neg:
                ax.plot([0], [0], "rx", label="no moment possible in some senses")
                ax.legend(loc="lower right", fontsize=7)
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_aspect("equal")
            ax.axhline(0, color="k", lw=0.5)
            ax.axvline(0, color="k", lw=0.5)
            ax.set_xlabel(AXES[plane][0] + " (N m)", fontsize=8)
            ax.set_ylabel(AXES[plane][1] + " (N m)", fontsize=8)
            ax.set_title(f"posture {labels[p]}\n{plane} plane", fontsize=9)
    fig.suptitle("Hip maximal-moment polygons (gait2392 right leg, static)")
    save(fig, dst)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", nargs="?", default="target/capacity_polygon.csv",
                    help="the polygons (default %(default)s)")
    ap.add_argument("png", nargs="?", help="the plot (default: the CSV path with .png)")
    a = ap.parse_args(argv)
    plot(a.csv, a.png or Path(a.csv).with_suffix(".png"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
