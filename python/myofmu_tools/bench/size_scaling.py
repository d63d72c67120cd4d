"""Benchmark (not a test): the cost of a step against the number of muscles.

    .venv/bin/myofmu-size-scaling [--passes 3] [--cells 5,0,0]

Writes synthetic variants of data/gait2392_r.json under target/size/: every other muscle
(22), the model itself (43), and the model with every other muscle, every muscle copied once
and every muscle copied twice (65, 86, 129). A copy has the same path and parameters, so
every LP, the static optimisation and the reactions carry its column again; the first copy
is named as the muscle of the other side (`soleus_l` beside `soleus_r`), the second without
a side (`soleus`), because the fatigue groups know gait2392's names only. Builds one FMU of each (MYOFMU_MODEL, in target/size), times the given cell
through the C ABI with `examples/abi_table` and prints the median fmi2DoStep per model and
the least-squares line through them (µs = a + b · muscles) with its largest relative
residual.

Not here: OpenSim's gait2354 (24 muscles), which is not among the reference models in
../shared (the 22-muscle half model stands in for a smaller model), and four copies of
every muscle (172), for which there is no fourth name the fatigue groups know.
"""
from __future__ import annotations

import argparse
import copy
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

from myofmu_tools.paths import ROOT

SIZE = ROOT / "target" / "size"


def variant(base: dict, factor: float) -> dict:
    d = copy.deepcopy(base)
    muscles = base["muscles"]
    if factor < 1:
        d["muscles"] = muscles[::2]
    else:
        d["muscles"] = list(muscles)
        copies = {1: [], 1.5: [muscles[::2]], 2: [muscles], 3: [muscles, muscles]}[factor]
        # The first copy named as the other side's muscle, the second with no side at all.
        for k, ms in enumerate(copies):
            for m in ms:
                c = copy.deepcopy(m)
                c["name"] = re.sub(r"_r$", "_l" if k == 0 else "", m["name"])
                d["muscles"].append(c)
    d["name"] = f"{base['name']}_{len(d['muscles'])}muscles"
    return d


def build(model: Path, out: Path) -> None:
    env = {**os.environ, "MYOFMU_MODEL": str(model), "CARGO_TARGET_DIR": str(SIZE / "build")}
    subprocess.run(["cargo", "build", "--quiet", "--release", "--lib"], cwd=ROOT, env=env, check=True)
    shutil.copy(SIZE / "build" / "fmu" / "myofmu.fmu", out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--passes", type=int, default=3)
    ap.add_argument("--cells", default="5,0,0", help="criterion,tendon,capacity_mode")
    a = ap.parse_args(argv)
    SIZE.mkdir(parents=True, exist_ok=True)
    base = json.loads((ROOT / "data" / "gait2392_r.json").read_text())
    subprocess.run(["cargo", "build", "--quiet", "--release", "--example", "abi_table"],
                   cwd=ROOT, check=True, env={**os.environ, "MYOFMU_NO_PACKAGE": "1"})
    sizes, medians = [], []
    for factor in (0.5, 1, 1.5, 2, 3):
        d = variant(base, factor)
        n = len(d["muscles"])
        model = SIZE / f"gait2392_r_{n}.json"
        model.write_text(json.dumps(d))
        fmu = SIZE / f"myofmu_{n}.fmu"
        build(model, fmu)
        out = subprocess.run(
            ["cargo", "run", "--quiet", "--release", "--example", "abi_table", "--",
             "--fmu", str(fmu), "--passes", str(a.passes), "--cells", a.cells],
            cwd=ROOT, check=True, capture_output=True, text=True,
            env={**os.environ, "MYOFMU_NO_PACKAGE": "1"}).stdout
        row = [line for line in out.splitlines() if re.match(r"\| \d", line)][0]
        cells = [c.strip() for c in row.strip("|").split("|")]
        step, p90, p99 = float(cells[3].split()[0]), float(cells[4]), float(cells[5])
        print(f"{n:4d} muscles: fmi2DoStep median {step:7.1f} µs, p90 {p90:7.1f}, p99 {p99:7.1f}"
              f"  (cell {a.cells}, {out.splitlines()[0].split('Real outputs')[0].split(', ')[-1]} Real outputs)")
        sizes.append(n)
        medians.append(step)
    x, y = np.asarray(sizes, float), np.asarray(medians)
    b, c = np.polyfit(x, y, 1)
    worst = float(np.max(np.abs((c + b * x) - y) / y))
    print(f"least squares: median step = {c:.1f} µs + {b:.3f} µs x muscles; "
          f"largest residual {100 * worst:.1f} % of the measured value")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
