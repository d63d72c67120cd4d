"""The figure of a forward run beside OpenSim's (issue 32, point 4): the CSV that
``myofmu-opensim-forward-sim`` wrote for a case and the one the Rust test
``model_forward_opensim`` wrote for the same case (target/tmp/forward_sim_ours_<case>.csv).

    .venv/bin/myofmu-plot-forward [--case kick] [--tmp target/tmp] [-o docs/img/forward_kick.png]

Panels: hip flexion, knee and ankle angle (ours lines, OpenSim dots); the tendon forces of the
muscles the case drives hardest; the excitations OpenSim held over each interval; and the
differences of the angles, ours minus OpenSim's (log scale).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from myofmu_tools.paths import ROOT
from myofmu_tools.plotting import pyplot, save
from myofmu_tools.tables import read_csv_table as read_csv

ANGLES = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]


def plot(case: str, tmp: Path, out: Path) -> Path:
    theirs = read_csv(tmp / f"opensim_forward_sim_subject01_simbody_adjusted.osim_{case}.csv")
    ours = read_csv(tmp / f"forward_sim_ours_{case}.csv")
    plt = pyplot()
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    t, to = ours["time"], theirs["time"]
    a = ax[0, 0]
    for k, c in enumerate(ANGLES):
        a.plot(t, ours[f"q_{c}"], f"C{k}", lw=1.5, label=f"{c} (myofmu)")
        a.plot(to, theirs[f"q_{c}"], f"C{k}o", ms=4,
               label="OpenSim 4.6 Manager" if k == 0 else None)
    a.set(title=f"{case}: leg angles", xlabel="time (s)", ylabel="rad")
    a.legend(fontsize=7)
    muscles = [k[len("excitation_"):] for k in theirs if k.startswith("excitation_")]
    drive = sorted(muscles, key=lambda m: -float(np.max(theirs[f"tendon_force_{m}"])))[:6]
    a = ax[0, 1]
    for k, m in enumerate(drive):
        a.plot(t, ours[f"tendon_force_{m}"], f"C{k}", lw=1.3, label=m)
        a.plot(to, theirs[f"tendon_force_{m}"], f"C{k}o", ms=3)
    a.set(title="tendon forces (lines: myofmu, dots: OpenSim)", xlabel="time (s)",
          ylabel="N")
    a.legend(fontsize=7)
    a = ax[1, 0]
    for k, m in enumerate(drive):
        a.step(to, theirs[f"excitation_{m}"], f"C{k}", where="post", lw=1.2, label=m)
    a.set(title="excitations (held over each communication step)", xlabel="time (s)",
          ylim=(0, 1.05))
    a.legend(fontsize=7)
    a = ax[1, 1]
    for k, c in enumerate(ANGLES + ["mtp_angle_r"]):
        d = np.abs(ours[f"q_{c}"] - theirs[f"q_{c}"])
        a.semilogy(t, np.maximum(d, 1e-14), f"C{k}", lw=1.2, label=c)
    a.axhline(1e-5, color="k", ls="--", lw=1, label="tolerance 1e-5 rad")
    a.set(title="|q myofmu - q OpenSim|", xlabel="time (s)", ylabel="rad")
    a.legend(fontsize=7)
    return save(fig, out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="myofmu-plot-forward", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", default="kick")
    p.add_argument("--tmp", type=Path, default=ROOT / "target" / "tmp",
                   help="where the two CSV files are (the test's target/tmp)")
    p.add_argument("-o", "--out", type=Path)
    a = p.parse_args(argv)
    plot(a.case, a.tmp, a.out or ROOT / "docs" / "img" / f"forward_{a.case}.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
