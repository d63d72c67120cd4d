"""The pedal forces of Kautz et al. (1991) as the pedalling script's profiles.

    .venv/bin/myofmu-kautz1991 Kautz1991a.csv Kautz1991b.csv [--out data/pedal_forces]

Kautz SA, Feltner ME, Coyle EF, Baylor AM (1991). The pedaling technique of elite endurance
cyclists: changes with increasing workload at constant cadence. Int J Sport Biomech 7(1):
29-53, doi:10.1123/ijsb.7.1.29. Their measurements were published in ISB's data resources
(isbweb.org/data/kautz/); the copy read here is Pataky's (github.com/0todd0000/iwtspm,
Data/ExperimentalData/Kautz1991a.csv and Kautz1991b.csv): one row per cyclist and workload,
a group label (0 low, 1 high workload), then 101 samples of one crank revolution (the last
repeats the first), normal (a) and tangential (b) pedal force in N.

What this writes are the two groups' means over their cyclists, per sample, in the pedal's
frame as measured: ``pedal_normal_N`` along the pedal surface's normal (negative: the foot
presses on the pedal), ``pedal_tangential_N`` along the surface towards the toe (positive:
forward). The crank angle is 3.6 degrees a sample from top dead centre; the samples carry no
angle of their own, and this reading is the one under which the normal force peaks at 90
degrees, as a downstroke does. The pedal's angle was measured but is not in that copy; the
pedalling script turns the forces into the crank's frame with its own foot pitch.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from myofmu_tools.paths import ROOT
from myofmu_tools.tables import write_csv

GROUPS = {0: "low_workload", 1: "high_workload"}
SOURCE = ("Kautz et al. 1991 (doi:10.1123/ijsb.7.1.29), ISB data resources via "
          "github.com/0todd0000/iwtspm; mean of {n} cyclists, {group}")


def read(path) -> np.ndarray:
    a = np.loadtxt(path, delimiter=",", ndmin=2)
    if a.shape[1] != 102 or not set(np.unique(a[:, 0])) <= set(GROUPS):
        raise ValueError(f"{path}: expected rows of a group label (0 or 1) and 101 samples")
    if not np.all(np.isfinite(a)) or np.abs(a[:, 1] - a[:, -1]).max() > 1e-9:
        raise ValueError(f"{path}: samples must be finite and one revolution (last = first)")
    return a


def group_means(normal_path, tangential_path) -> dict[int, dict[str, np.ndarray]]:
    """Per group: crank angle (deg, 100 samples without the repeated last) and mean forces."""
    fn, ft = read(normal_path), read(tangential_path)
    if not np.array_equal(fn[:, 0], ft[:, 0]):
        raise ValueError("the two files' rows do not have the same group labels in the same order")
    out = {}
    for g in GROUPS:
        rows = fn[:, 0] == g
        if not rows.any():
            raise ValueError(f"no row of group {g} ({GROUPS[g]})")
        out[g] = {"crank_angle_deg": np.arange(100) * 3.6,
                  "pedal_normal_N": fn[rows, 1:101].mean(axis=0),
                  "pedal_tangential_N": ft[rows, 1:101].mean(axis=0),
                  "cyclists": int(rows.sum())}
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("normal", type=Path, help="Kautz1991a.csv (normal pedal force)")
    p.add_argument("tangential", type=Path, help="Kautz1991b.csv (tangential pedal force)")
    p.add_argument("--out", type=Path, default=ROOT / "data" / "pedal_forces")
    a = p.parse_args(argv)
    for g, m in group_means(a.normal, a.tangential).items():
        n = m.pop("cyclists")
        # Rounded to 0.01 N: the source's own resolution is 0.1 N.
        table = {k: np.round(v, 2) for k, v in m.items()}
        path = write_csv(a.out / f"kautz1991_{GROUPS[g]}.csv", table,
                         comment=SOURCE.format(n=n, group=GROUPS[g].replace("_", " ")))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
