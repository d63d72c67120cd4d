"""Benchmark (not a test): every cell of criterion x tendon x capacity_mode through the C ABI,
against OpenSim's StaticOptimization timed in the same run.

    .venv/bin/myofmu-speed-table [--passes 5] [--fmu target/fmu/myofmu.fmu]

OpenSim 4.6 (the optional opensim package) runs the reference StaticOptimization of
../shared/reference/opensim/trial/setup_static_optimization.xml (subject01, both legs, 151
frames of the walking trial) before and after the FMU's table; its time per frame, the mean of
the two runs, is handed to `cargo run --release --example abi_table`, which loads the packaged
library with dlopen and prints one row per cell with the ratio OpenSim frame / FMU step.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from myofmu_tools.paths import DEFAULT_FMU, REFERENCE, ROOT

FRAMES = 151  # 0.5 s to 2.0 s of the trial, every 10th row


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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--passes", type=int, default=5, help="passes over the trial a cell")
    ap.add_argument("--cells", help="e.g. '5,0,0;4,1,1' (default: all 24)")
    a = ap.parse_args(argv)
    if not Path(a.fmu).is_file():
        sys.exit(f"error: no FMU at {a.fmu}; build it with `cargo build --release`")
    print(f"{time.strftime('%Y-%m-%d %H:%M')}, {cpu()}, {os.cpu_count()} cores")
    before = opensim_so_ms()
    cmd = ["cargo", "run", "--quiet", "--release", "--example", "abi_table", "--",
           "--fmu", a.fmu, "--passes", str(a.passes)]
    if a.cells:
        cmd += ["--cells", a.cells]
    # Built first, so the build is not inside the timed run.
    subprocess.run(["cargo", "build", "--quiet", "--release", "--example", "abi_table"],
                   cwd=ROOT, check=True, env={**os.environ, "MYOFMU_NO_PACKAGE": "1"})
    after = None
    if before is not None:
        out = subprocess.run(cmd + ["--opensim-ms", "0"], cwd=ROOT, check=True,
                             capture_output=True, text=True).stdout
        after = opensim_so_ms()
        ms = 0.5 * (before + after)
        print(f"OpenSim 4.6 StaticOptimization (subject01, both legs, {FRAMES} frames): "
              f"{before:.1f} ms/frame before the table, {after:.1f} after; ratios use {ms:.1f}")
        # The table again with the ratio filled in from the same timings.
        lines = out.splitlines()
        print(lines[0])
        for line in lines[1:]:
            cells = [c.strip() for c in line.strip("|").split("|")]
            if len(cells) == 9 and cells[7].endswith("µs"):
                total = float(cells[7].split()[0])
                cells[8] = f"{ms * 1e3 / total:.0f}"
                line = "| " + " | ".join(cells) + " |"
            print(line)
    else:
        subprocess.run(cmd, cwd=ROOT, check=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
