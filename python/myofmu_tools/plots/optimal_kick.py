"""The time-optimal kick beside the greedy one (issue 33; paper 002's Figs. 10-11): the
files ``myofmu optimize kick -o DIR`` wrote, and paper 000's greedy kick (the FMU's maximal
acceleration along a fixed ratio, ``myofmu_tools.experiments.kick``) from the same start.

    .venv/bin/myofmu-plot-optimal-kick DIR [--height 0.6] [--fatigue-clock 1]
                                         [-o docs/img/optimal_kick.png]

Panels: hip flexion and knee angle over time (optimal lines, greedy dashed, the time each
reaches the target height marked); the ankle height; the excitations of the muscles the
optimal kick drives hardest.

Where DIR holds ``kick_repeat.csv`` (``--repeat K``), a second figure beside the first
(``optimal_kick_repeat.png``): the repeated optimal kicks against the greedy ones, kicked as
many times on the same fatigue clock (``--fatigue-clock``, as given to the command), and
paper 000's Table 5: the time to the target height and the greedy kicks' own t_f (their top),
the height each reaches, and the force scale of iliacus_r (the hip flexor both tire first).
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


def read_series(path: Path) -> list[dict]:
    """``kick_repeat.csv``: one dict a kick, numbers as floats."""
    lines = Path(path).read_text().splitlines()
    head = lines[0].split(",")
    rows = []
    for ln in lines[1:]:
        r = dict(zip(head, ln.split(",")))
        rows.append({k: (v if k in ("status", "start") else float(v)) for k, v in r.items()})
    return rows


def greedy_series(kicks: int, clock: float, height: float) -> list[dict]:
    """Paper 000's kicks back to back on the fatigue clock: t_f, the top, the time to
    ``height`` (None where it tops below) and iliacus_r's capacity as each starts."""
    r = kk.KickRunner(fatigue_clock=clock)
    try:
        out = []
        for i in range(1, kicks + 1):
            k = r.kick(i)
            out.append({"kick": i, "t_f": k.tf, "top": k.ankle_height,
                        "to_height": kk.time_to_height(k, height), "iliacus": k.iliacus})
        return out
    finally:
        r.close()


def exposure(tf: list[float], clock: float) -> list[float]:
    """Seconds of kicking at the published fatigue rates before each kick: the clock times
    the kicks before it."""
    return list(clock * np.concatenate([[0.0], np.cumsum(tf)[:-1]]))


def table5_exposure() -> tuple[list[float], list[tuple]]:
    """Table 5's rows at the seconds of kicking before them (its t_f linear between rows)."""
    ks = np.arange(1, max(kk.TABLE5) + 1)
    tf = np.interp(ks, list(kk.TABLE5), [v[0] for v in kk.TABLE5.values()])
    x = exposure(list(tf), 1.0)
    return [x[k - 1] for k in kk.TABLE5], list(kk.TABLE5.values())


def plot_series(series: list[dict], greedy: list[dict], height: float, clock: float,
                out: Path) -> Path:
    """Against the seconds of kicking before each kick at the published rates, so that a fast
    clock's few kicks sit beside Table 5's 150."""
    plt = pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    ox = exposure([r["t_f"] for r in series], clock)
    gx = exposure([g["t_f"] for g in greedy], clock)
    ok = [(x, r) for x, r in zip(ox, series)
          if r["status"] in ("SolveSucceeded", "SolvedToAcceptableLevel")]
    reach = [(x, g) for x, g in zip(gx, greedy) if g["to_height"] is not None]
    tx, rows = table5_exposure()
    xl = f"seconds of kicking before the kick (fatigue clock x{clock:g})"
    a = ax[0]
    a.plot([x for x, _ in ok], [r["t_f"] for _, r in ok], "C0o-", ms=3,
           label=f"optimal, to +{height} m")
    a.plot([x for x, _ in reach], [g["to_height"] for _, g in reach], "C1s--", ms=3,
           label=f"greedy, to +{height} m")
    a.plot(gx, [g["t_f"] for g in greedy], "C1:", label="greedy t_f (its top)")
    a.plot(tx, [v[0] for v in rows], "k^", label="Table 5 t_f (its top)")
    a.set(title="time of each kick", xlabel=xl, ylabel="s")
    a.legend(fontsize=7)
    a = ax[1]
    a.plot([x for x, _ in ok], [r["ankle_height"] for _, r in ok], "C0o-", ms=3,
           label="optimal (the target)")
    a.plot(gx, [g["top"] for g in greedy], "C1s--", ms=3, label="greedy top")
    a.plot(tx, [v[3] for v in rows], "k^", label="Table 5")
    a.axhline(height, color="k", lw=0.6)
    a.set(title="ankle height above its start", xlabel=xl, ylabel="m")
    a.legend(fontsize=7)
    a = ax[2]
    a.plot(ox, [r["scale_iliacus_r"] for r in series], "C0o-", ms=3, label="optimal")
    a.plot(gx, [g["iliacus"] for g in greedy], "C1s--", ms=3, label="greedy")
    a.set(title="iliacus_r force scale as the kick starts", xlabel=xl, ylim=(0, 1.05))
    a.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="myofmu-plot-optimal-kick", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", type=Path, help="what `myofmu optimize kick -o DIR` wrote")
    p.add_argument("--height", type=float, default=0.6, help="the target (m), as given there")
    p.add_argument("--fatigue-clock", type=float, default=1.0,
                   help="the repeated kicks' clock, as given there")
    p.add_argument("-o", "--out", type=Path)
    a = p.parse_args(argv)
    out = plot(a.dir, a.height, a.out or ROOT / "docs" / "img" / "optimal_kick.png")
    if (a.dir / "kick_repeat.csv").exists():
        series = read_series(a.dir / "kick_repeat.csv")
        greedy = greedy_series(len(series), a.fatigue_clock, a.height)
        plot_series(series, greedy, a.height, a.fatigue_clock,
                    out.with_name(out.stem + "_repeat" + out.suffix))
        for r, g in zip(series, greedy):
            gt = "-" if g["to_height"] is None else f"{g['to_height']:.4f}"
            print(f"kick {int(r['kick'])}: optimal {r['t_f']:.4f} s ({r['status']}), "
                  f"greedy to +{a.height} m {gt} s, top {g['top']:.4f} m; iliacus_r "
                  f"{r['scale_iliacus_r']:.4f} / {g['iliacus']:.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
