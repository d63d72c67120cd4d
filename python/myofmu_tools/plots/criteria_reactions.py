"""Plot hip, knee and ankle reaction forces under the six recruitment criteria
(the recruitment-criteria paper, "Influence of muscle recruitment criteria on joint
reaction forces during human gait", Figure 2) from target/criteria_reactions.csv (cargo run --release --example
criteria_reactions).

Usage: .venv/bin/myofmu-plot-criteria-reactions [CSV] [PNG]
"""
from __future__ import annotations

import argparse
import csv

from myofmu_tools.plotting import pyplot, save

NAMES = {1: "1: sum F^2", 2: "2: sum (F/F0)^2", 3: "3: sum (F/A)^2", 4: "4: min max F/F0",
         5: "5: sum a^2 (OpenSim)", 6: "6: physiological"}
# subject01 weighs 72.6 kg (the model's whole-body mass); forces in body weights.
BODY_WEIGHT = 72.6 * 9.80665


def plot(src, dst) -> None:
    """Draw the reactions of the CSV ``src`` into the PNG ``dst``."""
    plt = pyplot()
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time"]) for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4), sharey=True)
    for ax, joint in zip(axes, ["hip", "knee", "ankle"]):
        for c, label in NAMES.items():
            ax.plot(t, [float(r[f"c{c}_{joint}"]) / BODY_WEIGHT for r in rows], label=label, lw=1.2)
        ax.set_title(f"{joint} reaction force (on the child body)")
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("resultant force (body weights)")
    axes[2].legend(fontsize=8)
    fig.suptitle("subject01 walking trial, right leg: joint reaction forces by recruitment criterion")
    save(fig, dst)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", nargs="?", default="target/criteria_reactions.csv",
                    help="the reactions (default %(default)s)")
    ap.add_argument("png", nargs="?", default="docs/img/criteria_reactions.png",
                    help="the plot (default %(default)s)")
    a = ap.parse_args(argv)
    plot(a.csv, a.png)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
