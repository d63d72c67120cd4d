"""The time-optimal kick beside the greedy one (issue 33; paper 002's Figs. 10-11): the
files ``myofmu optimize kick -o DIR`` wrote, and paper 000's greedy kick (the FMU's maximal
acceleration along a fixed ratio, ``myofmu_tools.experiments.kick``) from the same start.

    .venv/bin/myofmu-plot-optimal-kick DIR [--height 0.6] [-o docs/img/optimal_kick.png]

Panels: hip flexion and knee angle over time (optimal lines, greedy dashed, the time each
reaches the target height marked); the ankle height; the excitations of the muscles the
optimal kick drives hardest.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from myofmu_tools.experiments import kick as kk
from myofmu_tools.paths import ROOT
from myofmu_tools.plotting import pyplot, save


def read_sto(path: Path) -> dict:
    """An OpenSim Storage file's columns by label."""
    lines = Path(path).read_text().splitlines()
    end = lines.index("endheader")
    labels = lines[end + 1].split("\t")
    rows = np.array([[float(v) for v in ln.split()] for ln in lines[end + 2:] if ln.strip()])
    return {name: rows[:, i] for i, name in enumerate(labels)}


def plot(d: Path, height: float, out: Path) -> Path:
    st, ct = read_sto(d / "kick_states.sto"), read_sto(d / "kick_controls.sto")
    g = kk.KickRunner().kick(1)
    gt = np.arange(len(g.path)) * kk.DT
    gq = np.array(g.path)
    gh = np.array([kk.ankle_heights(dict(zip(kk.LEG, th)))[0] for th in g.path])
    oh = np.array([kk.ankle_heights({c: st[f"q.{c}"][i] for c in kk.LEG})[0]
                   for i in range(len(st["time"]))])
    i = int(np.argmax(gh >= height))
    g_tf = (i - 1 + (height - gh[i - 1]) / (gh[i] - gh[i - 1])) * kk.DT
    tf = st["time"][-1]
    plt = pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    a = ax[0]
    for k, c in enumerate(("hip_flexion_r", "knee_angle_r")):
        a.plot(st["time"], np.degrees(st[f"q.{c}"]), f"C{k}", lw=2, label=f"{c}, optimal")
        a.plot(gt, np.degrees(gq[:, kk.LEG.index(c)]), f"C{k}--", lw=1.2, label=f"{c}, greedy")
    a.axvline(tf, color="k", lw=0.8)
    a.axvline(g_tf, color="k", lw=0.8, ls="--")
    a.set(title=f"angles: optimal t_f {tf:.3f} s, greedy {g_tf:.3f} s to +{height} m",
          xlabel="time (s)", ylabel="deg")
    a.legend(fontsize=7)
    a = ax[1]
    a.plot(st["time"], oh, "C2", lw=2, label="optimal")
    a.plot(gt, gh, "C2--", lw=1.2, label="greedy (paper 000)")
    a.axhline(height, color="k", lw=0.8)
    a.set(title="ankle height above its start", xlabel="time (s)", ylabel="m")
    a.legend(fontsize=8)
    a = ax[2]
    ex = {k[len("excitation."):]: v for k, v in ct.items() if k.startswith("excitation.")}
    top = sorted(ex, key=lambda m: -float(np.trapezoid(ex[m], ct["time"])))[:8]
    for k, m in enumerate(top):
        a.plot(ct["time"], ex[m], f"C{k}", lw=1.3, label=m)
    a.set(title="excitations (the 8 largest), linear between nodes", xlabel="time (s)",
          ylim=(0, 1.05))
    a.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="myofmu-plot-optimal-kick", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", type=Path, help="what `myofmu optimize kick -o DIR` wrote")
    p.add_argument("--height", type=float, default=0.6, help="the target (m), as given there")
    p.add_argument("-o", "--out", type=Path)
    a = p.parse_args(argv)
    plot(a.dir, a.height, a.out or ROOT / "docs" / "img" / "optimal_kick.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
