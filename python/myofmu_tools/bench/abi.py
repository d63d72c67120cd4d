"""Benchmarks (not tests) through the C ABI: both drive `cargo run --release --example abi_table`,
which loads the packaged library with dlopen, steps it over the subject01 trial and prints one
table row per configuration cell (criterion, tendon, capacity_mode) with the median
fmi2DoStep. No Python in the timed loop (for the cost through fmpy: bench.fmpy_step).

    .venv/bin/myofmu-speed-table [--passes 5] [--fmu target/fmu/myofmu.fmu] [--cells '5,0,0;4,1,1']

Every cell of criterion x tendon x capacity_mode (24) on one FMU, against OpenSim's
StaticOptimization timed in the same run: OpenSim 4.6 (the optional opensim package) runs the
reference StaticOptimization of ../shared/reference/opensim/trial/setup_static_optimization.xml
(subject01, both legs, 151 frames of the walking trial) before and after the FMU's table; its
time per frame, the mean of the two runs, fills the table's ratio column (OpenSim frame / FMU
step).

    .venv/bin/myofmu-size-scaling [--passes 3] [--cells 5,0,0]

One cell against the number of muscles: synthetic variants of data/gait2392_r.json under
target/size/: every other muscle (22), the model itself (43), and the model with every other
muscle, every muscle copied once and every muscle copied twice (65, 86, 129). A copy has the
same path and parameters, so every LP, the static optimisation and the reactions carry its
column again; the first copy is named as the muscle of the other side (`soleus_l` beside
`soleus_r`), the second without a side (`soleus`), because the fatigue groups know gait2392's
names only. Builds one FMU of each (MYOFMU_MODEL, in target/size), times the cell and prints
the median fmi2DoStep per model and the least-squares line through them
(µs = a + b · muscles) with its largest relative residual.

Not there: OpenSim's gait2354 (24 muscles), which is not among the reference models in
../shared (the 22-muscle half model stands in for a smaller model), and four copies of
every muscle (172), for which there is no fourth name the fatigue groups know.
"""
from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from myofmu_tools.paths import DEFAULT_FMU, REFERENCE, ROOT

FRAMES = 151  # 0.5 s to 2.0 s of the trial, every 10th row
SIZE = ROOT / "target" / "size"
# The example only dlopens a packaged .fmu: no FMU packaging in its own build.
NO_PACKAGE = {**os.environ, "MYOFMU_NO_PACKAGE": "1"}


def build_example() -> None:
    """Build examples/abi_table first, so that no build is inside a timed run."""
    subprocess.run(["cargo", "build", "--quiet", "--release", "--example", "abi_table"],
                   cwd=ROOT, check=True, env=NO_PACKAGE)


def abi_table(fmu, passes: int, cells: str | None = None, extra=(), capture: bool = True) -> str:
    """examples/abi_table on ``fmu``: its table (stdout), or printed through when not ``capture``."""
    cmd = ["cargo", "run", "--quiet", "--release", "--example", "abi_table", "--",
           "--fmu", str(fmu), "--passes", str(passes)]
    if cells:
        cmd += ["--cells", cells]
    r = subprocess.run(cmd + list(extra), cwd=ROOT, check=True, capture_output=capture,
                       text=True, env=NO_PACKAGE)
    return r.stdout if capture else ""


def table_cells(line: str) -> list[str]:
    """The cells of one row of the table (``| a | b | ... |``)."""
    return [c.strip() for c in line.strip("|").split("|")]


# --- myofmu-speed-table ---------------------------------------------------------------------

def opensim_so_ms() -> float | None:
    """Milliseconds per frame of OpenSim's StaticOptimization on the reference setup."""
    try:
        import opensim as osim
    except ImportError:
        print("OpenSim: not installed (pip install -r requirements-opensim.txt), no ratio")
        return None
    trial = REFERENCE / "trial"
    model = REFERENCE / "models" / "subject01_simbody_adjusted.osim"
    if not (trial / "setup_static_optimization.xml").is_file() or not model.is_file():
        print(f"OpenSim: the reference setup under {REFERENCE} is absent, no ratio")
        return None
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("warn")
    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="myofmu-so-") as d:
        for f in trial.iterdir():
            shutil.copy(f, d)
        shutil.copy(model, Path(d) / model.name)
        os.chdir(d)
        try:
            tool = osim.AnalyzeTool("setup_static_optimization.xml")
            t = time.perf_counter()
            tool.run()
            dt = time.perf_counter() - t
        finally:
            os.chdir(here)
    return 1e3 * dt / FRAMES


def cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def speed_table(argv: list[str] | None = None) -> int:
    """myofmu-speed-table: every cell on one FMU, with OpenSim's SO for the ratio."""
    ap = argparse.ArgumentParser(description="Every criterion x tendon x capacity_mode cell "
                                 "through the C ABI, against OpenSim's StaticOptimization.")
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--passes", type=int, default=5, help="passes over the trial a cell")
    ap.add_argument("--cells", help="e.g. '5,0,0;4,1,1' (default: all 24)")
    a = ap.parse_args(argv)
    if not Path(a.fmu).is_file():
        sys.exit(f"error: no FMU at {a.fmu}; build it with `cargo build --release`")
    print(f"{time.strftime('%Y-%m-%d %H:%M')}, {cpu()}, {os.cpu_count()} cores")
    before = opensim_so_ms()
    build_example()
    if before is None:
        abi_table(a.fmu, a.passes, a.cells, capture=False)
        return 0
    out = abi_table(a.fmu, a.passes, a.cells, extra=["--opensim-ms", "0"])
    after = opensim_so_ms()
    ms = 0.5 * (before + after)
    print(f"OpenSim 4.6 StaticOptimization (subject01, both legs, {FRAMES} frames): "
          f"{before:.1f} ms/frame before the table, {after:.1f} after; ratios use {ms:.1f}")
    # The table again with the ratio filled in from the same timings.
    lines = out.splitlines()
    print(lines[0])
    for line in lines[1:]:
        cells = table_cells(line)
        if len(cells) == 9 and cells[7].endswith("µs"):
            total = float(cells[7].split()[0])
            cells[8] = f"{ms * 1e3 / total:.0f}"
            line = "| " + " | ".join(cells) + " |"
        print(line)
    return 0


# --- myofmu-size-scaling --------------------------------------------------------------------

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


def build_fmu(model: Path, out: Path) -> None:
    env = {**os.environ, "MYOFMU_MODEL": str(model), "CARGO_TARGET_DIR": str(SIZE / "build")}
    subprocess.run(["cargo", "build", "--quiet", "--release", "--lib"], cwd=ROOT, env=env, check=True)
    shutil.copy(SIZE / "build" / "fmu" / "myofmu.fmu", out)


def size_scaling(argv: list[str] | None = None) -> int:
    """myofmu-size-scaling: one cell on models of 22 to 129 muscles, and the line through them."""
    ap = argparse.ArgumentParser(description="The cost of a step against the number of muscles "
                                 "(synthetic models) through the C ABI.")
    ap.add_argument("--passes", type=int, default=3)
    ap.add_argument("--cells", default="5,0,0", help="criterion,tendon,capacity_mode")
    a = ap.parse_args(argv)
    SIZE.mkdir(parents=True, exist_ok=True)
    base = json.loads((ROOT / "data" / "gait2392_r.json").read_text())
    build_example()
    sizes, medians = [], []
    for factor in (0.5, 1, 1.5, 2, 3):
        d = variant(base, factor)
        n = len(d["muscles"])
        model = SIZE / f"gait2392_r_{n}.json"
        model.write_text(json.dumps(d))
        fmu = SIZE / f"myofmu_{n}.fmu"
        build_fmu(model, fmu)
        out = abi_table(fmu, a.passes, a.cells)
        row = [line for line in out.splitlines() if re.match(r"\| \d", line)][0]
        cells = table_cells(row)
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


def main(argv: list[str] | None = None) -> int:
    """``python -m myofmu_tools.bench.abi speed-table|size-scaling [ARGS]``."""
    argv = sys.argv[1:] if argv is None else list(argv)
    commands = {"speed-table": speed_table, "size-scaling": size_scaling}
    if not argv or argv[0] not in commands:
        print(__doc__)
        return 0 if argv[:1] in (["-h"], ["--help"]) else 2
    return commands[argv[0]](argv[1:])


if __name__ == "__main__":
    raise SystemExit(main())
