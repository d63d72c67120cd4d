"""Plot the fatigue models' test output (SI units).

Reads target/fatigue/giat_fig18.csv and target/fatigue/three_compartment.csv, written by
`cargo test --release --test fatigue`, and writes
target/fatigue/fatigue.png: Komura et al. (1999) Figure 18 (normalised force during the
fatigue and the recovery phase of the Giat pH model) and the three-compartment model's
compartments for a knee extensor (sustained 50 %, rest, then 5 s on / 5 s off).

Usage: .venv/bin/myofmu-plot-fatigue [DIR]   (DIR defaults to target/fatigue)
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

from myofmu_tools.paths import ROOT
from myofmu_tools.plotting import pyplot, save


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot(d) -> Path:
    """Draw DIR/fatigue.png from the two CSV files in ``d``; return its path."""
    plt = pyplot()
    d = Path(d)
    giat = read(d / "giat_fig18.csv")
    three = read(d / "three_compartment.csv")

    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    # Figure 18: each phase against time since it began.
    fat = [r for r in giat if r["phase"] == "fatigue"]
    rec = [r for r in giat if r["phase"] == "recovery"]
    t_rec0 = float(fat[-1]["time_s"])
    for a, rows, t0, title in (
        (ax[0], fat, 0.0, "Giat pH model: fatigue (activation 1)"),
        (ax[1], [fat[-1]] + rec, t_rec0, "Giat pH model: recovery (activation 0)"),
    ):
        t = [float(r["time_s"]) - t0 for r in rows]
        a.plot(t, [float(r["f_norm"]) for r in rows], "k-", label="normalised force $f_N$")
        a.set_xlabel("time (s)")
        a.set_ylabel("normalised force")
        a.set_ylim(0, 1.05)
        a.set_title(title, fontsize=10)
        b = a.twinx()
        b.plot(t, [float(r["ph"]) for r in rows], "b--", label="pH")
        b.set_ylabel("intracellular pH", color="b")
        b.set_ylim(6.1, 7.2)
        a.legend(loc="center right", fontsize=8)

    t = [float(r["time_s"]) for r in three]
    for key, style, label in (
        ("ma", "r-", "$M_A$ active"),
        ("mf", "k-", "$M_F$ fatigued"),
        ("mr", "g-", "$M_R$ resting"),
        ("target_load", "b:", "target load"),
    ):
        ax[2].plot(t, [float(r[key]) for r in three], style, label=label, lw=1)
    ax[2].set_xlabel("time (s)")
    ax[2].set_ylabel("fraction of motor units")
    ax[2].set_title("Three-compartment (3CC-r), knee extensor", fontsize=10)
    ax[2].legend(fontsize=8)
    return save(fig, d / "fatigue.png", dpi=120, say=False)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", nargs="?", default=str(ROOT / "target" / "fatigue"),
                    help="folder of the CSV files and the plot (default %(default)s)")
    a = ap.parse_args(argv)
    try:
        print(plot(a.dir))
    except ImportError:
        print("myofmu-plot-fatigue needs matplotlib (pip install matplotlib)")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
