#!/usr/bin/env python3
"""Plot hip, knee and ankle reaction forces under the six recruitment criteria
(the recruitment-criteria paper, "Influence of muscle recruitment criteria on joint
reaction forces during human gait", Figure 2) from target/criteria_reactions.csv (cargo run --release --example
criteria_reactions). Usage: plot_criteria_reactions.py [CSV] [PNG]"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

src = sys.argv[1] if len(sys.argv) > 1 else "target/criteria_reactions.csv"
dst = sys.argv[2] if len(sys.argv) > 2 else "docs/img/criteria_reactions.png"
rows = list(csv.DictReader(open(src)))
t = [float(r["time"]) for r in rows]
names = {1: "1: sum F^2", 2: "2: sum (F/F0)^2", 3: "3: sum (F/A)^2", 4: "4: min max F/F0",
         5: "5: sum a^2 (OpenSim)", 6: "6: physiological"}
# subject01 weighs 72.6 kg (the model's whole-body mass); forces in body weights.
bw = 72.6 * 9.80665
fig, axes = plt.subplots(1, 3, figsize=(14, 4), sharey=True)
for ax, joint in zip(axes, ["hip", "knee", "ankle"]):
    for c, label in names.items():
        ax.plot(t, [float(r[f"c{c}_{joint}"]) / bw for r in rows], label=label, lw=1.2)
    ax.set_title(f"{joint} reaction force (on the child body)")
    ax.set_xlabel("time (s)")
    ax.grid(alpha=0.3)
axes[0].set_ylabel("resultant force (body weights)")
axes[2].legend(fontsize=8)
fig.suptitle("subject01 walking trial, right leg: joint reaction forces by recruitment criterion")
fig.tight_layout()
fig.savefig(dst, dpi=110)
print("wrote", dst)
